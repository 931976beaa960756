//! `/v1/studies`: submit a trade study (every point an ordinary analysis job, identical ones
//! shared), follow its progress, read its table (JSON or CSV), cancel it with its points.

use super::jobs::json_response;
use super::path::ApiPath;
use super::query::{ApiQuery, StudyTableQuery};
use super::submit::json_body;
use super::{blocking, AppState};
use crate::analysis::{AnalysisRequest, AnalysisResult, SOLVER_VERSION};
use crate::service::auth::Client;
use crate::service::canonical::canonical_json;
use crate::service::dto::{StudyCounts, StudyLinks, StudyState, StudyStatus, StudyTableAnswer};
use crate::service::problem::{ApiError, Problem};
use crate::service::queue::{new_id, SubmitError, Submitted};
use crate::service::store::{JobState, NewStudyPoint, StudyPointRecord, StudyRecord};
use crate::trade::{expand, row_outputs, PointOutputs, StudyRequest, StudyRow, StudyTable};
use axum::body::Bytes;
use axum::extract::rejection::BytesRejection;
use axum::extract::State;
use axum::http::{header, HeaderMap, HeaderValue, StatusCode};
use axum::response::{IntoResponse, Response};
use axum::Json;
use std::sync::atomic::{AtomicU64, Ordering};

/// Study ids come from the same generator as job ids, with a counter of their own.
static STUDY_COUNTER: AtomicU64 = AtomicU64::new(0);

/// Submit a trade study.
///
/// The base request with each point's values set at the parameters' JSON pointers is
/// validated as a whole: every point's problems are answered at once (422), each naming the
/// value in the body that caused it (`/grid/K/J`, `/points/I/K`) or the base's field
/// (`/base/...`) and, in its message, the point's index and values. Within the limits (points,
/// and the summed estimated work), every point becomes an ordinary analysis job; an
/// identical analysis that is queued, running or succeeded is reused.
#[utoipa::path(
    post,
    path = "/v1/studies",
    tag = "studies",
    request_body(content = StudyRequest, content_type = "application/json"),
    responses(
        (status = 201, description = "The study; its points are queued (or reused). Follow `Location`.", body = StudyStatus,
            headers(("Location" = String, description = "The study, `/v1/studies/{id}`"))),
        (status = 400, description = "Not a valid study request (malformed JSON, a wrong type, an unknown field)", body = Problem, content_type = "application/problem+json"),
        (status = 408, description = "The body did not arrive within `--body-timeout-s`", body = Problem, content_type = "application/problem+json"),
        (status = 413, description = "The body is larger than `--max-body-bytes`", body = Problem, content_type = "application/problem+json"),
        (status = 415, description = "The body is not `application/json`", body = Problem, content_type = "application/problem+json"),
        (status = 422, description = "Points out of range or over the limits: every problem with its point and pointer", body = Problem, content_type = "application/problem+json",
            example = json!({"type": "urn:boomcuf:problem:invalid-input", "title": "The request is invalid", "status": 422, "detail": "1 field is out of range",
                "errors": [{"pointer": "/grid/0/1", "message": "point 3 (length_m=-1.0, tip_mass_kg=0.1): -1.0 is out of range: allowed (0, 100] m (field /boom/length_m)"}]})),
        (status = 503, description = "The study queue has no room for the points, or the service is shutting down: retry after `Retry-After` seconds", body = Problem, content_type = "application/problem+json",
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
    let body = json_body(&ctx, &headers, body).inspect_err(|_| {
        ctx.metrics.rejected_invalid.fetch_add(1, Ordering::Relaxed);
    })?;
    let limits = ctx.study_limits.clone();
    let expanded = blocking(move || parse_and_expand(&body, &limits)).await?;
    let (study, points) = expanded.inspect_err(|_| {
        ctx.metrics.rejected_invalid.fetch_add(1, Ordering::Relaxed);
    })?;
    let id = new_id(&STUDY_COUNTER);
    let spec_json = serde_json::to_string(&study)
        .map_err(|e| ApiError::internal(format!("could not encode the study: {e}")))?;
    let mut queued = Vec::with_capacity(points.len());
    let mut params = Vec::with_capacity(points.len());
    for p in &points {
        let canonical = canonical_json(&p.request)
            .map_err(|e| ApiError::internal(format!("could not encode a point: {e}")))?;
        queued.push((canonical, p.request.spin.rates().len()));
        let named: serde_json::Map<String, serde_json::Value> = study
            .parameters
            .iter()
            .zip(&p.values)
            .map(|(q, v)| (q.name.clone(), v.clone()))
            .collect();
        params.push(serde_json::Value::Object(named).to_string());
    }
    let pool = ctx.pool.clone();
    let store = ctx.store.clone();
    let sid = id.clone();
    let owner = client.id.clone();
    let stored = blocking(move || {
        let submitted = pool.submit_study(&queued, SOLVER_VERSION, &client)?;
        let new = submitted
            .iter()
            .filter(|s| matches!(s, Submitted::New(_)))
            .count();
        let rows: Vec<NewStudyPoint> = submitted
            .into_iter()
            .zip(params)
            .enumerate()
            .map(|(index, (s, parameters_json))| {
                let (Submitted::New(rec) | Submitted::Existing(rec)) = s;
                NewStudyPoint {
                    index,
                    job_id: rec.id,
                    parameters_json,
                }
            })
            .collect();
        store.insert_study(&sid, &owner, &spec_json, &rows)?;
        Ok::<_, SubmitError>(new)
    })
    .await?;
    let new = stored.map_err(|e| submit_error(&ctx, e))?;
    ctx.metrics
        .submitted
        .fetch_add(new as u64, Ordering::Relaxed);
    ctx.metrics
        .reused
        .fetch_add((points.len() - new) as u64, Ordering::Relaxed);
    tracing::info!(study = %id, points = points.len(), new, "study queued");
    let status = study_status(&ctx, &id).await?;
    let mut resp = (StatusCode::CREATED, Json(status)).into_response();
    resp.headers_mut().insert(header::LOCATION, location(&id));
    Ok(resp)
}

fn location(id: &str) -> HeaderValue {
    HeaderValue::from_str(&format!("/v1/studies/{id}"))
        .unwrap_or_else(|_| HeaderValue::from_static("/v1/studies"))
}

/// The study parsed (strictly: unknown fields refused, the pointer of a wrong type named)
/// and expanded into validated points.
fn parse_and_expand(
    body: &[u8],
    limits: &crate::trade::StudyLimits,
) -> Result<(StudyRequest, Vec<crate::trade::StudyPoint>), ApiError> {
    let mut de = serde_json::Deserializer::from_slice(body);
    let study: StudyRequest = serde_path_to_error::deserialize(&mut de).map_err(|e| {
        let pointer = pointer_of(e.path());
        ApiError::malformed(pointer, e.into_inner().to_string())
    })?;
    de.end().map_err(|e| {
        ApiError::malformed(
            "/".to_string(),
            format!("{e}: exactly one JSON object is expected, with nothing after it"),
        )
    })?;
    let points = expand(&study, limits).map_err(ApiError::invalid)?;
    Ok((study, points))
}

fn pointer_of(path: &serde_path_to_error::Path) -> String {
    use serde_path_to_error::Segment;
    let mut out = String::new();
    for seg in path.iter() {
        match seg {
            Segment::Seq { index } => out.push_str(&format!("/{index}")),
            Segment::Map { key } => {
                out.push('/');
                out.push_str(&key.replace('~', "~0").replace('/', "~1"));
            }
            Segment::Enum { variant } => out.push_str(&format!("/{variant}")),
            Segment::Unknown => {}
        }
    }
    if out.is_empty() {
        "/".to_string()
    } else {
        out
    }
}

fn submit_error(ctx: &AppState, e: SubmitError) -> ApiError {
    match e {
        SubmitError::Full(n) => {
            ctx.metrics.rejected_full.fetch_add(1, Ordering::Relaxed);
            ApiError::new(
                StatusCode::SERVICE_UNAVAILABLE,
                "queue-full",
                "The study queue is full",
                format!(
                    "{n} study points are waiting; this study's new points do not fit \
                     (--study-queue-capacity); retry later"
                ),
            )
            .retry_after(ctx.retry_after_s)
        }
        SubmitError::Quota { .. } => ApiError::internal("a study is not subject to the quota"),
        SubmitError::ShuttingDown => ApiError::new(
            StatusCode::SERVICE_UNAVAILABLE,
            "shutting-down",
            "The service is shutting down",
            "no new jobs are taken; retry against the restarted service",
        )
        .retry_after(ctx.retry_after_s),
        SubmitError::Store(e) => e.into(),
    }
}

async fn study_record(ctx: &AppState, id: &str) -> Result<StudyRecord, ApiError> {
    let store = ctx.store.clone();
    let key = id.to_string();
    blocking(move || store.get_study(&key))
        .await??
        .ok_or_else(|| ApiError::not_found(format!("no study `{id}`")))
}

async fn points_of(ctx: &AppState, id: &str) -> Result<Vec<StudyPointRecord>, ApiError> {
    let store = ctx.store.clone();
    let key = id.to_string();
    Ok(blocking(move || store.study_points(&key)).await??)
}

/// The study's state from its points'.
fn state_of(rec: &StudyRecord, counts: &StudyCounts) -> StudyState {
    if rec.cancelled_at.is_some() {
        StudyState::Cancelled
    } else if counts.queued + counts.running > 0 {
        StudyState::Running
    } else if counts.succeeded == counts.total {
        StudyState::Succeeded
    } else {
        StudyState::Failed
    }
}

fn counts_of(ctx: &AppState, points: &[StudyPointRecord]) -> (StudyCounts, f64) {
    let mut c = StudyCounts {
        total: points.len(),
        ..StudyCounts::default()
    };
    let (mut done, mut total) = (0.0, 0.0);
    for p in points {
        let mut finished = p.points_done as f64;
        match p.state {
            JobState::Queued => c.queued += 1,
            JobState::Running => {
                c.running += 1;
                if let Some(l) = ctx.pool.live(&p.job_id) {
                    finished = l.state().points_done as f64;
                }
            }
            JobState::Succeeded => c.succeeded += 1,
            JobState::Failed => c.failed += 1,
            JobState::Cancelled => c.cancelled += 1,
        }
        let all = p.points_total.max(1) as f64;
        done += if p.state.is_terminal() {
            all
        } else {
            finished.min(all)
        };
        total += all;
    }
    (c, if total > 0.0 { done / total } else { 0.0 })
}

async fn study_status(ctx: &AppState, id: &str) -> Result<StudyStatus, ApiError> {
    let rec = study_record(ctx, id).await?;
    let points = points_of(ctx, id).await?;
    Ok(status_of(ctx, &rec, &points))
}

fn status_of(ctx: &AppState, rec: &StudyRecord, points: &[StudyPointRecord]) -> StudyStatus {
    let (counts, fraction) = counts_of(ctx, points);
    let base = format!("/v1/studies/{}", rec.id);
    StudyStatus {
        id: rec.id.clone(),
        status: state_of(rec, &counts),
        created_at: rec.created_at.clone(),
        cancelled_at: rec.cancelled_at.clone(),
        points: counts,
        fraction,
        links: StudyLinks {
            table: format!("{base}/table"),
            table_csv: format!("{base}/table?format=csv"),
            self_: base,
        },
    }
}

/// Progress of a study over all its points.
#[utoipa::path(
    get,
    path = "/v1/studies/{id}",
    tag = "studies",
    params(("id" = String, Path, description = "Study id")),
    responses(
        (status = 200, description = "The study", body = StudyStatus),
        (status = 404, description = "No such study", body = Problem, content_type = "application/problem+json"),
    )
)]
pub async fn status(
    State(ctx): State<AppState>,
    ApiPath(id): ApiPath<String>,
) -> Result<Json<StudyStatus>, ApiError> {
    Ok(Json(study_status(&ctx, &id).await?))
}

/// The table of a study: one row per point, its parameters, its job's status and, once it
/// succeeded, the chosen outputs. JSON, or CSV with `?format=csv` or `Accept: text/csv`
/// (empty cells: not yet known, or none). Rows of unfinished points are there too: the
/// table can be read while the study runs.
#[utoipa::path(
    get,
    path = "/v1/studies/{id}/table",
    tag = "studies",
    params(("id" = String, Path, description = "Study id"), StudyTableQuery),
    responses(
        (status = 200, description = "The table", content(
            (StudyTableAnswer = "application/json"),
            (String = "text/csv", example = json!("index,length_m,status,job_id,f1_hz_at_0_rad_s,f1_label_at_0_rad_s,first_divergence_rad_s,divergence_count\r\n0,0.5,succeeded,3f2a9c41d07be5a8,4.12,bending-z 1,,0\r\n")))),
        (status = 400, description = "A parameter is invalid", body = Problem, content_type = "application/problem+json"),
        (status = 404, description = "No such study", body = Problem, content_type = "application/problem+json"),
    )
)]
pub async fn table(
    State(ctx): State<AppState>,
    ApiPath(id): ApiPath<String>,
    headers: HeaderMap,
    ApiQuery(q): ApiQuery<StudyTableQuery>,
) -> Result<Response, ApiError> {
    let want_csv = q.csv(&headers)?;
    let rec = study_record(&ctx, &id).await?;
    let points = points_of(&ctx, &id).await?;
    let status = status_of(&ctx, &rec, &points).status;
    let study: StudyRequest = serde_json::from_str(&rec.spec_json)
        .map_err(|e| ApiError::internal(format!("the stored study no longer parses: {e}")))?;
    let store = ctx.store.clone();
    let table = blocking(move || build_table(store.as_ref(), &study, &points)).await??;
    if want_csv {
        let mut resp = (StatusCode::OK, crate::trade::csv(&table)).into_response();
        resp.headers_mut().insert(
            header::CONTENT_TYPE,
            HeaderValue::from_static("text/csv; charset=utf-8"),
        );
        return Ok(resp);
    }
    let answer = StudyTableAnswer {
        id,
        status,
        parameters: table.parameters,
        outputs: table.outputs,
        rows: table.rows,
    };
    let text = serde_json::to_string(&answer)
        .map_err(|e| ApiError::internal(format!("could not encode the table: {e}")))?;
    Ok(json_response(StatusCode::OK, text))
}

/// Rows from the stored points, their jobs' inputs and results. Blocking.
fn build_table(
    store: &crate::service::store::Store,
    study: &StudyRequest,
    points: &[StudyPointRecord],
) -> Result<StudyTable, ApiError> {
    let mut rows = Vec::with_capacity(points.len());
    for p in points {
        // What is stored but cannot be read is said in the row, never left as a blank.
        let mut problems: Vec<String> = Vec::new();
        let parameters = serde_json::from_str(&p.parameters_json).unwrap_or_else(|e| {
            problems.push(format!(
                "the stored parameters of point {} do not parse: {e}",
                p.index
            ));
            Default::default()
        });
        let mut outputs = None;
        if p.state == JobState::Succeeded {
            match point_outputs(store, study, &p.job_id) {
                Ok(o) => outputs = Some(o),
                Err(why) => problems.push(why),
            }
        }
        if let Some(e) = &p.error {
            problems.push(format!("{}: {}", e.kind, e.message));
        }
        rows.push(StudyRow {
            index: p.index,
            parameters,
            job_id: p.job_id.clone(),
            status: p.state.as_str().to_string(),
            outputs,
            error: (!problems.is_empty()).then(|| problems.join("; ")),
        });
    }
    Ok(StudyTable {
        parameters: study.parameters.iter().map(|p| p.name.clone()).collect(),
        outputs: study.outputs.clone(),
        rows,
    })
}

/// The outputs of a succeeded point from its job's stored input and result, or why they
/// cannot be read. Blocking.
fn point_outputs(
    store: &crate::service::store::Store,
    study: &StudyRequest,
    job_id: &str,
) -> Result<PointOutputs, String> {
    let input = store
        .get(job_id)
        .map_err(|e| format!("job {job_id} could not be read: {e}"))?
        .ok_or_else(|| format!("job {job_id} is not in the store"))?
        .input_json;
    let request: AnalysisRequest = serde_json::from_str(&input)
        .map_err(|e| format!("the stored input of job {job_id} does not parse: {e}"))?;
    let text = store
        .result_json(job_id)
        .map_err(|e| format!("the result of job {job_id} could not be read: {e}"))?
        .ok_or_else(|| format!("job {job_id} succeeded but has no stored result"))?;
    let result: AnalysisResult = serde_json::from_str(&text)
        .map_err(|e| format!("the stored result of job {job_id} does not parse: {e}"))?;
    Ok(row_outputs(
        &study.outputs,
        &request.output.engine_orders,
        &result,
    ))
}

/// Cancel a study and its points.
///
/// Every point's job that is queued or running is cancelled (running ones stop at their next
/// spin point), unless another study that is not cancelled uses it too, or (with tokens)
/// another client submitted it. Finished points keep their results.
#[utoipa::path(
    delete,
    path = "/v1/studies/{id}",
    tag = "studies",
    params(("id" = String, Path, description = "Study id")),
    responses(
        (status = 200, description = "Cancelled: no point is running any more", body = StudyStatus),
        (status = 202, description = "Cancelled; some points are still stopping (at their next spin point)", body = StudyStatus),
        (status = 403, description = "Another client's study", body = Problem, content_type = "application/problem+json"),
        (status = 404, description = "No such study", body = Problem, content_type = "application/problem+json"),
        (status = 409, description = "The study was already cancelled, or has finished (every point succeeded, failed or was cancelled)", body = Problem, content_type = "application/problem+json"),
    )
)]
pub async fn cancel(
    State(ctx): State<AppState>,
    client: Client,
    ApiPath(id): ApiPath<String>,
) -> Result<Response, ApiError> {
    let rec = study_record(&ctx, &id).await?;
    if !client.may_cancel(&rec.owner) {
        ctx.metrics.auth_forbidden.fetch_add(1, Ordering::Relaxed);
        return Err(ApiError::new(
            StatusCode::FORBIDDEN,
            "forbidden",
            "Not this client's study",
            format!("study `{id}` was submitted by another client; only its owner may cancel it"),
        ));
    }
    let store = ctx.store.clone();
    let pool = ctx.pool.clone();
    let key = id.clone();
    let cancelled = blocking(move || {
        let points = store.study_points(&key)?;
        // A finished study stays what it is (succeeded, or with its failures): nothing to
        // cancel.
        if points.iter().all(|p| p.state.is_terminal()) {
            return Ok(Err(points.len()));
        }
        if !store.mark_study_cancelled(&key)? {
            return Ok(Ok(None));
        }
        let mut n = 0usize;
        for p in points {
            if p.state.is_terminal() || store.job_in_other_live_study(&p.job_id, &key)? {
                continue;
            }
            let owner = store.get(&p.job_id)?.map(|r| r.owner).unwrap_or_default();
            if client.may_cancel(&owner) {
                pool.cancel(&p.job_id)?;
                n += 1;
            }
        }
        Ok::<_, crate::service::store::StoreError>(Ok(Some(n)))
    })
    .await??;
    let cancelled = match cancelled {
        Ok(c) => c,
        Err(points) => {
            let status = study_status(&ctx, &id).await?;
            return Err(ApiError::new(
                StatusCode::CONFLICT,
                "already-finished",
                "The study has already finished",
                format!(
                    "study `{id}` has finished ({points} points: {} succeeded, {} failed, {} \
                     cancelled); nothing to cancel",
                    status.points.succeeded, status.points.failed, status.points.cancelled
                ),
            ));
        }
    };
    let Some(n) = cancelled else {
        return Err(ApiError::new(
            StatusCode::CONFLICT,
            "already-cancelled",
            "The study was already cancelled",
            format!("study `{id}` was cancelled before"),
        ));
    };
    tracing::info!(study = %id, jobs = n, "study cancelled");
    // Running points stop at their next spin point: give them a moment, as a job's cancel does.
    let deadline = tokio::time::Instant::now() + std::time::Duration::from_secs(2);
    let mut status = study_status(&ctx, &id).await?;
    while status.points.running > 0 && tokio::time::Instant::now() < deadline {
        tokio::time::sleep(std::time::Duration::from_millis(50)).await;
        status = study_status(&ctx, &id).await?;
    }
    let code = if status.points.running > 0 {
        StatusCode::ACCEPTED
    } else {
        StatusCode::OK
    };
    Ok((code, Json(status)).into_response())
}
