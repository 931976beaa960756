//! The coupled satellite's part of the result (`AnalysisResult::satellite`, docs/satellite.md
//! section 10).

use super::*;

/// The coupled satellite (docs/satellite.md): its rigid properties, per spin rate the boom
/// modes with the hub's share and symmetry family, the rigid-body roots, and the spin
/// stability verdict with the rule that decided it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct SatelliteResult {
    /// `free` or `prescribed`.
    pub spin: SpinModelInput,
    pub booms: usize,
    /// Booms built once each (equal booms share one component model).
    pub distinct_booms: usize,
    /// Coordinates of the coupled model (hub and every boom's component coordinates).
    pub coordinates: usize,
    /// Component vectors per distinct boom (clamped modes, Krylov vectors, root responses).
    pub component_vectors: Vec<usize>,
    /// The whole undeformed satellite: mass [kg], centre of mass [m] (satellite frame).
    pub mass_kg: f64,
    pub centre_of_mass_m: [f64; 3],
    /// Principal moments about the centre of mass [kg m^2], `[I_1, I_2, I_3]`, `I_3` about
    /// the spin axis, and the principal axes (rows `e_1, e_2, n`, satellite frame).
    pub principal_inertias_kg_m2: [f64; 3],
    pub principal_axes: [[f64; 3]; 3],
    /// `major`, `minor` or `intermediate`: the spin axis among the principal axes.
    pub spin_axis_is: SpinAxisKind,
    /// The rigid satellite's nutation frequency per unit spin in the spinning frame,
    /// `sqrt((I3 - I1)(I3 - I2) / (I1 I2))`; absent for an intermediate axis (the rigid spin
    /// diverges).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rigid_nutation_ratio: Option<f64>,
    /// The damping of the energy-sink verdict, as given (absent: none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub damping: Option<String>,
    pub stability: SatelliteStability,
    /// Crossings of the coupled branches (and the nutation) with the engine-order lines.
    pub crossings: Vec<SatelliteCrossing>,
    /// Per branch, the runs of sweep points where its root grows (a boom branch's or the
    /// tilt's `Re(lambda) > 0`; the nutation's undamped root, or with damping the damped
    /// nutation), with `onset_rad_s` and `end_rad_s` bisected on the coupled model between
    /// the sweep points around them (absent at the ends of the sweep, where the root does not
    /// exist on the stable side, e.g. the nutation at rest, and beyond the refinement's
    /// budget); `branch` indexes `branches` (docs/satellite.md section 7).
    #[serde(default)]
    pub instability_ranges: Vec<InstabilityRange>,
    /// The coupled modes followed through the sweep by their mass-weighted MAC (no join below
    /// 0.5: a branch may start and end inside the sweep), and the rigid roots' own branches
    /// (`nutation`, `tilt`).
    pub branches: Vec<SatelliteBranch>,
    pub spin_points: Vec<SatellitePoint>,
    /// What the coupled sweep could not give as asked, and why (fewer modes than asked, a
    /// rigid root not found, a nutation shared with a boom mode); empty when nothing.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub notes: Vec<String>,
    /// Build (components and coupling) and sweep [s].
    pub build_seconds: f64,
    pub sweep_seconds: f64,
    /// How the coupled frequencies' error estimates were made and the largest of them: the
    /// coupled satellite solved again with every boom's model coarsened (Taylor order N - 1;
    /// neighbouring elements merged) at the lowest and highest spin rate (docs/satellite.md,
    /// "The error estimate of the coupled modes"). Absent when `output.error_estimate` is
    /// false, and in results made before it was reported.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error_estimate: Option<ErrorEstimateFacts>,
}

/// The spin-stability verdict of the satellite over the sweep.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct SatelliteStability {
    /// `stable` or `unstable`.
    pub verdict: SatelliteVerdict,
    /// Which rule decided: `undamped` (a root of the gyroscopic problem with `Re(lambda) > 0`;
    /// an intermediate-axis spin gives a real nutation root) or `energy_sink` (with the
    /// request's damping, the sign of `Re(lambda)` of the nutation root).
    pub rule: StabilityRule,
    /// Lowest spin rate of the sweep judged unstable [rad/s] (absent: none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub first_unstable_spin_rad_s: Option<f64>,
    /// The root that decided an `unstable` verdict: `nutation`, `tilt` or `coupled mode k`
    /// (a boom mode; its index at `first_unstable_spin_rad_s`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub decided_by: Option<String>,
    /// What the rigid-body rule alone says for this spin axis and damping (major axis with
    /// damping: `stable`; minor axis with damping: `unstable`; intermediate: `unstable`;
    /// without damping: `stable` for a major or minor axis).
    pub rigid_body_rule: String,
    /// With damping: the damped nutation's `Re(lambda)` [1/s] at the spin rate that decided
    /// (the first unstable one, else the fastest) and its time constant `1 / |Re|` [s]
    /// (growth time when positive, decay time when negative).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub nutation_real_part_per_s: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub nutation_time_constant_s: Option<f64>,
    /// With damping: the damped nutation's damping ratio `zeta = -Re(lambda) / |lambda|` and
    /// logarithmic decrement `delta = -2 pi Re(lambda) / Im(lambda)` (the log of the ratio of
    /// two successive peaks) at the same spin rate; negative when it grows.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub nutation_damping_ratio: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub nutation_log_decrement: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub at_spin_rad_s: Option<f64>,
    /// Why, in words.
    pub explanation: String,
}

/// One spin rate of the coupled satellite.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct SatellitePoint {
    pub spin_rad_s: f64,
    /// The boom modes (rigid-body roots excluded), by frequency in the spinning frame.
    pub modes: Vec<SatelliteModeResult>,
    /// The nutation root (free hub, spinning); absent at rest and with a prescribed spin.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub nutation: Option<RigidRootResult>,
    /// The inertially fixed tilt of the angular momentum, at `Omega` in the spinning frame.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tilt: Option<RigidRootResult>,
    /// The rigid satellite's nutation at this spin rate, Euler's
    /// `Omega sqrt((I3 - I1)(I3 - I2) / (I1 I2)) / 2 pi` on the principal inertias [Hz] (absent
    /// at rest, with a prescribed spin, and for an intermediate axis).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rigid_nutation_hz: Option<f64>,
    /// No root of the undamped gyroscopic problem grows.
    pub undamped_stable: bool,
    /// The roots of the undamped problem that grow here: `nutation`, `tilt` or `coupled mode
    /// k` (empty when none).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub growing_roots: Vec<String>,
    /// With damping: `Re(lambda)` of the damped nutation root [1/s] (positive: it grows) and
    /// its first-order energy-sink estimate.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub damped_nutation_real_part_per_s: Option<f64>,
    /// With damping: the damped nutation's frequency `|Im(lambda)| / 2 pi` in the spinning
    /// frame [Hz].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub damped_nutation_frequency_hz: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub energy_sink_estimate_per_s: Option<f64>,
}

/// One coupled boom mode.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct SatelliteModeResult {
    /// 1-based, by frequency among the boom modes of this spin rate.
    pub index: usize,
    /// `Im(lambda) / 2 pi` in the spinning frame [Hz] and `Re(lambda)` [rad/s].
    pub frequency_hz: f64,
    pub real_part_rad_s: f64,
    pub stability: Stability,
    /// The hub body's share of the mode's kinetic energy (0 to 1; 0 with a prescribed spin),
    /// and the parts of it in the hub's tilt (rotation about `e_1, e_2`) and in its rotation
    /// about the spin axis, each alone.
    pub hub_share: f64,
    pub hub_tilt_share: f64,
    pub hub_spin_share: f64,
    /// The coupled branch this mode belongs to (`satellite.branches[branch]`).
    pub branch: usize,
    /// The mode's rigid content (0 to 1): the mass-weighted projection of its motion on the
    /// rigid satellite's tilts (every boom moving with the hub). Near 0 for a boom mode, near
    /// 1 for the rigid roots (docs/satellite.md section 5).
    pub rigid_share: f64,
    /// For equal booms: the cyclic harmonic `k` (0 collective, 1 the one that tilts and moves
    /// the hub, `2..N/2` no hub participation).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub symmetry_family: Option<usize>,
    /// The mode's class on the boom that moves most, in the clamped boom's names
    /// (`bending-z 2`: the second of that class among this point's modes of its symmetry
    /// family), and the same with every share of 5 % or more.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub class: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub class_label: Option<String>,
    /// `forward`, `backward` or `undefined`: the sense of the hub's tilt about the spin axis.
    pub whirl: HubWhirl,
    /// The tilt's frequency seen from inertial space [Hz] (forward `w + Omega`, backward
    /// `|w - Omega|`); absent where the whirl is undefined.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub inertial_frequency_hz: Option<f64>,
    /// Estimated discretization error of `frequency_hz` from the coarsened satellites
    /// (`satellite.error_estimate`): per mode index the larger of the check spin rates'
    /// `|f_c - f| / f`, order part plus mesh part. Absent for a real root (frequency 0), when
    /// `output.error_estimate` is false, and in results made before it was reported.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error_estimate: Option<ErrorEstimate>,
    /// With the request's `satellite.damping`: the mode's damping ratio `zeta = -Re(lambda) /
    /// |lambda|` under it, to first order in the damping (docs/satellite.md section 5; the
    /// nutation's damped root itself is in `damped_nutation_real_part_per_s`). Not the
    /// clamped modes' ratio: the hub's share of a mode's motion is undamped. Absent without
    /// damping and for a real root.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub damping_ratio: Option<f64>,
    /// The logarithmic decrement of the same, `2 pi zeta / sqrt(1 - zeta^2)` (the ratio of
    /// two successive peaks of the free decay is `e^delta`); absent with the ratio.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub log_decrement: Option<f64>,
    /// Per boom (in the order of the satellite's booms): the force and moment the hub
    /// applies at its root in this mode, boom frame, about the root-section centroid, per
    /// metre of mass-weighted RMS displacement: the mode scaled so that `y^H M y` equals the
    /// booms' mass (docs/satellite.md section 5, "Root reactions"). With the hub held it is
    /// the clamped boom's `root_reaction`. Empty in results made before it was reported.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub boom_root_reactions: Vec<RootReactionResult>,
    /// The hub's motion in the same scaling: translation along the satellite axes [m per m]
    /// and rotation about them [rad per m] (zero with a prescribed spin). Which modes move
    /// the hub, and how much, for pointing and attitude control.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hub_translation_m_per_m: Option<[f64; 3]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hub_rotation_rad_per_m: Option<[f64; 3]>,
}

/// A rigid-body root of the free satellite.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct RigidRootResult {
    /// In the spinning frame [Hz], `Re(lambda)` [rad/s].
    pub frequency_hz: f64,
    pub real_part_rad_s: f64,
    /// Its rigid content (see `SatelliteModeResult::rigid_share`) and the hub body's share of
    /// its kinetic energy.
    pub rigid_share: f64,
    pub hub_share: f64,
    /// The rigid motion is shared with a boom mode (rigid share below 0.5: a veering of the
    /// nutation with a boom mode that tilts the hub); the root named is the one with more of it.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub hybrid: bool,
    pub whirl: HubWhirl,
    /// Seen from inertial space [Hz].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub inertial_frequency_hz: Option<f64>,
    /// Estimated discretization error of `frequency_hz` (the nutation only; absent as for a
    /// coupled mode's).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error_estimate: Option<ErrorEstimate>,
}

/// One branch of the coupled satellite over the sweep.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct SatelliteBranch {
    /// Index in `branches`; the modes' `branch`.
    pub id: usize,
    /// `nutation`, `tilt`, or `coupled branch k (family f)`.
    pub label: String,
    /// What it is: `nutation`, `tilt`, or the class of its first mode on the boom that moves
    /// most (`bending-z 1`; `coupled` where no class is known). Its first word is the plot's
    /// colour.
    #[serde(default)]
    pub class: String,
    /// The hub body's share of the kinetic energy, the mean over its points (0 to 1).
    #[serde(default)]
    pub hub_share: f64,
    /// The symmetry family most of its points have (equal booms).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub symmetry_family: Option<usize>,
    /// Per spin point, the frequency in the spinning frame [Hz] (`null` where the branch is
    /// not among the reported modes).
    pub frequency_hz: Vec<Option<f64>>,
    /// The smallest MAC of its joins (absent for the rigid roots, identified at each point).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min_mac: Option<f64>,
}

/// A crossing of a coupled branch with an engine-order line (linear between sweep points).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct SatelliteCrossing {
    pub engine_order: u32,
    /// The branch (`branches[branch]`) and its label.
    pub branch: usize,
    pub branch_label: String,
    /// 1-based index of the mode by frequency at the point before the crossing (0 for a rigid
    /// root).
    pub mode_index: usize,
    pub spin_rad_s: f64,
    pub frequency_hz: f64,
}
