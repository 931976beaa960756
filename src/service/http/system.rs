//! Presets, health, readiness, metrics, fallbacks.

use super::{blocking, AppState};
use crate::analysis::{paper_preset, AnalysisRequest, SOLVER_VERSION};
use crate::service::dto::{Health, PresetInfo, Readiness};
use crate::service::metrics::Snapshot;
use crate::service::problem::{ApiError, Problem};
use axum::extract::{Path, State};
use axum::http::{header, HeaderValue, StatusCode, Uri};
use axum::response::{IntoResponse, Response};
use axum::Json;

/// The presets offered: name, description, request.
pub fn presets_list() -> Vec<(&'static str, &'static str, AnalysisRequest)> {
    vec![(
        "paper",
        "The seed paper's tape-spring boom: 1.2 m steel open arc (R 13.3 mm, 1.85 rad, \
         t 0.1 mm), TE 6 on 20 root-graded B4 elements, 10 modes, spin 0-20 rad/s in 21 points",
        paper_preset(),
    )]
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
pub async fn preset(Path(name): Path<String>) -> Result<Json<AnalysisRequest>, ApiError> {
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

/// Readiness: the store answers, every worker thread is alive, and jobs are taken.
#[utoipa::path(
    get,
    path = "/readyz",
    tag = "operations",
    responses(
        (status = 200, description = "Ready", body = Readiness),
        (status = 503, description = "Not ready (store down, a worker lost, or shutting down)", body = Readiness),
    )
)]
pub async fn readyz(State(ctx): State<AppState>) -> Response {
    let store = ctx.store.clone();
    let store_ok = matches!(blocking(move || store.ping()).await, Ok(Ok(())));
    let pool = &ctx.pool;
    let accepting = !pool.is_closed() && !*ctx.shutdown.borrow();
    let r = Readiness {
        store: store_ok,
        workers: pool.workers(),
        workers_alive: pool.alive_workers(),
        accepting_jobs: accepting,
        queue_depth: pool.queue_depth(),
        queue_capacity: pool.capacity(),
        status: String::new(),
    };
    let ready = r.store && r.workers_alive == r.workers && r.workers > 0 && accepting;
    let r = Readiness {
        status: if ready { "ready" } else { "not_ready" }.to_string(),
        ..r
    };
    let code = if ready {
        StatusCode::OK
    } else {
        StatusCode::SERVICE_UNAVAILABLE
    };
    (code, Json(r)).into_response()
}

/// Prometheus metrics (text exposition format 0.0.4): queue depth, workers, jobs by status,
/// submissions, solve-time histogram.
#[utoipa::path(
    get,
    path = "/metrics",
    tag = "operations",
    responses((status = 200, description = "Metrics", content_type = "text/plain; version=0.0.4", body = String))
)]
pub async fn metrics(State(ctx): State<AppState>) -> Result<Response, ApiError> {
    let store = ctx.store.clone();
    let jobs = blocking(move || store.counts()).await??;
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
