#!/usr/bin/env bash
# THE test command (README): set-up, build, package, every Rust test, the Python tests
# on the packaged .fmu. Stops at the first failure with a non-zero exit status.
set -euo pipefail
cd "$(dirname "$0")/.."
start=$(date +%s)

echo "== set-up (apt packages, pinned .venv)"
bash tools/setup.sh
bash tools/build.sh
echo "== cargo test --release --workspace"
cargo test --release --workspace
echo "== pytest tests/python (fmpy, fmutool, libcosim, ecos on target/fmu/servovalve.fmu)"
.venv/bin/pytest -q tests/python

echo "== all tests passed in $(( $(date +%s) - start )) s"
