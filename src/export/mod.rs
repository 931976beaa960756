//! Input decks for other finite-element codes, for independent cross-checks of an answer.
//!
//! * [`calculix`]: CalculiX `ccx` 2.20 decks (shell S8R or solid C3D20R), one per spin rate,
//!   and a parser for the frequencies in the `.dat` file it writes (see docs/calculix.md).
//! * [`ccx_run`]: finding and running `ccx`, also in two passes that add the tip joint's
//!   geometric stiffness (the only I/O here; the writer has none).

pub mod calculix;
pub mod ccx_run;

pub use calculix::{
    parse_dat, parse_node_forces, rigid_joint_stiffness_kg_m2_s2, static_pass,
    with_rigid_joint_stiffness, write_deck, DatFrequencies, Deck, DeckFile, DeckOptions,
    ElementFamily, ExportError, MeshFacts, RigidJoint,
};
