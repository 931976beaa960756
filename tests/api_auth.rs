//! Optional bearer tokens: SHA-256 hashes in a file or the environment; everything under
//! `/v1` needs one when tokens are configured; health, readiness, metrics and the documents
//! stay open; the token's name is the client (quotas, ownership, logs), never the token.

mod support;

use reqwest::blocking::RequestBuilder;
use serde_json::Value;
use std::time::Duration;
use support::*;

const ALICE: &str = "alice-7Hq2v9sKx1";
const BOB: &str = "bob-Zr4mW8pL0c";

fn sha256_hex(token: &str) -> String {
    use sha2::{Digest, Sha256};
    Sha256::digest(token.as_bytes())
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

fn bearer(r: RequestBuilder, token: &str) -> RequestBuilder {
    r.header("authorization", format!("Bearer {token}"))
}

fn tokens_file(dir: &TestDir) -> String {
    let path = dir.root.path().join("tokens");
    let text = format!(
        "# boomcuf tokens: name sha256(token)\n\n{}  {}\nbob {}   # the second client\n",
        "alice",
        sha256_hex(ALICE),
        sha256_hex(BOB).to_uppercase()
    );
    std::fs::write(&path, text).unwrap();
    path.display().to_string()
}

#[test]
fn tokens_guard_v1_and_name_the_client() {
    let dir = TestDir::new();
    let file = tokens_file(&dir);
    let s = dir.start(&[
        "--workers",
        "1",
        "--tokens-file",
        &file,
        "--max-queued-per-client",
        "1",
    ]);
    let c = client();

    // Open without a token.
    for path in ["/healthz", "/readyz", "/metrics", "/openapi.json", "/docs/"] {
        let r = c.get(s.url(path)).send().unwrap();
        assert_eq!(r.status().as_u16(), 200, "{path}");
    }
    // Everything under /v1 needs one.
    for (what, r) in [
        ("none", c.get(s.url("/v1/presets"))),
        ("wrong", bearer(c.get(s.url("/v1/presets")), "alice")),
        (
            "hash as token",
            bearer(c.get(s.url("/v1/presets")), &sha256_hex(ALICE)),
        ),
        (
            "basic",
            c.get(s.url("/v1/analyses"))
                .basic_auth("alice", Some(ALICE)),
        ),
        ("unknown job", c.get(s.url("/v1/analyses/0123456789abcdef"))),
        ("unknown path", c.get(s.url("/v1/nothing"))),
    ] {
        let r = r.send().unwrap();
        let www = r.headers()["www-authenticate"]
            .to_str()
            .unwrap()
            .to_string();
        assert!(www.starts_with("Bearer"), "{what}: {www}");
        let p = expect_problem(r, 401);
        assert_eq!(p["type"], "urn:boomcuf:problem:unauthorized", "{what}: {p}");
    }
    let r = bearer(c.get(s.url("/v1/presets")), "nope").send().unwrap();
    assert!(r.headers()["www-authenticate"]
        .to_str()
        .unwrap()
        .contains("invalid_token"));

    // Alice submits; Bob may not cancel her job (403), she may.
    let submit_as = |token: &str, body: &str| {
        let r = bearer(c.post(s.url("/v1/analyses")), token)
            .header("content-type", "application/json")
            .body(body.to_string())
            .send()
            .unwrap();
        let code = r.status().as_u16();
        (code, r.json::<Value>().unwrap())
    };
    let (code, a) = submit_as(ALICE, &long(600));
    assert_eq!(code, 202, "{a}");
    let a = a["id"].as_str().unwrap().to_string();
    let (code, status) = {
        let r = bearer(c.get(s.url(&format!("/v1/analyses/{a}"))), BOB)
            .send()
            .unwrap();
        (r.status().as_u16(), r.json::<Value>().unwrap())
    };
    assert_eq!(code, 200, "anyone with a token may read: {status}");
    let r = bearer(c.delete(s.url(&format!("/v1/analyses/{a}"))), BOB)
        .send()
        .unwrap();
    let p = expect_problem(r, 403);
    assert_eq!(p["type"], "urn:boomcuf:problem:forbidden", "{p}");

    // The quota is per token name: Alice has one queued job at most, Bob his own.
    let (code, b) = submit_as(ALICE, &long(601));
    assert_eq!(code, 202, "{b}");
    let (code, p) = submit_as(ALICE, &long(602));
    assert_eq!(code, 429, "{p}");
    assert!(p["detail"].as_str().unwrap().contains("token:alice"), "{p}");
    let (code, v) = submit_as(BOB, &long(603));
    assert_eq!(code, 202, "{v}");

    let r = bearer(c.delete(s.url(&format!("/v1/analyses/{a}"))), ALICE)
        .send()
        .unwrap();
    assert!(matches!(r.status().as_u16(), 200 | 202));

    let text = c.get(s.url("/metrics")).send().unwrap().text().unwrap();
    assert_eq!(
        metric(&text, "boomcuf_auth_failures_total"),
        Some(7.0),
        "{text}"
    );
    assert_eq!(
        metric(&text, "boomcuf_auth_forbidden_total"),
        Some(1.0),
        "{text}"
    );
    assert_eq!(metric(&text, "boomcuf_auth_tokens"), Some(2.0), "{text}");

    // The log names the clients, never their tokens.
    std::thread::sleep(Duration::from_millis(100));
    let log = s.log_text();
    assert!(
        log.contains("token:alice") && log.contains("token:bob"),
        "{log}"
    );
    assert!(
        !log.contains(ALICE) && !log.contains(BOB),
        "a token leaked into the log"
    );
    assert!(!log.contains("without authentication"), "{log}");
}

#[test]
fn tokens_from_the_environment() {
    let dir = TestDir::new();
    let env = format!(
        "carol:{},dave:{}",
        sha256_hex("carol-secret"),
        sha256_hex("dave-x")
    );
    let s = dir.start_env(&["--workers", "1"], &[("BOOMCUF_TOKENS", env.as_str())]);
    let c = client();
    let r = bearer(c.get(s.url("/v1/presets")), "carol-secret")
        .send()
        .unwrap();
    assert_eq!(r.status().as_u16(), 200);
    let r = bearer(c.get(s.url("/v1/presets")), "dave-x")
        .send()
        .unwrap();
    assert_eq!(r.status().as_u16(), 200);
    expect_problem(c.get(s.url("/v1/presets")).send().unwrap(), 401);
}

#[test]
fn bad_token_lists_fail_start_up_naming_the_line() {
    let dir = TestDir::new();
    let file = dir.root.path().join("tokens");
    std::fs::write(
        &file,
        format!("alice {}\nbob not-a-hash\n", sha256_hex(ALICE)),
    )
    .unwrap();
    let (status, err) = dir.start_fails(&dir.data(), &["--tokens-file", file.to_str().unwrap()]);
    assert_eq!(status.code(), Some(1), "{err}");
    assert!(err.contains(&format!("{}:2", file.display())), "{err}");
    assert!(err.contains("64 hex"), "{err}");
    let missing = dir.root.path().join("no-such-file");
    let (status, err) = dir.start_fails(&dir.data(), &["--tokens-file", missing.to_str().unwrap()]);
    assert_eq!(status.code(), Some(1), "{err}");
    assert!(err.contains(missing.to_str().unwrap()), "{err}");
    // Duplicate names between the file and the environment are refused too.
    std::fs::write(&file, format!("alice {}\n", sha256_hex(ALICE))).unwrap();
    let mut cmd = serve_command(&dir.data(), &["--tokens-file", file.to_str().unwrap()], &[]);
    let out = cmd
        .env("BOOMCUF_TOKENS", format!("alice:{}", sha256_hex(BOB)))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("alice"));
}

#[test]
fn listening_beyond_loopback_without_tokens_warns() {
    let dir = TestDir::new();
    let s = dir.start(&["--bind", "0.0.0.0:0", "--workers", "1"]);
    let log = s.log_text();
    assert!(
        log.contains("WARN") && log.contains("without authentication"),
        "{log}"
    );
    drop(s);
    let file = tokens_file(&dir);
    let s = dir.start(&[
        "--bind",
        "0.0.0.0:0",
        "--workers",
        "1",
        "--tokens-file",
        &file,
    ]);
    assert!(!s.log_text().contains("without authentication"));
    // On the loopback without tokens: no warning either.
    drop(s);
    let s = dir.start(&["--workers", "1"]);
    assert!(!s.log_text().contains("without authentication"));
}
