//! Input decks for other finite-element codes, for independent cross-checks of an answer.
//!
//! * [`calculix`]: CalculiX `ccx` 2.20 decks (shell S8R or solid C3D20R), one per spin rate,
//!   and a parser for the frequencies in the `.dat` file it writes (see docs/calculix.md).
//! * [`ccx_run`]: finding and running `ccx` (the only I/O here; the writer has none).

pub mod calculix;
pub mod ccx_run;

pub use calculix::{
    parse_dat, write_deck, DatFrequencies, Deck, DeckFile, DeckOptions, ElementFamily, ExportError,
    MeshFacts,
};
