//! The container's entrypoint, without a container engine: `docker/test-entrypoint.sh` runs
//! this release binary with the image's command and environment (read from the Dockerfile),
//! a data directory standing in for the `/data` volume, and checks that it serves.

#[test]
fn the_image_entrypoint_serves() {
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/docker/test-entrypoint.sh");
    let out = std::process::Command::new("bash")
        .arg(script)
        .env("BOOMCUF_BIN", env!("CARGO_BIN_EXE_boomcuf"))
        .output()
        .expect("bash is needed to run docker/test-entrypoint.sh");
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(out.status.success(), "{text}");
    assert!(text.contains("entrypoint OK"), "{text}");
}
