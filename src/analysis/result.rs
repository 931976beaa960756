//! The analysis result: what `boomcuf analyze` prints and `GET /v1/analyses/{id}/result` returns.

use super::request::{
    ElementKindInput, ExpansionFamily, PrestressModel, SpinModelInput, TipLoadIntroduction,
};
use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

mod kinds;
pub use kinds::*;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct AnalysisResult {
    /// `boomcuf <version>`; part of the identity of a result.
    pub solver_version: String,
    pub model: ModelFacts,
    /// One entry per spin rate, modes sorted by frequency: the "order k" curves the paper plots.
    pub spin_points: Vec<SpinPoint>,
    /// Physical branches through veering and crossings (mass-weighted MAC tracking between
    /// neighbouring spin rates, solved as an assignment on the reported and a few spare modes,
    /// no join below a MAC floor: branches may start and end inside the sweep).
    pub branches: Vec<Branch>,
    pub critical_speeds: CriticalSpeeds,
    /// The static deflection and root reactions under the centrifugal load at the top spin
    /// rate (docs/theory.md section 4); absent in results made before it was reported.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub static_response: Option<StaticResponse>,
    /// Mode-shape meshes, when `output.mode_shapes` asked for them.
    pub mode_shapes: Vec<ModeShapeSet>,
    /// Things the user should know about how the numbers were obtained.
    pub notes: Vec<String>,
    /// Set on the result of a cancelled job: the spin points finished before the cancel,
    /// without critical speeds, error estimate, mode shapes or satellite (the notes say so).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub partial: Option<PartialResult>,
    /// The whole satellite, when the request has one (docs/satellite.md): the coupled modes
    /// of hub and booms. The rest of the result is then the first boom clamped to the hub
    /// at its mount (the prescribed-spin model), for comparison.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub satellite: Option<SatelliteResult>,
}

/// How much of the sweep a partial result holds.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct PartialResult {
    /// Spin points finished (the first ones of the sweep, in `spin_points`).
    pub points_done: usize,
    /// Spin points asked.
    pub points_total: usize,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct ModelFacts {
    /// Free degrees of freedom after clamping the root.
    pub dofs: usize,
    pub boom_mass_kg: f64,
    pub length_m: f64,
    pub section: SectionFacts,
    pub expansion: ExpansionFacts,
    pub elements: ElementFacts,
    pub rotation: RotationFacts,
    /// The rigid tip body, if any.
    pub tip_load: Option<TipLoadFacts>,
    /// Algorithm used for the eigenvalues.
    pub eigen_solver: String,
    pub timings_s: Timings,
    /// How the frequencies' error estimates were made and the largest of them (absent when
    /// `output.error_estimate` is false, and in results made before it was reported).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error_estimate: Option<ErrorEstimateFacts>,
}

/// The error estimate of a run (docs/theory.md section 6.7): the undamped frequencies of two
/// coarser models that are exact subspaces of the run's (Taylor order N - 1; neighbouring
/// elements merged pairwise) at the check spin rates, against the run's, index by index.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct ErrorEstimateFacts {
    /// The spin rates the coarser models were solved at: the lowest and the highest of the
    /// sweep [rad/s]. Every sweep point takes, per mode index, the larger of their values.
    pub check_spins_rad_s: Vec<f64>,
    /// The coarser Taylor order, N - 1 (absent at N = 1: no order part).
    pub lower_order: Option<usize>,
    /// The coarser mesh's element count, ceil(n / 2) (absent on one element: no mesh part).
    pub coarser_elements: Option<usize>,
    /// The largest relative estimate over the reported modes.
    pub largest_relative: f64,
    /// The same in Hz [Hz].
    pub largest_hz: f64,
    /// Its mode index (1-based; 0 when no mode has an estimate).
    pub largest_mode_index: usize,
    /// Its spin rate [rad/s].
    pub largest_spin_rad_s: f64,
    /// Its mode's class label.
    pub largest_label: String,
    /// Wall time of the estimate [s].
    pub seconds: f64,
}

/// The estimated discretization error of one reported frequency.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct ErrorEstimate {
    /// `order_relative + mesh_relative`: the estimated relative error of `frequency_hz`
    /// (the model is stiff: the converged frequency is expected lower).
    pub relative: f64,
    /// `relative * frequency_hz` [Hz].
    pub hz: f64,
    /// `(f^{N-1} - f) / f`, Taylor order N - 1 against the run's N (absent at N = 1).
    pub order_relative: Option<f64>,
    /// `(f^{n/2} - f) / f`, the mesh with neighbouring elements merged against the run's
    /// (absent on one element).
    pub mesh_relative: Option<f64>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct SectionFacts {
    pub area_m2: f64,
    /// `int z^2 dA` about the centroid [m^4].
    pub second_moment_x_m4: f64,
    /// `int x^2 dA` about the centroid [m^4].
    pub second_moment_z_m4: f64,
    pub product_moment_xz_m4: f64,
    /// Where the centroid lies in the shape's own coordinates (arc: distance from its centre) [m].
    pub centroid_offset_m: [f64; 2],
    /// Section quadrature points.
    pub quadrature_points: usize,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct ExpansionFacts {
    pub family: ExpansionFamily,
    pub order: usize,
    /// Number of expansion functions M = (N+1)(N+2)/2.
    pub functions: usize,
    pub poisson_locking_fix_applied: bool,
    /// Condition number of the monomial Gram matrix (the basis is orthonormalized in
    /// double-double arithmetic; orders whose basis is unreliable are refused).
    pub gram_condition: f64,
    /// Lowest order that resolves this section's torsion: 5 on an open arc
    /// (docs/validation.md, "Open-section torsion against the expansion order"), 1 on closed
    /// tubes and rectangles (not under the rule).
    #[serde(default = "one")]
    pub torsion_min_order: usize,
    /// `order >= torsion_min_order`. False: torsion frequencies, torsional divergence and
    /// torsion crossings are not to be trusted (a note says by how much).
    #[serde(default = "yes")]
    pub torsion_resolved: bool,
}

fn one() -> usize {
    1
}

fn yes() -> bool {
    true
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct ElementFacts {
    pub count: usize,
    pub kind: ElementKindInput,
    pub grading: MeshGrading,
    pub nodes: usize,
    /// Shortest and longest element [m].
    pub shortest_m: f64,
    pub longest_m: f64,
}

#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct Timings {
    pub section_integrals: f64,
    pub assembly: f64,
    /// Spinning system (tip condensation, softening, Coriolis) and the reduced basis:
    /// undamped anchor modes, Krylov vectors, orthonormalization, projections.
    pub reduced_basis: f64,
    pub classification: f64,
    /// Static solve of the centrifugal load (consistent prestress).
    pub prestress: f64,
    /// Spin sweep: reduced basis, small eigen-solves, tracking.
    pub sweep: f64,
    /// Divergence search and crossing refinement.
    pub critical_speeds: f64,
    /// Static deflection and root reactions at the top spin rate.
    #[serde(default)]
    pub statics: f64,
    /// The error estimate (coarser models at the check spin rates).
    #[serde(default)]
    pub error_estimate: f64,
    pub total: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct SpinPoint {
    pub spin_rad_s: f64,
    pub modes: Vec<ModeResult>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct ModeResult {
    /// 1-based, ascending frequency.
    pub index: usize,
    /// `|Im(lambda)| / 2 pi` in the rotating frame [Hz]; 0 for a divergent (real) pair.
    pub frequency_hz: f64,
    /// `Re(lambda)` [rad/s]: positive means the motion grows.
    pub real_part_rad_s: f64,
    pub stability: Stability,
    /// Physical branch (index into `branches`) this mode belongs to.
    pub branch: usize,
    /// For a flutter pair (`stability` flutter): the branch of the partner, `-s + i w` for
    /// `s + i w` (absent when the partner is above the reported modes, or in results made
    /// before partners were paired).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub flutter_partner_branch: Option<usize>,
    /// Relative eigen-residual `|K phi - w^2 M phi| / (|K phi| + w^2 |M phi|)`.
    pub residual: f64,
    pub class: ModeClassResult,
    /// Estimated discretization error of `frequency_hz` (absent for a divergent mode, when
    /// `output.error_estimate` is false, and in results made before it was reported).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error_estimate: Option<ErrorEstimate>,
    /// How much the frequency hinges on the spin-dependent stiffness (stable modes while
    /// spinning; docs/theory.md section 7.8).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub spin_stiffness_sensitivity: Option<SpinSensitivityResult>,
    /// How the boom's motion in this mode is seen from the inertial frame (absent where the
    /// boom does not move, and in results made before it was reported).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub whirl: Option<WhirlResult>,
    /// Which motions of the root (the hub's) drive this mode: its modal effective masses
    /// (absent where the modal mass is not positive, and in results made before they were
    /// reported).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub participation: Option<ParticipationResult>,
    /// The root reaction of the mode (absent in results made before it was reported).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub root_reaction: Option<RootReactionResult>,
}

/// A mode's modal effective masses for the root section's rigid motions (docs/theory.md
/// section 7.10): `|phi^H M R_k|^2 / phi^H M phi`, `R_k` the root's translation along the
/// boom frame's `x`, `y` (the boom's axis), `z`, or its rotation about them through the
/// root-section centroid, the tip body moving with it. At rest the effective masses of all
/// the modes add up to the mass (the moment of inertia) of everything not clamped, so the
/// fractions of the reported modes say how much of a base excitation they carry; under spin
/// the complex modes are not mass-orthogonal and no longer partition it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct ParticipationResult {
    /// Along `x`, `y`, `z` [kg].
    pub effective_mass_kg: [f64; 3],
    /// Over the boom's and tip body's mass.
    pub effective_mass_fraction: [f64; 3],
    /// About `x`, `y`, `z` through the root-section centroid [kg m^2].
    pub effective_inertia_kg_m2: [f64; 3],
    /// Over the boom's and tip body's moment of inertia about that axis.
    pub effective_inertia_fraction: [f64; 3],
}

impl ParticipationResult {
    /// `p` as fractions of the mass properties `rigid` (about the root-section centroid).
    pub fn of(
        p: &crate::solver::post::Participation,
        rigid: &crate::solver::satellite::MassProperties,
    ) -> Self {
        let s = rigid.second_moment_kg_m2;
        let trace = s.trace();
        let inertia = [trace - s[(0, 0)], trace - s[(1, 1)], trace - s[(2, 2)]];
        let over = |v: f64, total: f64| if total > 0.0 { v / total } else { 0.0 };
        ParticipationResult {
            effective_mass_kg: p.effective_mass_kg,
            effective_mass_fraction: p.effective_mass_kg.map(|m| over(m, rigid.mass_kg)),
            effective_inertia_kg_m2: p.effective_inertia_kg_m2,
            effective_inertia_fraction: std::array::from_fn(|j| {
                over(p.effective_inertia_kg_m2[j], inertia[j])
            }),
        }
    }
}

/// The force and moment the clamp applies to the boom in a mode (docs/theory.md section
/// 7.11), per metre of the mode's mass-weighted RMS displacement (`phi^H M phi` = the boom's
/// and tip body's mass times 1 m^2): what the hub or the root fitting carries. Under spin it
/// holds the Coriolis force and the change of the centrifugal load with the deflection, as
/// the free satellite's root coupling does. Amplitudes (moduli of the complex reaction).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct RootReactionResult {
    /// Along the boom frame's `x`, `y` (the boom's axis), `z` [N/m].
    pub force_n_per_m: [f64; 3],
    /// About `x`, `y`, `z` through the root-section centroid [N m/m].
    pub moment_n_m_per_m: [f64; 3],
}

impl From<&crate::solver::post::root_reaction::RootReaction> for RootReactionResult {
    fn from(r: &crate::solver::post::root_reaction::RootReaction) -> Self {
        RootReactionResult {
            force_n_per_m: r.force_n_per_m,
            moment_n_m_per_m: r.moment_n_m_per_m,
        }
    }
}

/// A clamped boom's mode seen from the inertial frame (docs/theory.md section 7.9): the
/// plane normal to the spin axis turns with the hub, so the part of the motion circling
/// with the spin is seen at `f + Omega/2pi`, the part circling against it at
/// `|f - Omega/2pi|`, and the motion along the axis at `f`. A planar lag mode is half of
/// each: it has no single inertial frequency.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct WhirlResult {
    /// Shares (0 to 1, adding up to 1) of the boom's time-averaged `<rho |u|^2>`.
    pub forward_share: f64,
    pub backward_share: f64,
    pub along_axis_share: f64,
    /// `f + Omega/2pi` and `|f - Omega/2pi|` [Hz].
    pub forward_frequency_hz: f64,
    pub backward_frequency_hz: f64,
    /// `forward`, `backward` or `along_axis` where that part holds at least 90 % of the
    /// motion (then `inertial_frequency_hz` is its frequency), otherwise `mixed`.
    pub dominant: WhirlPart,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub inertial_frequency_hz: Option<f64>,
}

/// The share of a mode's motion above which [`WhirlResult::dominant`] names its part.
pub const WHIRL_DOMINANT_SHARE: f64 = 0.9;

impl WhirlResult {
    /// The result of `shares` for a mode of frequency `frequency_hz` at `spin_rad_s`.
    pub fn of(
        shares: &crate::solver::post::WhirlShares,
        frequency_hz: f64,
        spin_rad_s: f64,
    ) -> Self {
        let spin_hz = spin_rad_s / (2.0 * std::f64::consts::PI);
        let forward_frequency_hz = frequency_hz + spin_hz;
        let backward_frequency_hz = (frequency_hz - spin_hz).abs();
        let (dominant, inertial_frequency_hz) = if shares.forward >= WHIRL_DOMINANT_SHARE {
            (WhirlPart::Forward, Some(forward_frequency_hz))
        } else if shares.backward >= WHIRL_DOMINANT_SHARE {
            (WhirlPart::Backward, Some(backward_frequency_hz))
        } else if shares.along_axis >= WHIRL_DOMINANT_SHARE {
            (WhirlPart::AlongAxis, Some(frequency_hz))
        } else {
            (WhirlPart::Mixed, None)
        };
        WhirlResult {
            forward_share: shares.forward,
            backward_share: shares.backward,
            along_axis_share: shares.along_axis,
            forward_frequency_hz,
            backward_frequency_hz,
            dominant,
            inertial_frequency_hz,
        }
    }
}

/// The sensitivity of a mode's frequency to the spin-dependent stiffness `Omega^2 K_2` and
/// to its largest part (docs/theory.md section 7.8).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct SpinSensitivityResult {
    /// `d ln f / d ln s`, `s` scaling all of the spin-dependent stiffness.
    pub total: f64,
    /// The part with the largest `|d ln f / d ln s_part|`: `prestress`, `spin_softening` or
    /// `tip_body`.
    pub largest_part: StiffnessPart,
    /// Its `d ln f / d ln s_part`: a 1 % change of that part moves the frequency by this
    /// many per cent.
    pub largest_part_sensitivity: f64,
    /// That part's stiffness over the mode's net stiffness, `Omega^2 x^H K_part x / x^H
    /// K(Omega) x` (large when the parts nearly cancel).
    pub largest_part_over_net_stiffness: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct ModeClassResult {
    /// e.g. `torsion 1 (77 % torsion, 23 % bending-x)`.
    pub label: String,
    pub dominant: String,
    /// Ordinal among the reported modes of the same dominant class.
    pub ordinal: usize,
    /// Sign changes of the dominant motion along the boom (a heavy tip load acts as one).
    pub nodes: Option<usize>,
    pub shares: Shares,
}

/// Mass-weighted shares of the mode's motion (they add up to 1).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct Shares {
    pub bending_x: f64,
    pub bending_z: f64,
    pub axial: f64,
    pub torsion: f64,
    pub section_rotation: f64,
    pub distortion: f64,
    pub warping: f64,
}

/// Verdict on one eigenvalue pair, judged against a relative tolerance on `Re(lambda)`
/// (see `notes`): plain numerical noise is never reported as instability.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum Stability {
    Stable,
    /// A real pair `+- a`: static buckling under the centrifugal field (`K` indefinite).
    Divergent,
    /// A flutter quadruple `+-s +- i w`: the pair with positive real part and its partner
    /// with `Re = -s` (the same coalescence of two modes; see `flutter_partner_branch`).
    Flutter,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct RotationFacts {
    /// Base radius `r0` [m] and `delta = r0 / L`.
    pub base_radius_m: f64,
    pub base_radius_ratio: f64,
    /// Unit spin axis in the hub frame.
    pub spin_axis: [f64; 3],
    /// `analytic` or `consistent`.
    pub prestress: PrestressModel,
    /// With a tip load and the consistent prestress: how its static solve takes the body's
    /// load, `free_section_traction` or `rigid_section`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tip_load_introduction: Option<TipLoadIntroduction>,
    pub coriolis: bool,
    /// Size of the reduced basis the sweep was solved on (0: full-order solves).
    pub reduced_basis_vectors: usize,
    /// Spin rates whose undamped modes span the reduced basis [rad/s].
    pub reduced_basis_anchors_rad_s: Vec<f64>,
    /// Largest relative full-order residual of a reported mode over the sweep.
    pub max_residual: f64,
    /// The spin rate of [`Self::max_residual`] [rad/s].
    #[serde(default)]
    pub max_residual_spin_rad_s: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct TipLoadFacts {
    pub mass_kg: f64,
    /// `m_t / m_B`.
    pub mass_ratio: f64,
    /// Edge lengths along y, x, z [m].
    pub size_m: [f64; 3],
    /// Centre of mass relative to the tip-section centroid [m].
    pub centre_of_mass_m: [f64; 3],
    /// Inertia tensor about the centre of mass [kg m^2].
    pub inertia_about_centre_kg_m2: [[f64; 3]; 3],
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct Branch {
    /// 0-based, in order of first appearance: by frequency at the first spin rate, then the
    /// branches that start later.
    pub id: usize,
    /// Class label at the first spin rate where the branch is reported, e.g. `bending-z 1`
    /// (modes change character along a branch: see `labels`).
    pub label: String,
    /// Per spin point: the frequency [Hz], `Re(lambda)` [rad/s] and the 1-based mode index;
    /// `null` and 0 where the branch is not among the reported modes (outside the window, or
    /// before its start / after its end): the gaps a plot leaves.
    #[serde(deserialize_with = "nan_for_null")]
    #[schema(value_type = Vec<Option<f64>>)]
    pub frequency_hz: Vec<f64>,
    #[serde(deserialize_with = "nan_for_null")]
    #[schema(value_type = Vec<Option<f64>>)]
    pub real_part_rad_s: Vec<f64>,
    pub mode_index: Vec<usize>,
    /// Smallest MAC between neighbouring points along the branch (low values: ambiguous;
    /// never below the tracking's floor, 0.5).
    pub min_mac: f64,
    /// Per spin point: the short class label of the branch's mode there (empty where it is
    /// not reported).
    #[serde(default)]
    pub labels: Vec<String>,
    /// Per spin point: the MAC of the join with the previous point (`null` where the branch
    /// starts or is not reported).
    #[serde(default, deserialize_with = "nan_for_null")]
    #[schema(value_type = Vec<Option<f64>>)]
    pub join_mac: Vec<f64>,
    /// First and last spin point where the branch is reported (0-based indices into
    /// `spin_points`) and their spin rates [rad/s].
    #[serde(default)]
    pub first_point: usize,
    #[serde(default)]
    pub last_point: usize,
    #[serde(default)]
    pub from_rad_s: f64,
    #[serde(default)]
    pub to_rad_s: f64,
    /// How the branch starts and ends.
    #[serde(default)]
    pub starts: BranchEnd,
    #[serde(default)]
    pub ends: BranchEnd,
}

/// How a branch starts or ends (docs/validation.md, "Branch tracking").
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum BranchEnd {
    /// At the first (last) spin rate of the sweep.
    #[default]
    Sweep,
    /// It enters (leaves) the reported modes: a spare mode above them continues it.
    Window,
    /// No mode of the neighbouring spin rate matches it with a MAC of at least 0.5 (the
    /// tracking's floor): an ambiguous region; a finer spin step helps.
    MacFloor,
}

/// `null` (how `serde_json` writes NaN) read back as NaN.
fn nan_for_null<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Vec<f64>, D::Error> {
    let v: Vec<Option<f64>> = Deserialize::deserialize(d)?;
    Ok(v.into_iter().map(|x| x.unwrap_or(f64::NAN)).collect())
}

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

/// The modes at one spin rate sampled on a surface mesh (docs/theory.md section 8).
///
/// Coordinates are in the boom frame: `y` along the boom from the clamped root, `x`, `z` in the
/// section about its centroid [m] (the root is at `r0` from the spin axis).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct ModeShapeSet {
    /// `satellite`: the coupled satellite's modes (hub and every boom, satellite frame [m]:
    /// the request's axes and origin; index 1.. the boom modes of
    /// `satellite.spin_points[].modes[].index`, then the nutation and the tilt where the hub
    /// spins freely, named in their labels). Absent: the boom clamped at its mount (boom frame).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model: Option<ModeShapeModel>,
    pub spin_rad_s: f64,
    pub mesh: SurfaceMesh,
    pub modes: Vec<ModeShape>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct SurfaceMesh {
    /// Mid-surface points of the boom [m], station-major: point `i * across + j`.
    pub boom_points_m: Vec<[f64; 3]>,
    /// Quadrilaterals of `boom_points_m` (0-based indices, counter-clockwise).
    pub boom_quads: Vec<[usize; 4]>,
    /// The tip body's 8 corners [m] and its 6 faces; empty without a tip load.
    pub tip_points_m: Vec<[f64; 3]>,
    pub tip_quads: Vec<[usize; 4]>,
    /// The coupled satellite's mesh (`model: satellite`, satellite frame): the hub as a box
    /// (8 corners, 6 faces; the uniform box of the hub's mass and principal inertias, about
    /// its centre of mass), and the boom (0-based, `satellite.booms`) of each boom quad and
    /// tip quad, every boom's surface and tip body being in `boom_*` and `tip_*`. Empty for
    /// the clamped boom.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub hub_points_m: Vec<[f64; 3]>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub hub_quads: Vec<[usize; 4]>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub boom_of_quad: Vec<usize>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub boom_of_tip_quad: Vec<usize>,
}

/// One mode on the mesh: the displacement at time t is `Re((re + i im) e^{i w t})`.
/// Normalized so that the largest displacement modulus over boom and tip body is 1, with the
/// phase that makes that component real.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct ModeShape {
    pub index: usize,
    pub frequency_hz: f64,
    pub label: String,
    pub boom_re: Vec<[f64; 3]>,
    pub boom_im: Vec<[f64; 3]>,
    pub tip_re: Vec<[f64; 3]>,
    pub tip_im: Vec<[f64; 3]>,
    /// The hub's rigid displacement at its box corners (coupled satellite; empty otherwise).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub hub_re: Vec<[f64; 3]>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub hub_im: Vec<[f64; 3]>,
}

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
