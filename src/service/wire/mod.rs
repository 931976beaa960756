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

mod framing;
#[cfg(test)]
mod tests;

pub use framing::{Refusal, Tracker, Verdict, MAX_HEADERS, MAX_HEAD_BYTES};

use std::future::Future;
use std::io;
use std::net::SocketAddr;
use std::pin::Pin;
use std::sync::Arc;
use std::task::{ready, Context, Poll};
use std::time::Duration;
use tokio::io::{AsyncRead, AsyncWrite, ReadBuf};
use tokio::net::{TcpListener, TcpStream};

/// After a refusal, at most this much of what the client still sends is read and dropped.
const DISCARD_MAX_BYTES: usize = 4 * 1024 * 1024;
/// After a refusal, how long closing the connection waits for the client to stop sending.
const LINGER: Duration = Duration::from_secs(2);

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
