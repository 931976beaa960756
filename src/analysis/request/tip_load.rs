//! The request's rigid tip body (`tip_load`): its mass and the cuboid's edges.

use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

/// The rigid tip body: a homogeneous cuboid on a rigid end section (docs/theory.md section 5).
/// Give the mass either in kg or as a ratio of the boom mass, not both.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct TipLoadInput {
    /// Mass of the body [kg].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mass_kg: Option<f64>,
    /// Mass as a ratio of the boom mass, `omega = m_t / m_B` (the paper's 0, 1, 5).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mass_ratio: Option<f64>,
    /// Edge lengths of the cuboid [m]. Default: a 20 mm cube (the paper gives no size; a cube
    /// has no centrifugal torsional stiffness of its own, see docs/paper-reproduction.md).
    #[serde(default)]
    pub size: TipSizeInput,
    /// Shift of the body's centre from its default place (centred on the boom axis, flush
    /// against the tip section, i.e. at `(0, l_F / 2, 0)` beyond the tip) [m], `[x, y, z]`.
    #[serde(default)]
    pub offset_m: [f64; 3],
}

impl Default for TipLoadInput {
    /// A 20 mm cube of the boom's mass (`omega = 1`).
    fn default() -> Self {
        TipLoadInput {
            mass_kg: None,
            mass_ratio: Some(1.0),
            size: TipSizeInput::default(),
            offset_m: [0.0; 3],
        }
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct TipSizeInput {
    /// `l_F`, along the boom axis y [m].
    #[serde(default = "default_tip_edge")]
    pub along_y_m: f64,
    /// `w_F`, along x (out of the rotation plane, the default spin axis) [m].
    #[serde(default = "default_tip_edge")]
    pub along_x_m: f64,
    /// `h_F`, along z (in the rotation plane) [m].
    #[serde(default = "default_tip_edge")]
    pub along_z_m: f64,
}

fn default_tip_edge() -> f64 {
    0.02
}

impl Default for TipSizeInput {
    fn default() -> Self {
        TipSizeInput {
            along_y_m: default_tip_edge(),
            along_x_m: default_tip_edge(),
            along_z_m: default_tip_edge(),
        }
    }
}
