//! `GET /v1/analyses/{id}/modal-model`: the satellite of a succeeded analysis as
//! hybrid-coordinate modal data for attitude simulators (`crate::analysis::modal`), computed on
//! a blocking thread from the stored request (not cached: the CubeSat takes about a second).

use super::jobs::{record, require_succeeded};
use super::path::ApiPath;
use super::query::{ApiQuery, ModalModelQuery};
use super::{blocking, AppState};
use crate::analysis::modal::{modal_model_of, ModalError, ModalModel};
use crate::analysis::{AnalysisRequest, RunSettings};
use crate::export::flex42::flex_file_42;
use crate::service::problem::{ApiError, Problem, ProblemField};
use axum::extract::State;
use axum::http::{header, HeaderValue, StatusCode};
use axum::response::{IntoResponse, Response};
use axum::Json;

/// The satellite's modal model for attitude simulators (hybrid coordinates).
///
/// Per boom its clamped (hub-fixed) modes at the spin rate `spin` (real, unit modal mass),
/// each with its frequency, damping ratio, modal mass, the participation factors of the hub's
/// translations and rotations about the satellite's centre of mass (satellite frame), the
/// Coriolis and centrifugal couplings and the tip's mode shape; per boom the modal Coriolis,
/// centrifugal and elastic matrices; the rigid satellite's 6x6 mass, Coriolis and centrifugal
/// matrices about its centre of mass (docs/satellite.md section 13). `spin` is any rate in
/// [0, 1e4] rad/s (default: the analysis' first spin rate), `modes` the modes kept per boom
/// (default: all of the component basis). `format=42`: the same model as a flexible-body input
/// file of NASA Goddard's 42 simulator (`text/plain`; docs/satellite.md section 13 says what it
/// holds and what not).
#[utoipa::path(
    get,
    path = "/v1/analyses/{id}/modal-model",
    tag = "analyses",
    params(("id" = String, Path, description = "Job id"), ModalModelQuery),
    responses(
        (status = 200, description = "The modal model: JSON, or with `format=42` the 42 simulator's flexible-body file", content(
            (ModalModel = "application/json"),
            (String = "text/plain"))),
        (status = 400, description = "A parameter does not parse (`errors[].pointer` names it)", body = Problem, content_type = "application/problem+json"),
        (status = 404, description = "No such job, or the analysis has no satellite", body = Problem, content_type = "application/problem+json"),
        (status = 409, description = "The job has not succeeded", body = Problem, content_type = "application/problem+json"),
        (status = 422, description = "A parameter is out of range (`/query/spin`: 0 to 1e4 rad/s; `/query/modes`: 1 to 200; `/query/format`: `json` or `42`; with `format=42` a divergent mode names `/query/spin`), or the solver could not compute the model", body = Problem, content_type = "application/problem+json"),
    )
)]
pub async fn modal_model(
    State(ctx): State<AppState>,
    ApiPath(id): ApiPath<String>,
    ApiQuery(q): ApiQuery<ModalModelQuery>,
) -> Result<Response, ApiError> {
    let as_42 = match q.format.as_deref().unwrap_or("json") {
        "json" => false,
        "42" => true,
        other => {
            return Err(out_of_range(
                "format",
                format!("`{other}` is not a modal-model format (allowed: json, 42)"),
            ))
        }
    };
    let rec = record(&ctx, &id).await?;
    require_succeeded(&rec)?;
    let request: AnalysisRequest = serde_json::from_str(&rec.input_json)
        .map_err(|e| ApiError::internal(format!("the stored input no longer parses: {e}")))?;
    if request.satellite.is_none() {
        return Err(ApiError::new(
            StatusCode::NOT_FOUND,
            "no-satellite",
            "This analysis has no satellite",
            "the request had no `satellite`: a modal model needs a hub",
        ));
    }
    let spin = q
        .spin
        .unwrap_or_else(|| request.spin.rates().first().copied().unwrap_or(0.0));
    let modes = q.modes;
    // Single-threaded, as the service's workers are.
    let out =
        blocking(move || modal_model_of(&request, spin, modes, &RunSettings::default())).await?;
    match out {
        Ok(model) if as_42 => {
            let text = flex_file_42(&model).map_err(|e| out_of_range("spin", e.to_string()))?;
            let mut resp = (StatusCode::OK, text).into_response();
            let headers = resp.headers_mut();
            headers.insert(header::CONTENT_TYPE, HeaderValue::from_static(TEXT));
            if let Ok(v) = HeaderValue::from_str(&format!(
                "attachment; filename=\"flex-satellite-spin-{spin}rad_s.txt\""
            )) {
                headers.insert(header::CONTENT_DISPOSITION, v);
            }
            Ok(resp)
        }
        Ok(model) => Ok(Json(model).into_response()),
        Err(ModalError::Field(f)) => Err(out_of_range(&f.pointer, f.message)),
        Err(ModalError::NoSatellite(m)) => Err(ApiError::new(
            StatusCode::NOT_FOUND,
            "no-satellite",
            "This analysis has no satellite",
            m,
        )),
        Err(ModalError::Run(e)) => Err(ApiError::new(
            StatusCode::UNPROCESSABLE_ENTITY,
            "solver-failed",
            "The modal model could not be computed",
            format!("at {spin} rad/s: {e}"),
        )),
    }
}

/// The media type of the 42 file.
const TEXT: &str = "text/plain; charset=utf-8";

/// `422` naming `/query/NAME` with what it allows.
fn out_of_range(name: &str, message: String) -> ApiError {
    ApiError::new(
        StatusCode::UNPROCESSABLE_ENTITY,
        "invalid-parameter",
        "A parameter is out of range",
        format!("query parameter `{name}`: {message}"),
    )
    .with_errors(vec![ProblemField {
        pointer: format!("/query/{name}"),
        message,
    }])
}
