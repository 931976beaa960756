//! `POST /v1/analyses`: the body checked (size, content type, UTF-8, a JSON object), parsed,
//! validated and queued; `Prefer: wait=N`.

use super::jobs::{job_status, location, record, wait_terminal};
use super::{blocking, AppState};
use crate::analysis::{
    paper_preset, parse_request, validate, AnalysisRequest, FieldError, SOLVER_VERSION,
};
use crate::service::auth::Client;
use crate::service::canonical::canonical_json;
use crate::service::dto::JobStatus;
use crate::service::label::{label_problem, split_label};
use crate::service::problem::{ApiError, Problem};
use crate::service::queue::{SubmitError, Submitted};
use crate::service::store::{JobRecord, JobState};
use axum::body::Bytes;
use axum::extract::rejection::BytesRejection;
use axum::extract::State;
use axum::http::{header, HeaderMap, HeaderValue, StatusCode};
use axum::response::{IntoResponse, Response};
use axum::Json;
use std::sync::atomic::Ordering;
use std::time::Duration;

/// `wait=N` of a `Prefer` header (RFC 7240); other preferences are ignored.
fn prefer_wait(headers: &HeaderMap) -> Option<u64> {
    headers
        .get_all("prefer")
        .iter()
        .filter_map(|v| v.to_str().ok())
        .flat_map(|v| v.split([',', ';']))
        .filter_map(|p| {
            let (k, v) = p.split_once('=')?;
            (k.trim().eq_ignore_ascii_case("wait"))
                .then(|| v.trim().trim_matches('"').parse::<u64>().ok())
                .flatten()
        })
        .next()
}

/// Submit an analysis.
///
/// Validates the request and queues it. An identical request (the same validated input,
/// every default filled in, and the same solver version) is not recomputed: the existing job
/// is returned (unless it failed or was cancelled). With `Prefer: wait=N` the answer waits up
/// to N seconds (at most the server's `--max-wait-s`) for the job to finish; a finished,
/// succeeded job is answered with its `result` embedded.
#[utoipa::path(
    post,
    path = "/v1/analyses",
    tag = "analyses",
    request_body(
        content = AnalysisRequest,
        description = "The analysis; every field has a default that reproduces the paper (SI units, named in the field). Unknown fields are rejected.",
        content_type = "application/json",
        example = json!(paper_preset())
    ),
    params(
        ("Prefer" = Option<String>, Header, description = "`wait=N` (RFC 7240): wait up to N s for the result.", example = "wait=30")
    ),
    responses(
        (status = 202, description = "Queued; or an identical job is queued or running. Poll `Location`.", body = JobStatus,
            headers(("Location" = String, description = "The job, `/v1/analyses/{id}`")),
            example = json!({"id": "3f2a9c41d07be5a8", "label": null, "status": "queued",
                "progress": {"points_done": 0, "points_total": 21, "fraction": 0.0},
                "solver_version": "boomcuf 0.1.0", "created_at": "2025-06-01T12:00:00.000Z", "started_at": null,
                "finished_at": null, "attempts": 0, "solve_seconds": null, "error": null,
                "links": {"self": "/v1/analyses/3f2a9c41d07be5a8", "input": "/v1/analyses/3f2a9c41d07be5a8/input",
                          "events": "/v1/analyses/3f2a9c41d07be5a8/events"}})),
        (status = 200, description = "The job has finished: an identical job had, or it did within `Prefer: wait`. A succeeded job carries `result` (left out of this example: the result of `GET .../result`).", body = JobStatus,
            headers(("Location" = String, description = "The job, `/v1/analyses/{id}`"),
                    ("Preference-Applied" = String, description = "`wait=N` when the wait was honoured")),
            example = json!({"id": "3f2a9c41d07be5a8", "label": null, "status": "succeeded",
                "progress": {"points_done": 21, "points_total": 21, "fraction": 1.0, "spin_rad_s": 20.0},
                "solver_version": "boomcuf 0.1.0", "created_at": "2025-06-01T12:00:00.000Z",
                "started_at": "2025-06-01T12:00:00.012Z", "finished_at": "2025-06-01T12:00:01.210Z",
                "attempts": 1, "solve_seconds": 1.19, "error": null,
                "links": {"self": "/v1/analyses/3f2a9c41d07be5a8", "input": "/v1/analyses/3f2a9c41d07be5a8/input",
                          "events": "/v1/analyses/3f2a9c41d07be5a8/events", "result": "/v1/analyses/3f2a9c41d07be5a8/result"}})),
        (status = 400, description = "Not a valid request: malformed JSON, a wrong type, an unknown field (`errors[].pointer` names it)", body = Problem, content_type = "application/problem+json",
            example = json!({"type": "urn:boomcuf:problem:malformed-input", "title": "The request body is not a valid analysis request", "status": 400,
                "detail": "/boom/colour: unknown field `colour`, expected `length_m` or `section`",
                "errors": [{"pointer": "/boom/colour", "message": "unknown field `colour`, expected `length_m` or `section`"}]})),
        (status = 408, description = "The body did not arrive within `--body-timeout-s`", body = Problem, content_type = "application/problem+json"),
        (status = 413, description = "The body is larger than `--max-body-bytes`", body = Problem, content_type = "application/problem+json"),
        (status = 415, description = "The body is not `application/json`", body = Problem, content_type = "application/problem+json"),
        (status = 422, description = "Values out of range, or a model over the limits; each error names the field and the allowed range", body = Problem, content_type = "application/problem+json",
            example = json!({"type": "urn:boomcuf:problem:invalid-input", "title": "The request is invalid", "status": 422, "detail": "1 field is out of range",
                "errors": [{"pointer": "/model", "message": "the model would have 100800 DOFs; the limit is 60000 (lower the expansion order or the element count)"}]})),
        (status = 503, description = "The queue is full, or the service is shutting down: retry after `Retry-After` seconds", body = Problem, content_type = "application/problem+json",
            headers(("Retry-After" = u64, description = "Seconds to wait before retrying"))),
    )
)]
pub async fn submit(
    State(ctx): State<AppState>,
    client: Client,
    headers: HeaderMap,
    body: Result<Bytes, BytesRejection>,
) -> Result<Response, ApiError> {
    ctx.access.submissions.take(&client.id)?;
    let (request, label) = checked_request(&ctx, &headers, body).inspect_err(|_| {
        ctx.metrics.rejected_invalid.fetch_add(1, Ordering::Relaxed);
    })?;
    let mut rec = queue(&ctx, &request, label.clone(), client.clone()).await?;
    let applied = prefer_wait(&headers).map(|w| w.min(ctx.max_wait.as_secs()));
    if let Some(wait) = applied {
        if !rec.state.is_terminal() && wait > 0 {
            wait_terminal(&ctx, &rec.id, Duration::from_secs(wait)).await;
            rec = record(&ctx, &rec.id).await?;
        }
    }
    if let Some(response) = answer(&ctx, &rec, applied).await? {
        return Ok(response);
    }
    // The identical job found was removed (DELETE, retention) before its result was read:
    // the request is queued again, once.
    let rec = queue(&ctx, &request, label, client).await?;
    answer(&ctx, &rec, applied).await?.ok_or_else(|| {
        ApiError::internal(format!("job {} was removed while it was answered", rec.id))
    })
}

/// The body as a validated request and its label: size, content type, UTF-8, a JSON object,
/// the schema, the ranges (the label's with the request's).
fn checked_request(
    ctx: &AppState,
    headers: &HeaderMap,
    body: Result<Bytes, BytesRejection>,
) -> Result<(AnalysisRequest, Option<String>), ApiError> {
    let body = json_body(ctx, headers, body)?;
    let text = std::str::from_utf8(&body).unwrap_or_default();
    let split = split_label(text).map_err(|e| ApiError::malformed(e.pointer, e.message))?;
    let request = parse_request(split.request_json.as_deref().unwrap_or(text))
        .map_err(|e| ApiError::malformed(e.pointer, e.message))?;
    let mut errors = match validate(&request, &ctx.limits) {
        Ok(()) => Vec::new(),
        Err(errors) => errors,
    };
    if let Some(message) = split.label.as_deref().and_then(label_problem) {
        errors.insert(
            0,
            FieldError {
                pointer: "/label".to_string(),
                message,
            },
        );
    }
    if !errors.is_empty() {
        return Err(ApiError::invalid(errors));
    }
    Ok((request, split.label))
}

/// The body checked to be a UTF-8 JSON object within the size limit, sent as JSON (the
/// checks of every JSON body: analyses and studies).
pub(super) fn json_body(
    ctx: &AppState,
    headers: &HeaderMap,
    body: Result<Bytes, BytesRejection>,
) -> Result<Bytes, ApiError> {
    let body = body.map_err(|e| {
        if e.status() == StatusCode::PAYLOAD_TOO_LARGE {
            ApiError::new(
                StatusCode::PAYLOAD_TOO_LARGE,
                "body-too-large",
                "The request body is too large",
                format!("the body exceeds the limit of {} bytes", ctx.max_body_bytes),
            )
        } else if let Some(timeout) = body_timeout(&e) {
            ApiError::new(
                StatusCode::REQUEST_TIMEOUT,
                "request-timeout",
                "The request did not arrive in time",
                timeout,
            )
        } else {
            ApiError::new(
                StatusCode::BAD_REQUEST,
                "unreadable-body",
                "The request body could not be read",
                e.body_text(),
            )
        }
    })?;
    let Some(ct) = headers.get(header::CONTENT_TYPE) else {
        return Err(ApiError::new(
            StatusCode::UNSUPPORTED_MEDIA_TYPE,
            "unsupported-media-type",
            "The request body must be JSON",
            "the request has no Content-Type; send `Content-Type: application/json`",
        ));
    };
    let ct = ct.to_str().unwrap_or("").to_ascii_lowercase();
    let essence = ct.split(';').next().unwrap_or("").trim();
    if essence != "application/json" && !essence.ends_with("+json") {
        return Err(ApiError::new(
            StatusCode::UNSUPPORTED_MEDIA_TYPE,
            "unsupported-media-type",
            "The request body must be JSON",
            format!("Content-Type `{essence}` is not application/json"),
        ));
    }
    let text = std::str::from_utf8(&body)
        .map_err(|e| ApiError::malformed("/".to_string(), format!("the body is not UTF-8: {e}")))?;
    if !text.trim_start().starts_with('{') {
        return Err(ApiError::malformed(
            "/".to_string(),
            "the request must be a JSON object".to_string(),
        ));
    }
    Ok(body)
}

/// Queues the request for `client` (or finds the identical job).
async fn queue(
    ctx: &AppState,
    request: &AnalysisRequest,
    label: Option<String>,
    client: Client,
) -> Result<JobRecord, ApiError> {
    let canonical = canonical_json(request)
        .map_err(|e| ApiError::internal(format!("could not encode the request: {e}")))?;
    let points = request.spin.rates().len();
    let pool = ctx.pool.clone();
    let submitted = blocking(move || {
        pool.submit(
            &canonical,
            SOLVER_VERSION,
            points,
            &client,
            label.as_deref(),
        )
    })
    .await?;
    match submitted {
        Ok(Submitted::New(rec)) => {
            ctx.metrics.submitted.fetch_add(1, Ordering::Relaxed);
            tracing::info!(job = %rec.id, points, "job queued");
            Ok(rec)
        }
        Ok(Submitted::Existing(rec)) => {
            ctx.metrics.reused.fetch_add(1, Ordering::Relaxed);
            tracing::info!(job = %rec.id, status = rec.state.as_str(), "identical job exists");
            Ok(rec)
        }
        Err(SubmitError::Full(n)) => {
            ctx.metrics.rejected_full.fetch_add(1, Ordering::Relaxed);
            Err(ApiError::new(
                StatusCode::SERVICE_UNAVAILABLE,
                "queue-full",
                "The job queue is full",
                format!("{n} jobs are waiting (the limit); retry later"),
            )
            .retry_after(ctx.retry_after_s))
        }
        Err(SubmitError::Quota {
            client,
            queued,
            limit,
        }) => {
            ctx.metrics.rejected_quota.fetch_add(1, Ordering::Relaxed);
            Err(ApiError::new(
                StatusCode::TOO_MANY_REQUESTS,
                "quota-exceeded",
                "Too many queued jobs for this client",
                format!(
                    "client `{client}` has {queued} queued jobs, the most allowed \
                     (--max-queued-per-client {limit}); retry when one has started"
                ),
            )
            .retry_after(ctx.retry_after_s))
        }
        Err(SubmitError::ShuttingDown) => Err(ApiError::new(
            StatusCode::SERVICE_UNAVAILABLE,
            "shutting-down",
            "The service is shutting down",
            "no new jobs are taken; retry against the restarted service",
        )
        .retry_after(ctx.retry_after_s)),
        Err(SubmitError::Store(e)) => Err(e.into()),
    }
}

/// `200` with the finished job (and its result when it succeeded) or `202` with the queued
/// or running one; `Location`, and `Preference-Applied` when a wait was honoured. `None`
/// when the succeeded job is gone from the store (removed since it was found).
async fn answer(
    ctx: &AppState,
    rec: &JobRecord,
    applied: Option<u64>,
) -> Result<Option<Response>, ApiError> {
    let mut status = job_status(ctx, rec);
    if rec.state == JobState::Succeeded {
        let store = ctx.store.clone();
        let id = rec.id.clone();
        let text = blocking(move || store.result_json(&id)).await??;
        let Some(text) = text else {
            let store = ctx.store.clone();
            let id = rec.id.clone();
            if blocking(move || store.get(&id)).await??.is_none() {
                return Ok(None);
            }
            // A 200 for a succeeded job carries its result; one that cannot be read is an
            // error, not a 200 without it.
            return Err(ApiError::internal(format!(
                "job {} succeeded but its result is not in the store",
                rec.id
            )));
        };
        status.result = Some(serde_json::from_str(&text).map_err(|e| {
            ApiError::internal(format!(
                "the stored result of job {} does not parse: {e}",
                rec.id
            ))
        })?);
    }
    let code = if rec.state.is_terminal() {
        StatusCode::OK
    } else {
        StatusCode::ACCEPTED
    };
    let mut resp = (code, Json(status)).into_response();
    resp.headers_mut()
        .insert(header::LOCATION, location(&rec.id));
    if let Some(w) = applied {
        if let Ok(v) = HeaderValue::from_str(&format!("wait={w}")) {
            resp.headers_mut().insert("preference-applied", v);
        }
    }
    Ok(Some(resp))
}

/// The connection guard's body timeout, if that is why the body could not be read
/// (`wire::BODY_TIMEOUT_MESSAGE`, an I/O error somewhere in the rejection's sources).
fn body_timeout(e: &BytesRejection) -> Option<String> {
    let mut source: Option<&(dyn std::error::Error + 'static)> = Some(e);
    while let Some(err) = source {
        if let Some(io) = err.downcast_ref::<std::io::Error>() {
            let text = io.to_string();
            if text.starts_with(crate::service::wire::BODY_TIMEOUT_MESSAGE) {
                return Some(text);
            }
        }
        source = err.source();
    }
    None
}
