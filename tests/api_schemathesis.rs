//! The OpenAPI document is the contract: schemathesis, run against the live server, finds no
//! failure of any of its checks (schema-valid requests refused, schema-violating ones
//! accepted, responses that do not match their schema, 5xx, ...).
//!
//! Two runs, one after the other (a lock: on two cores, side by side they would take each
//! other's time): with the project's settings, `tests/schemathesis/schemathesis.toml` (the
//! statuses a valid request may get besides 2xx, and the one check that does not apply), and
//! with schemathesis' default settings, `tests/schemathesis/defaults.toml` (only the
//! documented 422s that JSON Schema cannot express, each narrowed to its operations with its
//! reason, and the cancel that is not a delete). Bounded in time (`--max-time`, default 90 s
//! and 60 s; `BOOMCUF_SCHEMATHESIS_MAX_TIME_S` and `BOOMCUF_SCHEMATHESIS_DEFAULTS_MAX_TIME_S`
//! to change) and reproducible (a fixed seed; `BOOMCUF_SCHEMATHESIS_SEED` to explore
//! others). schemathesis comes from PyPI (`pip install schemathesis`; `.ci/run`
//! installs it, under Python 3.12 or newer where there is one: on 3.11.7 its coverage phase
//! stops with a CPython SystemError that is no finding about the API).

mod support;

use std::path::Path;
use std::process::{Command, Stdio};
use support::*;

/// Is schemathesis there? `false`: the test skips (it may not where `.ci/run` installed it).
fn schemathesis_installed() -> bool {
    let version = Command::new("schemathesis")
        .arg("--version")
        .stdin(Stdio::null())
        .output();
    match version {
        Ok(out) if out.status.success() => true,
        // `.ci/run` installs it and sets BOOMCUF_REQUIRE_SCHEMATHESIS: there it may not skip.
        _ if std::env::var_os("BOOMCUF_REQUIRE_SCHEMATHESIS").is_some() => {
            panic!("schemathesis is not installed (BOOMCUF_REQUIRE_SCHEMATHESIS is set)")
        }
        _ => {
            eprintln!(
                "skipped: schemathesis is not installed (`pip install schemathesis`, Python \
                 3.12 or newer; .ci/run installs it)"
            );
            false
        }
    }
}

/// One schemathesis run against a fresh server, all four phases (examples, coverage, fuzzing,
/// stateful): `config` (under `tests/schemathesis/`), at most `max_time` seconds, the server
/// started with `flags`.
/// Fails on any finding, with schemathesis' output and the server log's tail.
fn run_schemathesis(config: &str, max_time: &str, flags: &[&str]) {
    static ONE_AT_A_TIME: std::sync::Mutex<()> = std::sync::Mutex::new(());
    // A run that failed poisons the lock; the next one still runs.
    let _turn = ONE_AT_A_TIME
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner);
    let dir = TestDir::new();
    let s = dir.start(flags);
    let config = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/schemathesis")
        .join(config);
    let seed = std::env::var("BOOMCUF_SCHEMATHESIS_SEED").unwrap_or("20261214".into());
    let report = dir.root.path().join("schemathesis-report");
    let mut cmd = Command::new("schemathesis");
    cmd.arg("--config-file")
        .arg(&config)
        .arg("run")
        .arg(s.url("/openapi.json"))
        .args(["--workers", "2", "--max-time", max_time])
        .args(["--seed", &seed, "--generation-database", "none"])
        .args(["--suppress-health-check", "all", "--no-color"])
        .arg("--report-dir")
        .arg(&report);
    let t0 = std::time::Instant::now();
    let out = cmd
        .current_dir(dir.root.path())
        .stdin(Stdio::null())
        .output()
        .expect("run schemathesis");
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    println!("{stdout}");
    println!(
        "schemathesis with {} took {:.1} s",
        config.display(),
        t0.elapsed().as_secs_f64()
    );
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

/// Small jobs finish quickly: at most 2 s of estimated work each, so the queue drains while
/// schemathesis submits; everything else at its default (the served document states these
/// limits).
const SERVER_FLAGS: &[&str] = &["--workers", "2", "--max-job-work-s", "2"];

/// With the project's settings (`tests/schemathesis/schemathesis.toml`), all four phases.
#[test]
fn schemathesis_finds_no_failure() {
    if !schemathesis_installed() {
        return;
    }
    let max_time = std::env::var("BOOMCUF_SCHEMATHESIS_MAX_TIME_S").unwrap_or("90".into());
    run_schemathesis("schemathesis.toml", &max_time, SERVER_FLAGS);
}

/// With schemathesis' default settings (`tests/schemathesis/defaults.toml`: only the
/// documented 422s the schema cannot express, and the cancel that is not a delete, excepted,
/// each with its reason), all four phases, bounded to `BOOMCUF_SCHEMATHESIS_DEFAULTS_MAX_TIME_S`
/// (default 60 s: CI's budget). The server is the same; its one client's quota is the
/// default, so a full queue (503, which `not_a_server_error` would report) is not reached:
/// the quota's 429 comes first.
#[test]
fn schemathesis_with_its_default_settings_finds_no_failure() {
    if !schemathesis_installed() {
        return;
    }
    let max_time = std::env::var("BOOMCUF_SCHEMATHESIS_DEFAULTS_MAX_TIME_S").unwrap_or("60".into());
    run_schemathesis("defaults.toml", &max_time, SERVER_FLAGS);
}
