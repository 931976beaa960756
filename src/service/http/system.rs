//! Presets, health, readiness, metrics, fallbacks.

use super::path::ApiPath;
use super::{blocking, AppState};
use crate::analysis::{AnalysisRequest, SOLVER_VERSION};
use crate::service::dto::{Health, PresetInfo, Readiness};
use crate::service::metrics::Snapshot;
use crate::service::problem::{ApiError, Problem};
use axum::extract::State;
use axum::http::{header, HeaderValue, StatusCode, Uri};
use axum::response::{IntoResponse, Response};
use axum::Json;

/// The presets offered: name, description, request (`analysis::presets`, as the command line).
pub fn presets_list() -> Vec<(&'static str, &'static str, AnalysisRequest)> {
    crate::analysis::presets()
}

/// Ready-made requests.
#[utoipa::path(
    get,
    path = "/v1/presets",
    tag = "presets",
    responses((status = 200, description = "The presets", body = Vec<PresetInfo>))
)]
pub async fn presets() -> Json<Vec<PresetInfo>> {
    Json(
        presets_list()
            .into_iter()
            .map(|(name, description, _)| PresetInfo {
                name: name.to_string(),
                description: description.to_string(),
                href: format!("/v1/presets/{name}"),
            })
            .collect(),
    )
}

/// One preset: a complete request, every field explicit, ready to `POST /v1/analyses`.
#[utoipa::path(
    get,
    path = "/v1/presets/{name}",
    tag = "presets",
    params(("name" = String, Path, description = "Preset name, e.g. `paper`")),
    responses(
        (status = 200, description = "The request", body = AnalysisRequest),
        (status = 404, description = "No such preset", body = Problem, content_type = "application/problem+json"),
    )
)]
pub async fn preset(ApiPath(name): ApiPath<String>) -> Result<Json<AnalysisRequest>, ApiError> {
    presets_list()
        .into_iter()
        .find(|(n, _, _)| *n == name)
        .map(|(_, _, r)| Json(r))
        .ok_or_else(|| {
            let names: Vec<&str> = presets_list().iter().map(|(n, _, _)| *n).collect();
            ApiError::not_found(format!(
                "no preset `{name}` (available: {})",
                names.join(", ")
            ))
        })
}

/// Liveness: the process answers.
#[utoipa::path(
    get,
    path = "/healthz",
    tag = "operations",
    responses((status = 200, description = "Alive", body = Health))
)]
pub async fn healthz() -> Json<Health> {
    Json(Health {
        status: "ok".to_string(),
        solver_version: SOLVER_VERSION.to_string(),
    })
}

/// The store's health (file still the one opened, writable); the error names the path.
pub(super) async fn store_health(ctx: &AppState) -> Result<(), String> {
    let store = ctx.store.clone();
    match blocking(move || store.health()).await {
        Ok(Ok(())) => Ok(()),
        Ok(Err(e)) => Err(e.to_string()),
        Err(e) => Err(e.problem.detail),
    }
}

/// Readiness: the store is the file opened and writable, every worker thread is alive, jobs
/// are taken (not shutting down) and the queue has room.
#[utoipa::path(
    get,
    path = "/readyz",
    tag = "operations",
    responses(
        (status = 200, description = "Ready", body = Readiness),
        (status = 503, description = "Not ready: `reasons` says why (`store_unavailable` with `store_error` naming the file, `workers_lost`, `shutting_down`, `queue_full`)", body = Readiness),
    )
)]
pub async fn readyz(State(ctx): State<AppState>) -> Response {
    let store_error = store_health(&ctx).await.err();
    if let Some(e) = &store_error {
        tracing::warn!(error = %e, "not ready: the store is unavailable");
    }
    let pool = &ctx.pool;
    let shutting_down = pool.is_closed() || *ctx.shutdown.borrow();
    let (workers, alive) = (pool.workers(), pool.alive_workers());
    let (depth, capacity) = (pool.queue_depth(), pool.capacity());
    let reasons: Vec<String> = [
        (store_error.is_some(), "store_unavailable"),
        (workers == 0 || alive < workers, "workers_lost"),
        (shutting_down, "shutting_down"),
        (depth >= capacity, "queue_full"),
    ]
    .into_iter()
    .filter(|(hit, _)| *hit)
    .map(|(_, why)| why.to_string())
    .collect();
    let ready = reasons.is_empty();
    let r = Readiness {
        status: if ready { "ready" } else { "not_ready" }.to_string(),
        store: store_error.is_none(),
        workers,
        workers_alive: alive,
        accepting_jobs: !shutting_down && store_error.is_none() && depth < capacity,
        queue_depth: depth,
        queue_capacity: capacity,
        reasons,
        store_error,
    };
    let code = if ready {
        StatusCode::OK
    } else {
        StatusCode::SERVICE_UNAVAILABLE
    };
    (code, Json(r)).into_response()
}

/// Prometheus metrics (text exposition format 0.0.4): queue depth, workers, jobs by status,
/// submissions, refusals (quota, authentication, malformed requests), store health,
/// solve-time histogram.
#[utoipa::path(
    get,
    path = "/metrics",
    tag = "operations",
    responses((status = 200, description = "Metrics", content_type = "text/plain; version=0.0.4", body = String))
)]
pub async fn metrics(State(ctx): State<AppState>) -> Result<Response, ApiError> {
    let store_up = store_health(&ctx).await.is_ok();
    let store = ctx.store.clone();
    // The job counts are left out (not an error) when the store cannot answer.
    let jobs = blocking(move || store.counts()).await?.unwrap_or_default();
    let pool = &ctx.pool;
    let text = ctx.metrics.render(&Snapshot {
        queue_depth: pool.queue_depth(),
        queue_capacity: pool.capacity(),
        workers: pool.workers(),
        workers_alive: pool.alive_workers(),
        workers_busy: pool.busy_workers(),
        shapes_running: pool.shapes_running(),
        shapes_queued: pool.shapes_queued(),
        jobs,
        store_up,
        max_queued_per_client: ctx.access.max_queued_per_client,
        tokens: ctx.access.tokens.len(),
    });
    let mut resp = text.into_response();
    resp.headers_mut().insert(
        header::CONTENT_TYPE,
        HeaderValue::from_static("text/plain; version=0.0.4; charset=utf-8"),
    );
    Ok(resp)
}

/// `/`: where things are.
pub async fn root() -> Json<serde_json::Value> {
    Json(serde_json::json!({
        "service": "boomcuf",
        "solver_version": SOLVER_VERSION,
        "links": {
            "analyses": "/v1/analyses",
            "presets": "/v1/presets",
            "openapi": "/openapi.json",
            "docs": "/docs/",
            "health": "/healthz",
            "ready": "/readyz",
            "metrics": "/metrics"
        }
    }))
}

pub async fn not_found(uri: Uri) -> ApiError {
    ApiError::not_found(format!("no resource at `{}`", uri.path()))
}

pub async fn method_not_allowed(uri: Uri) -> ApiError {
    ApiError::new(
        StatusCode::METHOD_NOT_ALLOWED,
        "method-not-allowed",
        "Method not allowed",
        format!("`{}` does not support this method", uri.path()),
    )
}
