//! Middleware of the reliability work: request-id sanitizing, the answers to requests the
//! connection guard refused (`crate::service::wire`), and problem+json for every error body.

use super::{AppState, X_REQUEST_ID};
use crate::service::problem::ApiError;
use crate::service::wire::{printable, REFUSAL_HEADER};
use axum::extract::{Request, State};
use axum::http::{header, HeaderMap, HeaderValue, Method, StatusCode};
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};
use std::sync::atomic::Ordering;

/// The longest client request id kept.
pub const MAX_REQUEST_ID_CHARS: usize = 64;

/// A client's `x-request-id` is kept only if it is 1 to 64 characters of
/// `A-Z a-z 0-9 . _ : -` (safe to echo and to log as it is).
pub fn valid_request_id(id: &[u8]) -> bool {
    (1..=MAX_REQUEST_ID_CHARS).contains(&id.len())
        && id
            .iter()
            .all(|b| b.is_ascii_alphanumeric() || matches!(b, b'.' | b'_' | b':' | b'-'))
}

/// The client's request id that was refused, escaped and cut (for the log).
#[derive(Clone, Debug)]
pub struct RefusedRequestId(pub String);

/// Outermost: removes a client `x-request-id` that is not [`valid_request_id`] (or given
/// several times), so that the request-id layer generates one; the refused value is kept,
/// escaped, for the log line of the request.
pub async fn sanitize_request_id(mut req: Request, next: Next) -> Response {
    let values: Vec<&HeaderValue> = req.headers().get_all(X_REQUEST_ID).iter().collect();
    let refused = match values.as_slice() {
        [] => None,
        [one] if valid_request_id(one.as_bytes()) => None,
        several => Some(
            several
                .iter()
                .map(|v| printable(&String::from_utf8_lossy(v.as_bytes()), 80))
                .collect::<Vec<_>>()
                .join(", "),
        ),
    };
    if let Some(shown) = refused {
        req.headers_mut().remove(X_REQUEST_ID);
        req.extensions_mut().insert(RefusedRequestId(shown));
    }
    next.run(req).await
}

/// Answers the synthetic request that stands for one the connection guard refused (an
/// over-long target, a head too large, a malformed request, another HTTP version, a head
/// not complete in time, a declared body over the limit, a connection over a cap).
pub async fn refused_requests(State(ctx): State<AppState>, req: Request, next: Next) -> Response {
    let status = req
        .uri()
        .path()
        .strip_prefix(ctx.refused_path.as_str())
        .and_then(|rest| rest.strip_prefix('/'))
        .and_then(|code| code.parse::<u16>().ok());
    let Some(status) = status else {
        return next.run(req).await;
    };
    let detail = req
        .headers()
        .get(REFUSAL_HEADER)
        .and_then(|v| v.to_str().ok())
        .unwrap_or("the request could not be parsed")
        .to_string();
    ctx.metrics.requests_refused.fetch_add(1, Ordering::Relaxed);
    tracing::warn!(status, reason = %detail, "request refused before routing");
    let (code, kind, title) = match status {
        414 => (
            StatusCode::URI_TOO_LONG,
            "uri-too-long",
            "The request target is too long",
        ),
        431 => (
            StatusCode::REQUEST_HEADER_FIELDS_TOO_LARGE,
            "headers-too-large",
            "The request header fields are too large",
        ),
        505 => (
            StatusCode::HTTP_VERSION_NOT_SUPPORTED,
            "http-version-not-supported",
            "HTTP version not supported",
        ),
        408 => (
            StatusCode::REQUEST_TIMEOUT,
            "request-timeout",
            "The request did not arrive in time",
        ),
        413 => (
            StatusCode::PAYLOAD_TOO_LARGE,
            "body-too-large",
            "The request body is too large",
        ),
        429 => (
            StatusCode::TOO_MANY_REQUESTS,
            "too-many-connections",
            "Too many connections from this client",
        ),
        503 => (
            StatusCode::SERVICE_UNAVAILABLE,
            "too-many-connections",
            "The server has too many open connections",
        ),
        _ => (
            StatusCode::BAD_REQUEST,
            "malformed-request",
            "The request is malformed",
        ),
    };
    let mut err = ApiError::new(code, kind, title, detail);
    if matches!(status, 429 | 503) {
        err = err.retry_after(ctx.retry_after_s);
    }
    let mut resp = err.into_response();
    resp.headers_mut()
        .insert(header::CONNECTION, HeaderValue::from_static("close"));
    resp
}

/// A JSON body: a problem, or a documented JSON error body (`/readyz`'s `Readiness`).
fn is_json(headers: &HeaderMap) -> bool {
    headers
        .get(header::CONTENT_TYPE)
        .and_then(|v| v.to_str().ok())
        .map(|ct| {
            ct.split(';')
                .next()
                .unwrap_or("")
                .trim()
                .to_ascii_lowercase()
        })
        .is_some_and(|ct| ct == "application/json" || ct.ends_with("+json"))
}

/// The problem kind of a status without a more specific one.
fn kind_of(status: StatusCode) -> String {
    match status.as_u16() {
        400 => "bad-request".to_string(),
        401 => "unauthorized".to_string(),
        403 => "forbidden".to_string(),
        404 => "not-found".to_string(),
        405 => "method-not-allowed".to_string(),
        408 => "request-timeout".to_string(),
        413 => "body-too-large".to_string(),
        414 => "uri-too-long".to_string(),
        415 => "unsupported-media-type".to_string(),
        429 => "too-many-requests".to_string(),
        431 => "headers-too-large".to_string(),
        500 => "internal".to_string(),
        503 => "unavailable".to_string(),
        n => format!("http-{n}"),
    }
}

/// Every 4xx/5xx answer is a problem: an error body that is not JSON (axum's own extractor
/// rejections, the documentation UI's empty 404s) is replaced by a problem with the same
/// status, whose detail is the original text (or names the method and path when there was
/// none). The other headers (`Allow`, `Retry-After`, CORS) are kept. JSON bodies are left as
/// they are: the handlers' problems, and `/readyz`'s documented `Readiness` on 503.
pub async fn problems_for_errors(req: Request, next: Next) -> Response {
    let method = req.method().clone();
    let path = req.uri().path().to_string();
    let resp = next.run(req).await;
    let status = resp.status();
    if !(status.is_client_error() || status.is_server_error()) || is_json(resp.headers()) {
        return resp;
    }
    let (parts, body) = resp.into_parts();
    let original = axum::body::to_bytes(body, 4096)
        .await
        .ok()
        .map(|b| String::from_utf8_lossy(&b).trim().to_string())
        .filter(|t| !t.is_empty() && method != Method::HEAD);
    let detail = match original {
        Some(text) => printable(&text, 500),
        None => format!(
            "{method} {}: {}",
            printable(&path, 200),
            status.canonical_reason().unwrap_or("error")
        ),
    };
    let title = status.canonical_reason().unwrap_or("Error");
    let problem = ApiError::new(status, &kind_of(status), title, detail).into_response();
    let (mut new_parts, new_body) = problem.into_parts();
    for (name, value) in parts.headers.iter() {
        if name != header::CONTENT_TYPE && name != header::CONTENT_LENGTH {
            new_parts.headers.append(name.clone(), value.clone());
        }
    }
    Response::from_parts(new_parts, new_body)
}

/// Query parameters whose values are secrets (a token put in the URL by mistake): their
/// values are never logged.
fn is_secret_key(key: &str) -> bool {
    let k = key.to_ascii_lowercase();
    [
        "token",
        "auth",
        "key",
        "secret",
        "password",
        "passwd",
        "credential",
        "session",
    ]
    .iter()
    .any(|s| k.contains(s))
}

/// The request target for the log: the values of secret-looking query parameters replaced by
/// `REDACTED` (the rest as sent).
pub fn redacted_uri(uri: &axum::http::Uri) -> String {
    let path = uri.path();
    let Some(query) = uri.query() else {
        return path.to_string();
    };
    let parts: Vec<String> = query
        .split('&')
        .map(|pair| {
            let key = pair.split('=').next().unwrap_or("");
            let decoded: String = form_urlencoded::parse(key.as_bytes())
                .next()
                .map(|(k, _)| k.into_owned())
                .unwrap_or_default();
            if is_secret_key(&decoded) {
                format!("{key}=REDACTED")
            } else {
                pair.to_string()
            }
        })
        .collect();
    format!("{path}?{}", parts.join("&"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn request_ids() {
        for ok in ["a", "client-42.retry:3", "A_b", &"x".repeat(64)] {
            assert!(valid_request_id(ok.as_bytes()), "{ok}");
        }
        for bad in ["", "a b", "a\"b", "a\tb", "a/b", "é", &"x".repeat(65)] {
            assert!(!valid_request_id(bad.as_bytes()), "{bad}");
        }
    }

    #[test]
    fn secrets_in_the_query_are_redacted() {
        let uri: axum::http::Uri = "/v1/analyses?limit=5&access_token=abc&Api%2DKey=x&t=1"
            .parse()
            .unwrap();
        assert_eq!(
            redacted_uri(&uri),
            "/v1/analyses?limit=5&access_token=REDACTED&Api%2DKey=REDACTED&t=1"
        );
        let plain: axum::http::Uri = "/healthz".parse().unwrap();
        assert_eq!(redacted_uri(&plain), "/healthz");
    }
}
