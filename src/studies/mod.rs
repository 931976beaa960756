//! Studies whose reports are committed in `docs/`: each runs many analyses and renders the
//! Markdown; the examples print it, and `tests/docs_generated.rs` checks that the committed
//! tables are what the code computes.

pub mod markdown;
pub mod paper;
mod paper_readme;
mod paper_report;
