#!/usr/bin/env bash
# Runs each fuzz target for a bounded time (default 300 s; FUZZ_SECONDS to change) with the
# nightly toolchain, from the committed seeds; a crash is left in tests/fuzz/artifacts/TARGET/
# and makes this script fail. Results are recorded in docs/reliability.md.
#
#   cargo install cargo-fuzz     # once
#   tests/fuzz/run.sh            # or: tests/fuzz/run.sh request
set -euo pipefail
cd "$(dirname "$0")"
seconds="${FUZZ_SECONDS:-300}"
targets=("$@")
((${#targets[@]})) || targets=(request wire)
for t in "${targets[@]}"; do
    mkdir -p "corpus/$t"
    cp -n seeds/"$t"/* "corpus/$t/" 2>/dev/null || true
    echo "== $t: ${seconds} s"
    mkdir -p logs
    # The whole output in logs/TARGET.log; the summary lines here.
    cargo +nightly fuzz run --fuzz-dir . -O "$t" "corpus/$t" -- \
        -max_total_time="$seconds" -dict="$t.dict" -max_len=4096 -timeout=20 -rss_limit_mb=4096 \
        -print_final_stats=1 >"logs/$t.log" 2>&1 || true
    grep -E '^(#[0-9]+.*DONE|stat::(number_of_executed_units|average_exec_per_sec|peak_rss_mb|new_units_added)|SUMMARY|.*panicked at)' "logs/$t.log" | awk '!seen[$0]++' || true
    if compgen -G "artifacts/$t/*" >/dev/null; then
        echo "$t: crashes in tests/fuzz/artifacts/$t/" >&2
        exit 1
    fi
done
