#!/usr/bin/env bash
# Every test of the project: set up, then clippy with warnings as errors, the Rust tests (with
# and without std), rustfmt, stubtest, the project's own checks in Rust (`cargo xtask all`, in
# xtask/: the Cortex-A9 cross-build under qemu and the C ABI, the fuzz smoke, the instruction
# budgets) and pytest. Exits non-zero on the first failure.
set -euo pipefail
cd "$(dirname "$0")/.."
# clippy first: run after setup.sh in the same fresh clone, cargo's probe of clippy-driver
# (target info) fails on stray input and clippy lints nothing; before it, it passes.
echo "== clippy (all crates, all targets, warnings are errors)"
cargo clippy --quiet --workspace --all-targets -- -D warnings
bash scripts/setup.sh
echo "== cargo test (workspace default members)"
cargo test --quiet
echo "== cargo test xtask (the tooling's own tests)"
cargo test --quiet -p xtask
echo "== cargo test arc-core without std"
cargo test --quiet -p arc-core --no-default-features
echo "== cargo build arc-core without std (library alone)"
cargo build --quiet -p arc-core --no-default-features
echo "== rustfmt"
cargo fmt --all --check
echo "== stubtest (the .pyi stub matches the extension)"
.venv/bin/python -m mypy.stubtest quadarc._core
cargo xtask all
echo "== pytest"
.venv/bin/python -m pytest -q
