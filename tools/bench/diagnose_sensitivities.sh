#!/usr/bin/env bash
# Benchmark of the diagnosis' Jacobians (issue 20, item 3): `servovalve diagnose` on the
# shipped data set (or DATASET=<folder>) with the sensitivity runs (the tangent equations
# along each sine test, crates/servovalve-bench/src/frf/tangent.rs, opt-in:
# SERVOVALVE_DIAGNOSE_SENSITIVITIES=tangent) and with forward differences (the default),
# in one run each: the sine
# tests and sensitivity runs from the JSON, CPU seconds (user + sys) and the verdict.
# Target: at most 1,500 sine tests and 10 s CPU. A measurement, not a test: never fails on
# time. Usage: bash tools/bench/diagnose_sensitivities.sh (after cargo build --release)
set -euo pipefail
cd "$(dirname "$0")/../.."
cli=target/release/servovalve
[ -x "$cli" ] || cargo build --release -p servovalve-cli --bin servovalve
data=${DATASET:-tools/data/d765-synthetic}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
run() {
  local label=$1
  shift
  local c0 c1
  c0=$(awk '{print $14 + $15 + $16 + $17}' /proc/$$/stat)
  env "$@" "$cli" diagnose --data "$data" --json "$work/d.json" >"$work/out.txt" 2>"$work/err.txt"
  c1=$(awk '{print $14 + $15 + $16 + $17}' /proc/$$/stat)
  printf '%-22s sine tests %5s, sensitivity runs %5s, CPU %6.1f s  %s\n' "$label" \
    "$(grep -o '"sine_tests": *[0-9]*' "$work/d.json" | grep -o '[0-9]*$')" \
    "$(grep -o '"sensitivity_runs": *[0-9]*' "$work/d.json" | grep -o '[0-9]*$')" \
    "$(echo "($c1 - $c0) / $(getconf CLK_TCK)" | bc -l)" \
    "$(grep -m1 '^verdict:' "$work/out.txt" | cut -c1-80)"
}
echo "cores: $(nproc), load average: $(cut -d' ' -f1-3 /proc/loadavg), data: $data"
run "sensitivity runs" SERVOVALVE_DIAGNOSE_SENSITIVITIES=tangent
run "forward differences" SERVOVALVE_DIAGNOSE_SENSITIVITIES=
