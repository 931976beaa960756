//! CalculiX (`ccx` 2.20) input decks for an analysis request, and the `.dat` frequency parser.
//!
//! The deck reproduces the solver's problem in a general 3-D finite-element code: the boom as
//! S8R shells on the mid-surface or C3D20R solids, clamped at `y = r0`, the tip body as a block
//! of C3D20R elements with the body's mass, centre and inertia (rigidly joined to a rigid tip
//! section), a linear static step with the centrifugal load, a perturbed `*FREQUENCY` step
//! (stress stiffening and spin softening) and `*COMPLEX FREQUENCY, CORIOLIS`. Which terms ccx
//! includes, and why the tip body is a block and not `*MASS`, is in docs/calculix.md.
//!
//! Plain data in, text out: no I/O here (see [`super::ccx_run`] for running ccx).
//!
//! [`write_deck`] runs the stages in the order of the data, one sub-module each:
//! * `options`: the options checked against the request, defaults applied;
//! * `section`: the cross-section, centred on its centroid and turned;
//! * `grid`: structured serendipity grids and their S8R / C3D20R connectivity;
//! * `mesh`: the boom's grid graded along `y`, the tip body's block and rigid set;
//! * `deck`: the `.inp` text, the model and the steps of each spin rate.
//!
//! Around the ccx runs: `rigid` (the tip joint's two-pass correction: the static pass, the
//! joint's stiffness from its forces, the deck with springs) and `dat` (reading ccx's `.dat`).

mod dat;
mod deck;
mod grid;
mod mesh;
mod options;
mod rigid;
mod section;
#[cfg(test)]
mod tests;

pub use dat::{parse_dat, parse_node_forces, DatFrequencies};
pub use options::{DeckOptions, ElementFamily, MeshCounts};
pub use rigid::{
    rigid_joint_stiffness_kg_m2_s2, static_pass, with_rigid_joint_stiffness, RigidJoint,
};

use crate::analysis::request::AnalysisRequest;
use crate::analysis::{validate, Limits};
use mesh::{Body, Mesh};
use options::Plan;
use section::Section;

/// A problem with the request or the options; `field` is a JSON pointer into the request
/// (`/boom/section/kind`) or the option's name (`options.elements_along`).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{field}: {message}")]
pub struct ExportError {
    /// JSON pointer into the request, or `options.<name>`, or `.dat` for ccx's output.
    pub field: String,
    /// What is wrong, for a person.
    pub message: String,
}

/// An [`ExportError`] for `field`.
fn err(field: &str, message: impl Into<String>) -> ExportError {
    ExportError {
        field: field.to_string(),
        message: message.into(),
    }
}

/// One ccx job: the `.inp` text for one spin rate.
#[derive(Clone, Debug, PartialEq)]
pub struct DeckFile {
    /// Job name: write `inp` to `<job_name>.inp` and run `ccx -i <job_name>`.
    pub job_name: String,
    /// The spin rate of this deck [rad/s].
    pub spin_rad_s: f64,
    /// The deck's text.
    pub inp: String,
    /// Modes asked of the `*FREQUENCY` step and of the complex (Coriolis) step; the latter is 0
    /// when the deck has none (no spin, or the request has `model.coriolis = false`).
    pub frequency_modes: usize,
    pub complex_modes: usize,
    /// The tip body's rigid joint, when the deck has one (see [`rigid_joint_stiffness_kg_m2_s2`]).
    pub rigid_joint: Option<RigidJoint>,
}

/// What the decks contain (the same mesh for every spin rate).
#[derive(Clone, Debug, PartialEq)]
pub struct MeshFacts {
    /// ccx element type of the boom (`S8R`, `C3D20R`).
    pub element_type: &'static str,
    /// Element counts along, across and through.
    pub counts: MeshCounts,
    /// Nodes and elements of the boom.
    pub boom_nodes: usize,
    pub boom_elements: usize,
    /// Block elements and nodes of the tip body (0 without one).
    pub tip_nodes: usize,
    pub tip_elements: usize,
    /// Shortest and longest element along the boom [m].
    pub shortest_along_m: f64,
    pub longest_along_m: f64,
    /// Cross-section area [m^2], boom mass [kg], base radius `r0` [m] and tip body mass [kg].
    pub area_m2: f64,
    pub boom_mass_kg: f64,
    pub base_radius_m: f64,
    pub tip_mass_kg: Option<f64>,
    /// Tip body inertia about its centre of mass, axes x, y, z [kg m^2].
    pub tip_inertia_kg_m2: Option<[f64; 3]>,
    /// Tip body centre of mass in the hub frame [m].
    pub tip_centre_m: Option<[f64; 3]>,
}

/// The decks for a request, one per spin rate.
#[derive(Clone, Debug, PartialEq)]
pub struct Deck {
    /// One deck per spin rate, in the order of the rates.
    pub files: Vec<DeckFile>,
    /// The mesh, the same in every deck.
    pub mesh: MeshFacts,
    /// What differs from the boomcuf model (e.g. the prestress model ccx always uses).
    pub notes: Vec<String>,
}

/// Writes the CalculiX decks for `req`, one per spin rate. The request is validated first
/// (geometry, material, tip load, hub, spin; not the CUF model's size limits).
pub fn write_deck(req: &AnalysisRequest, opts: &DeckOptions) -> Result<Deck, ExportError> {
    let section = checked_section(req, opts)?;
    let plan = Plan::new(req, opts, &section)?;
    let body = Body::new(req, &section);
    let mesh = Mesh::new(&section, &body, plan.counts, opts);
    let facts = mesh.facts(&body, plan.counts);
    let model = deck::model_text(req, opts, &section, &mesh, &facts, body.tip.as_ref());
    let files = deck::deck_files(req, opts, &plan, &model, mesh.rigid_joint());
    let notes = notes(plan.basis_modes, body.tip.is_some(), opts);
    Ok(Deck {
        files,
        mesh: facts,
        notes,
    })
}

/// The request's section, once the request is valid and the element family fits the section.
fn checked_section(req: &AnalysisRequest, opts: &DeckOptions) -> Result<Section, ExportError> {
    if let Err(errors) = validate(req, &Limits::unlimited()) {
        if let Some(e) = errors.into_iter().next() {
            return Err(err(&e.pointer, e.message));
        }
    }
    let section = Section::new(&req.boom.section);
    if opts.element == ElementFamily::Shell && section.thickness_m().is_none() {
        return Err(err(
            "/boom/section/kind",
            "shell elements need a thin-walled section (open_arc or closed_tube); use the solid element family for a rectangle",
        ));
    }
    Ok(section)
}

/// What differs from the boomcuf model, for [`Deck::notes`].
fn notes(basis_modes: usize, has_tip: bool, opts: &DeckOptions) -> Vec<String> {
    let mut notes = vec![
        "ccx computes the prestress from a linear static step with the full centrifugal load and adds the stress stiffness of all stress components (the consistent model); the request's `model.prestress` is not used".to_string(),
        format!("ccx's Coriolis step projects onto the {basis_modes} undamped modes of the *FREQUENCY step (modal, not full-order)"),
    ];
    if has_tip {
        notes.push(format!(
            "tip body: C3D20R block of the body's size and density, E = {} x the boom's, nu = 0 (*MASS in ccx 2.20 has no spin softening, Coriolis or rotary inertia)",
            opts.tip_block_stiffness_factor
        ));
        notes.push("tip joint: the tip section and the block's near face are one *RIGID BODY; ccx's MPCs have no geometric stiffness of their own, and where this one holds back the wall's Poisson contraction the wall's lateral stresses stiffen torsion under spin spuriously (docs/calculix.md): the static step prints the joint's forces; a second pass with the joint's geometric stiffness as springs (boomcuf::export::ccx_run::run_deck_two_pass) removes it".to_string());
    }
    notes
}
