//! The undeformed satellite's layout: its centre of mass, principal axes and inertias, and
//! each boom's base radius and spin axis in its own frame, with the checks that a steady
//! spin is an equilibrium (a principal spin axis, radial booms).

use super::{BoomMount, SatelliteError, PRINCIPAL_AXIS_TOLERANCE, RADIAL_TOLERANCE};
use crate::solver::satellite::hub::MassProperties;
use nalgebra::{Matrix3, SymmetricEigen, Vector3};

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
