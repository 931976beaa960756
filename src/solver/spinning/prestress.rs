//! Centrifugal prestress and its geometric stiffness (docs/theory.md section 4).
//!
//! Two models, both `Omega^2` times a fixed matrix:
//! * **analytic** (the paper's): the axial tension `T(y)` of everything outboard of `y`,
//!   spread as `sigma_yy = T / A`, geometric stiffness `<F F> int sigma_yy N_i,y N_j,y`;
//! * **consistent**: a static CUF solve of the centrifugal load gives the full stress field
//!   `sigma0 = C eps(q_s)`, and the geometric stiffness is `int sigma0_kl (d_k u_m)(d_l du_m)`
//!   integrated element by element. It also contains the small self-balanced section stress
//!   (`sigma_zz` from the in-plane load `rho Omega^2 z`) whose torsional stiffness the
//!   analytic model drops.
//!
//! Both go through [`stress_geometric`], so feeding it the analytic `T / A` reproduces the
//! analytic matrix (tested).

use super::condense::TipCondensation;
use super::rigid_body::perpendicular_projector;
use super::system::Hub;
use crate::solver::cancel::checkpoint;
use crate::solver::discretization::assembly::BandedPattern;
use crate::solver::discretization::element::{AxialIntegrals, ElementKind};
use crate::solver::discretization::model::BeamModel;
use crate::solver::discretization::quadrature::gauss_legendre;
use crate::solver::linalg::cholesky::SparseCholesky;
use crate::solver::linalg::pencil::EigenError;
use crate::solver::linalg::sparse::sparse_times_vec;
use faer::{Mat, Par};
use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};

/// Stress `[xx, yy, zz, xy, xz, yz]` [Pa] at element `e`, station `y` [m] (Gauss point `g` of
/// the element) and section quadrature point `p`.
pub type StressField<'a> = dyn Fn(usize, usize, f64, usize) -> [f64; 6] + 'a;

/// Gauss points used along an element for the stress integrals: `nodes + 1` integrates a
/// cubic stress times two shape-function factors exactly.
pub fn axial_rule(kind: ElementKind) -> (Vec<f64>, Vec<f64>) {
    gauss_legendre(kind.nodes() + 1)
}

/// Geometric stiffness `int sigma_kl (d_k N F_tau)(d_l N F_s) dV * I_3`, assembled on the
/// model's pattern (values in pattern order).
///
/// The element loop is compiled for the CPU's widest vectors ([`pulp::Arch::dispatch`], as
/// the stiffness assembly; the build's baseline is SSE2): bit-identical (products and sums,
/// no fused multiply-add). Measured on the paper's boom (a temporary timing test, median of
/// 15, five interleaved rounds): 34-38 ms before, 24-28 ms with the row-major element sums
/// below, 21-23 ms dispatched as well.
pub fn stress_geometric(
    model: &BeamModel,
    stress: &StressField<'_>,
) -> Result<Vec<f64>, EigenError> {
    pulp::Arch::new().dispatch(StressGeometric { model, stress })
}

struct StressGeometric<'a, 'b> {
    model: &'a BeamModel,
    stress: &'a StressField<'b>,
}

impl pulp::WithSimd for StressGeometric<'_, '_> {
    type Output = Result<Vec<f64>, EigenError>;
    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) -> Self::Output {
        // One function over 100 lines on purpose: pulp compiles what `with_simd` inlines for
        // the chosen instruction set, so the kernel's loops stay in this body (a helper
        // would need `#[inline(always)]` to keep them vectorized, for no clearer code).
        let StressGeometric { model, stress } = self;
        let basis = &model.basis;
        let quad = &model.quadrature;
        let (m, npts) = (basis.len, quad.len());
        let kind = model.spec.element_kind;
        let n = kind.nodes();
        let (xs, ws) = axial_rule(kind);
        let pattern: &BandedPattern = &model.pattern;
        let mut values = pattern.zeros();
        // Section operators G_k(F_tau) at point p: k = 0 -> d/dx, 1 -> value (goes with d/dy),
        // 2 -> d/dz.
        let ops = [&basis.d_dx, &basis.values, &basis.d_dz];
        // Tensor component of the Voigt stress for a pair (k, l).
        const VOIGT: [[usize; 3]; 3] = [[0, 3, 4], [3, 1, 5], [4, 5, 2]];
        let mut sec = vec![vec![0.0; m * m]; 9];
        let mut weighted = vec![0.0; npts * m];
        // The element's scalar matrix, row-major (row `i * M + tau`, `n M` long), and its
        // `scalar (x) I_3`: the sums run along contiguous rows, where a column-major `Mat` put
        // every term of the innermost loop in another column, and the product with `I_3` is
        // written directly (faer's `kron` was 10 % of this function: `perf`).
        let size = n * m;
        let mut scalar = vec![0.0; size * size];
        let mut element = Mat::<f64>::zeros(3 * size, 3 * size);
        for e in 0..model.mesh.elements() {
            checkpoint()?;
            let (ya, yb) = (model.mesh.ends[e], model.mesh.ends[e + 1]);
            let jac = 0.5 * (yb - ya);
            scalar.fill(0.0);
            for (g, (xi, wg)) in xs.iter().zip(&ws).enumerate() {
                let y = ya + (xi + 1.0) * jac;
                let (nv, nd) = kind.shape(*xi);
                let ny: Vec<f64> = nd.iter().map(|d| d / jac).collect();
                let sig: Vec<[f64; 6]> = (0..npts).map(|p| stress(e, g, y, p)).collect();
                // S_kl[tau][s] = sum_p w_p sigma_kl(p) G_k(tau, p) G_l(s, p), for k <= l; the
                // stress is symmetric, so S_lk = S_kl^T (below). All nine pairs by the loop were
                // 4 % of the paper study's CPU (`perf`); the loop skips the operators' exact zeros,
                // which a dense product would multiply (measured slower: docs/performance.md).
                for k in 0..3 {
                    for l in k..3 {
                        let blk = &mut sec[k * 3 + l];
                        blk.iter_mut().for_each(|v| *v = 0.0);
                        let mut any = false;
                        for p in 0..npts {
                            let s = quad.w[p] * sig[p][VOIGT[k][l]];
                            any |= s != 0.0;
                            for tau in 0..m {
                                weighted[p * m + tau] = s * ops[k][p * m + tau];
                            }
                        }
                        if !any {
                            continue;
                        }
                        for p in 0..npts {
                            let gl = &ops[l][p * m..(p + 1) * m];
                            for tau in 0..m {
                                let a = weighted[p * m + tau];
                                if a == 0.0 {
                                    continue;
                                }
                                let row = &mut blk[tau * m..(tau + 1) * m];
                                row.iter_mut().zip(gl).for_each(|(r, b)| *r += a * b);
                            }
                        }
                    }
                }
                for k in 0..3 {
                    for l in 0..k {
                        let (lower, upper) = sec.split_at_mut(k * 3 + l);
                        let (source, target) = (&lower[l * 3 + k], &mut upper[0]);
                        for tau in 0..m {
                            for s in 0..m {
                                target[tau * m + s] = source[s * m + tau];
                            }
                        }
                    }
                }
                let factor = |k: usize, i: usize| if k == 1 { ny[i] } else { nv[i] };
                for i in 0..n {
                    for j in 0..n {
                        for k in 0..3 {
                            for l in 0..3 {
                                let f = wg * jac * factor(k, i) * factor(l, j);
                                if f == 0.0 {
                                    continue;
                                }
                                let blk = &sec[k * 3 + l];
                                for tau in 0..m {
                                    let row = (i * m + tau) * size + j * m;
                                    let target = &mut scalar[row..row + m];
                                    for (t, b) in
                                        target.iter_mut().zip(&blk[tau * m..(tau + 1) * m])
                                    {
                                        *t += f * b;
                                    }
                                }
                            }
                        }
                    }
                }
            }
            let map = model.dofs.element_map(&model.mesh, e);
            // `scalar (x) I_3`: the element's local order is `(i * M + tau) * 3 + comp`.
            element.fill(0.0);
            for a in 0..size {
                for b in 0..size {
                    let v = scalar[a * size + b];
                    for comp in 0..3 {
                        element[(3 * a + comp, 3 * b + comp)] = v;
                    }
                }
            }
            pattern.add(&mut values, &map, &element);
        }
        Ok(values)
    }
}

/// The axial tension per `Omega^2` of the analytic model at station `y` [kg m]:
/// `T(y) / Omega^2 = rho A (1 - n_y^2) (r0 (L - y) + (L^2 - y^2) / 2) + F_tip`, where
/// `F_tip` is the tip body's radial pull per `Omega^2` (`m_t (r0 + L + d_t)` on a
/// perpendicular axis).
pub fn analytic_tension_per_omega2(
    mass_per_length: f64,
    axis: &Vector3<f64>,
    r0: f64,
    length: f64,
    tip_pull: f64,
    y: f64,
) -> f64 {
    let radial = 1.0 - axis.y * axis.y;
    mass_per_length * radial * (r0 * (length - y) + 0.5 * (length * length - y * y)) + tip_pull
}

/// Centrifugal load per `Omega^2` on the model's free DOFs (before any tip condensation):
/// `F = int rho N^T (I - n n^T) P0 dV`, `P0 = (x, r0 + y, z)` [N / (rad/s)^2].
pub fn centrifugal_load_per_omega2(model: &BeamModel, axis: &Vector3<f64>, r0: f64) -> Vec<f64> {
    let moments = section_load_moments(model);
    let mut load = vec![0.0; model.dof_count()];
    for e in 0..model.mesh.elements() {
        let map = model.dofs.element_map(&model.mesh, e);
        let local = element_centrifugal_load(model, &moments, axis, r0, e);
        for (d, f) in map.iter().zip(&local) {
            if let Some(d) = d {
                load[*d] += f;
            }
        }
    }
    load
}

/// Section moments `<rho F_tau>`, `<rho F_tau x>`, `<rho F_tau z>` of the load integrals.
pub(crate) fn section_load_moments(model: &BeamModel) -> Vec<[f64; 3]> {
    let basis = &model.basis;
    let quad = &model.quadrature;
    let m = basis.len;
    let rho = model.spec.material.density_kg_m3;
    let mut moments = vec![[0.0; 3]; m];
    for p in 0..quad.len() {
        let w = rho * quad.w[p];
        for (tau, mom) in moments.iter_mut().enumerate() {
            let f = w * basis.values[p * m + tau];
            mom[0] += f;
            mom[1] += f * quad.x[p];
            mom[2] += f * quad.z[p];
        }
    }
    moments
}

/// The centrifugal load per `Omega^2` of element `e` in its local order
/// `(i * M + tau) * 3 + comp`, clamped DOFs included (the root reactions need them).
pub(crate) fn element_centrifugal_load(
    model: &BeamModel,
    moments: &[[f64; 3]],
    axis: &Vector3<f64>,
    r0: f64,
    e: usize,
) -> Vec<f64> {
    let m = model.basis.len;
    let proj = perpendicular_projector(axis);
    let kind = model.spec.element_kind;
    let (xs, ws) = axial_rule(kind);
    let mut local = vec![0.0; kind.nodes() * m * 3];
    let (ya, yb) = (model.mesh.ends[e], model.mesh.ends[e + 1]);
    let jac = 0.5 * (yb - ya);
    for (xi, wg) in xs.iter().zip(&ws) {
        let y = ya + (xi + 1.0) * jac;
        let (nv, _) = kind.shape(*xi);
        for (i, ni) in nv.iter().enumerate() {
            for (tau, mom) in moments.iter().enumerate() {
                // (I - n n^T) (x, r0 + y, z) integrated against rho F_tau over the section.
                let field = [mom[1], mom[0] * (r0 + y), mom[2]];
                for comp in 0..3 {
                    let f: f64 = (0..3).map(|k| proj[(comp, k)] * field[k]).sum();
                    local[(i * m + tau) * 3 + comp] += wg * jac * ni * f;
                }
            }
        }
    }
    local
}

/// The stress field `C eps(q)` of a displacement `q` on the model's free DOFs, tabulated per
/// element, axial Gauss point and section point: `out[e][g][p]`.
pub fn stress_of_displacement(
    model: &BeamModel,
    q: &[f64],
) -> Result<Vec<Vec<Vec<[f64; 6]>>>, EigenError> {
    let basis = &model.basis;
    let quad = &model.quadrature;
    let (m, npts) = (basis.len, quad.len());
    let kind = model.spec.element_kind;
    let n = kind.nodes();
    let c = model.material_stiffness;
    let (xs, _) = axial_rule(kind);
    let mut out = Vec::with_capacity(model.mesh.elements());
    for e in 0..model.mesh.elements() {
        checkpoint()?;
        let (ya, yb) = (model.mesh.ends[e], model.mesh.ends[e + 1]);
        let jac = 0.5 * (yb - ya);
        let map = model.dofs.element_map(&model.mesh, e);
        let coef = |i: usize, tau: usize, comp: usize| -> f64 {
            map[(i * m + tau) * 3 + comp].map_or(0.0, |d| q[d])
        };
        let mut per_g = Vec::with_capacity(xs.len());
        for xi in &xs {
            let (nv, nd) = kind.shape(*xi);
            // Section coefficient fields u_tau(comp) and their y-derivatives at this station.
            let mut u = vec![[0.0; 3]; m];
            let mut uy = vec![[0.0; 3]; m];
            for i in 0..n {
                for tau in 0..m {
                    for comp in 0..3 {
                        let v = coef(i, tau, comp);
                        u[tau][comp] += nv[i] * v;
                        uy[tau][comp] += nd[i] / jac * v;
                    }
                }
            }
            let mut per_p = Vec::with_capacity(npts);
            for p in 0..npts {
                let (mut d, mut dx, mut dz) = ([0.0; 3], [0.0; 3], [0.0; 3]);
                for tau in 0..m {
                    let (f, fx, fz) = (
                        basis.values[p * m + tau],
                        basis.d_dx[p * m + tau],
                        basis.d_dz[p * m + tau],
                    );
                    for comp in 0..3 {
                        d[comp] += f * uy[tau][comp];
                        dx[comp] += fx * u[tau][comp];
                        dz[comp] += fz * u[tau][comp];
                    }
                }
                // Voigt xx, yy, zz, xy, xz, yz with engineering shears.
                let eps = [
                    dx[0],
                    d[1],
                    dz[2],
                    d[0] + dx[1],
                    dz[0] + dx[2],
                    dz[1] + d[2],
                ];
                let mut sigma = [0.0; 6];
                for (i, s) in sigma.iter_mut().enumerate() {
                    *s = (0..6).map(|k| c[i][k] * eps[k]).sum();
                }
                per_p.push(sigma);
            }
            per_g.push(per_p);
        }
        out.push(per_g);
    }
    Ok(out)
}

/// The consistent prestress added to `k2` (per `Omega^2`, pattern order): the static CUF
/// solve `K_e q_s = F_cf` of the boom's centrifugal load and the tip body's `[force; moment]`
/// `body_load`, the stress `sigma0 = C eps(q_s)`, and its full geometric stiffness.
///
/// The static problem is solved on the boom with a free tip section loaded by the body's force
/// and moment as beam-theory tractions ([`add_tip_traction`]), not through the rigid end
/// section: the rigid fitting's Poisson boundary layer is about `sqrt(r h) ~ 1 mm` long, far
/// below the element length, and smeared over a 6 cm element it adds a spurious,
/// mesh-dependent torsional stiffness (docs/paper-reproduction.md, "consistent prestress").
///
/// `factor` is the Cholesky factor of `model.stiffness` (made here when `None`).
pub fn add_consistent_geometric(
    model: &BeamModel,
    axis: &Vector3<f64>,
    r0: f64,
    body_load: Option<&Vector6<f64>>,
    factor: Option<&SparseCholesky>,
    par: Par,
    k2: &mut [f64],
) -> Result<(), EigenError> {
    let mut load = centrifugal_load_per_omega2(model, axis, r0);
    if let Some(fm) = body_load {
        add_tip_traction(model, fm, &mut load);
    }
    checkpoint()?;
    let own;
    let factor = match factor {
        Some(f) => f,
        None => {
            own = SparseCholesky::new(&model.stiffness, par)?;
            &own
        }
    };
    let static_q = factor.solve(&load);
    checkpoint()?;
    let stress = stress_of_displacement(model, &static_q)?;
    let geo = stress_geometric(model, &|e, g, _, p| stress[e][g][p])?;
    k2.iter_mut().zip(&geo).for_each(|(a, b)| *a += b);
    Ok(())
}

/// The consistent prestress with the tip body's load introduced through the rigid end section
/// (docs/theory.md section 4.7), added to `k2` (per `Omega^2`, pattern order); returns the
/// matching rigid-link stiffness per `Omega^2` on the masters (rotation block).
///
/// The static problem is solved on the condensed system (the tip node follows the body's
/// masters, which carry the body's force and moment), so the stress has the rigid fitting's
/// boundary layer. Its geometric stiffness is large at the tip (the restrained Poisson
/// contraction's in-plane stresses); the consistent counterpart is the work of the fitting's
/// reactions on the second-order motion of the rigid section, `u2 = 1/2 v x (v x p)`:
/// `R . u2 = 1/2 v^T (sym(Q) - tr(Q) I) v`, `Q = sum_tau R_tau (x) p_tau`, `R` the
/// fitting's force on the boom's tip node. (On the body, the reaction is `-R`: the often-quoted
/// `tr(Q) I - sym(Q)` with `Q` of the reaction on the body.)
pub fn add_rigid_section_geometric(
    model: &BeamModel,
    axis: &Vector3<f64>,
    r0: f64,
    body_load: &Vector6<f64>,
    par: Par,
    k2: &mut [f64],
) -> Result<Matrix6<f64>, EigenError> {
    let load = centrifugal_load_per_omega2(model, axis, r0);
    let tip = TipCondensation::new(model);
    let condensed = tip.condense(&model.stiffness, None, true);
    let mut f = tip.restrict(&load);
    let first = f.len() - 6;
    for k in 0..6 {
        f[first + k] += body_load[k];
    }
    checkpoint()?;
    let static_q = tip.expand(&SparseCholesky::new(&condensed, par)?.solve(&f));
    checkpoint()?;
    let stress = stress_of_displacement(model, &static_q)?;
    let geo = stress_geometric(model, &|e, g, _, p| stress[e][g][p])?;
    k2.iter_mut().zip(&geo).for_each(|(a, b)| *a += b);
    // The fitting's force on the tip node: what the node's equations need beyond the boom's
    // own load there.
    let kq = sparse_times_vec(&model.stiffness, &static_q);
    let basis = &model.basis;
    let lever = [
        basis.coefficients_of_linear_field(0.0, 1.0, 0.0),
        vec![0.0; basis.len],
        basis.coefficients_of_linear_field(0.0, 0.0, 1.0),
    ];
    let node = model.mesh.nodes() - 1;
    let mut q = Matrix3::zeros();
    for tau in 0..basis.len {
        for c in 0..3 {
            if let Some(d) = model.dofs.dof(node, tau, c) {
                let r = kq[d] - load[d];
                for (k, arm) in lever.iter().enumerate() {
                    q[(c, k)] += r * arm[tau];
                }
            }
        }
    }
    Ok(rigid_link_stiffness(&q))
}

/// `[[0, 0], [0, sym(Q) - tr(Q) I]]`: the stiffness of the work `R . u2` of forces with
/// moments `Q = sum R (x) p` on a rigid section's second-order motion (docs/theory.md 4.7).
pub fn rigid_link_stiffness(q: &Matrix3<f64>) -> Matrix6<f64> {
    let block = (q + q.transpose()) * 0.5 - Matrix3::identity() * q.trace();
    let mut out = Matrix6::zeros();
    out.fixed_view_mut::<3, 3>(3, 3).copy_from(&block);
    out
}

/// The analytic prestress `<F F> / A * int T(y) N_i,y N_j,y dy * I_3` added to `k2`.
pub fn add_analytic_geometric(
    model: &BeamModel,
    axis: &Vector3<f64>,
    r0: f64,
    tip_pull: f64,
    k2: &mut [f64],
) {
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
            .add_product(k2, &map, &gram, &tension, 3, &Matrix3::identity());
    }
}

/// The analytic tension expressed as a stress field `sigma_yy = T / A` and fed through the
/// full-stress routine (for the check that it reproduces [`analytic_geometric`]).
pub fn analytic_stress_geometric(
    model: &BeamModel,
    hub: &Hub,
    tip_pull: f64,
) -> Result<Vec<f64>, EigenError> {
    let axis = hub.unit_axis();
    let si = &model.integrals;
    let area = model.properties.area_m2;
    let (mpl, length) = (si.mass_per_length_kg_m, model.spec.length_m);
    stress_geometric(model, &|_, _, y, _| {
        let t = analytic_tension_per_omega2(mpl, &axis, hub.base_radius_m, length, tip_pull, y);
        [0.0, t / area, 0.0, 0.0, 0.0, 0.0]
    })
}

/// The analytic geometric stiffness alone, in pattern order.
pub fn analytic_geometric(model: &BeamModel, hub: &Hub, tip_pull: f64) -> Vec<f64> {
    let mut k = model.pattern.zeros();
    add_analytic_geometric(model, &hub.unit_axis(), hub.base_radius_m, tip_pull, &mut k);
    k
}

/// Adds the tip section's share of a force and moment `[F; M]` (about the tip-section centroid)
/// spread as the linear tractions of beam theory: `t_y = F_y / A + a x + b z` carrying
/// `M_x = -int z t_y`, `M_z = int x t_y`; uniform shear `F_x / A`, `F_z / A`; the torque as
/// `c (z, 0, -x)` with `c = M_y / (I_xx + I_zz)`.
fn add_tip_traction(model: &BeamModel, fm: &Vector6<f64>, load: &mut [f64]) {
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
