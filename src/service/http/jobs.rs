//! `/v1/analyses`: submit, status, result, input, mode shapes, events, cancel, list.

use super::{blocking, shutting_down, AppState};
use crate::analysis::request::ModeShapeOutput;
use crate::analysis::result::ModeShapeSet;
use crate::analysis::{
    mode_shapes_at, paper_preset, parse_request, validate, AnalysisRequest, AnalysisResult,
    SOLVER_VERSION,
};
use crate::service::canonical::canonical_json;
use crate::service::dto::{JobList, JobStatus, ProgressEvent};
use crate::service::problem::{ApiError, Problem, ProblemField};
use crate::service::queue::{CancelOutcome, LiveState, SubmitError, Submitted};
use crate::service::store::{JobRecord, JobState};
use axum::body::Bytes;
use axum::extract::rejection::BytesRejection;
use axum::extract::{Path, Query, State};
use axum::http::{header, HeaderMap, HeaderValue, StatusCode};
use axum::response::sse::{Event, KeepAlive, Sse};
use axum::response::{IntoResponse, Response};
use axum::Json;
use futures_util::stream::{self, Stream, StreamExt};
use std::collections::HashMap;
use std::convert::Infallible;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::Ordering;
use std::time::Duration;
use tokio_stream::wrappers::WatchStream;

fn json_response(status: StatusCode, body: String) -> Response {
    let mut resp = (status, body).into_response();
    resp.headers_mut().insert(
        header::CONTENT_TYPE,
        HeaderValue::from_static("application/json"),
    );
    resp
}

async fn record(ctx: &AppState, id: &str) -> Result<JobRecord, ApiError> {
    let store = ctx.store.clone();
    let key = id.to_string();
    blocking(move || store.get(&key))
        .await??
        .ok_or_else(|| ApiError::not_found(format!("no analysis `{id}`")))
}

fn job_status(ctx: &AppState, rec: &JobRecord) -> JobStatus {
    let live = ctx.pool.live(&rec.id).map(|l| l.state());
    JobStatus::from_record(rec, live)
}

fn location(id: &str) -> HeaderValue {
    HeaderValue::from_str(&format!("/v1/analyses/{id}"))
        .unwrap_or_else(|_| HeaderValue::from_static("/v1/analyses"))
}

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

/// Waits until the job leaves the queued/running states, the timeout, or shutdown.
async fn wait_terminal(ctx: &AppState, id: &str, timeout: Duration) {
    let Some(live) = ctx.pool.live(id) else {
        return;
    };
    let mut rx = live.subscribe();
    drop(live);
    let finished = async move {
        let _ = rx.wait_for(|s| s.state.is_terminal()).await;
    };
    tokio::select! {
        _ = tokio::time::timeout(timeout, finished) => {}
        _ = shutting_down(ctx.shutdown.clone()) => {}
    }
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
            headers(("Location" = String, description = "The job, `/v1/analyses/{id}`"))),
        (status = 200, description = "The job has finished: an identical job had, or it did within `Prefer: wait`. A succeeded job carries `result`.", body = JobStatus,
            headers(("Location" = String, description = "The job, `/v1/analyses/{id}`"),
                    ("Preference-Applied" = String, description = "`wait=N` when the wait was honoured"))),
        (status = 400, description = "Not a valid request: malformed JSON, a wrong type, an unknown field (`errors[].pointer` names it)", body = Problem, content_type = "application/problem+json",
            example = json!({"type": "urn:boomcuf:problem:malformed-input", "title": "The request body is not a valid analysis request", "status": 400,
                "detail": "/boom/colour: unknown field `colour`, expected `length_m` or `section`",
                "errors": [{"pointer": "/boom/colour", "message": "unknown field `colour`, expected `length_m` or `section`"}]})),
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
    headers: HeaderMap,
    body: Result<Bytes, BytesRejection>,
) -> Result<Response, ApiError> {
    let reject = |e: ApiError| {
        ctx.metrics.rejected_invalid.fetch_add(1, Ordering::Relaxed);
        e
    };
    let body = body.map_err(|e| {
        if e.status() == StatusCode::PAYLOAD_TOO_LARGE {
            reject(ApiError::new(
                StatusCode::PAYLOAD_TOO_LARGE,
                "body-too-large",
                "The request body is too large",
                format!("the body exceeds the limit of {} bytes", ctx.max_body_bytes),
            ))
        } else {
            reject(ApiError::new(
                StatusCode::BAD_REQUEST,
                "unreadable-body",
                "The request body could not be read",
                e.body_text(),
            ))
        }
    })?;
    if let Some(ct) = headers.get(header::CONTENT_TYPE) {
        let ct = ct.to_str().unwrap_or("").to_ascii_lowercase();
        let essence = ct.split(';').next().unwrap_or("").trim();
        if essence != "application/json" && !essence.ends_with("+json") {
            return Err(reject(ApiError::new(
                StatusCode::UNSUPPORTED_MEDIA_TYPE,
                "unsupported-media-type",
                "The request body must be JSON",
                format!("Content-Type `{essence}` is not application/json"),
            )));
        }
    }
    let text = std::str::from_utf8(&body).map_err(|e| {
        reject(ApiError::malformed(
            "/".to_string(),
            format!("the body is not UTF-8: {e}"),
        ))
    })?;
    if !text.trim_start().starts_with('{') {
        return Err(reject(ApiError::malformed(
            "/".to_string(),
            "the request must be a JSON object".to_string(),
        )));
    }
    let request =
        parse_request(text).map_err(|e| reject(ApiError::malformed(e.pointer, e.message)))?;
    validate(&request, &ctx.limits).map_err(|errors| {
        reject(ApiError::invalid(
            errors
                .into_iter()
                .map(|e| ProblemField {
                    pointer: e.pointer,
                    message: e.message,
                })
                .collect(),
        ))
    })?;
    let canonical = canonical_json(&request)
        .map_err(|e| ApiError::internal(format!("could not encode the request: {e}")))?;
    let points = request.spin.rates().len();
    let pool = ctx.pool.clone();
    let submitted = blocking(move || pool.submit(&canonical, SOLVER_VERSION, points)).await?;
    let rec = match submitted {
        Ok(Submitted::New(rec)) => {
            ctx.metrics.submitted.fetch_add(1, Ordering::Relaxed);
            tracing::info!(job = %rec.id, points, "job queued");
            rec
        }
        Ok(Submitted::Existing(rec)) => {
            ctx.metrics.reused.fetch_add(1, Ordering::Relaxed);
            tracing::info!(job = %rec.id, status = rec.state.as_str(), "identical job exists");
            rec
        }
        Err(SubmitError::Full(n)) => {
            ctx.metrics.rejected_full.fetch_add(1, Ordering::Relaxed);
            return Err(ApiError::new(
                StatusCode::SERVICE_UNAVAILABLE,
                "queue-full",
                "The job queue is full",
                format!("{n} jobs are waiting (the limit); retry later"),
            )
            .retry_after(ctx.retry_after_s));
        }
        Err(SubmitError::ShuttingDown) => {
            return Err(ApiError::new(
                StatusCode::SERVICE_UNAVAILABLE,
                "shutting-down",
                "The service is shutting down",
                "no new jobs are taken; retry against the restarted service",
            )
            .retry_after(ctx.retry_after_s))
        }
        Err(SubmitError::Store(e)) => return Err(e.into()),
    };
    let mut applied = None;
    let mut rec = rec;
    if let Some(wait) = prefer_wait(&headers) {
        let wait = wait.min(ctx.max_wait.as_secs());
        applied = Some(wait);
        if !rec.state.is_terminal() && wait > 0 {
            wait_terminal(&ctx, &rec.id, Duration::from_secs(wait)).await;
            rec = record(&ctx, &rec.id).await?;
        }
    }
    let mut status = job_status(&ctx, &rec);
    if rec.state == JobState::Succeeded {
        let store = ctx.store.clone();
        let id = rec.id.clone();
        if let Some(text) = blocking(move || store.result_json(&id)).await?? {
            status.result = serde_json::from_str(&text).ok();
        }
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
    Ok(resp)
}

/// Status of an analysis: `queued`, `running` (with progress), `succeeded`, `failed`
/// (with the error) or `cancelled`.
#[utoipa::path(
    get,
    path = "/v1/analyses/{id}",
    tag = "analyses",
    params(("id" = String, Path, description = "Job id")),
    responses(
        (status = 200, description = "The job", body = JobStatus),
        (status = 404, description = "No such job", body = Problem, content_type = "application/problem+json"),
    )
)]
pub async fn status(
    State(ctx): State<AppState>,
    Path(id): Path<String>,
) -> Result<Json<JobStatus>, ApiError> {
    let rec = record(&ctx, &id).await?;
    Ok(Json(job_status(&ctx, &rec)))
}

/// The result of a succeeded analysis (the same JSON `boomcuf analyze` prints).
#[utoipa::path(
    get,
    path = "/v1/analyses/{id}/result",
    tag = "analyses",
    params(("id" = String, Path, description = "Job id")),
    responses(
        (status = 200, description = "The result", body = AnalysisResult),
        (status = 404, description = "No such job", body = Problem, content_type = "application/problem+json"),
        (status = 409, description = "The job has not succeeded (yet): queued, running (`Retry-After` given), failed or cancelled", body = Problem, content_type = "application/problem+json"),
    )
)]
pub async fn result(
    State(ctx): State<AppState>,
    Path(id): Path<String>,
) -> Result<Response, ApiError> {
    let rec = record(&ctx, &id).await?;
    require_succeeded(&rec)?;
    let store = ctx.store.clone();
    let text = blocking(move || store.result_json(&id))
        .await??
        .ok_or_else(|| ApiError::internal("the stored result is missing"))?;
    Ok(json_response(StatusCode::OK, text))
}

fn require_succeeded(rec: &JobRecord) -> Result<(), ApiError> {
    let conflict = |kind: &str, title: &str, detail: String| {
        ApiError::new(StatusCode::CONFLICT, kind, title, detail)
    };
    match rec.state {
        JobState::Succeeded => Ok(()),
        JobState::Queued | JobState::Running => Err(conflict(
            "not-finished",
            "The analysis has not finished",
            format!(
                "the job is {} ({} of {} spin points done)",
                rec.state.as_str(),
                rec.points_done,
                rec.points_total
            ),
        )
        .retry_after(2)),
        JobState::Failed => Err(conflict(
            "job-failed",
            "The analysis failed",
            rec.error
                .as_ref()
                .map(|e| format!("{}: {}", e.kind, e.message))
                .unwrap_or_else(|| "no error was recorded".to_string()),
        )),
        JobState::Cancelled => Err(conflict(
            "job-cancelled",
            "The analysis was cancelled",
            "the job was cancelled before it finished".to_string(),
        )),
    }
}

/// The validated request of an analysis, every default filled in.
#[utoipa::path(
    get,
    path = "/v1/analyses/{id}/input",
    tag = "analyses",
    params(("id" = String, Path, description = "Job id")),
    responses(
        (status = 200, description = "The request as computed", body = AnalysisRequest),
        (status = 404, description = "No such job", body = Problem, content_type = "application/problem+json"),
    )
)]
pub async fn input(
    State(ctx): State<AppState>,
    Path(id): Path<String>,
) -> Result<Response, ApiError> {
    let rec = record(&ctx, &id).await?;
    Ok(json_response(StatusCode::OK, rec.input_json))
}

fn parse_usize_param(
    q: &HashMap<String, String>,
    name: &str,
    default: usize,
    lo: usize,
    hi: usize,
) -> Result<usize, ApiError> {
    match q.get(name) {
        None => Ok(default),
        Some(v) => match v.trim().parse::<usize>() {
            Ok(n) if (lo..=hi).contains(&n) => Ok(n),
            Ok(n) => Err(ApiError::bad_parameter(
                "query",
                name,
                format!("{n} is out of range: allowed {lo}..={hi}"),
            )),
            Err(_) => Err(ApiError::bad_parameter(
                "query",
                name,
                format!("`{v}` is not a whole number (allowed {lo}..={hi})"),
            )),
        },
    }
}

/// Mode-shape mesh of mode `k` at a spin rate of the sweep.
///
/// The spin rate taken is the sweep point nearest to `spin` (default: the first point);
/// the answer's `spin_rad_s` says which. One solve at that rate, on a worker thread; the
/// meshes are kept, so later calls for the same rate and resolution are immediate.
#[utoipa::path(
    get,
    path = "/v1/analyses/{id}/modes/{k}",
    tag = "analyses",
    params(
        ("id" = String, Path, description = "Job id"),
        ("k" = usize, Path, description = "Mode number, 1-based, ascending frequency (`spin_points[].modes[].index`)"),
        ("spin" = Option<f64>, Query, description = "Spin rate [rad/s]; the nearest sweep point is used. Default: the first."),
        ("stations" = Option<usize>, Query, description = "Stations along the boom, 2..=1001 (default 41)"),
        ("points" = Option<usize>, Query, description = "Points across the section, 2..=201 (default 13)"),
    ),
    responses(
        (status = 200, description = "The mesh and mode k on it (`modes` has one entry)", body = ModeShapeSet),
        (status = 400, description = "A parameter is invalid", body = Problem, content_type = "application/problem+json"),
        (status = 404, description = "No such job, or no mode k", body = Problem, content_type = "application/problem+json"),
        (status = 409, description = "The job has not succeeded", body = Problem, content_type = "application/problem+json"),
        (status = 422, description = "The solver could not compute the mode shapes", body = Problem, content_type = "application/problem+json"),
    )
)]
pub async fn mode_shape(
    State(ctx): State<AppState>,
    Path((id, k)): Path<(String, String)>,
    Query(q): Query<HashMap<String, String>>,
) -> Result<Response, ApiError> {
    let rec = record(&ctx, &id).await?;
    require_succeeded(&rec)?;
    let request: AnalysisRequest = serde_json::from_str(&rec.input_json)
        .map_err(|e| ApiError::internal(format!("the stored input no longer parses: {e}")))?;
    let modes = request.output.modes;
    let k: usize = match k.trim().parse::<usize>() {
        Ok(k) if (1..=modes).contains(&k) => k,
        _ => {
            return Err(ApiError::new(
                StatusCode::NOT_FOUND,
                "no-such-mode",
                "No such mode",
                format!("mode `{k}`: this analysis has modes 1..={modes}"),
            )
            .with_errors(vec![ProblemField {
                pointer: "/path/k".to_string(),
                message: format!("allowed 1..={modes}"),
            }]))
        }
    };
    let rates = request.spin.rates();
    let spin = match q.get("spin") {
        None => rates.first().copied().unwrap_or(0.0),
        Some(v) => {
            let want = v
                .trim()
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| {
                    ApiError::bad_parameter(
                        "query",
                        "spin",
                        format!("`{v}` is not a finite number [rad/s]"),
                    )
                })?;
            rates
                .iter()
                .copied()
                .min_by(|a, b| (a - want).abs().total_cmp(&(b - want).abs()))
                .unwrap_or(0.0)
        }
    };
    let stations = parse_usize_param(&q, "stations", 41, 2, 1001)?;
    let points = parse_usize_param(&q, "points", 13, 2, 201)?;
    for name in q.keys() {
        if !["spin", "stations", "points"].contains(&name.as_str()) {
            return Err(ApiError::bad_parameter(
                "query",
                name,
                "unknown parameter (allowed: spin, stations, points)".to_string(),
            ));
        }
    }
    let store = ctx.store.clone();
    let key = id.clone();
    let cached = blocking(move || store.cached_shapes(&key, spin, stations, points)).await??;
    let set: ModeShapeSet = match cached.and_then(|t| serde_json::from_str(&t).ok()) {
        Some(set) => set,
        None => {
            let _permit = ctx
                .shape_permits
                .acquire()
                .await
                .map_err(|_| ApiError::internal("the mode-shape workers are gone"))?;
            let output = ModeShapeOutput {
                spins_rad_s: vec![spin],
                stations_along_boom: stations,
                points_across_section: points,
            };
            let run = ctx.run;
            let computed = blocking(move || {
                catch_unwind(AssertUnwindSafe(|| {
                    mode_shapes_at(&request, spin, &output, &run)
                }))
            })
            .await?;
            let set = match computed {
                Ok(Ok(set)) => set,
                Ok(Err(e)) => {
                    return Err(ApiError::new(
                        StatusCode::UNPROCESSABLE_ENTITY,
                        "solver-failed",
                        "The mode shapes could not be computed",
                        format!("at {spin} rad/s: {e}"),
                    ))
                }
                Err(_) => {
                    return Err(ApiError::internal(
                        "the solver stopped unexpectedly computing the mode shapes",
                    ))
                }
            };
            if let Ok(text) = serde_json::to_string(&set) {
                let store = ctx.store.clone();
                let key = id.clone();
                let stored =
                    blocking(move || store.cache_shapes(&key, spin, stations, points, &text))
                        .await?;
                if let Err(e) = stored {
                    tracing::warn!(error = %e, "could not cache mode shapes");
                }
            }
            set
        }
    };
    let ModeShapeSet {
        spin_rad_s,
        mesh,
        modes,
    } = set;
    let mode = modes.into_iter().find(|m| m.index == k).ok_or_else(|| {
        ApiError::new(
            StatusCode::NOT_FOUND,
            "no-such-mode",
            "No such mode",
            format!("the solver returned no mode {k} at {spin} rad/s"),
        )
    })?;
    Ok(Json(ModeShapeSet {
        spin_rad_s,
        mesh,
        modes: vec![mode],
    })
    .into_response())
}

/// Server-sent events of an analysis: a `status` event (the job) first, then `progress`
/// events as spin points finish, then a final `status` event; the stream then ends.
#[utoipa::path(
    get,
    path = "/v1/analyses/{id}/events",
    tag = "analyses",
    params(("id" = String, Path, description = "Job id")),
    responses(
        (status = 200, description = "`text/event-stream`: `event: status` (data: a JobStatus), `event: progress` (data: a ProgressEvent), ..., `event: status` (final)", content_type = "text/event-stream", body = ProgressEvent),
        (status = 404, description = "No such job", body = Problem, content_type = "application/problem+json"),
    )
)]
pub async fn events(
    State(ctx): State<AppState>,
    Path(id): Path<String>,
) -> Result<Sse<impl Stream<Item = Result<Event, Infallible>>>, ApiError> {
    // Subscribe before reading the store, so no transition is missed in between.
    let live = ctx.pool.live(&id);
    let rx = live.as_ref().map(|l| l.subscribe());
    drop(live);
    let rec = record(&ctx, &id).await?;
    let first = status_event(&job_status(&ctx, &rec));
    let terminal = rec.state.is_terminal();
    let progress = match (rx, terminal) {
        (Some(rx), false) => WatchStream::new(rx)
            .take_while(|s: &LiveState| {
                let go = !s.state.is_terminal();
                async move { go }
            })
            .map(|s| {
                let ev = ProgressEvent {
                    status: s.state,
                    points_done: s.points_done,
                    points_total: s.points_total,
                    spin_rad_s: s.spin_rad_s,
                };
                Ok(Event::default()
                    .event("progress")
                    .json_data(&ev)
                    .unwrap_or_else(|_| Event::default().event("progress")))
            })
            .boxed(),
        _ => stream::empty().boxed(),
    };
    let last = {
        let ctx = ctx.clone();
        let id = id.clone();
        stream::once(async move {
            match (terminal, record(&ctx, &id).await) {
                (true, _) => None,
                (false, Ok(rec)) => Some(Ok(status_event(&job_status(&ctx, &rec)))),
                (false, Err(_)) => None,
            }
        })
        .filter_map(|e| async move { e })
    };
    let stream = stream::once(async move { Ok(first) })
        .chain(progress)
        .chain(last)
        .take_until(shutting_down(ctx.shutdown.clone()));
    Ok(Sse::new(stream).keep_alive(KeepAlive::default()))
}

fn status_event(status: &JobStatus) -> Event {
    Event::default()
        .event("status")
        .json_data(status)
        .unwrap_or_else(|_| Event::default().event("status"))
}

/// Cancel a queued or running analysis.
///
/// A queued job is cancelled at once (200). A running one stops at its next spin point:
/// the answer waits up to 2 s for that (200 with the final status), else it is 202 and the
/// job is still `running` for a moment.
#[utoipa::path(
    delete,
    path = "/v1/analyses/{id}",
    tag = "analyses",
    params(("id" = String, Path, description = "Job id")),
    responses(
        (status = 200, description = "Cancelled (or it finished meanwhile: see `status`)", body = JobStatus),
        (status = 202, description = "Cancellation requested; the worker stops at its next spin point", body = JobStatus),
        (status = 404, description = "No such job", body = Problem, content_type = "application/problem+json"),
        (status = 409, description = "The job had already finished", body = Problem, content_type = "application/problem+json"),
    )
)]
pub async fn cancel(
    State(ctx): State<AppState>,
    Path(id): Path<String>,
) -> Result<Response, ApiError> {
    let pool = ctx.pool.clone();
    let key = id.clone();
    let outcome = blocking(move || pool.cancel(&key)).await??;
    match outcome {
        CancelOutcome::Cancelled => {}
        CancelOutcome::Requested(live) => {
            drop(live);
            wait_terminal(&ctx, &id, Duration::from_secs(2)).await;
        }
        CancelOutcome::NotActive => {
            let rec = record(&ctx, &id).await?;
            if rec.state.is_terminal() {
                return Err(ApiError::new(
                    StatusCode::CONFLICT,
                    "already-finished",
                    "The analysis has already finished",
                    format!("the job is {}", rec.state.as_str()),
                ));
            }
        }
    }
    let rec = record(&ctx, &id).await?;
    let code = if rec.state.is_terminal() {
        StatusCode::OK
    } else {
        StatusCode::ACCEPTED
    };
    Ok((code, Json(job_status(&ctx, &rec))).into_response())
}

/// List analyses, newest first.
#[utoipa::path(
    get,
    path = "/v1/analyses",
    tag = "analyses",
    params(
        ("status" = Option<String>, Query, description = "Only these statuses, comma-separated (e.g. `queued,running`)"),
        ("limit" = Option<usize>, Query, description = "Page size, 1..=100 (default 20)"),
        ("cursor" = Option<String>, Query, description = "`next_cursor` of the previous page"),
    ),
    responses(
        (status = 200, description = "A page of jobs", body = JobList),
        (status = 400, description = "A parameter is invalid", body = Problem, content_type = "application/problem+json"),
    )
)]
pub async fn list(
    State(ctx): State<AppState>,
    Query(q): Query<HashMap<String, String>>,
) -> Result<Json<JobList>, ApiError> {
    for name in q.keys() {
        if !["status", "limit", "cursor"].contains(&name.as_str()) {
            return Err(ApiError::bad_parameter(
                "query",
                name,
                "unknown parameter (allowed: status, limit, cursor)".to_string(),
            ));
        }
    }
    let mut states = Vec::new();
    if let Some(s) = q.get("status") {
        for part in s.split(',').map(str::trim).filter(|p| !p.is_empty()) {
            let st = JobState::parse(part).ok_or_else(|| {
                ApiError::bad_parameter(
                    "query",
                    "status",
                    format!(
                        "`{part}` is not a status (allowed: queued, running, succeeded, failed, cancelled)"
                    ),
                )
            })?;
            if !states.contains(&st) {
                states.push(st);
            }
        }
    }
    let limit = parse_usize_param(&q, "limit", 20, 1, 100)?;
    let before = match q.get("cursor") {
        None => None,
        Some(c) => Some(
            c.trim()
                .parse::<i64>()
                .ok()
                .filter(|n| *n > 0)
                .ok_or_else(|| {
                    ApiError::bad_parameter(
                        "query",
                        "cursor",
                        format!("`{c}` is not a cursor returned by this API"),
                    )
                })?,
        ),
    };
    let store = ctx.store.clone();
    let filter = states.clone();
    let mut rows = blocking(move || store.list(&filter, before, limit + 1)).await??;
    let next_cursor = if rows.len() > limit {
        rows.truncate(limit);
        rows.last().map(|r| r.seq.to_string())
    } else {
        None
    };
    let next = next_cursor.as_ref().map(|c| {
        let mut url = format!("/v1/analyses?limit={limit}&cursor={c}");
        if !states.is_empty() {
            let names: Vec<&str> = states.iter().map(|s| s.as_str()).collect();
            url.push_str(&format!("&status={}", names.join(",")));
        }
        url
    });
    Ok(Json(JobList {
        items: rows.iter().map(|r| job_status(&ctx, r)).collect(),
        next_cursor,
        next,
    }))
}
