//! The OpenAPI 3.1 document (utoipa), served at `/openapi.json` and committed as
//! `openapi/openapi.json` (`boomcuf openapi --out openapi/openapi.json`; `--check` compares).

use super::auth::SecurityAddon;
use super::http::{campbell, events, jobs, modal, modes, studies, submit, system};
use crate::analysis::Limits;
use serde_json::{json, Value};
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
        modes::mode_shape_vtu,
        modes::satellite_mode_shape,
        modal::modal_model,
        campbell::campbell_svg_file,
        campbell::campbell_csv_file,
        events::events,
        studies::submit,
        studies::status,
        studies::table,
        studies::cancel,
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
        (name = "studies", description = "Trade studies: a base request over a grid or list of parameter values, one analysis per point, a table of the chosen outputs"),
        (name = "presets", description = "Ready-made requests"),
        (name = "operations", description = "Health, readiness, metrics"),
    )
)]
pub struct ApiDoc;

/// The document for a server with `limits`: utoipa's, with every range and item count the
/// validator enforces ([`super::openapi_limits`]) and the event stream's events described
/// field by field (JSON Schema keywords utoipa has no type for, hence JSON).
pub fn openapi_with(limits: &Limits) -> Result<Value, serde_json::Error> {
    let mut value = serde_json::to_value(ApiDoc::openapi())?;
    super::openapi_limits::apply(&mut value, limits);
    describe_event_stream(&mut value);
    analysis_submission(&mut value);
    Ok(value)
}

/// The body of `POST /v1/analyses`: the analysis request's fields and the job's `label`
/// (`AnalysisSubmission`; `AnalysisRequest` itself, which `GET .../input` returns and
/// `boomcuf analyze` reads, has no label).
fn analysis_submission(doc: &mut Value) {
    let Some(mut schema) = doc.pointer("/components/schemas/AnalysisRequest").cloned() else {
        return;
    };
    schema["description"] = json!(
        "An analysis request (the fields of `AnalysisRequest`) with an optional `label`, the \
         job's name. The label is no part of the job's identity: an identical request submitted \
         again, with another label or none, gets the existing job with its first label."
    );
    if let Some(props) = schema.get_mut("properties").and_then(Value::as_object_mut) {
        props.insert(
            "label".to_string(),
            crate::service::label::label_schema(
                "Free text naming the job, returned in its status and the job list \
                 (`GET /v1/analyses?label=...` filters on it, exact match).",
            ),
        );
    }
    if let Some(schemas) = doc
        .pointer_mut("/components/schemas")
        .and_then(Value::as_object_mut)
    {
        schemas.insert("AnalysisSubmission".to_string(), schema);
    }
    if let Some(slot) =
        doc.pointer_mut("/paths/~1v1~1analyses/post/requestBody/content/application~1json/schema")
    {
        *slot = json!({"$ref": "#/components/schemas/AnalysisSubmission"});
    }
}

/// The `text/event-stream` schema of `GET /v1/analyses/{id}/events`: one event, as OpenAPI
/// 3.1 reads a stream's `schema` (the fields `event`, `data`, `id`, `retry`), with `data` a
/// JSON text whose `contentSchema` is the status or the progress.
fn describe_event_stream(doc: &mut Value) {
    let event = |name: &str, data: &str, description: &str| {
        json!({
            "type": "object",
            "description": description,
            "required": ["event", "data", "id"],
            "properties": {
                "event": {"type": "string", "const": name},
                "data": {
                    "type": "string",
                    "contentMediaType": "application/json",
                    "contentSchema": {"$ref": format!("#/components/schemas/{data}")},
                },
                "id": {
                    "type": "string",
                    "pattern": "^[0-9]+-[0-9]+-[0-9]+$",
                    "description": "ATTEMPT-POINTS-PHASE: the job's attempt, the spin points done in it and the phase (0 to 6); ATTEMPT-POINTS is read as phase 0",
                },
                "retry": {
                    "type": "integer",
                    "minimum": 0,
                    "description": "Reconnection delay [ms] (the first event)",
                },
            },
        })
    };
    let schema = json!({
        "description": "One server-sent event: `status` (a JobStatus; the first and the last event of a stream) or `progress` (a ProgressEvent; the others).",
        "oneOf": [
            event("status", "JobStatus", "The job's status"),
            event("progress", "ProgressEvent", "A spin point finished"),
        ],
    });
    if let Some(slot) = doc.pointer_mut(
        "/paths/~1v1~1analyses~1{id}~1events/get/responses/200/content/text~1event-stream/schema",
    ) {
        *slot = schema;
    }
}

/// The document as committed (the default limits; pretty JSON, trailing newline).
pub fn document() -> Result<String, serde_json::Error> {
    let mut text = serde_json::to_string_pretty(&openapi_with(&Limits::default())?)?;
    text.push('\n');
    Ok(text)
}
