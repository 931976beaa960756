//! Slow, idle and numerous clients: the head, body and idle timeouts, the early 413 of a
//! declared body over the limit (with `Expect: 100-continue` too), and the caps on open
//! connections, in total and per client address, with the open-file limit lowered.
//!
//! Every connection goes to the server on 127.0.0.1; the cap tests bind their client sockets
//! to other loopback source addresses (127.0.0.2 and up) to be several clients.

mod support;

use serde_json::Value;
use std::io::{ErrorKind, Read, Write};
use std::net::{SocketAddr, TcpStream};
use std::time::{Duration, Instant};
use support::*;

fn connect(s: &Server) -> TcpStream {
    TcpStream::connect(s.addr()).expect("connect")
}

/// Reads until the server closes the connection (or `limit` passes): what was read, when the
/// close came (None: still open at `limit`).
fn read_until_closed(c: &mut TcpStream, limit: Duration) -> (String, Option<Duration>) {
    let t0 = Instant::now();
    let mut out = Vec::new();
    let mut buf = [0u8; 8192];
    loop {
        let left = limit.saturating_sub(t0.elapsed());
        if left.is_zero() {
            return (String::from_utf8_lossy(&out).into_owned(), None);
        }
        c.set_read_timeout(Some(left)).expect("timeout");
        match c.read(&mut buf) {
            Ok(0) => break,
            Ok(n) => out.extend_from_slice(&buf[..n]),
            Err(e) if matches!(e.kind(), ErrorKind::WouldBlock | ErrorKind::TimedOut) => {
                return (String::from_utf8_lossy(&out).into_owned(), None)
            }
            Err(_) => break,
        }
    }
    (
        String::from_utf8_lossy(&out).into_owned(),
        Some(t0.elapsed()),
    )
}

/// The value of the series `name` in the server's `/metrics` (panics if it is missing).
fn metric_of(c: &reqwest::blocking::Client, s: &Server, name: &str) -> f64 {
    let text = c.get(s.url("/metrics")).send().unwrap().text().unwrap();
    metric(&text, name).unwrap_or_else(|| panic!("no {name} in {text}"))
}

/// The one problem answer in `raw`: (status, problem JSON).
fn problem_of(raw: &str) -> (u16, Value) {
    let responses = parse_responses(raw);
    assert_eq!(responses.len(), 1, "one answer expected: {raw:?}");
    let (status, headers, body) = &responses[0];
    assert_eq!(
        header(headers, "content-type"),
        Some("application/problem+json"),
        "{raw}"
    );
    (*status, serde_json::from_str(body).expect("problem JSON"))
}

/// A 408 problem naming `flag` in `raw`, on a connection closed about 1 s after it began
/// (the tests lower the timeouts to 1 s); returns when the close came.
fn expect_408_close(raw: &str, closed: Option<Duration>, flag: &str) -> Duration {
    let closed = closed.expect("the connection should be closed");
    assert!(
        closed >= Duration::from_millis(900) && closed < Duration::from_secs(4),
        "{closed:?}"
    );
    let (status, p) = problem_of(raw);
    assert_eq!(status, 408, "{raw}");
    assert_eq!(p["type"], "urn:boomcuf:problem:request-timeout", "{p}");
    assert!(p["detail"].as_str().unwrap().contains(flag), "{p}");
    closed
}

/// Defect: a partial head, or one dripped a byte at a time, held its connection for more
/// than 100 s. Now the head must be complete within `--header-timeout-s`: 408.
#[test]
fn a_slow_head_gets_408_at_the_header_timeout() {
    let dir = TestDir::new();
    let s = dir.start(&["--workers", "1", "--header-timeout-s", "1"]);

    let mut c = connect(&s);
    c.write_all(b"GET /healthz HTTP/1.1\r\nhost: x\r\n")
        .unwrap();
    let (raw, closed) = read_until_closed(&mut c, Duration::from_secs(10));
    let closed = expect_408_close(&raw, closed, "--header-timeout-s");
    println!(
        "partial head: 408 and closed after {:.2} s",
        closed.as_secs_f64()
    );

    // A byte every 200 ms: each arrives in time, the head does not.
    let mut c = connect(&s);
    c.write_all(b"GET /healthz HTTP/1.1\r\nhost: x\r\nx-slow: ")
        .unwrap();
    c.set_read_timeout(Some(Duration::from_millis(200)))
        .unwrap();
    let t0 = Instant::now();
    let mut raw = Vec::new();
    let mut buf = [0u8; 4096];
    while t0.elapsed() < Duration::from_secs(10) {
        let _ = c.write_all(b"a");
        match c.read(&mut buf) {
            Ok(0) => break,
            Ok(n) => raw.extend_from_slice(&buf[..n]),
            Err(e) if matches!(e.kind(), ErrorKind::WouldBlock | ErrorKind::TimedOut) => {}
            Err(_) => break,
        }
    }
    let took = t0.elapsed();
    assert!(took < Duration::from_secs(4), "{took:?}");
    let raw = String::from_utf8_lossy(&raw);
    assert!(raw.starts_with("HTTP/1.1 408"), "{raw}");
    println!(
        "head dripped a byte every 0.2 s: 408 after {:.2} s",
        took.as_secs_f64()
    );

    let head = "boomcuf_connections_timed_out_total{phase=\"head\"}";
    assert_eq!(metric_of(&client(), &s, head), 2.0);
}

/// Defect: a body that stopped half-way held its connection for more than 100 s. Now it must
/// arrive within `--body-timeout-s`: 408.
#[test]
fn a_partial_body_gets_408_at_the_body_timeout() {
    let dir = TestDir::new();
    let s = dir.start(&["--workers", "1", "--body-timeout-s", "1"]);
    let mut c = connect(&s);
    c.write_all(
        b"POST /v1/analyses HTTP/1.1\r\nhost: x\r\ncontent-type: application/json\r\n\
          content-length: 500\r\n\r\n{\"spin\":",
    )
    .unwrap();
    let (raw, closed) = read_until_closed(&mut c, Duration::from_secs(10));
    let closed = expect_408_close(&raw, closed, "--body-timeout-s");
    println!(
        "partial body: 408 and closed after {:.2} s",
        closed.as_secs_f64()
    );
}

/// Defect: an idle connection (nothing sent, or nothing after an answer) was held for more
/// than 100 s. Now it is closed after `--idle-timeout-s`, but not while its request is being
/// answered (a `Prefer: wait` longer than the idle timeout).
#[test]
fn idle_connections_are_closed_but_not_a_long_wait() {
    let dir = TestDir::new();
    let s = dir.start(&["--workers", "1", "--idle-timeout-s", "1"]);

    let mut c = connect(&s);
    let (raw, closed) = read_until_closed(&mut c, Duration::from_secs(10));
    let closed = closed.expect("an idle connection should be closed");
    assert!(raw.is_empty(), "{raw}");
    assert!(
        closed >= Duration::from_millis(900) && closed < Duration::from_secs(4),
        "{closed:?}"
    );
    println!("nothing sent: closed after {:.2} s", closed.as_secs_f64());

    // Keep-alive: closed 1 s after the answer.
    let mut c = connect(&s);
    c.write_all(b"GET /healthz HTTP/1.1\r\nhost: x\r\n\r\n")
        .unwrap();
    let (raw, closed) = read_until_closed(&mut c, Duration::from_secs(10));
    assert!(raw.starts_with("HTTP/1.1 200"), "{raw}");
    let closed = closed.expect("an idle keep-alive connection should be closed");
    assert!(
        closed >= Duration::from_millis(900) && closed < Duration::from_secs(4),
        "{closed:?}"
    );
    println!(
        "idle after an answer: closed after {:.2} s",
        closed.as_secs_f64()
    );

    // A request waiting 3 s for its job's result is not idle.
    let body = long(7);
    let mut c = connect(&s);
    let req = format!(
        "POST /v1/analyses HTTP/1.1\r\nhost: x\r\ncontent-type: application/json\r\n\
         prefer: wait=3\r\ncontent-length: {}\r\nconnection: close\r\n\r\n{body}",
        body.len()
    );
    let t0 = Instant::now();
    c.write_all(req.as_bytes()).unwrap();
    let (raw, _) = read_until_closed(&mut c, Duration::from_secs(20));
    let took = t0.elapsed();
    assert!(raw.starts_with("HTTP/1.1 202"), "{raw}");
    assert!(took >= Duration::from_millis(2500), "{took:?}");
    println!(
        "Prefer: wait=3 with a 1 s idle timeout: answered after {:.2} s",
        took.as_secs_f64()
    );
    let responses = parse_responses(&raw);
    let job: Value = serde_json::from_str(&responses[0].2).expect("job JSON");
    let id = job["id"].as_str().unwrap();
    let client = client();
    let (code, _) = cancel(&client, &s, id);
    assert!(code == 202 || code == 200, "{code}");
    assert!(
        metric_of(
            &client,
            &s,
            "boomcuf_connections_timed_out_total{phase=\"idle\"}"
        ) >= 2.0
    );
}

/// Defect: `Expect: 100-continue` with a 10 GB Content-Length got `100 Continue`, then the
/// server waited for the body forever. Now a declared body over `--max-body-bytes` is 413 at
/// once, before any `100 Continue`.
#[test]
fn a_declared_body_over_the_limit_is_413_before_100_continue() {
    let dir = TestDir::new();
    let s = dir.start(&["--workers", "1"]);
    for expect in ["expect: 100-continue\r\n", ""] {
        let mut c = connect(&s);
        let req = format!(
            "POST /v1/analyses HTTP/1.1\r\nhost: x\r\ncontent-type: application/json\r\n\
             {expect}content-length: 10000000000\r\n\r\n"
        );
        let t0 = Instant::now();
        c.write_all(req.as_bytes()).unwrap();
        let (raw, closed) = read_until_closed(&mut c, Duration::from_secs(10));
        assert!(closed.is_some(), "the connection should be closed: {raw}");
        assert!(t0.elapsed() < Duration::from_secs(4), "{:?}", t0.elapsed());
        println!(
            "10 GB declared {}: 413 and closed after {:.3} s",
            if expect.is_empty() {
                "without Expect"
            } else {
                "with Expect: 100-continue"
            },
            t0.elapsed().as_secs_f64()
        );
        assert!(!raw.contains("100 Continue"), "{raw}");
        let (status, p) = problem_of(&raw);
        assert_eq!(status, 413, "{raw}");
        assert_eq!(p["type"], "urn:boomcuf:problem:body-too-large", "{p}");
        let detail = p["detail"].as_str().unwrap();
        assert!(
            detail.contains("10000000000") && detail.contains("1048576"),
            "{p}"
        );
    }
}

/// A connection from the loopback source address `source` (e.g. 127.0.0.2) to the server.
fn connect_from(rt: &tokio::runtime::Runtime, source: [u8; 4], to: SocketAddr) -> TcpStream {
    rt.block_on(async {
        let sock = tokio::net::TcpSocket::new_v4().expect("socket");
        sock.bind(SocketAddr::from((source, 0))).expect("bind");
        let stream = sock.connect(to).await.expect("connect");
        let std = stream.into_std().expect("into_std");
        std.set_nonblocking(false).expect("blocking");
        std
    })
}

/// What became of a connection a short while after it sent a partial head.
#[derive(Debug, PartialEq)]
enum Fate {
    /// Still open, nothing answered.
    Held,
    /// Answered with this status.
    Answered(u16),
    /// Closed without an answer.
    Closed,
}

fn fate(c: &mut TcpStream) -> Fate {
    c.set_nonblocking(true).unwrap();
    let mut buf = [0u8; 4096];
    let fate = match c.read(&mut buf) {
        Ok(0) => Fate::Closed,
        Ok(n) => {
            let raw = String::from_utf8_lossy(&buf[..n]);
            Fate::Answered(raw.get(9..12).and_then(|c| c.parse().ok()).unwrap_or(0))
        }
        Err(e) if e.kind() == ErrorKind::WouldBlock => Fate::Held,
        Err(_) => Fate::Closed,
    };
    c.set_nonblocking(false).unwrap();
    fate
}

/// Defect: with 1024 file descriptors, 1100 half-open requests stopped `accept` ("Too many
/// open files" every second) and `/healthz` timed out until the client let go. Now, with the
/// open-file limit lowered to 128 (`prlimit`): one address gets at most
/// `--max-connections-per-client`, the others 429 or a close at once, and `/healthz` from
/// another address is answered; once all addresses together reach the cap fitted to the
/// open-file limit, one more connection gets 503 at once; the held ones get 408 at the header
/// timeout and then `/healthz` is 200 again. `accept` never fails.
#[test]
fn the_connection_caps_keep_accept_and_health_alive() {
    if Command::new("prlimit").arg("--version").output().is_err() {
        println!("SKIPPED: prlimit (util-linux) is not installed");
        return;
    }
    let dir = TestDir::new();
    let mut cmd = Command::new("prlimit");
    cmd.args(["--nofile=128:128", "--"]);
    cmd.arg(env!("CARGO_BIN_EXE_boomcuf"));
    let serve = serve_command(
        &dir.data(),
        &[
            "--workers",
            "1",
            "--max-connections-per-client",
            "16",
            "--header-timeout-s",
            "5",
        ],
        &[],
    );
    cmd.args(serve.get_args());
    for (k, v) in serve.get_envs() {
        match v {
            Some(v) => cmd.env(k, v),
            None => cmd.env_remove(k),
        };
    }
    let s = Server::spawn(cmd, &dir.data(), dir.root.path());
    let to: SocketAddr = s.addr().parse().unwrap();
    let rt = tokio::runtime::Builder::new_current_thread()
        .enable_io()
        .build()
        .unwrap();
    let partial = b"GET /healthz HTTP/1.1\r\nhost: x\r\n";
    let health = reqwest::blocking::Client::builder()
        .timeout(Duration::from_secs(3))
        .pool_max_idle_per_host(0)
        .build()
        .unwrap();
    let t0 = Instant::now();

    // One address, 150 half-open requests: more than the process has descriptors.
    let mut all: Vec<TcpStream> = (0..150)
        .map(|_| {
            let mut c = connect_from(&rt, [127, 0, 0, 2], to);
            let _ = c.write_all(partial);
            c
        })
        .collect();
    let r = health
        .get(s.url("/healthz"))
        .send()
        .expect("/healthz answered");
    assert_eq!(r.status().as_u16(), 200);
    std::thread::sleep(Duration::from_millis(300));
    let fates: Vec<Fate> = all.iter_mut().map(fate).collect();
    let held = fates.iter().filter(|f| **f == Fate::Held).count();
    let refused = fates.iter().filter(|f| **f == Fate::Answered(429)).count();
    let closed = fates.iter().filter(|f| **f == Fate::Closed).count();
    assert_eq!(held, 16, "{fates:?}");
    assert!(refused >= 1, "{fates:?}");
    assert_eq!(held + refused + closed, 150, "{fates:?}");
    // The refused ones go (their lingering close ends with the client's).
    let mut first: Vec<TcpStream> = all
        .into_iter()
        .zip(&fates)
        .filter(|(_, f)| **f == Fate::Held)
        .map(|(c, _)| c)
        .collect();
    std::thread::sleep(Duration::from_millis(200));

    // More addresses until the total cap answers 503 (at most 16 addresses of 16).
    let mut others: Vec<TcpStream> = Vec::new();
    let mut saw_503 = false;
    'addresses: for a in 3..19u8 {
        for _ in 0..16 {
            let mut c = connect_from(&rt, [127, 0, 0, a], to);
            let _ = c.write_all(partial);
            std::thread::sleep(Duration::from_millis(5));
            let (raw, closed) = read_until_closed(&mut c, Duration::from_millis(100));
            if raw.is_empty() && closed.is_none() {
                others.push(c);
                continue;
            }
            if raw.starts_with("HTTP/1.1 503") {
                let (_, p) = problem_of(&raw);
                assert_eq!(p["type"], "urn:boomcuf:problem:too-many-connections", "{p}");
                assert!(
                    p["detail"].as_str().unwrap().contains("--max-connections"),
                    "{p}"
                );
                saw_503 = true;
                break 'addresses;
            }
            panic!("held or 503 expected: {raw:?} (closed: {closed:?})");
        }
    }
    assert!(
        saw_503,
        "no 503 with {} connections held",
        16 + others.len()
    );
    let total_held = 16 + others.len();
    assert!((16..=128).contains(&total_held), "{total_held}");
    // At the cap, /healthz too is answered at once (503), not left to time out.
    let r = health
        .get(s.url("/healthz"))
        .send()
        .expect("/healthz answered");
    assert_eq!(r.status().as_u16(), 503);
    assert!(t0.elapsed() < Duration::from_secs(5), "{:?}", t0.elapsed());

    // The header timeout frees them all.
    let deadline = Instant::now() + Duration::from_secs(10);
    let mut timed_out = 0;
    for c in first.iter_mut().chain(others.iter_mut()) {
        if let (raw, Some(_)) =
            read_until_closed(c, deadline.saturating_duration_since(Instant::now()))
        {
            if raw.starts_with("HTTP/1.1 408") {
                timed_out += 1;
            }
        }
    }
    assert_eq!(timed_out, total_held);
    let r = health
        .get(s.url("/healthz"))
        .send()
        .expect("/healthz answered");
    assert_eq!(r.status().as_u16(), 200);
    let log = s.log_text();
    assert!(!log.contains("Too many open files"), "{log}");
    assert!(!log.contains("accept failed"), "{log}");
    assert!(metric_of(&health, &s, "boomcuf_connections_refused_total") >= 2.0);
    println!(
        "held {total_held} connections (16 from one address), refused {refused} from it with \
         429 and closed {closed} at once; 503 past the cap; all 408 at the header timeout"
    );
}

use std::process::Command;
