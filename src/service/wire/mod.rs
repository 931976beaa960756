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
//!
//! The guard also bounds how long a connection may hold the server ([`WireLimits`]): a head
//! must be complete within the header timeout (else 408), a body within the body timeout
//! (else the connection is closed with an I/O error the handler answers as 408), a
//! connection with nothing outstanding is closed after the idle timeout, and so is one whose
//! client reads nothing of the answer for as long. A declared `Content-Length` over the body
//! limit is 413 before hyper sees the head (so before any `100 Continue`). The number of
//! open connections is capped in total and per client address ([`conns`]).

pub mod conns;
mod framing;
mod listener;
#[cfg(test)]
mod tests;

pub use framing::{Phase, Refusal, Tracker, Verdict, MAX_HEADERS, MAX_HEAD_BYTES};
pub use listener::GuardedListener;

use conns::{Connections, Slot, Timeout};

use std::future::Future;
use std::io;
use std::pin::Pin;
use std::sync::Arc;
use std::task::{ready, Context, Poll};
use std::time::Duration;
use tokio::io::{AsyncRead, AsyncWrite, ReadBuf};
use tokio::time::{Instant, Sleep};

/// After a refusal, at most this much of what the client still sends is read and dropped.
const DISCARD_MAX_BYTES: usize = 4 * 1024 * 1024;
/// After a refusal, how long closing the connection waits for the client to stop sending.
const LINGER: Duration = Duration::from_secs(2);
/// How long a connection over a cap waits for its request before it is answered anyway.
const DEFER_REFUSAL: Duration = Duration::from_secs(1);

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

/// The limits of every connection (`serve` flags, `config.rs`).
#[derive(Clone, Debug)]
pub struct WireLimits {
    pub max_uri_bytes: usize,
    /// A declared body over it is refused (413) before hyper sees the head.
    pub max_body_bytes: u64,
    /// From a head's first byte to its end.
    pub header_timeout: Duration,
    /// From the end of a head to the end of its body.
    pub body_timeout: Duration,
    /// Nothing outstanding on the connection (no request, no answer being sent), or the
    /// client reading nothing of an answer: closed after this.
    pub idle_timeout: Duration,
    pub max_connections: usize,
    pub max_connections_per_client: usize,
}

impl WireLimits {
    /// Limits that never bind (unit tests).
    pub fn unbounded(max_uri_bytes: usize) -> WireLimits {
        let long = Duration::from_secs(86_400 * 365);
        WireLimits {
            max_uri_bytes,
            max_body_bytes: u64::MAX,
            header_timeout: long,
            body_timeout: long,
            idle_timeout: long,
            max_connections: usize::MAX,
            max_connections_per_client: usize::MAX,
        }
    }
}

/// The message of the I/O error a body gets when it does not arrive in time (the submit
/// handlers answer 408 when they find it).
pub const BODY_TIMEOUT_MESSAGE: &str = "the request body did not arrive within";

/// A connection read through the [`Tracker`].
pub struct GuardedIo<S> {
    inner: S,
    tracker: Tracker,
    refused_path: Arc<str>,
    limits: Arc<WireLimits>,
    conns: Arc<Connections>,
    _slot: Option<Slot>,
    /// The phase of the stream and when it began.
    phase: Phase,
    phase_since: Instant,
    /// Requests handed to hyper whose answer has not started.
    outstanding: u64,
    last_write: Instant,
    read_timer: Option<Pin<Box<Sleep>>>,
    /// The waker of a read left pending without a deadline (a request outstanding): woken
    /// when the answer starts, so that the idle timeout is armed.
    read_waker: Option<std::task::Waker>,
    /// A refusal waiting for the client's first bytes (a connection over a cap), and until
    /// when it waits.
    deferred: Option<(Refusal, Instant)>,
    /// Since when the client has taken nothing of what is sent.
    send_stalled_since: Option<Instant>,
    send_timer: Option<Pin<Box<Sleep>>>,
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
    pub fn new(
        inner: S,
        limits: Arc<WireLimits>,
        refused_path: Arc<str>,
        conns: Arc<Connections>,
        slot: Option<Slot>,
    ) -> GuardedIo<S> {
        let now = Instant::now();
        GuardedIo {
            inner,
            tracker: Tracker::new(limits.max_uri_bytes).with_max_body_bytes(limits.max_body_bytes),
            refused_path,
            limits,
            conns,
            _slot: slot,
            phase: Phase::Idle,
            phase_since: now,
            outstanding: 0,
            last_write: now,
            read_timer: None,
            read_waker: None,
            deferred: None,
            send_stalled_since: None,
            send_timer: None,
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

    /// Answers the connection with `r` (a connection over a cap) once the client has sent
    /// something, or after [`DEFER_REFUSAL`]: an answer before the request would be an
    /// unexpected message to most clients.
    fn refuse_when_asked(mut self, r: Refusal) -> GuardedIo<S> {
        self.deferred = Some((r, Instant::now() + DEFER_REFUSAL));
        self
    }

    fn refuse(&mut self, r: &Refusal) {
        self.buf.truncate(self.ready);
        self.synthetic = Some((synthetic_request(&self.refused_path, r), 0));
        self.refused = true;
    }

    fn judge(&mut self) {
        while self.ready < self.buf.len() {
            // In a head, the tracker passes bytes only once the head is complete: a request.
            let in_head = self.tracker.phase(true) == Phase::Head;
            match self.tracker.feed(&self.buf[self.ready..]) {
                Verdict::Pass(n) => {
                    self.ready += n;
                    if in_head {
                        self.outstanding += 1;
                    }
                    self.set_phase();
                }
                Verdict::NeedMore => break,
                Verdict::Refuse(r) => {
                    self.refuse(&r);
                    break;
                }
            }
        }
        self.set_phase();
    }

    fn set_phase(&mut self) {
        let phase = self.tracker.phase(self.buf.len() > self.ready);
        if phase != self.phase {
            self.phase = phase;
            self.phase_since = Instant::now();
        }
    }

    /// When the read side times out in the current phase, and as which timeout.
    fn read_deadline(&self) -> Option<(Instant, Timeout)> {
        match self.phase {
            Phase::Head => Some((self.phase_since + self.limits.header_timeout, Timeout::Head)),
            Phase::Body => Some((self.phase_since + self.limits.body_timeout, Timeout::Body)),
            Phase::Idle if self.outstanding == 0 => Some((
                self.phase_since.max(self.last_write) + self.limits.idle_timeout,
                Timeout::Idle,
            )),
            Phase::Idle | Phase::Passthrough => None,
        }
    }

    /// A write of `data` went out: an answer's status line (not an interim `100 Continue`)
    /// starts the answer of the oldest outstanding request.
    fn wrote(&mut self, data: &[u8]) {
        self.last_write = Instant::now();
        self.send_stalled_since = None;
        if data.starts_with(b"HTTP/1.") && data.get(9) != Some(&b'1') {
            self.outstanding = self.outstanding.saturating_sub(1);
            if self.outstanding == 0 {
                if let Some(w) = self.read_waker.take() {
                    w.wake();
                }
            }
        }
    }
}

/// Polls `timer` set to `deadline`: ready once the deadline has passed.
fn poll_deadline(
    timer: &mut Option<Pin<Box<Sleep>>>,
    deadline: Instant,
    cx: &mut Context<'_>,
) -> Poll<()> {
    let t = timer.get_or_insert_with(|| Box::pin(tokio::time::sleep_until(deadline)));
    if t.deadline() != deadline {
        t.as_mut().reset(deadline);
    }
    t.as_mut().poll(cx)
}

fn seconds(d: Duration) -> String {
    format!("{} s", d.as_secs_f64())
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
            match Pin::new(&mut this.inner).poll_read(cx, &mut rb) {
                Poll::Ready(r) => r?,
                Poll::Pending => {
                    if let Some((r, until)) = &this.deferred {
                        ready!(poll_deadline(&mut this.read_timer, *until, cx));
                        let r = r.clone();
                        this.deferred = None;
                        this.refuse(&r);
                        continue;
                    }
                    let Some((deadline, timeout)) = this.read_deadline() else {
                        this.read_waker = Some(cx.waker().clone());
                        return Poll::Pending;
                    };
                    ready!(poll_deadline(&mut this.read_timer, deadline, cx));
                    this.conns.count_timeout(timeout);
                    match timeout {
                        Timeout::Head => {
                            let r = Refusal::new(
                                408,
                                format!(
                                    "the request head was not complete within {} \
                                     (--header-timeout-s)",
                                    seconds(this.limits.header_timeout)
                                ),
                            );
                            this.refuse(&r);
                            continue;
                        }
                        Timeout::Body => {
                            this.phase = Phase::Passthrough;
                            return Poll::Ready(Err(io::Error::new(
                                io::ErrorKind::TimedOut,
                                format!(
                                    "{BODY_TIMEOUT_MESSAGE} {} (--body-timeout-s)",
                                    seconds(this.limits.body_timeout)
                                ),
                            )));
                        }
                        // Nothing outstanding: the connection ends as if the client closed it.
                        _ => {
                            tracing::debug!("idle connection closed (--idle-timeout-s)");
                            this.eof = true;
                            continue;
                        }
                    }
                }
            }
            if rb.filled().is_empty() {
                this.eof = true;
                continue;
            }
            this.buf.extend_from_slice(rb.filled());
            if let Some((r, _)) = this.deferred.take() {
                this.refuse(&r);
                continue;
            }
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
        let this = self.get_mut();
        let written = Pin::new(&mut this.inner).poll_write(cx, data);
        this.after_write(cx, written, data)
    }

    fn poll_write_vectored(
        self: Pin<&mut Self>,
        cx: &mut Context<'_>,
        bufs: &[io::IoSlice<'_>],
    ) -> Poll<io::Result<usize>> {
        let this = self.get_mut();
        let written = Pin::new(&mut this.inner).poll_write_vectored(cx, bufs);
        let first = bufs
            .iter()
            .find(|b| !b.is_empty())
            .map_or(&[][..], |b| &b[..]);
        this.after_write(cx, written, first)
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

impl<S: AsyncWrite + Unpin> GuardedIo<S> {
    /// Notes a write's progress; a client that takes nothing for the idle timeout is gone.
    fn after_write(
        &mut self,
        cx: &mut Context<'_>,
        written: Poll<io::Result<usize>>,
        data: &[u8],
    ) -> Poll<io::Result<usize>> {
        match written {
            Poll::Ready(Ok(n)) => {
                if n > 0 {
                    self.wrote(data);
                }
                Poll::Ready(Ok(n))
            }
            Poll::Pending => {
                let since = *self.send_stalled_since.get_or_insert_with(Instant::now);
                let deadline = since + self.limits.idle_timeout;
                ready!(poll_deadline(&mut self.send_timer, deadline, cx));
                self.conns.count_timeout(Timeout::Send);
                Poll::Ready(Err(io::Error::new(
                    io::ErrorKind::TimedOut,
                    format!(
                        "the client read nothing of the answer for {} (--idle-timeout-s)",
                        seconds(self.limits.idle_timeout)
                    ),
                )))
            }
            other => other,
        }
    }
}
