#!/usr/bin/env bash
# Every test of the project: set up, then the Rust tests (with and without std), clippy with
# warnings as errors, and pytest. Exits non-zero on the first failure.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
echo "== cargo test (workspace default members)"
cargo test --quiet
echo "== cargo test arc-core without std"
cargo test --quiet -p arc-core --no-default-features
echo "== cargo build arc-core without std (library alone)"
cargo build --quiet -p arc-core --no-default-features
echo "== rustfmt"
cargo fmt --all --check
echo "== clippy (all crates, all targets, warnings are errors)"
# In a fresh clone, clippy's first probe of the compiler (target info, cached in
# target/.rustc_info.json) has been seen to fail with unrelated text on its standard input and
# the failure gets cached; a second run with the cache entry dropped succeeds. Retry once for
# exactly that failure; any real lint still fails the run.
if ! cargo clippy --quiet --workspace --all-targets -- -D warnings 2>target/clippy.log; then
    if grep -q "failed to run \`rustc\` to learn about target-specific information" target/clippy.log; then
        echo "  (compiler probe failed; dropping its cache entry and running clippy again)"
        rm -f target/.rustc_info.json
        cargo clippy --quiet --workspace --all-targets -- -D warnings
    else
        cat target/clippy.log
        exit 1
    fi
fi
echo "== stubtest (the .pyi stub matches the extension)"
.venv/bin/python -m mypy.stubtest quadarc._core
bash scripts/test-arm.sh
bash scripts/fuzz.sh
bash scripts/bench-check.sh
echo "== pytest"
.venv/bin/python -m pytest -q
