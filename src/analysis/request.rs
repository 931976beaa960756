//! The analysis request: what `boomcuf analyze` reads and what `POST /v1/analyses` accepts.
//!
//! SI units everywhere, named in the field. Every field has a default that reproduces the
//! paper's boom (docs/theory.md section 1); unknown fields are rejected.

use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

pub use super::presets::{cubesat_preset, paper_preset, preset, presets};

mod explicit_null;
mod tip_load;
pub(crate) mod whole;

pub use tip_load::{TipLoadInput, TipSizeInput};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct AnalysisRequest {
    #[serde(default)]
    pub boom: BoomInput,
    #[serde(default)]
    pub material: MaterialInput,
    /// The rigid body at the tip (a sensor); absent: a bare boom.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tip_load: Option<TipLoadInput>,
    #[serde(default)]
    pub hub: HubInput,
    #[serde(default)]
    pub spin: SpinInput,
    #[serde(default)]
    pub model: ModelInput,
    #[serde(default)]
    pub output: OutputInput,
    /// The satellite carrying the boom: a rigid hub of finite mass and inertia, one or more
    /// booms on it, the spin prescribed or free (docs/satellite.md). Absent: the boom is
    /// clamped to a hub of infinite inertia turning at the prescribed rate (`hub`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub satellite: Option<SatelliteInput>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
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
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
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

/// Isotropic linear-elastic material. Default: steel (docs/theory.md section 1).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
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

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct ModelInput {
    #[serde(default)]
    pub expansion: ExpansionInput,
    #[serde(default)]
    pub elements: ElementsInput,
    /// Poisson-locking correction for Taylor orders <= 1 (docs/theory.md section 2).
    #[serde(default = "default_true")]
    pub poisson_locking_fix: bool,
    #[serde(default)]
    pub eigen_solver: EigenSolverChoice,
    /// Include the Coriolis (gyroscopic) matrix: `true` solves the quadratic eigenproblem and
    /// reports stability; `false` the undamped symmetric one (docs/theory.md section 6).
    #[serde(default = "default_true")]
    pub coriolis: bool,
    #[serde(default)]
    pub prestress: PrestressModel,
    /// How the consistent prestress's static solve takes the tip body's load (ignored by the
    /// analytic prestress and without a tip load; docs/validation.md, "Near-cancellation
    /// study").
    #[serde(default)]
    pub tip_load_introduction: TipLoadIntroduction,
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
            coriolis: true,
            prestress: PrestressModel::default(),
            tip_load_introduction: TipLoadIntroduction::default(),
        }
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct ExpansionInput {
    #[serde(default)]
    pub family: ExpansionFamily,
    /// Taylor order N (all monomials x^a z^b, a + b <= N).
    #[serde(default = "default_order", deserialize_with = "whole::number")]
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

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum ExpansionFamily {
    #[default]
    Taylor,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct ElementsInput {
    #[serde(default = "default_elements", deserialize_with = "whole::number")]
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

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, ToSchema)]
pub enum ElementKindInput {
    B2,
    B3,
    #[default]
    B4,
}

/// `auto` (default): `ends` with a tip body, `root` without; `root`: element ends at
/// `L (e / n)^2`, short elements at the clamp; `uniform`: equal; `ends`: short elements at
/// both ends (`2 L (e / n)^2` up to the middle, mirrored): a tip body's rigid end section
/// restrains warping as the clamp does (docs/validation.md, "Tip body: convergence with the
/// mesh").
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum GradingInput {
    #[default]
    Auto,
    Root,
    Uniform,
    Ends,
}

/// `auto`: dense reference below a small size, sparse shift-invert Lanczos above it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum EigenSolverChoice {
    #[default]
    Auto,
    Sparse,
    Dense,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct OutputInput {
    /// Number of lowest modes to report.
    #[serde(default = "default_modes", deserialize_with = "whole::number")]
    pub modes: usize,
    /// Engine orders EO of the excitation lines `f = EO * Omega / 2 pi` whose crossings with
    /// the branches are reported as resonance speeds.
    #[serde(default = "default_engine_orders", deserialize_with = "whole::numbers")]
    pub engine_orders: Vec<u32>,
    /// Mode-shape meshes in the result; absent: none (the service computes them on demand).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mode_shapes: Option<ModeShapeOutput>,
    /// An error estimate per reported frequency from two coarser models (Taylor order N - 1,
    /// half the elements) at the lowest and highest spin rate (docs/theory.md section 6.7).
    #[serde(default = "default_true")]
    pub error_estimate: bool,
}

fn default_engine_orders() -> Vec<u32> {
    vec![1, 2, 3]
}

fn default_modes() -> usize {
    10
}

impl Default for OutputInput {
    fn default() -> Self {
        OutputInput {
            modes: default_modes(),
            engine_orders: default_engine_orders(),
            mode_shapes: None,
            error_estimate: true,
        }
    }
}

/// How the centrifugal prestress is modelled (docs/theory.md section 4).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum PrestressModel {
    /// The paper's axial tension `T(y)` (with the tip load's share) as `sigma_yy = T / A`.
    Analytic,
    /// A static CUF solve of the centrifugal load and the full-stress geometric stiffness;
    /// restores the half of the propeller moment that the analytic model drops.
    #[default]
    Consistent,
}

/// How the tip body's centrifugal load enters the consistent prestress's static solve
/// (docs/theory.md sections 4.4 and 4.7).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum TipLoadIntroduction {
    /// Beam-theory tractions on a free tip section (no boundary layer at the tip).
    #[default]
    FreeSectionTraction,
    /// Through the rigid end section: its boundary-layer stress with the matching rigid-link
    /// term of the fitting's reactions on the body's rotations.
    RigidSection,
}

/// The hub: where the root is and about which axis it spins. Give the base radius either in m
/// or as a ratio of the boom length, not both (default 0).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct HubInput {
    /// Distance from the spin axis to the clamped root `r0` [m]; 0 for an axial boom.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub base_radius_m: Option<f64>,
    /// `delta = r0 / L` (the paper's 0, 1, 2, 3).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub base_radius_ratio: Option<f64>,
    /// Spin axis in the hub frame (normalized); default `x`, out of the rotation plane. Normal
    /// to the boom (`|spin_axis[1]| / |spin_axis| <= 1e-9`, a radial boom) or along it
    /// (`|(spin_axis[0], spin_axis[2])| / |spin_axis| <= 1e-9`, an axial boom: the root on the
    /// axis, base radius 0); an oblique axis is refused (the straight boom is no equilibrium).
    #[serde(default = "default_axis")]
    pub spin_axis: [f64; 3],
}

fn default_axis() -> [f64; 3] {
    [1.0, 0.0, 0.0]
}

impl Default for HubInput {
    fn default() -> Self {
        HubInput {
            base_radius_m: None,
            base_radius_ratio: None,
            spin_axis: default_axis(),
        }
    }
}

/// Spin rates [rad/s]: a range (`from_rad_s`, `to_rad_s`, `steps` points including both ends)
/// or an explicit strictly increasing list `values_rad_s`. Default: 0 rad/s only.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct SpinInput {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub from_rad_s: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub to_rad_s: Option<f64>,
    /// Number of points of the range, both ends included.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "whole::optional"
    )]
    pub steps: Option<usize>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub values_rad_s: Option<Vec<f64>>,
}

impl SpinInput {
    /// The spin rates asked for (unvalidated: see `validate`).
    pub fn rates(&self) -> Vec<f64> {
        if let Some(v) = &self.values_rad_s {
            return v.clone();
        }
        match (self.from_rad_s, self.to_rad_s, self.steps) {
            (Some(a), Some(b), Some(n)) if n >= 2 => (0..n)
                .map(|i| a + (b - a) * i as f64 / (n - 1) as f64)
                .collect(),
            (Some(a), _, Some(1)) => vec![a],
            _ => vec![0.0],
        }
    }
}

/// Which mode shapes to put in the result and how finely to sample them.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct ModeShapeOutput {
    /// Spin rates [rad/s]; each is taken at the nearest point of the sweep. Empty: the first.
    #[serde(default)]
    pub spins_rad_s: Vec<f64>,
    /// Stations along the boom (root and tip included).
    #[serde(default = "default_stations", deserialize_with = "whole::number")]
    pub stations_along_boom: usize,
    /// Points across the section (along the arc for an open arc, around for a tube).
    #[serde(default = "default_section_points", deserialize_with = "whole::number")]
    pub points_across_section: usize,
}

fn default_stations() -> usize {
    41
}
fn default_section_points() -> usize {
    13
}

impl Default for ModeShapeOutput {
    fn default() -> Self {
        ModeShapeOutput {
            spins_rad_s: Vec::new(),
            stations_along_boom: default_stations(),
            points_across_section: default_section_points(),
        }
    }
}

/// The satellite carrying the booms (docs/satellite.md): a rigid hub, one or more booms on it,
/// the spin axis, and whether the hub's rotation is imposed or free. Positions and
/// directions are in the satellite's own frame [m]; booms must be perpendicular to the spin
/// axis, and the spin axis a principal axis of the whole undeformed satellite.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct SatelliteInput {
    /// `free` (default): the hub's six rigid degrees of freedom join the model; `prescribed`:
    /// the hub's rotation is imposed and every boom is clamped to it.
    #[serde(default)]
    pub spin: SpinModelInput,
    pub hub: HubBodyInput,
    /// Spin axis in the satellite frame (normalized). Default `z`.
    #[serde(default = "default_satellite_axis")]
    pub spin_axis: [f64; 3],
    /// The booms one by one. Give either `booms` or `boom_pattern`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub booms: Option<Vec<SatelliteBoomInput>>,
    /// `count` equal booms (the request's `boom`, `material`, `tip_load`, `model`) at equal
    /// angles about the spin axis. Give either `booms` or `boom_pattern`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub boom_pattern: Option<BoomPatternInput>,
    /// Structural damping of the booms' motion relative to their roots, for the energy-sink
    /// verdict of the nutation (absent: the undamped verdict only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub damping: Option<DampingInput>,
}

fn default_satellite_axis() -> [f64; 3] {
    [0.0, 0.0, 1.0]
}

/// Whether the hub's rotation is imposed or free.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum SpinModelInput {
    /// The hub's rotation is imposed (a hub of infinite inertia): the booms are clamped.
    Prescribed,
    /// The hub is a free rigid body in steady spin.
    #[default]
    Free,
}

/// The rigid hub: mass, centre of mass and inertia tensor about it (satellite axes).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct HubBodyInput {
    /// Mass of the hub [kg].
    pub mass_kg: f64,
    /// The hub's centre of mass in the satellite frame [m].
    #[serde(default)]
    pub centre_of_mass_m: [f64; 3],
    /// Inertia tensor about the hub's centre of mass, satellite axes, row by row [kg m^2]:
    /// symmetric, positive definite, principal moments satisfying the triangle inequality.
    pub inertia_kg_m2: [[f64; 3]; 3],
}

/// One boom on the hub. Every field but the mount defaults to the request's own (`boom`,
/// `material`, `tip_load`, `model.expansion`, `model.elements`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct SatelliteBoomInput {
    /// Centroid of the root section in the satellite frame [m].
    pub root_m: [f64; 3],
    /// Direction of the boom from its root (normalized), perpendicular to the spin axis and
    /// pointing away from it. The boom's section `x` is the spin axis (as the request's
    /// default `hub.spin_axis`), turned by the section's `rotation_rad`. Or along the spin
    /// axis (an axial boom, its root on the axis through the centre of mass): its section's
    /// `x` is then the satellite axis least aligned with the spin axis, made normal to it.
    pub direction: [f64; 3],
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub boom: Option<BoomInput>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub material: Option<MaterialInput>,
    /// This boom's tip body; absent: the request's `tip_load`; `null`: none.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "explicit_null::option"
    )]
    #[schema(value_type = Option<TipLoadInput>, nullable)]
    pub tip_load: Option<Option<TipLoadInput>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub expansion: Option<ExpansionInput>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub elements: Option<ElementsInput>,
}

/// `count` equal booms at equal angles about the spin axis, roots at `radius_m` from the
/// satellite frame's origin, the first along `first_direction`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct BoomPatternInput {
    /// Number of booms.
    #[serde(deserialize_with = "whole::number")]
    pub count: usize,
    /// Distance of each root-section centroid from the origin [m].
    pub radius_m: f64,
    /// Direction of the first boom (normalized; perpendicular to the spin axis). Absent: the
    /// satellite axis (x, y or z) least aligned with the spin axis, made perpendicular to it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub first_direction: Option<[f64; 3]>,
}

/// Structural damping of the booms (relative to their roots; the hub is rigid). Give either
/// `modal_ratio` or the Rayleigh pair.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct DampingInput {
    /// The same damping ratio on every clamped boom mode (e.g. 0.005).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub modal_ratio: Option<f64>,
    /// Rayleigh mass coefficient `alpha` of `D = alpha M + beta K_e` [1/s].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rayleigh_mass_per_s: Option<f64>,
    /// Rayleigh stiffness coefficient `beta` [s].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rayleigh_stiffness_s: Option<f64>,
}
