//! The request translated once into the solver's terms: the model spec, the spin rates, the
//! hub, the tip body, the prestress model and the eigen-solver options.

use super::request::{
    AnalysisRequest, EigenSolverChoice, ElementKindInput, GradingInput, PrestressModel,
    SectionInput, TipLoadIntroduction,
};
use super::RunSettings;
use crate::solver::{
    EigenMethod, EigenOptions, ElementKind, Grading, Hub, Isotropic, ModelSpec, Prestress, Section,
    SectionShape, SpinSetup, TipBody,
};
use nalgebra::Vector3;

/// What the driver needs of a validated request, in solver types.
pub(crate) struct Plan<'r> {
    pub req: &'r AnalysisRequest,
    pub spec: ModelSpec,
    /// The sweep's spin rates [rad/s], ascending.
    pub rates: Vec<f64>,
    pub coriolis: bool,
    /// Modes asked per spin point (capped by the system's size later).
    pub modes: usize,
    pub eigen: EigenOptions,
    pub hub: Hub,
    pub prestress: Prestress,
}

impl<'r> Plan<'r> {
    pub fn new(req: &'r AnalysisRequest, settings: &RunSettings) -> Plan<'r> {
        Plan {
            req,
            spec: model_spec(req),
            rates: req.spin.rates(),
            coriolis: req.model.coriolis,
            modes: req.output.modes,
            eigen: EigenOptions {
                force: match req.model.eigen_solver {
                    EigenSolverChoice::Auto => None,
                    EigenSolverChoice::Sparse => Some(EigenMethod::SparseShiftInvertLanczos),
                    EigenSolverChoice::Dense => Some(EigenMethod::DenseInvertedPencil),
                },
                par: settings.par(),
                ..EigenOptions::default()
            },
            hub: Hub {
                base_radius_m: base_radius_m(req),
                axis: Vector3::from(req.hub.spin_axis),
            },
            prestress: match (req.model.prestress, req.model.tip_load_introduction) {
                (PrestressModel::Analytic, _) => Prestress::Analytic,
                (PrestressModel::Consistent, TipLoadIntroduction::FreeSectionTraction) => {
                    Prestress::Consistent
                }
                (PrestressModel::Consistent, TipLoadIntroduction::RigidSection) => {
                    Prestress::ConsistentRigidSection
                }
            },
        }
    }

    /// The same plan for other spin rates (a mode-shape solve at one rate).
    pub fn at_rates(mut self, rates: Vec<f64>) -> Plan<'r> {
        self.rates = rates;
        self
    }

    /// Hub, tip body (its mass ratio needs the boom's mass) and prestress model.
    pub fn spin_setup(&self, boom_mass_kg: f64) -> SpinSetup {
        SpinSetup {
            hub: self.hub,
            tip: tip_body(self.req, boom_mass_kg),
            prestress: self.prestress,
        }
    }

    /// The highest spin rate of the sweep [rad/s].
    pub fn max_rate(&self) -> f64 {
        self.rates.iter().copied().fold(0.0f64, f64::max)
    }

    /// The lowest spin rate of the sweep [rad/s].
    pub fn min_rate(&self) -> f64 {
        self.rates.iter().copied().fold(f64::INFINITY, f64::min)
    }

    /// Edges of the tip cuboid `[l_y, l_x, l_z]` [m] (zero without a tip load).
    pub fn tip_edges(&self) -> [f64; 3] {
        tip_edges(self.req)
    }
}

/// Translates the request's model part into the solver's.
pub fn model_spec(req: &AnalysisRequest) -> ModelSpec {
    let (shape, rotation_rad) = match req.boom.section {
        SectionInput::OpenArc {
            radius_m,
            angle_rad,
            thickness_m,
            rotation_rad,
        } => (
            SectionShape::OpenArc {
                radius_m,
                angle_rad,
                thickness_m,
            },
            rotation_rad,
        ),
        SectionInput::ClosedTube {
            radius_m,
            thickness_m,
            rotation_rad,
        } => (
            SectionShape::ClosedTube {
                radius_m,
                thickness_m,
            },
            rotation_rad,
        ),
        SectionInput::Rectangle {
            width_m,
            height_m,
            rotation_rad,
        } => (SectionShape::Rectangle { width_m, height_m }, rotation_rad),
    };
    ModelSpec {
        section: Section {
            shape,
            rotation_rad,
        },
        length_m: req.boom.length_m,
        material: Isotropic {
            youngs_modulus_pa: req.material.youngs_modulus_pa,
            poisson_ratio: req.material.poisson_ratio,
            density_kg_m3: req.material.density_kg_m3,
        },
        order: req.model.expansion.order,
        elements: req.model.elements.count,
        element_kind: element_kind(req.model.elements.kind),
        grading: match req.model.elements.grading {
            GradingInput::Auto if has_tip_body(req) => Grading::Ends,
            GradingInput::Auto => Grading::Root,
            GradingInput::Root => Grading::Root,
            GradingInput::Uniform => Grading::Uniform,
            GradingInput::Ends => Grading::Ends,
        },
        quadrature_refinement: 0,
        poisson_locking_fix: req.model.poisson_locking_fix,
    }
}

/// Whether the request attaches a tip body (a tip load of positive mass, as [`tip_body`]).
fn has_tip_body(req: &AnalysisRequest) -> bool {
    req.tip_load
        .as_ref()
        .and_then(|t| t.mass_kg.or(t.mass_ratio))
        .is_some_and(|m| m > 0.0)
}

/// The solver's element kind of a request's.
pub(crate) fn element_kind(kind: ElementKindInput) -> ElementKind {
    match kind {
        ElementKindInput::B2 => ElementKind::B2,
        ElementKindInput::B3 => ElementKind::B3,
        ElementKindInput::B4 => ElementKind::B4,
    }
}

/// `r0` from the hub input (in m, or as a ratio of the boom length; default 0) [m].
pub fn base_radius_m(req: &AnalysisRequest) -> f64 {
    match (req.hub.base_radius_m, req.hub.base_radius_ratio) {
        (Some(r0), _) => r0,
        (None, Some(delta)) => delta * req.boom.length_m,
        (None, None) => 0.0,
    }
}

/// The tip body of a request (a homogeneous cuboid), if any.
pub fn tip_body(req: &AnalysisRequest, boom_mass_kg: f64) -> Option<TipBody> {
    let tip = req.tip_load.as_ref()?;
    let mass = match (tip.mass_kg, tip.mass_ratio) {
        (Some(m), _) => m,
        (None, Some(r)) => r * boom_mass_kg,
        (None, None) => return None,
    };
    if mass <= 0.0 {
        return None;
    }
    Some(TipBody::cuboid(mass, tip_edges(req), tip.offset_m))
}

/// Edges of the tip cuboid `[l_y, l_x, l_z]` [m].
fn tip_edges(req: &AnalysisRequest) -> [f64; 3] {
    req.tip_load.as_ref().map_or([0.0; 3], |t| {
        [t.size.along_y_m, t.size.along_x_m, t.size.along_z_m]
    })
}

/// The lowest order that resolves the section's torsion
/// (`validate::ranges::MIN_OPEN_SECTION_TORSION_ORDER` on an open arc, 1 elsewhere).
pub(crate) fn torsion_min_order(model: &crate::solver::BeamModel) -> usize {
    match model.spec.section.shape {
        SectionShape::OpenArc { .. } => super::validate::ranges::MIN_OPEN_SECTION_TORSION_ORDER,
        SectionShape::ClosedTube { .. } | SectionShape::Rectangle { .. } => 1,
    }
}
