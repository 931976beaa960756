//! Typed query strings: `ApiQuery<T>` deserializes the query into `T` (serde, unknown keys
//! rejected) and answers problems as `400` problem+json naming `/query/NAME`; each query type
//! then checks its ranges.

use crate::service::problem::ApiError;
use crate::service::store::JobState;
use axum::extract::FromRequestParts;
use axum::http::request::Parts;
use serde::de::DeserializeOwned;
use serde::Deserialize;
use utoipa::IntoParams;

/// A query string deserialized into `T`.
pub struct ApiQuery<T>(pub T);

/// A query type: the names it accepts (for the unknown-parameter message) and what each
/// allows (for the parse-error message).
pub trait QueryParams: DeserializeOwned {
    /// The parameters accepted.
    const NAMES: &'static [&'static str];
    /// What a parameter allows, e.g. `1..=100`.
    fn allowed(name: &str) -> &'static str;
}

impl<T: QueryParams, S: Send + Sync> FromRequestParts<S> for ApiQuery<T> {
    type Rejection = ApiError;

    async fn from_request_parts(parts: &mut Parts, _state: &S) -> Result<Self, ApiError> {
        let query = parts.uri.query().unwrap_or("");
        parse::<T>(query).map(ApiQuery)
    }
}

/// Parses a query string into `T`, with the problem `/query/NAME` on failure.
pub fn parse<T: QueryParams>(query: &str) -> Result<T, ApiError> {
    let mut seen: Vec<String> = Vec::new();
    for (key, _) in form_urlencoded::parse(query.as_bytes()) {
        // Unknown ones are refused as such below.
        if T::NAMES.contains(&key.as_ref()) && seen.iter().any(|k| *k == key) {
            let allowed = T::allowed(&key);
            return Err(ApiError::bad_parameter(
                "query",
                &key,
                if allowed.is_empty() {
                    "is given more than once; give it once".to_string()
                } else {
                    format!("is given more than once; give it once (allowed {allowed})")
                },
            ));
        }
        seen.push(key.into_owned());
    }
    let pairs = form_urlencoded::parse(query.as_bytes());
    let de = serde_urlencoded::Deserializer::new(pairs);
    serde_path_to_error::deserialize::<_, T>(de).map_err(|e| {
        let field = e.path().to_string();
        let inner = e.into_inner().to_string();
        match unknown_field(&inner) {
            Some(name) => ApiError::bad_parameter(
                "query",
                &name,
                format!("unknown parameter (allowed: {})", T::NAMES.join(", ")),
            ),
            None => {
                let value = value_of(query, &field).unwrap_or_default();
                ApiError::bad_parameter(
                    "query",
                    &field,
                    format!(
                        "`{value}` is not valid (allowed {}): {inner}",
                        T::allowed(&field)
                    ),
                )
            }
        }
    })
}

/// The key of serde's "unknown field `key`, expected ..." message.
fn unknown_field(message: &str) -> Option<String> {
    let rest = message.strip_prefix("unknown field `")?;
    rest.split_once('`').map(|(name, _)| name.to_string())
}

fn value_of(query: &str, name: &str) -> Option<String> {
    form_urlencoded::parse(query.as_bytes())
        .find(|(k, _)| k == name)
        .map(|(_, v)| v.into_owned())
}

/// `lo <= v <= hi`, or `400` naming the parameter.
pub fn in_range(name: &str, v: usize, lo: usize, hi: usize) -> Result<usize, ApiError> {
    if (lo..=hi).contains(&v) {
        Ok(v)
    } else {
        Err(ApiError::bad_parameter(
            "query",
            name,
            format!("{v} is out of range: allowed {lo}..={hi}"),
        ))
    }
}

/// Query of `GET /v1/analyses/{id}/modes/{k}`.
#[derive(Debug, Default, Deserialize, IntoParams)]
#[serde(deny_unknown_fields)]
#[into_params(parameter_in = Query)]
pub struct ModeShapeQuery {
    /// Spin rate [rad/s], in [0, 1e4]; the nearest sweep point is used. Default: the first.
    pub spin: Option<f64>,
    /// Stations along the boom, 2..=1001 (default 41).
    pub stations: Option<usize>,
    /// Points across the section, 2..=201 (default 13).
    pub points: Option<usize>,
}

/// Query of `GET /v1/analyses/{id}/modal-model`.
#[derive(Debug, Default, Deserialize, IntoParams)]
#[serde(deny_unknown_fields)]
#[into_params(parameter_in = Query)]
pub struct ModalModelQuery {
    /// Spin rate the clamped modes are computed at [rad/s], in [0, 1e4]. Default: the
    /// analysis' first spin rate.
    pub spin: Option<f64>,
    /// Modes kept per boom, 1..=200 (default, or more than a boom's component basis holds:
    /// every mode of its basis).
    pub modes: Option<usize>,
    /// `json` (the default) or `42` (the 42 simulator's flexible-body file).
    pub format: Option<String>,
}

impl QueryParams for ModalModelQuery {
    const NAMES: &'static [&'static str] = &["spin", "modes", "format"];
    fn allowed(name: &str) -> &'static str {
        match name {
            "spin" => "a spin rate in [0, 1e4] rad/s",
            "modes" => "1..=200",
            "format" => "json, 42",
            _ => "",
        }
    }
}

impl QueryParams for ModeShapeQuery {
    const NAMES: &'static [&'static str] = &["spin", "stations", "points"];
    fn allowed(name: &str) -> &'static str {
        match name {
            "spin" => "a spin rate in [0, 1e4] rad/s",
            "stations" => "2..=1001",
            "points" => "2..=201",
            _ => "",
        }
    }
}

/// Query of `GET /v1/analyses/{id}/campbell.svg`.
#[derive(Debug, Default, Deserialize, IntoParams)]
#[serde(deny_unknown_fields)]
#[into_params(parameter_in = Query)]
pub struct CampbellQuery {
    /// The model drawn: `satellite` (the coupled satellite; the default where the result has
    /// one) or `clamped` (the boom clamped at a hub of prescribed spin; a satellite's first
    /// boom at its mount).
    pub model: Option<String>,
    /// Spin-rate unit of the abscissa: `rad_s` (default) or `rpm`.
    pub spin_unit: Option<String>,
    /// Frame of the frequencies: `rotating` (default) or `inertial` (the coupled satellite's
    /// whirling modes seen from inertial space).
    pub frame: Option<String>,
    /// Lower end of the frequency axis [Hz], >= 0 (default 0).
    pub f_min_hz: Option<f64>,
    /// Upper end of the frequency axis [Hz], above `f_min_hz` (default: the highest
    /// frequency drawn, rounded up).
    pub f_max_hz: Option<f64>,
    /// Ends of the spin axis [rad/s, whichever `spin_unit` draws], 0..=1e6 (default: the
    /// sweep's lowest and highest rate); curves outside are clipped.
    pub spin_min_rad_s: Option<f64>,
    pub spin_max_rad_s: Option<f64>,
    /// Only the branches that hold one of the `modes` lowest modes at some spin point,
    /// 1..=the result's modes (default: every branch).
    pub modes: Option<usize>,
    /// Picture width [px], 240..=4000 (default 720).
    pub width: Option<f64>,
    /// Picture height [px], 240..=4000 (default 480).
    pub height: Option<f64>,
}

impl QueryParams for CampbellQuery {
    const NAMES: &'static [&'static str] = &[
        "model",
        "spin_unit",
        "frame",
        "f_min_hz",
        "f_max_hz",
        "spin_min_rad_s",
        "spin_max_rad_s",
        "modes",
        "width",
        "height",
    ];
    fn allowed(name: &str) -> &'static str {
        match name {
            "model" => "satellite or clamped",
            "spin_unit" => "rad_s or rpm",
            "frame" => "rotating or inertial",
            "f_min_hz" | "f_max_hz" => "a frequency >= 0 Hz",
            "spin_min_rad_s" | "spin_max_rad_s" => "a spin rate in 0..=1e6 rad/s",
            "modes" => "1..=the result's modes",
            "width" | "height" => "240..=4000 px",
            _ => "",
        }
    }
}

/// Query of `GET /v1/analyses/{id}/campbell.csv`.
#[derive(Debug, Default, Deserialize, IntoParams)]
#[serde(deny_unknown_fields)]
#[into_params(parameter_in = Query)]
pub struct CampbellCsvQuery {
    /// The model tabulated: `satellite` (default where the result has one) or `clamped`.
    pub model: Option<String>,
    /// Frame of the frequencies: `rotating` (default) or `inertial` (coupled satellite).
    pub frame: Option<String>,
    /// Only the branches that hold one of the `modes` lowest modes at some spin point,
    /// 1..=the result's modes (default: every branch).
    pub modes: Option<usize>,
}

impl QueryParams for CampbellCsvQuery {
    const NAMES: &'static [&'static str] = &["model", "frame", "modes"];
    fn allowed(name: &str) -> &'static str {
        CampbellQuery::allowed(name)
    }
}

/// Query of `GET /v1/analyses`.
#[derive(Debug, Default, Deserialize, IntoParams)]
#[serde(deny_unknown_fields)]
#[into_params(parameter_in = Query)]
pub struct ListQuery {
    /// Only these statuses, comma-separated (e.g. `queued,running`).
    pub status: Option<String>,
    /// Page size, 1..=100 (default 20).
    pub limit: Option<usize>,
    /// `next_cursor` of the previous page.
    pub cursor: Option<String>,
    /// Only the jobs with exactly this label (case and every character as submitted; no
    /// prefix or pattern matching): 1 to 200 characters, no control characters.
    pub label: Option<String>,
}

impl QueryParams for ListQuery {
    const NAMES: &'static [&'static str] = &["status", "limit", "cursor", "label"];
    fn allowed(name: &str) -> &'static str {
        match name {
            "limit" => "1..=100",
            "status" => "queued, running, succeeded, failed, cancelled",
            "cursor" => "a next_cursor returned by this API",
            "label" => crate::service::label::LABEL_RULE,
            _ => "",
        }
    }
}

impl ListQuery {
    /// The statuses asked for, each once, in the order given.
    pub fn states(&self) -> Result<Vec<JobState>, ApiError> {
        let mut states = Vec::new();
        let Some(s) = &self.status else {
            return Ok(states);
        };
        if s.trim().is_empty() {
            return Err(ApiError::bad_parameter(
                "query",
                "status",
                format!("is empty (allowed: {})", Self::allowed("status")),
            ));
        }
        for part in s.split(',').map(str::trim) {
            let st = JobState::parse(part).ok_or_else(|| {
                ApiError::bad_parameter(
                    "query",
                    "status",
                    format!(
                        "`{part}` is not a status (allowed: {})",
                        Self::allowed("status")
                    ),
                )
            })?;
            if !states.contains(&st) {
                states.push(st);
            }
        }
        Ok(states)
    }

    /// The label asked for, checked as a submission's is.
    pub fn label(&self) -> Result<Option<&str>, ApiError> {
        match self.label.as_deref() {
            None => Ok(None),
            Some(l) => match crate::service::label::label_problem(l) {
                None => Ok(Some(l)),
                Some(why) => Err(ApiError::bad_parameter("query", "label", why)),
            },
        }
    }

    /// The cursor as the sequence number it encodes.
    pub fn before(&self) -> Result<Option<i64>, ApiError> {
        self.cursor
            .as_ref()
            .map(|c| {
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
                    })
            })
            .transpose()
    }
}

/// Query of `GET /v1/studies/{id}/table`.
#[derive(Debug, Default, Deserialize, IntoParams)]
#[serde(deny_unknown_fields)]
#[into_params(parameter_in = Query)]
pub struct StudyTableQuery {
    /// `json` or `csv`. Default: `csv` when `Accept` names `text/csv`, else `json`.
    pub format: Option<String>,
}

impl QueryParams for StudyTableQuery {
    const NAMES: &'static [&'static str] = &["format"];
    fn allowed(name: &str) -> &'static str {
        match name {
            "format" => "json, csv",
            _ => "",
        }
    }
}

impl StudyTableQuery {
    /// CSV rather than JSON: `format`, else the `Accept` header.
    pub fn csv(&self, headers: &axum::http::HeaderMap) -> Result<bool, ApiError> {
        match self.format.as_deref().map(str::trim) {
            Some("csv") => Ok(true),
            Some("json") => Ok(false),
            Some(other) => Err(ApiError::bad_parameter(
                "query",
                "format",
                format!("`{other}` is not a format (allowed: json, csv)"),
            )),
            None => Ok(headers
                .get_all(axum::http::header::ACCEPT)
                .iter()
                .filter_map(|v| v.to_str().ok())
                .flat_map(|v| v.split(','))
                .any(|t| {
                    t.split(';')
                        .next()
                        .unwrap_or("")
                        .trim()
                        .eq_ignore_ascii_case("text/csv")
                })),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unknown_keys_and_bad_values_name_the_parameter() {
        let err = parse::<ListQuery>("limit=2&colour=red").expect_err("unknown key");
        assert_eq!(err.problem.errors[0].pointer, "/query/colour");
        assert!(err.problem.errors[0]
            .message
            .contains("allowed: status, limit, cursor, label"));
        let err = parse::<ListQuery>("limit=abc").expect_err("not a number");
        assert_eq!(err.problem.errors[0].pointer, "/query/limit");
        assert!(
            err.problem.errors[0].message.contains("`abc`"),
            "{:?}",
            err.problem
        );
        let q = parse::<ModeShapeQuery>("spin=7&stations=11").expect("valid");
        assert_eq!((q.spin, q.stations, q.points), (Some(7.0), Some(11), None));
        assert!(in_range("stations", 1, 2, 1001).is_err());
    }
}
