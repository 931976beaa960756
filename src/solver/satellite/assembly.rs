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

use super::coupling::BoomCoupling;
use super::cyclic::{rigid_share_of, sparse_congruence, CyclicSymmetry, SparseColumn};
use super::hub::{root_map, MassProperties, RigidMatrices};
use crate::solver::linalg::congruence::{complex_form, skew_part, symmetric_part};
use crate::solver::linalg::general;
use crate::solver::linalg::pencil::EigenError;
use crate::solver::linalg::sparse::dense_transpose_times;
use crate::solver::qep::dense::{solve_dense_qep_lowest, verdict, QepMode, Verdict};
use crate::solver::qep::reduced::ReducedBasis;
use crate::solver::spinning::system::SpinningSystem;
use faer::linalg::matmul::matmul;
use faer::linalg::solvers::Solve;
use faer::{c64, Accum, Mat, Par, Side};
use nalgebra::{Matrix3, SymmetricEigen, Vector3};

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

/// The layout of the undeformed satellite: its centre of mass, principal axes and, per boom,
/// the clamped system's hub (base radius and spin axis in the boom frame).
#[derive(Clone, Debug)]
pub struct Layout {
    /// Unit spin axis, satellite frame.
    pub axis: Vector3<f64>,
    /// Centre of mass in the satellite frame [m].
    pub centre_m: Vector3<f64>,
    /// The whole satellite about its centre of mass, satellite frame.
    pub totals: MassProperties,
    /// Principal axes `[e_1, e_2, n]` (columns), `n` the spin axis.
    pub principal: Matrix3<f64>,
    /// Principal inertias `[I_1, I_2, I_3]` about `e_1, e_2, n` [kg m^2].
    pub inertias_kg_m2: [f64; 3],
    /// Per boom: distance of the root from the spin axis [m].
    pub base_radius_m: Vec<f64>,
    /// Per boom: the spin axis in the boom frame.
    pub axis_in_boom: Vec<Vector3<f64>>,
}

impl Layout {
    /// The layout of a hub (properties about the satellite frame's origin) and booms (each
    /// with its properties about its root, boom frame).
    pub fn new(
        hub: &MassProperties,
        booms: &[(MassProperties, BoomMount)],
        axis: &Vector3<f64>,
    ) -> Result<Layout, SatelliteError> {
        let n = axis / axis.norm();
        let total = booms.iter().fold(*hub, |acc, (p, mount)| {
            acc.plus(&p.rotated(&mount.frame).shifted(&mount.root_m))
        });
        let centre = total.centre_m();
        let totals = total.shifted(&-centre);
        let j = totals.inertia_kg_m2();
        let jn = j * n;
        let i3 = n.dot(&jn);
        let defect = (jn - n * i3).norm() / j.norm().max(f64::MIN_POSITIVE);
        if defect > PRINCIPAL_AXIS_TOLERANCE {
            return Err(SatelliteError::NotPrincipal { defect });
        }
        // Principal axes in the plane normal to n: eigenvectors of P J P there.
        let t = if n.x.abs() < 0.9 {
            Vector3::x()
        } else {
            Vector3::y()
        };
        let t1 = (t - n * n.dot(&t)).normalize();
        let t2 = n.cross(&t1);
        let basis = Matrix3::from_columns(&[t1, t2, n]);
        let jb = basis.transpose() * j * basis;
        let sub = nalgebra::Matrix2::new(jb[(0, 0)], jb[(0, 1)], jb[(1, 0)], jb[(1, 1)]);
        let eig = SymmetricEigen::new(sub);
        let (k1, k2) = if eig.eigenvalues[0] <= eig.eigenvalues[1] {
            (0, 1)
        } else {
            (1, 0)
        };
        let e1 = t1 * eig.eigenvectors[(0, k1)] + t2 * eig.eigenvectors[(1, k1)];
        let e2 = n.cross(&e1);
        let principal = Matrix3::from_columns(&[e1, e2, n]);
        let size = booms
            .iter()
            .map(|(_, m)| (m.root_m - centre).norm())
            .fold(1.0f64, f64::max);
        let mut base_radius_m = Vec::with_capacity(booms.len());
        let mut axis_in_boom = Vec::with_capacity(booms.len());
        for (b, (_, mount)) in booms.iter().enumerate() {
            let along = mount.frame.column(1).into_owned();
            let r = mount.root_m - centre;
            let r_perp = r - n * n.dot(&r);
            // An axial boom (along the spin axis, docs/theory.md section 4.8): its root on the
            // axis through the centre of mass, base radius 0.
            let axial = (along - n * n.dot(&along)).norm() <= RADIAL_TOLERANCE;
            let r0 = if axial { 0.0 } else { r_perp.dot(&along) };
            let across = if axial {
                r_perp.norm()
            } else {
                (r_perp - along * r0).norm() + along.dot(&n).abs() * size
            };
            if across > RADIAL_TOLERANCE * size || r0 < -RADIAL_TOLERANCE * size {
                return Err(SatelliteError::NotRadial {
                    boom: b,
                    defect_m: across.max(-r0),
                });
            }
            base_radius_m.push(r0.max(0.0));
            axis_in_boom.push(mount.frame.transpose() * n);
        }
        Ok(Layout {
            axis: n,
            centre_m: centre,
            totals,
            principal,
            inertias_kg_m2: [eig.eigenvalues[k1], eig.eigenvalues[k2], i3],
            base_radius_m,
            axis_in_boom,
        })
    }

    /// The rigid-body nutation frequency in the spinning frame per unit spin,
    /// `sqrt((I3 - I1)(I3 - I2) / (I1 I2))`; `None` when the product is negative
    /// (intermediate axis: the rigid satellite diverges).
    pub fn rigid_nutation_ratio(&self) -> Option<f64> {
        let [i1, i2, i3] = self.inertias_kg_m2;
        let p = (i3 - i1) * (i3 - i2) / (i1 * i2);
        (p >= 0.0).then(|| p.sqrt())
    }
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

fn mat3_to_faer(
    a: &nalgebra::Matrix6<f64>,
    rows: std::ops::Range<usize>,
    cols: std::ops::Range<usize>,
) -> Mat<f64> {
    Mat::from_fn(rows.len(), cols.len(), |i, j| {
        a[(rows.start + i, cols.start + j)]
    })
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
        let mut blocks = Vec::with_capacity(booms.len());
        let mut offset = 6;
        for (c, _) in booms {
            let r = components[*c].len();
            blocks.push((*c, offset..offset + r));
            offset += r;
        }
        let n = offset;
        let (mut ke, mut k2, mut g1, mut m) = (
            Mat::<f64>::zeros(n, n),
            Mat::<f64>::zeros(n, n),
            Mat::<f64>::zeros(n, n),
            Mat::<f64>::zeros(n, n),
        );
        let rigid = RigidMatrices::about_centre_of_mass(&layout.totals, &layout.axis);
        for i in 0..6 {
            for j in 0..6 {
                m[(i, j)] = rigid.mass[(i, j)];
                g1[(i, j)] = rigid.g1[(i, j)];
                k2[(i, j)] = rigid.k2[(i, j)];
            }
        }
        for ((c, range), (_, mount)) in blocks.iter().zip(booms) {
            let comp = &components[*c];
            let phi6 = root_map(&mount.frame, &(mount.root_m - layout.centre_m));
            let phi = mat3_to_faer(&phi6, 0..6, 0..6);
            let times = |c: &Mat<f64>| -> Mat<f64> {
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
            };
            let (cm, cg, ck) = (times(&comp.cm), times(&comp.cg), times(&comp.ck));
            let r0 = range.start;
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
        match spin {
            SpinModel::Prescribed => {
                let keep = n - 6;
                let sub = |a: &Mat<f64>| Mat::from_fn(keep, keep, |i, j| a[(6 + i, 6 + j)]);
                SatelliteSystem {
                    spin,
                    layout: layout.clone(),
                    ke: sub(&ke),
                    k2: sub(&k2),
                    g1: sub(&g1),
                    m: sub(&m),
                    hub_dofs: 0,
                    blocks: blocks
                        .into_iter()
                        .map(|(c, r)| (c, r.start - 6..r.end - 6))
                        .collect(),
                    translation: Mat::zeros(3, keep),
                    cyclic: None,
                }
            }
            SpinModel::Free => {
                // [a; v; eta] = T [theta; eta]: v = Q theta, a = -(1/m) M_a,eta eta (the
                // centre of mass held; M_av = 0 about the centre of mass).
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
                    spin,
                    layout: layout.clone(),
                    ke: symmetric_part(tat(&ke).as_ref()),
                    k2: symmetric_part(tat(&k2).as_ref()),
                    g1: skew_part(tat(&g1).as_ref()),
                    m: symmetric_part(tat(&m).as_ref()),
                    hub_dofs: 3,
                    blocks: blocks
                        .into_iter()
                        .map(|(c, r)| (c, r.start - 3..r.end - 3))
                        .collect(),
                    translation,
                    cyclic: None,
                }
            }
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

    /// The rigid content of a mode (see [`SatelliteMode::rigid_share`]): the share of its
    /// `M`-norm that lies along the rigid satellite's tilts. Why this and not the hub's own
    /// energy: a boom mode of a free satellite carries no angular momentum at rest (it is
    /// `M`-orthogonal to the rigid rotations), so its projection is zero there and small at
    /// low spin, whatever the hub's share of its energy (a light hub turns a lot in the booms'
    /// torsion); a rigid root is nearly all projection (its booms deform quasi-statically).
    /// Unlike the elastic share it does not depend on how slow the root is (the
    /// minor-axis nutation at 0.1 Hz, docs/satellite.md section 5). Zero for a prescribed spin.
    pub fn rigid_share(&self, y: &[c64]) -> f64 {
        if self.hub_dofs == 0 || y.len() != self.dim() {
            return 0.0;
        }
        rigid_share_of(self.m.as_ref(), y)
    }

    /// `y^H K_e y / (|lambda|^2 y^H M y)` (see [`SatelliteMode::elastic_share`]).
    pub fn elastic_share(&self, lambda: c64, y: &[c64]) -> f64 {
        let quad = |a: &Mat<f64>| complex_form(y, a.as_ref()).re;
        let kinetic = lambda.norm_sqr() * quad(&self.m);
        if kinetic > 0.0 {
            quad(&self.ke) / kinetic
        } else {
            f64::INFINITY
        }
    }

    /// Kinetic-energy shares of the hub body itself (`hub` about the satellite frame's
    /// origin): `(whole, tilt, spin)`, each `x^H M_hub x / y^H M y` with the hub's motion
    /// `x = [a; v]` (`a` the translation the held centre of mass gives it, `v = Q theta`), the
    /// tilt with `theta_3 = 0`, the spin with `theta_1 = theta_2 = 0`. The whole is a part's
    /// kinetic energy over the total, in `[0, 1]`; [`SatelliteSystem::hub_shares`] is not (its
    /// block `M_hh` is the whole satellite carried rigidly, which the booms' relative motion
    /// can cancel: 2.7 on the CubeSat's collective in-plane mode). Zero for a prescribed spin.
    pub fn hub_body_shares(&self, hub: &MassProperties, y: &[c64]) -> (f64, f64, f64) {
        if self.hub_dofs == 0 || y.len() != self.dim() {
            return (0.0, 0.0, 0.0);
        }
        let m6 = hub.shifted(&-self.layout.centre_m).body().mass_matrix();
        let total = complex_form(y, self.m.as_ref()).re;
        if total <= 0.0 {
            return (0.0, 0.0, 0.0);
        }
        let q = self.layout.principal;
        let energy = |theta: [c64; 3], with_translation: bool| -> f64 {
            let mut x = [c64::new(0.0, 0.0); 6];
            if with_translation {
                for (i, xi) in x.iter_mut().take(3).enumerate() {
                    for (j, yj) in y.iter().enumerate() {
                        *xi += *yj * self.translation[(i, j)];
                    }
                }
            }
            for i in 0..3 {
                for (j, t) in theta.iter().enumerate() {
                    x[3 + i] += *t * q[(i, j)];
                }
            }
            let mut s = c64::new(0.0, 0.0);
            for i in 0..6 {
                for j in 0..6 {
                    s += x[i].conj() * x[j] * m6[(i, j)];
                }
            }
            s.re / total
        };
        let zero = c64::new(0.0, 0.0);
        (
            energy([y[0], y[1], y[2]], true),
            energy([y[0], y[1], zero], false),
            energy([zero, zero, y[2]], false),
        )
    }

    /// Kinetic-energy shares `(y_h^H M_hh y_h) / (y^H M y)` of the tilt and the spin angle.
    pub fn hub_shares(&self, y: &[c64]) -> (f64, f64) {
        if self.hub_dofs == 0 {
            return (0.0, 0.0);
        }
        let quad = |rows: std::ops::Range<usize>| -> f64 {
            let a = self
                .m
                .as_ref()
                .submatrix(rows.start, rows.start, rows.len(), rows.len());
            complex_form(&y[rows], a).re
        };
        let total = quad(0..self.dim());
        if total <= 0.0 {
            return (0.0, 0.0);
        }
        (quad(0..2) / total, quad(2..3) / total)
    }
}

/// The pairs of the reduced problem (at least the `count` lowest) and the tolerance.
///
/// A definite K goes to the structure-preserving inverted solve, which forms only the
/// `count` lowest pairs' vectors. An indefinite one (a minor-axis spin: the tilts have
/// negative stiffness) does not go to its general `lambda` path: with the stiff boom modes
/// in the problem its state matrix spans 1e7 rad/s and the rigid roots (a few rad/s) lost
/// their gyroscopic coupling (measured: the minor-axis nutation of
/// `rigid_booms_reproduce_eulers_equations` came out as the real root sqrt(-K/M) = 2.55
/// rad/s instead of 2.017i). The inverted linearization resolves the low end to round-off
/// relative to itself.
pub(super) fn pairs(
    routh: &Routh,
    spin_rad_s: f64,
    count: usize,
) -> Result<(Vec<QepMode>, f64), EigenError> {
    if routh.k.llt(Side::Lower).is_ok() {
        solve_dense_qep_lowest(
            routh.k.as_ref(),
            routh.g.as_ref(),
            Some(routh.m.as_ref()),
            count,
        )
    } else {
        solve_inverted(&routh.k, &routh.g, &routh.m, spin_rad_s, count)
    }
}

/// A gyroscopic system with cyclic coordinates eliminated (Routh), and how to restore them.
pub struct Routh {
    /// Reduced stiffness `K_rr - G_rc M_cc^-1 G_cr`.
    pub k: Mat<f64>,
    /// Reduced gyroscopic (and damping) matrix `G_rr - M_rc M_cc^-1 G_cr - G_rc M_cc^-1 M_cr`.
    pub g: Mat<f64>,
    /// Reduced mass `M_rr - M_rc M_cc^-1 M_cr`.
    pub m: Mat<f64>,
    cyclic: Vec<usize>,
    kept: Vec<usize>,
    /// `M_cc^-1 M_cr`, `M_cc^-1 G_cr`.
    mcr: Mat<f64>,
    gcr: Mat<f64>,
}

impl Routh {
    /// Eliminates the coordinates `cyclic` (rows and columns of `K` zero there, `G_cc = 0`)
    /// with their generalized momenta held at zero. `M_cc` must be positive definite (it is the
    /// whole satellite's inertia about those axes); otherwise the elimination has no meaning
    /// and [`SatelliteError::CyclicInertia`] says so (before, the identity stood in for
    /// `M_cc^-1` without a word).
    pub fn new(
        k: &Mat<f64>,
        g: &Mat<f64>,
        m: &Mat<f64>,
        cyclic: &[usize],
    ) -> Result<Routh, SatelliteError> {
        let n = k.nrows();
        let kept: Vec<usize> = (0..n).filter(|i| !cyclic.contains(i)).collect();
        let sub = |a: &Mat<f64>, r: &[usize], c: &[usize]| {
            Mat::from_fn(r.len(), c.len(), |i, j| a[(r[i], c[j])])
        };
        let (krr, grr, mrr) = (
            sub(k, &kept, &kept),
            sub(g, &kept, &kept),
            sub(m, &kept, &kept),
        );
        if cyclic.is_empty() {
            return Ok(Routh {
                k: krr,
                g: grr,
                m: mrr,
                cyclic: vec![],
                kept,
                mcr: Mat::zeros(0, n),
                gcr: Mat::zeros(0, n),
            });
        }
        let mcc = sub(m, cyclic, cyclic);
        let llt = mcc
            .llt(Side::Lower)
            .map_err(|_| SatelliteError::CyclicInertia {
                coordinates: if cyclic.len() == 1 {
                    "spin axis"
                } else {
                    "three axes"
                },
                pivot: (0..cyclic.len())
                    .map(|i| mcc[(i, i)])
                    .fold(f64::INFINITY, f64::min),
            })?;
        let solve = |b: Mat<f64>| -> Mat<f64> { llt.solve(b.as_ref()) };
        let mcr = solve(sub(m, cyclic, &kept));
        let gcr = solve(sub(g, cyclic, &kept));
        let (mrc, grc) = (sub(m, &kept, cyclic), sub(g, &kept, cyclic));
        let prod = |a: &Mat<f64>, b: &Mat<f64>| {
            let mut out = Mat::<f64>::zeros(a.nrows(), b.ncols());
            matmul(
                out.as_mut(),
                Accum::Replace,
                a.as_ref(),
                b.as_ref(),
                1.0,
                Par::Seq,
            );
            out
        };
        let (a1, a2, a3) = (prod(&mrc, &mcr), prod(&mrc, &gcr), prod(&grc, &mcr));
        let a4 = prod(&grc, &gcr);
        let r = kept.len();
        Ok(Routh {
            k: symmetric_part(Mat::from_fn(r, r, |i, j| krr[(i, j)] - a4[(i, j)]).as_ref()),
            g: Mat::from_fn(r, r, |i, j| grr[(i, j)] - a2[(i, j)] - a3[(i, j)]),
            m: symmetric_part(Mat::from_fn(r, r, |i, j| mrr[(i, j)] - a1[(i, j)]).as_ref()),
            cyclic: cyclic.to_vec(),
            kept,
            mcr,
            gcr,
        })
    }

    /// The full vector of a reduced eigenvector: `q_c = -(M_cc^-1 M_cr + M_cc^-1 G_cr / lambda) q_r`
    /// (at `lambda = 0` the velocity relation alone).
    pub fn restore(&self, lambda: c64, y: &[c64]) -> Vec<c64> {
        let n = self.kept.len() + self.cyclic.len();
        let mut out = vec![c64::new(0.0, 0.0); n];
        for (i, &k) in self.kept.iter().enumerate() {
            out[k] = y[i];
        }
        let inv = if lambda.norm() > 0.0 {
            c64::new(1.0, 0.0) / lambda
        } else {
            c64::new(0.0, 0.0)
        };
        for (c, &ci) in self.cyclic.iter().enumerate() {
            let mut s = c64::new(0.0, 0.0);
            for (i, yi) in y.iter().enumerate() {
                s += *yi * (inv * self.gcr[(c, i)] + self.mcr[(c, i)]);
            }
            out[ci] = -s;
        }
        out
    }
}

/// Roots below this fraction of the largest `|mu| = 1 / |lambda - sigma|` of the shifted
/// inverted linearization are the unresolved stiff end and are dropped (as in
/// `qep/reference.rs`).
const RESOLVED_FRACTION: f64 = 1e-6;

/// Doublings of the shift at most, from `Omega`, until `K + sigma^2 M` is positive definite.
const SHIFT_DOUBLINGS: usize = 64;

/// All resolved pairs of `(lambda^2 M + lambda G + K) phi = 0` for an indefinite (or
/// singular) `K`, from the inverted linearization about a real shift `sigma`: with `lambda =
/// sigma + nu`, `nu^2 M + nu (2 sigma M + G) + Q(sigma) = 0`, `Q(sigma) = sigma^2 M + sigma G +
/// K`, and `mu = 1 / nu` the eigenvalues of `[[-Q^-1 C, -Q^-1 M], [I, 0]]` (`C = 2 sigma M + G`;
/// the lower half of an eigenvector is `phi`; `Q^-1` by pivoted LU). The shift is the spin rate,
/// doubled until `K + sigma^2 M` (the symmetric part of `Q(sigma)`) is positive definite, so
/// that `Q(sigma)` is never singular: the rigid roots lie within `Omega` of the origin
/// (`|lambda| <= Omega` for the nutation), the boom modes above. Why a shift: about `sigma = 0`
/// a slow nutation (a near-isotropic hub: `|lambda| ~ 1e-5 Omega`) made every boom mode look
/// unresolved next to it (their `|mu|` below `1e-6` of its), and they were dropped: two booms on
/// an isotropic hub of 1000 kg m^2 gave one coupled mode instead of eight; a singular `K` (a
/// tie of two principal inertias) could not be inverted at all. The tolerance on `Re(lambda)`
/// is `STABILITY_TOLERANCE` times the largest resolved `|lambda|`.
fn solve_inverted(
    k: &Mat<f64>,
    g: &Mat<f64>,
    m: &Mat<f64>,
    spin_rad_s: f64,
    count: usize,
) -> Result<(Vec<QepMode>, f64), EigenError> {
    use crate::solver::qep::dense::STABILITY_TOLERANCE;
    let n = k.nrows();
    let mut sigma = spin_rad_s.abs().max(f64::MIN_POSITIVE.sqrt());
    let mut found = false;
    for _ in 0..SHIFT_DOUBLINGS {
        let s2 = sigma * sigma;
        if Mat::<f64>::from_fn(n, n, |i, j| k[(i, j)] + s2 * m[(i, j)])
            .llt(Side::Lower)
            .is_ok()
        {
            found = true;
            break;
        }
        sigma *= 2.0;
    }
    if !found {
        return Err(EigenError::NotPositiveDefinite {
            shift: -sigma * sigma,
        });
    }
    let q0 = Mat::<f64>::from_fn(n, n, |i, j| {
        sigma * sigma * m[(i, j)] + sigma * g[(i, j)] + k[(i, j)]
    });
    let lu = q0.partial_piv_lu();
    let rhs = Mat::<f64>::from_fn(n, 2 * n, |i, j| {
        if j < n {
            -(2.0 * sigma * m[(i, j)] + g[(i, j)])
        } else {
            -m[(i, j - n)]
        }
    });
    let x = lu.solve(rhs.as_ref());
    let a = Mat::<f64>::from_fn(2 * n, 2 * n, |i, j| {
        if i < n {
            x[(i, j)]
        } else {
            f64::from(u8::from(j == i - n))
        }
    });
    let (mu, u) = general::eigen(a.as_ref()).map_err(|_| EigenError::Dense)?;
    let mu_max = mu.iter().fold(0.0f64, |acc, v| acc.max(v.norm()));
    let mut out = Vec::new();
    for (i, v) in mu.iter().enumerate() {
        if v.norm() <= RESOLVED_FRACTION * mu_max || !v.re.is_finite() || !v.im.is_finite() {
            continue;
        }
        let l = c64::new(sigma, 0.0) + c64::new(1.0, 0.0) / *v;
        let real = l.im.abs() <= STABILITY_TOLERANCE * l.norm();
        if !((l.im > 0.0 && !real) || (real && l.re > 0.0)) {
            continue;
        }
        let vector: Vec<c64> = (0..n).map(|r| u[(n + r, i)]).collect();
        out.push(QepMode {
            lambda: if real { c64::new(l.re, 0.0) } else { l },
            vector,
        });
    }
    // Far from the shift the roots are resolved only relative to the nearest one: a root
    // `|lambda - sigma|` more than `SUSPECT_DISTANCE` times the nearest root's distance is kept
    // only if it solves the quadratic problem to `ROOT_BACKWARD_ERROR` (measured: two
    // spurious roots at 3.2e6 and 3.3e6 rad/s with `Re = 0.006` and `39.8`, among the stiff
    // booms of `rigid_booms_reproduce_eulers_equations`, backward errors far above it). Only
    // the `count` lowest are checked: the rest are not reported.
    out.sort_by(|a, b| a.lambda.norm().total_cmp(&b.lambda.norm()));
    let d_min = out
        .iter()
        .map(|p| (p.lambda - sigma).norm())
        .fold(f64::INFINITY, f64::min);
    let (nm, ng, nk) = (m.norm_l2(), g.norm_l2(), k.norm_l2());
    let mut kept = Vec::with_capacity(out.len());
    for (rank, p) in out.into_iter().enumerate() {
        if rank < count && (p.lambda - sigma).norm() > SUSPECT_DISTANCE * d_min {
            let l = p.lambda;
            let y = &p.vector;
            let norm_y = y.iter().map(|v| v.norm_sqr()).sum::<f64>().sqrt();
            let mut r2 = 0.0;
            for i in 0..n {
                let mut acc = c64::new(0.0, 0.0);
                for (j, yj) in y.iter().enumerate() {
                    acc += *yj * (l * l * m[(i, j)] + l * g[(i, j)] + k[(i, j)]);
                }
                r2 += acc.norm_sqr();
            }
            let scale = (l.norm_sqr() * nm + l.norm() * ng + nk) * norm_y;
            // Written so that a NaN residual is not kept either.
            let solves = r2.sqrt() <= ROOT_BACKWARD_ERROR * scale;
            if !solves {
                continue;
            }
        }
        kept.push(p);
    }
    let mut out = kept;
    out.sort_by(|a, b| {
        a.lambda
            .im
            .total_cmp(&b.lambda.im)
            .then(b.lambda.re.total_cmp(&a.lambda.re))
    });
    let scale = out.iter().fold(1.0f64, |acc, p| acc.max(p.lambda.norm()));
    Ok((out, STABILITY_TOLERANCE * scale))
}

/// See `solve_inverted`: the distance from the shift, in units of the nearest root's, beyond
/// which a root is checked, and the backward error it must have, `|Q(lambda) y| / ((|lambda|^2
/// |M| + |lambda| |G| + |K|) |y|)` (Frobenius norms; a resolved root has about 1e-14).
const SUSPECT_DISTANCE: f64 = 1e3;
const ROOT_BACKWARD_ERROR: f64 = 1e-10;

#[cfg(test)]
mod tests {
    use super::*;

    /// Routh's elimination refuses an inertia block that is not positive definite (it used
    /// the identity for `M_cc^-1` without a word) and names the cause.
    #[test]
    fn routh_refuses_a_cyclic_block_without_inertia() {
        let n = 3;
        let k = Mat::<f64>::from_fn(n, n, |i, j| if i == j && i > 0 { 2.0 } else { 0.0 });
        let g = Mat::<f64>::zeros(n, n);
        let mut m = Mat::<f64>::identity(n, n);
        assert!(Routh::new(&k, &g, &m, &[0]).is_ok());
        m[(0, 0)] = 0.0;
        match Routh::new(&k, &g, &m, &[0]) {
            Err(e @ SatelliteError::CyclicInertia { .. }) => {
                assert!(e.to_string().contains("spin axis"), "{e}")
            }
            Err(e) => panic!("wrong error {e}"),
            Ok(_) => panic!("accepted a zero inertia"),
        }
    }
}
