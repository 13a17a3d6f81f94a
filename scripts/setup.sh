#!/usr/bin/env bash
# Sets up a fresh machine for quadarc: a virtualenv in .venv with the Python packages, and the
# Rust extension built in release mode into it. Idempotent; safe to run again.
set -euo pipefail
cd "$(dirname "$0")/.."
if [ ! -x .venv/bin/python ]; then
    python3 -m venv .venv
fi
.venv/bin/python -m pip install --quiet --disable-pip-version-check -r requirements-dev.txt
VIRTUAL_ENV="$PWD/.venv" .venv/bin/maturin develop --release --quiet
