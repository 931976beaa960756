//! The request's satellite in solver terms: each boom's own request and mount, the hub's
//! mass properties, the layout, the first boom's clamped request, and the small conversions
//! of a coupled root into its result.

use super::*;

/// One boom of the satellite: its own request (the request's boom with this boom's
/// overrides, no satellite, the hub to be set from the layout) and its mount.
#[derive(Clone, Debug)]
pub(crate) struct BoomOnHub {
    pub request: AnalysisRequest,
    pub mount: BoomMount,
}

pub(super) fn unit(v: [f64; 3]) -> Vector3<f64> {
    let v = Vector3::from(v);
    v / v.norm()
}

/// The spin axis of the satellite (unit, satellite frame).
pub(crate) fn spin_axis(sat: &SatelliteInput) -> Vector3<f64> {
    unit(sat.spin_axis)
}

/// The direction of a pattern's first boom when the request gives none: the satellite axis
/// least aligned with the spin axis, made perpendicular to it.
pub(crate) fn default_first_direction(n: &Vector3<f64>) -> Vector3<f64> {
    let axes = [Vector3::x(), Vector3::y(), Vector3::z()];
    let e = axes
        .iter()
        .min_by(|a, b| a.dot(n).abs().total_cmp(&b.dot(n).abs()))
        .copied()
        .unwrap_or_else(Vector3::x);
    (e - n * n.dot(&e)).normalize()
}

/// The boom frame of a boom along `direction` on a satellite spinning about `n`: columns
/// `x = n` (the spin axis, the request's default `hub.spin_axis`), `y = direction`,
/// `z = x cross y`. An axial boom (`direction` along `n`, validation allows round-off only):
/// `y = +-n`, `x` the default first direction normal to `n`, `z = x cross y`.
pub(super) fn frame(n: &Vector3<f64>, direction: &Vector3<f64>) -> Matrix3<f64> {
    let along = n.dot(direction);
    if (direction - n * along).norm() < 0.5 * direction.norm() {
        let y = n * along.signum();
        let x = default_first_direction(n);
        return Matrix3::from_columns(&[x, y, x.cross(&y)]);
    }
    // The direction made exactly perpendicular (validation allows round-off only).
    let d = (direction - n * along).normalize();
    Matrix3::from_columns(&[*n, d, n.cross(&d)])
}

/// The spin axis in a boom's frame as its clamped request gives it: `x` for a radial boom,
/// `+-y` for an axial one (docs/theory.md section 4.8).
pub(super) fn clamped_axis(layout: &Layout, b: usize) -> [f64; 3] {
    let a = layout.axis_in_boom[b];
    if a.y.abs() > 0.5 {
        [0.0, a.y.signum(), 0.0]
    } else {
        [1.0, 0.0, 0.0]
    }
}

/// The booms of a validated satellite, in order.
pub(crate) fn booms(req: &AnalysisRequest, sat: &SatelliteInput) -> Vec<BoomOnHub> {
    let n = spin_axis(sat);
    let mut base = req.clone();
    base.satellite = None;
    base.hub = HubInput::default();
    let mut out = Vec::new();
    if let Some(list) = &sat.booms {
        for b in list {
            let mut r = base.clone();
            if let Some(x) = &b.boom {
                r.boom = x.clone();
            }
            if let Some(x) = &b.material {
                r.material = x.clone();
            }
            if let Some(x) = &b.tip_load {
                r.tip_load = x.clone();
            }
            if let Some(x) = &b.expansion {
                r.model.expansion = x.clone();
            }
            if let Some(x) = &b.elements {
                r.model.elements = x.clone();
            }
            let d = unit(b.direction);
            out.push(BoomOnHub {
                request: r,
                mount: BoomMount {
                    root_m: Vector3::from(b.root_m),
                    frame: frame(&n, &d),
                },
            });
        }
    } else if let Some(p) = &sat.boom_pattern {
        let d0 = p
            .first_direction
            .map(unit)
            .unwrap_or_else(|| default_first_direction(&n));
        let d0 = (d0 - n * n.dot(&d0)).normalize();
        let t = n.cross(&d0);
        for k in 0..p.count {
            let phi = 2.0 * PI * k as f64 / p.count as f64;
            let d = d0 * phi.cos() + t * phi.sin();
            out.push(BoomOnHub {
                request: base.clone(),
                mount: BoomMount {
                    root_m: d * p.radius_m,
                    frame: frame(&n, &d),
                },
            });
        }
    }
    out
}

/// The hub's mass properties about the satellite frame's origin.
pub(crate) fn hub_properties(sat: &SatelliteInput) -> MassProperties {
    let j = Matrix3::from_fn(|i, k| sat.hub.inertia_kg_m2[i][k]);
    // Symmetrized: validation allows round-off asymmetry only.
    let j = (j + j.transpose()) / 2.0;
    MassProperties::from_inertia(sat.hub.mass_kg, Vector3::from(sat.hub.centre_of_mass_m), j)
}

/// A boom's rigid mass properties about its root (boom frame), tip body included, without
/// building its model.
pub(super) fn boom_rigid_properties(r: &AnalysisRequest) -> MassProperties {
    let spec = model_spec(r);
    let mut p = boom_properties_of_spec(&spec);
    if let Some(t) = tip_body(r, p.mass_kg) {
        p = p.plus(&MassProperties::of_tip(
            &t,
            Vector3::new(0.0, spec.length_m, 0.0),
        ));
    }
    p
}

/// The layout of the undeformed satellite (centre of mass, principal axes, each boom's base
/// radius): the principal-axis and radial checks of validation.
pub(crate) fn layout(sat: &SatelliteInput, booms: &[BoomOnHub]) -> Result<Layout, SatelliteError> {
    let parts: Vec<(MassProperties, BoomMount)> = booms
        .iter()
        .map(|b| (boom_rigid_properties(&b.request), b.mount))
        .collect();
    Layout::new(&hub_properties(sat), &parts, &spin_axis(sat))
}

/// The request of boom `b` clamped to the hub at its mount: base radius from the satellite's
/// spin axis, the spin axis in its frame (`x`). What the prescribed-spin analysis computes.
pub(crate) fn clamped_request(boom: &BoomOnHub, layout: &Layout, b: usize) -> AnalysisRequest {
    let mut r = boom.request.clone();
    r.hub = HubInput {
        base_radius_m: Some(layout.base_radius_m[b]),
        base_radius_ratio: None,
        spin_axis: clamped_axis(layout, b),
    };
    r
}

/// The request the rest of the result is computed for: itself without a satellite, or the
/// first boom clamped at its mount.
pub(crate) fn primary_request(req: &AnalysisRequest) -> Result<AnalysisRequest, RunError> {
    let Some(sat) = &req.satellite else {
        return Ok(req.clone());
    };
    let booms = booms(req, sat);
    let layout = layout(sat, &booms).map_err(model_error)?;
    let first = booms
        .first()
        .ok_or_else(|| model_error(SatelliteError::UnusedKind { kind: 0 }))?;
    Ok(clamped_request(first, &layout, 0))
}

pub(super) fn model_error(e: SatelliteError) -> RunError {
    match e {
        SatelliteError::Eigen(e) => e.into(),
        e => RunError::Satellite(e),
    }
}

/// Indices of the distinct booms (equal requests at equal base radii share a component) and
/// each boom's kind.
pub(super) fn kinds(booms: &[BoomOnHub], layout: &Layout) -> (Vec<usize>, Vec<usize>) {
    let mut first_of_kind: Vec<usize> = Vec::new();
    let mut kind_of = Vec::with_capacity(booms.len());
    for (b, boom) in booms.iter().enumerate() {
        let r0 = layout.base_radius_m[b];
        let same = first_of_kind.iter().position(|&f| {
            booms[f].request == boom.request
                && (layout.base_radius_m[f] - r0).abs() <= 1e-12 * r0.abs().max(1.0)
                && clamped_axis(layout, f) == clamped_axis(layout, b)
        });
        match same {
            Some(k) => kind_of.push(k),
            None => {
                kind_of.push(first_of_kind.len());
                first_of_kind.push(b);
            }
        }
    }
    (first_of_kind, kind_of)
}

pub(super) fn whirl_name(w: Whirl) -> HubWhirl {
    match w {
        Whirl::Forward => HubWhirl::Forward,
        Whirl::Backward => HubWhirl::Backward,
        Whirl::Undefined => HubWhirl::Undefined,
    }
}

pub(super) fn hz(w_rad_s: f64) -> f64 {
    w_rad_s / (2.0 * PI)
}

pub(super) fn rigid_root(
    m: &SatelliteMode,
    spin_rad_s: f64,
    hub_share: f64,
    hybrid: bool,
) -> RigidRootResult {
    let w = whirl(&m.vector, m.lambda);
    RigidRootResult {
        frequency_hz: hz(m.lambda.im.abs()),
        real_part_rad_s: m.lambda.re,
        rigid_share: m.rigid_share,
        hub_share,
        hybrid,
        whirl: whirl_name(w),
        inertial_frequency_hz: inertial_frequency(m.lambda.im, spin_rad_s, w).map(hz),
        error_estimate: None,
    }
}
