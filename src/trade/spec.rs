//! The study request: what varies (named JSON pointers into the analysis request), over which
//! values (a cartesian grid or explicit points), and which outputs go into the table.

use serde::{Deserialize, Serialize};
use serde_json::Value;
use utoipa::ToSchema;

/// A trade study: the `base` analysis request with, at each point, the `parameters` set to
/// that point's values. Exactly one of `grid` (the cartesian product of one value list per
/// parameter, the last parameter varying fastest) and `points` (one value per parameter per
/// point) is given.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({
    "base": {"spin": {"from_rad_s": 0.0, "to_rad_s": 10.0, "steps": 5}, "output": {"modes": 3}},
    "parameters": [{"name": "length_m", "pointer": "/boom/length_m"},
                   {"name": "tip_mass_kg", "pointer": "/tip_load/mass_kg"}],
    "grid": [[0.5, 1.0], [0.05, 0.1, 0.2]],
    "outputs": {"frequencies_at_spin_rad_s": [0.0, 10.0], "modes": 2}
}))]
pub struct StudyRequest {
    /// The analysis request every point starts from (the schema of `POST /v1/analyses`;
    /// omitted fields take their defaults). Default: `{}`, the paper's analysis.
    #[serde(default = "empty_object")]
    #[schema(value_type = Object)]
    pub base: Value,
    /// What varies: 1 to 8 named JSON pointers (RFC 6901) into the analysis request. Missing
    /// objects on the way are created (e.g. `/tip_load/mass_kg` on a base without a tip).
    pub parameters: Vec<StudyParameter>,
    /// One list of values per parameter: the points are their cartesian product.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(value_type = Option<Vec<Vec<Object>>>)]
    pub grid: Option<Vec<Vec<Value>>>,
    /// One value per parameter for each point.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(value_type = Option<Vec<Vec<Object>>>)]
    pub points: Option<Vec<Vec<Value>>>,
    /// The columns of the table besides the parameters.
    #[serde(default)]
    pub outputs: StudyOutputs,
}

fn empty_object() -> Value {
    Value::Object(serde_json::Map::new())
}

/// One varied input: its column name in the table and where it goes in the request.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct StudyParameter {
    /// Column name: 1 to 64 of `A-Z a-z 0-9 _ . -`, unique in the study.
    #[schema(example = "tip_mass_kg")]
    pub name: String,
    /// JSON pointer (RFC 6901) into the analysis request, e.g. `/tip_load/mass_kg`.
    #[schema(example = "/tip_load/mass_kg")]
    pub pointer: String,
}

/// What each row of the table reports.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct StudyOutputs {
    /// Spin rates [rad/s] at which the lowest `modes` frequencies are reported; each must be
    /// a rate of every point's sweep (no interpolation).
    #[serde(default)]
    pub frequencies_at_spin_rad_s: Vec<f64>,
    /// How many of the lowest frequencies per spin rate (1 to the analysis' `output.modes`).
    #[serde(
        default = "default_modes",
        deserialize_with = "crate::analysis::request::whole::number"
    )]
    pub modes: usize,
    /// Report the divergence speeds (`critical_speeds.divergence`).
    #[serde(default = "yes")]
    pub divergence: bool,
    /// Report the first crossing (lowest spin rate) of each engine order.
    #[serde(default = "yes")]
    pub crossings: bool,
}

fn default_modes() -> usize {
    1
}

fn yes() -> bool {
    true
}

impl Default for StudyOutputs {
    fn default() -> Self {
        StudyOutputs {
            frequencies_at_spin_rad_s: Vec::new(),
            modes: default_modes(),
            divergence: true,
            crossings: true,
        }
    }
}

impl StudyRequest {
    /// The number of points the request describes (saturating; 0 when neither or both of
    /// `grid` and `points` are given).
    pub fn point_count(&self) -> usize {
        match (&self.grid, &self.points) {
            (Some(g), None) => g
                .iter()
                .fold(1usize, |n, values| n.saturating_mul(values.len())),
            (None, Some(p)) => p.len(),
            _ => 0,
        }
    }
}
