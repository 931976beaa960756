//! One boom's root tied rigidly to the hub (docs/satellite.md section 3).
//!
//! The boom's displacement is split exactly into the rigid motion of its root section and a
//! motion relative to it: `u = T_X [a; v] + w`, `T_X = [I, -X~]`, with `w` on the clamped
//! boom's DOFs (the existing `SpinningSystem`, tip body condensed). A rigid field is exact in
//! every expansion (docs/theory.md section 2.3) and strains nothing, so `K_e` does not couple
//! the root masters; the other matrices couple them through six columns each (this module),
//! "constraint modes" that for a rigid interface are the boom's rigid-body motions:
//!
//! * mass, Coriolis and softening: the consistent load of the body-force densities
//!   `rho T_X e_k`, `rho 2 n~ T_X e_k`, `-rho P T_X e_k` (plus the tip body's 6x6 matrices
//!   times the tip's rigid motion);
//! * the prestress: `w^T K_sigma (v x X) = w . (v x f) + w . (v x t_tip)`: the geometric
//!   stiffness applied to a rigid rotation is the consistent load of the *rotated* prestress
//!   load (derived from the discrete equilibrium in docs/satellite.md section 3.2); the tip
//!   load's moment enters with half weight, the symmetric part of its section distribution is
//!   neglected (section scale); with the load through the rigid end section
//!   (`Prestress::ConsistentRigidSection`) that part cancels the rigid-link term's coupling
//!   exactly (docs/satellite.md section 3.2).

use super::hub::MassProperties;
use crate::solver::discretization::model::{BeamModel, ModelSpec};
use crate::solver::discretization::section::{QuadratureDensity, SectionQuadrature};
use crate::solver::spinning::prestress::{axial_rule, section_load_moments};
use crate::solver::spinning::rigid_body::{perpendicular_projector, TipBody};
use crate::solver::spinning::system::{Prestress, SpinningSystem};
use faer::Mat;
use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};

/// The six root-coupling columns of one boom on its clamped system's DOFs, and its rigid
/// mass properties (boom and tip body about the root-section centroid, boom frame).
pub struct BoomCoupling {
    /// Boom plus tip body, about the root-section centroid, boom frame.
    pub props: MassProperties,
    /// `J^T M_full T_X` (system DOFs x 6) [kg, kg m].
    pub mass: Mat<f64>,
    /// `J^T G_1,full T_X` [kg, kg m].
    pub g1: Mat<f64>,
    /// `J^T K_2,full T_X` [kg, kg m].
    pub k2: Mat<f64>,
}

/// `int rho N_i F_tau (A X + b) dV` on the model's free DOFs, `X = (x, y, z)` from the root
/// centroid: the consistent load of an affine body-force density per unit density.
pub fn affine_load(model: &BeamModel, a: &Matrix3<f64>, b: &Vector3<f64>) -> Vec<f64> {
    let moments = section_load_moments(model);
    let m = model.basis.len;
    let kind = model.spec.element_kind;
    let (xs, ws) = axial_rule(kind);
    let mut load = vec![0.0; model.dof_count()];
    for e in 0..model.mesh.elements() {
        let map = model.dofs.element_map(&model.mesh, e);
        let (ya, yb) = (model.mesh.ends[e], model.mesh.ends[e + 1]);
        let jac = 0.5 * (yb - ya);
        for (xi, wg) in xs.iter().zip(&ws) {
            let y = ya + (xi + 1.0) * jac;
            let (nv, _) = kind.shape(*xi);
            for (i, ni) in nv.iter().enumerate() {
                for (tau, mom) in moments.iter().enumerate() {
                    // int rho F_tau (x, y, z) dA and int rho F_tau dA.
                    let first = Vector3::new(mom[1], mom[0] * y, mom[2]);
                    let field = a * first + b * mom[0];
                    for comp in 0..3 {
                        if let Some(d) = map[(i * m + tau) * 3 + comp] {
                            load[d] += wg * jac * ni * field[comp];
                        }
                    }
                }
            }
        }
    }
    load
}

/// The boom's own mass properties about the root-section centroid (boom frame), from the
/// solver's section quadrature: `int rho (x, y, z) (x, y, z)^T dV`, `y in [0, L]`.
pub fn boom_properties(model: &BeamModel) -> MassProperties {
    properties_on(
        &model.quadrature,
        model.spec.material.density_kg_m3,
        model.spec.length_m,
    )
}

/// [`boom_properties`] without building the model: the same quadrature as
/// `BeamModel::build` of `spec` (bit for bit), so that a request's satellite layout (the
/// principal-axis and radial checks) is judged at validation exactly as the run will see it.
pub fn boom_properties_of_spec(spec: &ModelSpec) -> MassProperties {
    let density = QuadratureDensity::for_order(spec.order).refined(spec.quadrature_refinement);
    properties_on(
        &spec.section.quadrature(density),
        spec.material.density_kg_m3,
        spec.length_m,
    )
}

fn properties_on(q: &SectionQuadrature, rho: f64, l: f64) -> MassProperties {
    let (mut a, mut sx, mut sz, mut sxx, mut sxz, mut szz) = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    for p in 0..q.len() {
        let (x, z, w) = (q.x[p], q.z[p], q.w[p]);
        a += w;
        sx += w * x;
        sz += w * z;
        sxx += w * x * x;
        sxz += w * x * z;
        szz += w * z * z;
    }
    let (l2, l3) = (l * l / 2.0, l * l * l / 3.0);
    MassProperties {
        mass_kg: rho * a * l,
        first_moment_kg_m: Vector3::new(sx * l, a * l2, sz * l) * rho,
        second_moment_kg_m2: Matrix3::new(
            sxx * l,
            sx * l2,
            sxz * l,
            sx * l2,
            a * l3,
            sz * l2,
            sxz * l,
            sz * l2,
            szz * l,
        ) * rho,
    }
}

/// The rigid field of root master `k` as an affine map `(A, b)`: `e_k` for a translation,
/// `e_j x X` for a rotation `j = k - 3`.
fn rigid_field(k: usize) -> (Matrix3<f64>, Vector3<f64>) {
    if k < 3 {
        (Matrix3::zeros(), Vector3::ith(k, 1.0))
    } else {
        (Vector3::ith(k - 3, 1.0).cross_matrix(), Vector3::zeros())
    }
}

/// The tip's rigid motion for root master `k`: `[e_k; 0]` or `[e_j x r_tip; e_j]`.
fn tip_motion(k: usize, length_m: f64) -> Vector6<f64> {
    let mut out = Vector6::zeros();
    if k < 3 {
        out[k] = 1.0;
    } else {
        let e = Vector3::ith(k - 3, 1.0);
        let t = e.cross(&Vector3::new(0.0, length_m, 0.0));
        out.fixed_rows_mut::<3>(0).copy_from(&t);
        out[k] = 1.0;
    }
    out
}

impl BoomCoupling {
    /// The couplings of the clamped boom system `sys` (boom frame; its hub's axis is the spin
    /// axis in that frame and its base radius the root's distance from the axis).
    pub fn new(sys: &SpinningSystem<'_>) -> BoomCoupling {
        let model = sys.model;
        let setup = &sys.setup;
        let axis = setup.hub.unit_axis();
        let r0 = setup.hub.base_radius_m;
        let length = model.spec.length_m;
        let tip_radius = r0 + length;
        let proj = perpendicular_projector(&axis);
        let n = sys.dim();
        let (mut g1, mut k2) = (Mat::<f64>::zeros(n, 6), Mat::<f64>::zeros(n, 6));
        let body = setup.tip.map(|b| BodyParts::of(&b, &axis, tip_radius));
        let to_system = |load: Vec<f64>| on_system(sys, load);
        for k in 0..6 {
            let (a, b) = rigid_field(k);
            let mut cg = to_system(affine_load(
                model,
                &(axis.cross_matrix() * 2.0 * a),
                &(axis.cross_matrix() * 2.0 * b),
            ));
            let mut ck = to_system(affine_load(model, &(-proj * a), &(-proj * b)));
            if k >= 3 {
                // The rotated prestress load `v x f` (module doc).
                let v = Vector3::ith(k - 3, 1.0).cross_matrix();
                // The full centrifugal density `rho P (x, r0 + y, z)` on both prestress models:
                // the consistent stress is in discrete equilibrium with it (the identity is then
                // exact); the analytic `T(y)` carries only its axial part, but with the full
                // density the spin angle stays exactly cyclic (rotating everything about the
                // spin axis costs no energy), which the elimination of the spin angle needs.
                let (pa, pb) = (v * proj, v * proj * Vector3::new(0.0, r0, 0.0));
                let rotated = to_system(affine_load(model, &pa, &pb));
                ck.iter_mut().zip(&rotated).for_each(|(c, r)| *c += r);
            }
            if let Some(parts) = &body {
                let first = n - 6;
                let t = tip_motion(k, length);
                let add = |col: &mut Vec<f64>, mat: &Matrix6<f64>| {
                    let y = mat * t;
                    for i in 0..6 {
                        col[first + i] += y[i];
                    }
                };
                add(&mut cg, &parts.g1);
                add(&mut ck, &parts.k2);
                if k >= 3 {
                    let v = Vector3::ith(k - 3, 1.0);
                    // Through the rigid end section the tip term is exact: the fitting's
                    // reactions `R` give `th^T (tr(Q) I - Q) v`, `Q = sum R (x) p`; its skew
                    // part is the `v x M / 2` below, its symmetric part `-B v` cancels the
                    // rigid-link term `B` (on the masters' rotations, a function of the
                    // section's absolute rotation) applied to the tip's rigid motion, `+B v`.
                    let (force, moment) = match setup.prestress {
                        Prestress::Consistent | Prestress::ConsistentRigidSection => (
                            parts.load.fixed_rows::<3>(0).into_owned(),
                            parts.load.fixed_rows::<3>(3).into_owned() * 0.5,
                        ),
                        Prestress::Analytic => (Vector3::y() * parts.load[1], Vector3::zeros()),
                    };
                    let (tf, tm) = (v.cross(&force), v.cross(&moment));
                    for i in 0..3 {
                        ck[first + i] += tf[i];
                        ck[first + 3 + i] += tm[i];
                    }
                }
            }
            for i in 0..n {
                g1[(i, k)] = cg[i];
                k2[(i, k)] = ck[i];
            }
        }
        let (mass, props) = root_mass(sys);
        BoomCoupling {
            props,
            mass,
            g1,
            k2,
        }
    }
}

/// A load on the model's free DOFs restricted to the system's (the tip node condensed onto
/// the tip body's masters, when there is one).
fn on_system(sys: &SpinningSystem<'_>, load: Vec<f64>) -> Vec<f64> {
    match &sys.tip {
        Some(t) => t.restrict(&load),
        None => load,
    }
}

/// `J^T M_full T_X` (system DOFs x 6: the mass load of the root section's three rigid
/// translations and three rigid rotations, tip body included) and the mass properties of
/// boom and tip body about the root-section centroid (boom frame): the mass coupling of a
/// boom with its hub, and the modal participation of a clamped boom's modes
/// (`post::participation`).
pub fn root_mass(sys: &SpinningSystem<'_>) -> (Mat<f64>, MassProperties) {
    let model = sys.model;
    let setup = &sys.setup;
    let length = model.spec.length_m;
    let n = sys.dim();
    let mut mass = Mat::<f64>::zeros(n, 6);
    let body_mass = setup.tip.map(|b| b.mass_matrix());
    for k in 0..6 {
        let (a, b) = rigid_field(k);
        let mut cm = on_system(sys, affine_load(model, &a, &b));
        if let Some(m6) = &body_mass {
            let y = m6 * tip_motion(k, length);
            for i in 0..6 {
                cm[n - 6 + i] += y[i];
            }
        }
        for (i, c) in cm.iter().enumerate() {
            mass[(i, k)] = *c;
        }
    }
    let mut props = boom_properties(model);
    if let Some(tip) = &setup.tip {
        props = props.plus(&MassProperties::of_tip(tip, Vector3::new(0.0, length, 0.0)));
    }
    (mass, props)
}

/// The tip body's matrices on its masters (as `SpinningSystem` adds them) and its centrifugal
/// load `[F; M]` per `Omega^2`.
struct BodyParts {
    g1: Matrix6<f64>,
    k2: Matrix6<f64>,
    load: Vector6<f64>,
}

impl BodyParts {
    fn of(body: &TipBody, axis: &Vector3<f64>, tip_radius_m: f64) -> BodyParts {
        BodyParts {
            g1: body.coriolis_per_omega(axis),
            k2: body.softening_per_omega2(axis)
                + body.rotational_stiffening_per_omega2(axis, tip_radius_m),
            load: body.centrifugal_load_per_omega2(axis, tip_radius_m),
        }
    }
}
