//! The satellite built from its parts in one call: each distinct boom's clamped system, its
//! couplings and its component basis once, reused by every boom that uses it
//! (docs/satellite.md section 6).

use super::assembly::{BoomMount, Component, Layout, SatelliteError, SatelliteSystem, SpinModel};
use super::coupling::{boom_properties, BoomCoupling};
use super::cyclic::CyclicSymmetry;
use super::hub::MassProperties;
use crate::solver::discretization::model::BeamModel;
use crate::solver::linalg::pencil::{EigenError, EigenOptions};
use crate::solver::linalg::sparse::column;
use crate::solver::post::classify::RigidFields;
use crate::solver::post::reduced_classifier::ReducedClassifier;
use crate::solver::qep::reduced::ReducedBasis;
use crate::solver::spinning::coarse::{CoarseSystem, Coarsening};
use crate::solver::spinning::rigid_body::TipBody;
use crate::solver::spinning::system::{Hub, Prestress, SpinSetup, SpinningSystem};
use faer::{Mat, Par};
use nalgebra::Vector3;
use std::time::Instant;

/// Base radii of equal booms may differ by this fraction of the largest before they are
/// different components (round-off of a symmetric pattern's trigonometry).
const EQUAL_BOOM_TOLERANCE: f64 = 1e-9;

/// A distinct boom: its model, tip body and prestress model.
#[derive(Clone, Copy)]
pub struct BoomKind<'a> {
    /// The clamped beam model.
    pub model: &'a BeamModel,
    /// The tip body, if any.
    pub tip: Option<TipBody>,
    /// The prestress model.
    pub prestress: Prestress,
}

/// How each component is represented.
#[derive(Clone, Debug)]
pub enum ComponentBasis {
    /// Every DOF of the clamped boom (dense; small models, checks).
    FullOrder,
    /// The sweep's reduced basis: undamped clamped modes at the anchors, the static Krylov
    /// vectors of `ReducedBasis::build`, and the static responses to the six root couplings
    /// of each matrix.
    Reduced {
        /// Anchor spin rates [rad/s].
        anchors_rad_s: Vec<f64>,
        /// Clamped modes per anchor.
        modes: usize,
        /// Coriolis Krylov vectors.
        coriolis: bool,
        /// Eigen options of the clamped solves.
        opts: EigenOptions,
    },
}

/// A built satellite.
pub struct Satellite {
    /// The coupled system.
    pub system: SatelliteSystem,
    /// The distinct components, in the order of `kinds`.
    pub components: Vec<Component>,
    /// Seconds spent on each component (system, couplings, basis).
    pub component_seconds: Vec<f64>,
    /// Per component, the class energies of its reduced basis, so that a coupled mode's boom
    /// motion gets the clamped boom's class names (`bending-z 1`); `None` for a full-order
    /// component (a check's basis, never a request's).
    pub classifiers: Vec<Option<ReducedClassifier>>,
    /// Per component, its basis on the boom model's DOFs (for mode shapes); `None` for a
    /// full-order component.
    pub shape_bases: Vec<Option<ShapeBasis>>,
    /// The same satellite with every boom's space coarsened (Taylor order N - 1, then the
    /// mesh with neighbouring elements merged), for the error estimate of the coupled modes;
    /// empty unless asked for ([`build_satellite_with_coarser`]).
    pub coarser: Vec<CoarserSatellite>,
}

/// The satellite with its booms' models coarsened one way: each component basis carried to
/// the coarser boom model by its energy projection (`CoarseSystem::energy_projection`), the
/// hub and the layout unchanged. A boom kind without that coarsening (order 1, or one
/// element) keeps its own component.
pub struct CoarserSatellite {
    /// How the booms were coarsened (the first kind's; every kind is coarsened the same way).
    pub coarsening: Coarsening,
    /// The coupled system on the coarsened components.
    pub system: SatelliteSystem,
}

/// A component's reduced basis where a mode shape needs it: each basis vector on the boom
/// model's DOFs (the tip body's constraint expanded) and the tip body's master motion.
pub struct ShapeBasis {
    /// Model DOFs x basis vectors.
    pub model_vectors: Mat<f64>,
    /// Per basis vector, the tip body's `[a; v]` (translation, rotation), if it has one.
    pub tip_masters: Option<Vec<nalgebra::Vector6<f64>>>,
}

impl ShapeBasis {
    /// `V y` on the model's DOFs as real and imaginary parts, and the tip body's masters of
    /// each; `None` for coordinates of another length.
    #[allow(clippy::type_complexity)]
    pub fn lift(
        &self,
        y: &[faer::c64],
    ) -> Option<(
        Vec<f64>,
        Vec<f64>,
        Option<(nalgebra::Vector6<f64>, nalgebra::Vector6<f64>)>,
    )> {
        let (n, r) = (self.model_vectors.nrows(), self.model_vectors.ncols());
        if y.len() != r {
            return None;
        }
        let mut re = vec![0.0; n];
        let mut im = vec![0.0; n];
        for (j, yj) in y.iter().enumerate() {
            for i in 0..n {
                let v = self.model_vectors[(i, j)];
                re[i] += v * yj.re;
                im[i] += v * yj.im;
            }
        }
        let tip = self.tip_masters.as_ref().map(|t| {
            let mut a = nalgebra::Vector6::zeros();
            let mut b = nalgebra::Vector6::zeros();
            for (yj, m) in y.iter().zip(t) {
                a += m * yj.re;
                b += m * yj.im;
            }
            (a, b)
        });
        Some((re, im, tip))
    }
}

/// Builds the satellite: `hub` about the satellite frame's origin, `kinds` the distinct booms,
/// `booms[b] = (kind index, mount)`.
pub fn build_satellite(
    hub: &MassProperties,
    kinds: &[BoomKind<'_>],
    booms: &[(usize, BoomMount)],
    axis: &Vector3<f64>,
    spin: SpinModel,
    basis: &ComponentBasis,
    par: Par,
) -> Result<Satellite, SatelliteError> {
    build_satellite_with_coarser(hub, kinds, booms, axis, spin, basis, par, false)
}

/// [`build_satellite`], and with `coarser` (and a reduced basis) the coarsened satellites of
/// [`Satellite::coarser`] as well: per component two sparse factorizations and solves and a
/// second orthonormalization and projection of its basis, no new assembly or eigen-solve.
#[allow(clippy::too_many_arguments)]
pub fn build_satellite_with_coarser(
    hub: &MassProperties,
    kinds: &[BoomKind<'_>],
    booms: &[(usize, BoomMount)],
    axis: &Vector3<f64>,
    spin: SpinModel,
    basis: &ComponentBasis,
    par: Par,
    coarser: bool,
) -> Result<Satellite, SatelliteError> {
    let props = kind_properties(kinds);
    let parts: Vec<(MassProperties, BoomMount)> =
        booms.iter().map(|(k, m)| (props[*k], *m)).collect();
    let layout = Layout::new(hub, &parts, axis)?;
    let mut components = Vec::with_capacity(kinds.len());
    let mut component_seconds = Vec::with_capacity(kinds.len());
    let mut classifiers = Vec::with_capacity(kinds.len());
    let mut shape_bases = Vec::with_capacity(kinds.len());
    // Per coarsening (order, mesh), per kind: the coarsened component, if the kind has one.
    let mut coarse_failed = false;
    let mut coarse_components: [Vec<Option<(Coarsening, Component)>>; 2] = [
        Vec::with_capacity(kinds.len()),
        Vec::with_capacity(kinds.len()),
    ];
    for (k, kind) in kinds.iter().enumerate() {
        let hub = kind_hub(k, booms, &layout)?;
        let t0 = Instant::now();
        let setup = SpinSetup {
            hub,
            tip: kind.tip,
            prestress: kind.prestress,
        };
        let sys = SpinningSystem::assemble(kind.model, &setup, par)?;
        let coupling = BoomCoupling::new(&sys);
        let component = match basis {
            ComponentBasis::FullOrder => {
                classifiers.push(None);
                shape_bases.push(None);
                Component::full_order(&sys, &coupling)
            }
            ComponentBasis::Reduced {
                anchors_rad_s,
                modes,
                coriolis,
                opts,
            } => {
                let rb =
                    component_basis(&sys, &coupling, anchors_rad_s, (*modes, *coriolis), opts)?;
                let rigid = RigidFields::new(&kind.model.basis, &kind.model.integrals.mass);
                classifiers.push(Some(ReducedClassifier::for_basis(&sys, &rb, &rigid)?));
                shape_bases.push(Some(shape_basis(&sys, &rb, kind)));
                if coarser && !coarse_failed {
                    // A coarser model that cannot be made (a factorization that fails) leaves
                    // the satellite without its error estimate, never fails the build; a
                    // cancellation stops it.
                    match coarsened_components(&sys, &coupling, &rb, anchors_rad_s, par) {
                        Ok(both) => {
                            for (slot, c) in both.into_iter().enumerate() {
                                coarse_components[slot].push(c);
                            }
                        }
                        Err(EigenError::Interrupted) => return Err(EigenError::Interrupted.into()),
                        Err(_) => coarse_failed = true,
                    }
                }
                Component::reduced(&coupling, &rb)
            }
        };
        component_seconds.push(t0.elapsed().as_secs_f64());
        components.push(component);
    }
    let mut system = SatelliteSystem::assemble(&layout, &components, booms, spin);
    // Equal booms in a symmetric pattern: solved by cyclic families (docs/satellite.md
    // section 12); any other satellite keeps the dense coupled problem.
    system.cyclic = CyclicSymmetry::detect(&system, &components, booms);
    let coarse_components = if coarse_failed {
        [Vec::new(), Vec::new()]
    } else {
        coarse_components
    };
    let coarser = coarser_satellites(coarse_components, &components, &layout, booms, spin);
    Ok(Satellite {
        system,
        components,
        component_seconds,
        classifiers,
        shape_bases,
        coarser,
    })
}

/// Each kind's boom and tip body about its root, boom frame.
fn kind_properties(kinds: &[BoomKind<'_>]) -> Vec<MassProperties> {
    kinds
        .iter()
        .map(|k| {
            let mut p = boom_properties(k.model);
            if let Some(t) = &k.tip {
                p = p.plus(&MassProperties::of_tip(
                    t,
                    Vector3::new(0.0, k.model.spec.length_m, 0.0),
                ));
            }
            p
        })
        .collect()
}

/// The hub kind `k`'s booms see (base radius and spin axis in the boom frame): each kind is
/// one component only if all its booms see the same hub.
fn kind_hub(
    k: usize,
    booms: &[(usize, BoomMount)],
    layout: &Layout,
) -> Result<Hub, SatelliteError> {
    let first = booms.iter().position(|(kk, _)| *kk == k);
    let Some(first) = first else {
        return Err(SatelliteError::UnusedKind { kind: k });
    };
    let (r0, axis_b) = (layout.base_radius_m[first], layout.axis_in_boom[first]);
    for (b, (kk, _)) in booms.iter().enumerate() {
        let same = (layout.base_radius_m[b] - r0).abs() <= EQUAL_BOOM_TOLERANCE * r0.abs().max(1.0)
            && (layout.axis_in_boom[b] - axis_b).norm() <= EQUAL_BOOM_TOLERANCE;
        if *kk == k && !same {
            return Err(SatelliteError::UnequalBooms { kind: k, boom: b });
        }
    }
    Ok(Hub {
        base_radius_m: r0,
        axis: axis_b,
    })
}

/// A component's reduced basis: the clamped modes at the anchors, with the static responses
/// to the 18 root-coupling columns (mass, `K_2`, `G_1`) as loads.
fn component_basis(
    sys: &SpinningSystem<'_>,
    coupling: &BoomCoupling,
    anchors_rad_s: &[f64],
    (modes, coriolis): (usize, bool),
    opts: &EigenOptions,
) -> Result<ReducedBasis, EigenError> {
    let mut loads = Vec::with_capacity(18);
    for c in [&coupling.mass, &coupling.k2, &coupling.g1] {
        for j in 0..6 {
            loads.push(column(c.as_ref(), j));
        }
    }
    ReducedBasis::build_with_loads(sys, anchors_rad_s, modes, coriolis, opts, &loads)
}

/// The basis vectors on the boom model's DOFs and the tip body's masters, for mode shapes.
fn shape_basis(sys: &SpinningSystem<'_>, rb: &ReducedBasis, kind: &BoomKind<'_>) -> ShapeBasis {
    let vectors: Vec<Vec<f64>> = (0..rb.len())
        .map(|j| sys.expand(&rb.basis_vector(j)))
        .collect();
    let n = vectors.first().map_or(0, Vec::len);
    ShapeBasis {
        model_vectors: Mat::from_fn(n, vectors.len(), |i, j| vectors[j][i]),
        tip_masters: kind.tip.map(|_| {
            (0..rb.len())
                .filter_map(|j| sys.tip_masters(&rb.basis_vector(j)))
                .collect()
        }),
    }
}

/// The component on the lower-order and on the coarser-mesh model (`None` where the kind has
/// no such model): the basis carried over by the energy projection.
type CoarsenedPair = [Option<(Coarsening, Component)>; 2];

/// A component's coarsened copies ([`CoarsenedPair`]).
fn coarsened_components(
    sys: &SpinningSystem<'_>,
    coupling: &BoomCoupling,
    rb: &ReducedBasis,
    anchors_rad_s: &[f64],
    par: Par,
) -> Result<CoarsenedPair, EigenError> {
    let coarsened = |c: Option<CoarseSystem>| -> Result<_, EigenError> {
        let Some(c) = c else { return Ok(None) };
        let x = c.energy_projection(sys, rb.v.as_ref(), par)?;
        let cols = (0..x.ncols()).map(|j| column(x.as_ref(), j)).collect();
        let rb_c = ReducedBasis::from_columns(sys, cols, anchors_rad_s, par)?;
        Ok(Some((c.coarsening, Component::reduced(coupling, &rb_c))))
    };
    CoarseSystem::lower_order(sys).and_then(|order| {
        let order = coarsened(order)?;
        let mesh = coarsened(CoarseSystem::coarser_mesh(sys)?)?;
        Ok([order, mesh])
    })
}

/// The coarsened satellites, one per coarsening some kind has: each kind's coarsened
/// component where it has one, its fine one otherwise.
fn coarser_satellites(
    coarse_components: [Vec<Option<(Coarsening, Component)>>; 2],
    components: &[Component],
    layout: &Layout,
    booms: &[(usize, BoomMount)],
    spin: SpinModel,
) -> Vec<CoarserSatellite> {
    coarse_components
        .into_iter()
        .filter_map(|per_kind| {
            let coarsening = per_kind.iter().flatten().map(|(c, _)| *c).next()?;
            let parts: Vec<Component> = per_kind
                .into_iter()
                .zip(components)
                .map(|(c, fine)| c.map_or_else(|| fine.clone(), |(_, c)| c))
                .collect();
            let mut system = SatelliteSystem::assemble(layout, &parts, booms, spin);
            system.cyclic = CyclicSymmetry::detect(&system, &parts, booms);
            Some(CoarserSatellite { coarsening, system })
        })
        .collect()
}
