//! The HTTP layer (axum): routing, middleware (request ids, tracing, CORS, body limit) and
//! thin handlers over the queue and the store.

pub(crate) mod campbell;
pub(crate) mod events;
pub(crate) mod jobs;
pub(crate) mod middleware;
pub(crate) mod modal;
pub(crate) mod modes;
pub(crate) mod path;
pub(crate) mod query;
pub(crate) mod studies;
pub(crate) mod submit;
pub(crate) mod system;

use super::auth::Access;
use super::metrics::Metrics;
use super::openapi::ApiDoc;
use super::problem::ApiError;
use super::queue::Pool;
use super::store::Store;
use crate::analysis::Limits;
use axum::extract::DefaultBodyLimit;
use axum::http::{header, HeaderName, HeaderValue, Method, Request};
use axum::routing::get;
use axum::Router;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;
use std::time::Duration;
use tokio::sync::watch;
use tower_http::cors::{AllowOrigin, CorsLayer};
use tower_http::request_id::{
    MakeRequestId, PropagateRequestIdLayer, RequestId, SetRequestIdLayer,
};
use tower_http::trace::TraceLayer;
use utoipa::OpenApi;
use utoipa_swagger_ui::{Config, SwaggerUi};

/// Everything a handler may use.
pub struct Ctx {
    pub store: Arc<Store>,
    pub pool: Arc<Pool>,
    pub metrics: Arc<Metrics>,
    pub limits: Limits,
    /// The limits of a study (`POST /v1/studies`).
    pub study_limits: crate::trade::StudyLimits,
    pub max_body_bytes: usize,
    pub retry_after_s: u64,
    pub max_wait: Duration,
    /// Turns true when the service starts shutting down (ends event streams and waits).
    pub shutdown: watch::Receiver<bool>,
    /// Tokens and the per-client quota (`auth`).
    pub access: Arc<Access>,
    /// The secret path of the synthetic requests standing for refused ones (`wire`).
    pub refused_path: String,
}

pub type AppState = Arc<Ctx>;

/// Runs a blocking closure (SQLite, solver) off the async threads.
pub async fn blocking<T, F>(f: F) -> Result<T, ApiError>
where
    T: Send + 'static,
    F: FnOnce() -> T + Send + 'static,
{
    tokio::task::spawn_blocking(f)
        .await
        .map_err(|e| ApiError::internal(format!("a background task failed: {e}")))
}

/// Resolves when the service starts shutting down.
pub async fn shutting_down(mut rx: watch::Receiver<bool>) {
    // An error means the sender is gone, i.e. the service is going away too.
    let _ = rx.wait_for(|down| *down).await;
}

#[derive(Clone, Default)]
struct MakeId {
    counter: Arc<AtomicU64>,
    prefix: u32,
}

impl MakeRequestId for MakeId {
    fn make_request_id<B>(&mut self, _request: &Request<B>) -> Option<RequestId> {
        let n = self.counter.fetch_add(1, Ordering::Relaxed);
        let id = format!("{:08x}-{n:06}", self.prefix);
        HeaderValue::from_str(&id).ok().map(RequestId::new)
    }
}

fn random_prefix() -> u32 {
    use std::hash::{BuildHasher, Hasher};
    let mut h = std::collections::hash_map::RandomState::new().build_hasher();
    h.write_u32(std::process::id());
    h.finish() as u32
}

pub const X_REQUEST_ID: &str = "x-request-id";

/// The CORS layer for the configured origins (`*`: any); `None` without origins.
pub fn cors(origins: &[String]) -> Result<Option<CorsLayer>, String> {
    let origins: Vec<&str> = origins
        .iter()
        .map(|s| s.trim())
        .filter(|s| !s.is_empty())
        .collect();
    if origins.is_empty() {
        return Ok(None);
    }
    let allow = if origins.contains(&"*") {
        AllowOrigin::any()
    } else {
        let values = origins
            .iter()
            .map(|o| HeaderValue::from_str(o).map_err(|_| format!("invalid CORS origin `{o}`")))
            .collect::<Result<Vec<_>, _>>()?;
        AllowOrigin::list(values)
    };
    Ok(Some(
        CorsLayer::new()
            .allow_origin(allow)
            .allow_methods([Method::GET, Method::POST, Method::DELETE, Method::OPTIONS])
            .allow_headers([
                header::CONTENT_TYPE,
                header::ACCEPT,
                header::AUTHORIZATION,
                HeaderName::from_static("prefer"),
                HeaderName::from_static(X_REQUEST_ID),
                HeaderName::from_static("last-event-id"),
            ])
            .expose_headers([
                header::LOCATION,
                header::RETRY_AFTER,
                header::WWW_AUTHENTICATE,
                HeaderName::from_static(X_REQUEST_ID),
                HeaderName::from_static("preference-applied"),
            ])
            .max_age(Duration::from_secs(3600)),
    ))
}

/// The whole application.
pub fn router(ctx: AppState, max_body_bytes: usize, cors: Option<CorsLayer>) -> Router {
    let api = routes(api_doc(&ctx.limits))
        .layer(DefaultBodyLimit::max(max_body_bytes))
        .layer(axum::middleware::from_fn_with_state(
            ctx.access.clone(),
            super::auth::authenticate,
        ))
        .with_state(ctx.clone());
    let api = match cors {
        Some(c) => api.layer(c),
        None => api,
    };
    let api = api
        .layer(axum::middleware::from_fn(middleware::problems_for_errors))
        .layer(axum::middleware::from_fn_with_state(
            ctx,
            middleware::refused_requests,
        ));
    with_request_ids(api)
}

/// The document with this server's limits; utoipa's own if that cannot be encoded.
fn api_doc(limits: &Limits) -> serde_json::Value {
    super::openapi::openapi_with(limits).unwrap_or_else(|e| {
        tracing::error!(error = %e, "could not write the limits into the OpenAPI document");
        serde_json::to_value(ApiDoc::openapi()).unwrap_or_default()
    })
}

/// The routes, the Swagger UI and the fallbacks.
fn routes(api_doc: serde_json::Value) -> Router<AppState> {
    Router::new()
        .route(
            "/v1/analyses",
            axum::routing::post(submit::submit).get(jobs::list),
        )
        .route("/v1/analyses/{id}", get(jobs::status).delete(jobs::cancel))
        .route("/v1/analyses/{id}/result", get(jobs::result))
        .route("/v1/analyses/{id}/input", get(jobs::input))
        .route("/v1/analyses/{id}/events", get(events::events))
        .route("/v1/analyses/{id}/modes/{k}", get(modes::mode_shape))
        .route("/v1/analyses/{id}/modal-model", get(modal::modal_model))
        .route(
            "/v1/analyses/{id}/satellite/modes/{k}",
            get(modes::satellite_mode_shape),
        )
        .route(
            "/v1/analyses/{id}/campbell.svg",
            get(campbell::campbell_svg_file),
        )
        .route(
            "/v1/analyses/{id}/campbell.csv",
            get(campbell::campbell_csv_file),
        )
        .route("/v1/studies", axum::routing::post(studies::submit))
        .route(
            "/v1/studies/{id}",
            get(studies::status).delete(studies::cancel),
        )
        .route("/v1/studies/{id}/table", get(studies::table))
        .route("/v1/presets", get(system::presets))
        .route("/v1/presets/{name}", get(system::preset))
        .route("/healthz", get(system::healthz))
        .route("/readyz", get(system::readyz))
        .route("/metrics", get(system::metrics))
        .route("/", get(super::dashboard::root))
        .route("/dashboard/{file}", get(super::dashboard::asset))
        .merge(
            SwaggerUi::new("/docs")
                .external_url_unchecked("/openapi.json", api_doc)
                // The UI's default validator is an external service: a browser would call it.
                .config(Config::from("/openapi.json").validator_url("none")),
        )
        .fallback(system::not_found)
        .method_not_allowed_fallback(system::method_not_allowed)
}

/// The outermost layers: request ids (sanitized, generated, propagated) and the request span
/// with its response log line.
fn with_request_ids(api: Router) -> Router {
    let make_id = MakeId {
        counter: Arc::new(AtomicU64::new(1)),
        prefix: random_prefix(),
    };
    let x_request_id = HeaderName::from_static(X_REQUEST_ID);
    api.layer(PropagateRequestIdLayer::new(x_request_id.clone()))
        .layer(
            TraceLayer::new_for_http()
                .make_span_with(|req: &Request<_>| {
                    let id = req
                        .headers()
                        .get(X_REQUEST_ID)
                        .and_then(|v| v.to_str().ok())
                        .unwrap_or("-");
                    let span = tracing::info_span!(
                        "request",
                        request_id = %id,
                        method = %req.method(),
                        uri = %middleware::redacted_uri(req.uri()),
                        client = tracing::field::Empty
                    );
                    if let Some(refused) = req.extensions().get::<middleware::RefusedRequestId>() {
                        span.in_scope(|| {
                            tracing::info!(
                                refused_id = %refused.0,
                                "client x-request-id refused (allowed: 1 to 64 of A-Z a-z 0-9 . _ : -); generated one"
                            )
                        });
                    }
                    span
                })
                .on_response(
                    |resp: &axum::http::Response<_>, latency: Duration, _span: &tracing::Span| {
                        let status = resp.status();
                        let ms = latency.as_secs_f64() * 1e3;
                        if status.is_server_error() {
                            tracing::warn!(status = status.as_u16(), ms, "response");
                        } else {
                            tracing::info!(status = status.as_u16(), ms, "response");
                        }
                    },
                ),
        )
        .layer(SetRequestIdLayer::new(x_request_id, make_id))
        .layer(axum::middleware::from_fn(middleware::sanitize_request_id))
}
