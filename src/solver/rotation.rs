//! The spinning boom with its tip load: spin softening, Coriolis and centrifugal prestress,
//! assembled as spin-independent matrices (docs/theory.md sections 4-5).
//!
//! The equation of motion in the rotating frame is
//! `M q'' + Omega G_1 q' + (K_e + Omega^2 K_2) q = 0` with
//! `K_2 = (K_sigma + K_soft) / Omega^2`: every spin rate is a linear combination of matrices
//! assembled once, so a sweep never reassembles.
//!
//! With a tip load the tip node's `3M` coefficients are replaced by the rigid body's 6 master
//! DOFs (`q_tip = T_r [a; v]`, see [`super::tip`]); the system's last 6 DOFs are then
//! `[a_x, a_y, a_z, v_x, v_y, v_z]`.

use super::assembly::{element_product, BandedPattern};
use super::eigen::{combine, lowest_modes, EigenError, EigenOptions, Modes, SparseCholesky};
use super::element::AxialIntegrals;
use super::model::BeamModel;
use super::prestress::{
    analytic_tension_per_omega2, centrifugal_load_per_omega2, stress_geometric,
    stress_of_displacement,
};
use super::tip::{cross_matrix, perpendicular_projector, rigid_section_map, TipBody, M6};
use faer::sparse::{SparseColMat, Triplet};
use faer::{Mat, Par};
use std::time::Instant;

/// Where the boom sits on the hub and how the hub spins.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hub {
    /// Distance from the spin axis to the clamped root, along the boom axis [m].
    pub base_radius_m: f64,
    /// Spin axis in the hub frame (normalized on use); default `e_x` (out of the rotation plane).
    pub axis: [f64; 3],
}

impl Default for Hub {
    fn default() -> Self {
        Hub {
            base_radius_m: 0.0,
            axis: [1.0, 0.0, 0.0],
        }
    }
}

impl Hub {
    pub fn unit_axis(&self) -> [f64; 3] {
        let norm = self.axis.iter().map(|a| a * a).sum::<f64>().sqrt();
        self.axis.map(|a| a / norm)
    }
}

/// How the centrifugal prestress is modelled (theory.md section 4).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Prestress {
    /// The paper's axial tension `T(y)` as `sigma_yy = T / A`.
    Analytic,
    /// Static CUF solve of the centrifugal load, full-stress geometric stiffness.
    Consistent,
}

impl Prestress {
    pub fn name(self) -> &'static str {
        match self {
            Prestress::Analytic => "analytic",
            Prestress::Consistent => "consistent",
        }
    }
}

/// Everything about the rotation and the tip load.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpinSetup {
    pub hub: Hub,
    pub tip: Option<TipBody>,
    pub prestress: Prestress,
}

/// `K_e`, `M`, `K_2` and `G_1` of one model, hub and tip load, on the system's DOFs (the
/// model's free DOFs, with the tip node replaced by the body's 6 master DOFs when there is a
/// tip load).
pub struct SpinningSystem<'a> {
    pub model: &'a BeamModel,
    pub setup: SpinSetup,
    /// Elastic stiffness `K_e` [N/m].
    pub stiffness: SparseColMat<usize, f64>,
    /// Mass `M` [kg] (boom plus tip body).
    pub mass: SparseColMat<usize, f64>,
    /// Spin softening plus prestress geometric stiffness per `Omega^2` [kg].
    pub k2: SparseColMat<usize, f64>,
    /// Coriolis matrix per `Omega` (skew-symmetric) [kg].
    pub g1: SparseColMat<usize, f64>,
    /// First master DOF and `T_r` when the tip node is condensed onto a rigid body.
    tip_map: Option<(usize, Mat<f64>)>,
    /// Time spent on the prestress (static solve and stress integrals for `consistent`) [s].
    pub prestress_seconds: f64,
}

impl<'a> SpinningSystem<'a> {
    pub fn assemble(
        model: &'a BeamModel,
        setup: &SpinSetup,
        par: Par,
    ) -> Result<SpinningSystem<'a>, EigenError> {
        let axis = setup.hub.unit_axis();
        let r0 = setup.hub.base_radius_m;
        let length = model.spec.length_m;
        let tip_radius = r0 + length;
        let pattern: &BandedPattern = &model.pattern;
        let (mut k2, g1) = softening_and_coriolis(model, axis);
        let tip_map = setup.tip.map(|_| {
            let first = model.dofs.free - 3 * model.basis.len;
            (first, rigid_section_map(&model.basis))
        });
        let condense_all =
            |a: &SparseColMat<usize, f64>, body: Option<M6>, dense: bool| match (&tip_map, body) {
                (Some((first, t)), body) => condense(a, *first, t, body.as_ref(), dense),
                (None, _) => a.clone(),
            };
        let stiffness = condense_all(&model.stiffness, None, true);

        let t0 = Instant::now();
        match setup.prestress {
            Prestress::Analytic => {
                // The body's radial pull is the y component of its centrifugal load.
                let tip_pull = setup
                    .tip
                    .map_or(0.0, |b| b.centrifugal_load_per_omega2(axis, tip_radius)[1]);
                add_analytic_geometric(model, axis, r0, tip_pull, &mut k2);
            }
            Prestress::Consistent => {
                // The static problem is solved on the boom with a free tip section loaded by
                // the body's force and moment as beam-theory tractions, not through the rigid
                // end section: the rigid fitting's Poisson boundary layer is about
                // sqrt(r h) ~ 1 mm long, far below the element length, and smeared over a
                // 6 cm element it adds a spurious, mesh-dependent torsional stiffness
                // (docs/paper-reproduction.md, "consistent prestress").
                let mut load = centrifugal_load_per_omega2(model, axis, r0);
                if let Some(body) = &setup.tip {
                    let body_load = body.centrifugal_load_per_omega2(axis, tip_radius);
                    add_tip_traction(model, &body_load, &mut load);
                }
                let static_q = SparseCholesky::new(&model.stiffness, par)?.solve(&load);
                let stress = stress_of_displacement(model, &static_q);
                let geo = stress_geometric(model, &|e, g, _, p| stress[e][g][p]);
                k2.iter_mut().zip(&geo).for_each(|(a, b)| *a += b);
            }
        }
        let prestress_seconds = t0.elapsed().as_secs_f64();

        let k2_boom = pattern.to_sparse_pruned(&k2);
        let g1_boom = pattern.to_sparse_pruned(&g1);
        let (k2_body, g1_body, m_body) = match &setup.tip {
            Some(b) => {
                let soft = b.softening_per_omega2(axis);
                let geo = b.rotational_stiffening_per_omega2(axis, tip_radius);
                let mut k = [[0.0; 6]; 6];
                for i in 0..6 {
                    for j in 0..6 {
                        k[i][j] = soft[i][j] + geo[i][j];
                    }
                }
                (
                    Some(k),
                    Some(b.coriolis_per_omega(axis)),
                    Some(b.mass_matrix()),
                )
            }
            None => (None, None, None),
        };
        Ok(SpinningSystem {
            model,
            setup: *setup,
            mass: condense_all(&model.mass, m_body, false),
            k2: condense_all(&k2_boom, k2_body, false),
            g1: condense_all(&g1_boom, g1_body, false),
            stiffness,
            tip_map,
            prestress_seconds,
        })
    }

    /// Number of DOFs of the system.
    pub fn dim(&self) -> usize {
        self.stiffness.nrows()
    }

    /// `K(Omega) = K_e + Omega^2 K_2`.
    pub fn stiffness_at(&self, spin_rad_s: f64) -> Result<SparseColMat<usize, f64>, EigenError> {
        combine(&self.stiffness, &[(spin_rad_s * spin_rad_s, &self.k2)])
    }

    /// Lowest modes of the undamped problem `K(Omega) phi = w^2 M phi` (`coriolis: false`).
    /// Beyond a divergence speed `K(Omega)` is indefinite: the solve is then shifted below the
    /// negative eigenvalues, which come out as `w^2 < 0`.
    pub fn undamped_modes(
        &self,
        spin_rad_s: f64,
        opts: &EigenOptions,
    ) -> Result<Modes, EigenError> {
        let k = self.stiffness_at(spin_rad_s)?;
        let mut last = None;
        let omega2 = spin_rad_s * spin_rad_s;
        for scale in [0.0, 1.0, 4.0, 16.0, 64.0, 256.0] {
            if scale > 0.0 && omega2 == 0.0 {
                break;
            }
            let shifted = EigenOptions {
                shift: opts.shift - scale * omega2,
                ..*opts
            };
            match lowest_modes(&k, &self.mass, &shifted) {
                Err(e @ EigenError::NotPositiveDefinite { .. }) => last = Some(e),
                other => return other,
            }
        }
        Err(last.unwrap_or(EigenError::NotPositiveDefinite { shift: opts.shift }))
    }

    /// A system vector on the model's free DOFs (the tip node's coefficients restored).
    pub fn expand(&self, v: &[f64]) -> Vec<f64> {
        expand_with(&self.tip_map, v)
    }

    /// The tip body's master DOFs `[a; v]` of a system vector, if there is a tip body.
    pub fn tip_masters(&self, v: &[f64]) -> Option<[f64; 6]> {
        self.tip_map.as_ref().map(|(first, _)| {
            let mut out = [0.0; 6];
            out.copy_from_slice(&v[*first..*first + 6]);
            out
        })
    }
}

/// Spin softening `-<rho F F> (I - n n^T)` and Coriolis `2 <rho F F> n~` (per `Omega^2`,
/// `Omega`), in pattern order.
fn softening_and_coriolis(model: &BeamModel, axis: [f64; 3]) -> (Vec<f64>, Vec<f64>) {
    let softening = perpendicular_projector(axis).map(|row| row.map(|v| -v));
    let coriolis = cross_matrix(axis).map(|row| row.map(|v| 2.0 * v));
    let pattern = &model.pattern;
    let mut k2 = pattern.zeros();
    let mut g1 = pattern.zeros();
    let si = &model.integrals;
    for e in 0..model.mesh.elements() {
        let map = model.dofs.element_map(&model.mesh, e);
        let axial = AxialIntegrals::new(model.spec.element_kind, model.mesh.element_length(e));
        pattern.add(
            &mut k2,
            &map,
            &element_product(&si.mass, &axial, 0, &softening),
        );
        pattern.add(
            &mut g1,
            &map,
            &element_product(&si.mass, &axial, 0, &coriolis),
        );
    }
    (k2, g1)
}

/// The analytic prestress `<F F> / A * int T(y) N_i,y N_j,y dy * I_3` added to `k2`.
fn add_analytic_geometric(
    model: &BeamModel,
    axis: [f64; 3],
    r0: f64,
    tip_pull: f64,
    k2: &mut [f64],
) {
    let identity = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    let si = &model.integrals;
    let area = model.properties.area_m2;
    // sigma_yy = T / A on a homogeneous section: <F F> sigma = (<F F> / A) T.
    let gram = Mat::from_fn(si.m, si.m, |i, j| si.area[(i, j)] / area);
    let (mpl, length) = (si.mass_per_length_kg_m, model.spec.length_m);
    for e in 0..model.mesh.elements() {
        let map = model.dofs.element_map(&model.mesh, e);
        let tension = AxialIntegrals::weighted_yy(
            model.spec.element_kind,
            model.mesh.ends[e],
            model.mesh.ends[e + 1],
            &|y| analytic_tension_per_omega2(mpl, axis, r0, length, tip_pull, y),
        );
        model
            .pattern
            .add(k2, &map, &element_product(&gram, &tension, 3, &identity));
    }
}

/// The analytic tension expressed as a stress field `sigma_yy = T / A` (for the check that the
/// full-stress routine reproduces the analytic matrix).
pub fn analytic_stress_geometric(model: &BeamModel, hub: &Hub, tip_pull: f64) -> Vec<f64> {
    let axis = hub.unit_axis();
    let si = &model.integrals;
    let area = model.properties.area_m2;
    let (mpl, length) = (si.mass_per_length_kg_m, model.spec.length_m);
    stress_geometric(model, &|_, _, y, _| {
        let t = analytic_tension_per_omega2(mpl, axis, hub.base_radius_m, length, tip_pull, y);
        [0.0, t / area, 0.0, 0.0, 0.0, 0.0]
    })
}

/// The analytic geometric stiffness alone, in pattern order.
pub fn analytic_geometric(model: &BeamModel, hub: &Hub, tip_pull: f64) -> Vec<f64> {
    let mut k = model.pattern.zeros();
    add_analytic_geometric(model, hub.unit_axis(), hub.base_radius_m, tip_pull, &mut k);
    k
}

/// Adds the tip section's share of a force and moment `[F; M]` (about the tip-section centroid)
/// spread as the linear tractions of beam theory: `t_y = F_y / A + a x + b z` carrying
/// `M_x = -int z t_y`, `M_z = int x t_y`; uniform shear `F_x / A`, `F_z / A`; the torque as
/// `c (z, 0, -x)` with `c = M_y / (I_xx + I_zz)`.
fn add_tip_traction(model: &BeamModel, fm: &[f64; 6], load: &mut [f64]) {
    let quad = &model.quadrature;
    let basis = &model.basis;
    let m = basis.len;
    let area: f64 = quad.w.iter().sum();
    let (mut ixx, mut izz, mut ixz) = (0.0, 0.0, 0.0);
    for p in 0..quad.len() {
        ixx += quad.w[p] * quad.x[p] * quad.x[p];
        izz += quad.w[p] * quad.z[p] * quad.z[p];
        ixz += quad.w[p] * quad.x[p] * quad.z[p];
    }
    // [[Ixz, Izz], [Ixx, Ixz]] [a; b] = [-M_x; M_z].
    let det = ixz * ixz - izz * ixx;
    let (rx, rz) = (-fm[3], fm[5]);
    let a = (rx * ixz - izz * rz) / det;
    let b = (ixz * rz - ixx * rx) / det;
    let c = fm[4] / (ixx + izz);
    let tip = model.mesh.nodes() - 1;
    for p in 0..quad.len() {
        let (x, z, w) = (quad.x[p], quad.z[p], quad.w[p]);
        let t = [
            fm[0] / area + c * z,
            fm[1] / area + a * x + b * z,
            fm[2] / area - c * x,
        ];
        for tau in 0..m {
            let f = w * basis.values[p * m + tau];
            for comp in 0..3 {
                if let Some(d) = model.dofs.dof(tip, tau, comp) {
                    load[d] += f * t[comp];
                }
            }
        }
    }
}

fn expand_with(tip_map: &Option<(usize, Mat<f64>)>, v: &[f64]) -> Vec<f64> {
    match tip_map {
        None => v.to_vec(),
        Some((first, t)) => {
            let mut out = v[..*first].to_vec();
            let masters = &v[*first..*first + 6];
            for r in 0..t.nrows() {
                out.push((0..6).map(|k| t[(r, k)] * masters[k]).sum());
            }
            out
        }
    }
}

/// `T^T A T (+ body)` for `T = diag(I, T_r)`: the tip node's DOFs (from `first` on) are
/// replaced by 6 master DOFs. With `dense_masters` every master-block entry is stored, so that
/// the result can own the pattern other condensed matrices are combined onto.
fn condense(
    a: &SparseColMat<usize, f64>,
    first: usize,
    t: &Mat<f64>,
    body: Option<&M6>,
    dense_masters: bool,
) -> SparseColMat<usize, f64> {
    let n = first + 6;
    let (sym, vals) = a.parts();
    let mut triplets = Vec::with_capacity(vals.len());
    // Each original index maps to a list of (new index, weight).
    let expand = |i: usize| -> Vec<(usize, f64)> {
        if i < first {
            vec![(i, 1.0)]
        } else {
            (0..6)
                .filter_map(|k| {
                    let w = t[(i - first, k)];
                    (w != 0.0).then_some((first + k, w))
                })
                .collect()
        }
    };
    for c in 0..sym.ncols() {
        let cols = expand(c);
        for p in sym.col_ptr()[c]..sym.col_ptr()[c + 1] {
            let r = sym.row_idx()[p];
            let v = vals[p];
            for (rr, wr) in expand(r) {
                for &(cc, wc) in &cols {
                    triplets.push(Triplet::new(rr, cc, wr * v * wc));
                }
            }
        }
    }
    if dense_masters || body.is_some() {
        for i in 0..6 {
            for j in 0..6 {
                let v = body.map_or(0.0, |b| b[i][j]);
                triplets.push(Triplet::new(first + i, first + j, v));
            }
        }
    }
    SparseColMat::try_new_from_triplets(n, n, &triplets)
        .unwrap_or_else(|_| unreachable!("indices are in range by construction"))
}
