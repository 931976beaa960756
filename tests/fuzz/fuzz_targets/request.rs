//! The request parser, the validator and the cost model on arbitrary bytes.
//!
//! Invariants: nothing panics; a request the validator accepts has a finite cost estimate
//! within the default limits, and its canonical re-encoding parses and validates again.
#![no_main]

use boomcuf::analysis::cost::estimate;
use boomcuf::analysis::{parse_request, validate, Limits};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(request) = parse_request(text) else {
        return;
    };
    let limits = Limits::default();
    if validate(&request, &limits).is_err() {
        return;
    }
    let cost = estimate(&request);
    assert!(cost.memory_bytes.is_finite() && cost.memory_bytes > 0.0, "{cost:?}");
    assert!(cost.work_seconds.is_finite() && cost.work_seconds >= 0.0, "{cost:?}");
    assert!(cost.memory_bytes <= limits.max_job_memory_bytes as f64, "{cost:?}");
    assert!(cost.work_seconds <= limits.max_job_work_s, "{cost:?}");
    let again = serde_json::to_string(&request).expect("a parsed request re-encodes");
    let reparsed = parse_request(&again).expect("the re-encoded request parses");
    assert!(
        validate(&reparsed, &limits).is_ok(),
        "the re-encoded request is refused: {again}"
    );
});
