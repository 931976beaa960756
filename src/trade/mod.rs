//! Trade studies: one base analysis request and a set of parameter values, each point an
//! ordinary analysis, and a table of chosen outputs (one row per point).
//!
//! Data flow, one file per step:
//!
//! ```text
//! spec.rs     StudyRequest (serde, utoipa): base request, named JSON pointers, grid or points, outputs
//!   -> expand.rs   StudyPoint per point: the base with the point's values set at the pointers,
//!                  parsed and validated as a whole (every point's problems, with its index)
//!   -> table.rs    StudyRow per point from its AnalysisResult; the table as JSON or CSV
//! run.rs      the points computed in this process (`boomcuf study FILE`)
//! ```
//!
//! Invariant: no I/O and no HTTP or storage types; the service (`POST /v1/studies`) and the
//! command line (`boomcuf study FILE`) call the same functions, so a study computed in
//! process and one computed by a server give the same table.

mod expand;
mod run;
mod spec;
mod table;

pub use expand::{expand, set_pointer, StudyLimits, StudyPoint, MAX_PARAMETERS};
pub use run::{run_study, StudyProgress};
pub use spec::{StudyOutputs, StudyParameter, StudyRequest};
pub use table::{csv, row_outputs, PointOutputs, StudyRow, StudyTable};
