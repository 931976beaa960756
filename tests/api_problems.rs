//! Every error the server returns is an RFC 9457 problem (also those raised before routing:
//! over-long request lines, malformed requests), request ids are sanitized, and the
//! documentation UI calls nothing outside.

mod support;

use serde_json::Value;
use std::time::Duration;
use support::*;

const RAW_T: Duration = Duration::from_secs(10);

fn assert_problem(resp: &RawResponse, status: u16) -> Value {
    let (code, headers, body) = resp;
    assert_eq!(*code, status, "{headers:?} {body}");
    assert_eq!(
        header(headers, "content-type"),
        Some("application/problem+json"),
        "{headers:?}"
    );
    assert!(header(headers, "x-request-id").is_some(), "{headers:?}");
    let v: Value = serde_json::from_str(body).unwrap_or_else(|e| panic!("{e}: {body}"));
    assert_eq!(v["status"], status, "{v}");
    assert!(v["type"]
        .as_str()
        .unwrap()
        .starts_with("urn:boomcuf:problem:"));
    assert!(!v["detail"].as_str().unwrap().is_empty());
    v
}

/// Defects: a 100,000-character id gave 414 with an empty body (hyper answers before
/// axum), an invalid-UTF-8 id a text/plain 400, `/docs/...` 404s no body.
#[test]
fn every_error_is_a_problem() {
    let dir = TestDir::new();
    let s = dir.start(&["--workers", "1"]);
    let c = client();
    let addr = s.addr();

    // 100,000 characters: refused before the HTTP parser, as a problem naming the limit.
    let long_id = "a".repeat(100_000);
    let raw = raw_exchange(
        &addr,
        format!("GET /v1/analyses/{long_id} HTTP/1.1\r\nhost: x\r\n\r\n").as_bytes(),
        RAW_T,
    );
    let answers = parse_responses(&raw);
    assert_eq!(answers.len(), 1, "{raw:.300}");
    let p = assert_problem(&answers[0], 414);
    assert_eq!(p["type"], "urn:boomcuf:problem:uri-too-long");
    assert!(p["detail"].as_str().unwrap().contains("8192"), "{p}");
    // Just over the limit (8 KiB), through a normal client; just under it is routed.
    let over = format!("/v1/analyses/{}", "b".repeat(8192));
    let r = c.get(s.url(&over)).send().unwrap();
    expect_problem(r, 414);
    let under = format!("/v1/analyses/{}", "b".repeat(8000));
    expect_problem(c.get(s.url(&under)).send().unwrap(), 404);

    // Invalid UTF-8 in a path parameter.
    for path in [
        "/v1/analyses/%FF",
        "/v1/analyses/%FF/result",
        "/v1/analyses/%C3%28/events",
        "/v1/presets/%FF",
    ] {
        let p = expect_problem(c.get(s.url(path)).send().unwrap(), 400);
        assert!(pointers(&p)[0].starts_with("/path/"), "{path}: {p}");
        assert!(
            p["detail"].as_str().unwrap().contains("UTF-8"),
            "{path}: {p}"
        );
    }
    let p = expect_problem(c.delete(s.url("/v1/analyses/%FF")).send().unwrap(), 400);
    assert_eq!(pointers(&p), ["/path/id"]);
    // Handlers that use axum's own extractors are covered by the response mapping.
    expect_problem(
        c.get(s.url("/v1/analyses/%FF/modes/1")).send().unwrap(),
        400,
    );
    // The documentation's own 404s.
    expect_problem(c.get(s.url("/docs/nope.js")).send().unwrap(), 404);
    expect_problem(c.get(s.url("/docs/a/b/c")).send().unwrap(), 404);

    // Requests the HTTP parser would refuse with an empty body.
    let headers: String = (0..150).map(|i| format!("x-h{i}: v\r\n")).collect();
    for (what, request, status, kind) in [
        (
            "too many headers",
            format!("GET /healthz HTTP/1.1\r\nhost: x\r\n{headers}\r\n"),
            431,
            "headers-too-large",
        ),
        (
            "huge header",
            format!(
                "GET /healthz HTTP/1.1\r\nx-big: {}\r\n\r\n",
                "z".repeat(70_000)
            ),
            431,
            "headers-too-large",
        ),
        (
            "control byte in the target",
            "GET /he\x01lthz HTTP/1.1\r\nhost: x\r\n\r\n".to_string(),
            400,
            "malformed-request",
        ),
        (
            "bad header name",
            "GET /healthz HTTP/1.1\r\nbad header: x\r\n\r\n".to_string(),
            400,
            "malformed-request",
        ),
        (
            "bad content-length",
            "POST /v1/analyses HTTP/1.1\r\ncontent-length: 12x\r\n\r\n".to_string(),
            400,
            "malformed-request",
        ),
        (
            "two content-lengths",
            "POST /v1/analyses HTTP/1.1\r\ncontent-length: 2\r\ncontent-length: 3\r\n\r\n{}"
                .to_string(),
            400,
            "malformed-request",
        ),
        (
            "unknown transfer coding",
            "POST /v1/analyses HTTP/1.1\r\ntransfer-encoding: gzip\r\n\r\n".to_string(),
            400,
            "malformed-request",
        ),
        (
            "HTTP/2 prior knowledge",
            "PRI * HTTP/2.0\r\n\r\nSM\r\n\r\n".to_string(),
            505,
            "http-version-not-supported",
        ),
    ] {
        let raw = raw_exchange(&addr, request.as_bytes(), RAW_T);
        let answers = parse_responses(&raw);
        assert_eq!(answers.len(), 1, "{what}: {raw:.300}");
        let p = assert_problem(&answers[0], status);
        assert_eq!(
            p["type"],
            format!("urn:boomcuf:problem:{kind}"),
            "{what}: {p}"
        );
    }

    // Keep-alive: requests before a refused one on the same connection are answered in
    // order, also after fixed-length and chunked bodies.
    let chunked = {
        let (a, b) = SMALL.split_at(40);
        format!(
            "POST /v1/analyses HTTP/1.1\r\nhost: x\r\ncontent-type: application/json\r\n\
             transfer-encoding: chunked\r\n\r\n{:x};ext=1\r\n{a}\r\n{:x}\r\n{b}\r\n0\r\n\
             x-trailer: t\r\n\r\n",
            a.len(),
            b.len()
        )
    };
    let pipelined = format!(
        "GET /healthz HTTP/1.1\r\nhost: x\r\n\r\n\
         POST /v1/analyses HTTP/1.1\r\nhost: x\r\ncontent-type: application/json\r\n\
         content-length: {}\r\n\r\n{}{chunked}\
         GET /v1/analyses/{} HTTP/1.1\r\nhost: x\r\n\r\nGET /healthz HTTP/1.1\r\n\r\n",
        small(2, 1.0).len(),
        small(2, 1.0),
        "c".repeat(9000)
    );
    let raw = raw_exchange(&addr, pipelined.as_bytes(), RAW_T);
    let answers = parse_responses(&raw);
    let codes: Vec<u16> = answers.iter().map(|a| a.0).collect();
    assert_eq!(codes, [200, 202, 202, 414], "{raw:.2000}");
    assert_eq!(header(&answers[3].1, "connection"), Some("close"));
    assert_problem(&answers[3], 414);
    let (_, list) = get_json(&c, &s.url("/v1/analyses"));
    assert_eq!(list["items"].as_array().unwrap().len(), 2, "{list}");

    let text = c.get(s.url("/metrics")).send().unwrap().text().unwrap();
    assert_eq!(
        metric(&text, "boomcuf_requests_refused_total"),
        Some(11.0),
        "{text}"
    );
}

/// Defect: `x-request-id` was echoed and logged verbatim (quotes and tabs included).
#[test]
fn request_ids_are_sanitized() {
    let dir = TestDir::new();
    let s = dir.start(&["--workers", "1"]);
    let c = client();
    let good = "client-42.retry:3_x";
    let r = c
        .get(s.url("/healthz"))
        .header("x-request-id", good)
        .send()
        .unwrap();
    assert_eq!(r.headers()["x-request-id"], good);
    let at_limit = "x".repeat(64);
    let r = c
        .get(s.url("/healthz"))
        .header("x-request-id", at_limit.as_str())
        .send()
        .unwrap();
    assert_eq!(r.headers()["x-request-id"], at_limit.as_str());

    let over_limit = "y".repeat(65);
    for bad in [
        "evil\"id\tinjected=1",
        "with space",
        "semi;colon",
        "slash/id",
        over_limit.as_str(),
    ] {
        let r = c
            .get(s.url("/healthz"))
            .header("x-request-id", bad)
            .send()
            .unwrap();
        let echoed = r.headers()["x-request-id"].to_str().unwrap().to_string();
        assert_ne!(echoed, bad);
        assert!(
            !echoed.is_empty()
                && echoed.len() <= 64
                && echoed
                    .chars()
                    .all(|ch| ch.is_ascii_alphanumeric() || "._:-".contains(ch)),
            "{echoed}"
        );
    }
    std::thread::sleep(Duration::from_millis(100));
    let log = s.log_text();
    assert!(log.contains(good));
    assert!(
        !log.contains("evil\"id\tinjected"),
        "the raw id reached the log"
    );
    assert!(log.contains("refused"), "{log}");
}

/// Defect: Swagger UI kept its default validator URL, so a browser called out to it.
#[test]
fn swagger_ui_calls_nothing_outside() {
    let dir = TestDir::new();
    let s = dir.start(&["--workers", "1"]);
    let c = client();
    let r = c.get(s.url("/docs/swagger-initializer.js")).send().unwrap();
    assert_eq!(r.status().as_u16(), 200);
    let js = r.text().unwrap();
    assert!(js.contains("\"validatorUrl\": \"none\""), "{js}");
    assert!(js.contains("\"url\": \"/openapi.json\""), "{js}");
    assert!(!js.contains("http://") && !js.contains("https://"), "{js}");
}
