//! Input decks for other finite-element codes, for independent cross-checks of an answer,
//! and the result as pictures and files other tools read.
//!
//! * [`calculix`]: CalculiX `ccx` 2.20 decks (shell S8R or solid C3D20R), one per spin rate,
//!   and a parser for the frequencies in the `.dat` file it writes (see docs/calculix.md).
//! * [`ccx_run`]: finding and running `ccx`, also in two passes that add the tip joint's
//!   geometric stiffness (the only I/O here; the writer has none).
//! * [`campbell`]: the Campbell diagram of a result as SVG (`campbell::svg`) and CSV
//!   (`campbell::csv`), for the service's `campbell.svg` / `campbell.csv` and
//!   `boomcuf analyze --plots`.
//! * [`vtu`]: a mode shape as a VTK XML UnstructuredGrid (`.vtu`) for ParaView, for the
//!   service's `modes/{k}.vtu` and `boomcuf analyze --vtk`.
//! * [`flex42`]: the satellite's modal model as a flexible-body file of the 42 simulator.
//! * [`table`]: the result as text for a person at a terminal (`boomcuf analyze --format
//!   table`).
//! * [`csv_quote`]: the CSV quoting rule of the Campbell CSV and the trade studies' tables.

pub mod calculix;
pub mod campbell;
pub mod ccx_run;
pub mod csv_quote;
pub mod flex42;
pub mod table;
pub mod vtu;

pub use calculix::{
    parse_dat, parse_node_forces, rigid_joint_stiffness_kg_m2_s2, static_pass,
    with_rigid_joint_stiffness, write_deck, DatFrequencies, Deck, DeckFile, DeckOptions,
    ElementFamily, ExportError, MeshFacts, RigidJoint,
};
