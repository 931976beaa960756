//! Hub and booms in one gyroscopic system (docs/satellite.md sections 3-4).
//!
//! Coordinates: the hub's translation `a` and small rotation `v` about the satellite's centre
//! of mass (satellite frame), then for each boom the coordinates `eta` of its component model
//! (its clamped system's motion relative to the root, on a basis `V`: the reduced basis of a
//! sweep, or the identity for the full-order coupled model). The rigid satellite's own
//! matrices sit on `[a; v]` ([`RigidMatrices`]), each boom couples to the hub through its six
//! root columns ([`BoomCoupling`]) mapped by [`root_map`], and booms couple to each other only
//! through the hub. Two exact reductions follow:
//!
//! * the centre of mass moves as a free particle, decoupled from everything else (its roots
//!   are a defective pair at `+-i Omega` and a double zero): it is held fixed,
//!   `a = -(1/m) M_a,eta eta`, a congruence;
//! * the hub rotations are turned to the principal axes `(e_1, e_2, n)`; the spin angle
//!   `theta_3` is cyclic (no stiffness), so with zero change of the angular momentum about
//!   the spin axis it is eliminated by Routh's procedure at each spin rate (the spin-angle and
//!   spin-rate roots, a defective double zero, leave with it). At zero spin the two tilts are
//!   cyclic too and leave the same way (they are rigid rotations of a free body).
//!
//! What remains has the structure of `SpinningSystem` (`K_e + Omega^2 K_2`, `Omega G_1`, `M`)
//! and is solved by the structure-preserving dense QEP.

mod layout;
mod pairs;
mod routh;
mod shares;

pub use layout::Layout;
pub(crate) use pairs::pairs;
pub use routh::Routh;

use super::coupling::BoomCoupling;
use super::cyclic::{sparse_congruence, CyclicSymmetry, SparseColumn};
use super::hub::{root_map, MassProperties, RigidMatrices};
use crate::solver::linalg::congruence::{skew_part, symmetric_part};
use crate::solver::linalg::pencil::EigenError;
use crate::solver::linalg::sparse::dense_transpose_times;
use crate::solver::qep::dense::{verdict, QepMode, Verdict};
use crate::solver::qep::reduced::ReducedBasis;
use crate::solver::spinning::system::SpinningSystem;
use faer::linalg::matmul::matmul;
use faer::{c64, Accum, Mat, Par};
use nalgebra::{Matrix3, Vector3};

/// The spin axis must be a principal axis of the whole satellite: `|J n - (n^T J n) n|`
/// below this fraction of `|J|` (a steady spin about any other axis is not an equilibrium of
/// the undeformed satellite).
pub const PRINCIPAL_AXIS_TOLERANCE: f64 = 1e-9;
/// A boom must point radially away from the spin axis: the part of its root's position
/// perpendicular to both the axis and the boom below this fraction of the satellite's size
/// (otherwise the undeformed boom is not an equilibrium: its centrifugal load bends it). A
/// boom along the axis (its direction's part normal to it below this) must have its root on
/// the axis through the centre of mass to this fraction of the size.
pub const RADIAL_TOLERANCE: f64 = 1e-9;

/// Whether the hub's rotation is imposed or free.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SpinModel {
    /// The hub's rotation is imposed (infinite hub): every boom is clamped (today's model).
    Prescribed,
    /// The hub's six rigid DOFs join the model.
    Free,
}

/// Where a boom sits on the hub.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BoomMount {
    /// Root-section centroid in the satellite frame [m].
    pub root_m: Vector3<f64>,
    /// The boom's axes in the satellite frame (columns: boom x, y = along the boom, z).
    pub frame: Matrix3<f64>,
}

/// Why a satellite cannot be assembled.
#[derive(Debug, Clone, thiserror::Error)]
pub enum SatelliteError {
    /// The spin axis is not a principal axis of the whole satellite.
    #[error("the spin axis is not a principal axis of the satellite (|J n - (n.J n) n| / |J| = {defect:e})")]
    NotPrincipal {
        /// The relative defect.
        defect: f64,
    },
    /// A boom does not point radially away from the spin axis.
    #[error("boom {boom} does not point radially away from the spin axis (defect {defect_m:e} m)")]
    NotRadial {
        /// Index of the boom.
        boom: usize,
        /// The root's offset across the boom [m].
        defect_m: f64,
    },
    /// A boom kind is used by no boom.
    #[error("boom kind {kind} is used by no boom")]
    UnusedKind {
        /// Index of the kind.
        kind: usize,
    },
    /// Booms of one kind sit at different radii or see the spin axis differently.
    #[error("boom {boom} sees the hub differently from the first boom of kind {kind}")]
    UnequalBooms {
        /// Index of the kind.
        kind: usize,
        /// Index of the boom.
        boom: usize,
    },
    /// The inertia of the coordinates Routh's procedure eliminates (the spin angle, and at
    /// rest the tilts) is not positive definite, so they cannot be eliminated.
    #[error(
        "the satellite's inertia about its {coordinates} is not positive definite \
         (smallest pivot {pivot:e} kg m^2): the spin angle cannot be eliminated"
    )]
    CyclicInertia {
        /// Which coordinates ("spin axis" or "three axes").
        coordinates: &'static str,
        /// The smallest diagonal entry of the block [kg m^2].
        pivot: f64,
    },
    /// An eigen-solve failed.
    #[error(transparent)]
    Eigen(#[from] EigenError),
}

/// One distinct boom's component model: the clamped system projected on a basis `V`, and its
/// root couplings projected the same way.
#[derive(Clone)]
pub struct Component {
    /// Boom and tip body about the root centroid, boom frame.
    pub props: MassProperties,
    /// `V^T K_e V`, `V^T K_2 V`, `V^T G_1 V`, `V^T M V`.
    pub ke: Mat<f64>,
    /// See `ke`.
    pub k2: Mat<f64>,
    /// See `ke`.
    pub g1: Mat<f64>,
    /// See `ke`.
    pub m: Mat<f64>,
    /// `V^T C` of the mass, Coriolis and `K_2` couplings (r x 6).
    pub cm: Mat<f64>,
    /// See `cm`.
    pub cg: Mat<f64>,
    /// See `cm`.
    pub ck: Mat<f64>,
}

impl Component {
    /// The mass, Coriolis and `K_2` root couplings mapped to the satellite's masters `[a; v]`
    /// at the centre of mass by the boom's root map: `C root_map(F, r_root - c)` of each
    /// (`r x 6`), as the assembly and the modal model place them.
    pub fn couplings_about_centre(&self, mount: &BoomMount, layout: &Layout) -> [Mat<f64>; 3] {
        let phi6 = root_map(&mount.frame, &(mount.root_m - layout.centre_m));
        let phi = Mat::from_fn(6, 6, |i, j| phi6[(i, j)]);
        [&self.cm, &self.cg, &self.ck].map(|c| {
            let mut out = Mat::<f64>::zeros(c.nrows(), 6);
            matmul(
                out.as_mut(),
                Accum::Replace,
                c.as_ref(),
                phi.as_ref(),
                1.0,
                Par::Seq,
            );
            out
        })
    }

    /// The component on a sweep's reduced basis (clamped modes and static Krylov vectors).
    pub fn reduced(coupling: &BoomCoupling, rb: &ReducedBasis) -> Component {
        let v = rb.v.as_ref();
        let p = |c: &Mat<f64>| dense_transpose_times(v, c.as_ref(), Par::Seq);
        Component {
            props: coupling.props,
            ke: rb.ke.clone(),
            k2: rb.k2.clone(),
            g1: rb.g1.clone(),
            m: rb.m.clone(),
            cm: p(&coupling.mass),
            cg: p(&coupling.g1),
            ck: p(&coupling.k2),
        }
    }

    /// The full-order component (`V = I`, dense; for small models and checks).
    pub fn full_order(sys: &SpinningSystem<'_>, coupling: &BoomCoupling) -> Component {
        let dense = |a: &crate::solver::linalg::sparse::Csc| a.to_dense();
        Component {
            props: coupling.props,
            ke: symmetric_part(dense(&sys.stiffness).as_ref()),
            k2: symmetric_part(dense(&sys.k2).as_ref()),
            g1: skew_part(dense(&sys.g1).as_ref()),
            m: symmetric_part(dense(&sys.mass).as_ref()),
            cm: coupling.mass.clone(),
            cg: coupling.g1.clone(),
            ck: coupling.k2.clone(),
        }
    }

    /// Number of coordinates.
    pub fn len(&self) -> usize {
        self.m.nrows()
    }

    /// True for an empty component.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// The coupled satellite on its coordinates (module doc): `[theta_1, theta_2, theta_3, eta_1,
/// ..., eta_N]` for a free hub (centre of mass held), `[eta_1, ..., eta_N]` for a prescribed
/// spin.
pub struct SatelliteSystem {
    /// Prescribed or free.
    pub spin: SpinModel,
    /// Centre of mass, principal axes, base radii.
    pub layout: Layout,
    /// `K_e` [N/m, N m].
    pub ke: Mat<f64>,
    /// `K_2` per `Omega^2` [kg, kg m^2].
    pub k2: Mat<f64>,
    /// `G_1` per `Omega` (skew).
    pub g1: Mat<f64>,
    /// `M`.
    pub m: Mat<f64>,
    /// Number of hub coordinates (3 free, 0 prescribed).
    pub hub_dofs: usize,
    /// Per boom: its component index and its coordinates' range.
    pub blocks: Vec<(usize, std::ops::Range<usize>)>,
    /// The hub translation `a = A x` held by the centre of mass (3 x coordinates).
    pub translation: Mat<f64>,
    /// Equal booms in a rotationally symmetric pattern: the problem split into its cyclic
    /// families, which [`SatelliteSystem::modes_lowest`] and `rigid_roots::stability` solve
    /// instead of the dense problem (`None`: the dense path; set by `build_satellite`).
    pub cyclic: Option<CyclicSymmetry>,
}

/// One root of the coupled problem at one spin rate.
#[derive(Clone, Debug)]
pub struct SatelliteMode {
    /// `lambda` (`Im >= 0`; a real pair as `+a`) [rad/s].
    pub lambda: c64,
    /// The vector on all coordinates (the eliminated spin angle restored).
    pub vector: Vec<c64>,
    /// Stable / divergent / flutter.
    pub verdict: Verdict,
    /// Share of the kinetic energy in the rigid satellite's tilt `(theta_1, theta_2)`.
    pub tilt_share: f64,
    /// Share of the kinetic energy in the rigid satellite's spin-angle rotation `theta_3`.
    pub spin_angle_share: f64,
    /// Elastic energy over kinetic energy, `y^H K_e y / (|lambda|^2 y^H M y)`: 1 for a boom
    /// mode at zero spin, near 0 for a rigid-body root of a fast nutation (infinite at
    /// `lambda = 0`; it grows as `1 / |lambda|^2` for a slow one, which is why it does not
    /// identify the rigid roots).
    pub elastic_share: f64,
    /// The mode's rigid content, `0..1`: the `M`-orthogonal projection of `y` on the rigid
    /// satellite's tilts (`theta_1, theta_2` with every boom moving with the hub, `eta = 0`),
    /// `(P^T M y)^H (P^T M P)^-1 (P^T M y) / (y^H M y)` ([`SatelliteSystem::rigid_share`]).
    pub rigid_share: f64,
    /// The cyclic family the root was solved in (the symmetric path, [`CyclicSymmetry`]);
    /// `None` from the dense coupled problem.
    pub family: Option<usize>,
}

impl SatelliteMode {
    /// Frequency in the spinning frame [Hz].
    pub fn frequency_hz(&self) -> f64 {
        self.lambda.im / (2.0 * std::f64::consts::PI)
    }
}

/// The roots at one spin rate.
#[derive(Clone, Debug)]
pub struct SatelliteModes {
    /// Spin rate [rad/s].
    pub spin_rad_s: f64,
    /// All pairs, in frequency order.
    pub modes: Vec<SatelliteMode>,
    /// Tolerance on `Re(lambda)` [rad/s].
    pub tolerance: f64,
}

impl SatelliteModes {
    /// The roots of one spin rate in the order every reader takes them (by frequency, the
    /// faster-growing first at equal frequency), with the stability tolerance: the solve's,
    /// at most `STABILITY_TOLERANCE` of the largest root (and of 1 rad/s).
    pub(crate) fn in_order(spin_rad_s: f64, mut modes: Vec<SatelliteMode>, tol: f64) -> Self {
        modes.sort_by(|a, b| {
            a.lambda
                .im
                .total_cmp(&b.lambda.im)
                .then(b.lambda.re.total_cmp(&a.lambda.re))
        });
        let top = modes.iter().fold(1.0f64, |acc, m| acc.max(m.lambda.norm()));
        SatelliteModes {
            spin_rad_s,
            modes,
            tolerance: tol.min(crate::solver::qep::dense::STABILITY_TOLERANCE * top),
        }
    }
}

/// The satellite on all its coordinates `[a; v; eta_1; ...; eta_N]` before the reductions
/// (module doc): the rigid satellite's matrices on the hub's six, each boom's component on
/// its block and coupled to the hub through its root map.
struct Whole {
    /// Per boom: its component index and its coordinates' range (after the hub's six).
    blocks: Vec<(usize, std::ops::Range<usize>)>,
    ke: Mat<f64>,
    k2: Mat<f64>,
    g1: Mat<f64>,
    m: Mat<f64>,
}

impl Whole {
    /// Places the rigid satellite and every boom (see [`SatelliteSystem::assemble`]).
    fn assemble(layout: &Layout, components: &[Component], booms: &[(usize, BoomMount)]) -> Whole {
        let mut blocks = Vec::with_capacity(booms.len());
        let mut offset = 6;
        for (c, _) in booms {
            let r = components[*c].len();
            blocks.push((*c, offset..offset + r));
            offset += r;
        }
        let n = offset;
        let mut whole = Whole {
            blocks: Vec::new(),
            ke: Mat::<f64>::zeros(n, n),
            k2: Mat::<f64>::zeros(n, n),
            g1: Mat::<f64>::zeros(n, n),
            m: Mat::<f64>::zeros(n, n),
        };
        let rigid = RigidMatrices::about_centre_of_mass(&layout.totals, &layout.axis);
        for i in 0..6 {
            for j in 0..6 {
                whole.m[(i, j)] = rigid.mass[(i, j)];
                whole.g1[(i, j)] = rigid.g1[(i, j)];
                whole.k2[(i, j)] = rigid.k2[(i, j)];
            }
        }
        for ((c, range), (_, mount)) in blocks.iter().zip(booms) {
            whole.place_boom(&components[*c], mount, range.start, layout);
        }
        whole.blocks = blocks;
        whole
    }

    /// A boom's component on its block from row and column `r0`, and its root couplings
    /// (`C Phi`, `Phi` its root map about the centre of mass) in the hub's rows and columns.
    fn place_boom(&mut self, comp: &Component, mount: &BoomMount, r0: usize, layout: &Layout) {
        let (ke, k2, g1, m) = (&mut self.ke, &mut self.k2, &mut self.g1, &mut self.m);
        let [cm, cg, ck] = comp.couplings_about_centre(mount, layout);
        for i in 0..comp.len() {
            for j in 0..comp.len() {
                ke[(r0 + i, r0 + j)] = comp.ke[(i, j)];
                k2[(r0 + i, r0 + j)] = comp.k2[(i, j)];
                g1[(r0 + i, r0 + j)] = comp.g1[(i, j)];
                m[(r0 + i, r0 + j)] = comp.m[(i, j)];
            }
            for k in 0..6 {
                m[(r0 + i, k)] = cm[(i, k)];
                m[(k, r0 + i)] = cm[(i, k)];
                k2[(r0 + i, k)] = ck[(i, k)];
                k2[(k, r0 + i)] = ck[(i, k)];
                g1[(r0 + i, k)] = cg[(i, k)];
                g1[(k, r0 + i)] = -cg[(i, k)];
            }
        }
    }

    /// A prescribed spin: the hub's six coordinates dropped (every boom clamped).
    fn hub_prescribed(self, layout: &Layout) -> SatelliteSystem {
        let n = self.m.nrows();
        let keep = n - 6;
        let sub = |a: &Mat<f64>| Mat::from_fn(keep, keep, |i, j| a[(6 + i, 6 + j)]);
        SatelliteSystem {
            spin: SpinModel::Prescribed,
            layout: layout.clone(),
            ke: sub(&self.ke),
            k2: sub(&self.k2),
            g1: sub(&self.g1),
            m: sub(&self.m),
            hub_dofs: 0,
            blocks: self
                .blocks
                .into_iter()
                .map(|(c, r)| (c, r.start - 6..r.end - 6))
                .collect(),
            translation: Mat::zeros(3, keep),
            cyclic: None,
        }
    }

    /// A free hub: `[a; v; eta] = T [theta; eta]` with `v = Q theta` (the principal axes) and
    /// `a = -(1/m) M_a,eta eta` (the centre of mass held; `M_av = 0` about the centre of
    /// mass), the matrices' congruence by `T`.
    fn centre_of_mass_held(self, layout: &Layout) -> SatelliteSystem {
        let m = &self.m;
        let n = m.nrows();
        let mass = layout.totals.mass_kg;
        let keep = n - 3;
        let q = layout.principal;
        let mut t = Mat::<f64>::zeros(n, keep);
        for i in 0..3 {
            for j in 0..3 {
                t[(3 + i, j)] = q[(i, j)];
            }
        }
        for j in 3..keep {
            t[(j + 3, j)] = 1.0;
            for i in 0..3 {
                t[(i, j)] = -m[(i, j + 3)] / mass;
            }
        }
        let translation = Mat::from_fn(3, keep, |i, j| t[(i, j)]);
        // `T` has at most four entries per column: its congruence by columns costs
        // `O(n^2)` where the dense products cost `O(n^3)` (0.2 s of the build at
        // sixteen booms, docs/satellite.md section 12).
        let cols: Vec<SparseColumn> = (0..keep)
            .map(|j| {
                (0..n)
                    .filter(|&i| t[(i, j)] != 0.0)
                    .map(|i| (i, t[(i, j)]))
                    .collect()
            })
            .collect();
        let tat = |a: &Mat<f64>| sparse_congruence(a.as_ref(), &cols);
        SatelliteSystem {
            spin: SpinModel::Free,
            layout: layout.clone(),
            ke: symmetric_part(tat(&self.ke).as_ref()),
            k2: symmetric_part(tat(&self.k2).as_ref()),
            g1: skew_part(tat(&self.g1).as_ref()),
            m: symmetric_part(tat(m).as_ref()),
            hub_dofs: 3,
            blocks: self
                .blocks
                .into_iter()
                .map(|(c, r)| (c, r.start - 3..r.end - 3))
                .collect(),
            translation,
            cyclic: None,
        }
    }
}

impl SatelliteSystem {
    /// Assembles the satellite from distinct components and the booms using them
    /// (`booms[b] = (component index, mount)`); `layout` from [`Layout::new`] with the same
    /// booms (the components' systems must have been built with its base radii and axes).
    pub fn assemble(
        layout: &Layout,
        components: &[Component],
        booms: &[(usize, BoomMount)],
        spin: SpinModel,
    ) -> SatelliteSystem {
        let whole = Whole::assemble(layout, components, booms);
        match spin {
            SpinModel::Prescribed => whole.hub_prescribed(layout),
            SpinModel::Free => whole.centre_of_mass_held(layout),
        }
    }

    /// Number of coordinates.
    pub fn dim(&self) -> usize {
        self.m.nrows()
    }

    /// The coordinates eliminated by Routh's procedure at `spin_rad_s`: the spin angle, and at
    /// zero spin the two tilts as well (free hub only).
    pub fn cyclic(&self, spin_rad_s: f64) -> Vec<usize> {
        match (self.spin, spin_rad_s == 0.0) {
            (SpinModel::Prescribed, _) => vec![],
            (SpinModel::Free, false) => vec![2],
            (SpinModel::Free, true) => vec![0, 1, 2],
        }
    }

    /// `K(Omega)`, `G(Omega) (+ D)`, `M` after Routh's elimination of `cyclic`, and the map
    /// back: `q_c = -M_cc^-1 (M_cr + G_cr / lambda) q_r`.
    pub fn reduced_at(
        &self,
        spin_rad_s: f64,
        damping: Option<&Mat<f64>>,
    ) -> Result<Routh, SatelliteError> {
        let n = self.dim();
        let w2 = spin_rad_s * spin_rad_s;
        let k = Mat::from_fn(n, n, |i, j| self.ke[(i, j)] + w2 * self.k2[(i, j)]);
        let g = Mat::from_fn(n, n, |i, j| {
            spin_rad_s * self.g1[(i, j)] + damping.map_or(0.0, |d| d[(i, j)])
        });
        Routh::new(&k, &g, &self.m, &self.cyclic(spin_rad_s))
    }

    /// All undamped pairs at one spin rate, with their rigid-body shares.
    pub fn modes_at(&self, spin_rad_s: f64) -> Result<SatelliteModes, SatelliteError> {
        let routh = self.reduced_at(spin_rad_s, None)?;
        let (pairs, tol) = pairs(&routh, spin_rad_s, usize::MAX)?;
        let modes = pairs
            .into_iter()
            .map(|p| self.mode_of(&routh, p, tol))
            .collect();
        Ok(SatelliteModes {
            spin_rad_s,
            modes,
            tolerance: tol,
        })
    }

    /// The `wanted` lowest pairs (by `|lambda|`) at one spin rate, the tolerance taken over
    /// them: what a sweep reports and judges. Why not all: on the indefinite (inverted) path the
    /// top of a reduced basis is resolved only relative to the lowest root (measured on the
    /// minor-axis spinner of `energy_sink_flags_the_minor_axis_spinner`: a spurious
    /// `Re(lambda) ~ 1e3` at 2.1e6 rad/s), and it is not a boom mode anyway (the basis' top
    /// Ritz values are not converged). Only the kept pairs are restored and get their shares
    /// (all of them were 19 % of a four-boom sweep, `examples/bench_satellite`).
    pub fn modes_lowest(
        &self,
        spin_rad_s: f64,
        wanted: usize,
    ) -> Result<SatelliteModes, SatelliteError> {
        if let Some(c) = &self.cyclic {
            return c.modes_lowest(self, spin_rad_s, wanted);
        }
        let routh = self.reduced_at(spin_rad_s, None)?;
        let (mut pairs, tol) = pairs(&routh, spin_rad_s, wanted)?;
        pairs.sort_by(|a, b| a.lambda.norm().total_cmp(&b.lambda.norm()));
        pairs.truncate(wanted);
        let modes: Vec<SatelliteMode> = pairs
            .into_iter()
            .map(|p| self.mode_of(&routh, p, tol))
            .collect();
        Ok(SatelliteModes::in_order(spin_rad_s, modes, tol))
    }

    fn mode_of(&self, routh: &Routh, pair: QepMode, tol: f64) -> SatelliteMode {
        let vector = routh.restore(pair.lambda, &pair.vector);
        let (tilt_share, spin_angle_share) = self.hub_shares(&vector);
        let elastic_share = self.elastic_share(pair.lambda, &vector);
        let rigid_share = self.rigid_share(&vector);
        SatelliteMode {
            verdict: verdict(pair.lambda, tol),
            lambda: pair.lambda,
            vector,
            tilt_share,
            spin_angle_share,
            elastic_share,
            rigid_share,
            family: None,
        }
    }
}

#[cfg(test)]
mod tests;
