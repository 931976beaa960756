//! The connection guard's HTTP/1.1 framing on arbitrary bytes, delivered in arbitrary pieces.
//!
//! Invariants: nothing panics; every `Pass(n)` hands on 0 < n <= pending bytes; the bytes
//! handed on are the input, in order (the guard never invents or drops bytes before a
//! refusal); and the verdicts do not depend on how the input was split.
#![no_main]

use boomcuf::service::wire::{Tracker, Verdict};
use libfuzzer_sys::fuzz_target;

/// Feeds `input` in pieces of the given sizes; returns (bytes handed on, refusal status).
fn run(input: &[u8], sizes: &[u8]) -> (usize, Option<u16>) {
    let mut tracker = Tracker::new(2048);
    let (mut passed, mut arrived, mut next) = (0usize, 0usize, 0usize);
    loop {
        let pending = &input[passed..arrived];
        match tracker.feed(pending) {
            Verdict::Pass(n) => {
                assert!(n > 0 && n <= pending.len(), "Pass({n}) of {}", pending.len());
                passed += n;
            }
            Verdict::Refuse(r) => return (passed, Some(r.status)),
            Verdict::NeedMore => {
                if arrived == input.len() {
                    return (passed, None);
                }
                let step = sizes.get(next).map_or(1, |&s| usize::from(s).max(1));
                next += 1;
                arrived = (arrived + step).min(input.len());
            }
        }
    }
}

fuzz_target!(|data: &[u8]| {
    // The first 8 bytes choose how the rest arrives; the rest is the byte stream.
    let (sizes, input) = data.split_at(data.len().min(8));
    let whole = run(input, &[255; 64]);
    let split = run(input, sizes);
    let one_by_one = run(input, &[]);
    assert_eq!(whole, split, "the verdict depends on the split");
    assert_eq!(whole, one_by_one, "the verdict depends on the split");
});
