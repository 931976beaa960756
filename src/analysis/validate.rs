//! Input validation: every problem names its field (a JSON pointer) and the allowed range.

use super::request::{AnalysisRequest, SectionInput};
use serde::Serialize;
use std::f64::consts::PI;

/// Largest Taylor order offered (the double-double basis stays reliable on thin arcs).
pub const MAX_ORDER: usize = 10;

/// Largest model the dense reference eigen-solver may be asked for (O(n^3) time, O(n^2) memory).
pub const MAX_DENSE_DOFS: usize = 3000;

/// Size limits; the service makes them configurable.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limits {
    pub max_dofs: usize,
    pub max_elements: usize,
    pub max_modes: usize,
    pub max_spin_points: usize,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            max_dofs: 60_000,
            max_elements: 400,
            max_modes: 60,
            max_spin_points: 2001,
        }
    }
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FieldError {
    /// JSON pointer to the offending field, e.g. `/boom/section/angle_rad`.
    pub pointer: String,
    pub message: String,
}

impl std::fmt::Display for FieldError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.pointer, self.message)
    }
}

struct Checker {
    errors: Vec<FieldError>,
}

impl Checker {
    fn fail(&mut self, pointer: &str, message: String) {
        self.errors.push(FieldError {
            pointer: pointer.to_string(),
            message,
        });
    }

    /// `lo < v < hi` (open) or with `lo_closed` `lo <= v < hi`; the message states the range.
    fn range(&mut self, pointer: &str, v: f64, lo: f64, hi: f64, unit: &str) {
        if !v.is_finite() {
            self.fail(
                pointer,
                format!("must be a finite number, in ({lo}, {hi}) {unit}"),
            );
        } else if v <= lo || v >= hi {
            self.fail(
                pointer,
                format!("{v} is out of range: allowed ({lo}, {hi}) {unit}"),
            );
        }
    }

    /// `lo <= v <= hi`.
    fn closed_range(&mut self, pointer: &str, v: f64, lo: f64, hi: f64, unit: &str) {
        if !v.is_finite() || v < lo || v > hi {
            self.fail(
                pointer,
                format!("{v} is out of range: allowed [{lo}, {hi}] {unit}"),
            );
        }
    }

    fn finite(&mut self, pointer: &str, v: f64, bound: f64, unit: &str) {
        if !v.is_finite() || v.abs() > bound {
            self.fail(
                pointer,
                format!("{v} is out of range: allowed [-{bound}, {bound}] {unit}"),
            );
        }
    }

    /// Radius, wall thickness and rotation of an arc or tube section.
    fn thin_wall(&mut self, radius_m: f64, thickness_m: f64, rotation_rad: f64) {
        self.range("/boom/section/radius_m", radius_m, 0.0, 10.0, "m");
        self.range("/boom/section/thickness_m", thickness_m, 0.0, 10.0, "m");
        if thickness_m.is_finite() && radius_m.is_finite() && thickness_m >= radius_m {
            self.fail(
                "/boom/section/thickness_m",
                format!("{thickness_m} must be smaller than radius_m ({radius_m})"),
            );
        }
        self.finite("/boom/section/rotation_rad", rotation_rad, 2.0 * PI, "rad");
    }

    fn count(&mut self, pointer: &str, v: usize, lo: usize, hi: usize) {
        if v < lo || v > hi {
            self.fail(pointer, format!("{v} is out of range: allowed {lo}..={hi}"));
        }
    }
}

/// Number of free DOFs a request would produce (clamped root); `usize::MAX` if it overflows.
pub fn dof_count(req: &AnalysisRequest) -> usize {
    crate::solver::clamped_dof_count(
        req.model.expansion.order,
        req.model.elements.count,
        super::plan::element_kind(req.model.elements.kind),
    )
    .unwrap_or(usize::MAX)
}

pub fn validate(req: &AnalysisRequest, limits: &Limits) -> Result<(), Vec<FieldError>> {
    let mut c = Checker { errors: Vec::new() };
    c.range("/boom/length_m", req.boom.length_m, 0.0, 1e3, "m");
    match req.boom.section {
        SectionInput::OpenArc {
            radius_m,
            angle_rad,
            thickness_m,
            rotation_rad,
        } => {
            c.range(
                "/boom/section/angle_rad",
                angle_rad,
                0.0,
                2.0 * PI,
                "rad (an open arc; use closed_tube for a full circle)",
            );
            c.thin_wall(radius_m, thickness_m, rotation_rad);
        }
        SectionInput::ClosedTube {
            radius_m,
            thickness_m,
            rotation_rad,
        } => c.thin_wall(radius_m, thickness_m, rotation_rad),
        SectionInput::Rectangle {
            width_m,
            height_m,
            rotation_rad,
        } => {
            c.range("/boom/section/width_m", width_m, 0.0, 10.0, "m");
            c.range("/boom/section/height_m", height_m, 0.0, 10.0, "m");
            c.finite("/boom/section/rotation_rad", rotation_rad, 2.0 * PI, "rad");
        }
    }
    c.range(
        "/material/youngs_modulus_pa",
        req.material.youngs_modulus_pa,
        0.0,
        1e13,
        "Pa",
    );
    c.range(
        "/material/poisson_ratio",
        req.material.poisson_ratio,
        -1.0,
        0.5,
        "",
    );
    c.range(
        "/material/density_kg_m3",
        req.material.density_kg_m3,
        0.0,
        1e5,
        "kg/m^3",
    );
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
    check_hub(&mut c, req);
    check_spin(&mut c, req, limits);
    check_tip_load(&mut c, req);
    check_output(&mut c, req);
    let dofs = dof_count(req);
    if req.model.eigen_solver == super::request::EigenSolverChoice::Dense && dofs > MAX_DENSE_DOFS {
        c.fail(
            "/model/eigen_solver",
            format!("`dense` is for small models (at most {MAX_DENSE_DOFS} DOFs; this one has {dofs}); use `auto` or `sparse`"),
        );
    }
    if dofs > limits.max_dofs {
        c.fail("/model", format!("the model would have {dofs} DOFs; the limit is {} (lower the expansion order or the element count)", limits.max_dofs));
    } else if req.output.modes > dofs {
        c.fail(
            "/output/modes",
            format!(
                "{} modes asked but the model has only {dofs} DOFs",
                req.output.modes
            ),
        );
    }
    if c.errors.is_empty() {
        Ok(())
    } else {
        Err(c.errors)
    }
}

/// Largest spin rate accepted [rad/s] (about 95,000 rpm).
pub const MAX_SPIN_RAD_S: f64 = 1e4;

fn check_hub(c: &mut Checker, req: &AnalysisRequest) {
    let hub = &req.hub;
    match (hub.base_radius_m, hub.base_radius_ratio) {
        (Some(_), Some(_)) => c.fail(
            "/hub/base_radius_ratio",
            "give the base radius either in m (base_radius_m) or as a ratio, not both".to_string(),
        ),
        (Some(r0), None) => c.closed_range("/hub/base_radius_m", r0, 0.0, 1e4, "m"),
        (None, Some(delta)) => c.closed_range("/hub/base_radius_ratio", delta, 0.0, 1e3, ""),
        (None, None) => {}
    }
    let a = hub.spin_axis;
    let norm = a.iter().map(|v| v * v).sum::<f64>().sqrt();
    if !norm.is_finite() || norm < 1e-12 || a.iter().any(|v| v.abs() > 1e6) {
        c.fail(
            "/hub/spin_axis",
            "must be a non-zero vector of finite components (it is normalized)".to_string(),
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
                c.closed_range(
                    &format!("/spin/values_rad_s/{i}"),
                    v,
                    0.0,
                    MAX_SPIN_RAD_S,
                    "rad/s",
                );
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
            c.closed_range("/spin/from_rad_s", from, 0.0, MAX_SPIN_RAD_S, "rad/s");
            c.closed_range("/spin/to_rad_s", to, 0.0, MAX_SPIN_RAD_S, "rad/s");
            c.count("/spin/steps", steps, 1, limits.max_spin_points);
            if from.is_finite() && to.is_finite() && steps > 1 && to <= from {
                c.fail(
                    "/spin/to_rad_s",
                    format!("{to} must be larger than from_rad_s ({from})"),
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
        (Some(m), None) => c.range("/tip_load/mass_kg", m, 0.0, 1e6, "kg"),
        (None, Some(r)) => c.range("/tip_load/mass_ratio", r, 0.0, 1e6, ""),
        (None, None) => c.fail(
            "/tip_load",
            "needs mass_kg or mass_ratio (leave tip_load out for a bare boom)".to_string(),
        ),
    }
    let size = &tip.size;
    c.range("/tip_load/size/along_y_m", size.along_y_m, 0.0, 100.0, "m");
    c.range("/tip_load/size/along_x_m", size.along_x_m, 0.0, 100.0, "m");
    c.range("/tip_load/size/along_z_m", size.along_z_m, 0.0, 100.0, "m");
    for (i, &v) in tip.offset_m.iter().enumerate() {
        c.finite(&format!("/tip_load/offset_m/{i}"), v, 100.0, "m");
    }
}

fn check_output(c: &mut Checker, req: &AnalysisRequest) {
    let eo = &req.output.engine_orders;
    if eo.len() > 20 {
        c.fail(
            "/output/engine_orders",
            format!("{} engine orders: allowed at most 20", eo.len()),
        );
    }
    for (i, &k) in eo.iter().enumerate() {
        c.count(&format!("/output/engine_orders/{i}"), k as usize, 1, 100);
    }
    if let Some(shapes) = &req.output.mode_shapes {
        c.count(
            "/output/mode_shapes/stations_along_boom",
            shapes.stations_along_boom,
            2,
            1001,
        );
        c.count(
            "/output/mode_shapes/points_across_section",
            shapes.points_across_section,
            2,
            201,
        );
        if shapes.spins_rad_s.len() > 50 {
            c.fail(
                "/output/mode_shapes/spins_rad_s",
                format!(
                    "{} spin rates: allowed at most 50",
                    shapes.spins_rad_s.len()
                ),
            );
        }
        for (i, &v) in shapes.spins_rad_s.iter().enumerate() {
            c.closed_range(
                &format!("/output/mode_shapes/spins_rad_s/{i}"),
                v,
                0.0,
                MAX_SPIN_RAD_S,
                "rad/s",
            );
        }
    }
}

/// Parses JSON into a request, reporting the failing field as a JSON pointer.
pub fn parse_request(json: &str) -> Result<AnalysisRequest, FieldError> {
    let de = &mut serde_json::Deserializer::from_str(json);
    serde_path_to_error::deserialize(de).map_err(|e| {
        let pointer = path_to_pointer(e.path());
        FieldError {
            pointer,
            message: e.into_inner().to_string(),
        }
    })
}

fn path_to_pointer(path: &serde_path_to_error::Path) -> String {
    use serde_path_to_error::Segment;
    let mut out = String::new();
    for seg in path.iter() {
        match seg {
            Segment::Seq { index } => out.push_str(&format!("/{index}")),
            Segment::Map { key } => {
                out.push_str(&format!("/{}", key.replace('~', "~0").replace('/', "~1")))
            }
            Segment::Enum { variant } => out.push_str(&format!("/{variant}")),
            Segment::Unknown => {}
        }
    }
    if out.is_empty() {
        "/".to_string()
    } else {
        out
    }
}
