//! The OpenAPI 3.1 document (utoipa), served at `/openapi.json` and committed as
//! `openapi/openapi.json` (`boomcuf openapi --out openapi/openapi.json`; `--check` compares).

use super::auth::SecurityAddon;
use super::http::{events, jobs, modes, submit, system};
use crate::analysis::Limits;
use utoipa::OpenApi;

#[derive(OpenApi)]
#[openapi(
    info(
        title = "boomcuf",
        description = "Vibration of spinning spacecraft tape-spring booms with a refined (CUF) beam model, as asynchronous analysis jobs.\n\n\
Submit a request (`POST /v1/analyses`; `GET /v1/presets/paper` is a complete one), follow the job (`Location`, or server-sent `events`), then fetch the `result` and mode-shape meshes. \
SI units everywhere, named in the field. Errors are RFC 9457 problem details (`application/problem+json`) whose `errors[].pointer` names the offending field (a JSON pointer into the body, or `/query/NAME`, `/path/NAME`). Every response carries `x-request-id` (echoed if the request had one).",
        license(name = "MIT")
    ),
    paths(
        submit::submit,
        jobs::list,
        jobs::status,
        jobs::cancel,
        jobs::result,
        jobs::input,
        modes::mode_shape,
        events::events,
        system::presets,
        system::preset,
        system::healthz,
        system::readyz,
        system::metrics,
    ),
    components(schemas(super::dto::JobStatus, super::problem::Problem)),
    modifiers(&SecurityAddon),
    tags(
        (name = "analyses", description = "Analysis jobs: submit, follow, fetch, cancel"),
        (name = "presets", description = "Ready-made requests"),
        (name = "operations", description = "Health, readiness, metrics"),
    )
)]
pub struct ApiDoc;

/// The document for a server with `limits`: utoipa's, with every range and item count the
/// validator enforces ([`super::openapi_limits`]).
pub fn openapi_with(limits: &Limits) -> Result<utoipa::openapi::OpenApi, serde_json::Error> {
    let mut value = serde_json::to_value(ApiDoc::openapi())?;
    super::openapi_limits::apply(&mut value, limits);
    serde_json::from_value(value)
}

/// The document as committed (the default limits; pretty JSON, trailing newline).
pub fn document() -> Result<String, serde_json::Error> {
    let mut text = serde_json::to_string_pretty(&openapi_with(&Limits::default())?)?;
    text.push('\n');
    Ok(text)
}
