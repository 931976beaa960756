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

use super::expansion::SectionBasis;
use faer::Mat;

pub type M3 = [[f64; 3]; 3];
pub type M6 = [[f64; 6]; 6];

/// A rigid body given by its mass and moments about the tip-section centroid.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TipBody {
    pub mass_kg: f64,
    /// Centre of mass `c` relative to the tip-section centroid [m].
    pub centre_m: [f64; 3],
    /// Second moments about the centre of mass, `int rho (p - c)(p - c)^T dV` [kg m^2].
    pub second_moment_about_centre: M3,
}

impl TipBody {
    /// A homogeneous cuboid with edges `[l_y, l_x, l_z]` (along y, x, z), flush against the tip
    /// section and centred on the boom axis, shifted by `offset_m`.
    pub fn cuboid(mass_kg: f64, edges_yxz_m: [f64; 3], offset_m: [f64; 3]) -> TipBody {
        let [ly, lx, lz] = edges_yxz_m;
        let k = mass_kg / 12.0;
        TipBody {
            mass_kg,
            centre_m: [offset_m[0], 0.5 * ly + offset_m[1], offset_m[2]],
            second_moment_about_centre: [
                [k * lx * lx, 0.0, 0.0],
                [0.0, k * ly * ly, 0.0],
                [0.0, 0.0, k * lz * lz],
            ],
        }
    }

    /// Inertia tensor about the centre of mass, `tr(S) I - S` [kg m^2].
    pub fn inertia_about_centre(&self) -> M3 {
        inertia_of(&self.second_moment_about_centre)
    }

    /// `S = int rho p p^T dV` about the tip-section centroid (parallel-axis shift).
    fn second_moment(&self) -> M3 {
        let (m, c) = (self.mass_kg, self.centre_m);
        let mut s = self.second_moment_about_centre;
        for i in 0..3 {
            for j in 0..3 {
                s[i][j] += m * c[i] * c[j];
            }
        }
        s
    }

    /// `int rho T_p^T A T_p dV` for a constant 3x3 `A`.
    fn moment_of(&self, a: &M3) -> M6 {
        let m = self.mass_kg;
        let c = cross_matrix(self.centre_m);
        let s = self.second_moment();
        let mut out = [[0.0; 6]; 6];
        // [[A, -A p~], [p~ A, -p~ A p~]]; the last block is bilinear in p, so it integrates
        // through S: int p~ A p~ = sum_ij S_ij E_i~ A E_j~.
        let a_c = mul(a, &c);
        let c_a = mul(&c, a);
        let mut quad = [[0.0; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                if s[i][j] == 0.0 {
                    continue;
                }
                let term = mul(&mul(&cross_matrix(unit(i)), a), &cross_matrix(unit(j)));
                for r in 0..3 {
                    for q in 0..3 {
                        quad[r][q] += s[i][j] * term[r][q];
                    }
                }
            }
        }
        for r in 0..3 {
            for q in 0..3 {
                out[r][q] = m * a[r][q];
                out[r][q + 3] = -m * a_c[r][q];
                out[r + 3][q] = m * c_a[r][q];
                out[r + 3][q + 3] = -quad[r][q];
            }
        }
        out
    }

    /// `M_b = [[m I, -m c~], [m c~, J_O]]` [kg, kg m, kg m^2].
    pub fn mass_matrix(&self) -> M6 {
        self.moment_of(&IDENTITY)
    }

    /// Coriolis matrix per unit spin rate, `int rho T_p^T (2 n~) T_p dV` (skew).
    pub fn coriolis_per_omega(&self, axis: [f64; 3]) -> M6 {
        let n = cross_matrix(axis);
        self.moment_of(&n.map(|row| row.map(|v| 2.0 * v)))
    }

    /// Spin softening per `Omega^2`, `-int rho T_p^T (I - n n^T) T_p dV`.
    pub fn softening_per_omega2(&self, axis: [f64; 3]) -> M6 {
        self.moment_of(&perpendicular_projector(axis))
            .map(|row| row.map(|v| -v))
    }

    /// Centrifugal rotational stiffening per `Omega^2` on the rotation block (theory.md
    /// section 5): `int rho [(p . R_perp) I - (p R_perp^T + R_perp p^T) / 2] dV`, with
    /// `R = (0, tip_radius, 0) + p` the body point's position from the spin axis.
    pub fn rotational_stiffening_per_omega2(&self, axis: [f64; 3], tip_radius_m: f64) -> M6 {
        let p = perpendicular_projector(axis);
        let (m, c) = (self.mass_kg, self.centre_m);
        let s = self.second_moment();
        let r0 = [0.0, tip_radius_m, 0.0];
        let p_r0 = apply(&p, r0);
        // int rho p R_perp^T = m c (P r0)^T + S P  (P symmetric).
        let sp = mul(&s, &p);
        let mut x = [[0.0; 3]; 3];
        for i in 0..3 {
            for j in 0..3 {
                x[i][j] = m * c[i] * p_r0[j] + sp[i][j];
            }
        }
        let trace: f64 = (0..3).map(|i| x[i][i]).sum();
        let mut out = [[0.0; 6]; 6];
        for i in 0..3 {
            for j in 0..3 {
                let diag = if i == j { trace } else { 0.0 };
                out[i + 3][j + 3] = diag - 0.5 * (x[i][j] + x[j][i]);
            }
        }
        out
    }

    /// The body's centrifugal load per `Omega^2` on the master DOFs,
    /// `int rho T_p^T (I - n n^T) R dV` [N, N m per (rad/s)^2].
    pub fn centrifugal_load_per_omega2(&self, axis: [f64; 3], tip_radius_m: f64) -> [f64; 6] {
        let p = perpendicular_projector(axis);
        let (m, c) = (self.mass_kg, self.centre_m);
        let s = self.second_moment();
        let r_c = [c[0], tip_radius_m + c[1], c[2]];
        let force = apply(&p, r_c).map(|v| m * v);
        // int p x P (r0 + p) = m c x P r0 + sum_ij S_ij e_i x P e_j.
        let p_r0 = apply(&p, [0.0, tip_radius_m, 0.0]);
        let mut moment = cross(c, p_r0).map(|v| m * v);
        for i in 0..3 {
            for j in 0..3 {
                let t = cross(unit(i), apply(&p, unit(j)));
                for k in 0..3 {
                    moment[k] += s[i][j] * t[k];
                }
            }
        }
        [
            force[0], force[1], force[2], moment[0], moment[1], moment[2],
        ]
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

pub const IDENTITY: M3 = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

/// `I - n n^T` of a unit axis.
pub fn perpendicular_projector(n: [f64; 3]) -> M3 {
    let mut p = IDENTITY;
    for i in 0..3 {
        for j in 0..3 {
            p[i][j] -= n[i] * n[j];
        }
    }
    p
}

/// `a~`, the matrix of `b -> a x b`.
pub fn cross_matrix(a: [f64; 3]) -> M3 {
    [[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]]
}

fn inertia_of(s: &M3) -> M3 {
    let trace = s[0][0] + s[1][1] + s[2][2];
    let mut j = [[0.0; 3]; 3];
    for r in 0..3 {
        for q in 0..3 {
            j[r][q] = if r == q { trace } else { 0.0 } - s[r][q];
        }
    }
    j
}

fn unit(i: usize) -> [f64; 3] {
    let mut e = [0.0; 3];
    e[i] = 1.0;
    e
}

fn mul(a: &M3, b: &M3) -> M3 {
    let mut c = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            c[i][j] = (0..3).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    c
}

fn apply(a: &M3, v: [f64; 3]) -> [f64; 3] {
    [0, 1, 2].map(|i| (0..3).map(|k| a[i][k] * v[k]).sum())
}

/// `a x b`.
pub fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    const X: [f64; 3] = [1.0, 0.0, 0.0];

    fn point_mass(m: f64, d: f64) -> TipBody {
        TipBody {
            mass_kg: m,
            centre_m: [0.0, d, 0.0],
            second_moment_about_centre: [[0.0; 3]; 3],
        }
    }

    /// Net rotational stiffness (geometric minus softening) on the rotation DOF `k`.
    fn net_rotation(body: &TipBody, tip_radius: f64, k: usize) -> f64 {
        body.rotational_stiffening_per_omega2(X, tip_radius)[3 + k][3 + k]
            + body.softening_per_omega2(X)[3 + k][3 + k]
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
            assert_eq!(mb[i][i], m);
        }
        let d = ly / 2.0;
        // Rotational inertia about the tip centroid: about x, (l_y^2 + l_z^2)/12 m + m d^2.
        let jx = m * (ly * ly + lz * lz) / 12.0 + m * d * d;
        let jy = m * (lx * lx + lz * lz) / 12.0;
        let jz = m * (lx * lx + ly * ly) / 12.0 + m * d * d;
        assert!((mb[3][3] - jx).abs() < 1e-15);
        assert!((mb[4][4] - jy).abs() < 1e-15);
        assert!((mb[5][5] - jz).abs() < 1e-15);
        // Translation-rotation coupling: a rotation v_x moves the centre by v x c = (0, 0, d v_x).
        assert!((mb[2][3] - m * d).abs() < 1e-15);
        assert!((mb[0][5] + m * d).abs() < 1e-15);
        for i in 0..6 {
            for j in 0..6 {
                assert!((mb[i][j] - mb[j][i]).abs() < 1e-15);
            }
        }
    }

    #[test]
    fn cuboid_torsional_centrifugal_stiffness_is_m_h2_minus_w2_over_12() {
        // Rotation about the boom axis y: Omega^2 m (h_F^2 - w_F^2) / 12 (theory.md section 5).
        let (m, ly, w, h) = (1.5, 0.02, 0.06, 0.01);
        let body = TipBody::cuboid(m, [ly, w, h], [0.0; 3]);
        let net = net_rotation(&body, 2.0, 1);
        let expected = m * (h * h - w * w) / 12.0;
        assert!((net - expected).abs() < 1e-15, "{net} vs {expected}");
    }

    #[test]
    fn coriolis_is_skew_and_softening_symmetric() {
        let body = TipBody::cuboid(1.0, [0.1, 0.2, 0.3], [0.01, 0.02, -0.03]);
        let axis = [0.6, 0.0, 0.8];
        let g = body.coriolis_per_omega(axis);
        let k = body.softening_per_omega2(axis);
        let geo = body.rotational_stiffening_per_omega2(axis, 1.0);
        for i in 0..6 {
            for j in 0..6 {
                assert!((g[i][j] + g[j][i]).abs() < 1e-14);
                assert!((k[i][j] - k[j][i]).abs() < 1e-14);
                assert!((geo[i][j] - geo[j][i]).abs() < 1e-14);
            }
        }
    }

    #[test]
    fn centrifugal_load_is_the_mass_times_the_centre_distance() {
        let body = TipBody::cuboid(0.5, [0.04, 0.02, 0.02], [0.0; 3]);
        let f = body.centrifugal_load_per_omega2(X, 1.2);
        assert!((f[1] - 0.5 * (1.2 + 0.02)).abs() < 1e-15);
        assert!(f[0].abs() < 1e-15 && f[2].abs() < 1e-15);
        // The centre lies on the radial line: no moment.
        assert!(f[3..].iter().all(|v| v.abs() < 1e-15));
    }
}
