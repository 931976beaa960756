//! The boom's cross-section in the deck's frame: centred on its area centroid, turned by
//! `rotation_rad`, sampled by fractions across and through the wall.

use crate::analysis::request::SectionInput;
use std::f64::consts::PI;

/// Geometry of the section, centred on its area centroid and rotated.
#[derive(Clone, Copy, Debug)]
enum Shape {
    Arc { r: f64, theta: f64, h: f64 },
    Tube { r: f64, h: f64 },
    Rect { w: f64, hz: f64 },
}

/// A section input as the mesh needs it.
#[derive(Clone, Copy, Debug)]
pub(super) struct Section {
    shape: Shape,
    rotation_rad: f64,
    /// Arc: distance of the area centroid from the arc centre [m].
    centroid_m: f64,
}

impl Section {
    pub(super) fn new(input: &SectionInput) -> Section {
        match *input {
            SectionInput::OpenArc {
                radius_m,
                angle_rad,
                thickness_m,
                rotation_rad,
            } => Section {
                shape: Shape::Arc {
                    r: radius_m,
                    theta: angle_rad,
                    h: thickness_m,
                },
                rotation_rad,
                centroid_m: arc_centroid_m(radius_m, angle_rad, thickness_m),
            },
            SectionInput::ClosedTube {
                radius_m,
                thickness_m,
                rotation_rad,
            } => Section {
                shape: Shape::Tube {
                    r: radius_m,
                    h: thickness_m,
                },
                rotation_rad,
                centroid_m: 0.0,
            },
            SectionInput::Rectangle {
                width_m,
                height_m,
                rotation_rad,
            } => Section {
                shape: Shape::Rect {
                    w: width_m,
                    hz: height_m,
                },
                rotation_rad,
                centroid_m: 0.0,
            },
        }
    }

    pub(super) fn area_m2(&self) -> f64 {
        match self.shape {
            Shape::Arc { r, theta, h } => theta * r * h,
            Shape::Tube { r, h } => 2.0 * PI * r * h,
            Shape::Rect { w, hz } => w * hz,
        }
    }

    /// Closed around (a tube): the last node across is the first.
    pub(super) fn periodic(&self) -> bool {
        matches!(self.shape, Shape::Tube { .. })
    }

    /// `(x, z)` of the point at fraction `u` across (arc angle, tube angle, width) and `t`
    /// through (wall thickness, height; 0.5 is the mid-surface).
    pub(super) fn point(&self, u: f64, t: f64) -> (f64, f64) {
        let (x, z) = match self.shape {
            Shape::Arc { r, theta, h } => {
                let phi = theta * (u - 0.5);
                let rho = r + h * (t - 0.5);
                (rho * phi.sin(), rho * phi.cos() - self.centroid_m)
            }
            Shape::Tube { r, h } => {
                let phi = 2.0 * PI * u;
                let rho = r + h * (t - 0.5);
                (rho * phi.sin(), rho * phi.cos())
            }
            Shape::Rect { w, hz } => (w * (u - 0.5), hz * (t - 0.5)),
        };
        let (s, c) = self.rotation_rad.sin_cos();
        (x * c + z * s, -x * s + z * c)
    }

    /// Wall thickness of a thin-walled section (none for the rectangle) [m].
    pub(super) fn thickness_m(&self) -> Option<f64> {
        match self.shape {
            Shape::Arc { h, .. } | Shape::Tube { h, .. } => Some(h),
            Shape::Rect { .. } => None,
        }
    }
}

/// Distance of the centroid of a thin annular sector (mid radius `r`, angle `theta`,
/// thickness `h`) from its centre: `(2/3) (ro^3 - ri^3) / (ro^2 - ri^2) sin(a) / a`, `a = theta/2`.
fn arc_centroid_m(r: f64, theta: f64, h: f64) -> f64 {
    let (ro, ri) = (r + 0.5 * h, r - 0.5 * h);
    let a = 0.5 * theta;
    (2.0 / 3.0) * (ro.powi(3) - ri.powi(3)) / (ro * ro - ri * ri) * a.sin() / a
}
