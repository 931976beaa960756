//! A complete beam model: section -> expansion -> mesh -> nuclei -> assembled K and M.

use super::assembly::{
    assemble_component_diagonal, assemble_stiffness, BandedPattern, DofMap, Mesh,
};
use super::element::{AxialIntegrals, ElementKind, Grading};
use super::expansion::{BasisError, SectionBasis};
use super::material::{without_poisson_locking, Isotropic, Stiffness};
use super::nuclei::SectionIntegrals;
use super::section::{QuadratureDensity, Section, SectionProperties, SectionQuadrature};
use crate::solver::linalg::pencil::{lowest_modes, EigenError, EigenOptions, Mass, Modes};
use faer::sparse::SparseColMat;
use std::time::Instant;

/// Everything that defines the discrete non-rotating model.
#[derive(Clone, Debug, PartialEq)]
pub struct ModelSpec {
    /// The cross-section.
    pub section: Section,
    /// Boom length from the clamped root to the tip [m].
    pub length_m: f64,
    /// The material.
    pub material: Isotropic,
    /// Taylor expansion order N.
    pub order: usize,
    /// Number of beam elements.
    pub elements: usize,
    /// Lagrange element kind (B2, B3, B4).
    pub element_kind: ElementKind,
    /// How element lengths are distributed along the boom.
    pub grading: Grading,
    /// Extra section quadrature points beyond the default (for quadrature-independence checks).
    pub quadrature_refinement: usize,
    /// Apply the Poisson-locking correction when `order <= 1` (docs/theory.md section 2). Off only
    /// to reproduce published uncorrected TE1 numbers.
    pub poisson_locking_fix: bool,
}

impl ModelSpec {
    /// The seed paper's boom (L = 1.2 m, its tape section) in steel (docs/theory.md section 1), B4
    /// elements, with the given expansion order and mesh.
    pub fn paper_boom(order: usize, elements: usize, grading: Grading) -> ModelSpec {
        ModelSpec {
            section: Section::paper_tape(),
            length_m: 1.2,
            material: Isotropic {
                youngs_modulus_pa: 200e9,
                poisson_ratio: 0.3,
                density_kg_m3: 7850.0,
            },
            order,
            elements,
            element_kind: ElementKind::B4,
            grading,
            quadrature_refinement: 0,
            poisson_locking_fix: true,
        }
    }
}

/// Why a model could not be built or solved.
#[derive(Debug, Clone, thiserror::Error)]
pub enum ModelError {
    /// The expansion basis is unreliable at this order on this section.
    #[error(transparent)]
    Basis(#[from] BasisError),
    /// An eigen-solve or factorization failed.
    #[error(transparent)]
    Eigen(#[from] EigenError),
}

/// Where the build's time went.
#[derive(Clone, Copy, Debug, Default)]
pub struct BuildTimings {
    /// Section quadrature, orthonormal basis and section integrals [s].
    pub section_seconds: f64,
    /// Element matrices and global assembly [s].
    pub assembly_seconds: f64,
}

/// The assembled, clamped, non-rotating model.
#[derive(Clone, Debug)]
pub struct BeamModel {
    /// What was built.
    pub spec: ModelSpec,
    pub(crate) quadrature: SectionQuadrature,
    /// Area, centroid and second moments from the solver's own quadrature.
    pub properties: SectionProperties,
    pub(crate) basis: SectionBasis,
    pub(crate) integrals: SectionIntegrals,
    pub(crate) mesh: Mesh,
    pub(crate) dofs: DofMap,
    pub(crate) pattern: BandedPattern,
    /// Elastic stiffness `K_e` [N/m].
    pub(crate) stiffness: SparseColMat<usize, f64>,
    /// Consistent mass `M` [kg].
    pub(crate) mass: SparseColMat<usize, f64>,
    /// `M`'s scalar matrix: `M[3p + a, 3q + b] = delta_ab S[p, q]` [kg]; its products read
    /// this third of `M` (`linalg::sparse::component_diagonal_times`).
    pub(crate) mass_scalar: SparseColMat<usize, f64>,
    /// Whether the N <= 1 Poisson-locking correction of docs/theory.md section 2 was applied.
    pub poisson_correction: bool,
    /// The 6x6 material stiffness actually used (after that correction) [Pa].
    pub(crate) material_stiffness: Stiffness,
    /// Where the build's time went.
    pub timings: BuildTimings,
}

impl BeamModel {
    /// Section quadrature, orthonormal basis, section integrals, mesh and assembly.
    pub fn build(spec: &ModelSpec) -> Result<BeamModel, ModelError> {
        let t0 = Instant::now();
        let density = QuadratureDensity::for_order(spec.order).refined(spec.quadrature_refinement);
        let quadrature = spec.section.quadrature(density);
        let properties = quadrature.properties();
        let basis = SectionBasis::new(spec.order, &quadrature)?;
        let poisson_correction = spec.order <= 1 && spec.poisson_locking_fix;
        let full = spec.material.stiffness();
        let c = if poisson_correction {
            without_poisson_locking(full, spec.material.youngs_modulus_pa)
        } else {
            full
        };
        let rho = spec.material.density_kg_m3;
        let integrals = SectionIntegrals::new(&basis, &quadrature, &|_| c, &|_| rho);
        let section_seconds = t0.elapsed().as_secs_f64();

        let t1 = Instant::now();
        let mesh = Mesh::new(
            spec.length_m,
            spec.elements,
            spec.element_kind,
            spec.grading,
        );
        let dofs = DofMap::clamped_root(basis.len, mesh.nodes());
        let maps: Vec<_> = (0..mesh.elements())
            .map(|e| dofs.element_map(&mesh, e))
            .collect();
        let pattern = BandedPattern::new(dofs.free, &maps);
        let axials: Vec<_> = (0..mesh.elements())
            .map(|e| AxialIntegrals::new(spec.element_kind, mesh.element_length(e)))
            .collect();
        let kv = assemble_stiffness(&pattern, &maps, &integrals, &axials);
        let stiffness = pattern.to_sparse(kv);
        let mass = assemble_component_diagonal(&mesh, &dofs, &integrals.mass);
        let assembly_seconds = t1.elapsed().as_secs_f64();
        Ok(BeamModel {
            spec: spec.clone(),
            quadrature,
            properties,
            basis,
            integrals,
            mesh,
            dofs,
            pattern,
            stiffness,
            mass: mass.whole,
            mass_scalar: mass.scalar,
            poisson_correction,
            material_stiffness: c,
            timings: BuildTimings {
                section_seconds,
                assembly_seconds,
            },
        })
    }

    /// Boom mass from the section quadrature [kg].
    pub fn boom_mass_kg(&self) -> f64 {
        self.integrals.mass_per_length_kg_m * self.spec.length_m
    }

    /// Free DOFs of the clamped model.
    pub fn dof_count(&self) -> usize {
        self.dofs.free
    }

    /// Lowest modes of the non-rotating model.
    pub fn modes(&self, opts: &EigenOptions) -> Result<Modes, ModelError> {
        let mass = Mass::component_diagonal(&self.mass, &self.mass_scalar);
        Ok(lowest_modes(&self.stiffness, mass, opts)?)
    }

    /// Expansion coefficients `(M x 3, row-major tau * 3 + comp)` of every node for one mode.
    pub fn node_coefficients(&self, vector: &[f64]) -> Vec<Vec<f64>> {
        let m = self.basis.len;
        (0..self.mesh.nodes())
            .map(|node| {
                let mut c = vec![0.0; m * 3];
                for tau in 0..m {
                    for comp in 0..3 {
                        if let Some(d) = self.dofs.dof(node, tau, comp) {
                            c[tau * 3 + comp] = vector[d];
                        }
                    }
                }
                c
            })
            .collect()
    }
}
