//! `/v1/analyses/{id}`: status, result, input, cancel, and the list; the helpers the other
//! analysis handlers share.

use super::path::ApiPath;
use super::query::{in_range, ApiQuery, ListQuery};
use super::{blocking, shutting_down, AppState};
use crate::analysis::{AnalysisRequest, AnalysisResult};
use crate::service::auth::Client;
use crate::service::dto::{JobList, JobStatus};
use crate::service::problem::{ApiError, Problem};
use crate::service::queue::CancelOutcome;
use crate::service::store::{JobRecord, JobState, Removal};
use axum::extract::State;
use axum::http::{header, HeaderValue, StatusCode};
use axum::response::{IntoResponse, Response};
use axum::Json;
use std::sync::atomic::Ordering;
use std::time::Duration;

pub(super) fn json_response(status: StatusCode, body: String) -> Response {
    let mut resp = (status, body).into_response();
    resp.headers_mut().insert(
        header::CONTENT_TYPE,
        HeaderValue::from_static("application/json"),
    );
    resp
}

pub(super) async fn record(ctx: &AppState, id: &str) -> Result<JobRecord, ApiError> {
    let store = ctx.store.clone();
    let key = id.to_string();
    blocking(move || store.get(&key))
        .await??
        .ok_or_else(|| ApiError::not_found(format!("no analysis `{id}`")))
}

pub(super) fn job_status(ctx: &AppState, rec: &JobRecord) -> JobStatus {
    let live = ctx.pool.live(&rec.id).map(|l| l.state());
    let mut status = JobStatus::from_record(rec, live);
    if rec.state == JobState::Running {
        // Finished, its outcome not stored yet: it reads as what it ended as.
        if let Some(u) = ctx.pool.unrecorded(&rec.id) {
            status.status = u.state;
            status.error = Some(u.error);
        }
    }
    status
}

pub(super) fn location(id: &str) -> HeaderValue {
    HeaderValue::from_str(&format!("/v1/analyses/{id}"))
        .unwrap_or_else(|_| HeaderValue::from_static("/v1/analyses"))
}

/// Waits until the job leaves the queued/running states, the timeout, or shutdown.
pub(super) async fn wait_terminal(ctx: &AppState, id: &str, timeout: Duration) {
    let Some(live) = ctx.pool.live(id) else {
        if ctx.pool.is_shared() {
            // Queued in the database or running on another server: poll the store.
            let polled = poll_terminal(ctx, id);
            tokio::select! {
                _ = tokio::time::timeout(timeout, polled) => {}
                _ = shutting_down(ctx.shutdown.clone()) => {}
            }
        }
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

/// Polls a shared store until the job is finished (or gone), at the lease renewal's pace;
/// switches to this server's live channel if one of its workers claims the job.
async fn poll_terminal(ctx: &AppState, id: &str) {
    loop {
        if let Some(live) = ctx.pool.live(id) {
            let mut rx = live.subscribe();
            drop(live);
            let _ = rx.wait_for(|s| s.state.is_terminal()).await;
            return;
        }
        let store = ctx.store.clone();
        let key = id.to_string();
        match blocking(move || store.get(&key)).await {
            Ok(Ok(Some(rec))) if !rec.state.is_terminal() => {}
            _ => return,
        }
        tokio::time::sleep(crate::service::queue::RENEW_EVERY).await;
    }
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
    ApiPath(id): ApiPath<String>,
) -> Result<Json<JobStatus>, ApiError> {
    let rec = record(&ctx, &id).await?;
    Ok(Json(job_status(&ctx, &rec)))
}

/// The result of a succeeded analysis (the same JSON `boomcuf analyze` prints), or the
/// partial result of a job cancelled during its sweep (`partial` set: the spin points it had
/// finished, no critical speeds, error estimate, shapes or satellite).
#[utoipa::path(
    get,
    path = "/v1/analyses/{id}/result",
    tag = "analyses",
    params(("id" = String, Path, description = "Job id")),
    responses(
        (status = 200, description = "The result", body = AnalysisResult),
        (status = 404, description = "No such job", body = Problem, content_type = "application/problem+json"),
        (status = 409, description = "The job has not succeeded (yet): queued, running (`Retry-After` given), failed, or cancelled without a spin point finished", body = Problem, content_type = "application/problem+json"),
    )
)]
pub async fn result(
    State(ctx): State<AppState>,
    ApiPath(id): ApiPath<String>,
) -> Result<Response, ApiError> {
    let rec = record(&ctx, &id).await?;
    let cancelled = rec.state == JobState::Cancelled;
    if !cancelled {
        require_succeeded(&rec)?;
    }
    let store = ctx.store.clone();
    let text = blocking(move || store.result_json(&id)).await??;
    match text {
        Some(text) => Ok(json_response(StatusCode::OK, text)),
        // A cancelled job without a partial result: the conflict as before.
        None if cancelled => match require_succeeded(&rec) {
            Err(conflict) => Err(conflict),
            Ok(()) => Err(ApiError::internal("a cancelled job read as succeeded")),
        },
        None => Err(ApiError::internal("the stored result is missing")),
    }
}

pub(super) fn require_succeeded(rec: &JobRecord) -> Result<(), ApiError> {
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
            "the job was cancelled before it finished (a job cancelled during its sweep keeps \
             the spin points it finished: GET its result)"
                .to_string(),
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
    ApiPath(id): ApiPath<String>,
) -> Result<Response, ApiError> {
    let rec = record(&ctx, &id).await?;
    Ok(json_response(StatusCode::OK, rec.input_json))
}

/// Cancel a queued or running analysis; remove a finished one.
///
/// A queued job is cancelled at once (200). A running one stops at its next spin point:
/// the answer waits up to 2 s for that (200 with the final status), else it is 202 and the
/// job is still `running` for a moment. A cancelled job stays (with its status) until it is
/// deleted again. A finished job (succeeded, failed or cancelled) is removed with its result
/// and cached mode shapes (204); afterwards every path of it is 404. A job that is a point of
/// a trade study is not removed (409 naming the study: the study's table reads it). With
/// tokens configured, only the client (token) that submitted the job may cancel or remove it.
#[utoipa::path(
    delete,
    path = "/v1/analyses/{id}",
    tag = "analyses",
    params(("id" = String, Path, description = "Job id")),
    responses(
        (status = 200, description = "Cancelled (or it finished meanwhile: see `status`)", body = JobStatus),
        (status = 202, description = "Cancellation requested; the worker stops at its next spin point", body = JobStatus),
        (status = 204, description = "The finished job was removed, with its result and mode shapes"),
        (status = 403, description = "With tokens: the job was submitted by another client", body = Problem, content_type = "application/problem+json"),
        (status = 404, description = "No such job (or it was removed)", body = Problem, content_type = "application/problem+json"),
        (status = 409, description = "The finished job is a point of a trade study and stays (`detail` names the study)", body = Problem, content_type = "application/problem+json",
            example = json!({"type": "urn:boomcuf:problem:in-study", "title": "The analysis is part of a trade study", "status": 409,
                "detail": "job 3f2a9c41d07be5a8 is a point of study 9c1e07a2b34f5d68; it stays while the study refers to it"})),
    )
)]
pub async fn cancel(
    State(ctx): State<AppState>,
    client: Client,
    ApiPath(id): ApiPath<String>,
) -> Result<Response, ApiError> {
    let owner = record(&ctx, &id).await?.owner;
    if !client.may_cancel(&owner) {
        ctx.metrics.auth_forbidden.fetch_add(1, Ordering::Relaxed);
        tracing::warn!(job = %id, owner = %owner, "cancellation refused: another client's job");
        return Err(ApiError::new(
            StatusCode::FORBIDDEN,
            "forbidden",
            "Not this client's analysis",
            format!("job `{id}` was submitted by another client; only its owner may cancel it"),
        ));
    }
    let pool = ctx.pool.clone();
    let key = id.clone();
    let outcome = blocking(move || pool.cancel(&key)).await??;
    match outcome {
        CancelOutcome::Cancelled => {}
        CancelOutcome::Requested(live) => {
            drop(live);
            wait_terminal(&ctx, &id, Duration::from_secs(2)).await;
        }
        CancelOutcome::Remote => {
            wait_terminal(&ctx, &id, Duration::from_secs(2)).await;
        }
        CancelOutcome::NotActive => {
            let rec = record(&ctx, &id).await?;
            if rec.state.is_terminal() {
                return remove(&ctx, &id).await;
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

/// Removes a finished job (the `DELETE` of one): 204, or why not.
async fn remove(ctx: &AppState, id: &str) -> Result<Response, ApiError> {
    let store = ctx.store.clone();
    let key = id.to_string();
    match blocking(move || store.remove_finished(&key)).await?? {
        Removal::Removed => {
            ctx.metrics.removed_deleted.fetch_add(1, Ordering::Relaxed);
            tracing::info!(job = %id, "finished job removed");
            Ok(StatusCode::NO_CONTENT.into_response())
        }
        Removal::NotFound => Err(ApiError::not_found(format!("no analysis `{id}`"))),
        Removal::NotFinished => Err(ApiError::new(
            StatusCode::CONFLICT,
            "not-finished",
            "The analysis is not finished",
            format!("job `{id}` was queued again meanwhile; cancel it first"),
        )),
        Removal::InStudies(studies) => Err(ApiError::new(
            StatusCode::CONFLICT,
            "in-study",
            "The analysis is part of a trade study",
            format!(
                "job {id} is a point of study {}; it stays while the study refers to it",
                studies.join(", study ")
            ),
        )),
    }
}

/// List analyses, newest first.
#[utoipa::path(
    get,
    path = "/v1/analyses",
    tag = "analyses",
    params(ListQuery),
    responses(
        (status = 200, description = "A page of jobs", body = JobList),
        (status = 400, description = "A parameter is invalid", body = Problem, content_type = "application/problem+json"),
    )
)]
pub async fn list(
    State(ctx): State<AppState>,
    ApiQuery(q): ApiQuery<ListQuery>,
) -> Result<Json<JobList>, ApiError> {
    let states = q.states()?;
    let limit = in_range("limit", q.limit.unwrap_or(20), 1, 100)?;
    let before = q.before()?;
    let label = q.label()?.map(str::to_string);
    let store = ctx.store.clone();
    let filter = states.clone();
    let wanted = label.clone();
    let mut rows =
        blocking(move || store.list(&filter, wanted.as_deref(), before, limit + 1)).await??;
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
        if let Some(l) = &label {
            let encoded: String = form_urlencoded::byte_serialize(l.as_bytes()).collect();
            url.push_str(&format!("&label={encoded}"));
        }
        url
    });
    Ok(Json(JobList {
        items: rows.iter().map(|r| job_status(&ctx, r)).collect(),
        next_cursor,
        next,
    }))
}
