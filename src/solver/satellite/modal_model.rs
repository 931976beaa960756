//! The flexible satellite as hybrid-coordinate modal data, what attitude simulators read
//! (docs/satellite.md section 13): per boom its clamped (hub-fixed) modes at one spin rate,
//! their coupling coefficients with the hub's six rigid motions about the satellite's centre
//! of mass, and the spin-dependent terms in modal coordinates.
//!
//! Each boom's component model (its clamped system on the basis `V`, [`Component`]) is solved
//! for its undamped modes at the requested spin rate `Omega`,
//!
//! ```text
//! (K_e + Omega^2 K_2) phi_k = w_k^2 M phi_k,   phi_k^T M phi_k = 1 (unit modal mass),
//! ```
//!
//! real and `M`-normalized, in the component's coordinates. With `R` the boom's root map
//! (`root_map(F, r_root - c)`: the hub's translation `a` and rotation `v` about the centre of
//! mass `c`, satellite frame, to the root section's rigid motion in the boom frame) the
//! hybrid-coordinate equations of hub `[a; v]` and modal coordinates `q` (`eta = Phi q` per
//! boom) are those of `SatelliteSystem::assemble` in the modal basis:
//!
//! ```text
//! [ M_r   L^T ] [a; v]''           [ G_r  -Cg^T ] [a; v]'
//! [ L     I   ] [q   ]    + Omega  [ Cg   Gq    ] [q   ]
//!
//!      + ( [ 0  0  ]            [ K_r  Ck^T ] ) [a; v]
//!        ( [ 0  Kq ] + Omega^2  [ Ck   K2q  ] ) [q   ]  = 0,
//!
//! L  = Phi^T C_M R   (participation: kg for a translation, kg m for a rotation),
//! Cg = Phi^T C_G R,  Gq  = Phi^T G_1 Phi   (Coriolis, per Omega),
//! Ck = Phi^T C_K R,  K2q = Phi^T K_2 Phi   (centrifugal, per Omega^2),
//! Kq = Phi^T K_e Phi = diag(w_k^2) - Omega^2 K2q,
//! ```
//!
//! the blocks of every boom stacked, booms coupled only through the hub; `M_r`, `G_r`, `K_r`
//! the rigid satellite's 6x6 matrices about its centre of mass ([`RigidMatrices`]). Retaining
//! all of a component's modes the model is the assembled satellite in another basis (same
//! roots); retaining fewer it is a Craig-Bampton truncation. The effective mass of mode `k`
//! and rigid motion `j` is `L_kj^2` (per unit modal mass): summed over all modes of a full-order
//! component it is the boom's (and tip body's) mass for a translation.
//!
//! Invariant: a pure function of the built satellite's parts; no I/O, no serde.

use super::assembly::{BoomMount, Component, Layout, SatelliteError, SatelliteSystem, SpinModel};
use super::hub::RigidMatrices;
use crate::solver::linalg::congruence::{congruence, skew_part, symmetric_part};
use crate::solver::linalg::pencil::EigenError;
use faer::linalg::matmul::matmul;
use faer::linalg::triangular_solve::solve_upper_triangular_in_place;
use faer::{Accum, Mat, MatRef, Par, Side};
use nalgebra::{Matrix3, Matrix6};

/// Doublings of the shift at most, from `Omega^2` (or 1 rad^2/s^2 at rest), until `K + s M`
/// is positive definite: a boom past a divergence speed has `w^2 < 0` modes, solved with the
/// same shifted, inverted pencil.
const SHIFT_DOUBLINGS: usize = 64;

/// One boom's retained clamped modes and their coupling with the hub.
#[derive(Clone, Debug)]
pub struct BoomModes {
    /// The boom's component index.
    pub component: usize,
    /// Where the boom sits on the hub.
    pub mount: BoomMount,
    /// `w_k^2` of `(K_e + Omega^2 K_2) phi = w^2 M phi` at the model's spin rate [rad^2/s^2]
    /// (negative past a divergence speed), ascending.
    pub eigenvalue_rad2_s2: Vec<f64>,
    /// The modes in the component's coordinates (`r x n`, columns `M`-normalized: unit modal
    /// mass; sign: the largest entry of each column positive).
    pub shapes: Mat<f64>,
    /// `L = Phi^T C_M R` (`n x 6`): per mode the participation of the hub's translation
    /// `x, y, z` [kg] and rotation about `x, y, z` through the centre of mass [kg m],
    /// satellite frame.
    pub participation: Mat<f64>,
    /// `Phi^T G_1 Phi` (`n x n`, skew), Coriolis per unit spin [kg].
    pub coriolis: Mat<f64>,
    /// `Phi^T C_G R` (`n x 6`), the Coriolis coupling with the hub per unit spin [kg, kg m].
    pub coriolis_coupling: Mat<f64>,
    /// `Phi^T K_2 Phi` (`n x n`, symmetric), centrifugal stiffening and softening per
    /// `Omega^2` [kg].
    pub centrifugal: Mat<f64>,
    /// `Phi^T C_K R` (`n x 6`), the centrifugal coupling with the hub per `Omega^2` [kg, kg m].
    pub centrifugal_coupling: Mat<f64>,
    /// The boom's mass with its tip body [kg].
    pub mass_kg: f64,
}

impl BoomModes {
    /// Number of retained modes.
    pub fn len(&self) -> usize {
        self.eigenvalue_rad2_s2.len()
    }

    /// True when no mode is retained.
    pub fn is_empty(&self) -> bool {
        self.eigenvalue_rad2_s2.is_empty()
    }

    /// Frequency of mode `k` [Hz]; negative for a divergent mode (`-sqrt(-w^2) / 2 pi`).
    pub fn frequency_hz(&self, k: usize) -> f64 {
        let w2 = self.eigenvalue_rad2_s2[k];
        w2.signum() * w2.abs().sqrt() / (2.0 * std::f64::consts::PI)
    }

    /// `Phi^T K_e Phi = diag(w^2) - Omega^2 Phi^T K_2 Phi` at `spin_rad_s` (the model's).
    pub fn elastic_stiffness(&self, spin_rad_s: f64) -> Mat<f64> {
        let w2 = spin_rad_s * spin_rad_s;
        let n = self.len();
        symmetric_part(
            Mat::from_fn(n, n, |i, j| {
                let d = if i == j {
                    self.eigenvalue_rad2_s2[i]
                } else {
                    0.0
                };
                d - w2 * self.centrifugal[(i, j)]
            })
            .as_ref(),
        )
    }

    /// `Phi^T D Phi` of a damping matrix `D` on the component's coordinates (`r x r`), and
    /// each mode's damping ratio `zeta_k = (Phi^T D Phi)_kk / (2 w_k)` (0 for `w_k <= 0`).
    pub fn modal_damping(&self, d: MatRef<'_, f64>) -> (Mat<f64>, Vec<f64>) {
        let phi = self.shapes.as_ref();
        let dq = symmetric_part(times(phi.transpose(), times(d, phi).as_ref()).as_ref());
        let zeta = (0..self.len())
            .map(|k| {
                let w = self.eigenvalue_rad2_s2[k].max(0.0).sqrt();
                if w > 0.0 {
                    dq[(k, k)] / (2.0 * w)
                } else {
                    0.0
                }
            })
            .collect();
        (dq, zeta)
    }

    /// Effective masses `L_kj^2` (per unit modal mass) of mode `k`: translation [kg],
    /// rotation about the centre of mass [kg m^2].
    pub fn effective_mass(&self, k: usize) -> [f64; 6] {
        std::array::from_fn(|j| self.participation[(k, j)].powi(2))
    }
}

/// The satellite's hybrid-coordinate modal model at one spin rate (module doc).
#[derive(Clone, Debug)]
pub struct ModalModel {
    /// Spin rate the modes were computed at [rad/s].
    pub spin_rad_s: f64,
    /// The undeformed satellite: centre of mass, principal axes and inertias.
    pub layout: Layout,
    /// The rigid satellite's 6x6 matrices about its centre of mass, satellite frame.
    pub rigid: RigidMatrices,
    /// Per boom, in the satellite's order.
    pub booms: Vec<BoomModes>,
}

/// The hybrid-coordinate matrices on `[a; v; q_1; ...; q_B]` (module doc): the spin-free
/// parts, `K(Omega) = ke + Omega^2 k2`, `G(Omega) = Omega g1`.
pub struct HybridMatrices {
    /// Elastic stiffness.
    pub ke: Mat<f64>,
    /// Centrifugal stiffness per `Omega^2`.
    pub k2: Mat<f64>,
    /// Coriolis per `Omega` (skew).
    pub g1: Mat<f64>,
    /// Mass.
    pub m: Mat<f64>,
    /// Per boom, its modal coordinates' range.
    pub blocks: Vec<std::ops::Range<usize>>,
}

/// Undamped modes of a component at `spin_rad_s`: `w^2` ascending and the `M`-normalized
/// shapes (`r x r`). The inverted pencil `L^-1 M L^-T`, `L L^T = K_e + Omega^2 K_2 + s M`
/// (docs: the dense path is only the inverted pencil; a direct `K phi = w^2 M phi` loses the
/// low modes), `s = 0` unless `K` is not positive definite.
pub fn component_modes(
    component: &Component,
    spin_rad_s: f64,
) -> Result<(Vec<f64>, Mat<f64>), SatelliteError> {
    let r = component.len();
    let w2 = spin_rad_s * spin_rad_s;
    let k = symmetric_part(
        Mat::from_fn(r, r, |i, j| {
            component.ke[(i, j)] + w2 * component.k2[(i, j)]
        })
        .as_ref(),
    );
    let m = symmetric_part(component.m.as_ref());
    let mut shift = 0.0;
    let mut factor = None;
    let mut next = w2.max(1.0);
    for _ in 0..=SHIFT_DOUBLINGS {
        let shifted = Mat::from_fn(r, r, |i, j| k[(i, j)] + shift * m[(i, j)]);
        if let Ok(llt) = shifted.llt(Side::Lower) {
            factor = Some(llt.L().to_owned());
            break;
        }
        shift = next;
        next *= 2.0;
    }
    let Some(l) = factor else {
        return Err(EigenError::NotPositiveDefinite { shift: -shift }.into());
    };
    let a = symmetric_part(congruence(l.as_ref(), m.as_ref(), Par::Seq).as_ref());
    let evd = a
        .self_adjoint_eigen(Side::Lower)
        .map_err(|_| SatelliteError::Eigen(EigenError::Dense))?;
    let theta = evd.S().column_vector();
    let u = evd.U();
    // Largest theta = lowest w^2 (theta = 1 / (w^2 + s)).
    let mut order: Vec<usize> = (0..r).filter(|&i| theta[i] > 0.0).collect();
    order.sort_by(|&a, &b| theta[b].total_cmp(&theta[a]));
    let mut z = Mat::from_fn(r, order.len(), |i, j| u[(i, order[j])]);
    solve_upper_triangular_in_place(l.transpose(), z.as_mut(), Par::Seq);
    // Unit modal mass, measured (not assumed from theta), and the sign fixed.
    let mz = times(m.as_ref(), z.as_ref());
    let mut eigen = Vec::with_capacity(order.len());
    for (j, &i) in order.iter().enumerate() {
        let mu: f64 = (0..r).map(|p| z[(p, j)] * mz[(p, j)]).sum();
        let big = (0..r)
            .max_by(|&p, &q| z[(p, j)].abs().total_cmp(&z[(q, j)].abs()))
            .map_or(1.0, |p| z[(p, j)].signum());
        let scale = big / mu.sqrt();
        for p in 0..r {
            z[(p, j)] *= scale;
        }
        eigen.push(1.0 / theta[i] - shift);
    }
    Ok((eigen, z))
}

fn times(a: MatRef<'_, f64>, b: MatRef<'_, f64>) -> Mat<f64> {
    let mut out = Mat::<f64>::zeros(a.nrows(), b.ncols());
    matmul(out.as_mut(), Accum::Replace, a, b, 1.0, Par::Seq);
    out
}

/// The modal model at `spin_rad_s` of a satellite's parts (the same arguments as
/// `SatelliteSystem::assemble`): each boom's `retain` lowest clamped modes (`None`: all of its
/// component's), their couplings through its root map about the centre of mass.
pub fn modal_model(
    layout: &Layout,
    components: &[Component],
    booms: &[(usize, BoomMount)],
    spin_rad_s: f64,
    retain: Option<usize>,
) -> Result<ModalModel, SatelliteError> {
    let mut per_component = Vec::with_capacity(components.len());
    for c in components {
        crate::solver::cancel::checkpoint()?;
        per_component.push(component_modes(c, spin_rad_s)?);
    }
    let mut out = Vec::with_capacity(booms.len());
    for (c, mount) in booms {
        let Some(comp) = components.get(*c) else {
            return Err(SatelliteError::UnusedKind { kind: *c });
        };
        let (eigen, shapes) = &per_component[*c];
        let n = retain.map_or(eigen.len(), |k| k.min(eigen.len()));
        let phi = shapes.as_ref().subcols(0, n);
        let [cm, cg, ck] = comp.couplings_about_centre(mount, layout);
        let coupling = |mapped: &Mat<f64>| times(phi.transpose(), mapped.as_ref());
        let form = |a: &Mat<f64>| times(phi.transpose(), times(a.as_ref(), phi).as_ref());
        out.push(BoomModes {
            component: *c,
            mount: *mount,
            eigenvalue_rad2_s2: eigen[..n].to_vec(),
            shapes: phi.to_owned(),
            participation: coupling(&cm),
            coriolis: skew_part(form(&comp.g1).as_ref()),
            coriolis_coupling: coupling(&cg),
            centrifugal: symmetric_part(form(&comp.k2).as_ref()),
            centrifugal_coupling: coupling(&ck),
            mass_kg: comp.props.mass_kg,
        });
    }
    Ok(ModalModel {
        spin_rad_s,
        layout: layout.clone(),
        rigid: RigidMatrices::about_centre_of_mass(&layout.totals, &layout.axis),
        booms: out,
    })
}

impl ModalModel {
    /// The rigid satellite's mass matrix about its centre of mass, `[[m I, 0], [0, J]]`
    /// [kg, kg m^2], satellite frame.
    pub fn rigid_mass(&self) -> Matrix6<f64> {
        self.rigid.mass
    }

    /// The hybrid-coordinate matrices (module doc) on `[a; v; q_1; ...; q_B]`, built from the
    /// modal data alone.
    pub fn hybrid(&self) -> HybridMatrices {
        let n = 6 + self.booms.iter().map(BoomModes::len).sum::<usize>();
        let mut h = HybridMatrices {
            ke: Mat::zeros(n, n),
            k2: Mat::zeros(n, n),
            g1: Mat::zeros(n, n),
            m: Mat::zeros(n, n),
            blocks: Vec::with_capacity(self.booms.len()),
        };
        for i in 0..6 {
            for j in 0..6 {
                h.m[(i, j)] = self.rigid.mass[(i, j)];
                h.g1[(i, j)] = self.rigid.g1[(i, j)];
                h.k2[(i, j)] = self.rigid.k2[(i, j)];
            }
        }
        let mut offset = 6;
        for b in &self.booms {
            let r0 = offset;
            let kq = b.elastic_stiffness(self.spin_rad_s);
            for i in 0..b.len() {
                h.m[(r0 + i, r0 + i)] = 1.0;
                for j in 0..b.len() {
                    h.ke[(r0 + i, r0 + j)] = kq[(i, j)];
                    h.k2[(r0 + i, r0 + j)] = b.centrifugal[(i, j)];
                    h.g1[(r0 + i, r0 + j)] = b.coriolis[(i, j)];
                }
                for k in 0..6 {
                    h.m[(r0 + i, k)] = b.participation[(i, k)];
                    h.m[(k, r0 + i)] = b.participation[(i, k)];
                    h.k2[(r0 + i, k)] = b.centrifugal_coupling[(i, k)];
                    h.k2[(k, r0 + i)] = b.centrifugal_coupling[(i, k)];
                    h.g1[(r0 + i, k)] = b.coriolis_coupling[(i, k)];
                    h.g1[(k, r0 + i)] = -b.coriolis_coupling[(i, k)];
                }
            }
            offset += b.len();
            h.blocks.push(r0..offset);
        }
        h
    }

    /// The hybrid model as a [`SatelliteSystem`], for the same solve path as the assembled
    /// satellite: with a free hub the centre of mass held (`a = -(1/m) L^T q`) and the hub's
    /// rotation on the principal axes (`v = Q theta`), with a prescribed spin the modal
    /// coordinates alone; the spin angle is then eliminated by the solve (Routh), as for the
    /// assembled satellite.
    pub fn satellite_system(&self, spin: SpinModel) -> SatelliteSystem {
        let h = self.hybrid();
        let n = h.m.nrows();
        let blocks_at = |start: usize| -> Vec<(usize, std::ops::Range<usize>)> {
            self.booms
                .iter()
                .zip(&h.blocks)
                .map(|(b, r)| (b.component, r.start - start..r.end - start))
                .collect()
        };
        match spin {
            SpinModel::Prescribed => {
                let keep = n - 6;
                let sub = |a: &Mat<f64>| Mat::from_fn(keep, keep, |i, j| a[(6 + i, 6 + j)]);
                SatelliteSystem {
                    spin,
                    layout: self.layout.clone(),
                    ke: sub(&h.ke),
                    k2: sub(&h.k2),
                    g1: sub(&h.g1),
                    m: sub(&h.m),
                    hub_dofs: 0,
                    blocks: blocks_at(6),
                    translation: Mat::zeros(3, keep),
                    cyclic: None,
                }
            }
            SpinModel::Free => {
                let mass = self.layout.totals.mass_kg;
                let keep = n - 3;
                let q: Matrix3<f64> = self.layout.principal;
                let t = Mat::from_fn(n, keep, |i, j| match (i, j) {
                    (0..=2, 0..=2) => 0.0,
                    (3..=5, 0..=2) => q[(i - 3, j)],
                    (0..=2, _) => -h.m[(i, j + 3)] / mass,
                    (3..=5, _) => 0.0,
                    _ => f64::from(u8::from(i == j + 3)),
                });
                let tat =
                    |a: &Mat<f64>| times(t.transpose(), times(a.as_ref(), t.as_ref()).as_ref());
                let translation = Mat::from_fn(3, keep, |i, j| t[(i, j)]);
                SatelliteSystem {
                    spin,
                    layout: self.layout.clone(),
                    ke: symmetric_part(tat(&h.ke).as_ref()),
                    k2: symmetric_part(tat(&h.k2).as_ref()),
                    g1: skew_part(tat(&h.g1).as_ref()),
                    m: symmetric_part(tat(&h.m).as_ref()),
                    hub_dofs: 3,
                    blocks: blocks_at(3),
                    translation,
                    cyclic: None,
                }
            }
        }
    }
}
