//! Cross-sections as data: a shape, its placement, and the quadrature every section integral
//! of the solver uses (docs/theory.md sections 1 and 3).
//!
//! Nothing downstream knows a section's shape: the expansion and the nuclei see only the
//! quadrature points `(x, z)` and weights `dA`, already centred on the area centroid and
//! rotated by the user's angle.

use super::quadrature::gauss_legendre_on;
use nalgebra::{Rotation2, Vector2};
use std::f64::consts::PI;

/// Shape of the cross-section, SI units.
#[derive(Clone, Debug, PartialEq)]
pub enum SectionShape {
    /// Thin circular arc (the tape spring): mid-surface radius, subtended angle, wall
    /// thickness. Symmetric about the z axis before rotation; the open side faces -z.
    OpenArc {
        /// Mid-surface radius [m].
        radius_m: f64,
        /// Subtended angle [rad].
        angle_rad: f64,
        /// Wall thickness [m].
        thickness_m: f64,
    },
    /// Closed thin-walled circular tube of mid-surface radius and wall thickness.
    ClosedTube {
        /// Mid-surface radius [m].
        radius_m: f64,
        /// Wall thickness [m].
        thickness_m: f64,
    },
    /// Solid rectangle, `width_m` along x and `height_m` along z.
    Rectangle {
        /// Side along x [m].
        width_m: f64,
        /// Side along z [m].
        height_m: f64,
    },
}

/// A shape placed in the beam's section plane: rotated about the beam axis `y` by
/// `rotation_rad` (positive from z towards x), after centring on the area centroid.
#[derive(Clone, Debug, PartialEq)]
pub struct Section {
    /// The shape in its own coordinates.
    pub shape: SectionShape,
    /// Turn about the beam axis `y`, positive from z towards x [rad].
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
    /// From the shape's own coordinates to the section plane.
    pub placement: Placement,
}

/// The map from a shape's own coordinates `(x, z)` to the section plane: centred on the area
/// centroid, then turned about the beam axis `y` by the section's `rotation_rad` (positive
/// from z towards x, i.e. a rotation by `-rotation_rad` in the (x, z) plane).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Placement {
    /// The area centroid in the shape's own coordinates `(x, z)` [m].
    pub centroid_m: Vector2<f64>,
    /// The in-plane rotation applied after centring.
    pub rotation: Rotation2<f64>,
}

impl Placement {
    /// `(x, z)` of a point given in the shape's own coordinates [m].
    pub fn place(&self, x_m: f64, z_m: f64) -> (f64, f64) {
        let p = self.rotation * (Vector2::new(x_m, z_m) - self.centroid_m);
        (p.x, p.y)
    }
}

/// Geometric properties computed from the solver's own quadrature.
#[derive(Clone, Debug, PartialEq)]
pub struct SectionProperties {
    /// Area [m^2].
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
/// exact; fewer make the section matrices rank-deficient (docs/theory.md section 3). One more
/// than that is used. Along the wall the integrands are trigonometric polynomials of degree
/// about `2N` in the arc angle: `2N + 8` Gauss points leave a margin; the test
/// `more_section_quadrature_points_change_nothing` (tests/validation_tape.rs) checks that refining them
/// changes no frequency.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct QuadratureDensity {
    /// Points along the wall (arc angle), or per side of a rectangle.
    pub along_wall: usize,
    /// Points through the wall thickness.
    pub through_wall: usize,
}

impl QuadratureDensity {
    /// The default density for Taylor order `order`.
    pub fn for_order(order: usize) -> Self {
        QuadratureDensity {
            along_wall: 2 * order + 8,
            through_wall: order + 2,
        }
    }

    /// `extra` more points through the wall and `2 extra` more along it.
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

    /// The section's quadrature points, centred on the area centroid and rotated.
    pub(crate) fn quadrature(&self, density: QuadratureDensity) -> SectionQuadrature {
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
        let placement = Placement {
            centroid_m: Vector2::new(dot3(&w, &x, None) / area, dot3(&w, &z, None) / area),
            rotation: Rotation2::new(-self.rotation_rad),
        };
        let (xr, zr) = x
            .iter()
            .zip(&z)
            .map(|(xi, zi)| placement.place(*xi, *zi))
            .unzip();
        SectionQuadrature {
            x: xr,
            z: zr,
            w,
            centroid_in_shape_m: [placement.centroid_m.x, placement.centroid_m.y],
            placement,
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
