//! The spinning boom with its tip load: spin softening, Coriolis and centrifugal prestress,
//! assembled as spin-independent matrices (docs/theory.md sections 4-5).
//!
//! The equation of motion in the rotating frame is
//! `M q'' + Omega G_1 q' + (K_e + Omega^2 K_2) q = 0` with
//! `K_2 = (K_sigma + K_soft) / Omega^2`: every spin rate is a linear combination of matrices
//! assembled once, so a sweep never reassembles.
//!
//! With a tip load the tip node's `3M` coefficients are replaced by the rigid body's 6 master
//! DOFs (`q_tip = T_r [a; v]`, see [`super::condense`]); the system's last 6 DOFs are then
//! `[a_x, a_y, a_z, v_x, v_y, v_z]`.

use super::condense::TipCondensation;
use super::prestress::{
    add_analytic_geometric, add_consistent_geometric, add_rigid_section_geometric,
};
use super::rest::{RestEntry, RestShare, SharedModel};
use super::rigid_body::{perpendicular_projector, TipBody};
use crate::solver::discretization::element::AxialIntegrals;
use crate::solver::discretization::model::BeamModel;
use crate::solver::linalg::cholesky::{CholeskyPattern, SparseCholesky};
use crate::solver::linalg::pencil::{
    lowest_modes, lowest_modes_factored, EigenError, EigenMethod, EigenOptions, Mass, Modes,
};
use crate::solver::linalg::sparse::{combine, Csc, PatternMismatch};
use faer::sparse::Triplet;
use faer::Par;
use nalgebra::{Matrix6, Vector3, Vector6};
use std::sync::Arc;
use std::time::Instant;

/// Where the boom sits on the hub and how the hub spins.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hub {
    /// Distance from the spin axis to the clamped root, along the boom axis [m].
    pub base_radius_m: f64,
    /// Spin axis in the hub frame (normalized on use); default `e_x` (out of the rotation plane).
    pub axis: Vector3<f64>,
}

impl Default for Hub {
    fn default() -> Self {
        Hub {
            base_radius_m: 0.0,
            axis: Vector3::x(),
        }
    }
}

impl Hub {
    /// The spin axis as a unit vector.
    pub fn unit_axis(&self) -> Vector3<f64> {
        self.axis / self.axis.norm()
    }
}

/// How the centrifugal prestress is modelled (docs/theory.md section 4).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Prestress {
    /// The paper's axial tension `T(y)` as `sigma_yy = T / A`.
    Analytic,
    /// Static CUF solve of the centrifugal load, full-stress geometric stiffness; the tip
    /// body's load as beam-theory tractions on a free tip section (docs/theory.md 4.4).
    Consistent,
    /// The same static solve with the tip body's load through the rigid end section, its
    /// boundary-layer stress and the matching rigid-link term of the fitting's reactions
    /// (docs/theory.md 4.7). Without a tip body it is [`Prestress::Consistent`].
    ConsistentRigidSection,
}

impl Prestress {
    /// `analytic` or `consistent`, as in requests and results.
    pub fn name(self) -> &'static str {
        match self {
            Prestress::Analytic => "analytic",
            Prestress::Consistent | Prestress::ConsistentRigidSection => "consistent",
        }
    }

    /// How the tip body's load enters the static solve (`free_section_traction` or
    /// `rigid_section`, as in requests and results); `None` for the analytic tension.
    pub fn tip_load_introduction(self) -> Option<&'static str> {
        match self {
            Prestress::Analytic => None,
            Prestress::Consistent => Some("free_section_traction"),
            Prestress::ConsistentRigidSection => Some("rigid_section"),
        }
    }
}

/// Everything about the rotation and the tip load.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpinSetup {
    /// The hub: base radius and spin axis.
    pub hub: Hub,
    /// The rigid tip body, if any.
    pub tip: Option<TipBody>,
    /// The prestress model.
    pub prestress: Prestress,
}

/// Shifts tried, in units of `-Omega^2`, when `K(Omega) - sigma M` is not positive definite:
/// 0, 1, 4, 16, ... (x4 each time), up to `4^MAX_SHIFT_STEPS`. The spin softening alone
/// puts the negative eigenvalues of `K(Omega)` above `-Omega^2` per unit mass, but the
/// consistent prestress's compressive stresses (near the clamp, and in a strongly spun soft
/// boom) reach much further: random requests needed shifts down to `-4e7 Omega^2`
/// (`tests/validation_inputs.rs`). Each failed step costs one (early-failing) factorization.
const MAX_SHIFT_STEPS: i32 = 30;

/// `K_e`, `M`, `K_2` and `G_1` of one model, hub and tip load, on the system's DOFs (the
/// model's free DOFs, with the tip node replaced by the body's 6 master DOFs when there is a
/// tip load).
pub struct SpinningSystem<'a> {
    /// The non-rotating model.
    pub model: &'a BeamModel,
    /// Hub, tip body and prestress model.
    pub setup: SpinSetup,
    /// Elastic stiffness `K_e` [N/m].
    pub stiffness: Csc,
    /// Mass `M` [kg] (boom plus tip body; without one, the model's own, on which
    /// `pencil_mass` relies).
    pub mass: Csc,
    /// Spin softening plus prestress geometric stiffness per `Omega^2` [kg].
    pub k2: Csc,
    /// Coriolis matrix per `Omega` (skew-symmetric) [kg].
    pub g1: Csc,
    /// The tip node's condensation onto the rigid body, when there is one.
    pub(crate) tip: Option<TipCondensation>,
    /// Time spent on the prestress (static solve and stress integrals for `consistent`) [s].
    pub prestress_seconds: f64,
    /// `K_2`'s parts, for the sensitivity of each mode to them (`post/sensitivity.rs`).
    pub(crate) k2_parts: SpinStiffnessParts,
    /// The Cholesky factor of `K_e`, made on first use ([`SpinningSystem::stiffness_factor`]).
    stiffness_factor: std::sync::OnceLock<Arc<SparseCholesky>>,
    /// The entry of a [`RestShare`] this system takes its rest-state quantities from.
    rest: Option<Arc<RestEntry>>,
    /// The symbolic factorization of `K_e`'s pattern, made on first use
    /// ([`SpinningSystem::cholesky_pattern`]).
    cholesky_pattern: std::sync::OnceLock<CholeskyPattern>,
}

/// The parts of the spin-dependent stiffness `Omega^2 K_2`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SpinStiffnessPart {
    /// The boom's prestress geometric stiffness (with the rigid-link term when the tip load
    /// goes through the rigid end section: the two are one stress field's).
    Prestress,
    /// The boom's spin softening `-Omega^2 <rho F F> (I - n n^T)`.
    SpinSoftening,
    /// The tip body's softening and centrifugal rotational stiffening.
    TipBody,
}

impl SpinStiffnessPart {
    /// Every part.
    pub const ALL: [SpinStiffnessPart; 3] = [
        SpinStiffnessPart::Prestress,
        SpinStiffnessPart::SpinSoftening,
        SpinStiffnessPart::TipBody,
    ];

    /// `prestress`, `spin_softening` or `tip_body`, as in results.
    pub fn name(self) -> &'static str {
        match self {
            SpinStiffnessPart::Prestress => "prestress",
            SpinStiffnessPart::SpinSoftening => "spin_softening",
            SpinStiffnessPart::TipBody => "tip_body",
        }
    }
}

/// The parts of `K_2` (per `Omega^2`, on the system's DOFs): the boom's prestress geometric
/// stiffness (with the rigid-link term of [`Prestress::ConsistentRigidSection`]), the tip
/// body's centrifugal terms on its masters; the boom's spin softening is the rest.
pub(crate) struct SpinStiffnessParts {
    /// The prestress's geometric stiffness.
    pub prestress: Csc,
    /// The rigid-link term of the fitting's reactions (masters' rotation block), zero unless
    /// the load goes through the rigid section.
    pub rigid_link: Matrix6<f64>,
    /// The body's softening and rotational stiffening on its masters.
    pub tip_body: Option<Matrix6<f64>>,
}

/// The body's spin-dependent matrices on its 6 master DOFs.
struct BodyMatrices {
    mass: Matrix6<f64>,
    k2: Matrix6<f64>,
    g1: Matrix6<f64>,
}

impl BodyMatrices {
    fn of(body: &TipBody, axis: &Vector3<f64>, tip_radius_m: f64) -> BodyMatrices {
        BodyMatrices {
            mass: body.mass_matrix(),
            k2: body.softening_per_omega2(axis)
                + body.rotational_stiffening_per_omega2(axis, tip_radius_m),
            g1: body.coriolis_per_omega(axis),
        }
    }
}

impl<'a> SpinningSystem<'a> {
    /// Assembles the spin-independent matrices (one static solve for the consistent
    /// prestress).
    pub fn assemble(
        model: &'a BeamModel,
        setup: &SpinSetup,
        par: Par,
    ) -> Result<SpinningSystem<'a>, EigenError> {
        Self::assemble_with(model, None, setup, par)
    }

    /// [`SpinningSystem::assemble`] on a shared model, whose factor of `K_e` the consistent
    /// prestress' static solve takes (`rest.rs`).
    pub fn assemble_shared(
        shared: &'a SharedModel,
        setup: &SpinSetup,
        par: Par,
    ) -> Result<SpinningSystem<'a>, EigenError> {
        Self::assemble_with(&shared.model, Some(shared), setup, par)
    }

    fn assemble_with(
        model: &'a BeamModel,
        shared: Option<&SharedModel>,
        setup: &SpinSetup,
        par: Par,
    ) -> Result<SpinningSystem<'a>, EigenError> {
        let axis = setup.hub.unit_axis();
        let r0 = setup.hub.base_radius_m;
        let tip_radius = r0 + model.spec.length_m;
        let (softening, g1) = softening_and_coriolis(model, &axis);
        let mut prestress = model.pattern.zeros();
        let mut rigid_link = Matrix6::zeros();

        let t0 = Instant::now();
        let body_load = setup
            .tip
            .map(|b| b.centrifugal_load_per_omega2(&axis, tip_radius));
        match (setup.prestress, &body_load) {
            (Prestress::Analytic, _) => {
                // The body's radial pull is the y component of its centrifugal load.
                let tip_pull = body_load.map_or(0.0, |f| f[1]);
                add_analytic_geometric(model, &axis, r0, tip_pull, &mut prestress);
            }
            (Prestress::ConsistentRigidSection, Some(fm)) => {
                rigid_link =
                    add_rigid_section_geometric(model, &axis, r0, fm, par, &mut prestress)?;
            }
            (Prestress::Consistent | Prestress::ConsistentRigidSection, _) => {
                let factor = shared.map(|s| s.stiffness_factor(par)).transpose()?;
                add_consistent_geometric(
                    model,
                    &axis,
                    r0,
                    body_load.as_ref(),
                    factor.as_deref(),
                    par,
                    &mut prestress,
                )?;
            }
        }
        let prestress_seconds = t0.elapsed().as_secs_f64();
        let k2: Vec<f64> = softening
            .iter()
            .zip(&prestress)
            .map(|(a, b)| a + b)
            .collect();

        let k2 = model.pattern.to_sparse_pruned(&k2);
        let prestress = model.pattern.to_sparse_pruned(&prestress);
        let g1 = model.pattern.to_sparse_pruned(&g1);
        let tip = setup.tip.map(|_| TipCondensation::new(model));
        let body = setup.tip.map(|b| BodyMatrices::of(&b, &axis, tip_radius));
        let (stiffness, mass, k2, g1, prestress) = match (&tip, &body) {
            (Some(t), Some(b)) => (
                t.condense(&model.stiffness, None, true),
                t.condense(&model.mass, Some(&b.mass), false),
                t.condense(&k2, Some(&(b.k2 + rigid_link)), false),
                t.condense(&g1, Some(&b.g1), false),
                t.condense(&prestress, None, false),
            ),
            _ => (
                model.stiffness.clone(),
                model.mass.clone(),
                k2,
                g1,
                prestress,
            ),
        };
        let k2_parts = SpinStiffnessParts {
            prestress,
            rigid_link,
            tip_body: body.as_ref().map(|b| b.k2),
        };
        Ok(SpinningSystem {
            model,
            setup: *setup,
            stiffness,
            mass,
            k2,
            g1,
            tip,
            prestress_seconds,
            k2_parts,
            stiffness_factor: std::sync::OnceLock::new(),
            cholesky_pattern: std::sync::OnceLock::new(),
            rest: None,
        })
    }

    /// Number of DOFs of the system.
    pub fn dim(&self) -> usize {
        self.stiffness.nrows()
    }

    /// The Cholesky factor of `K_e`, factored once per system: the reduced basis' Krylov
    /// vectors and the static response both solve with it (a second factorization was 2 % of
    /// the paper study's CPU).
    pub fn stiffness_factor(&self, par: Par) -> Result<&SparseCholesky, EigenError> {
        if let Some(f) = self.stiffness_factor.get() {
            return Ok(f);
        }
        let make = || SparseCholesky::on_pattern(self.cholesky_pattern()?, &self.stiffness, par);
        let factor = match &self.rest {
            Some(entry) => entry.factor(make)?,
            None => Arc::new(make()?),
        };
        Ok(self.stiffness_factor.get_or_init(|| factor))
    }

    /// Takes the factor of `K_e`, its pattern, the modes at rest and the coarser models'
    /// restrictions of `K_e` and `M` from `share` (made there by the first system that needs
    /// them: `rest.rs`); nothing is computed now beyond finding the entry.
    pub fn share_rest(&mut self, share: &RestShare) {
        self.rest = Some(share.entry(self));
    }

    /// The rest entry of [`SpinningSystem::share_rest`].
    pub(crate) fn rest_entry(&self) -> Option<&RestEntry> {
        self.rest.as_deref()
    }

    /// The symbolic factorization of `K_e`'s pattern, made once per system: every matrix
    /// the system factors or counts the inertia of (`K_e`, `K(Omega) = K_e + Omega^2 K_2`) is
    /// on it (`sparse::combine`). Made anew by each of the stiffness factor, the static
    /// response and the divergence count, the symbolic step was 3 % of the paper study's CPU
    /// (`perf`; 7 ms each on the paper's boom).
    pub fn cholesky_pattern(&self) -> Result<&CholeskyPattern, EigenError> {
        if let Some(p) = self.cholesky_pattern.get() {
            return Ok(p);
        }
        let pattern = match &self.rest {
            Some(entry) => entry.pattern()?,
            None => CholeskyPattern::new(&self.stiffness)?,
        };
        Ok(self.cholesky_pattern.get_or_init(|| pattern))
    }

    /// Drops the factor of [`SpinningSystem::stiffness_factor`] (made again on next use).
    pub fn release_stiffness_factor(&mut self) {
        self.stiffness_factor.take();
    }

    /// `K(Omega) = K_e + Omega^2 K_2`.
    pub fn stiffness_at(&self, spin_rad_s: f64) -> Result<Csc, EigenError> {
        Ok(combine(
            &self.stiffness,
            &[(spin_rad_s * spin_rad_s, &self.k2)],
        )?)
    }

    /// Lowest modes of the undamped problem `K(Omega) phi = w^2 M phi` (`coriolis: false`).
    /// Beyond a divergence speed `K(Omega)` is indefinite: the solve is then shifted below the
    /// negative eigenvalues (`-4^k Omega^2`, [`MAX_SHIFT_STEPS`]), which come out as `w^2 < 0`.
    pub fn undamped_modes(
        &self,
        spin_rad_s: f64,
        opts: &EigenOptions,
    ) -> Result<Modes, EigenError> {
        // At rest and unshifted the pencil's factor is `K_e`'s, which the reduced basis and
        // the static response factor anyway: shared (one sparse factorization less per
        // analysis, 0.24 s of the paper study's 14 s summed over its 12 analyses).
        let sparse = opts.method_for(self.dim()) == EigenMethod::SparseShiftInvertLanczos;
        if spin_rad_s == 0.0 && opts.shift == 0.0 && sparse {
            let make = || {
                let chol = self.stiffness_factor(opts.par)?;
                lowest_modes_factored(&self.stiffness, self.pencil_mass(), chol, opts)
            };
            return match &self.rest {
                Some(entry) => entry.modes_at_rest(opts, make),
                None => make(),
            };
        }
        undamped_modes_of(
            &self.stiffness,
            &self.k2,
            self.pencil_mass(),
            spin_rad_s,
            opts,
        )
    }

    /// `M` for the eigensolvers: without a tip body it is the beam's consistent mass, whose
    /// products read its scalar matrix (`pencil::Mass`); the tip body's condensed masters
    /// couple components.
    pub(crate) fn pencil_mass(&self) -> Mass<'_> {
        match self.tip {
            None => Mass::component_diagonal(&self.mass, &self.model.mass_scalar),
            Some(_) => (&self.mass).into(),
        }
    }

    /// Scales one part of `K_2` by `factor` (what the sensitivity of
    /// `post/sensitivity.rs` linearizes; checked against it by finite differences in
    /// `tests/validation_near_cancellation.rs`).
    pub fn scale_spin_part(
        &mut self,
        part: SpinStiffnessPart,
        factor: f64,
    ) -> Result<(), PatternMismatch> {
        let n = self.dim();
        let masters = |b: &Matrix6<f64>| -> Csc {
            let first = n - 6;
            let t: Vec<Triplet<usize, usize, f64>> = (0..36)
                .map(|k| Triplet::new(first + k / 6, first + k % 6, b[(k / 6, k % 6)]))
                .collect();
            Csc::try_new_from_triplets(n, n, &t)
                .unwrap_or_else(|_| unreachable!("indices are in range by construction"))
        };
        let parts = &mut self.k2_parts;
        let link = self.tip.as_ref().map(|_| masters(&parts.rigid_link));
        let body = match (&self.tip, &parts.tip_body) {
            (Some(_), Some(b)) => Some(masters(b)),
            _ => None,
        };
        let d = factor - 1.0;
        let mut terms: Vec<(f64, &Csc)> = Vec::new();
        match part {
            SpinStiffnessPart::Prestress => {
                terms.push((d, &parts.prestress));
                terms.extend(link.iter().map(|l| (d, l)));
            }
            SpinStiffnessPart::TipBody => terms.extend(body.iter().map(|b| (d, b))),
            SpinStiffnessPart::SpinSoftening => {
                // Softening = K_2 - prestress - link - body.
                terms.push((-d, &parts.prestress));
                terms.extend(link.iter().map(|l| (-d, l)));
                terms.extend(body.iter().map(|b| (-d, b)));
            }
        }
        let mut k2 = combine(&self.k2, &terms)?;
        if part == SpinStiffnessPart::SpinSoftening {
            k2 = combine(&k2, &[(d, &self.k2)])?;
        }
        self.k2 = k2;
        match part {
            SpinStiffnessPart::Prestress => {
                parts.prestress = combine(&parts.prestress, &[(d, &parts.prestress)])?;
                parts.rigid_link *= factor;
            }
            SpinStiffnessPart::TipBody => {
                if let Some(b) = parts.tip_body.as_mut() {
                    *b *= factor;
                }
            }
            SpinStiffnessPart::SpinSoftening => {}
        }
        Ok(())
    }

    /// A system vector on the model's free DOFs (the tip node's coefficients restored).
    pub fn expand(&self, v: &[f64]) -> Vec<f64> {
        match &self.tip {
            Some(t) => t.expand(v),
            None => v.to_vec(),
        }
    }

    /// The tip body's master DOFs `[a; v]` of a system vector, if there is a tip body.
    pub fn tip_masters(&self, v: &[f64]) -> Option<Vector6<f64>> {
        self.tip.as_ref().map(|t| t.masters(v))
    }
}

/// Lowest modes of `(K_e + Omega^2 K_2) phi = w^2 M phi` for any matrices on one system's
/// DOFs (`K_2`'s pattern inside `K_e`'s): the spinning system's, or a coarser Galerkin model
/// of it ([`super::coarse`]). Beyond a divergence speed the solve is shifted below the negative
/// eigenvalues (`-4^k Omega^2`, [`MAX_SHIFT_STEPS`]), which come out as `w^2 < 0`.
pub(crate) fn undamped_modes_of<'a>(
    stiffness: &Csc,
    k2: &Csc,
    mass: impl Into<Mass<'a>>,
    spin_rad_s: f64,
    opts: &EigenOptions,
) -> Result<Modes, EigenError> {
    let mass = mass.into();
    let omega2 = spin_rad_s * spin_rad_s;
    let k = combine(stiffness, &[(omega2, k2)])?;
    let mut last = None;
    let ladder = std::iter::once(0.0).chain((0..=MAX_SHIFT_STEPS).map(|k| 4f64.powi(k)));
    for scale in ladder {
        if scale > 0.0 && omega2 == 0.0 {
            break;
        }
        let shifted = EigenOptions {
            shift: opts.shift - scale * omega2,
            ..*opts
        };
        match lowest_modes(&k, mass, &shifted) {
            Err(e @ EigenError::NotPositiveDefinite { .. }) => last = Some(e),
            other => return other,
        }
    }
    Err(last.unwrap_or(EigenError::NotPositiveDefinite { shift: opts.shift }))
}

/// Spin softening `-<rho F F> (I - n n^T)` and Coriolis `2 <rho F F> n~` (per `Omega^2`,
/// `Omega`), in pattern order.
fn softening_and_coriolis(model: &BeamModel, axis: &Vector3<f64>) -> (Vec<f64>, Vec<f64>) {
    let softening = -perpendicular_projector(axis);
    let coriolis = axis.cross_matrix() * 2.0;
    let pattern = &model.pattern;
    let mut k2 = pattern.zeros();
    let mut g1 = pattern.zeros();
    let si = &model.integrals;
    for e in 0..model.mesh.elements() {
        let map = model.dofs.element_map(&model.mesh, e);
        let axial = AxialIntegrals::new(model.spec.element_kind, model.mesh.element_length(e));
        pattern.add_product(&mut k2, &map, &si.mass, &axial, 0, &softening);
        pattern.add_product(&mut g1, &map, &si.mass, &axial, 0, &coriolis);
    }
    (k2, g1)
}
