//! Starts the real `boomcuf serve` on 127.0.0.1 with an ephemeral port and a temporary data
//! directory, and talks HTTP to it with a real client.
#![allow(dead_code)]

use reqwest::blocking::{Client, Response};
use serde_json::Value;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

pub mod readme;

/// A small model: TE 1 on 4 B4 elements (108 DOFs), 5 spin points, 3 modes; milliseconds.
pub const SMALL: &str = r#"{"boom":{"length_m":1.0,"section":{"kind":"rectangle","width_m":0.01,"height_m":0.005}},"model":{"expansion":{"order":1},"elements":{"count":4}},"spin":{"from_rad_s":0,"to_rad_s":10,"steps":5},"output":{"modes":3}}"#;

/// A small model with `steps` spin points up to `to` rad/s (distinct requests for the tests).
pub fn small(steps: usize, to: f64) -> String {
    format!(
        r#"{{"boom":{{"length_m":1.0,"section":{{"kind":"rectangle","width_m":0.01,"height_m":0.005}}}},"model":{{"expansion":{{"order":1}},"elements":{{"count":4}}}},"spin":{{"from_rad_s":0,"to_rad_s":{to},"steps":{steps}}},"output":{{"modes":3}}}}"#
    )
}

/// A mid-size job (TE 3 on 10 B4, 900 DOFs, `steps` spin points; about 1 ms a point on the
/// reduced-basis sweep, 2 s for 2001 points: too short to be caught mid-job reliably).
pub fn medium(steps: usize) -> String {
    format!(
        r#"{{"model":{{"expansion":{{"order":3}},"elements":{{"count":10}}}},"spin":{{"from_rad_s":0,"to_rad_s":20,"steps":{steps}}},"output":{{"modes":5}}}}"#
    )
}

/// A job that runs far longer than any grace period or wait of the tests unless cancelled:
/// the paper's model, 2001 spin points, 20 modes (`tag` makes distinct requests: the top of
/// the sweep is 100 + tag/1000 rad/s). Measured 21 s (`boomcuf analyze`); with 10 modes it
/// had become 4 s after the tracking and error-estimate work, and finished inside
/// `sigterm_answers_503_while_running_jobs_drain`'s 3 s grace period.
pub fn long(tag: u32) -> String {
    // Distinct requests for distinct tags, all well below the centrifugal-strain limit.
    let top_rad_s = 100.0 + f64::from(tag) / 1000.0;
    format!(
        r#"{{"spin":{{"from_rad_s":0,"to_rad_s":{top_rad_s},"steps":2001}},"output":{{"modes":20}}}}"#
    )
}

pub struct Server {
    child: Option<Child>,
    pub base: String,
    pub data_dir: PathBuf,
    pub log: PathBuf,
}

pub struct TestDir {
    pub root: tempfile::TempDir,
}

impl TestDir {
    pub fn new() -> TestDir {
        TestDir {
            root: tempfile::tempdir().expect("tempdir"),
        }
    }

    pub fn data(&self) -> PathBuf {
        self.root.path().join("data")
    }

    pub fn start(&self, args: &[&str]) -> Server {
        Server::start(&self.data(), self.root.path(), args)
    }

    /// Starts with extra environment variables (`BOOMCUF_*` ones included).
    pub fn start_env(&self, args: &[&str], env: &[(&str, &str)]) -> Server {
        Server::start_with(&self.data(), self.root.path(), args, env)
    }

    /// Runs `boomcuf serve` expecting it to fail at start-up: (exit status, stderr).
    pub fn start_fails(&self, data_dir: &Path, args: &[&str]) -> (ExitStatus, String) {
        let out = serve_command(data_dir, args, &[])
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .output()
            .expect("run boomcuf serve");
        (
            out.status,
            String::from_utf8_lossy(&out.stderr).into_owned(),
        )
    }
}

/// `boomcuf serve` on 127.0.0.1:0 (unless `args` has a `--bind`) with `data_dir`, a clean `BOOMCUF_*` environment plus `env`.
pub fn serve_command(data_dir: &Path, args: &[&str], env: &[(&str, &str)]) -> Command {
    serve_command_of(
        Path::new(env!("CARGO_BIN_EXE_boomcuf")),
        data_dir,
        args,
        env,
    )
}

/// `serve_command` running the binary at `program` (a copy of the one under test, for a
/// test that runs it as another user who may not reach the checkout's `target/`).
pub fn serve_command_of(
    program: &Path,
    data_dir: &Path,
    args: &[&str],
    env: &[(&str, &str)],
) -> Command {
    let mut cmd = Command::new(program);
    for (k, _) in std::env::vars() {
        if k.starts_with("BOOMCUF_") {
            cmd.env_remove(k);
        }
    }
    for (k, v) in env {
        cmd.env(k, v);
    }
    cmd.arg("serve");
    if !args.contains(&"--bind") {
        cmd.args(["--bind", "127.0.0.1:0"]);
    }
    cmd.arg("--data-dir")
        .arg(data_dir)
        .args(["--log", "info"])
        .args(args)
        .stdin(Stdio::null());
    cmd
}

static STARTS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);

impl Server {
    pub fn start(data_dir: &Path, log_dir: &Path, args: &[&str]) -> Server {
        Server::start_with(data_dir, log_dir, args, &[])
    }

    pub fn start_with(
        data_dir: &Path,
        log_dir: &Path,
        args: &[&str],
        env: &[(&str, &str)],
    ) -> Server {
        Server::spawn(serve_command(data_dir, args, env), data_dir, log_dir)
    }

    /// Starts `cmd` (a `serve_command`, perhaps changed: run under `prlimit`, say) and waits
    /// for its address.
    pub fn spawn(mut cmd: Command, data_dir: &Path, log_dir: &Path) -> Server {
        let n = STARTS.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
        let log = log_dir.join(format!("server-{n}.log"));
        let log_file = std::fs::File::create(&log).expect("log file");
        cmd.stdout(Stdio::piped()).stderr(Stdio::from(log_file));
        let mut child = cmd.spawn().expect("spawn boomcuf serve");
        let stdout = child.stdout.take().expect("stdout");
        let (tx, rx) = mpsc::channel();
        std::thread::spawn(move || {
            for line in BufReader::new(stdout).lines().map_while(Result::ok) {
                if let Some(url) = line.strip_prefix("listening on ") {
                    let _ = tx.send(url.trim().to_string());
                }
            }
        });
        let base = match rx.recv_timeout(Duration::from_secs(60)) {
            Ok(b) => b,
            Err(_) => {
                let _ = child.kill();
                panic!(
                    "the server did not print its address; log:\n{}",
                    std::fs::read_to_string(&log).unwrap_or_default()
                );
            }
        };
        Server {
            child: Some(child),
            base,
            data_dir: data_dir.to_path_buf(),
            log,
        }
    }

    pub fn url(&self, path: &str) -> String {
        format!("{}{}", self.base, path)
    }

    pub fn pid(&self) -> u32 {
        self.child.as_ref().expect("running").id()
    }

    /// SIGTERM (graceful shutdown); waits for the exit.
    pub fn terminate(&mut self, timeout: Duration) -> ExitStatus {
        self.signal_term();
        self.wait_exit(timeout)
    }

    /// `host:port` of the listener.
    pub fn addr(&self) -> String {
        self.base
            .strip_prefix("http://")
            .unwrap_or(&self.base)
            .to_string()
    }

    /// Sends SIGTERM and returns at once (see [`Server::wait_exit`]).
    pub fn signal_term(&self) {
        let pid = self.pid().to_string();
        let ok = Command::new("kill")
            .args(["-TERM", &pid])
            .status()
            .expect("kill")
            .success();
        assert!(ok, "kill -TERM {pid} failed");
    }

    /// Waits for the process to exit (after a signal).
    pub fn wait_exit(&mut self, timeout: Duration) -> ExitStatus {
        let mut child = self.child.take().expect("running");
        let t0 = Instant::now();
        loop {
            if let Some(st) = child.try_wait().expect("wait") {
                return st;
            }
            if t0.elapsed() > timeout {
                let _ = child.kill();
                panic!("the server did not exit within {timeout:?}");
            }
            std::thread::sleep(Duration::from_millis(20));
        }
    }

    /// SIGKILL: a crash.
    pub fn kill(&mut self) {
        if let Some(mut child) = self.child.take() {
            let _ = child.kill();
            let _ = child.wait();
        }
    }

    pub fn log_text(&self) -> String {
        std::fs::read_to_string(&self.log).unwrap_or_default()
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        self.kill();
    }
}

pub fn client() -> Client {
    Client::builder()
        .timeout(Duration::from_secs(60))
        .redirect(reqwest::redirect::Policy::none())
        .build()
        .expect("client")
}

pub fn post_json(c: &Client, url: &str, body: &str) -> Response {
    c.post(url)
        .header("content-type", "application/json")
        .body(body.to_string())
        .send()
        .expect("POST")
}

pub fn get_json(c: &Client, url: &str) -> (u16, Value) {
    let r = c.get(url).send().expect("GET");
    let status = r.status().as_u16();
    let v: Value = r.json().expect("JSON body");
    (status, v)
}

/// Submits and returns (status code, job JSON).
pub fn submit(c: &Client, s: &Server, body: &str) -> (u16, Value) {
    let r = post_json(c, &s.url("/v1/analyses"), body);
    let code = r.status().as_u16();
    (code, r.json().expect("job JSON"))
}

/// Polls the job until `pred` holds (panics after `timeout`).
pub fn wait_for(
    c: &Client,
    s: &Server,
    id: &str,
    timeout: Duration,
    what: &str,
    pred: impl Fn(&Value) -> bool,
) -> Value {
    let t0 = Instant::now();
    loop {
        let (code, v) = get_json(c, &s.url(&format!("/v1/analyses/{id}")));
        assert_eq!(code, 200, "status of {id}: {v}");
        if pred(&v) {
            return v;
        }
        assert!(
            t0.elapsed() < timeout,
            "job {id} not {what} within {timeout:?}: {v}"
        );
        std::thread::sleep(Duration::from_millis(40));
    }
}

pub fn wait_status(c: &Client, s: &Server, id: &str, status: &str, timeout: Duration) -> Value {
    wait_for(c, s, id, timeout, status, |v| v["status"] == status)
}

/// Waits until the job is running and has finished at least one spin point.
pub fn wait_running(c: &Client, s: &Server, id: &str) -> Value {
    wait_for(c, s, id, Duration::from_secs(60), "running", |v| {
        assert!(
            v["status"] == "queued" || v["status"] == "running",
            "the job should still be in flight (make the test job longer): {v}"
        );
        v["status"] == "running" && v["progress"]["points_done"].as_u64().unwrap_or(0) >= 1
    })
}

pub fn cancel(c: &Client, s: &Server, id: &str) -> (u16, Value) {
    let r = c
        .delete(s.url(&format!("/v1/analyses/{id}")))
        .send()
        .expect("DELETE");
    let code = r.status().as_u16();
    (code, r.json().expect("JSON"))
}

/// Asserts an RFC 9457 problem response and returns its JSON.
pub fn expect_problem(r: Response, status: u16) -> Value {
    assert_eq!(r.status().as_u16(), status, "status");
    let ct = r
        .headers()
        .get("content-type")
        .and_then(|v| v.to_str().ok())
        .unwrap_or("")
        .to_string();
    assert_eq!(ct, "application/problem+json");
    let v: Value = r.json().expect("problem JSON");
    assert_eq!(v["status"], status, "{v}");
    assert!(
        v["type"]
            .as_str()
            .unwrap_or("")
            .starts_with("urn:boomcuf:problem:"),
        "{v}"
    );
    assert!(!v["title"].as_str().unwrap_or("").is_empty(), "{v}");
    assert!(!v["detail"].as_str().unwrap_or("").is_empty(), "{v}");
    v
}

pub fn pointers(problem: &Value) -> Vec<String> {
    problem["errors"]
        .as_array()
        .map(|a| {
            a.iter()
                .map(|e| e["pointer"].as_str().unwrap_or("").to_string())
                .collect()
        })
        .unwrap_or_default()
}

/// Sends `request` as it is on a new TCP connection and reads until the server closes it or
/// `timeout` passes; returns everything read (lossy UTF-8).
pub fn raw_exchange(addr: &str, request: &[u8], timeout: Duration) -> String {
    use std::io::{Read, Write};
    let mut stream = std::net::TcpStream::connect(addr).expect("connect");
    stream.set_read_timeout(Some(timeout)).expect("timeout");
    // The server may answer (and close) before it has read everything: ignore write errors.
    let _ = stream.write_all(request);
    let mut out = Vec::new();
    let mut buf = [0u8; 16384];
    loop {
        match stream.read(&mut buf) {
            Ok(0) => break,
            Ok(n) => out.extend_from_slice(&buf[..n]),
            Err(_) => break,
        }
    }
    String::from_utf8_lossy(&out).into_owned()
}

/// One HTTP response read off the wire: status, lower-case headers, body.
pub type RawResponse = (u16, Vec<(String, String)>, String);

/// The HTTP responses in `raw` (as `raw_exchange` returns).
pub fn parse_responses(raw: &str) -> Vec<RawResponse> {
    let mut out = Vec::new();
    let mut rest = raw;
    while let Some(head_end) = rest.find("\r\n\r\n") {
        let head = &rest[..head_end];
        let mut lines = head.split("\r\n");
        let status: u16 = lines
            .next()
            .and_then(|l| l.split(' ').nth(1))
            .and_then(|c| c.parse().ok())
            .unwrap_or(0);
        let headers: Vec<(String, String)> = lines
            .filter_map(|l| l.split_once(':'))
            .map(|(k, v)| (k.trim().to_ascii_lowercase(), v.trim().to_string()))
            .collect();
        let len: usize = headers
            .iter()
            .find(|(k, _)| k == "content-length")
            .and_then(|(_, v)| v.parse().ok())
            .unwrap_or(0);
        let body_start = head_end + 4;
        let body_end = (body_start + len).min(rest.len());
        out.push((status, headers, rest[body_start..body_end].to_string()));
        rest = &rest[body_end..];
    }
    out
}

/// The value of header `name` (lower case) in a parsed response.
pub fn header<'a>(headers: &'a [(String, String)], name: &str) -> Option<&'a str> {
    headers
        .iter()
        .find(|(k, _)| k == name)
        .map(|(_, v)| v.as_str())
}

/// The value of metric line `name` (exact series, e.g. `boomcuf_store_up`), if present.
pub fn metric(text: &str, name: &str) -> Option<f64> {
    text.lines()
        .filter(|l| !l.starts_with('#'))
        .find_map(|l| l.strip_prefix(name)?.strip_prefix(' ')?.trim().parse().ok())
}
