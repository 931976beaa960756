//! `GET /v1/analyses/{id}/modes/{k}`: mode-shape meshes, computed on demand and cached; and
//! `GET /v1/analyses/{id}/modes/{k}.vtu`, the same mode as a VTK XML file
//! (`crate::export::vtu`). The router cannot match a suffix after a parameter, so
//! [`mode_shape`] sends a `k` ending in `.vtu` to [`mode_shape_vtu`].

use super::jobs::{record, require_succeeded};
use super::path::ApiPath;
use super::query::{in_range, ApiQuery, ModeShapeQuery};
use super::{blocking, AppState};
use crate::analysis::request::ModeShapeOutput;
use crate::analysis::result::{ModeShapeModel, ModeShapeSet};
use crate::analysis::validate::{check_mesh, MAX_SPIN_RAD_S};
use crate::analysis::AnalysisRequest;
use crate::export::vtu::{file_name, mode_vtu};
use crate::service::problem::{ApiError, Problem, ProblemField};
use crate::service::queue::{ShapeError, ShapeModel, ShapeRefused};
use axum::extract::State;
use axum::http::{header, HeaderValue, StatusCode};
use axum::response::{IntoResponse, Response};
use axum::Json;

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
        ModeShapeQuery,
    ),
    responses(
        (status = 200, description = "The mesh and mode k on it (`modes` has one entry)", body = ModeShapeSet),
        (status = 400, description = "A parameter is invalid", body = Problem, content_type = "application/problem+json"),
        (status = 404, description = "No such job, or no mode k", body = Problem, content_type = "application/problem+json"),
        (status = 409, description = "The job has not succeeded", body = Problem, content_type = "application/problem+json"),
        (status = 422, description = "The mesh is over the server's limits (`--max-mesh-points`, `--max-mesh-point-modes`), or the solver could not compute the mode shapes", body = Problem, content_type = "application/problem+json"),
    )
)]
pub async fn mode_shape(
    State(ctx): State<AppState>,
    ApiPath((id, k)): ApiPath<(String, String)>,
    ApiQuery(q): ApiQuery<ModeShapeQuery>,
) -> Result<Response, ApiError> {
    if let Some(number) = k.strip_suffix(VTU_SUFFIX) {
        let k = number.to_string();
        return mode_shape_vtu(State(ctx), ApiPath((id, k)), ApiQuery(q)).await;
    }
    Ok(Json(one_mode(&ctx, &id, &k, &q, ShapeModel::Clamped).await?).into_response())
}

/// Mode shape of the coupled satellite: the hub (a box of its mass and principal inertias)
/// in its rigid motion and every boom with its tip body, in the satellite frame.
///
/// `k` is a boom mode of `satellite.spin_points[].modes[].index` (1-based), or `nutation` or
/// `tilt` (the free satellite's rigid roots, at a spinning point). The spin rate is the sweep
/// point nearest to `spin` (default: the first); the answer's `model` is `satellite`, its mesh
/// has `hub_points_m`/`hub_quads` and the boom of each quad. One solve of the coupled system
/// at that rate on a worker thread (not cached: a CubeSat takes well under a second).
#[utoipa::path(
    get,
    path = "/v1/analyses/{id}/satellite/modes/{k}",
    tag = "analyses",
    params(
        ("id" = String, Path, description = "Job id"),
        ("k" = String, Path, description = "A coupled boom mode (1-based, `satellite.spin_points[].modes[].index`), `nutation` or `tilt`; with `.vtu` appended, the same as a VTK file"),
        ModeShapeQuery,
    ),
    responses(
        (status = 200, description = "The mesh and mode k on it (`modes` has one entry)", body = ModeShapeSet),
        (status = 400, description = "A parameter is invalid", body = Problem, content_type = "application/problem+json"),
        (status = 404, description = "No such job, no mode k, or the analysis has no satellite", body = Problem, content_type = "application/problem+json"),
        (status = 409, description = "The job has not succeeded", body = Problem, content_type = "application/problem+json"),
        (status = 422, description = "The mesh is over the server's limits, or the solver could not compute the mode shapes", body = Problem, content_type = "application/problem+json"),
    )
)]
pub async fn satellite_mode_shape(
    State(ctx): State<AppState>,
    ApiPath((id, k)): ApiPath<(String, String)>,
    ApiQuery(q): ApiQuery<ModeShapeQuery>,
) -> Result<Response, ApiError> {
    if let Some(number) = k.strip_suffix(VTU_SUFFIX) {
        let set = one_mode(&ctx, &id, number, &q, ShapeModel::Satellite).await?;
        return vtu_response(&set);
    }
    Ok(Json(one_mode(&ctx, &id, &k, &q, ShapeModel::Satellite).await?).into_response())
}

/// The suffix of the VTK file's path.
const VTU_SUFFIX: &str = ".vtu";
/// The media type of the VTK file: no type is registered for VTK XML, so the registered
/// generic one (RFC 7303), with the file name in `Content-Disposition`.
pub const VTU_MEDIA_TYPE: &str = "application/xml";

/// Mode shape k as a VTK XML UnstructuredGrid (`.vtu`, ASCII) for ParaView.
///
/// The boom's mid-surface quadrilaterals and the tip body's faces (cell data `part`: 0 boom,
/// 1 tip), point data `displacement_re`, `displacement_im` (3 components, the displacement
/// at time t is `Re((re + i im) e^{i w t})`, largest modulus 1) and `displacement_modulus`,
/// field data `frequency_hz`, `spin_rad_s`, `mode_index`. Same sweep point, mesh and cache as
/// `GET /v1/analyses/{id}/modes/{k}`.
#[utoipa::path(
    get,
    path = "/v1/analyses/{id}/modes/{k}.vtu",
    tag = "analyses",
    params(
        ("id" = String, Path, description = "Job id"),
        ("k" = usize, Path, description = "Mode number, 1-based, ascending frequency"),
        ModeShapeQuery,
    ),
    responses(
        (status = 200, description = "The VTK file (`Content-Disposition` names it `mode-K-spin-Srad_s.vtu`)", content_type = "application/xml", body = String),
        (status = 400, description = "A parameter is invalid", body = Problem, content_type = "application/problem+json"),
        (status = 404, description = "No such job, or no mode k", body = Problem, content_type = "application/problem+json"),
        (status = 409, description = "The job has not succeeded", body = Problem, content_type = "application/problem+json"),
        (status = 422, description = "The mesh is over the server's limits, or the solver could not compute the mode shapes", body = Problem, content_type = "application/problem+json"),
    )
)]
pub async fn mode_shape_vtu(
    State(ctx): State<AppState>,
    ApiPath((id, k)): ApiPath<(String, String)>,
    ApiQuery(q): ApiQuery<ModeShapeQuery>,
) -> Result<Response, ApiError> {
    let set = one_mode(&ctx, &id, &k, &q, ShapeModel::Clamped).await?;
    vtu_response(&set)
}

/// The VTK file of the one mode of `set`, with its name.
fn vtu_response(set: &ModeShapeSet) -> Result<Response, ApiError> {
    let Some(mode) = set.modes.first() else {
        return Err(ApiError::internal("the mode-shape set is empty"));
    };
    let text = mode_vtu(&set.mesh, mode, set.spin_rad_s)
        .map_err(|e| ApiError::internal(format!("the mode-shape mesh is inconsistent: {e}")))?;
    let mut resp = (StatusCode::OK, text).into_response();
    let headers = resp.headers_mut();
    headers.insert(
        header::CONTENT_TYPE,
        HeaderValue::from_static(VTU_MEDIA_TYPE),
    );
    let name = match set.model {
        Some(ModeShapeModel::Satellite) => {
            format!("satellite-{}", file_name(mode.index, set.spin_rad_s))
        }
        _ => file_name(mode.index, set.spin_rad_s),
    };
    if let Ok(v) = HeaderValue::from_str(&format!("attachment; filename=\"{name}\"")) {
        headers.insert(header::CONTENT_DISPOSITION, v);
    }
    Ok(resp)
}

/// The mesh and mode `k` of job `id` at the sweep point nearest the query's spin (the one
/// mode in `modes`): from the cache, else one solve.
async fn one_mode(
    ctx: &AppState,
    id: &str,
    k: &str,
    q: &ModeShapeQuery,
    model: ShapeModel,
) -> Result<ModeShapeSet, ApiError> {
    let rec = record(ctx, id).await?;
    require_succeeded(&rec)?;
    let request: AnalysisRequest = serde_json::from_str(&rec.input_json)
        .map_err(|e| ApiError::internal(format!("the stored input no longer parses: {e}")))?;
    // The coupled satellite's mode `k`: a boom mode's index or a rigid root's name.
    let wanted = match model {
        ShapeModel::Clamped => Wanted::Index(mode_number(k, request.output.modes)?),
        ShapeModel::Satellite => satellite_mode(k, &request)?,
    };
    // Every boom is meshed in a satellite's shapes.
    let meshes = match (&model, &request.satellite) {
        (ShapeModel::Satellite, Some(sat)) => sat
            .booms
            .as_ref()
            .map(Vec::len)
            .or(sat.boom_pattern.as_ref().map(|p| p.count))
            .unwrap_or(1)
            .max(1),
        _ => 1,
    };
    let at = Resolution {
        spin: sweep_point_near(&request.spin.rates(), q.spin)?,
        stations: in_range("stations", q.stations.unwrap_or(41), 2, 1001)?,
        points: in_range("points", q.points.unwrap_or(13), 2, 201)?,
    };
    // One set holds every mode of the point (cached for the other k).
    // Within each parameter's range but over the server's size limits: 422 (as a request
    // whose estimated cost is over the limits), naming the query.
    check_mesh(
        at.stations,
        at.points,
        (request.output.modes + 2) * meshes,
        &ctx.limits,
    )
    .map_err(|m| {
        ApiError::new(
            StatusCode::UNPROCESSABLE_ENTITY,
            "mesh-too-large",
            "The mode-shape mesh is over the server's limits",
            m.clone(),
        )
        .with_errors(vec![ProblemField {
            pointer: "/query/stations".to_string(),
            message: m,
        }])
    })?;
    let set = match model {
        ShapeModel::Clamped => {
            let store = ctx.store.clone();
            let key = id.to_string();
            let cached =
                blocking(move || store.cached_shapes(&key, at.spin, at.stations, at.points))
                    .await??;
            match cached.and_then(|t| serde_json::from_str::<ModeShapeSet>(&t).ok()) {
                Some(set) => set,
                None => compute_and_cache(ctx, id, request, at, model).await?,
            }
        }
        // Not cached (the cache is keyed by the clamped boom's sets).
        ShapeModel::Satellite => compute_and_cache(ctx, id, request, at, model).await?,
    };
    let ModeShapeSet {
        model,
        spin_rad_s,
        mesh,
        modes,
    } = set;
    let mode = modes
        .into_iter()
        .find(|m| match &wanted {
            Wanted::Index(k) => m.index == *k && !is_rigid_label(&m.label),
            Wanted::Rigid(name) => m.label.starts_with(name),
        })
        .ok_or_else(|| {
            ApiError::new(
                StatusCode::NOT_FOUND,
                "no-such-mode",
                "No such mode",
                format!(
                    "the solver returned no mode {} at {} rad/s",
                    wanted, at.spin
                ),
            )
        })?;
    Ok(ModeShapeSet {
        model,
        spin_rad_s,
        mesh,
        modes: vec![mode],
    })
}

/// Where and how finely the meshes are sampled.
#[derive(Clone, Copy)]
struct Resolution {
    spin: f64,
    stations: usize,
    points: usize,
}

/// Which mode of a set: a boom mode's index, or a rigid root by name.
enum Wanted {
    Index(usize),
    Rigid(&'static str),
}

impl std::fmt::Display for Wanted {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Wanted::Index(k) => write!(f, "{k}"),
            Wanted::Rigid(name) => write!(f, "`{name}`"),
        }
    }
}

/// A coupled set's rigid roots are labelled by their name first.
fn is_rigid_label(label: &str) -> bool {
    label.starts_with("nutation") || label.starts_with("tilt")
}

/// The coupled satellite's mode `k`: 1..=modes, `nutation` or `tilt`; `404` naming `/path/k`,
/// or the analysis has no satellite.
fn satellite_mode(k: &str, request: &AnalysisRequest) -> Result<Wanted, ApiError> {
    if request.satellite.is_none() {
        return Err(ApiError::new(
            StatusCode::NOT_FOUND,
            "no-satellite",
            "This analysis has no satellite",
            "the request had no `satellite`: its mode shapes are the clamped boom's              (`/v1/analyses/{id}/modes/{k}`)",
        ));
    }
    match k.trim() {
        "nutation" => Ok(Wanted::Rigid("nutation")),
        "tilt" => Ok(Wanted::Rigid("tilt")),
        other => mode_number(other, request.output.modes)
            .map(Wanted::Index)
            .map_err(|e| {
                e.with_errors(vec![ProblemField {
                    pointer: "/path/k".to_string(),
                    message: format!("allowed 1..={}, nutation, tilt", request.output.modes),
                }])
            }),
    }
}

/// The mode number `k` of the path, 1..=modes, or `404` naming `/path/k`.
fn mode_number(k: &str, modes: usize) -> Result<usize, ApiError> {
    match k.trim().parse::<usize>() {
        Ok(k) if (1..=modes).contains(&k) => Ok(k),
        _ => Err(ApiError::new(
            StatusCode::NOT_FOUND,
            "no-such-mode",
            "No such mode",
            format!("mode `{k}`: this analysis has modes 1..={modes}"),
        )
        .with_errors(vec![ProblemField {
            pointer: "/path/k".to_string(),
            message: format!("allowed 1..={modes}"),
        }])),
    }
}

/// The sweep point nearest `want` (default: the first), or `400` for a non-finite one.
fn sweep_point_near(rates: &[f64], want: Option<f64>) -> Result<f64, ApiError> {
    match want {
        None => Ok(rates.first().copied().unwrap_or(0.0)),
        Some(want) if (0.0..=MAX_SPIN_RAD_S).contains(&want) => Ok(rates
            .iter()
            .copied()
            .min_by(|a, b| (a - want).abs().total_cmp(&(b - want).abs()))
            .unwrap_or(0.0)),
        Some(want) => Err(ApiError::bad_parameter(
            "query",
            "spin",
            format!("`{want:?}` is not a spin rate in [0, {MAX_SPIN_RAD_S:?}] rad/s"),
        )),
    }
}

/// One solve at the sweep point on the worker pool (ahead of queued analyses, counted in the
/// worker bound; dropped, i.e. cancelled, if the client goes away), then the meshes kept in
/// the store.
async fn compute_and_cache(
    ctx: &AppState,
    id: &str,
    request: AnalysisRequest,
    at: Resolution,
    model: ShapeModel,
) -> Result<ModeShapeSet, ApiError> {
    let output = ModeShapeOutput {
        spins_rad_s: vec![at.spin],
        stations_along_boom: at.stations,
        points_across_section: at.points,
    };
    let ticket = match ctx.pool.solve_shapes(model, request, at.spin, output) {
        Ok(t) => t,
        Err(ShapeRefused::Full(n)) => {
            return Err(ApiError::new(
                StatusCode::SERVICE_UNAVAILABLE,
                "shape-queue-full",
                "Too many mode-shape solves are waiting",
                format!("{n} mode-shape solves are waiting (--shape-queue-capacity); retry later"),
            )
            .retry_after(ctx.retry_after_s))
        }
        Err(ShapeRefused::ShuttingDown) => {
            return Err(ApiError::new(
                StatusCode::SERVICE_UNAVAILABLE,
                "shutting-down",
                "The service is shutting down",
                "no new mode-shape solves are taken",
            )
            .retry_after(ctx.retry_after_s))
        }
    };
    let set = ticket.result().await.map_err(|e| match e {
        ShapeError::Solver(msg) => ApiError::new(
            StatusCode::UNPROCESSABLE_ENTITY,
            "solver-failed",
            "The mode shapes could not be computed",
            format!("at {} rad/s: {msg}", at.spin),
        ),
        ShapeError::TimeLimit(_) => ApiError::new(
            StatusCode::UNPROCESSABLE_ENTITY,
            "time-limit",
            "The mode shapes took longer than the time limit",
            e.to_string(),
        ),
        ShapeError::Stopped => ApiError::new(
            StatusCode::SERVICE_UNAVAILABLE,
            "shutting-down",
            "The service is shutting down",
            e.to_string(),
        )
        .retry_after(ctx.retry_after_s),
        ShapeError::Internal(msg) => ApiError::internal(format!(
            "the solver stopped unexpectedly computing the mode shapes: {msg}"
        )),
    })?;
    if model != ShapeModel::Clamped {
        return Ok(set);
    }
    if let Ok(text) = serde_json::to_string(&set) {
        let store = ctx.store.clone();
        let key = id.to_string();
        let stored =
            blocking(move || store.cache_shapes(&key, at.spin, at.stations, at.points, &text))
                .await?;
        if let Err(e) = stored {
            tracing::warn!(error = %e, "could not cache mode shapes");
        }
    }
    Ok(set)
}
