//! The accept loop: [`GuardedListener`] hands axum each accepted connection read through
//! [`GuardedIo`], admitted, refused or dropped by the caps on open connections ([`super::conns`]).

use super::conns::{Admission, Connections, Slot};
use super::{GuardedIo, WireLimits};
use std::io;
use std::net::SocketAddr;
use std::sync::Arc;
use std::time::Duration;
use tokio::net::{TcpListener, TcpStream};

/// The TCP listener whose connections are read through [`GuardedIo`], within the caps on
/// open connections.
pub struct GuardedListener {
    inner: TcpListener,
    limits: Arc<WireLimits>,
    refused_path: Arc<str>,
    conns: Arc<Connections>,
    /// When `accept` last failed (its errors are logged at most once a second).
    last_accept_error: Option<std::time::Instant>,
}

impl GuardedListener {
    pub fn new(
        inner: TcpListener,
        limits: WireLimits,
        refused_path: &str,
        conns: Arc<Connections>,
    ) -> GuardedListener {
        GuardedListener {
            inner,
            limits: Arc::new(limits),
            refused_path: Arc::from(refused_path),
            conns,
            last_accept_error: None,
        }
    }

    fn io(&self, stream: TcpStream, slot: Slot) -> GuardedIo<TcpStream> {
        GuardedIo::new(
            stream,
            self.limits.clone(),
            self.refused_path.clone(),
            self.conns.clone(),
            Some(slot),
        )
    }
}

/// Errors of one connection (the client gave up before it was accepted): accept the next.
fn is_connection_error(e: &io::Error) -> bool {
    matches!(
        e.kind(),
        io::ErrorKind::ConnectionRefused
            | io::ErrorKind::ConnectionAborted
            | io::ErrorKind::ConnectionReset
    )
}

impl axum::serve::Listener for GuardedListener {
    type Io = GuardedIo<TcpStream>;
    type Addr = SocketAddr;

    async fn accept(&mut self) -> (Self::Io, Self::Addr) {
        loop {
            let (stream, addr) = match self.inner.accept().await {
                Ok(accepted) => accepted,
                Err(e) if is_connection_error(&e) => continue,
                Err(e) => {
                    // Out of descriptors or memory: wait for some to be freed, as axum does.
                    let now = std::time::Instant::now();
                    if self
                        .last_accept_error
                        .is_none_or(|t| now.duration_since(t) >= Duration::from_secs(1))
                    {
                        tracing::error!(error = %e, "accept failed; retrying");
                        self.last_accept_error = Some(now);
                    }
                    tokio::time::sleep(Duration::from_millis(100)).await;
                    continue;
                }
            };
            match self.conns.admit(
                addr.ip(),
                self.limits.max_connections,
                self.limits.max_connections_per_client,
            ) {
                Admission::Serve(slot) => return (self.io(stream, slot), addr),
                Admission::Refuse(slot, refusal) => {
                    tracing::debug!(client = %addr.ip(), reason = %refusal.detail, "connection over a cap");
                    return (self.io(stream, slot).refuse_when_asked(refusal), addr);
                }
                Admission::Drop => drop(stream),
            }
        }
    }

    fn local_addr(&self) -> io::Result<Self::Addr> {
        self.inner.local_addr()
    }
}
