//! Who is calling: optional bearer tokens, and the client identity used for quotas, job
//! ownership and the logs.
//!
//! * Tokens are configured as SHA-256 hashes, never in clear: a file of `name sha256hex` lines
//!   (`--tokens-file`; `#` starts a comment) and/or `BOOMCUF_TOKENS="name:sha256hex,..."`.
//! * A request's `Authorization: Bearer <token>` is hashed and compared with every configured
//!   hash in constant time (`subtle`); the match gives the token's *name*, which is what the
//!   quotas, the job owner and the logs use. The token itself is never stored or logged.
//! * With tokens configured, everything under `/v1` needs one (`401` problem with
//!   `WWW-Authenticate: Bearer`); health, readiness, metrics, the OpenAPI document and `/docs`
//!   stay open. Without tokens the client is the peer address (`addr:IP`).

use super::metrics::Metrics;
use super::problem::ApiError;
use axum::extract::{ConnectInfo, FromRequestParts, Request, State};
use axum::http::request::Parts;
use axum::http::{header, HeaderMap, HeaderValue, StatusCode};
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};
use sha2::{Digest, Sha256};
use std::net::{IpAddr, SocketAddr};
use std::path::Path;
use std::sync::atomic::Ordering;
use std::sync::Arc;
use subtle::ConstantTimeEq;

/// The longest token name.
pub const MAX_NAME_CHARS: usize = 64;

/// One configured token: its name and the SHA-256 of the token.
#[derive(Clone)]
struct Token {
    name: String,
    hash: [u8; 32],
}

/// The configured tokens (none: authentication is off).
#[derive(Clone, Default)]
pub struct Tokens {
    tokens: Vec<Token>,
}

impl std::fmt::Debug for Tokens {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let names: Vec<&str> = self.tokens.iter().map(|t| t.name.as_str()).collect();
        f.debug_struct("Tokens").field("names", &names).finish()
    }
}

fn valid_name(name: &str) -> bool {
    !name.is_empty()
        && name.chars().count() <= MAX_NAME_CHARS
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '.' | '_' | '-'))
}

fn parse_hash(hex: &str) -> Option<[u8; 32]> {
    if hex.len() != 64 || !hex.is_ascii() {
        return None;
    }
    let mut out = [0u8; 32];
    for (i, byte) in out.iter_mut().enumerate() {
        *byte = u8::from_str_radix(&hex[2 * i..2 * i + 2], 16).ok()?;
    }
    Some(out)
}

fn token(name: &str, hash: &str, at: &str) -> Result<Token, String> {
    if !valid_name(name) {
        return Err(format!(
            "{at}: token name `{}` is not valid: allowed 1 to {MAX_NAME_CHARS} characters of \
             A-Z a-z 0-9 . _ -",
            name.escape_debug()
        ));
    }
    let hash = parse_hash(hash).ok_or_else(|| {
        format!(
            "{at}: the hash of `{name}` must be the SHA-256 of the token as 64 hex digits \
             (e.g. `printf %s \"$TOKEN\" | sha256sum`)"
        )
    })?;
    Ok(Token {
        name: name.to_string(),
        hash,
    })
}

/// SHA-256 of a presented token.
pub fn hash_token(token: &str) -> [u8; 32] {
    Sha256::digest(token.as_bytes()).into()
}

impl Tokens {
    /// The tokens of `--tokens-file` and `--tokens` / `BOOMCUF_TOKENS` together; errors name
    /// the file and line, or the list entry.
    pub fn load(file: Option<&Path>, list: Option<&str>) -> Result<Tokens, String> {
        let mut tokens = Vec::new();
        if let Some(path) = file {
            let text = std::fs::read_to_string(path)
                .map_err(|e| format!("--tokens-file {}: {e}", path.display()))?;
            let from_file = Tokens::parse_file(&path.display().to_string(), &text)?;
            if from_file.tokens.is_empty() {
                return Err(format!(
                    "--tokens-file {}: no tokens in the file (lines `name sha256hex`)",
                    path.display()
                ));
            }
            tokens.extend(from_file.tokens);
        }
        if let Some(list) = list.filter(|l| !l.trim().is_empty()) {
            tokens.extend(Tokens::parse_list(list)?.tokens);
        }
        for (i, t) in tokens.iter().enumerate() {
            if tokens[..i].iter().any(|u| u.name == t.name) {
                return Err(format!(
                    "the token name `{}` is configured twice (--tokens-file and --tokens / \
                     BOOMCUF_TOKENS together must name each token once)",
                    t.name
                ));
            }
        }
        Ok(Tokens { tokens })
    }

    /// Lines `name sha256hex`; blank lines and `#` comments (whole-line or trailing) allowed.
    pub fn parse_file(source: &str, text: &str) -> Result<Tokens, String> {
        let mut tokens = Vec::new();
        for (n, line) in text.lines().enumerate() {
            let line = line.split('#').next().unwrap_or("").trim();
            if line.is_empty() {
                continue;
            }
            let at = format!("{source}:{}", n + 1);
            let mut words = line.split_whitespace();
            match (words.next(), words.next(), words.next()) {
                (Some(name), Some(hash), None) => tokens.push(token(name, hash, &at)?),
                _ => {
                    return Err(format!(
                        "{at}: expected `name sha256hex` (two words), found `{}`",
                        line.escape_debug()
                    ))
                }
            }
        }
        Ok(Tokens { tokens })
    }

    /// `name:sha256hex,name:sha256hex,...` (the form of `BOOMCUF_TOKENS`).
    pub fn parse_list(text: &str) -> Result<Tokens, String> {
        let mut tokens = Vec::new();
        for (n, entry) in text.split(',').enumerate() {
            let entry = entry.trim();
            if entry.is_empty() {
                continue;
            }
            let at = format!("--tokens / BOOMCUF_TOKENS entry {}", n + 1);
            let (name, hash) = entry.split_once(':').ok_or_else(|| {
                format!(
                    "{at}: expected `name:sha256hex`, found `{}`",
                    entry.escape_debug()
                )
            })?;
            tokens.push(token(name.trim(), hash.trim(), &at)?);
        }
        Ok(Tokens { tokens })
    }

    pub fn is_empty(&self) -> bool {
        self.tokens.is_empty()
    }

    pub fn len(&self) -> usize {
        self.tokens.len()
    }

    /// The name of the token `presented`, if it is one. Its hash is compared with every
    /// configured hash, each in constant time, so the time taken does not depend on how much
    /// of a hash matched.
    pub fn verify(&self, presented: &str) -> Option<&str> {
        let hash = hash_token(presented);
        let mut found = None;
        for t in &self.tokens {
            if bool::from(t.hash.ct_eq(&hash)) {
                found = Some(t.name.as_str());
            }
        }
        found
    }
}

/// Who made a request: the token's name (`token:NAME`) or the peer address (`addr:IP`).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Client {
    /// `token:NAME` or `addr:IP`: the job owner and the quota key.
    pub id: String,
    /// True when it presented a valid token (tokens are configured).
    pub authenticated: bool,
    /// Most jobs it may have waiting in the queue (`--max-queued-per-client`).
    pub max_queued: usize,
}

impl Client {
    pub fn token(name: &str, max_queued: usize) -> Client {
        Client {
            id: format!("token:{name}"),
            authenticated: true,
            max_queued,
        }
    }

    pub fn address(ip: Option<IpAddr>, max_queued: usize) -> Client {
        Client {
            id: match ip {
                Some(ip) => format!("addr:{}", ip.to_canonical()),
                None => "addr:unknown".to_string(),
            },
            authenticated: false,
            max_queued,
        }
    }

    /// May this client cancel a job owned by `owner`? Only checked when tokens are
    /// configured; jobs stored before owners were recorded (`""`) are anybody's.
    pub fn may_cancel(&self, owner: &str) -> bool {
        !self.authenticated || owner.is_empty() || owner == self.id
    }
}

impl<S: Send + Sync> FromRequestParts<S> for Client {
    type Rejection = ApiError;

    async fn from_request_parts(parts: &mut Parts, _state: &S) -> Result<Self, ApiError> {
        parts
            .extensions
            .get::<Client>()
            .cloned()
            .ok_or_else(|| ApiError::internal("the request has no client identity"))
    }
}

/// What the authentication middleware needs.
pub struct Access {
    pub tokens: Tokens,
    pub max_queued_per_client: usize,
    pub metrics: Arc<Metrics>,
    /// Submissions per client and minute (`--max-submissions-per-minute`).
    pub submissions: SubmissionRate,
}

/// A token bucket per client: `per_minute` submissions a minute, in bursts of as many
/// (0: no limit). Clients with a full bucket are forgotten when the map grows large.
pub struct SubmissionRate {
    per_minute: u32,
    buckets: std::sync::Mutex<std::collections::HashMap<String, (f64, std::time::Instant)>>,
}

/// Clients remembered before those with a full bucket are dropped.
const RATE_CLIENTS_MAX: usize = 10_000;

impl SubmissionRate {
    pub fn new(per_minute: u32) -> SubmissionRate {
        SubmissionRate {
            per_minute,
            buckets: Default::default(),
        }
    }

    /// Takes one submission of `client`'s; refused: 429 naming the limit, with the seconds
    /// until the next one is allowed as `Retry-After`.
    pub fn take(&self, client: &str) -> Result<(), ApiError> {
        if self.per_minute == 0 {
            return Ok(());
        }
        let cap = f64::from(self.per_minute);
        let per_s = cap / 60.0;
        let now = std::time::Instant::now();
        let mut buckets = self.buckets.lock().unwrap_or_else(|e| e.into_inner());
        if buckets.len() >= RATE_CLIENTS_MAX {
            buckets.retain(|_, (tokens, at)| {
                *tokens + now.duration_since(*at).as_secs_f64() * per_s < cap
            });
        }
        let (tokens, at) = buckets.entry(client.to_string()).or_insert((cap, now));
        *tokens = (*tokens + now.duration_since(*at).as_secs_f64() * per_s).min(cap);
        *at = now;
        if *tokens >= 1.0 {
            *tokens -= 1.0;
            return Ok(());
        }
        let wait_s = ((1.0 - *tokens) / per_s).ceil().max(1.0) as u64;
        Err(ApiError::new(
            StatusCode::TOO_MANY_REQUESTS,
            "rate-limited",
            "Too many submissions",
            format!(
                "{client} may submit {} times a minute (--max-submissions-per-minute); retry \
                 in {wait_s} s",
                self.per_minute
            ),
        )
        .retry_after(wait_s))
    }
}

/// Paths that need a token when tokens are configured: everything under `/v1`.
pub fn needs_token(path: &str) -> bool {
    path == "/v1" || path.starts_with("/v1/")
}

/// The token of an `Authorization: Bearer <token>` header.
fn bearer(headers: &HeaderMap) -> Option<&str> {
    let value = headers.get(header::AUTHORIZATION)?.to_str().ok()?;
    let (scheme, token) = value.trim().split_once(' ')?;
    let token = token.trim();
    (scheme.eq_ignore_ascii_case("bearer") && !token.is_empty()).then_some(token)
}

fn unauthorized(detail: &str, invalid: bool) -> Response {
    let mut resp = ApiError::new(
        StatusCode::UNAUTHORIZED,
        "unauthorized",
        "Authentication required",
        detail,
    )
    .into_response();
    let challenge = if invalid {
        "Bearer realm=\"boomcuf\", error=\"invalid_token\""
    } else {
        "Bearer realm=\"boomcuf\""
    };
    resp.headers_mut().insert(
        header::WWW_AUTHENTICATE,
        HeaderValue::from_static(challenge),
    );
    resp
}

/// Middleware: identifies the client (token or peer address), refuses `/v1` requests without
/// a valid token when tokens are configured, and records the client in the request's span.
pub async fn authenticate(
    State(access): State<Arc<Access>>,
    mut req: Request,
    next: Next,
) -> Response {
    let peer = req
        .extensions()
        .get::<ConnectInfo<SocketAddr>>()
        .map(|c| c.0.ip());
    let quota = access.max_queued_per_client;
    let client = if access.tokens.is_empty() {
        Client::address(peer, quota)
    } else {
        let guarded = needs_token(req.uri().path());
        match bearer(req.headers()).map(|t| access.tokens.verify(t)) {
            Some(Some(name)) => Client::token(name, quota),
            presented if guarded => {
                access.metrics.auth_failures.fetch_add(1, Ordering::Relaxed);
                let invalid = presented.is_some();
                let why = if invalid {
                    "the bearer token is not valid"
                } else {
                    "this resource needs `Authorization: Bearer <token>`"
                };
                tracing::warn!(peer = ?peer, reason = why, "authentication failed");
                return unauthorized(why, invalid);
            }
            _ => Client::address(peer, quota),
        }
    };
    tracing::Span::current().record("client", client.id.as_str());
    req.extensions_mut().insert(client);
    next.run(req).await
}

/// The OpenAPI side: the optional bearer scheme, and the `401` (every `/v1` operation), `403`
/// (cancel) and `429` (submit) answers.
pub struct SecurityAddon;

impl utoipa::Modify for SecurityAddon {
    fn modify(&self, openapi: &mut utoipa::openapi::OpenApi) {
        let components = openapi.components.get_or_insert_with(Default::default);
        components.add_security_scheme("bearer", bearer_scheme());
        for (path, item) in openapi.paths.paths.iter_mut() {
            if !needs_token(path) {
                continue;
            }
            let ops = [
                (&mut item.get, "get"),
                (&mut item.post, "post"),
                (&mut item.delete, "delete"),
            ];
            for (op, method) in ops {
                if let Some(op) = op.as_mut() {
                    document_token_answers(op, method, path);
                }
            }
        }
    }
}

/// The optional bearer scheme.
fn bearer_scheme() -> utoipa::openapi::security::SecurityScheme {
    use utoipa::openapi::security::{HttpAuthScheme, HttpBuilder, SecurityScheme};
    SecurityScheme::Http(
        HttpBuilder::new()
            .scheme(HttpAuthScheme::Bearer)
            .description(Some(
                "Needed under /v1 only when the server is started with tokens \
                 (--tokens-file or BOOMCUF_TOKENS); without tokens the API is open.",
            ))
            .build(),
    )
}

/// A problem+json answer.
fn problem_answer(description: &str) -> utoipa::openapi::ResponseBuilder {
    use utoipa::openapi::{Content, Ref, ResponseBuilder};
    ResponseBuilder::new().description(description).content(
        "application/problem+json",
        Content::new(Some(Ref::from_schema_name("Problem"))),
    )
}

/// The `Retry-After` header of a `429`.
fn retry_after() -> utoipa::openapi::header::Header {
    use utoipa::openapi::header::Header;
    use utoipa::openapi::schema::{SchemaType, Type as OaType};
    use utoipa::openapi::Object;
    let mut h = Header::new(Object::with_type(SchemaType::Type(OaType::Integer)));
    h.description = Some("Seconds to wait before retrying".to_string());
    h
}

/// One `/v1` operation: token optional in the security list, `401`; `403` for a cancel;
/// `429` and the store's `503` for a submission.
fn document_token_answers(op: &mut utoipa::openapi::path::Operation, method: &str, path: &str) {
    use utoipa::openapi::security::SecurityRequirement;
    op.security = Some(vec![
        SecurityRequirement::default(),
        SecurityRequirement::new("bearer", Vec::<String>::new()),
    ]);
    let responses = &mut op.responses.responses;
    responses.insert(
        "401".to_string(),
        problem_answer(
            "Tokens are configured and the request has no valid `Authorization: \
             Bearer` token (`WWW-Authenticate: Bearer`)",
        )
        .build()
        .into(),
    );
    if method == "delete" {
        responses.insert(
            "403".to_string(),
            problem_answer("The job was submitted by another client (token)")
                .build()
                .into(),
        );
    }
    // Both submissions take from the client's rate (`--max-submissions-per-minute`) before
    // the body is read; an analysis also counts against the waiting-job quota.
    let too_many = match (method, path) {
        ("post", "/v1/analyses") => Some(
            "This client already has `--max-queued-per-client` jobs waiting \
             (`quota-exceeded`), or submitted more than `--max-submissions-per-minute` \
             analyses and studies in the last minute (`rate-limited`): retry after \
             `Retry-After` seconds",
        ),
        ("post", "/v1/studies") => Some(
            "This client submitted more than `--max-submissions-per-minute` analyses and \
             studies in the last minute (`rate-limited`): retry after `Retry-After` seconds",
        ),
        _ => None,
    };
    if let Some(description) = too_many {
        if let Some(utoipa::openapi::RefOr::T(r)) = responses.get_mut("503") {
            r.description.push_str(
                "; or the store is unavailable (`store-unavailable`: the database \
                 file was deleted or cannot be written; the detail names it)",
            );
        }
        responses.insert(
            "429".to_string(),
            problem_answer(description)
                .header("Retry-After", retry_after())
                .build()
                .into(),
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn hex(h: [u8; 32]) -> String {
        h.iter().map(|b| format!("{b:02x}")).collect()
    }

    #[test]
    fn file_and_list_forms() {
        let a = hex(hash_token("secret-a"));
        let b = hex(hash_token("secret-b"));
        let file = format!(
            "# comment\n\nalice {a}  # trailing\n  bob\t{}\n",
            b.to_uppercase()
        );
        let t = Tokens::parse_file("tokens", &file).unwrap();
        assert_eq!(t.len(), 2);
        assert_eq!(t.verify("secret-a"), Some("alice"));
        assert_eq!(t.verify("secret-b"), Some("bob"));
        assert_eq!(t.verify("secret-c"), None);
        assert_eq!(t.verify(&a), None, "the hash is not a token");
        let l = Tokens::parse_list(&format!(" carol:{a} , dave:{b},")).unwrap();
        assert_eq!(l.verify("secret-b"), Some("dave"));

        let e = Tokens::parse_file("f", &format!("ok {a}\nbad {}\n", &a[..63])).unwrap_err();
        assert!(e.starts_with("f:2:") && e.contains("64 hex"), "{e}");
        let e = Tokens::parse_file("f", "only-one-word\n").unwrap_err();
        assert!(e.starts_with("f:1:"), "{e}");
        let e = Tokens::parse_file("f", &format!("bad/name {a}\n")).unwrap_err();
        assert!(e.contains("bad/name"), "{e}");
        let e = Tokens::parse_list("nocolon").unwrap_err();
        assert!(e.contains("entry 1"), "{e}");
        let e = Tokens::load(None, Some(&format!("x:{a},x:{b}"))).unwrap_err();
        assert!(e.contains("`x`"), "{e}");
        assert!(Tokens::load(None, Some("  ")).unwrap().is_empty());
    }

    #[test]
    fn bearer_header_and_ownership() {
        let mut h = HeaderMap::new();
        h.insert(
            header::AUTHORIZATION,
            HeaderValue::from_static("bearer  tok en"),
        );
        assert_eq!(bearer(&h), Some("tok en"));
        h.insert(header::AUTHORIZATION, HeaderValue::from_static("Basic abc"));
        assert_eq!(bearer(&h), None);
        h.insert(header::AUTHORIZATION, HeaderValue::from_static("Bearer "));
        assert_eq!(bearer(&h), None);
        assert!(needs_token("/v1/analyses") && needs_token("/v1"));
        assert!(!needs_token("/v1x") && !needs_token("/healthz") && !needs_token("/docs/"));

        let alice = Client::token("alice", 4);
        assert!(alice.may_cancel("token:alice") && alice.may_cancel(""));
        assert!(!alice.may_cancel("token:bob"));
        let anon = Client::address(Some("::ffff:10.0.0.1".parse().unwrap()), 4);
        assert_eq!(anon.id, "addr:10.0.0.1");
        assert!(anon.may_cancel("token:bob"));
    }
}
