//! Rigid bodies of the satellite: mass properties about a point, their frame changes, and the
//! rigid satellite's 6x6 matrices about its centre of mass in the spinning frame
//! (docs/satellite.md section 2).
//!
//! A rigid part is described by its mass `m`, first moment `f = int rho p dV` and second
//! moment `S = int rho p p^T dV` about a chosen origin: every rigid-body matrix of
//! `src/solver/spinning/rigid_body.rs` is an integral of `T_p^T A T_p` and needs only these
//! (the tip body's machinery is reused through [`MassProperties::body`]).

use crate::solver::spinning::rigid_body::TipBody;
use nalgebra::{Matrix3, Matrix6, Vector3};

/// Mass, first and second moments of a rigid part about an origin, in one frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MassProperties {
    /// Mass [kg].
    pub mass_kg: f64,
    /// First moment `int rho p dV` [kg m].
    pub first_moment_kg_m: Vector3<f64>,
    /// Second moment `int rho p p^T dV` [kg m^2].
    pub second_moment_kg_m2: Matrix3<f64>,
}

impl MassProperties {
    /// Nothing (the neutral element of [`MassProperties::plus`]).
    pub fn zero() -> MassProperties {
        MassProperties {
            mass_kg: 0.0,
            first_moment_kg_m: Vector3::zeros(),
            second_moment_kg_m2: Matrix3::zeros(),
        }
    }

    /// A rigid body given by its mass, centre `c` and inertia tensor `J_c` about the centre
    /// (the second moment about the centre is `S_c = tr(J_c)/2 I - J_c`).
    pub fn from_inertia(mass_kg: f64, centre_m: Vector3<f64>, inertia_kg_m2: Matrix3<f64>) -> Self {
        let s_c = Matrix3::identity() * (0.5 * inertia_kg_m2.trace()) - inertia_kg_m2;
        MassProperties {
            mass_kg,
            first_moment_kg_m: centre_m * mass_kg,
            second_moment_kg_m2: s_c + centre_m * centre_m.transpose() * mass_kg,
        }
    }

    /// A tip body (centre and second moment about the tip-section centroid) about a point from
    /// which the tip-section centroid lies at `tip_m`.
    pub fn of_tip(body: &TipBody, tip_m: Vector3<f64>) -> MassProperties {
        let c = tip_m + body.centre_m;
        MassProperties {
            mass_kg: body.mass_kg,
            first_moment_kg_m: c * body.mass_kg,
            second_moment_kg_m2: body.second_moment_about_centre + c * c.transpose() * body.mass_kg,
        }
    }

    /// The sum of two parts (about the same origin, in the same frame).
    pub fn plus(&self, other: &MassProperties) -> MassProperties {
        MassProperties {
            mass_kg: self.mass_kg + other.mass_kg,
            first_moment_kg_m: self.first_moment_kg_m + other.first_moment_kg_m,
            second_moment_kg_m2: self.second_moment_kg_m2 + other.second_moment_kg_m2,
        }
    }

    /// The same part seen in a frame whose axes are turned by `r` (`p -> r p`).
    pub fn rotated(&self, r: &Matrix3<f64>) -> MassProperties {
        MassProperties {
            mass_kg: self.mass_kg,
            first_moment_kg_m: r * self.first_moment_kg_m,
            second_moment_kg_m2: r * self.second_moment_kg_m2 * r.transpose(),
        }
    }

    /// The same part about an origin from which the old origin lies at `d` (`p -> p + d`).
    pub fn shifted(&self, d: &Vector3<f64>) -> MassProperties {
        let f = self.first_moment_kg_m;
        MassProperties {
            mass_kg: self.mass_kg,
            first_moment_kg_m: f + d * self.mass_kg,
            second_moment_kg_m2: self.second_moment_kg_m2
                + f * d.transpose()
                + d * f.transpose()
                + d * d.transpose() * self.mass_kg,
        }
    }

    /// Centre of mass [m] (the origin for a massless part).
    pub fn centre_m(&self) -> Vector3<f64> {
        if self.mass_kg > 0.0 {
            self.first_moment_kg_m / self.mass_kg
        } else {
            Vector3::zeros()
        }
    }

    /// Inertia tensor about the origin, `tr(S) I - S` [kg m^2].
    pub fn inertia_kg_m2(&self) -> Matrix3<f64> {
        Matrix3::identity() * self.second_moment_kg_m2.trace() - self.second_moment_kg_m2
    }

    /// Inertia tensor about the centre of mass [kg m^2].
    pub fn central_inertia_kg_m2(&self) -> Matrix3<f64> {
        self.shifted(&-self.centre_m()).inertia_kg_m2()
    }

    /// The part as a rigid body about the origin, for the tip body's matrices.
    pub fn body(&self) -> TipBody {
        let c = self.centre_m();
        TipBody {
            mass_kg: self.mass_kg,
            centre_m: c,
            second_moment_about_centre: self.second_moment_kg_m2 - c * c.transpose() * self.mass_kg,
        }
    }
}

/// The rigid satellite's matrices on its six master DOFs `[a; v]` (translation of, and small
/// rotation about, the centre of mass, which lies on the spin axis).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RigidMatrices {
    /// `M = [[m I, 0], [0, J]]` about the centre of mass [kg, kg m^2].
    pub mass: Matrix6<f64>,
    /// Coriolis per `Omega`, `int rho T_p^T 2 n~ T_p` (skew) [kg].
    pub g1: Matrix6<f64>,
    /// Softening plus centrifugal rotational stiffening per `Omega^2` [kg]:
    /// `-int rho T_p^T P T_p + (tr(X) I - (X + X^T)/2)` on the rotations, `X = S P`.
    pub k2: Matrix6<f64>,
}

impl RigidMatrices {
    /// The matrices of a rigid part whose properties are taken about the centre of mass of
    /// the whole satellite (on the spin axis `axis`, a unit vector).
    ///
    /// With the rigid-rotation block `k2` the linearized equations are Euler's about steady
    /// spin: for a principal axis `n = e_3`, `k2[v_1 v_1] = S_22 - S_33 = I_3 - I_2`
    /// (docs/satellite.md section 2).
    pub fn about_centre_of_mass(props: &MassProperties, axis: &Vector3<f64>) -> RigidMatrices {
        let body = props.body();
        RigidMatrices {
            mass: body.mass_matrix(),
            g1: body.coriolis_per_omega(axis),
            k2: body.softening_per_omega2(axis) + body.rotational_stiffening_per_omega2(axis, 0.0),
        }
    }
}

/// The 6x6 map from the satellite's masters `[a; v]` (at the centre of mass, satellite frame)
/// to a boom root's masters `[a'; v']` (at the root-section centroid, boom frame), for a root
/// at `root_m` from the centre of mass and boom axes `frame` (columns: the boom's x, y, z in
/// the satellite frame): `a' = F^T (a + v x r)`, `v' = F^T v`.
pub fn root_map(frame: &Matrix3<f64>, root_m: &Vector3<f64>) -> Matrix6<f64> {
    let ft = frame.transpose();
    let mut out = Matrix6::zeros();
    out.fixed_view_mut::<3, 3>(0, 0).copy_from(&ft);
    out.fixed_view_mut::<3, 3>(0, 3)
        .copy_from(&(-ft * root_m.cross_matrix()));
    out.fixed_view_mut::<3, 3>(3, 3).copy_from(&ft);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn box_props() -> MassProperties {
        MassProperties::from_inertia(
            4.0,
            Vector3::new(0.01, -0.02, 0.03),
            Matrix3::from_diagonal(&Vector3::new(0.04, 0.035, 0.0067)),
        )
    }

    #[test]
    fn inertia_round_trips_and_the_parallel_axis_theorem_holds() {
        let p = box_props();
        let j = p.central_inertia_kg_m2();
        let expected = Matrix3::from_diagonal(&Vector3::new(0.04, 0.035, 0.0067));
        assert!((j - expected).amax() < 1e-15, "{j}");
        // About the origin: J_O = J_c + m (|c|^2 I - c c^T).
        let c = p.centre_m();
        let jo = expected + (Matrix3::identity() * c.norm_squared() - c * c.transpose()) * 4.0;
        assert!((p.inertia_kg_m2() - jo).amax() < 1e-15);
    }

    #[test]
    fn rotation_and_shift_commute_with_the_inertia() {
        let p = box_props();
        let r = nalgebra::Rotation3::from_euler_angles(0.3, -0.7, 1.1).into_inner();
        let q = p.rotated(&r).shifted(&Vector3::new(0.5, 0.1, -0.2));
        let j = q.central_inertia_kg_m2();
        assert!((j - r * p.central_inertia_kg_m2() * r.transpose()).amax() < 1e-14);
    }

    #[test]
    fn rigid_rotation_stiffness_is_eulers() {
        // Principal inertias about the centre of mass, spin about e_3.
        let (i1, i2, i3) = (0.04, 0.035, 0.07);
        let p = MassProperties::from_inertia(
            3.0,
            Vector3::zeros(),
            Matrix3::from_diagonal(&Vector3::new(i1, i2, i3)),
        );
        let rm = RigidMatrices::about_centre_of_mass(&p, &Vector3::z());
        assert!((rm.k2[(3, 3)] - (i3 - i2)).abs() < 1e-15, "{}", rm.k2);
        assert!((rm.k2[(4, 4)] - (i3 - i1)).abs() < 1e-15);
        assert!(rm.k2[(5, 5)].abs() < 1e-15, "spin angle has no stiffness");
        // Gyroscopic coupling of the two tilts: (I3 - I1 - I2) per unit Omega.
        assert!((rm.g1[(3, 4)] - (i3 - i1 - i2)).abs() < 1e-15, "{}", rm.g1);
        assert!((rm.g1 + rm.g1.transpose()).amax() < 1e-15);
    }
}
