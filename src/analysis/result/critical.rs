//! Critical speeds and the static state under the centrifugal load, in the result.

use super::*;

#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct CriticalSpeeds {
    /// Spin rates where `K(Omega)` is singular, from the pencil `K_e phi = -Omega^2 K_2 phi`
    /// (exact inertia counts, bisection and Newton), every one up to `searched_up_to_rad_s`.
    pub divergence: Vec<DivergenceSpeed>,
    /// Negative eigenvalues of `K(Omega)` at `searched_up_to_rad_s` (a sparse Bunch-Kaufman
    /// inertia count): the number of statically divergent modes there.
    #[serde(default)]
    pub divergent_modes_at_max_spin: usize,
    /// Crossings of branches with engine-order lines `f = EO Omega / 2 pi`, refined by the
    /// Illinois method; only on joins of a branch (MAC at least the tracking's floor).
    pub resonances: Vec<Resonance>,
    /// Sign changes of a frequency-order curve with an engine-order line that are not
    /// reported as crossings: across a break of the branch (it ends or starts there), or where
    /// the refinement lost the mode (a note says how many).
    #[serde(default)]
    pub rejected_crossings: usize,
    /// Spin ranges where some eigenvalue has `Re(lambda) > 0` on the sweep.
    pub instability_ranges: Vec<InstabilityRange>,
    pub searched_up_to_rad_s: f64,
}

/// The static response to the centrifugal load at the top spin rate of the sweep, in the boom
/// frame (`y` along the boom from the root, `x`, `z` about the section's centroid). The
/// linear solve `K_e q = Omega^2 F` about the undeformed boom is the one the consistent
/// prestress rests on; it scales with `Omega^2`, so the top spin rate gives the largest
/// deflection and reactions of the sweep (docs/theory.md section 4).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct StaticResponse {
    /// The spin rate these values are for: the top of the sweep [rad/s].
    pub spin_rad_s: f64,
    /// Mean displacement of the tip section, linear about the undeformed boom [m]
    /// (`[x, y, z]`; with a tip body, the rigid end section's centroid).
    pub tip_deflection_m: [f64; 3],
    /// Its part normal to the boom, `|(x, z)|` [m].
    pub tip_deflection_transverse_m: f64,
    /// The same with the spin-dependent stiffness of this rate included,
    /// `(K_e + Omega^2 K_2) q = Omega^2 F` (prestress stiffening and spin softening: the first
    /// correction for the deformed shape) [m]; absent when `K(Omega)` is not positive definite
    /// (beyond a divergence speed the undeformed boom is no stable state).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tip_deflection_stiffened_m: Option<[f64; 3]>,
    /// Force of the hub on the boom at the clamp [N] (minus the whole centrifugal load).
    pub root_reaction_force_n: [f64; 3],
    /// Moment of the hub on the boom about the root-section centroid [N m].
    pub root_reaction_moment_n_m: [f64; 3],
    /// True when the linearization about the undeformed shape is doubtful (the rule is in
    /// the note that says so, and in docs/theory.md section 4).
    pub linearization_doubtful: bool,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct DivergenceSpeed {
    pub spin_rad_s: f64,
    /// Class of the buckling mode (the null vector of `K(Omega_c)`).
    pub label: String,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct Resonance {
    pub engine_order: u32,
    pub branch: usize,
    pub label: String,
    pub spin_rad_s: f64,
    pub frequency_hz: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct InstabilityRange {
    pub kind: Stability,
    /// The branch (for a flutter pair, the lower id of the two).
    pub branch: usize,
    /// First and last sweep point of the range [rad/s]; for a band found between two sweep
    /// points (`between_sweep_points`), the two stable points around it.
    pub from_rad_s: f64,
    pub to_rad_s: f64,
    /// Flutter: the partner's branch (the pair's other mode), when it is reported.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub partner_branch: Option<usize>,
    /// The onset and end between sweep points [rad/s]. Flutter: bisected on the reduced
    /// QEP's verdict, to 1e-5 of the rate. Divergence: the speeds of `divergence` (zeros of
    /// `det K`) in the step before and after the range (the end of an axial boom's band,
    /// where the Coriolis coupling makes it stable again). Absent at the ends of the sweep,
    /// where the refinement's budget ran out, or (divergence) no single speed lies in the
    /// step.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub onset_rad_s: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub end_rad_s: Option<f64>,
    /// A flutter band narrower than the sweep step, found by probing between two stable
    /// points where two branches nearly meet.
    #[serde(default)]
    pub between_sweep_points: bool,
}
