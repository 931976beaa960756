//! The closed sets of values among the result's fields, as enums whose serde names are the
//! strings results have always carried (a stored result reads back as before). Where the
//! request has the same set (`spin`, `prestress`, ...) the result uses the request's enum.
//! Each has `as_str` and `Display`: its serde name.

use super::super::request::{
    ElementKindInput, ExpansionFamily, PrestressModel, SpinModelInput, TipLoadIntroduction,
};
use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

/// How the elements' ends are spaced along the boom (the request's `auto` resolved).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum MeshGrading {
    Root,
    Uniform,
    Ends,
}

/// The part of a clamped mode's motion seen from the inertial frame that holds at least
/// 90 % of it, or `mixed`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum WhirlPart {
    Forward,
    Backward,
    AlongAxis,
    Mixed,
}

/// A part of the spin-dependent stiffness `K_2`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum StiffnessPart {
    Prestress,
    SpinSoftening,
    TipBody,
}

/// The spin axis among the whole satellite's principal axes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum SpinAxisKind {
    Major,
    Minor,
    Intermediate,
}

/// The satellite's spin-stability verdict.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum SatelliteVerdict {
    Stable,
    Unstable,
}

/// The rule that decided the satellite's verdict.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum StabilityRule {
    Undamped,
    EnergySink,
}

/// The sense of the hub's tilt about the spin axis in a coupled mode or rigid root.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum HubWhirl {
    Forward,
    Backward,
    Undefined,
}

/// Which model a set of mode shapes is of (absent: the boom clamped at its mount).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum ModeShapeModel {
    Satellite,
}

/// `as_str` (the serde name), `Display` and the comparison with a string (`verdict ==
/// "stable"`, as code written against the strings reads) for each enum; `ALL`, its values,
/// for the test that the spellings agree.
macro_rules! wire_names {
    ($($t:ident { $($v:ident => $s:literal),+ $(,)? })+) => {$(
        impl $t {
            /// Every value, in declaration order.
            pub const ALL: &'static [$t] = &[$($t::$v),+];

            /// The value as results write it (its serde name).
            pub fn as_str(self) -> &'static str {
                match self {
                    $($t::$v => $s),+
                }
            }
        }

        impl std::fmt::Display for $t {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str(self.as_str())
            }
        }

        impl PartialEq<str> for $t {
            fn eq(&self, other: &str) -> bool {
                self.as_str() == other
            }
        }

        impl PartialEq<&str> for $t {
            fn eq(&self, other: &&str) -> bool {
                self.as_str() == *other
            }
        }
    )+};
}

wire_names! {
    MeshGrading { Root => "root", Uniform => "uniform", Ends => "ends" }
    WhirlPart { Forward => "forward", Backward => "backward", AlongAxis => "along_axis", Mixed => "mixed" }
    StiffnessPart { Prestress => "prestress", SpinSoftening => "spin_softening", TipBody => "tip_body" }
    SpinAxisKind { Major => "major", Minor => "minor", Intermediate => "intermediate" }
    SatelliteVerdict { Stable => "stable", Unstable => "unstable" }
    StabilityRule { Undamped => "undamped", EnergySink => "energy_sink" }
    HubWhirl { Forward => "forward", Backward => "backward", Undefined => "undefined" }
    ModeShapeModel { Satellite => "satellite" }
    ElementKindInput { B2 => "B2", B3 => "B3", B4 => "B4" }
    ExpansionFamily { Taylor => "taylor" }
    PrestressModel { Analytic => "analytic", Consistent => "consistent" }
    TipLoadIntroduction { FreeSectionTraction => "free_section_traction", RigidSection => "rigid_section" }
    SpinModelInput { Prescribed => "prescribed", Free => "free" }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `as_str` is the serde name of every value, and the name reads back as the value.
    fn agree<T>(all: &[T], name: fn(&T) -> &'static str)
    where
        T: Serialize + for<'de> Deserialize<'de> + PartialEq + std::fmt::Debug,
    {
        for v in all {
            let json = serde_json::to_value(v).expect("a unit variant encodes");
            assert_eq!(json, serde_json::Value::from(name(v)), "{v:?}");
            let back: T = serde_json::from_value(json).expect("its name decodes");
            assert_eq!(&back, v);
        }
    }

    #[test]
    fn as_str_is_the_serde_name() {
        agree(MeshGrading::ALL, |v| v.as_str());
        agree(WhirlPart::ALL, |v| v.as_str());
        agree(StiffnessPart::ALL, |v| v.as_str());
        agree(SpinAxisKind::ALL, |v| v.as_str());
        agree(SatelliteVerdict::ALL, |v| v.as_str());
        agree(StabilityRule::ALL, |v| v.as_str());
        agree(HubWhirl::ALL, |v| v.as_str());
        agree(ModeShapeModel::ALL, |v| v.as_str());
        agree(ElementKindInput::ALL, |v| v.as_str());
        agree(ExpansionFamily::ALL, |v| v.as_str());
        agree(PrestressModel::ALL, |v| v.as_str());
        agree(TipLoadIntroduction::ALL, |v| v.as_str());
        agree(SpinModelInput::ALL, |v| v.as_str());
    }
}
