//! Helpers shared by the examples (included with `#[path = "common/mod.rs"] mod common;`).

/// This process's peak resident set size [bytes] (`VmHWM` of `/proc/self/status`; NaN where
/// that file is missing, e.g. off Linux).
pub fn peak_rss_bytes() -> f64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines().find(|l| l.starts_with("VmHWM:")).and_then(|l| {
                l.split_whitespace()
                    .nth(1)
                    .and_then(|v| v.parse::<f64>().ok())
            })
        })
        .map_or(f64::NAN, |kib| kib * 1024.0)
}
