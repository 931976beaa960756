//! `GET /v1/analyses/{id}/campbell.svg` and `.csv`: the Campbell diagram of a succeeded
//! analysis as a picture and as a table (`crate::export::campbell`), drawn from the stored
//! result on a blocking thread (the work is linear in the result's size, which the analysis
//! limits bound).

use super::jobs::{record, require_succeeded};
use super::path::ApiPath;
use super::query::{ApiQuery, CampbellCsvQuery, CampbellQuery};
use super::{blocking, AppState};
use crate::analysis::{AnalysisRequest, AnalysisResult};
use crate::export::campbell::csv::campbell_csv;
use crate::export::campbell::svg::campbell_svg;
use crate::export::campbell::{
    view, CampbellOptions, Frame, Model, OptionError, SpinUnit, View, FRAMES, MODELS,
};
use crate::service::problem::{ApiError, Problem, ProblemField};
use crate::service::store::JobState;
use axum::extract::State;
use axum::http::{header, HeaderValue, StatusCode};
use axum::response::{IntoResponse, Response};

/// The media type of the picture.
pub const SVG: &str = "image/svg+xml";
/// The media type of the table (RFC 4180 with its `header` parameter).
pub const CSV: &str = "text/csv; charset=utf-8; header=present";

/// Campbell diagram (SVG): frequencies against spin rate.
///
/// Of the coupled satellite (hub and every boom) where the result has one, else of the boom
/// clamped at a hub of prescribed spin; `model=clamped` draws a satellite's comparison
/// section (its first boom clamped at its mount). The caption says which model and frame it
/// shows and, for the satellite, the spin-stability verdict. The coupled model's nutation and
/// tilt are branches of their own; its boom branches are labelled by their class on the boom
/// that moves most, their symmetry family and hub share. `frame=inertial`: the frequencies
/// seen from inertial space; for the coupled model those of the modes that whirl, for the
/// clamped boom each mode's forward part at `f + Omega/2pi`, backward part at
/// `|f - Omega/2pi|` and part along the spin axis at `f` (each part of 10 % or more of the
/// mode's motion; `modes[].whirl` of the result).
///
/// One curve per branch (`result.branches`), coloured by its class (the first word of its
/// label: bending-x blue, bending-z orange, torsion green, axial brown, section-rotation
/// purple, distortion pink, warping cyan, any other grey) and labelled at its end; the
/// engine-order lines `f = EO Omega / 2 pi` of the request's `output.engine_orders`, labelled
/// `EO n`; divergence speeds (red dashed vertical lines), resonance crossings (circles) and
/// unstable ranges (shaded bands). A branch point that is missing or not finite is a gap.
/// The root element's `data-*` attributes give the plot box [px] and the axis ranges.
#[utoipa::path(
    get,
    path = "/v1/analyses/{id}/campbell.svg",
    tag = "analyses",
    params(("id" = String, Path, description = "Job id"), CampbellQuery),
    responses(
        (status = 200, description = "The diagram", content_type = "image/svg+xml", body = String),
        (status = 400, description = "A parameter is invalid (`errors[].pointer` names it, e.g. `/query/frame`)", body = Problem, content_type = "application/problem+json"),
        (status = 404, description = "No such job", body = Problem, content_type = "application/problem+json"),
        (status = 409, description = "The job has not succeeded", body = Problem, content_type = "application/problem+json"),
        (status = 422, description = "A parameter does not fit this result (`model=satellite` without a satellite, `frame=inertial` for a result made before whirl shares were reported, `modes` above its modes, `f_max_hz` not above `f_min_hz`, a spin axis narrower than 1e-6 of its top)", body = Problem, content_type = "application/problem+json"),
    )
)]
pub async fn campbell_svg_file(
    State(ctx): State<AppState>,
    ApiPath(id): ApiPath<String>,
    ApiQuery(q): ApiQuery<CampbellQuery>,
) -> Result<Response, ApiError> {
    let spin_unit = match q.spin_unit.as_deref() {
        None => SpinUnit::RadPerS,
        Some(s) => SpinUnit::parse(s).ok_or_else(|| {
            ApiError::bad_parameter(
                "query",
                "spin_unit",
                format!("`{s}` is not a spin unit (allowed: rad_s, rpm)"),
            )
        })?,
    };
    let options = CampbellOptions {
        model: model_of(q.model.as_deref())?,
        frame: frame_of(q.frame.as_deref())?,
        spin_unit,
        frequency_min_hz: q.f_min_hz,
        frequency_max_hz: q.f_max_hz,
        spin_min_rad_s: q.spin_min_rad_s,
        spin_max_rad_s: q.spin_max_rad_s,
        modes: q.modes,
        width_px: q.width.unwrap_or(CampbellOptions::default().width_px),
        height_px: q.height.unwrap_or(CampbellOptions::default().height_px),
        ..CampbellOptions::default()
    };
    let text = render(&ctx, &id, options, campbell_svg).await?;
    Ok(file(text, SVG, None))
}

/// Campbell diagram data (CSV): one row per spin point and branch.
///
/// Columns: `spin_rad_s`, `spin_rpm`, `branch` (id), `branch_label`, `class`, `mode_index`
/// (1-based, at that point), `frequency_hz` (rotating frame), `real_part_rad_s`, `stability`
/// (`stable`, `divergent`, `flutter`), `mode_label` (the mode's class label with its shares),
/// `model` (`satellite` or `clamped`), `frame`, `hub_share` and `whirl` (coupled model). The
/// model and frame as for the SVG.
/// The last five are empty where the branch has no point (a gap: its `frequency_hz` is `null`
/// in the result there, outside the reported modes, before its start or after its end).
/// RFC 4180 (CRLF, quoted text fields); numbers in shortest round-trip form.
#[utoipa::path(
    get,
    path = "/v1/analyses/{id}/campbell.csv",
    tag = "analyses",
    params(("id" = String, Path, description = "Job id"), CampbellCsvQuery),
    responses(
        (status = 200, description = "The table", content_type = "text/csv", body = String),
        (status = 400, description = "A parameter is invalid (`errors[].pointer` names it)", body = Problem, content_type = "application/problem+json"),
        (status = 404, description = "No such job", body = Problem, content_type = "application/problem+json"),
        (status = 409, description = "The job has not succeeded", body = Problem, content_type = "application/problem+json"),
        (status = 422, description = "A parameter does not fit this result (`model=satellite` without a satellite, `frame=inertial` for a result made before whirl shares were reported, `modes` above its modes)", body = Problem, content_type = "application/problem+json"),
    )
)]
pub async fn campbell_csv_file(
    State(ctx): State<AppState>,
    ApiPath(id): ApiPath<String>,
    ApiQuery(q): ApiQuery<CampbellCsvQuery>,
) -> Result<Response, ApiError> {
    let options = CampbellOptions {
        model: model_of(q.model.as_deref())?,
        frame: frame_of(q.frame.as_deref())?,
        modes: q.modes,
        ..CampbellOptions::default()
    };
    let text = render(&ctx, &id, options, campbell_csv).await?;
    let name = format!("campbell-{id}.csv");
    Ok(file(text, CSV, Some(&name)))
}

/// `satellite`, `clamped` or nothing (the default: the satellite where the result has one).
fn model_of(model: Option<&str>) -> Result<Option<Model>, ApiError> {
    model
        .map(|m| {
            Model::parse(m).ok_or_else(|| {
                ApiError::bad_parameter(
                    "query",
                    "model",
                    format!("`{m}` is not a model (allowed: {})", MODELS.join(", ")),
                )
            })
        })
        .transpose()
}

/// `rotating` (the default), `inertial` or nothing; whether this result can be shown in it is
/// checked with the result (`422`).
fn frame_of(frame: Option<&str>) -> Result<Frame, ApiError> {
    match frame {
        None => Ok(Frame::Rotating),
        Some(f) => Frame::parse(f).ok_or_else(|| {
            ApiError::bad_parameter(
                "query",
                "frame",
                format!("`{f}` is not a frame (allowed: {})", FRAMES.join(", ")),
            )
        }),
    }
}

/// The stored result and request of a succeeded job, the options checked against them
/// (`400` naming `/query/NAME`), and `draw` run on a blocking thread.
async fn render(
    ctx: &AppState,
    id: &str,
    mut options: CampbellOptions,
    draw: fn(&View<'_>, &CampbellOptions) -> String,
) -> Result<String, ApiError> {
    let rec = record(ctx, id).await?;
    // A cancelled job's partial result is drawn too (its caption says how much of the sweep
    // it holds); without one, the conflict of `require_succeeded`.
    let cancelled = rec.state == JobState::Cancelled;
    if !cancelled {
        require_succeeded(&rec)?;
    }
    let store = ctx.store.clone();
    let key = id.to_string();
    let input = rec.input_json.clone();
    blocking(move || {
        let text = match store.result_json(&key)? {
            Some(text) => text,
            None if cancelled => {
                return Err(require_succeeded(&rec)
                    .err()
                    .unwrap_or_else(|| ApiError::internal("a cancelled job read as succeeded")))
            }
            None => return Err(ApiError::internal("the stored result is missing")),
        };
        let result: AnalysisResult = serde_json::from_str(&text)
            .map_err(|e| ApiError::internal(format!("the stored result no longer parses: {e}")))?;
        let request: AnalysisRequest = serde_json::from_str(&input)
            .map_err(|e| ApiError::internal(format!("the stored input no longer parses: {e}")))?;
        options.engine_orders = request.output.engine_orders;
        options.check(&result).map_err(option_problem)?;
        let mut shown = view(&result, &options).map_err(option_problem)?;
        if let Some(p) = &result.partial {
            shown.caption.push_str(&format!(
                "; partial: cancelled after {} of {} spin points",
                p.points_done, p.points_total
            ));
        }
        Ok::<_, ApiError>(draw(&shown, &options))
    })
    .await?
}

/// `400` for a value out of its own range, `422` for one that conflicts with the result or
/// another option; both name `/query/NAME`.
fn option_problem(e: OptionError) -> ApiError {
    if e.conflicts {
        ApiError::new(
            StatusCode::UNPROCESSABLE_ENTITY,
            "invalid-parameter",
            "A parameter does not fit this result",
            format!("query parameter `{}`: {}", e.field, e.message),
        )
        .with_errors(vec![ProblemField {
            pointer: format!("/query/{}", e.field),
            message: e.message,
        }])
    } else {
        ApiError::bad_parameter("query", e.field, e.message)
    }
}

/// A `200` with the body, its media type and, for a download, its file name.
fn file(body: String, media_type: &'static str, download: Option<&str>) -> Response {
    let mut resp = (StatusCode::OK, body).into_response();
    let headers = resp.headers_mut();
    headers.insert(header::CONTENT_TYPE, HeaderValue::from_static(media_type));
    if let Some(name) = download {
        if let Ok(v) = HeaderValue::from_str(&format!("attachment; filename=\"{name}\"")) {
            headers.insert(header::CONTENT_DISPOSITION, v);
        }
    }
    resp
}
