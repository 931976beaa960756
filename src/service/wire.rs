//! The connection guard: every accepted connection is read through [`GuardedIo`], which frames
//! the HTTP/1.1 requests itself (request line, head, fixed-length and chunked bodies) so that
//! it can refuse, *before* hyper parses them, the requests hyper would answer with a bare status
//! and an empty body:
//!
//! * a request target over `--max-uri-bytes` (414; hyper's own limit is 64 KiB, and the `http`
//!   crate cannot hold a longer URI at all);
//! * a head over [`MAX_HEAD_BYTES`] or with more than [`MAX_HEADERS`] header fields (431);
//! * a malformed head, an invalid target, `Content-Length` or `Transfer-Encoding` (400);
//! * an HTTP version other than 1.0 and 1.1, e.g. HTTP/2 prior knowledge (505).
//!
//! A refused request is replaced by a synthetic `GET <refused path>/<status>` with
//! `connection: close`, which the HTTP layer answers as a problem+json, in order after the
//! requests before it on the connection, with a request id, logged and counted like any
//! response. What the client sends after it is read and dropped (so that closing the socket
//! does not reset the connection before the client has read the answer). Everything else is
//! passed to hyper unchanged; a head only once it is complete and valid.

use std::future::Future;
use std::io;
use std::net::SocketAddr;
use std::pin::Pin;
use std::sync::Arc;
use std::task::{ready, Context, Poll};
use std::time::Duration;
use tokio::io::{AsyncRead, AsyncWrite, ReadBuf};
use tokio::net::{TcpListener, TcpStream};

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
/// After a refusal, at most this much of what the client still sends is read and dropped.
const DISCARD_MAX_BYTES: usize = 4 * 1024 * 1024;
/// After a refusal, how long closing the connection waits for the client to stop sending.
const LINGER: Duration = Duration::from_secs(2);

/// A request refused before routing: its status and why.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Refusal {
    pub status: u16,
    pub detail: String,
}

impl Refusal {
    fn new(status: u16, detail: impl Into<String>) -> Refusal {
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
    /// In `Head`: how far the pending bytes were scanned for the end of the head.
    scanned: usize,
}

impl Tracker {
    pub fn new(max_uri_bytes: usize) -> Tracker {
        Tracker {
            state: Framing::Head,
            max_uri_bytes,
            scanned: 0,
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
            Err(httparse::Error::TooManyHeaders) => {
                return Err(Refusal::new(
                    431,
                    format!("the request has more than {MAX_HEADERS} header fields"),
                ))
            }
            Err(httparse::Error::Version) => {
                return Err(Refusal::new(
                    505,
                    "only HTTP/1.1 and HTTP/1.0 are served (HTTP/2 and TLS belong to a \
                     reverse proxy in front)",
                ))
            }
            Err(e) => {
                return Err(Refusal::new(
                    400,
                    format!("the request head is malformed: {e}"),
                ))
            }
        }
        let target = req.path.unwrap_or("");
        if let Err(e) = axum::http::Uri::try_from(target) {
            return Err(Refusal::new(
                400,
                format!(
                    "the request target `{}` is not a valid URI: {e}",
                    printable(target, 80)
                ),
            ));
        }
        let http10 = req.version == Some(0);
        let mut te: Option<bool> = None;
        let mut length: Option<u64> = None;
        for h in req.headers.iter() {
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
                let n = content_length(h.value).ok_or_else(|| {
                    Refusal::new(
                        400,
                        format!(
                            "Content-Length `{}` is not a number of bytes",
                            printable(&String::from_utf8_lossy(h.value), 40)
                        ),
                    )
                })?;
                if n > MAX_CONTENT_LENGTH {
                    return Err(Refusal::new(
                        400,
                        format!("Content-Length {n} is larger than any body this server reads"),
                    ));
                }
                if length.is_some_and(|m| m != n) {
                    return Err(Refusal::new(
                        400,
                        "the request has several different Content-Length values",
                    ));
                }
                length = Some(n);
            }
        }
        Ok(match (te, length) {
            (Some(false), _) => {
                return Err(Refusal::new(
                    400,
                    "Transfer-Encoding must end with `chunked` (no other coding is accepted)",
                ))
            }
            _ if req.method == Some("CONNECT") => Framing::Passthrough,
            (Some(true), _) => Framing::ChunkSize,
            (None, Some(n)) if n > 0 => Framing::Fixed(n),
            (None, _) => Framing::Head,
        })
    }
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

/// At most `max` characters of `s`, control characters escaped (for messages and logs).
pub fn printable(s: &str, max: usize) -> String {
    let mut out: String = s.chars().take(max).flat_map(char::escape_debug).collect();
    if s.chars().count() > max {
        out.push_str("...");
    }
    out
}

/// The synthetic request standing for a refused one. The detail travels in a header; it is
/// printable ASCII by construction (non-ASCII and control characters are replaced).
fn synthetic_request(refused_path: &str, r: &Refusal) -> Vec<u8> {
    let detail: String = r
        .detail
        .chars()
        .map(|c| {
            if c.is_ascii_graphic() || c == ' ' {
                c
            } else {
                '?'
            }
        })
        .collect();
    format!(
        "GET {refused_path}/{} HTTP/1.1\r\nhost: boomcuf\r\nconnection: close\r\n{REFUSAL_HEADER}: {detail}\r\n\r\n",
        r.status
    )
    .into_bytes()
}

/// The header of the synthetic request that carries the refusal's detail.
pub const REFUSAL_HEADER: &str = "x-boomcuf-refusal";

/// A connection read through the [`Tracker`].
pub struct GuardedIo<S> {
    inner: S,
    tracker: Tracker,
    refused_path: Arc<str>,
    /// Bytes read from the connection and not yet handed to hyper.
    buf: Vec<u8>,
    /// How many of them are judged and may be handed on.
    ready: usize,
    /// The synthetic request (and how much of it was handed on), after the ready bytes.
    synthetic: Option<(Vec<u8>, usize)>,
    /// A request was refused: everything after it is dropped.
    refused: bool,
    dropped: usize,
    /// The client closed its side.
    eof: bool,
    shut_down: bool,
    linger: Option<Pin<Box<tokio::time::Sleep>>>,
}

impl<S> GuardedIo<S> {
    pub fn new(inner: S, max_uri_bytes: usize, refused_path: Arc<str>) -> GuardedIo<S> {
        GuardedIo {
            inner,
            tracker: Tracker::new(max_uri_bytes),
            refused_path,
            buf: Vec::new(),
            ready: 0,
            synthetic: None,
            refused: false,
            dropped: 0,
            eof: false,
            shut_down: false,
            linger: None,
        }
    }

    pub fn inner(&self) -> &S {
        &self.inner
    }

    fn judge(&mut self) {
        while self.ready < self.buf.len() {
            match self.tracker.feed(&self.buf[self.ready..]) {
                Verdict::Pass(n) => self.ready += n,
                Verdict::NeedMore => break,
                Verdict::Refuse(r) => {
                    self.buf.truncate(self.ready);
                    self.synthetic = Some((synthetic_request(&self.refused_path, &r), 0));
                    self.refused = true;
                    break;
                }
            }
        }
    }
}

fn hand_out(src: &[u8], out: &mut ReadBuf<'_>) -> usize {
    let n = src.len().min(out.remaining());
    out.put_slice(&src[..n]);
    n
}

impl<S: AsyncRead + Unpin> GuardedIo<S> {
    /// After a refusal: reads and drops what the client still sends (never returns data).
    fn poll_discard(&mut self, cx: &mut Context<'_>) -> Poll<io::Result<()>> {
        let mut scratch = [0u8; 8192];
        while self.dropped < DISCARD_MAX_BYTES {
            let mut rb = ReadBuf::new(&mut scratch);
            match Pin::new(&mut self.inner).poll_read(cx, &mut rb) {
                Poll::Ready(Ok(())) if !rb.filled().is_empty() => {
                    self.dropped += rb.filled().len();
                }
                Poll::Ready(_) => self.dropped = DISCARD_MAX_BYTES,
                Poll::Pending => return Poll::Pending,
            }
        }
        // hyper answers the synthetic request and closes; it needs nothing more from here.
        Poll::Pending
    }
}

impl<S: AsyncRead + Unpin> AsyncRead for GuardedIo<S> {
    fn poll_read(
        self: Pin<&mut Self>,
        cx: &mut Context<'_>,
        out: &mut ReadBuf<'_>,
    ) -> Poll<io::Result<()>> {
        let this = self.get_mut();
        if out.remaining() == 0 {
            return Poll::Ready(Ok(()));
        }
        loop {
            if this.ready > 0 {
                let n = hand_out(&this.buf[..this.ready], out);
                this.buf.drain(..n);
                this.ready -= n;
                return Poll::Ready(Ok(()));
            }
            if let Some((bytes, at)) = &mut this.synthetic {
                *at += hand_out(&bytes[*at..], out);
                if *at == bytes.len() {
                    this.synthetic = None;
                }
                return Poll::Ready(Ok(()));
            }
            if this.refused {
                return this.poll_discard(cx);
            }
            if this.eof {
                // A partial request at the end: hyper sees it as the client left it.
                if !this.buf.is_empty() {
                    this.ready = this.buf.len();
                    continue;
                }
                return Poll::Ready(Ok(()));
            }
            let mut chunk = [0u8; 16384];
            let mut rb = ReadBuf::new(&mut chunk);
            ready!(Pin::new(&mut this.inner).poll_read(cx, &mut rb))?;
            if rb.filled().is_empty() {
                this.eof = true;
                continue;
            }
            this.buf.extend_from_slice(rb.filled());
            this.judge();
        }
    }
}

impl<S: AsyncRead + AsyncWrite + Unpin> AsyncWrite for GuardedIo<S> {
    fn poll_write(
        self: Pin<&mut Self>,
        cx: &mut Context<'_>,
        data: &[u8],
    ) -> Poll<io::Result<usize>> {
        Pin::new(&mut self.get_mut().inner).poll_write(cx, data)
    }

    fn poll_write_vectored(
        self: Pin<&mut Self>,
        cx: &mut Context<'_>,
        bufs: &[io::IoSlice<'_>],
    ) -> Poll<io::Result<usize>> {
        Pin::new(&mut self.get_mut().inner).poll_write_vectored(cx, bufs)
    }

    fn is_write_vectored(&self) -> bool {
        self.inner.is_write_vectored()
    }

    fn poll_flush(self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<io::Result<()>> {
        Pin::new(&mut self.get_mut().inner).poll_flush(cx)
    }

    /// After a refusal, a lingering close: the answer is sent and the write side closed, then
    /// what the client still sends is drained (up to [`LINGER`]), so that the close does not
    /// reset the connection before the client has read the answer.
    fn poll_shutdown(self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<io::Result<()>> {
        let this = self.get_mut();
        if !this.shut_down {
            ready!(Pin::new(&mut this.inner).poll_shutdown(cx))?;
            this.shut_down = true;
        }
        if !this.refused {
            return Poll::Ready(Ok(()));
        }
        let linger = this
            .linger
            .get_or_insert_with(|| Box::pin(tokio::time::sleep(LINGER)));
        let mut scratch = [0u8; 8192];
        loop {
            if this.dropped >= 2 * DISCARD_MAX_BYTES {
                return Poll::Ready(Ok(()));
            }
            let mut rb = ReadBuf::new(&mut scratch);
            match Pin::new(&mut this.inner).poll_read(cx, &mut rb) {
                Poll::Ready(Ok(())) if !rb.filled().is_empty() => {
                    this.dropped += rb.filled().len();
                }
                Poll::Ready(_) => return Poll::Ready(Ok(())),
                Poll::Pending => {
                    return match linger.as_mut().poll(cx) {
                        Poll::Ready(()) => Poll::Ready(Ok(())),
                        Poll::Pending => Poll::Pending,
                    };
                }
            }
        }
    }
}

/// The TCP listener whose connections are read through [`GuardedIo`].
pub struct GuardedListener {
    inner: TcpListener,
    max_uri_bytes: usize,
    refused_path: Arc<str>,
}

impl GuardedListener {
    pub fn new(inner: TcpListener, max_uri_bytes: usize, refused_path: &str) -> GuardedListener {
        GuardedListener {
            inner,
            max_uri_bytes,
            refused_path: Arc::from(refused_path),
        }
    }
}

impl axum::serve::Listener for GuardedListener {
    type Io = GuardedIo<TcpStream>;
    type Addr = SocketAddr;

    async fn accept(&mut self) -> (Self::Io, Self::Addr) {
        // The TcpListener impl retries (and backs off on) accept errors.
        let (stream, addr) = axum::serve::Listener::accept(&mut self.inner).await;
        let io = GuardedIo::new(stream, self.max_uri_bytes, self.refused_path.clone());
        (io, addr)
    }

    fn local_addr(&self) -> io::Result<Self::Addr> {
        self.inner.local_addr()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Feeds `input` in pieces of `step` bytes; returns the passed bytes and the refusal.
    fn run(input: &[u8], step: usize, max_uri: usize) -> (Vec<u8>, Option<Refusal>) {
        let mut t = Tracker::new(max_uri);
        let mut pending: Vec<u8> = Vec::new();
        let mut passed = Vec::new();
        for piece in input.chunks(step.max(1)) {
            pending.extend_from_slice(piece);
            loop {
                match t.feed(&pending) {
                    Verdict::Pass(n) => {
                        assert!(n > 0 && n <= pending.len());
                        passed.extend(pending.drain(..n));
                    }
                    Verdict::NeedMore => break,
                    Verdict::Refuse(r) => return (passed, Some(r)),
                }
            }
        }
        (passed, None)
    }

    fn each_split(input: &[u8], max_uri: usize) -> (Vec<u8>, Option<Refusal>) {
        let whole = run(input, input.len(), max_uri);
        for step in [1, 2, 3, 7, 64, 1000] {
            assert_eq!(run(input, step, max_uri), whole, "step {step}");
        }
        whole
    }

    #[test]
    fn frames_pipelined_requests_with_bodies() {
        let get = b"GET /a HTTP/1.1\r\nhost: x\r\n\r\n".to_vec();
        let post = b"POST /b HTTP/1.1\r\ncontent-length: 5\r\n\r\nhello".to_vec();
        let chunked = b"POST /c HTTP/1.1\r\nTransfer-Encoding: gzip, chunked\r\n\r\n\
                        3;x=y\r\nabc\r\n10\r\n0123456789abcdef\r\n0\r\nt: 1\r\n\r\n"
            .to_vec();
        let lf = b"\r\nGET /d HTTP/1.0\ncontent-length: 2\n\nok".to_vec();
        let all = [get.clone(), post, chunked, lf, get].concat();
        let (passed, refused) = each_split(&all, 100);
        assert_eq!(refused, None);
        assert_eq!(passed, all);
        // A body that looks like a long request line is a body.
        let body = "x".repeat(5000);
        let req =
            format!("POST / HTTP/1.1\r\ncontent-length: 5000\r\n\r\n{body}GET / HTTP/1.1\r\n\r\n");
        let (passed, refused) = each_split(req.as_bytes(), 100);
        assert_eq!((passed.len(), refused), (req.len(), None));
    }

    #[test]
    fn refuses_long_targets_after_the_requests_before() {
        let ok = b"GET /a HTTP/1.1\r\n\r\n".to_vec();
        let long = format!("GET /{} HTTP/1.1\r\n\r\n", "a".repeat(200));
        let (passed, refused) = each_split(&[ok.clone(), long.into_bytes()].concat(), 100);
        assert_eq!(passed, ok);
        let r = refused.unwrap();
        assert_eq!(r.status, 414);
        assert!(r.detail.contains("limit of 100 bytes"), "{r:?}");
        // At the limit: passed. No newline yet but far too long: refused without waiting.
        let at = format!("GET /{} HTTP/1.1\r\n\r\n", "a".repeat(99));
        assert_eq!(each_split(at.as_bytes(), 100).1, None);
        let endless = format!("GET /{}", "a".repeat(10_000));
        assert_eq!(run(endless.as_bytes(), 512, 100).1.unwrap().status, 414);
    }

    #[test]
    fn refuses_what_hyper_would_answer_without_a_body() {
        let status = |req: &[u8]| each_split(req, 8192).1.map(|r| r.status);
        let many: String = (0..101).map(|i| format!("h{i}: v\r\n")).collect();
        assert_eq!(
            status(format!("GET / HTTP/1.1\r\n{many}\r\n").as_bytes()),
            Some(431)
        );
        let big = format!(
            "GET / HTTP/1.1\r\nx: {}\r\n\r\n",
            "v".repeat(MAX_HEAD_BYTES)
        );
        assert_eq!(
            run(big.as_bytes(), 4096, 8192).1.map(|r| r.status),
            Some(431)
        );
        assert_eq!(status(b"GET / HTTP/2.0\r\n\r\n"), Some(505));
        assert_eq!(status(b"PRI * HTTP/2.0\r\n\r\nSM\r\n\r\n"), Some(505));
        assert_eq!(status(b"GET /\x01 HTTP/1.1\r\n\r\n"), Some(400));
        assert_eq!(status(b"GET / HTTP/1.1\r\nbad name: x\r\n\r\n"), Some(400));
        assert_eq!(
            status(b"POST / HTTP/1.1\r\ncontent-length: 1x\r\n\r\n"),
            Some(400)
        );
        assert_eq!(
            status(b"POST / HTTP/1.1\r\ncontent-length: 1\r\ncontent-length: 2\r\n\r\n"),
            Some(400)
        );
        assert_eq!(
            status(b"POST / HTTP/1.1\r\ncontent-length: 2, 2\r\n\r\nab"),
            None
        );
        assert_eq!(
            status(b"POST / HTTP/1.1\r\ncontent-length: 18446744073709551615\r\n\r\n"),
            Some(400)
        );
        assert_eq!(
            status(b"POST / HTTP/1.1\r\ntransfer-encoding: gzip\r\n\r\n"),
            Some(400)
        );
        assert_eq!(
            status(b"POST / HTTP/1.0\r\ntransfer-encoding: chunked\r\n\r\n"),
            Some(400)
        );
        // Content-Length after Transfer-Encoding is ignored, as hyper does.
        assert_eq!(
            status(b"POST / HTTP/1.1\r\ntransfer-encoding: chunked\r\ncontent-length: x\r\n\r\n0\r\n\r\n"),
            None
        );
    }

    #[test]
    fn synthetic_request_is_plain_ascii() {
        let r = Refusal::new(400, "bad `\u{1}` \u{e9}\r\nx: y");
        let text = String::from_utf8(synthetic_request("/.r/abc", &r)).unwrap();
        assert!(text.starts_with("GET /.r/abc/400 HTTP/1.1\r\n"));
        assert!(
            text.contains("x-boomcuf-refusal: bad `?` ???x: y\r\n\r\n"),
            "{text}"
        );
        assert_eq!(text.matches("\r\n").count(), 5);
    }
}
