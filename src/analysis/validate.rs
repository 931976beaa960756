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
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            max_dofs: 60_000,
            max_elements: 400,
            max_modes: 60,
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

/// Number of free DOFs a request would produce (clamped root).
pub fn dof_count(req: &AnalysisRequest) -> usize {
    let n = req.model.expansion.order;
    let m = (n + 1) * (n + 2) / 2;
    let per = match req.model.elements.kind {
        super::request::ElementKindInput::B2 => 1,
        super::request::ElementKindInput::B3 => 2,
        super::request::ElementKindInput::B4 => 3,
    };
    req.model.elements.count * per * m * 3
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
