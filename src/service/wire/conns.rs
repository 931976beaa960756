//! The cap on open connections, in total and per client address: each accepted connection
//! holds a [`Slot`] until it is dropped. A connection over a cap is still accepted and gets
//! its answer (503 or 429, through the same synthetic-request path as the other refusals),
//! but only [`REFUSING_MAX`] such answers are in flight at once; beyond them a connection is
//! closed at once. So the server never runs out of file descriptors (`accept` failing with
//! "Too many open files"), and what is left of them stays for the store and the probes.

use std::collections::HashMap;
use std::net::IpAddr;
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

use super::Refusal;

/// Connections being refused (answered, then closed) at the same time, at most.
pub const REFUSING_MAX: usize = 32;
/// File descriptors kept for everything but connections: the store (database, WAL, shared
/// memory, lock), the listener, the runtime, logs, and the [`REFUSING_MAX`] refusals.
pub const RESERVED_FDS: usize = 64 + REFUSING_MAX;

/// The counts of open connections.
#[derive(Default)]
pub struct Connections {
    open: AtomicUsize,
    refusing: AtomicUsize,
    per_client: Mutex<HashMap<IpAddr, usize>>,
    /// Connections refused at a cap (answered 503 or 429).
    pub refused_total: AtomicU64,
    /// Connections closed at once: over a cap with [`REFUSING_MAX`] refusals in flight.
    pub dropped_total: AtomicU64,
    /// Connections closed at a timeout: [head (408), body, idle, send].
    pub timed_out: [AtomicU64; 4],
}

/// Which timeout closed a connection (the index in [`Connections::timed_out`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Timeout {
    Head = 0,
    Body = 1,
    Idle = 2,
    Send = 3,
}

impl Timeout {
    pub const ALL: [Timeout; 4] = [Timeout::Head, Timeout::Body, Timeout::Idle, Timeout::Send];

    pub fn label(self) -> &'static str {
        match self {
            Timeout::Head => "head",
            Timeout::Body => "body",
            Timeout::Idle => "idle",
            Timeout::Send => "send",
        }
    }
}

/// What to do with a new connection.
pub enum Admission {
    /// Serve it.
    Serve(Slot),
    /// Answer it with this refusal, then close it.
    Refuse(Slot, Refusal),
    /// Close it at once.
    Drop,
}

/// A connection counted as open until this is dropped.
pub struct Slot {
    conns: Arc<Connections>,
    client: IpAddr,
    refusing: bool,
}

impl Drop for Slot {
    fn drop(&mut self) {
        if self.refusing {
            self.conns.refusing.fetch_sub(1, Ordering::Relaxed);
            return;
        }
        self.conns.open.fetch_sub(1, Ordering::Relaxed);
        let mut per = self
            .conns
            .per_client
            .lock()
            .unwrap_or_else(|e| e.into_inner());
        if let Some(n) = per.get_mut(&self.client) {
            *n -= 1;
            if *n == 0 {
                per.remove(&self.client);
            }
        }
    }
}

/// An IPv4-mapped IPv6 address as the IPv4 address it is (one client, one count).
pub fn canonical(ip: IpAddr) -> IpAddr {
    match ip {
        IpAddr::V6(v6) => v6.to_ipv4_mapped().map_or(ip, IpAddr::V4),
        v4 => v4,
    }
}

impl Connections {
    /// Connections being served now.
    pub fn open(&self) -> usize {
        self.open.load(Ordering::Relaxed)
    }

    /// Admits a connection from `client` within `max_total` and `max_per_client`.
    pub fn admit(
        self: &Arc<Self>,
        client: IpAddr,
        max_total: usize,
        max_per_client: usize,
    ) -> Admission {
        let client = canonical(client);
        let refusal = {
            let mut per = self.per_client.lock().unwrap_or_else(|e| e.into_inner());
            let mine = per.get(&client).copied().unwrap_or(0);
            if self.open.load(Ordering::Relaxed) >= max_total {
                Some(Refusal::new(
                    503,
                    format!(
                        "the server has its limit of {max_total} open connections \
                         (--max-connections); retry later"
                    ),
                ))
            } else if mine >= max_per_client {
                Some(Refusal::new(
                    429,
                    format!(
                        "{client} has its limit of {max_per_client} open connections \
                         (--max-connections-per-client); close some or retry later"
                    ),
                ))
            } else {
                *per.entry(client).or_insert(0) += 1;
                self.open.fetch_add(1, Ordering::Relaxed);
                None
            }
        };
        let Some(refusal) = refusal else {
            return Admission::Serve(Slot {
                conns: self.clone(),
                client,
                refusing: false,
            });
        };
        if self.refusing.fetch_add(1, Ordering::Relaxed) >= REFUSING_MAX {
            self.refusing.fetch_sub(1, Ordering::Relaxed);
            self.dropped_total.fetch_add(1, Ordering::Relaxed);
            return Admission::Drop;
        }
        self.refused_total.fetch_add(1, Ordering::Relaxed);
        Admission::Refuse(
            Slot {
                conns: self.clone(),
                client,
                refusing: true,
            },
            refusal,
        )
    }

    pub fn count_timeout(&self, t: Timeout) {
        self.timed_out[t as usize].fetch_add(1, Ordering::Relaxed);
    }
}

/// The soft limit on open file descriptors, raised to the hard limit first (the way most
/// servers start); `None` when it cannot be read.
pub fn raise_fd_limit() -> Option<u64> {
    let mut lim = libc::rlimit {
        rlim_cur: 0,
        rlim_max: 0,
    };
    // SAFETY: getrlimit/setrlimit only read and write the struct passed.
    unsafe {
        if libc::getrlimit(libc::RLIMIT_NOFILE, &mut lim) != 0 {
            return None;
        }
        if lim.rlim_cur < lim.rlim_max {
            let raised = libc::rlimit {
                rlim_cur: lim.rlim_max,
                rlim_max: lim.rlim_max,
            };
            if libc::setrlimit(libc::RLIMIT_NOFILE, &raised) == 0 {
                lim.rlim_cur = lim.rlim_max;
            }
        }
    }
    Some(lim.rlim_cur)
}
