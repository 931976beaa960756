//! The README's curl walk-through of the service ("A job's life, with curl" and "The
//! dashboard, plots and files"), run as written against the real binary: every `$ curl ...`
//! line in order in one scratch directory, `localhost:8080` replaced by the test server's
//! address and the README's job id by the one the submission gets (ids are unpredictable by
//! design). What the README prints below a command is checked where it is not elided: the
//! status line and the `location` header of the submission, JSON where it shows JSON, the SSE
//! stream's events, the files the examples write.

mod support;

use std::path::Path;
use std::process::{Command, Stdio};
use support::readme::{code_lines, shown_below, without_comment};
use support::TestDir;

fn curl(dir: &Path, line: &str) -> (bool, String) {
    // A stream that never ended would hang the test: every command gets 120 s.
    let line = line.replacen("curl ", "curl --max-time 120 ", 1);
    let out = Command::new("bash")
        .args(["-o", "pipefail", "-c", &line])
        .current_dir(dir)
        .stdin(Stdio::null())
        .output()
        .expect("bash runs");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
    )
}

#[test]
fn the_curl_walk_through_runs_as_written() {
    if Command::new("curl").arg("--version").output().is_err() {
        eprintln!("skipped: no curl (.ci/run installs it)");
        return;
    }
    let lines = code_lines(&support::readme::text());
    let readme_id = lines
        .iter()
        .find_map(|(_, l)| l.strip_prefix("location: /v1/analyses/"))
        .expect("the README shows the submission's location header")
        .trim()
        .to_string();

    let dir = TestDir::new();
    let server = dir.start(&[]);
    let addr = server.addr();
    let scratch = dir.data().join("readme");
    std::fs::create_dir_all(&scratch).expect("scratch");

    let mut ran = 0;
    let mut id: Option<String> = None;
    // A DELETE removes or cancels the job the later examples read: those run last.
    let order: Vec<usize> = (0..lines.len())
        .filter(|&i| !lines[i].1.contains("-X DELETE"))
        .chain((0..lines.len()).filter(|&i| lines[i].1.contains("-X DELETE")))
        .collect();
    for i in order {
        let (n, line) = &lines[i];
        let Some(cmd) = line.strip_prefix("$ curl ") else {
            continue;
        };
        let mut cmd = format!("curl {}", without_comment(cmd)).replace("localhost:8080", &addr);
        if let Some(id) = &id {
            cmd = cmd.replace(&readme_id, id);
        }
        let (ok, out) = curl(&scratch, &cmd);
        assert!(ok, "README line {n}: `{cmd}` failed:\n{out}");
        let shown = shown_below(&lines, i);
        if cmd.contains(" -si ") && cmd.contains("/v1/analyses") && cmd.contains(" -d ") {
            // The submission: its status line, and the id the README prints.
            let first = out.lines().next().unwrap_or_default().trim();
            assert_eq!(Some(first), shown.first().copied(), "README line {n}");
            let location = out
                .lines()
                .find_map(|l| l.strip_prefix("location: "))
                .unwrap_or_default()
                .trim();
            let got = location
                .strip_prefix("/v1/analyses/")
                .unwrap_or_else(|| panic!("README line {n}: location {location:?}"));
            assert_eq!(
                got.len(),
                readme_id.len(),
                "README line {n}: an id of another form"
            );
            // The rest of the walk-through reads a finished job, as the README shows it.
            support::wait_status(
                &support::client(),
                &server,
                got,
                "succeeded",
                std::time::Duration::from_secs(120),
            );
            id = Some(got.to_string());
        } else if cmd.contains("/events") && shown.iter().any(|l| l.starts_with("event:")) {
            assert!(
                out.contains("event: status") && out.contains("\"status\":\"succeeded\""),
                "README line {n}: the event stream\n{out}"
            );
        } else if shown.first().is_some_and(|l| l.starts_with('{')) || cmd.ends_with("/result") {
            serde_json::from_str::<serde_json::Value>(&out).unwrap_or_else(|e| {
                panic!("README line {n}: `{cmd}` printed no JSON ({e}):\n{out}")
            });
        }
        ran += 1;
    }
    assert!(ran >= 10, "only {ran} curl examples found in the README");
    // The files the examples wrote are what they say.
    for (name, start) in [
        ("paper.json", "{"),
        ("campbell.svg", "<svg"),
        ("tile.svg", "<svg"),
        ("campbell.csv", "spin_rad_s"),
        ("mode1.vtu", "<?xml"),
    ] {
        let body = std::fs::read_to_string(scratch.join(name))
            .unwrap_or_else(|e| panic!("the README's example wrote no {name}: {e}"));
        assert!(
            body.starts_with(start),
            "{name} starts {:?}",
            &body[..body.len().min(60)]
        );
    }
}
