//! Limits that involve several fields: what makes a request physically meaningless (a boom
//! shorter than its section) or numerically out of reach (elements too long for the wall,
//! an expansion basis that cannot be trusted). Each bound states its evidence.

use super::Checker;
use crate::analysis::plan::model_spec;
use crate::analysis::request::{AnalysisRequest, GradingInput, SectionInput};
use crate::solver::discretization::expansion::SectionBasis;
use crate::solver::discretization::section::QuadratureDensity;

/// A boom at least this many times as long as its section's largest dimension (from the
/// centroid): below it the "beam" is a ring and its clamped boundary layers are the whole
/// structure.
pub const MIN_SLENDERNESS: f64 = 2.0;
/// At most this slenderness: beyond it the bending and section stiffnesses differ by more
/// than double precision can factor.
pub const MAX_SLENDERNESS: f64 = 1e5;
/// Longest element at most this many times the section's thinnest dimension (wall
/// thickness): the factorization of `K(Omega)` loses positive definiteness from about 4e4
/// (the paper's tape, TE 6: a 40 m boom on 10 root-graded B4, longest element 7.6 m, failed;
/// 3.5 m elements solved; docs/reliability.md).
pub const MAX_ELEMENT_ASPECT: f64 = 2e4;
/// Wall thickness to mid-surface radius, smallest and largest: below 1e-5 no expansion order
/// above 4 is reliable on the arc; at 0.9 the "thin" wall fills the circle.
pub const WALL_RATIO: (f64, f64) = (1e-5, 0.9);
/// Width to height of a solid rectangle, smallest and largest.
pub const RECTANGLE_ASPECT: (f64, f64) = (1e-3, 1e3);
/// Tip mass at most this many times the boom's (as `TIP_MASS_RATIO`).
pub const MAX_TIP_MASS_RATIO: f64 = 1e4;
/// Largest centrifugal strain at the root, `rho Omega^2 [r0 L + L^2/2 + omega L (r0 + L)] / E`
/// at the top spin rate (an axial boom: `rho Omega^2 d^2 / E`, `d` the section's largest
/// distance from the axis, plus the bending by an off-axis tip body): the model is linear elasticity about the undeformed boom, which a
/// boom stretched by more than 1 % is not (random requests beyond it made `K(Omega)` so
/// indefinite that no shift found its lowest modes; docs/reliability.md).
pub const MAX_CENTRIFUGAL_STRAIN: f64 = 1e-2;

/// The physical and numerical checks (run after every field is in its range).
pub(super) fn check(c: &mut Checker, req: &AnalysisRequest) {
    let spec = model_spec(req);
    let quad = spec
        .section
        .quadrature(QuadratureDensity::for_order(spec.order));
    let props = quad.properties();
    let thinnest = spec.section.thinnest_dimension_m();
    let slenderness = spec.length_m / props.max_distance_m;
    if !(MIN_SLENDERNESS..=MAX_SLENDERNESS).contains(&slenderness) {
        c.fail(
            "/boom/length_m",
            format!(
                "the boom is {slenderness:.3} times as long as its section's largest dimension \
                 ({:.4} m from the centroid): allowed {MIN_SLENDERNESS}..{MAX_SLENDERNESS:.0}",
                props.max_distance_m
            ),
        );
    }
    check_elements(c, req, thinnest);
    if let Err(e) = SectionBasis::new(spec.order, &quad) {
        let best = (1..spec.order).rev().find(|&n| {
            let q = spec.section.quadrature(QuadratureDensity::for_order(n));
            SectionBasis::new(n, &q).is_ok()
        });
        c.fail(
            "/model/expansion/order",
            match best {
                Some(n) => format!("{e}; on this section order {n} is the highest reliable one"),
                None => format!("{e}; no order is reliable on this section"),
            },
        );
    }
    let boom_mass = props.area_m2 * spec.length_m * spec.material.density_kg_m3;
    check_tip_ratio(c, req, boom_mass);
    check_strain(c, req, boom_mass, &SectionStrainInputs::of(&props));
}

/// The centrifugal strain at the root at the top spin rate against
/// [`MAX_CENTRIFUGAL_STRAIN`]: the axial pull (the tip body's as a point mass at the tip
/// section) and the bending by the tip body's pull about its lever, the offset of its centre
/// from the boom axis (`tip_load.offset_m`'s x and z), at the section's fibre farthest from
/// the centroid and about its least principal second moment.
///
/// Why the bending (found by tests/validation_request_ranges.rs, docs/reliability.md
/// section 25): a 0.2 m open arc of 0.12 mm radius, 136 m from the axis, with a tip body of
/// five boom masses 0.23 m off its axis, passed at an axial strain of 6.4e-4 at its top rate
/// of 5.4 rad/s, but the body's pull about that lever strains the wall by 0.37 already at
/// 1 rad/s (10.7 at the top rate; the limit allows that request 0.16 rad/s). Measured on that
/// request: 45 divergence speeds between 0.080 and 1.01 rad/s in the first minute, `K(Omega)`
/// so indefinite that the shift ladder went to -4.1e9 rad^2/s^2 at 0.98 rad/s (its lowest
/// eigenvalue about -4.0e9), and the refinement's solves (up to 48 modes) on a cluster (the
/// inverted pencil's top 56 Ritz values within a factor 1.41 of each other at 1.01 rad/s):
/// block Lanczos cannot converge on it within its space, it failed on 116 solves from
/// 0.21 rad/s on, and each dense fallback (1.4 s at its 1509 DOFs) took the request to
/// minutes. Such a boom is outside the linear model about the undeformed boom whatever the
/// solver.
fn check_strain(
    c: &mut Checker,
    req: &AnalysisRequest,
    boom_mass_kg: f64,
    props: &SectionStrainInputs,
) {
    let omega = req.spin.rates().iter().copied().fold(0.0f64, f64::max);
    let l = req.boom.length_m;
    let r0 = crate::analysis::plan::base_radius_m(req);
    let tip = crate::analysis::plan::tip_body(req, boom_mass_kg);
    let tip_mass = tip.as_ref().map_or(0.0, |b| b.mass_kg);
    let rho = req.material.density_kg_m3;
    let e = req.material.youngs_modulus_pa;
    // `1 - n_y^2`: 1 for a radial boom, 0 for an axial one (the only two the hub check
    // accepts), whose points are all on the axis: no pull along it.
    let a = req.hub.spin_axis;
    let norm2 = a.iter().map(|v| v * v).sum::<f64>();
    let radial = if norm2 > 0.0 {
        1.0 - a[1] * a[1] / norm2
    } else {
        1.0
    };
    let pull = radial
        * (rho * omega * omega * (r0 * l + 0.5 * l * l)
            + tip_mass / boom_mass_kg * rho * omega * omega * l * (r0 + l));
    // The tip body's pull `m Omega^2 (r0 + L + c_y)` about its lever `sqrt(c_x^2 + c_z^2)`;
    // on an axial boom its centrifugal force `m Omega^2 sqrt(c_x^2 + c_z^2)` about the arm
    // `L + c_y` from the root: the same moment with `r0 + L + c_y` for `L + c_y`.
    let bending_stress_pa = tip.as_ref().map_or(0.0, |b| {
        let radius_m = (radial * r0 + l + b.centre_m.y).max(0.0);
        let lever_m = b.centre_m.x.hypot(b.centre_m.z);
        let moment_n_m = b.mass_kg * omega * omega * radius_m * lever_m;
        if moment_n_m == 0.0 {
            0.0
        } else if props.least_second_moment_m4 > 0.0 {
            moment_n_m * props.max_distance_m / props.least_second_moment_m4
        } else {
            f64::INFINITY
        }
    });
    // An axial boom's own load is in its sections' planes: `rho Omega^2 d^2 / E` at the
    // fibre farthest from the axis (the order of a spinning disc's hoop strain).
    let section_plane = (1.0 - radial) * rho * omega * omega * props.max_distance_m.powi(2);
    let axial = (pull + section_plane) / e;
    let strain = axial + bending_stress_pa / e;
    if strain > MAX_CENTRIFUGAL_STRAIN {
        // Both parts grow with Omega^2.
        let allowed = omega * (MAX_CENTRIFUGAL_STRAIN / strain).sqrt();
        let bending = if bending_stress_pa > 0.0 {
            format!(
                " ({axial:.3e} axial, {:.3e} from the tip body's pull about its {:.4e} m offset \
                 from the boom axis, /tip_load/offset_m)",
                bending_stress_pa / e,
                tip.as_ref()
                    .map_or(0.0, |b| b.centre_m.x.hypot(b.centre_m.z))
            )
        } else {
            String::new()
        };
        c.fail(
            "/spin",
            format!(
                "at {omega:?} rad/s the centrifugal strain at the root would be {strain:.3e}\
                 {bending}, more than the linear model's {MAX_CENTRIFUGAL_STRAIN:?}: spin this \
                 boom at most about {allowed:.4e} rad/s (or stiffen or shorten it)"
            ),
        );
    }
}

/// What [`check_strain`] needs of the section.
struct SectionStrainInputs {
    /// The least principal second moment of area [m^4].
    least_second_moment_m4: f64,
    /// The fibre farthest from the centroid [m].
    max_distance_m: f64,
}

impl SectionStrainInputs {
    fn of(p: &crate::solver::discretization::section::SectionProperties) -> Self {
        let (a, b, ab) = (
            p.second_moment_x_m4,
            p.second_moment_z_m4,
            p.product_moment_xz_m4,
        );
        let least = 0.5 * (a + b) - (0.25 * (a - b) * (a - b) + ab * ab).sqrt();
        SectionStrainInputs {
            least_second_moment_m4: least,
            max_distance_m: p.max_distance_m,
        }
    }
}

/// Wall thickness against radius, rectangle aspect (with the field checks: no quadrature).
pub(super) fn check_section(c: &mut Checker, req: &AnalysisRequest) {
    let ratio = |c: &mut Checker, pointer: &str, value: f64, (lo, hi): (f64, f64), what: &str| {
        if !(lo..=hi).contains(&value) {
            c.fail(
                pointer,
                format!("{what} is {value:?}: allowed [{lo:?}, {hi:?}]"),
            );
        }
    };
    match req.boom.section {
        SectionInput::OpenArc {
            radius_m,
            thickness_m,
            ..
        }
        | SectionInput::ClosedTube {
            radius_m,
            thickness_m,
            ..
        } if thickness_m >= radius_m => c.fail(
            "/boom/section/thickness_m",
            format!("{thickness_m:?} must be smaller than radius_m ({radius_m:?})"),
        ),
        SectionInput::OpenArc {
            radius_m,
            thickness_m,
            ..
        }
        | SectionInput::ClosedTube {
            radius_m,
            thickness_m,
            ..
        } => ratio(
            c,
            "/boom/section/thickness_m",
            thickness_m / radius_m,
            WALL_RATIO,
            "the wall thickness to radius ratio",
        ),
        SectionInput::Rectangle {
            width_m, height_m, ..
        } => ratio(
            c,
            "/boom/section/width_m",
            width_m / height_m,
            RECTANGLE_ASPECT,
            "the width to height ratio",
        ),
    }
}

/// The longest element against the thinnest section dimension, with the smallest element
/// count that would do.
fn check_elements(c: &mut Checker, req: &AnalysisRequest, thinnest_m: f64) {
    let length = req.boom.length_m;
    let graded = req.model.elements.grading != GradingInput::Uniform;
    // Root grading: ends at L (e/n)^2, the last element L (2n - 1) / n^2; `ends` grading:
    // its longest (middle) element is 2 L (n - 1) / n^2 for even n and L (2n - 1) / n^2 for
    // odd n, never longer.
    let longest = |n: f64| {
        if graded {
            length * (2.0 * n - 1.0) / (n * n)
        } else {
            length / n
        }
    };
    let n = req.model.elements.count as f64;
    let limit = MAX_ELEMENT_ASPECT * thinnest_m;
    if longest(n) > limit {
        let mut need = n;
        while longest(need) > limit && need < 1e7 {
            need = (need * 1.25).ceil();
        }
        c.fail(
            "/model/elements/count",
            format!(
                "the longest element would be {:.4} m, more than {MAX_ELEMENT_ASPECT:.0} times \
                 the section's thinnest dimension ({thinnest_m:?} m), which the factorization \
                 cannot resolve: use about {need:.0} elements or more",
                longest(n)
            ),
        );
    }
}

/// A tip mass given in kg against the boom's mass; the tip box no larger than the boom is
/// long (a sensor at the tip of a boom; a box wider than the boom is long turns the model
/// into a rigid plate on a string, whose matrices differ by more than double precision).
fn check_tip_ratio(c: &mut Checker, req: &AnalysisRequest, boom_mass_kg: f64) {
    let Some(tip) = req.tip_load.as_ref() else {
        return;
    };
    let l = req.boom.length_m;
    for (name, edge) in [
        ("along_y_m", tip.size.along_y_m),
        ("along_x_m", tip.size.along_x_m),
        ("along_z_m", tip.size.along_z_m),
    ] {
        if edge > l {
            c.fail(
                &format!("/tip_load/size/{name}"),
                format!(
                    "{edge:?} m is more than the boom's length ({l:?} m): allowed at most that"
                ),
            );
        }
    }
    let Some(m) = tip.mass_kg else {
        return;
    };
    let ratio = m / boom_mass_kg;
    if ratio > MAX_TIP_MASS_RATIO {
        c.fail(
            "/tip_load/mass_kg",
            format!(
                "{m:?} kg is {ratio:.3e} times the boom's mass ({boom_mass_kg:.4e} kg): allowed \
                 at most {MAX_TIP_MASS_RATIO:.0} times"
            ),
        );
    }
}
