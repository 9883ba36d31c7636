#!/usr/bin/env bash
# Benchmark of the diagnosis (issue 10, item 5): wall time of `servovalve diagnose` on
#   1. a 3-amplitude x 13-frequency data set (10 Hz to 1 kHz, noise 0.05 dB / 0.3 deg,
#      base parameters perturbed, an electronics delay hidden): target <= 30 s on 2 cores;
#   2. the shipped data set tools/data/d765-synthetic: target <= 60 s.
# A measurement, not a test: it prints the times and the verdicts, and never fails on time.
# Usage: bash tools/bench/diagnose.sh   (after tools/build.sh or cargo build --release)
set -euo pipefail
cd "$(dirname "$0")/../.."
cli=target/release/servovalve
[ -x "$cli" ] || cargo build --release -p servovalve-cli --bin servovalve
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cat > "$work/config.json" <<'JSON'
{"name": "benchmark: 3 x 13, delay hidden, base perturbed", "supply_pressure_Pa": 21100000.0,
 "tank_pressure_Pa": 100000.0,
 "parameters": {"tau_d": 1.5e-4, "B_f": 1.32e-3, "K_m": 0.92, "m_s": 7.3e-3, "K_r": 1.72e3, "B_s": 3.75},
 "frequency_response": {"amplitudes_pct": [10, 40, 100], "f_min_Hz": 10, "f_max_Hz": 1000,
   "points": 13, "gain_noise_dB": 0.05, "phase_noise_deg": 0.3}}
JSON
"$cli" make-dataset --config "$work/config.json" --out "$work/data" --seed 7 >/dev/null 2>&1
# Wall and CPU (user + sys) seconds: on a machine shared with other jobs the wall time
# is inflated, the CPU time much less; both are printed with the load average.
run() {
  local label=$1 dir=$2
  local t0 t1 c0 c1
  t0=$(date +%s.%N)
  c0=$(awk '{print $14 + $15 + $16 + $17}' /proc/$$/stat)
  "$cli" diagnose --data "$dir" --json "$work/d.json" >"$work/out.txt" 2>"$work/err.txt"
  t1=$(date +%s.%N)
  c1=$(awk '{print $14 + $15 + $16 + $17}' /proc/$$/stat)
  printf '%-34s wall %6.1f s, CPU %6.1f s  %s\n' "$label" "$(echo "$t1 - $t0" | bc)" \
    "$(echo "($c1 - $c0) / $(getconf CLK_TCK)" | bc -l)" \
    "$(grep -m1 '^verdict:' "$work/out.txt" | cut -c1-100)"
}
echo "cores: $(nproc), load average: $(cut -d' ' -f1-3 /proc/loadavg)"
run "3 x 13 (target 30 s)" "$work/data"
run "shipped d765-synthetic (target 60 s)" tools/data/d765-synthetic
