#!/usr/bin/env bash
# The full accuracy check of the fast sine test of the analysis (issue 10, item 5): every
# effect at typical and slow-end values, 3 amplitudes x 8 frequencies, against the
# converged reference; the linear hold against the midpoint hold at a 10x finer step.
# Exits non-zero if a difference exceeds 1e-3 dB or 0.01 deg. Takes a few minutes (the
# reference is slow). CI runs a reduced grid (crates/servovalve-study/tests/analysis_sine_fast.rs).
set -euo pipefail
cd "$(dirname "$0")/../.."
cargo run --release -q -p servovalve-study --example sine_accuracy
