#!/usr/bin/env bash
# The fidelity budget of the cylinder's and the supply's default solver tolerance (issue 20,
# item 1; the valve's is tools/bench/fidelity_budget.sh): the shipped position servo
# co-simulated from the model crates at the shipped 1e-4 s step, the cylinder's and
# supply's rtol from 1e-6 to 1e-2 against the same run with them at 1e-10; the budget is a
# tenth of the coupling error the system carries anyway (the co-simulation against the
# monolith, measured in the same run), plus at most 1.5 internal steps per communication
# step. Exits non-zero if the tolerance given (default: their parameter's start value) is
# outside the budget. Takes a few seconds.
set -euo pipefail
cd "$(dirname "$0")/../.."
cargo run --release -q -p hydraulic-system --example system_budget -- "$@"
