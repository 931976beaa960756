//! The `satellite` of a request: its fields' ranges, the hub's inertia (symmetric, positive
//! definite, physically possible), the booms' mounts, every boom's own model checked as a
//! clamped request at its mount, and the layout (the spin axis a principal axis of the whole
//! satellite, every boom radial) exactly as the run computes it.

use super::ranges::*;
use super::{check_fields, check_size, physics, Checker, FieldError, Limits};
use crate::analysis::request::{AnalysisRequest, HubInput, SatelliteBoomInput, SatelliteInput};
use crate::analysis::satellite::{booms, clamped_request, layout, spin_axis};
use crate::solver::satellite::SatelliteError;
use nalgebra::{Matrix3, SymmetricEigen, Vector3};

/// Most booms on one satellite: the coupled model's dense problem grows with the cube of the
/// booms' coordinates (docs/satellite.md section 9).
pub const MAX_BOOMS: usize = 16;
/// Asymmetry of the inertia tensor accepted as round-off: `|J_ik - J_ki| <= 1e-9 max |J|`.
pub const INERTIA_SYMMETRY_TOLERANCE: f64 = 1e-9;
/// The principal moments' triangle inequality `I_a <= I_b + I_c` holds for every body; a
/// tensor violating it by more than this fraction of the largest moment is not a body's.
pub const INERTIA_TRIANGLE_TOLERANCE: f64 = 1e-9;
/// A boom direction's component along the spin axis accepted as round-off (relative to its
/// length): the model needs booms normal to the axis (docs/satellite.md section 1), or, one
/// by one, along it (an axial boom: [`MAX_BOOM_TRANSVERSE_COMPONENT`]).
pub const MAX_BOOM_AXIAL_COMPONENT: f64 = 1e-9;
/// A boom direction's component normal to the spin axis accepted as round-off for an axial
/// boom (`booms[]` only: its root on the axis, docs/theory.md section 4.8).
pub const MAX_BOOM_TRANSVERSE_COMPONENT: f64 = 1e-9;

/// The single-field checks of a satellite (called with the request's other fields).
pub(super) fn check_satellite_fields(c: &mut Checker, req: &AnalysisRequest) {
    let Some(sat) = &req.satellite else {
        return;
    };
    if req.hub != HubInput::default() {
        c.fail(
            "/hub",
            "with a satellite each boom's mount gives its base radius and spin axis: leave \
             `hub` out (satellite.booms[].root_m and satellite.spin_axis)"
                .to_string(),
        );
    }
    c.check("/satellite/hub/mass_kg", sat.hub.mass_kg, &HUB_MASS);
    for (i, v) in sat.hub.centre_of_mass_m.iter().enumerate() {
        c.check(
            &format!("/satellite/hub/centre_of_mass_m/{i}"),
            *v,
            &SATELLITE_POSITION,
        );
    }
    for (i, row) in sat.hub.inertia_kg_m2.iter().enumerate() {
        for (k, v) in row.iter().enumerate() {
            c.check(
                &format!("/satellite/hub/inertia_kg_m2/{i}/{k}"),
                *v,
                &HUB_INERTIA,
            );
        }
    }
    check_direction(c, "/satellite/spin_axis", sat.spin_axis, None);
    let n = c.is_clean().then(|| spin_axis(sat));
    match (&sat.booms, &sat.boom_pattern) {
        (Some(_), Some(_)) | (None, None) => c.fail(
            "/satellite",
            "give either `booms` (one by one) or `boom_pattern` (N equal booms), exactly one"
                .to_string(),
        ),
        (Some(list), None) => {
            c.count("/satellite/booms", list.len(), 1, MAX_BOOMS);
            for (b, boom) in list.iter().enumerate() {
                for (i, v) in boom.root_m.iter().enumerate() {
                    c.check(
                        &format!("/satellite/booms/{b}/root_m/{i}"),
                        *v,
                        &SATELLITE_POSITION,
                    );
                }
                check_direction(
                    c,
                    &format!("/satellite/booms/{b}/direction"),
                    boom.direction,
                    n.as_ref().map(|n| (n, true)),
                );
            }
        }
        (None, Some(p)) => {
            c.count("/satellite/boom_pattern/count", p.count, 1, MAX_BOOMS);
            c.check("/satellite/boom_pattern/radius_m", p.radius_m, &BOOM_RADIUS);
            if let Some(d) = p.first_direction {
                check_direction(
                    c,
                    "/satellite/boom_pattern/first_direction",
                    d,
                    n.as_ref().map(|n| (n, false)),
                );
            }
        }
    }
    if let Some(d) = &sat.damping {
        let rayleigh = d.rayleigh_mass_per_s.is_some() || d.rayleigh_stiffness_s.is_some();
        match (d.modal_ratio, rayleigh) {
            (Some(_), true) | (None, false) => c.fail(
                "/satellite/damping",
                "give either `modal_ratio` or the Rayleigh coefficients \
                 (rayleigh_mass_per_s, rayleigh_stiffness_s), exactly one kind"
                    .to_string(),
            ),
            (Some(z), false) => c.check("/satellite/damping/modal_ratio", z, &MODAL_DAMPING),
            (None, true) => {
                if let Some(a) = d.rayleigh_mass_per_s {
                    c.check("/satellite/damping/rayleigh_mass_per_s", a, &RAYLEIGH_MASS);
                }
                if let Some(b) = d.rayleigh_stiffness_s {
                    c.check(
                        "/satellite/damping/rayleigh_stiffness_s",
                        b,
                        &RAYLEIGH_STIFFNESS,
                    );
                }
            }
        }
    }
    if c.is_clean() {
        check_inertia(c, sat);
    }
}

/// A direction: components in range, non-zero, and (given the spin axis) perpendicular to it.
fn check_direction(
    c: &mut Checker,
    pointer: &str,
    v: [f64; 3],
    axis: Option<(&Vector3<f64>, bool)>,
) {
    let before = c.errors.len();
    for (i, x) in v.iter().enumerate() {
        c.check(&format!("{pointer}/{i}"), *x, &AXIS_COMPONENT);
    }
    if c.errors.len() > before {
        return;
    }
    let d = Vector3::from(v);
    let norm = d.norm();
    if norm < MIN_AXIS_NORM {
        c.fail(
            pointer,
            format!(
                "must be a non-zero vector (its length {norm:?} is below {MIN_AXIS_NORM:?}; it \
                 is normalized)"
            ),
        );
    } else if let Some((n, axial_allowed)) = axis {
        let along = d.dot(n).abs() / norm;
        let across = (d - n * d.dot(n)).norm() / norm;
        let axial = axial_allowed && across <= MAX_BOOM_TRANSVERSE_COMPONENT;
        if along > MAX_BOOM_AXIAL_COMPONENT && !axial {
            let or_along = if axial_allowed {
                format!(
                    ", or along it (an axial boom: its component normal to the axis {across:.3e}, \
                     allowed <= {MAX_BOOM_TRANSVERSE_COMPONENT:e})"
                )
            } else {
                String::new()
            };
            c.fail(
                pointer,
                format!(
                    "must be perpendicular to the spin axis{or_along}: its component along it is \
                     {along:.3e} of its length, allowed <= {MAX_BOOM_AXIAL_COMPONENT:e} (a boom \
                     inclined to the axis is bent by its own centrifugal load: the undeformed \
                     satellite is not an equilibrium)"
                ),
            );
        }
    }
}

/// The hub's inertia tensor: symmetric, positive definite, a body's (triangle inequality).
fn check_inertia(c: &mut Checker, sat: &SatelliteInput) {
    let p = "/satellite/hub/inertia_kg_m2";
    let j = Matrix3::from_fn(|i, k| sat.hub.inertia_kg_m2[i][k]);
    let scale = j.amax();
    let asym = (j - j.transpose()).amax();
    if asym > INERTIA_SYMMETRY_TOLERANCE * scale {
        c.fail(
            p,
            format!(
                "must be symmetric: the largest |J_ik - J_ki| is {asym:e} kg m^2, allowed \
                 {INERTIA_SYMMETRY_TOLERANCE:e} of the largest component ({scale:e})"
            ),
        );
        return;
    }
    let e = SymmetricEigen::new((j + j.transpose()) / 2.0).eigenvalues;
    let (lo, hi) = (e.min(), e.max());
    // Also false for NaN (which the component ranges exclude anyway).
    if lo.is_nan() || lo <= 0.0 {
        c.fail(
            p,
            format!(
                "must be positive definite: its principal moments are {:?}, {:?}, {:?} kg m^2 \
                 (every rigid body of finite size has three positive ones)",
                e[0], e[1], e[2]
            ),
        );
        return;
    }
    for a in 0..3 {
        let others = e.sum() - e[a];
        if e[a] > others + INERTIA_TRIANGLE_TOLERANCE * hi {
            c.fail(
                p,
                format!(
                    "is not a body's: the principal moment {:?} kg m^2 exceeds the sum of the \
                     other two ({others:?}); for every body I_a <= I_b + I_c",
                    e[a]
                ),
            );
            return;
        }
    }
}

/// Every boom's own model as a clamped request at its mount, and the layout (after the
/// field checks passed).
pub(super) fn check_layout(c: &mut Checker, req: &AnalysisRequest, limits: &Limits) {
    let Some(sat) = &req.satellite else {
        return;
    };
    let mounted = booms(req, sat);
    // Each boom's own fields (where it overrides the request's), as a request of its own.
    if let Some(list) = &sat.booms {
        for (b, (boom, input)) in mounted.iter().zip(list).enumerate() {
            let overrides = input.boom.is_some()
                || input.material.is_some()
                || input.tip_load.is_some()
                || input.expansion.is_some()
                || input.elements.is_some();
            if !overrides {
                continue;
            }
            let mut own = Checker::new();
            check_fields(&mut own, &boom.request, limits);
            if own.is_clean() {
                check_size(&mut own, &boom.request, limits);
            }
            for e in own.errors {
                c.errors.push(boom_error(e, b, Some(input)));
            }
        }
    }
    if !c.is_clean() {
        return;
    }
    let layout = match layout(sat, &mounted) {
        Ok(l) => l,
        Err(SatelliteError::NotPrincipal { defect }) => {
            c.fail(
                "/satellite/spin_axis",
                format!(
                    "must be a principal axis of the whole undeformed satellite (hub and booms): \
                     |J n - (n.J n) n| / |J| = {defect:.3e}, allowed {:e} (a steady spin about \
                     any other axis is not an equilibrium; align the axis, or place the booms \
                     and the hub's centre of mass symmetrically)",
                    crate::solver::satellite::PRINCIPAL_AXIS_TOLERANCE
                ),
            );
            return;
        }
        Err(SatelliteError::NotRadial { boom, defect_m }) => {
            let pointer = if sat.booms.is_some() {
                format!("/satellite/booms/{boom}/root_m")
            } else {
                "/satellite/boom_pattern".to_string()
            };
            c.fail(
                &pointer,
                format!(
                    "boom {boom} must point radially away from the spin axis through the \
                     satellite's centre of mass, or (along the axis) have its root on that axis: \
                     its root is {defect_m:.3e} m off the radial line along its direction, or off \
                     the axis (its centrifugal load would bend the undeformed boom)"
                ),
            );
            return;
        }
        Err(e) => {
            c.fail("/satellite", e.to_string());
            return;
        }
    };
    // Each boom clamped at its base radius: the physical limits that depend on the radius
    // (the centrifugal strain at the root) and the boom's own.
    for (b, boom) in mounted.iter().enumerate() {
        let clamped = clamped_request(boom, &layout, b);
        let mut own = Checker::new();
        check_fields(&mut own, &clamped, limits);
        if own.is_clean() {
            physics::check(&mut own, &clamped);
        }
        let input = sat.booms.as_ref().and_then(|l| l.get(b));
        for e in own.errors {
            let e = boom_error(e, b, input);
            if !c.errors.contains(&e) {
                c.errors.push(e);
            }
        }
    }
}

/// A boom's own problem, its pointer moved to where the request says it
/// (`/satellite/booms/b/...` for what the boom overrides; its mount for the hub the layout
/// gave it) and the message naming the boom.
fn boom_error(e: FieldError, b: usize, input: Option<&SatelliteBoomInput>) -> FieldError {
    let base = format!("/satellite/booms/{b}");
    let own = |from: &str, to: &str, given: bool| -> Option<String> {
        let rest = e.pointer.strip_prefix(from)?;
        given.then(|| format!("{base}{to}{rest}"))
    };
    let moved = input.and_then(|i| {
        own("/boom", "/boom", i.boom.is_some())
            .or_else(|| own("/material", "/material", i.material.is_some()))
            .or_else(|| own("/tip_load", "/tip_load", i.tip_load.is_some()))
            .or_else(|| own("/model/expansion", "/expansion", i.expansion.is_some()))
            .or_else(|| own("/model/elements", "/elements", i.elements.is_some()))
    });
    let pointer = match (moved, e.pointer.starts_with("/hub"), input) {
        (Some(p), _, _) => p,
        (None, true, Some(_)) => format!("{base}/root_m"),
        (None, true, None) => "/satellite/boom_pattern/radius_m".to_string(),
        (None, false, _) => e.pointer,
    };
    FieldError {
        pointer,
        message: format!("boom {b}: {}", e.message),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::request::{cubesat_preset, SatelliteBoomInput};
    use crate::analysis::validate::validate;

    fn pointers(req: &AnalysisRequest) -> Vec<String> {
        match validate(req, &Limits::default()) {
            Ok(()) => Vec::new(),
            Err(errors) => errors.into_iter().map(|e| e.pointer).collect(),
        }
    }

    fn sat(req: &mut AnalysisRequest) -> &mut SatelliteInput {
        req.satellite.as_mut().expect("satellite")
    }

    /// Two booms along +-x given one by one, roots `across_m` off the radial line along z.
    fn two_booms(across_m: f64) -> AnalysisRequest {
        let mut r = cubesat_preset();
        let boom = |s: f64| SatelliteBoomInput {
            root_m: [0.05 * s, 0.0, across_m * s],
            direction: [s, 0.0, 0.0],
            boom: None,
            material: None,
            tip_load: None,
            expansion: None,
            elements: None,
        };
        let s = sat(&mut r);
        s.boom_pattern = None;
        s.booms = Some(vec![boom(1.0), boom(-1.0)]);
        r
    }

    #[test]
    fn the_cubesat_and_its_explicit_twin_are_valid() {
        assert_eq!(pointers(&cubesat_preset()), Vec::<String>::new());
        assert_eq!(pointers(&two_booms(0.0)), Vec::<String>::new());
    }

    #[test]
    fn the_hub_inertia_must_be_symmetric_positive_definite_and_a_bodys() {
        let p = "/satellite/hub/inertia_kg_m2".to_string();
        let mut r = cubesat_preset();
        sat(&mut r).hub.inertia_kg_m2[0][1] = 0.01;
        assert_eq!(pointers(&r), vec![p.clone()], "asymmetric");
        let mut r = cubesat_preset();
        sat(&mut r).hub.inertia_kg_m2[2][2] = -0.001;
        assert_eq!(pointers(&r), vec![p.clone()], "indefinite");
        let mut r = cubesat_preset();
        // 0.1 > 0.04 + 0.04: no body has these principal moments.
        sat(&mut r).hub.inertia_kg_m2 = [[0.04, 0.0, 0.0], [0.0, 0.04, 0.0], [0.0, 0.0, 0.1]];
        assert_eq!(pointers(&r), vec![p], "triangle inequality");
        let mut r = cubesat_preset();
        sat(&mut r).hub.mass_kg = 0.0;
        assert_eq!(pointers(&r), vec!["/satellite/hub/mass_kg".to_string()]);
    }

    #[test]
    fn the_spin_axis_must_be_principal_and_the_booms_radial_and_normal_to_it() {
        let mut r = cubesat_preset();
        // The hub's centre off both the axis and the booms' line: a product of inertia.
        sat(&mut r).hub.centre_of_mass_m = [0.02, 0.02, 0.0];
        assert_eq!(pointers(&r), vec!["/satellite/spin_axis".to_string()]);
        // Roots 3 cm off the radial line (symmetric, so the axis stays principal).
        assert_eq!(
            pointers(&two_booms(0.03)),
            vec!["/satellite/booms/0/root_m".to_string()]
        );
        let mut r = two_booms(0.0);
        sat(&mut r).booms.as_mut().expect("booms")[1].direction = [-1.0, 0.1, 0.0];
        assert_eq!(
            pointers(&r),
            vec!["/satellite/booms/1/direction".to_string()]
        );
        let mut r = cubesat_preset();
        sat(&mut r).spin_axis = [0.0, 0.0, 0.0];
        assert_eq!(pointers(&r), vec!["/satellite/spin_axis".to_string()]);
    }

    /// A boom along the spin axis (an axial boom) is accepted with its root on the axis
    /// through the centre of mass; off the axis, or inclined to it, it is refused.
    #[test]
    fn an_axial_boom_is_accepted_with_its_root_on_the_spin_axis() {
        let with_axial = |roots_m: &[[f64; 3]], direction: [f64; 3]| {
            let mut r = two_booms(0.0);
            let s = sat(&mut r);
            assert_eq!(s.spin_axis, [0.0, 1.0, 0.0]);
            for root_m in roots_m {
                let mut axial = s.booms.as_ref().expect("booms")[0].clone();
                (axial.root_m, axial.direction) = (*root_m, direction);
                s.booms.as_mut().expect("booms").push(axial);
            }
            r
        };
        assert_eq!(
            pointers(&with_axial(&[[0.0, 0.17, 0.0]], [0.0, 1.0, 0.0])),
            Vec::<String>::new()
        );
        assert_eq!(
            pointers(&with_axial(&[[0.0, -0.17, 0.0]], [0.0, -2.0, 0.0])),
            Vec::<String>::new()
        );
        // Off the axis (a pair, so that the spin axis stays principal: one alone is refused
        // there first, its mass off the axis making a product of inertia).
        assert_eq!(
            pointers(&with_axial(
                &[[0.01, 0.17, 0.0], [-0.01, 0.17, 0.0]],
                [0.0, 1.0, 0.0]
            )),
            vec!["/satellite/booms/2/root_m".to_string()]
        );
        assert_eq!(
            pointers(&with_axial(&[[0.0, 0.17, 0.0]], [0.1, 1.0, 0.0])),
            vec!["/satellite/booms/2/direction".to_string()]
        );
    }

    #[test]
    fn booms_are_given_one_way_and_their_own_fields_are_named_where_given() {
        let mut r = two_booms(0.0);
        sat(&mut r).boom_pattern = cubesat_preset().satellite.and_then(|s| s.boom_pattern);
        assert_eq!(pointers(&r), vec!["/satellite".to_string()]);
        let mut r = cubesat_preset();
        sat(&mut r).boom_pattern.as_mut().expect("pattern").count = MAX_BOOMS + 1;
        assert_eq!(
            pointers(&r),
            vec!["/satellite/boom_pattern/count".to_string()]
        );
        let mut r = two_booms(0.0);
        let mut own = r.boom.clone();
        own.length_m = -1.0;
        sat(&mut r).booms.as_mut().expect("booms")[1].boom = Some(own);
        assert_eq!(
            pointers(&r),
            vec!["/satellite/booms/1/boom/length_m".to_string()]
        );
        let mut r = cubesat_preset();
        r.hub.base_radius_m = Some(0.1);
        assert_eq!(pointers(&r), vec!["/hub".to_string()]);
        let mut r = cubesat_preset();
        sat(&mut r)
            .damping
            .as_mut()
            .expect("damping")
            .rayleigh_mass_per_s = Some(0.1);
        assert_eq!(pointers(&r), vec!["/satellite/damping".to_string()]);
        let mut r = cubesat_preset();
        sat(&mut r).damping.as_mut().expect("damping").modal_ratio = Some(1.5);
        assert_eq!(
            pointers(&r),
            vec!["/satellite/damping/modal_ratio".to_string()]
        );
    }

    #[test]
    fn a_request_without_a_satellite_serializes_as_before() {
        let json = serde_json::to_value(crate::analysis::paper_preset()).expect("json");
        assert!(json.get("satellite").is_none());
        // `null` for a boom's tip load is "none", absent is "the request's".
        let text = r#"{"root_m":[0.05,0,0],"direction":[1,0,0],"tip_load":null}"#;
        let b: SatelliteBoomInput = serde_json::from_str(text).expect("boom");
        assert_eq!(b.tip_load, Some(None));
        let back = serde_json::to_string(&b).expect("json");
        assert!(back.contains("\"tip_load\":null"), "{back}");
        let b: SatelliteBoomInput =
            serde_json::from_str(r#"{"root_m":[0.05,0,0],"direction":[1,0,0]}"#).expect("boom");
        assert_eq!(b.tip_load, None);
    }
}
