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
        status(
            b"POST / HTTP/1.1\r\ntransfer-encoding: chunked\r\ncontent-length: x\r\n\r\n0\r\n\r\n"
        ),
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

#[test]
fn a_declared_body_over_the_limit_is_refused_with_its_head() {
    let head = b"POST /v1/analyses HTTP/1.1\r\nexpect: 100-continue\r\ncontent-length: 10000000000\r\n\r\n";
    let mut t = Tracker::new(100).with_max_body_bytes(1024);
    match t.feed(head) {
        Verdict::Refuse(r) => {
            assert_eq!(r.status, 413);
            assert!(
                r.detail.contains("10000000000") && r.detail.contains("1024"),
                "{r:?}"
            );
        }
        v => panic!("{v:?}"),
    }
    // At the limit: passed, the body framed.
    let mut t = Tracker::new(100).with_max_body_bytes(5);
    let ok = b"POST / HTTP/1.1\r\ncontent-length: 5\r\n\r\nhello";
    let head_len = ok.len() - 5;
    assert_eq!(t.feed(ok), Verdict::Pass(head_len));
    assert_eq!(t.phase(false), Phase::Body);
    assert_eq!(t.feed(&ok[head_len..]), Verdict::Pass(5));
    assert_eq!(t.phase(false), Phase::Idle);
    assert_eq!(t.phase(true), Phase::Head);
}

#[test]
fn connections_are_capped_in_total_and_per_client() {
    use super::conns::{Admission, Connections, REFUSING_MAX};
    use std::net::{IpAddr, Ipv4Addr, Ipv6Addr};
    let conns = std::sync::Arc::new(Connections::default());
    let a = IpAddr::V4(Ipv4Addr::new(10, 0, 0, 1));
    // The same client as an IPv4-mapped IPv6 address.
    let a6 = IpAddr::V6(Ipv4Addr::new(10, 0, 0, 1).to_ipv6_mapped());
    let b = IpAddr::V6(Ipv6Addr::LOCALHOST);
    let serve = |ip| match conns.admit(ip, 3, 2) {
        Admission::Serve(slot) => Ok(slot),
        Admission::Refuse(_, r) => Err(r.status),
        Admission::Drop => Err(0),
    };
    let s1 = serve(a).unwrap();
    let _s2 = serve(a6).unwrap();
    assert_eq!(serve(a).err(), Some(429));
    let _s3 = serve(b).unwrap();
    assert_eq!(conns.open(), 3);
    assert_eq!(serve(b).err(), Some(503));
    drop(s1);
    assert_eq!(conns.open(), 2);
    let _s4 = serve(a).unwrap();
    // Refusals in flight are bounded; beyond them a connection is dropped.
    let held: Vec<_> = (0..REFUSING_MAX).map(|_| conns.admit(b, 3, 2)).collect();
    assert!(held.iter().all(|h| matches!(h, Admission::Refuse(..))));
    assert!(matches!(conns.admit(b, 3, 2), Admission::Drop));
    drop(held);
    assert!(matches!(conns.admit(b, 3, 2), Admission::Refuse(..)));
}
