//! The README's command-line examples, run as written: every indented `boomcuf ...` line of
//! its "Use" sections, in order, in one scratch directory (so that `preset paper >
//! request.json` feeds `analyze request.json`), each through `bash -o pipefail` with the
//! built binary first on `PATH`; and every `$ ...` example whose printed output follows it,
//! compared with what the command prints now (stderr for an error) and its exit status. The
//! curl walk-through of the service and the container commands are run by
//! `tests/readme_service.rs` and `docker/container-tests.sh`.

mod support;

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use support::readme::{code_lines, shown_below, without_comment};

fn bin_dir() -> PathBuf {
    Path::new(env!("CARGO_BIN_EXE_boomcuf"))
        .parent()
        .expect("the binary's directory")
        .to_path_buf()
}

fn run(dir: &Path, line: &str) -> Output {
    let path = format!(
        "{}:{}",
        bin_dir().display(),
        std::env::var("PATH").unwrap_or_default()
    );
    Command::new("bash")
        .args(["-o", "pipefail", "-c", line])
        .current_dir(dir)
        .env("PATH", path)
        .stdin(Stdio::null())
        .output()
        .expect("bash runs")
}

fn scratch(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("boomcuf-readme-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch directory");
    dir
}

/// Every `boomcuf preset ...` and `boomcuf analyze ...` line of the README's "Use" part
/// exits 0 and prints JSON: a request from `preset`, a result (with its spin points) from
/// `analyze`; `--plots` and `--vtk` write their files.
#[test]
fn the_use_commands_run_as_written() {
    let text = support::readme::text();
    let lines: Vec<(usize, String)> = code_lines(&text)
        .into_iter()
        .filter(|(_, l)| l.starts_with("boomcuf preset") || l.starts_with("boomcuf analyze"))
        .collect();
    assert!(
        lines.len() >= 8,
        "the README's examples are gone: {lines:?}"
    );
    let dir = scratch("use");
    for (n, line) in &lines {
        let cmd = without_comment(line);
        let out = run(&dir, cmd);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(
            out.status.success(),
            "README line {n}: `{cmd}` failed ({}):\n{stderr}",
            out.status
        );
        // The JSON printed, or the file it was sent to.
        let printed = match cmd.rsplit_once(" > ") {
            Some((_, file)) => std::fs::read_to_string(dir.join(file.trim()))
                .unwrap_or_else(|e| panic!("README line {n}: no {file}: {e}")),
            None => String::from_utf8_lossy(&out.stdout).into_owned(),
        };
        let json: serde_json::Value = serde_json::from_str(&printed)
            .unwrap_or_else(|e| panic!("README line {n}: `{cmd}` printed no JSON ({e})"));
        if cmd.contains("analyze") {
            let points = json["spin_points"].as_array().map_or(0, Vec::len);
            assert!(points > 0, "README line {n}: a result without spin points");
        } else {
            assert!(json["boom"].is_object(), "README line {n}: not a request");
        }
        for flag in ["--plots", "--vtk"] {
            if let Some(rest) = cmd.split(&format!("{flag} ")).nth(1) {
                let out_dir = dir.join(rest.split_whitespace().next().unwrap_or_default());
                let files = std::fs::read_dir(&out_dir).map(|d| d.count()).unwrap_or(0);
                assert!(
                    files > 0,
                    "README line {n}: {flag} wrote nothing into {}",
                    out_dir.display()
                );
            }
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// Every `$ command` whose output the README prints below it (a line not starting with `$`
/// before the next blank line) prints exactly that now: the invalid-input example's message
/// on stderr, with exit status 2.
#[test]
fn the_printed_examples_print_what_the_readme_shows() {
    let text = support::readme::text();
    let lines = code_lines(&text);
    let mut checked = 0;
    let dir = scratch("printed");
    for (i, (n, line)) in lines.iter().enumerate() {
        let Some(cmd) = line.strip_prefix("$ ") else {
            continue;
        };
        // The service's curl examples need a server: tests/readme_service.rs.
        if !cmd.contains("boomcuf") || cmd.starts_with("curl") {
            continue;
        }
        let shown = shown_below(&lines, i);
        if shown.is_empty() {
            continue;
        }
        let out = run(&dir, without_comment(cmd));
        let stdout = String::from_utf8_lossy(&out.stdout);
        let stderr = String::from_utf8_lossy(&out.stderr);
        let printed = format!("{}{}", stdout, stderr);
        assert_eq!(
            printed.trim_end(),
            shown.join("\n"),
            "README line {n}: `{cmd}` prints something else now"
        );
        if stderr.contains("invalid request") {
            assert_eq!(out.status.code(), Some(2), "README line {n}: exit status");
        }
        checked += 1;
    }
    assert!(checked >= 1, "no printed example found in the README");
    let _ = std::fs::remove_dir_all(&dir);
}
