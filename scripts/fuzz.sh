#!/usr/bin/env bash
# Coverage-guided fuzzing of the controller step and the plant step (fuzz/, libFuzzer through
# the libfuzzer-sys crate), on the stable toolchain: the coverage instrumentation comes from
# stable rustc flags (-C passes=sancov-module and -C llvm-args=-sanitizer-coverage-*), as
# `cargo fuzz build --sanitizer none` would pass them; no nightly feature (no -Z flag, no
# sanitizer) is needed for safe Rust. libfuzzer-sys builds libFuzzer itself with the C++
# compiler.
#
# 1. installs what is missing (a C++ compiler; the crates come with cargo) and builds the
#    targets into target/fuzz (quick when already built);
# 2. replays the committed corpus fuzz/corpus/<target>/ (every input once);
# 3. fuzzes each target for FUZZ_SECONDS seconds (default 30), starting from that corpus; new
#    inputs go to a scratch directory, never into the committed corpus.
# Exits non-zero on the first crash (a panic or a failed assertion), after printing the input
# (hex and base64), where it was saved, and its backtrace.
#
# Usage: bash scripts/fuzz.sh [target ...]       (default: every target)
#        FUZZ_SECONDS=600 bash scripts/fuzz.sh plant_step
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
seconds=${FUZZ_SECONDS:-30}
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(arc_step plant_step)

if ! command -v c++ >/dev/null 2>&1; then
    echo "fuzz: installing a C++ compiler (g++) for libFuzzer"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq && apt-get install -y -qq g++ >/dev/null
fi

host=$(rustc -vV | sed -n 's/^host: //p')
export CARGO_TARGET_DIR="$root/target/fuzz"
# --target keeps these flags off build scripts; --cfg fuzzing as cargo fuzz sets it.
export RUSTFLAGS="--cfg fuzzing -C passes=sancov-module -C llvm-args=-sanitizer-coverage-level=4 \
-C llvm-args=-sanitizer-coverage-inline-8bit-counters -C llvm-args=-sanitizer-coverage-pc-table \
-C llvm-args=-sanitizer-coverage-trace-compares"
echo "== fuzz: build (${targets[*]}; $(rustc --version))"
(cd fuzz && cargo build --quiet --release --target "$host" --bins)
bin="$CARGO_TARGET_DIR/$host/release"

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

report_crash() {
    local t=$1
    local crash
    crash=$(ls -t "$work/artifacts-$t"/* 2>/dev/null | head -1 || true)
    echo "fuzz: $t CRASHED" >&2
    if [ -n "$crash" ]; then
        mkdir -p "$root/target/fuzz/artifacts/$t"
        cp "$crash" "$root/target/fuzz/artifacts/$t/"
        echo "fuzz: input kept in target/fuzz/artifacts/$t/$(basename "$crash")" >&2
        echo "fuzz: input (hex): $(od -An -tx1 -v "$crash" | tr -d ' \n')" >&2
        echo "fuzz: input (base64): $(base64 -w0 "$crash")" >&2
        echo "fuzz: replay with: $bin/$t target/fuzz/artifacts/$t/$(basename "$crash")" >&2
        echo "fuzz: backtrace:" >&2
        RUST_BACKTRACE=1 "$bin/$t" "$crash" 2>&1 | grep -v '^INFO:\|^WARNING: Failed to find' >&2 || true
    fi
    exit 1
}

for t in "${targets[@]}"; do
    corpus="fuzz/corpus/$t"
    mkdir -p "$work/corpus-$t" "$work/artifacts-$t"
    n=$(find "$corpus" -type f | wc -l)
    echo "== fuzz: $t: replay the committed corpus ($n inputs)"
    # -runs=0: execute every input of the corpus once, then stop.
    "$bin/$t" -runs=0 -artifact_prefix="$work/artifacts-$t/" "$corpus" >"$work/replay-$t.log" 2>&1 \
        || { tail -40 "$work/replay-$t.log" >&2; report_crash "$t"; }
    if [ "$seconds" -gt 0 ]; then
        echo "== fuzz: $t: ${seconds} s"
        "$bin/$t" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=4096 \
            -print_final_stats=1 -artifact_prefix="$work/artifacts-$t/" \
            "$work/corpus-$t" "$corpus" >"$work/fuzz-$t.log" 2>&1 \
            || { tail -40 "$work/fuzz-$t.log" >&2; report_crash "$t"; }
        runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$work/fuzz-$t.log")
        cov=$(grep -o 'cov: [0-9]*' "$work/fuzz-$t.log" | tail -1)
        echo "fuzz: $t: ${runs:-?} inputs, ${cov:-cov: ?}, no crash"
    fi
done
