//! The analysis request: what `boomcuf analyze` reads and what `POST /v1/analyses` accepts.
//!
//! SI units everywhere, named in the field. Every field has a default that reproduces the
//! paper's boom (docs/theory.md section 1); unknown fields are rejected.

use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AnalysisRequest {
    #[serde(default)]
    pub boom: BoomInput,
    #[serde(default)]
    pub material: MaterialInput,
    #[serde(default)]
    pub model: ModelInput,
    #[serde(default)]
    pub output: OutputInput,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoomInput {
    /// Deployed length from the clamped root to the tip [m].
    #[serde(default = "default_length")]
    pub length_m: f64,
    #[serde(default)]
    pub section: SectionInput,
}

fn default_length() -> f64 {
    1.2
}

impl Default for BoomInput {
    fn default() -> Self {
        BoomInput {
            length_m: default_length(),
            section: SectionInput::default(),
        }
    }
}

/// Cross-section shape. `rotation_rad` turns it about the boom axis (positive from z to x).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum SectionInput {
    /// Tape spring: circular arc of mid-surface radius, subtended angle and wall thickness.
    OpenArc {
        radius_m: f64,
        angle_rad: f64,
        thickness_m: f64,
        #[serde(default)]
        rotation_rad: f64,
    },
    /// Closed thin-walled circular tube.
    ClosedTube {
        radius_m: f64,
        thickness_m: f64,
        #[serde(default)]
        rotation_rad: f64,
    },
    /// Solid rectangle, width along x and height along z.
    Rectangle {
        width_m: f64,
        height_m: f64,
        #[serde(default)]
        rotation_rad: f64,
    },
}

impl Default for SectionInput {
    fn default() -> Self {
        SectionInput::OpenArc {
            radius_m: 13.3e-3,
            angle_rad: 1.85,
            thickness_m: 0.1e-3,
            rotation_rad: 0.0,
        }
    }
}

/// Isotropic linear-elastic material. Default: steel (theory.md section 1).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialInput {
    #[serde(default = "default_e")]
    pub youngs_modulus_pa: f64,
    #[serde(default = "default_nu")]
    pub poisson_ratio: f64,
    #[serde(default = "default_rho")]
    pub density_kg_m3: f64,
}

fn default_e() -> f64 {
    200e9
}
fn default_nu() -> f64 {
    0.3
}
fn default_rho() -> f64 {
    7850.0
}

impl Default for MaterialInput {
    fn default() -> Self {
        MaterialInput {
            youngs_modulus_pa: default_e(),
            poisson_ratio: default_nu(),
            density_kg_m3: default_rho(),
        }
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelInput {
    #[serde(default)]
    pub expansion: ExpansionInput,
    #[serde(default)]
    pub elements: ElementsInput,
    /// Poisson-locking correction for Taylor orders <= 1 (theory.md section 2).
    #[serde(default = "default_true")]
    pub poisson_locking_fix: bool,
    #[serde(default)]
    pub eigen_solver: EigenSolverChoice,
}

fn default_true() -> bool {
    true
}

impl Default for ModelInput {
    fn default() -> Self {
        ModelInput {
            expansion: ExpansionInput::default(),
            elements: ElementsInput::default(),
            poisson_locking_fix: true,
            eigen_solver: EigenSolverChoice::default(),
        }
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExpansionInput {
    #[serde(default)]
    pub family: ExpansionFamily,
    /// Taylor order N (all monomials x^a z^b, a + b <= N).
    #[serde(default = "default_order")]
    pub order: usize,
}

fn default_order() -> usize {
    6
}

impl Default for ExpansionInput {
    fn default() -> Self {
        ExpansionInput {
            family: ExpansionFamily::Taylor,
            order: default_order(),
        }
    }
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ExpansionFamily {
    #[default]
    Taylor,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ElementsInput {
    #[serde(default = "default_elements")]
    pub count: usize,
    #[serde(default)]
    pub kind: ElementKindInput,
    #[serde(default)]
    pub grading: GradingInput,
}

fn default_elements() -> usize {
    20
}

impl Default for ElementsInput {
    fn default() -> Self {
        ElementsInput {
            count: default_elements(),
            kind: ElementKindInput::default(),
            grading: GradingInput::default(),
        }
    }
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum ElementKindInput {
    B2,
    B3,
    #[default]
    B4,
}

/// `root`: element ends at `L (e / n)^2`, short elements at the clamp; `uniform`: equal.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GradingInput {
    #[default]
    Root,
    Uniform,
}

/// `auto`: dense reference below a small size, sparse shift-invert Lanczos above it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EigenSolverChoice {
    #[default]
    Auto,
    Sparse,
    Dense,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputInput {
    /// Number of lowest modes to report.
    #[serde(default = "default_modes")]
    pub modes: usize,
}

fn default_modes() -> usize {
    10
}

impl Default for OutputInput {
    fn default() -> Self {
        OutputInput {
            modes: default_modes(),
        }
    }
}

/// The paper's analysis: its boom, steel, TE 6 on 20 root-graded B4 elements, 10 modes.
pub fn paper_preset() -> AnalysisRequest {
    AnalysisRequest {
        boom: BoomInput::default(),
        material: MaterialInput::default(),
        model: ModelInput::default(),
        output: OutputInput::default(),
    }
}
