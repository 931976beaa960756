//! The image and the compose files in a real container engine: `docker/container-tests.sh`
//! builds the image from the Dockerfile once and runs it alone (SQLite), as three replicas on
//! PostgreSQL (docker/compose.postgres.yaml) and behind Caddy (docker/compose.tls.yaml); see
//! docker/README.md, "Tests". Without a reachable engine the test says so and passes, unless
//! BOOMCUF_REQUIRE_DOCKER=1 (.ci/run), where it fails. BOOMCUF_CONTAINER_PHASES picks phases
//! (e.g. `build single`).

use std::process::{Command, Stdio};

fn engine() -> Result<(), String> {
    let out = Command::new("docker")
        .args(["info", "--format", "{{.ServerVersion}}"])
        .stdin(Stdio::null())
        .output()
        .map_err(|e| format!("no docker command ({e})"))?;
    if !out.status.success() {
        return Err(format!(
            "no container engine: {}",
            String::from_utf8_lossy(&out.stderr).trim()
        ));
    }
    Command::new("docker-compose")
        .arg("version")
        .stdin(Stdio::null())
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|_| ())
        .ok_or_else(|| "no docker-compose command".to_string())
}

#[test]
fn the_image_and_compose_files_in_a_container_engine() {
    if let Err(why) = engine() {
        if std::env::var("BOOMCUF_REQUIRE_DOCKER").as_deref() == Ok("1") {
            panic!("BOOMCUF_REQUIRE_DOCKER=1 but {why}");
        }
        eprintln!("skipped: {why} (BOOMCUF_REQUIRE_DOCKER=1 makes this a failure)");
        return;
    }
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/docker/container-tests.sh");
    let phases = std::env::var("BOOMCUF_CONTAINER_PHASES").unwrap_or_default();
    let status = Command::new("bash")
        .arg(script)
        .args(phases.split_whitespace())
        .stdin(Stdio::null())
        .status()
        .expect("bash is needed to run docker/container-tests.sh");
    assert!(
        status.success(),
        "docker/container-tests.sh failed ({status}); its output is above"
    );
}
