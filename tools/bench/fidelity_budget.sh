#!/usr/bin/env bash
# The fidelity budget of the solver tolerance (issue 20, item 1): for rtol from 1e-6 to
# 1e-2, the standard case's work and error, the frequency response (3 amplitudes, 10 Hz to
# 1 kHz) and the catalogue figures against a tight reference (rtol 1e-10) in the same run.
# Exits non-zero if the tolerance given (default: the FMU's default rtol) is outside the
# budget (a tenth of the model's stated fidelity; <= 1.5 internal steps per communication
# step and <= 1e-4 of the amplitude in the standard case). Takes a few minutes.
set -euo pipefail
cd "$(dirname "$0")/../.."
cargo run --release -q -p servovalve-size --example fidelity_budget -- "$@"
