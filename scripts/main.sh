#!/usr/bin/env bash
# The main job: set up, then reproduce the paper's scenarios into figures and a metrics table.
# Usage: bash scripts/main.sh [OUT_DIR]   (default: out)
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
exec .venv/bin/quadarc reproduce --out "${1:-out}"
