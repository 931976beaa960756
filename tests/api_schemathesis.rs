//! The OpenAPI document is the contract: schemathesis, run against the live server, finds no
//! failure of any of its checks (schema-valid requests refused, schema-violating ones
//! accepted, responses that do not match their schema, 5xx, ...).
//!
//! Bounded in time (`--max-time`, default 120 s; `BOOMCUF_SCHEMATHESIS_MAX_TIME_S` to change)
//! and reproducible (a fixed seed; `BOOMCUF_SCHEMATHESIS_SEED` to explore others). Settings,
//! and the one check that does not apply, in `tests/schemathesis/schemathesis.toml` (every
//! other check runs). schemathesis comes from PyPI (`pip install schemathesis`; `.ci/run`
//! installs it, under Python 3.12 or newer where there is one: on 3.11.7 its coverage phase
//! stops with a CPython SystemError that is no finding about the API).

mod support;

use std::path::Path;
use std::process::{Command, Stdio};
use support::*;

#[test]
fn schemathesis_finds_no_failure() {
    let version = Command::new("schemathesis")
        .arg("--version")
        .stdin(Stdio::null())
        .output();
    match version {
        Ok(out) if out.status.success() => {}
        // `.ci/run` installs it and sets BOOMCUF_REQUIRE_SCHEMATHESIS: there it may not skip.
        _ if std::env::var_os("BOOMCUF_REQUIRE_SCHEMATHESIS").is_some() => {
            panic!("schemathesis is not installed (BOOMCUF_REQUIRE_SCHEMATHESIS is set)")
        }
        _ => {
            eprintln!(
                "skipped: schemathesis is not installed (`pip install schemathesis`, Python \
                 3.12 or newer; .ci/run installs it)"
            );
            return;
        }
    }
    let dir = TestDir::new();
    // Small jobs finish quickly: at most 2 s of estimated work each, so the queue drains
    // while schemathesis submits; everything else at its default (the served document
    // states these limits).
    let s = dir.start(&["--workers", "2", "--max-job-work-s", "2"]);
    let config = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/schemathesis/schemathesis.toml");
    let max_time = std::env::var("BOOMCUF_SCHEMATHESIS_MAX_TIME_S").unwrap_or("120".into());
    let seed = std::env::var("BOOMCUF_SCHEMATHESIS_SEED").unwrap_or("20261214".into());
    let report = dir.root.path().join("schemathesis-report");
    let out = Command::new("schemathesis")
        .arg("--config-file")
        .arg(&config)
        .arg("run")
        .arg(s.url("/openapi.json"))
        .args(["--workers", "2", "--max-time", &max_time])
        .args(["--seed", &seed, "--generation-database", "none"])
        .args(["--suppress-health-check", "all", "--no-color"])
        .arg("--report-dir")
        .arg(&report)
        .current_dir(dir.root.path())
        .stdin(Stdio::null())
        .output()
        .expect("run schemathesis");
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    println!("{stdout}");
    assert!(
        out.status.success(),
        "schemathesis reported failures (exit {:?}); its output above, stderr:\n{stderr}\n\
         server log:\n{}",
        out.status.code(),
        std::fs::read_to_string(&s.log)
            .map(|l| {
                let lines: Vec<&str> = l.lines().collect();
                lines[lines.len().saturating_sub(40)..].join("\n")
            })
            .unwrap_or_default()
    );
}
