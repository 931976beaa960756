//! The dashboard at `/`: a page and its ES modules, compiled into the binary (it works on a
//! network without internet, like the Swagger UI). Plain JavaScript, no framework and no
//! vendored library: the Campbell diagram is the service's own SVG, the mode view a 2-D
//! canvas projection (`modeview.js`), so nothing needs a GPU or a CDN.
//!
//! `GET /` answers the page to a client that accepts `text/html` (a browser) and the JSON
//! index of links to any other (`curl`, scripts). The page and assets carry a
//! Content-Security-Policy that allows only this origin's scripts, styles and API
//! (`connect-src 'self'`), no inline script or style, no framing.

use crate::service::http::system;
use crate::service::problem::ApiError;
use axum::extract::Path;
use axum::http::{header, HeaderMap, HeaderName, HeaderValue, StatusCode};
use axum::response::{IntoResponse, Response};

/// The page's policy: this origin only; `blob:` for the downloads (fetched with the token,
/// saved through an object URL); `data:` images for nothing but harmless.
pub const CONTENT_SECURITY_POLICY: &str = "default-src 'none'; script-src 'self'; \
    style-src 'self'; img-src 'self' data: blob:; connect-src 'self'; base-uri 'none'; \
    form-action 'none'; frame-ancestors 'none'";

const INDEX_HTML: &str = include_str!("index.html");

/// The assets under `/dashboard/`: name, media type, content.
const ASSETS: &[(&str, &str, &str)] = &[
    (
        "app.js",
        "text/javascript; charset=utf-8",
        include_str!("app.js"),
    ),
    (
        "api.js",
        "text/javascript; charset=utf-8",
        include_str!("api.js"),
    ),
    (
        "campbell.js",
        "text/javascript; charset=utf-8",
        include_str!("campbell.js"),
    ),
    (
        "modeview.js",
        "text/javascript; charset=utf-8",
        include_str!("modeview.js"),
    ),
    (
        "style.css",
        "text/css; charset=utf-8",
        include_str!("style.css"),
    ),
];

/// `/`: the dashboard for browsers, the JSON index of links for everything else.
pub async fn root(headers: HeaderMap) -> Response {
    let wants_html = headers
        .get_all(header::ACCEPT)
        .iter()
        .filter_map(|v| v.to_str().ok())
        .any(|v| v.contains("text/html"));
    if wants_html {
        page("text/html; charset=utf-8", INDEX_HTML)
    } else {
        system::root().await.into_response()
    }
}

/// `/dashboard/{file}`: one of [`ASSETS`], or `404`.
pub async fn asset(Path(file): Path<String>) -> Result<Response, ApiError> {
    ASSETS
        .iter()
        .find(|(name, _, _)| *name == file)
        .map(|(_, media_type, body)| page(media_type, body))
        .ok_or_else(|| ApiError::not_found(format!("no dashboard file `{file}`")))
}

/// A page or asset with its media type and the security headers. `no-cache`: revalidated on
/// every load, so a new binary's dashboard is never mixed with an old cached module.
fn page(media_type: &'static str, body: &'static str) -> Response {
    let mut resp = (StatusCode::OK, body).into_response();
    let h = resp.headers_mut();
    h.insert(header::CONTENT_TYPE, HeaderValue::from_static(media_type));
    h.insert(
        header::CONTENT_SECURITY_POLICY,
        HeaderValue::from_static(CONTENT_SECURITY_POLICY),
    );
    h.insert(
        header::X_CONTENT_TYPE_OPTIONS,
        HeaderValue::from_static("nosniff"),
    );
    h.insert(
        HeaderName::from_static("referrer-policy"),
        HeaderValue::from_static("no-referrer"),
    );
    h.insert(header::CACHE_CONTROL, HeaderValue::from_static("no-cache"));
    resp
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_module_the_page_imports_is_served() {
        let mut wanted = vec!["app.js".to_string(), "style.css".to_string()];
        for (_, _, body) in ASSETS {
            for line in body.lines().filter(|l| l.starts_with("import ")) {
                if let Some(name) = line.split("\"./").nth(1).and_then(|r| r.split('"').next()) {
                    wanted.push(name.to_string());
                }
            }
        }
        for name in wanted {
            assert!(
                ASSETS.iter().any(|(n, _, _)| *n == name),
                "`{name}` is imported but not served"
            );
            assert!(INDEX_HTML.contains("/dashboard/app.js"));
        }
    }
}
