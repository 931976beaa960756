//! Input validation: every problem names its field (a JSON pointer) and the allowed range.
//!
//! Three layers, each run only if the one before found nothing: the field ranges of
//! [`ranges`] (also written into the OpenAPI document, so the schema is the contract), the
//! physical and numerical limits of [`physics`] (slenderness, wall thickness, element length,
//! the expansion basis itself), and the cost limits of [`super::cost`] (memory and work).
//! [`parse`] reads the JSON strictly: one object, objects where the schema has objects.

mod parse;
mod physics;
pub mod ranges;
pub mod satellite;

pub use parse::parse_request;
pub use ranges::{
    FieldRange, MAX_AXIAL_AXIS_COMPONENT, MAX_ORDER, MAX_SPIN_RAD_S, MAX_TRANSVERSE_AXIS_COMPONENT,
    MIN_OPEN_SECTION_TORSION_ORDER,
};

use super::cost::{estimate, Cost};
use super::request::{AnalysisRequest, SectionInput};
use ranges::*;
use serde::Serialize;

/// Largest model the dense reference eigen-solver may be asked for (O(n^3) time, O(n^2) memory).
pub const MAX_DENSE_DOFS: usize = 3000;

/// Size and cost limits; the service makes them configurable.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limits {
    /// Most degrees of freedom of a model.
    pub max_dofs: usize,
    /// Most beam elements.
    pub max_elements: usize,
    /// Most modes per spin point.
    pub max_modes: usize,
    /// Most spin points.
    pub max_spin_points: usize,
    /// Largest estimated peak memory of one job [bytes] (`--workers` such jobs must fit the
    /// machine).
    pub max_job_memory_bytes: f64,
    /// Largest estimated work of one job on the reference machine [s].
    pub max_job_work_s: f64,
    /// Most points of one mode-shape mesh (stations along x points across).
    pub max_mesh_points: usize,
    /// Most mesh points times modes in one set of meshes (the size of one answer).
    pub max_mesh_point_modes: usize,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            max_dofs: 60_000,
            max_elements: 400,
            max_modes: 60,
            max_spin_points: 2001,
            // 2 workers x 4 GiB leave most of a 16-24 GiB lab server free; the largest job
            // these limits accept peaks below it (docs/reliability.md).
            max_job_memory_bytes: 4.0 * 1024.0 * 1024.0 * 1024.0,
            max_job_work_s: 600.0,
            max_mesh_points: 20_000,
            max_mesh_point_modes: 400_000,
        }
    }
}

impl Limits {
    /// No size or cost limit (the field, physical and numerical checks remain).
    pub fn unlimited() -> Limits {
        Limits {
            max_dofs: usize::MAX,
            max_elements: usize::MAX,
            max_modes: usize::MAX,
            max_spin_points: usize::MAX,
            max_job_memory_bytes: f64::INFINITY,
            max_job_work_s: f64::INFINITY,
            max_mesh_points: usize::MAX,
            max_mesh_point_modes: usize::MAX,
        }
    }
}

/// One problem with a request.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FieldError {
    /// JSON pointer to the offending field, e.g. `/boom/section/angle_rad`.
    pub pointer: String,
    /// What is wrong and what is allowed.
    pub message: String,
}

impl std::fmt::Display for FieldError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.pointer, self.message)
    }
}

/// Collects the problems of one request.
pub(crate) struct Checker {
    pub(crate) errors: Vec<FieldError>,
}

impl Checker {
    pub(crate) fn new() -> Checker {
        Checker { errors: Vec::new() }
    }

    pub(crate) fn fail(&mut self, pointer: &str, message: String) {
        self.errors.push(FieldError {
            pointer: pointer.to_string(),
            message,
        });
    }

    /// `v` within `range`; the message states the range and its unit.
    pub(crate) fn check(&mut self, pointer: &str, v: f64, range: &FieldRange) {
        if !range.contains(v) {
            let what = if v.is_finite() {
                format!("{v:?} is out of range")
            } else {
                "must be a finite number".to_string()
            };
            self.fail(pointer, format!("{what}: allowed {}", range.describe()));
        }
    }

    pub(crate) fn count(&mut self, pointer: &str, v: usize, lo: usize, hi: usize) {
        if v < lo || v > hi {
            self.fail(pointer, format!("{v} is out of range: allowed {lo}..={hi}"));
        }
    }

    pub(crate) fn is_clean(&self) -> bool {
        self.errors.is_empty()
    }
}

/// Number of free DOFs a request would produce (clamped root); `None` if it overflows.
pub fn dof_count(req: &AnalysisRequest) -> Option<usize> {
    crate::solver::clamped_dof_count(
        req.model.expansion.order,
        req.model.elements.count,
        super::plan::element_kind(req.model.elements.kind),
    )
}

/// Every problem of a request, or `Ok`. Nothing this accepts may fail later for a reason it
/// could have named.
pub fn validate(req: &AnalysisRequest, limits: &Limits) -> Result<(), Vec<FieldError>> {
    let mut c = Checker::new();
    check_fields(&mut c, req, limits);
    if c.is_clean() {
        check_size(&mut c, req, limits);
    }
    if c.is_clean() {
        physics::check(&mut c, req);
    }
    if c.is_clean() {
        satellite::check_layout(&mut c, req, limits);
    }
    if c.is_clean() {
        check_cost(&mut c, &estimate(req), limits);
    }
    if c.errors.is_empty() {
        Ok(())
    } else {
        Err(c.errors)
    }
}

/// The ranges of a thin wall's fields (open arc and closed tube alike).
fn check_wall(c: &mut Checker, radius_m: f64, thickness_m: f64, rotation_rad: f64) {
    c.check("/boom/section/radius_m", radius_m, &WALL_RADIUS);
    c.check("/boom/section/thickness_m", thickness_m, &WALL_THICKNESS);
    c.check(
        "/boom/section/rotation_rad",
        rotation_rad,
        &SECTION_ROTATION,
    );
}

/// The ranges of single fields.
fn check_fields(c: &mut Checker, req: &AnalysisRequest, limits: &Limits) {
    c.check("/boom/length_m", req.boom.length_m, &BOOM_LENGTH);
    match req.boom.section {
        SectionInput::OpenArc {
            radius_m,
            angle_rad,
            thickness_m,
            rotation_rad,
        } => {
            c.check("/boom/section/angle_rad", angle_rad, &ARC_ANGLE);
            check_wall(c, radius_m, thickness_m, rotation_rad);
        }
        SectionInput::ClosedTube {
            radius_m,
            thickness_m,
            rotation_rad,
        } => check_wall(c, radius_m, thickness_m, rotation_rad),
        SectionInput::Rectangle {
            width_m,
            height_m,
            rotation_rad,
        } => {
            c.check("/boom/section/width_m", width_m, &RECTANGLE_SIDE);
            c.check("/boom/section/height_m", height_m, &RECTANGLE_SIDE);
            c.check(
                "/boom/section/rotation_rad",
                rotation_rad,
                &SECTION_ROTATION,
            );
        }
    }
    let mat = &req.material;
    c.check(
        "/material/youngs_modulus_pa",
        mat.youngs_modulus_pa,
        &YOUNGS_MODULUS,
    );
    c.check("/material/poisson_ratio", mat.poisson_ratio, &POISSON_RATIO);
    c.check("/material/density_kg_m3", mat.density_kg_m3, &DENSITY);
    c.count(
        "/model/expansion/order",
        req.model.expansion.order,
        1,
        MAX_ORDER,
    );
    c.count(
        "/model/elements/count",
        req.model.elements.count,
        1,
        limits.max_elements,
    );
    c.count("/output/modes", req.output.modes, 1, limits.max_modes);
    check_hub(c, req);
    check_spin(c, req, limits);
    check_tip_load(c, req);
    check_output(c, req, limits);
    satellite::check_satellite_fields(c, req);
    if c.is_clean() {
        physics::check_section(c, req);
    }
}

/// The model's size against the DOF limit and the solver choice.
fn check_size(c: &mut Checker, req: &AnalysisRequest, limits: &Limits) {
    let Some(dofs) = dof_count(req) else {
        c.fail(
            "/model",
            "the model would have too many DOFs to count (lower the expansion order or the \
             element count)"
                .to_string(),
        );
        return;
    };
    if req.model.eigen_solver == super::request::EigenSolverChoice::Dense && dofs > MAX_DENSE_DOFS {
        c.fail(
            "/model/eigen_solver",
            format!("`dense` is for small models (at most {MAX_DENSE_DOFS} DOFs; this one has {dofs}); use `auto` or `sparse`"),
        );
    }
    if dofs > limits.max_dofs {
        c.fail("/model", format!("the model would have {dofs} DOFs; the limit is {} (lower the expansion order or the element count)", limits.max_dofs));
    } else if req.output.modes > system_dof_count(req, dofs) {
        let system = system_dof_count(req, dofs);
        let why = if system < dofs {
            format!(
                " ({dofs} DOFs, the end section's {} made rigid with the tip body's 6)",
                dofs + 6 - system
            )
        } else {
            String::new()
        };
        c.fail(
            "/output/modes",
            format!(
                "{} modes asked but the model has only {system} DOFs{why}",
                req.output.modes
            ),
        );
    }
}

/// The DOFs of the system solved: the clamped model's, or with a tip body (a rigid end
/// section) those less the end section's `3 m` plus the body's 6 (found by
/// tests/validation_request_ranges.rs: 27 modes of a 27-DOF model with a tip body gave 24
/// modes without a word).
fn system_dof_count(req: &AnalysisRequest, dofs: usize) -> usize {
    // Any positive mass makes the body (the boom's mass only scales a ratio).
    if super::plan::tip_body(req, 1.0).is_none() {
        return dofs;
    }
    let order = req.model.expansion.order;
    let m = (order + 1) * (order + 2) / 2;
    (dofs + 6).saturating_sub(3 * m).min(dofs)
}

/// The fields that drive a stage's cost.
fn cost_fields(stage: &str) -> &'static [&'static str] {
    match stage {
        "sweep" => &["/spin", "/output/modes"],
        "satellite sweep" => &["/spin", "/output/modes", "/satellite"],
        "mode shapes" => &["/output/mode_shapes", "/output/modes"],
        "dense eigen-solve" => &[
            "/model/eigen_solver",
            "/model/expansion/order",
            "/model/elements/count",
        ],
        "classification" => &[
            "/model/expansion/order",
            "/model/elements/count",
            "/output/modes",
        ],
        _ => &[
            "/model/expansion/order",
            "/model/elements/count",
            "/output/modes",
        ],
    }
}

/// The estimated memory and work against the limits (`cost` estimates them).
pub(crate) fn check_cost(c: &mut Checker, cost: &Cost, limits: &Limits) {
    let gb = |b: f64| b / 1e9;
    if cost.memory_bytes > limits.max_job_memory_bytes {
        let message = format!(
            "the analysis would need about {:.2} GB of memory (limit {:.2} GB): {} DOFs and a \
             reduced basis of {} vectors; lower the expansion order, the element count or \
             the number of modes",
            gb(cost.memory_bytes),
            gb(limits.max_job_memory_bytes),
            cost.dofs,
            cost.basis_vectors
        );
        for p in cost_fields("reduced basis") {
            c.fail(p, message.clone());
        }
    }
    if cost.work_seconds > limits.max_job_work_s {
        let (stage, seconds) = cost.stages.first().copied().unwrap_or(("", 0.0));
        let message = format!(
            "the analysis would take about {:.0} s on the reference machine (limit {:.0} s); \
             most of it ({seconds:.0} s) in the {stage}",
            cost.work_seconds, limits.max_job_work_s
        );
        for p in cost_fields(stage) {
            c.fail(p, message.clone());
        }
    }
}

/// The mesh of a set of mode shapes against the resolution limits: `(stations, points)`
/// and the modes in one set.
pub fn check_mesh(
    stations: usize,
    points: usize,
    modes: usize,
    limits: &Limits,
) -> Result<(), String> {
    let mesh = stations.saturating_mul(points);
    if mesh > limits.max_mesh_points {
        return Err(format!(
            "{stations} stations x {points} points = {mesh} mesh points; the limit is {}",
            limits.max_mesh_points
        ));
    }
    let values = mesh.saturating_mul(modes);
    if values > limits.max_mesh_point_modes {
        return Err(format!(
            "{mesh} mesh points x {modes} modes = {values}; the limit is {} (fewer stations, \
             points or modes)",
            limits.max_mesh_point_modes
        ));
    }
    Ok(())
}

fn check_hub(c: &mut Checker, req: &AnalysisRequest) {
    let hub = &req.hub;
    match (hub.base_radius_m, hub.base_radius_ratio) {
        (Some(_), Some(_)) => c.fail(
            "/hub/base_radius_ratio",
            "give the base radius either in m (base_radius_m) or as a ratio, not both".to_string(),
        ),
        (Some(r0), None) => c.check("/hub/base_radius_m", r0, &BASE_RADIUS),
        (None, Some(delta)) => c.check("/hub/base_radius_ratio", delta, &BASE_RADIUS_RATIO),
        (None, None) => {}
    }
    let a = hub.spin_axis;
    for (i, v) in a.iter().enumerate() {
        c.check(&format!("/hub/spin_axis/{i}"), *v, &AXIS_COMPONENT);
    }
    let norm = a.iter().map(|v| v * v).sum::<f64>().sqrt();
    if !c.is_clean() {
        return;
    }
    if norm < MIN_AXIS_NORM {
        c.fail(
            "/hub/spin_axis",
            format!("must be a non-zero vector (its length {norm:?} is below {MIN_AXIS_NORM:?}; it is normalized)"),
        );
        return;
    }
    let along = a[1].abs() / norm;
    let across = a[0].hypot(a[2]) / norm;
    if along <= MAX_AXIAL_AXIS_COMPONENT {
        // Radial: the boom normal to the axis, its root at the base radius.
        return;
    }
    if across > MAX_TRANSVERSE_AXIS_COMPONENT {
        c.fail(
            "/hub/spin_axis",
            format!(
                "must be perpendicular to the boom (y) or along it: its component along the \
                 boom is {along:.3e} of its length and the component normal to it {across:.3e}; \
                 allowed |spin_axis[1]| / |spin_axis| <= {MAX_AXIAL_AXIS_COMPONENT:e} (a radial \
                 boom) or |(spin_axis[0], spin_axis[2])| / |spin_axis| <= \
                 {MAX_TRANSVERSE_AXIS_COMPONENT:e} (an axial boom). An oblique boom's undeformed \
                 state is not an equilibrium: the centrifugal load of its points, at distances \
                 from the axis growing along the boom, has a component normal to the boom that \
                 bends it, and the linear model about the straight boom does not hold"
            ),
        );
        return;
    }
    // Axial: the boom along the axis, its root on it.
    let r0 = crate::analysis::plan::base_radius_m(req);
    if r0 != 0.0 {
        let pointer = if hub.base_radius_m.is_some() {
            "/hub/base_radius_m"
        } else {
            "/hub/base_radius_ratio"
        };
        c.fail(
            pointer,
            format!(
                "must be 0 with the spin axis along the boom (an axial boom has its root on the \
                 axis; the base radius is {r0:?} m): a boom parallel to the axis but off it is \
                 not an equilibrium (its centrifugal load, the same at every station, bends it) \
                 and a shift along the axis changes nothing"
            ),
        );
    }
}

fn check_spin(c: &mut Checker, req: &AnalysisRequest, limits: &Limits) {
    let spin = &req.spin;
    let range_given = spin.from_rad_s.is_some() || spin.to_rad_s.is_some() || spin.steps.is_some();
    match (&spin.values_rad_s, range_given) {
        (Some(_), true) => c.fail(
            "/spin",
            "give either a range (from_rad_s, to_rad_s, steps) or values_rad_s, not both"
                .to_string(),
        ),
        (Some(values), false) => {
            if values.is_empty() || values.len() > limits.max_spin_points {
                c.fail(
                    "/spin/values_rad_s",
                    format!(
                        "{} values: allowed 1..={}",
                        values.len(),
                        limits.max_spin_points
                    ),
                );
            }
            for (i, &v) in values.iter().enumerate() {
                c.check(&format!("/spin/values_rad_s/{i}"), v, &SPIN);
            }
            if values.windows(2).any(|w| w[1] <= w[0]) {
                c.fail(
                    "/spin/values_rad_s",
                    "must be strictly increasing".to_string(),
                );
            }
        }
        (None, true) => {
            let (Some(from), Some(to), Some(steps)) = (spin.from_rad_s, spin.to_rad_s, spin.steps)
            else {
                c.fail(
                    "/spin",
                    "a range needs all of from_rad_s, to_rad_s and steps".to_string(),
                );
                return;
            };
            c.check("/spin/from_rad_s", from, &SPIN);
            c.check("/spin/to_rad_s", to, &SPIN);
            c.count("/spin/steps", steps, 1, limits.max_spin_points);
            if from.is_finite() && to.is_finite() && steps > 1 && to <= from {
                c.fail(
                    "/spin/to_rad_s",
                    format!("{to:?} must be larger than from_rad_s ({from:?})"),
                );
            }
        }
        (None, false) => {}
    }
}

fn check_tip_load(c: &mut Checker, req: &AnalysisRequest) {
    let Some(tip) = &req.tip_load else {
        return;
    };
    match (tip.mass_kg, tip.mass_ratio) {
        (Some(_), Some(_)) => c.fail(
            "/tip_load/mass_ratio",
            "give the mass either in kg (mass_kg) or as a ratio, not both".to_string(),
        ),
        (Some(m), None) => c.check("/tip_load/mass_kg", m, &TIP_MASS),
        (None, Some(r)) => c.check("/tip_load/mass_ratio", r, &TIP_MASS_RATIO),
        (None, None) => c.fail(
            "/tip_load",
            "needs mass_kg or mass_ratio (leave tip_load out for a bare boom)".to_string(),
        ),
    }
    let size = &tip.size;
    c.check("/tip_load/size/along_y_m", size.along_y_m, &TIP_EDGE);
    c.check("/tip_load/size/along_x_m", size.along_x_m, &TIP_EDGE);
    c.check("/tip_load/size/along_z_m", size.along_z_m, &TIP_EDGE);
    for (i, &v) in tip.offset_m.iter().enumerate() {
        c.check(&format!("/tip_load/offset_m/{i}"), v, &TIP_OFFSET);
    }
}

fn check_output(c: &mut Checker, req: &AnalysisRequest, limits: &Limits) {
    let eo = &req.output.engine_orders;
    if eo.len() > MAX_ENGINE_ORDERS {
        c.fail(
            "/output/engine_orders",
            format!(
                "{} engine orders: allowed at most {MAX_ENGINE_ORDERS}",
                eo.len()
            ),
        );
    }
    for (i, &k) in eo.iter().enumerate() {
        c.count(
            &format!("/output/engine_orders/{i}"),
            k as usize,
            1,
            MAX_ENGINE_ORDER as usize,
        );
    }
    let Some(shapes) = &req.output.mode_shapes else {
        return;
    };
    c.count(
        "/output/mode_shapes/stations_along_boom",
        shapes.stations_along_boom,
        2,
        MAX_STATIONS,
    );
    c.count(
        "/output/mode_shapes/points_across_section",
        shapes.points_across_section,
        2,
        MAX_SECTION_POINTS,
    );
    if shapes.spins_rad_s.len() > MAX_SHAPE_SPINS {
        c.fail(
            "/output/mode_shapes/spins_rad_s",
            format!(
                "{} spin rates: allowed at most {MAX_SHAPE_SPINS}",
                shapes.spins_rad_s.len()
            ),
        );
    }
    for (i, &v) in shapes.spins_rad_s.iter().enumerate() {
        c.check(&format!("/output/mode_shapes/spins_rad_s/{i}"), v, &SPIN);
    }
    let spins = shapes.spins_rad_s.len().max(1);
    if let Err(message) = check_mesh(
        shapes.stations_along_boom,
        shapes.points_across_section,
        req.output.modes.saturating_mul(spins),
        limits,
    ) {
        c.fail("/output/mode_shapes", message);
    }
}
