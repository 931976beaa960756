//! RFC 9457 problem details (`application/problem+json`) for every error the API returns.

use crate::analysis::FieldError;
use axum::http::{header, HeaderValue, StatusCode};
use axum::response::{IntoResponse, Response};
use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

pub const PROBLEM_JSON: &str = "application/problem+json";

/// One offending input.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
pub struct ProblemField {
    /// JSON pointer (RFC 6901) into the request body, e.g. `/boom/section/angle_rad`; for
    /// query and path parameters `/query/NAME` and `/path/NAME`.
    #[schema(example = "/boom/section/angle_rad")]
    pub pointer: String,
    /// What is wrong and what is allowed.
    #[schema(
        example = "7 is out of range: allowed (0, 6.283185307179586) rad (an open arc; use closed_tube for a full circle)"
    )]
    pub message: String,
}

impl From<FieldError> for ProblemField {
    fn from(e: FieldError) -> Self {
        ProblemField {
            pointer: e.pointer,
            message: e.message,
        }
    }
}

/// An error (RFC 9457 problem details, `application/problem+json`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, ToSchema)]
#[schema(example = json!({
    "type": "urn:boomcuf:problem:invalid-input",
    "title": "The request is invalid",
    "status": 422,
    "detail": "1 field is out of range",
    "errors": [{"pointer": "/boom/section/angle_rad",
                "message": "7 is out of range: allowed (0, 6.283185307179586) rad (an open arc; use closed_tube for a full circle)"}]
}))]
pub struct Problem {
    /// A URI naming the kind of problem, `urn:boomcuf:problem:<kind>`.
    #[serde(rename = "type")]
    pub kind: String,
    pub title: String,
    /// The HTTP status code.
    pub status: u16,
    pub detail: String,
    /// The offending fields, when the problem is about the input.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub errors: Vec<ProblemField>,
}

/// A problem ready to send, with the extra headers some statuses need.
#[derive(Debug)]
pub struct ApiError {
    pub problem: Problem,
    pub retry_after_s: Option<u64>,
}

impl ApiError {
    pub fn new(status: StatusCode, kind: &str, title: &str, detail: impl Into<String>) -> Self {
        ApiError {
            problem: Problem {
                kind: format!("urn:boomcuf:problem:{kind}"),
                title: title.to_string(),
                status: status.as_u16(),
                detail: detail.into(),
                errors: Vec::new(),
            },
            retry_after_s: None,
        }
    }

    pub fn with_errors(mut self, errors: Vec<ProblemField>) -> Self {
        self.problem.errors = errors;
        self
    }

    pub fn retry_after(mut self, seconds: u64) -> Self {
        self.retry_after_s = Some(seconds);
        self
    }

    pub fn status(&self) -> StatusCode {
        StatusCode::from_u16(self.problem.status).unwrap_or(StatusCode::INTERNAL_SERVER_ERROR)
    }

    /// 400: the body is not a request (malformed JSON, wrong type, unknown field).
    pub fn malformed(pointer: String, message: String) -> Self {
        ApiError::new(
            StatusCode::BAD_REQUEST,
            "malformed-input",
            "The request body is not a valid analysis request",
            format!("{pointer}: {message}"),
        )
        .with_errors(vec![ProblemField { pointer, message }])
    }

    /// 422: well-formed, but values out of their allowed ranges.
    pub fn invalid(errors: Vec<FieldError>) -> Self {
        let errors: Vec<ProblemField> = errors.into_iter().map(ProblemField::from).collect();
        let n = errors.len();
        ApiError::new(
            StatusCode::UNPROCESSABLE_ENTITY,
            "invalid-input",
            "The request is invalid",
            if n == 1 {
                "1 field is out of range".to_string()
            } else {
                format!("{n} fields are out of range")
            },
        )
        .with_errors(errors)
    }

    /// 400 for a query or path parameter.
    pub fn bad_parameter(location: &str, name: &str, message: String) -> Self {
        let pointer = format!("/{location}/{name}");
        ApiError::new(
            StatusCode::BAD_REQUEST,
            "invalid-parameter",
            "A parameter is invalid",
            format!("{location} parameter `{name}`: {message}"),
        )
        .with_errors(vec![ProblemField { pointer, message }])
    }

    pub fn not_found(detail: impl Into<String>) -> Self {
        ApiError::new(StatusCode::NOT_FOUND, "not-found", "Not found", detail)
    }

    pub fn internal(detail: impl Into<String>) -> Self {
        ApiError::new(
            StatusCode::INTERNAL_SERVER_ERROR,
            "internal",
            "Internal error",
            detail,
        )
    }
}

impl IntoResponse for ApiError {
    fn into_response(self) -> Response {
        let status = self.status();
        let body = serde_json::to_vec(&self.problem).unwrap_or_default();
        let mut resp = (status, body).into_response();
        let headers = resp.headers_mut();
        headers.insert(header::CONTENT_TYPE, HeaderValue::from_static(PROBLEM_JSON));
        if let Some(s) = self.retry_after_s {
            headers.insert(header::RETRY_AFTER, HeaderValue::from(s));
        }
        resp
    }
}

impl From<super::store::StoreError> for ApiError {
    fn from(e: super::store::StoreError) -> Self {
        tracing::error!(error = %e, "store error");
        match e {
            super::store::StoreError::Unavailable { .. } => ApiError::new(
                StatusCode::SERVICE_UNAVAILABLE,
                "store-unavailable",
                "The job store is unavailable",
                e.to_string(),
            ),
            super::store::StoreError::Sql(ref sql)
                if matches!(
                    sql.sqlite_error_code(),
                    Some(
                        rusqlite::ErrorCode::DatabaseCorrupt
                            | rusqlite::ErrorCode::NotADatabase
                            | rusqlite::ErrorCode::DiskFull
                            | rusqlite::ErrorCode::SystemIoFailure
                            | rusqlite::ErrorCode::ReadOnly
                    )
                ) =>
            {
                ApiError::new(
                    StatusCode::SERVICE_UNAVAILABLE,
                    "store-unavailable",
                    "The job store is unavailable",
                    format!(
                        "the job store cannot be read or written: {e} (damaged, full or \
                         read-only; GET /readyz names the cause)"
                    ),
                )
            }
            e => ApiError::internal(format!("the job store failed: {e}")),
        }
    }
}
