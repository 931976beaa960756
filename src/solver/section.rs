//! Cross-sections as data: a shape, its placement, and the quadrature every section integral
//! of the solver uses (docs/theory.md sections 1 and 3).
//!
//! Nothing downstream knows a section's shape: the expansion and the nuclei see only the
//! quadrature points `(x, z)` and weights `dA`, already centred on the area centroid and
//! rotated by the user's angle.

use super::quadrature::gauss_legendre_on;
use std::f64::consts::PI;

/// Shape of the cross-section, SI units.
#[derive(Clone, Debug, PartialEq)]
pub enum SectionShape {
    /// Thin circular arc (the tape spring): mid-surface radius, subtended angle, wall
    /// thickness. Symmetric about the z axis before rotation; the open side faces -z.
    OpenArc {
        radius_m: f64,
        angle_rad: f64,
        thickness_m: f64,
    },
    /// Closed thin-walled circular tube of mid-surface radius and wall thickness.
    ClosedTube { radius_m: f64, thickness_m: f64 },
    /// Solid rectangle, `width_m` along x and `height_m` along z.
    Rectangle { width_m: f64, height_m: f64 },
}

/// A shape placed in the beam's section plane: rotated about the beam axis `y` by
/// `rotation_rad` (positive from z towards x), after centring on the area centroid.
#[derive(Clone, Debug, PartialEq)]
pub struct Section {
    pub shape: SectionShape,
    pub rotation_rad: f64,
}

/// Quadrature points of the section in centroidal coordinates `(x, z)` [m] with area
/// weights `w` [m^2].
#[derive(Clone, Debug)]
pub struct SectionQuadrature {
    pub x: Vec<f64>,
    pub z: Vec<f64>,
    pub w: Vec<f64>,
    /// Where the centroid was in the shape's own coordinates (before centring) [m].
    pub centroid_in_shape_m: [f64; 2],
}

/// Geometric properties computed from the solver's own quadrature.
#[derive(Clone, Debug, PartialEq)]
pub struct SectionProperties {
    pub area_m2: f64,
    /// Centroid in centroidal coordinates (zero up to round-off; kept as a check) [m].
    pub centroid_m: [f64; 2],
    /// `int z^2 dA`: second moment about the x axis (bending in the y-z plane) [m^4].
    pub second_moment_x_m4: f64,
    /// `int x^2 dA`: second moment about the z axis (bending in the x-y plane) [m^4].
    pub second_moment_z_m4: f64,
    /// `int x z dA` [m^4].
    pub product_moment_xz_m4: f64,
    /// Largest distance of a quadrature point from the centroid [m]; the expansion's `l_ref`.
    pub max_distance_m: f64,
}

/// How many quadrature points to use for a given expansion order.
///
/// The integrands are polynomials of degree up to `2N` in (x, z). Through a thin wall that is
/// degree `2N + 1` in `t` (the `dA = (r + t) dphi dt` factor), so `N + 1` Gauss points are
/// exact; fewer make the section matrices rank-deficient (theory.md section 3).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct QuadratureDensity {
    pub along_wall: usize,
    pub through_wall: usize,
}

impl QuadratureDensity {
    pub fn for_order(order: usize) -> Self {
        QuadratureDensity {
            along_wall: 2 * order + 8,
            through_wall: order + 2,
        }
    }

    pub fn refined(self, extra: usize) -> Self {
        QuadratureDensity {
            along_wall: self.along_wall + 2 * extra,
            through_wall: self.through_wall + extra,
        }
    }
}

impl Section {
    /// The seed paper's tape: r1 = 13.3 mm, theta = 1.85 rad, h = 0.1 mm, unrotated.
    pub fn paper_tape() -> Section {
        Section {
            shape: SectionShape::OpenArc {
                radius_m: 13.3e-3,
                angle_rad: 1.85,
                thickness_m: 0.1e-3,
            },
            rotation_rad: 0.0,
        }
    }

    pub fn quadrature(&self, density: QuadratureDensity) -> SectionQuadrature {
        let (x, z, w) = match self.shape {
            SectionShape::OpenArc {
                radius_m,
                angle_rad,
                thickness_m,
            } => annular_points(
                radius_m,
                thickness_m,
                AngularRule::Gauss {
                    half_angle: 0.5 * angle_rad,
                },
                density,
            ),
            SectionShape::ClosedTube {
                radius_m,
                thickness_m,
            } => annular_points(radius_m, thickness_m, AngularRule::Periodic, density),
            SectionShape::Rectangle { width_m, height_m } => {
                rectangle_points(width_m, height_m, density)
            }
        };
        let area: f64 = w.iter().sum();
        let cx = dot3(&w, &x, None) / area;
        let cz = dot3(&w, &z, None) / area;
        let (s, c) = self.rotation_rad.sin_cos();
        let mut xr = Vec::with_capacity(x.len());
        let mut zr = Vec::with_capacity(x.len());
        for (xi, zi) in x.iter().zip(&z) {
            let (dx, dz) = (xi - cx, zi - cz);
            xr.push(dx * c + dz * s);
            zr.push(-dx * s + dz * c);
        }
        SectionQuadrature {
            x: xr,
            z: zr,
            w,
            centroid_in_shape_m: [cx, cz],
        }
    }

    /// Smallest dimension of the shape (wall thickness or side), for sanity checks [m].
    pub fn thinnest_dimension_m(&self) -> f64 {
        match self.shape {
            SectionShape::OpenArc { thickness_m, .. }
            | SectionShape::ClosedTube { thickness_m, .. } => thickness_m,
            SectionShape::Rectangle { width_m, height_m } => width_m.min(height_m),
        }
    }
}

impl SectionQuadrature {
    pub fn len(&self) -> usize {
        self.w.len()
    }

    pub fn is_empty(&self) -> bool {
        self.w.is_empty()
    }

    pub fn properties(&self) -> SectionProperties {
        let area: f64 = self.w.iter().sum();
        let max_distance = self
            .x
            .iter()
            .zip(&self.z)
            .map(|(x, z)| x.hypot(*z))
            .fold(0.0, f64::max);
        SectionProperties {
            area_m2: area,
            centroid_m: [
                dot3(&self.w, &self.x, None) / area,
                dot3(&self.w, &self.z, None) / area,
            ],
            second_moment_x_m4: dot3(&self.w, &self.z, Some(&self.z)),
            second_moment_z_m4: dot3(&self.w, &self.x, Some(&self.x)),
            product_moment_xz_m4: dot3(&self.w, &self.x, Some(&self.z)),
            max_distance_m: max_distance,
        }
    }
}

fn dot3(w: &[f64], a: &[f64], b: Option<&[f64]>) -> f64 {
    match b {
        Some(b) => w.iter().zip(a).zip(b).map(|((w, a), b)| w * a * b).sum(),
        None => w.iter().zip(a).map(|(w, a)| w * a).sum(),
    }
}

enum AngularRule {
    /// Gauss-Legendre over `[-half_angle, half_angle]`.
    Gauss { half_angle: f64 },
    /// Trapezoidal rule over the full circle: exact for trigonometric polynomials of degree
    /// below the number of points, which is what polynomials in (x, z) become on a circle.
    Periodic,
}

/// Annular sector `(x, z) = ((r + t) sin(phi), (r + t) cos(phi))`, `dA = (r + t) dphi dt`.
fn annular_points(
    radius: f64,
    thickness: f64,
    rule: AngularRule,
    density: QuadratureDensity,
) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let (phis, wphis) = match rule {
        AngularRule::Gauss { half_angle } => {
            gauss_legendre_on(density.along_wall, -half_angle, half_angle)
        }
        AngularRule::Periodic => {
            let n = density.along_wall;
            let h = 2.0 * PI / n as f64;
            ((0..n).map(|i| (i as f64 + 0.5) * h).collect(), vec![h; n])
        }
    };
    let (ts, wts) = gauss_legendre_on(density.through_wall, -0.5 * thickness, 0.5 * thickness);
    let mut x = Vec::new();
    let mut z = Vec::new();
    let mut w = Vec::new();
    for (phi, wphi) in phis.iter().zip(&wphis) {
        let (s, c) = phi.sin_cos();
        for (t, wt) in ts.iter().zip(&wts) {
            let r = radius + t;
            x.push(r * s);
            z.push(r * c);
            w.push(wphi * wt * r);
        }
    }
    (x, z, w)
}

fn rectangle_points(
    width: f64,
    height: f64,
    density: QuadratureDensity,
) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let n = density.through_wall.max(2);
    let (xs, wxs) = gauss_legendre_on(n, -0.5 * width, 0.5 * width);
    let (zs, wzs) = gauss_legendre_on(n, -0.5 * height, 0.5 * height);
    let mut x = Vec::new();
    let mut z = Vec::new();
    let mut w = Vec::new();
    for (xi, wx) in xs.iter().zip(&wxs) {
        for (zi, wz) in zs.iter().zip(&wzs) {
            x.push(*xi);
            z.push(*zi);
            w.push(wx * wz);
        }
    }
    (x, z, w)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rel(a: f64, b: f64) -> f64 {
        ((a - b) / b).abs()
    }

    fn paper_arc(rotation_rad: f64) -> Section {
        Section {
            shape: SectionShape::OpenArc {
                radius_m: 13.3e-3,
                angle_rad: 1.85,
                thickness_m: 0.1e-3,
            },
            rotation_rad,
        }
    }

    #[test]
    fn annular_sector_matches_closed_forms() {
        let (r, th, h) = (13.3e-3, 1.85, 0.1e-3);
        let q = paper_arc(0.0).quadrature(QuadratureDensity::for_order(6));
        let p = q.properties();
        let (ri, ro) = (r - h / 2.0, r + h / 2.0);
        let area = 0.5 * th * (ro * ro - ri * ri);
        assert!(rel(p.area_m2, area) < 1e-13);
        // Centroid of an annular sector: (2/3) (ro^3 - ri^3)/(ro^2 - ri^2) sin(a)/a, a = th/2.
        let a = th / 2.0;
        let zc = 2.0 / 3.0 * (ro.powi(3) - ri.powi(3)) / (ro * ro - ri * ri) * a.sin() / a;
        assert!(rel(q.centroid_in_shape_m[1], zc) < 1e-12);
        assert!(p.centroid_m[0].abs() < 1e-15 && p.centroid_m[1].abs() < 1e-15);
        // int x^2 dA = (ro^4 - ri^4)/8 (th - sin th); int z^2 about origin (th + sin th), minus A zc^2.
        let r4 = (ro.powi(4) - ri.powi(4)) / 8.0;
        assert!(rel(p.second_moment_z_m4, r4 * (th - th.sin())) < 1e-11);
        let iz0 = r4 * (th + th.sin());
        assert!(rel(p.second_moment_x_m4, iz0 - area * zc * zc) < 1e-9);
        assert!(p.product_moment_xz_m4.abs() < 1e-25);
    }

    #[test]
    fn rotating_the_section_rotates_its_inertia() {
        let beta = 0.3;
        let p0 = paper_arc(0.0)
            .quadrature(QuadratureDensity::for_order(4))
            .properties();
        let p1 = paper_arc(beta)
            .quadrature(QuadratureDensity::for_order(4))
            .properties();
        let (s, c) = beta.sin_cos();
        // x' = x c + z s, z' = -x s + z c.
        let izz = p0.second_moment_z_m4 * c * c + p0.second_moment_x_m4 * s * s;
        let ixx = p0.second_moment_z_m4 * s * s + p0.second_moment_x_m4 * c * c;
        assert!(rel(p1.second_moment_z_m4, izz) < 1e-12);
        assert!(rel(p1.second_moment_x_m4, ixx) < 1e-12);
        assert!(rel(p1.area_m2, p0.area_m2) < 1e-14);
    }

    #[test]
    fn closed_tube_and_rectangle_match_closed_forms() {
        let (r, h) = (0.05, 2e-3);
        let tube = Section {
            shape: SectionShape::ClosedTube {
                radius_m: r,
                thickness_m: h,
            },
            rotation_rad: 0.0,
        };
        let p = tube
            .quadrature(QuadratureDensity::for_order(3))
            .properties();
        let (ri, ro) = (r - h / 2.0, r + h / 2.0);
        assert!(rel(p.area_m2, PI * (ro * ro - ri * ri)) < 1e-13);
        let i = PI / 4.0 * (ro.powi(4) - ri.powi(4));
        assert!(rel(p.second_moment_x_m4, i) < 1e-12);
        assert!(rel(p.second_moment_z_m4, i) < 1e-12);

        let rect = Section {
            shape: SectionShape::Rectangle {
                width_m: 0.1,
                height_m: 0.04,
            },
            rotation_rad: 0.0,
        };
        let p = rect
            .quadrature(QuadratureDensity::for_order(2))
            .properties();
        assert!(rel(p.area_m2, 0.004) < 1e-14);
        assert!(rel(p.second_moment_x_m4, 0.1 * 0.04f64.powi(3) / 12.0) < 1e-13);
        assert!(rel(p.second_moment_z_m4, 0.04 * 0.1f64.powi(3) / 12.0) < 1e-13);
    }
}
