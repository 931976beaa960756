//! The framing state machine of a connection ([`Tracker`], pure: no I/O): where the byte
//! stream is (request head, fixed-length body, chunk-size line, chunk data, trailers) and what
//! may go to hyper. A head is judged only once complete, parsed as hyper will parse it.

use super::printable;

/// Largest request head (request line and header fields) [bytes].
pub const MAX_HEAD_BYTES: usize = 64 * 1024;
/// Most header fields in a request head (hyper's limit too).
pub const MAX_HEADERS: usize = 100;
/// Largest `Content-Length` hyper represents (larger ones it refuses with a bare status).
const MAX_CONTENT_LENGTH: u64 = u64::MAX - 2;
/// A request line may be this much longer than its target (method, version, spaces).
const REQUEST_LINE_SLACK: usize = 64;
/// Longest chunk-size line or trailer field before the guard stops framing the connection
/// (hyper then refuses the body itself).
const MAX_CHUNK_LINE_BYTES: usize = 4096;

/// A request refused before routing: its status and why.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Refusal {
    pub status: u16,
    pub detail: String,
}

impl Refusal {
    pub(super) fn new(status: u16, detail: impl Into<String>) -> Refusal {
        Refusal {
            status,
            detail: detail.into(),
        }
    }
}

/// Where the guard is in the byte stream of a connection.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Framing {
    /// Before (or inside) a request head.
    Head,
    /// Inside a body of known length: bytes left.
    Fixed(u64),
    /// Before a chunk-size line.
    ChunkSize,
    /// Inside a chunk: bytes left.
    ChunkData(u64),
    /// The CRLF after a chunk's data.
    ChunkDataEnd,
    /// The trailer fields after the last chunk (up to an empty line).
    Trailers,
    /// Framing is no longer followed (an upgrade, or a body hyper will refuse itself).
    Passthrough,
}

/// What the guard decides about the bytes not yet passed on.
#[derive(Debug, PartialEq, Eq)]
pub enum Verdict {
    /// The first `n` bytes may go to hyper (n > 0).
    Pass(usize),
    /// Nothing can be decided before more bytes arrive.
    NeedMore,
    /// The request starting here is refused.
    Refuse(Refusal),
}

/// The framing state machine of one connection (pure: no I/O).
pub struct Tracker {
    state: Framing,
    max_uri_bytes: usize,
    /// A declared `Content-Length` above it is refused (413) before hyper sees the head.
    max_body_bytes: u64,
    /// In `Head`: how far the pending bytes were scanned for the end of the head.
    scanned: usize,
}

/// Where a connection's byte stream is, for its timeouts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    /// Between requests (or before the first one): nothing of a request pending.
    Idle,
    /// Inside a request head (some of it arrived).
    Head,
    /// Inside a request body.
    Body,
    /// No longer framed (an upgrade, or a body hyper refuses itself): no timeouts.
    Passthrough,
}

impl Tracker {
    pub fn new(max_uri_bytes: usize) -> Tracker {
        Tracker {
            state: Framing::Head,
            max_uri_bytes,
            max_body_bytes: MAX_CONTENT_LENGTH,
            scanned: 0,
        }
    }

    /// Refuses (413) a declared `Content-Length` over `max` bytes when the head is complete,
    /// before hyper answers an `Expect: 100-continue` or reads any of the body.
    pub fn with_max_body_bytes(mut self, max: u64) -> Tracker {
        self.max_body_bytes = max;
        self
    }

    /// The phase of the stream, given whether unjudged bytes of a head are pending.
    pub fn phase(&self, head_bytes_pending: bool) -> Phase {
        match self.state {
            Framing::Passthrough => Phase::Passthrough,
            Framing::Head if head_bytes_pending => Phase::Head,
            Framing::Head => Phase::Idle,
            _ => Phase::Body,
        }
    }

    /// Judges `data`, the bytes not yet passed on (the same prefix again, plus more, after a
    /// `NeedMore`).
    pub fn feed(&mut self, data: &[u8]) -> Verdict {
        if data.is_empty() {
            return Verdict::NeedMore;
        }
        match self.state {
            Framing::Head => self.head(data),
            Framing::Fixed(left) | Framing::ChunkData(left) => {
                let n = left.min(data.len() as u64);
                let rest = left - n;
                self.state = match (self.state, rest) {
                    (Framing::Fixed(_), 0) => Framing::Head,
                    (Framing::Fixed(_), r) => Framing::Fixed(r),
                    (_, 0) => Framing::ChunkDataEnd,
                    (_, r) => Framing::ChunkData(r),
                };
                Verdict::Pass(n as usize)
            }
            Framing::ChunkDataEnd => match data {
                [b'\r'] => Verdict::NeedMore,
                [b'\r', b'\n', ..] => {
                    self.state = Framing::ChunkSize;
                    Verdict::Pass(2)
                }
                _ => self.passthrough(data),
            },
            Framing::ChunkSize => match line_end(data, MAX_CHUNK_LINE_BYTES) {
                Line::Partial => Verdict::NeedMore,
                Line::TooLong => self.passthrough(data),
                Line::Complete(end) => match httparse::parse_chunk_size(&data[..end]) {
                    Ok(httparse::Status::Complete((used, size))) if used == end => {
                        self.state = if size == 0 {
                            Framing::Trailers
                        } else {
                            Framing::ChunkData(size)
                        };
                        Verdict::Pass(used)
                    }
                    _ => self.passthrough(data),
                },
            },
            Framing::Trailers => match line_end(data, MAX_CHUNK_LINE_BYTES) {
                Line::Partial => Verdict::NeedMore,
                Line::TooLong => self.passthrough(data),
                Line::Complete(end) => {
                    if matches!(&data[..end], b"\r\n" | b"\n") {
                        self.state = Framing::Head;
                    }
                    Verdict::Pass(end)
                }
            },
            Framing::Passthrough => Verdict::Pass(data.len()),
        }
    }

    fn passthrough(&mut self, data: &[u8]) -> Verdict {
        self.state = Framing::Passthrough;
        Verdict::Pass(data.len())
    }

    fn head(&mut self, data: &[u8]) -> Verdict {
        // Empty lines before the request line are allowed (RFC 9112 section 2.2).
        let start = data
            .iter()
            .position(|b| *b != b'\r' && *b != b'\n')
            .unwrap_or(data.len());
        let line_limit = self.max_uri_bytes + REQUEST_LINE_SLACK;
        let Some(line_len) = data[start..].iter().position(|b| *b == b'\n') else {
            if data.len() - start > line_limit {
                return Verdict::Refuse(self.uri_too_long());
            }
            return self.check_head_size(data.len());
        };
        let line = &data[start..start + line_len];
        let target_len = line
            .split(|b| *b == b' ')
            .nth(1)
            .map(<[u8]>::len)
            .unwrap_or(0);
        if target_len > self.max_uri_bytes || line_len > line_limit {
            return Verdict::Refuse(self.uri_too_long());
        }
        // The head ends with an empty line: "\n\n" or "\n\r\n".
        let from = self.scanned.max(start + line_len);
        let mut end = None;
        let mut i = from;
        while i < data.len() {
            if data[i] == b'\n' {
                match (data.get(i + 1), data.get(i + 2)) {
                    (Some(b'\n'), _) => {
                        end = Some(i + 2);
                        break;
                    }
                    (Some(b'\r'), Some(b'\n')) => {
                        end = Some(i + 3);
                        break;
                    }
                    (Some(b'\r'), None) | (None, _) => break,
                    _ => {}
                }
            }
            i += 1;
        }
        self.scanned = i;
        match end {
            None => self.check_head_size(data.len()),
            Some(end) if end > MAX_HEAD_BYTES => Verdict::Refuse(head_too_large()),
            Some(end) => {
                self.scanned = 0;
                match self.complete_head(&data[..end]) {
                    Ok(next) => {
                        self.state = next;
                        Verdict::Pass(end)
                    }
                    Err(r) => Verdict::Refuse(r),
                }
            }
        }
    }

    fn check_head_size(&self, len: usize) -> Verdict {
        if len > MAX_HEAD_BYTES {
            Verdict::Refuse(head_too_large())
        } else {
            Verdict::NeedMore
        }
    }

    /// The same refusal however the bytes arrived (with or without the line's end).
    fn uri_too_long(&self) -> Refusal {
        Refusal::new(
            414,
            format!(
                "the request target (path and query) is longer than the limit of {} bytes \
                 (--max-uri-bytes)",
                self.max_uri_bytes
            ),
        )
    }

    /// Parses a complete head as hyper will, and finds how its body is framed.
    fn complete_head(&self, head: &[u8]) -> Result<Framing, Refusal> {
        let mut headers = [httparse::EMPTY_HEADER; MAX_HEADERS];
        let mut req = httparse::Request::new(&mut headers);
        match req.parse(head) {
            Ok(httparse::Status::Complete(_)) => {}
            Ok(httparse::Status::Partial) => {
                return Err(Refusal::new(400, "the request head is incomplete"))
            }
            Err(e) => return Err(parse_refusal(e)),
        }
        check_target(req.path.unwrap_or(""))?;
        let (te, length) = body_headers(req.headers, req.version == Some(0))?;
        Ok(match (te, length) {
            (Some(false), _) => {
                return Err(Refusal::new(
                    400,
                    "Transfer-Encoding must end with `chunked` (no other coding is accepted)",
                ))
            }
            _ if req.method == Some("CONNECT") => Framing::Passthrough,
            (Some(true), _) => Framing::ChunkSize,
            (None, Some(n)) if n > self.max_body_bytes => {
                return Err(Refusal::new(
                    413,
                    format!(
                        "the declared body of {n} bytes (Content-Length) exceeds the limit of \
                         {} bytes (--max-body-bytes)",
                        self.max_body_bytes
                    ),
                ))
            }
            (None, Some(n)) if n > 0 => Framing::Fixed(n),
            (None, _) => Framing::Head,
        })
    }
}

/// The refusal of a head httparse cannot parse.
fn parse_refusal(e: httparse::Error) -> Refusal {
    match e {
        httparse::Error::TooManyHeaders => Refusal::new(
            431,
            format!("the request has more than {MAX_HEADERS} header fields"),
        ),
        httparse::Error::Version => Refusal::new(
            505,
            "only HTTP/1.1 and HTTP/1.0 are served (HTTP/2 and TLS belong to a \
             reverse proxy in front)",
        ),
        e => Refusal::new(400, format!("the request head is malformed: {e}")),
    }
}

/// The request target must be a URI the `http` crate accepts.
fn check_target(target: &str) -> Result<(), Refusal> {
    match axum::http::Uri::try_from(target) {
        Ok(_) => Ok(()),
        Err(e) => Err(Refusal::new(
            400,
            format!(
                "the request target `{}` is not a valid URI: {e}",
                printable(target, 80)
            ),
        )),
    }
}

/// The body's framing headers, as hyper reads them: whether `Transfer-Encoding` ends with
/// `chunked` (`None`: absent), and the `Content-Length` (ignored after `Transfer-Encoding`).
fn body_headers(
    headers: &[httparse::Header<'_>],
    http10: bool,
) -> Result<(Option<bool>, Option<u64>), Refusal> {
    let mut te: Option<bool> = None;
    let mut length: Option<u64> = None;
    for h in headers {
        if h.name.eq_ignore_ascii_case("transfer-encoding") {
            if http10 {
                return Err(Refusal::new(
                    400,
                    "an HTTP/1.0 request cannot use Transfer-Encoding",
                ));
            }
            te = Some(is_chunked(h.value));
        } else if h.name.eq_ignore_ascii_case("content-length") {
            if te.is_some() {
                continue;
            }
            let n = content_length_header(h.value)?;
            if length.is_some_and(|m| m != n) {
                return Err(Refusal::new(
                    400,
                    "the request has several different Content-Length values",
                ));
            }
            length = Some(n);
        }
    }
    Ok((te, length))
}

/// One `Content-Length` field's value, within what hyper represents.
fn content_length_header(value: &[u8]) -> Result<u64, Refusal> {
    let n = content_length(value).ok_or_else(|| {
        Refusal::new(
            400,
            format!(
                "Content-Length `{}` is not a number of bytes",
                printable(&String::from_utf8_lossy(value), 40)
            ),
        )
    })?;
    if n > MAX_CONTENT_LENGTH {
        return Err(Refusal::new(
            400,
            format!("Content-Length {n} is larger than any body this server reads"),
        ));
    }
    Ok(n)
}

fn head_too_large() -> Refusal {
    Refusal::new(
        431,
        format!("the request head (request line and header fields) exceeds {MAX_HEAD_BYTES} bytes"),
    )
}

enum Line {
    Complete(usize),
    Partial,
    TooLong,
}

/// The end (after the `\n`) of the first line of `data`.
fn line_end(data: &[u8], max: usize) -> Line {
    match data.iter().take(max).position(|b| *b == b'\n') {
        Some(i) => Line::Complete(i + 1),
        None if data.len() >= max => Line::TooLong,
        None => Line::Partial,
    }
}

/// Is the last transfer coding `chunked`?
fn is_chunked(value: &[u8]) -> bool {
    std::str::from_utf8(value)
        .ok()
        .and_then(|v| v.rsplit(',').next())
        .is_some_and(|last| last.trim().eq_ignore_ascii_case("chunked"))
}

/// A Content-Length value: digits, or a comma-separated list of equal ones.
fn content_length(value: &[u8]) -> Option<u64> {
    let text = std::str::from_utf8(value).ok()?;
    let mut found: Option<u64> = None;
    for part in text.split(',') {
        let part = part.trim();
        if part.is_empty() || !part.bytes().all(|b| b.is_ascii_digit()) {
            return None;
        }
        let n: u64 = part.parse().ok()?;
        if found.is_some_and(|m| m != n) {
            return None;
        }
        found = Some(n);
    }
    found
}
