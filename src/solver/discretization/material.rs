//! Constitutive law: a general 6x6 stiffness in Voigt order `xx, yy, zz, xy, xz, yz`
//! (engineering shear strains), so orthotropic or laminated tapes only change this matrix.

/// Voigt indices.
pub const XX: usize = 0;
pub const YY: usize = 1;
pub const ZZ: usize = 2;

/// Isotropic linear-elastic material, SI units.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Isotropic {
    /// Young's modulus E [Pa].
    pub youngs_modulus_pa: f64,
    /// Poisson's ratio nu.
    pub poisson_ratio: f64,
    /// Density rho [kg/m^3].
    pub density_kg_m3: f64,
}

/// 6x6 stiffness matrix [Pa].
pub type Stiffness = [[f64; 6]; 6];

impl Isotropic {
    /// `G = E / (2 (1 + nu))` [Pa].
    pub fn shear_modulus_pa(&self) -> f64 {
        self.youngs_modulus_pa / (2.0 * (1.0 + self.poisson_ratio))
    }

    /// Full 3-D Hooke's law.
    pub fn stiffness(&self) -> Stiffness {
        let (e, nu) = (self.youngs_modulus_pa, self.poisson_ratio);
        let lambda = e * nu / ((1.0 + nu) * (1.0 - 2.0 * nu));
        let mu = self.shear_modulus_pa();
        let mut c = [[0.0; 6]; 6];
        for i in 0..3 {
            for j in 0..3 {
                c[i][j] = lambda;
            }
            c[i][i] = lambda + 2.0 * mu;
            c[i + 3][i + 3] = mu;
        }
        c
    }
}

/// The Poisson-locking correction for Taylor orders `N <= 1` (docs/theory.md section 2): a linear
/// section field cannot contract with the bending strain, so the full 3-D law makes bending
/// too stiff by `(1 - nu) / ((1 + nu)(1 - 2 nu))`. We keep the law for the section strains
/// but set `sigma_yy = E eps_yy` and drop its coupling to `eps_xx`, `eps_zz`.
pub fn without_poisson_locking(mut c: Stiffness, youngs_modulus_pa: f64) -> Stiffness {
    c[YY][YY] = youngs_modulus_pa;
    for k in [XX, ZZ] {
        c[YY][k] = 0.0;
        c[k][YY] = 0.0;
    }
    c
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn isotropic_law_gives_uniaxial_modulus_under_free_contraction() {
        let m = Isotropic {
            youngs_modulus_pa: 70e9,
            poisson_ratio: 0.3,
            density_kg_m3: 2700.0,
        };
        let c = m.stiffness();
        // Uniaxial stress along y: eps = (-nu, 1, -nu) sigma/E gives sigma_yy = E.
        let eps = [-0.3, 1.0, -0.3];
        let s: Vec<f64> = (0..3)
            .map(|i| (0..3).map(|j| c[i][j] * eps[j]).sum())
            .collect();
        assert!((s[1] / 70e9 - 1.0).abs() < 1e-12);
        assert!(s[0].abs() < 1e-3 && s[2].abs() < 1e-3);
        let fixed = without_poisson_locking(c, 70e9);
        assert_eq!(fixed[YY][YY], 70e9);
        assert_eq!(fixed[XX][YY], 0.0);
        assert_eq!(fixed[XX][XX], c[XX][XX]);
    }
}
