//! The analysis as users see it: request/result schema (shared by `boomcuf analyze` and the
//! HTTP API), validation, and the driver that runs the solver. No I/O here either.

pub mod request;
pub mod result;
pub mod run;
pub mod validate;

pub use request::{paper_preset, AnalysisRequest};
pub use result::{AnalysisResult, Stability};
pub use run::{
    mode_shapes_at, run, run_with, Control, Progress, RunError, RunSettings, SOLVER_VERSION,
};
pub use validate::{parse_request, validate, FieldError, Limits};
