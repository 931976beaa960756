//! The tip load: a rigid body on a rigid end section (docs/theory.md section 5).
//!
//! The tip section moves rigidly with the body, so the tip node's `3M` expansion coefficients
//! are replaced by the body's 6 master DOFs `[a; v]` (translation and small rotation about the
//! tip-section centroid): `q_tip = T_r [a; v]`. The body then adds its own mass, Coriolis,
//! spin-softening and centrifugal rotational-stiffening matrices on those 6 DOFs.
//!
//! A body point `p` (relative to the tip-section centroid) moves by `u_p = a + v x p = T_p [a; v]`
//! with `T_p = [I, -p~]`. Every body matrix is an integral of `T_p^T A T_p` for a constant 3x3
//! `A`, so it needs only the body's mass, first moment `m c` and second moments
//! `S = int rho p p^T dV`.

use crate::solver::discretization::expansion::SectionBasis;
use faer::Mat;
use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};

/// A rigid body given by its mass and moments about the tip-section centroid.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TipBody {
    /// Mass [kg].
    pub mass_kg: f64,
    /// Centre of mass `c` relative to the tip-section centroid [m].
    pub centre_m: Vector3<f64>,
    /// Second moments about the centre of mass, `int rho (p - c)(p - c)^T dV` [kg m^2].
    pub second_moment_about_centre: Matrix3<f64>,
}

/// `I - n n^T` of a unit axis: the projection onto the plane the axis is normal to.
pub fn perpendicular_projector(n: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::identity() - n * n.transpose()
}

impl TipBody {
    /// A homogeneous cuboid with edges `[l_y, l_x, l_z]` (along y, x, z), flush against the tip
    /// section and centred on the boom axis, shifted by `offset_m`.
    pub fn cuboid(mass_kg: f64, edges_yxz_m: [f64; 3], offset_m: [f64; 3]) -> TipBody {
        let [ly, lx, lz] = edges_yxz_m;
        let k = mass_kg / 12.0;
        TipBody {
            mass_kg,
            centre_m: Vector3::new(offset_m[0], 0.5 * ly + offset_m[1], offset_m[2]),
            second_moment_about_centre: Matrix3::from_diagonal(&Vector3::new(
                k * lx * lx,
                k * ly * ly,
                k * lz * lz,
            )),
        }
    }

    /// Inertia tensor about the centre of mass, `tr(S) I - S` [kg m^2].
    pub fn inertia_about_centre(&self) -> Matrix3<f64> {
        let s = &self.second_moment_about_centre;
        Matrix3::identity() * s.trace() - s
    }

    /// `S = int rho p p^T dV` about the tip-section centroid (parallel-axis shift).
    fn second_moment(&self) -> Matrix3<f64> {
        self.second_moment_about_centre + self.centre_m * self.centre_m.transpose() * self.mass_kg
    }

    /// `int rho T_p^T A T_p dV` for a constant 3x3 `A`:
    /// `[[m A, -m A c~], [m c~ A, -int p~ A p~]]`; the last block is bilinear in `p`, so it
    /// integrates through `S`: `int p~ A p~ = sum_ij S_ij e_i~ A e_j~`.
    fn moment_of(&self, a: &Matrix3<f64>) -> Matrix6<f64> {
        let m = self.mass_kg;
        let c = self.centre_m.cross_matrix();
        let s = self.second_moment();
        let mut quad = Matrix3::zeros();
        for i in 0..3 {
            for j in 0..3 {
                if s[(i, j)] != 0.0 {
                    let ei = Vector3::ith(i, 1.0).cross_matrix();
                    let ej = Vector3::ith(j, 1.0).cross_matrix();
                    quad += ei * a * ej * s[(i, j)];
                }
            }
        }
        let mut out = Matrix6::zeros();
        out.fixed_view_mut::<3, 3>(0, 0).copy_from(&(a * m));
        out.fixed_view_mut::<3, 3>(0, 3).copy_from(&(a * c * -m));
        out.fixed_view_mut::<3, 3>(3, 0).copy_from(&(c * a * m));
        out.fixed_view_mut::<3, 3>(3, 3).copy_from(&(-quad));
        out
    }

    /// `M_b = [[m I, -m c~], [m c~, J_O]]` [kg, kg m, kg m^2].
    pub fn mass_matrix(&self) -> Matrix6<f64> {
        self.moment_of(&Matrix3::identity())
    }

    /// Coriolis matrix per unit spin rate, `int rho T_p^T (2 n~) T_p dV` (skew).
    pub fn coriolis_per_omega(&self, axis: &Vector3<f64>) -> Matrix6<f64> {
        self.moment_of(&(axis.cross_matrix() * 2.0))
    }

    /// Spin softening per `Omega^2`, `-int rho T_p^T (I - n n^T) T_p dV`.
    pub fn softening_per_omega2(&self, axis: &Vector3<f64>) -> Matrix6<f64> {
        -self.moment_of(&perpendicular_projector(axis))
    }

    /// Centrifugal rotational stiffening per `Omega^2` on the rotation block (docs/theory.md
    /// section 5): `int rho [(p . R_perp) I - (p R_perp^T + R_perp p^T) / 2] dV`, with
    /// `R = (0, tip_radius, 0) + p` the body point's position from the spin axis.
    pub fn rotational_stiffening_per_omega2(
        &self,
        axis: &Vector3<f64>,
        tip_radius_m: f64,
    ) -> Matrix6<f64> {
        let p = perpendicular_projector(axis);
        let p_r0 = p * Vector3::new(0.0, tip_radius_m, 0.0);
        // int rho p R_perp^T = m c (P r0)^T + S P  (P symmetric).
        let x = self.centre_m * p_r0.transpose() * self.mass_kg + self.second_moment() * p;
        let block = Matrix3::identity() * x.trace() - (x + x.transpose()) * 0.5;
        let mut out = Matrix6::zeros();
        out.fixed_view_mut::<3, 3>(3, 3).copy_from(&block);
        out
    }

    /// The body's centrifugal load per `Omega^2` on the master DOFs,
    /// `int rho T_p^T (I - n n^T) R dV` [N, N m per (rad/s)^2]: force, then moment about the
    /// tip-section centroid.
    pub fn centrifugal_load_per_omega2(
        &self,
        axis: &Vector3<f64>,
        tip_radius_m: f64,
    ) -> Vector6<f64> {
        let p = perpendicular_projector(axis);
        let (m, c) = (self.mass_kg, self.centre_m);
        let r0 = Vector3::new(0.0, tip_radius_m, 0.0);
        let force = p * (r0 + c) * m;
        // int p x P (r0 + p) = m c x P r0 + sum_ij S_ij e_i x P e_j.
        let s = self.second_moment();
        let mut moment = c.cross(&(p * r0)) * m;
        for i in 0..3 {
            for j in 0..3 {
                let ei: Vector3<f64> = Vector3::ith(i, 1.0);
                moment += ei.cross(&p.column(j).into_owned()) * s[(i, j)];
            }
        }
        Vector6::new(force.x, force.y, force.z, moment.x, moment.y, moment.z)
    }
}

/// `T_r`: the tip node's `3M` coefficients (row `tau * 3 + comp`) of the rigid section motion
/// `u = a + v x (x, 0, z)`, one column per master DOF `[a_x, a_y, a_z, v_x, v_y, v_z]`.
pub fn rigid_section_map(basis: &SectionBasis) -> Mat<f64> {
    let m = basis.len;
    let one = basis.coefficients_of_linear_field(1.0, 0.0, 0.0);
    let x = basis.coefficients_of_linear_field(0.0, 1.0, 0.0);
    let z = basis.coefficients_of_linear_field(0.0, 0.0, 1.0);
    let mut t = Mat::<f64>::zeros(3 * m, 6);
    for tau in 0..m {
        // u_x = a_x + v_y z;  u_y = a_y + v_z x - v_x z;  u_z = a_z - v_y x.
        t[(tau * 3, 0)] = one[tau];
        t[(tau * 3 + 1, 1)] = one[tau];
        t[(tau * 3 + 2, 2)] = one[tau];
        t[(tau * 3 + 1, 3)] = -z[tau];
        t[(tau * 3, 4)] = z[tau];
        t[(tau * 3 + 2, 4)] = -x[tau];
        t[(tau * 3 + 1, 5)] = x[tau];
    }
    t
}

#[cfg(test)]
mod tests {
    use super::*;

    fn x_axis() -> Vector3<f64> {
        Vector3::x()
    }

    fn point_mass(m: f64, d: f64) -> TipBody {
        TipBody {
            mass_kg: m,
            centre_m: Vector3::new(0.0, d, 0.0),
            second_moment_about_centre: Matrix3::zeros(),
        }
    }

    /// Net rotational stiffness (geometric minus softening) on the rotation DOF `k`.
    fn net_rotation(body: &TipBody, tip_radius: f64, k: usize) -> f64 {
        body.rotational_stiffening_per_omega2(&x_axis(), tip_radius)[(3 + k, 3 + k)]
            + body.softening_per_omega2(&x_axis())[(3 + k, 3 + k)]
    }

    #[test]
    fn point_mass_is_a_centrifugal_pendulum_in_plane_and_a_flapping_hinge_out_of_plane() {
        let (m, d, tip) = (0.3, 0.05, 1.7);
        // In-plane rotation (about the spin axis x): m Omega^2 d (r0 + L).
        let in_plane = net_rotation(&point_mass(m, d), tip, 0);
        assert!((in_plane - m * d * tip).abs() < 1e-14, "{in_plane}");
        // Out-of-plane rotation (about z): m Omega^2 d (r0 + L + d).
        let out_of_plane = net_rotation(&point_mass(m, d), tip, 2);
        assert!(
            (out_of_plane - m * d * (tip + d)).abs() < 1e-14,
            "{out_of_plane}"
        );
    }

    #[test]
    fn cuboid_mass_matrix_has_the_mass_centre_and_inertia() {
        let (m, ly, lx, lz) = (2.0, 0.1, 0.3, 0.2);
        let body = TipBody::cuboid(m, [ly, lx, lz], [0.0; 3]);
        let mb = body.mass_matrix();
        for i in 0..3 {
            assert_eq!(mb[(i, i)], m);
        }
        let d = ly / 2.0;
        // Rotational inertia about the tip centroid: about x, (l_y^2 + l_z^2)/12 m + m d^2.
        let jx = m * (ly * ly + lz * lz) / 12.0 + m * d * d;
        let jy = m * (lx * lx + lz * lz) / 12.0;
        let jz = m * (lx * lx + ly * ly) / 12.0 + m * d * d;
        assert!((mb[(3, 3)] - jx).abs() < 1e-15);
        assert!((mb[(4, 4)] - jy).abs() < 1e-15);
        assert!((mb[(5, 5)] - jz).abs() < 1e-15);
        // Translation-rotation coupling: a rotation v_x moves the centre by v x c = (0, 0, d v_x).
        assert!((mb[(2, 3)] - m * d).abs() < 1e-15);
        assert!((mb[(0, 5)] + m * d).abs() < 1e-15);
        assert!((mb - mb.transpose()).amax() < 1e-15);
    }

    #[test]
    fn cuboid_torsional_centrifugal_stiffness_is_m_h2_minus_w2_over_12() {
        // Rotation about the boom axis y: Omega^2 m (h_F^2 - w_F^2) / 12 (docs/theory.md
        // section 5).
        let (m, ly, w, h) = (1.5, 0.02, 0.06, 0.01);
        let body = TipBody::cuboid(m, [ly, w, h], [0.0; 3]);
        let net = net_rotation(&body, 2.0, 1);
        let expected = m * (h * h - w * w) / 12.0;
        assert!((net - expected).abs() < 1e-15, "{net} vs {expected}");
    }

    #[test]
    fn coriolis_is_skew_and_softening_symmetric() {
        let body = TipBody::cuboid(1.0, [0.1, 0.2, 0.3], [0.01, 0.02, -0.03]);
        let axis = Vector3::new(0.6, 0.0, 0.8);
        let g = body.coriolis_per_omega(&axis);
        let k = body.softening_per_omega2(&axis);
        let geo = body.rotational_stiffening_per_omega2(&axis, 1.0);
        assert!((g + g.transpose()).amax() < 1e-14);
        assert!((k - k.transpose()).amax() < 1e-14);
        assert!((geo - geo.transpose()).amax() < 1e-14);
    }

    #[test]
    fn centrifugal_load_is_the_mass_times_the_centre_distance() {
        let body = TipBody::cuboid(0.5, [0.04, 0.02, 0.02], [0.0; 3]);
        let f = body.centrifugal_load_per_omega2(&x_axis(), 1.2);
        assert!((f[1] - 0.5 * (1.2 + 0.02)).abs() < 1e-15);
        assert!(f[0].abs() < 1e-15 && f[2].abs() < 1e-15);
        // The centre lies on the radial line: no moment.
        assert!(f.fixed_rows::<3>(3).amax() < 1e-15);
    }
}
