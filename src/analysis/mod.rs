//! The analysis as users see it: request/result schema (shared by `boomcuf analyze` and the
//! HTTP API), validation, and the driver that runs the solver in named stages. No I/O here
//! either.
//!
//! Data flow: [`request`] -> [`validate`] -> `plan` (the request in solver terms) -> [`run`]
//! (the stages, handing each other `stages`' types) -> `report` and `notes` (the [`result`]).

mod accuracy;
pub mod axial;
pub mod cost;
pub mod modal;
mod notes;
mod plan;
mod presets;
mod report;
mod satellite;
mod satellite_accuracy;
mod satellite_critical;
mod satellite_shapes;
mod shapes;
mod stages;

pub mod inspect;
pub mod request;
pub mod result;
pub mod run;
pub mod validate;

pub use presets::{cubesat_preset, paper_preset, preset, presets};
pub use request::AnalysisRequest;
pub use result::{AnalysisResult, Stability};
pub use run::{
    mode_shapes_at, run, run_with, Control, Eta, Phase, Progress, RunError, RunSettings,
    SOLVER_VERSION,
};
pub use satellite_shapes::satellite_shapes_at;
pub use validate::{parse_request, validate, FieldError, Limits};
