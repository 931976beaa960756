//! `ApiPath<T>`: axum's `Path` whose rejections are problems naming `/path/NAME` (a
//! percent-decoded parameter that is not UTF-8, a value of the wrong type).

use crate::service::problem::ApiError;
use axum::extract::path::ErrorKind;
use axum::extract::rejection::PathRejection;
use axum::extract::{FromRequestParts, Path};
use axum::http::request::Parts;
use axum::http::StatusCode;
use serde::de::DeserializeOwned;

/// Path parameters deserialized into `T`.
pub struct ApiPath<T>(pub T);

impl<T, S> FromRequestParts<S> for ApiPath<T>
where
    T: DeserializeOwned + Send,
    S: Send + Sync,
{
    type Rejection = ApiError;

    async fn from_request_parts(parts: &mut Parts, state: &S) -> Result<Self, ApiError> {
        match Path::<T>::from_request_parts(parts, state).await {
            Ok(Path(value)) => Ok(ApiPath(value)),
            Err(rejection) => Err(problem(rejection)),
        }
    }
}

fn problem(rejection: PathRejection) -> ApiError {
    let PathRejection::FailedToDeserializePathParams(e) = rejection else {
        // Missing parameters: a route declared without them, not the client's fault.
        return ApiError::internal(rejection.body_text());
    };
    let text = e.body_text();
    match e.into_kind() {
        ErrorKind::InvalidUtf8InPathParam { key } => ApiError::bad_parameter(
            "path",
            &key,
            "is not valid UTF-8 once percent-decoded".to_string(),
        ),
        ErrorKind::ParseErrorAtKey {
            key,
            value,
            expected_type,
        } => ApiError::bad_parameter(
            "path",
            &key,
            format!("`{value}` is not a valid {expected_type}"),
        ),
        ErrorKind::DeserializeError {
            key,
            value,
            message,
        } => ApiError::bad_parameter("path", &key, format!("`{value}`: {message}")),
        _ => ApiError::new(
            StatusCode::BAD_REQUEST,
            "invalid-parameter",
            "A parameter is invalid",
            text,
        ),
    }
}
