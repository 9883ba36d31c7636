#!/usr/bin/env bash
# The blind study of the diagnosis (issue 10, item 7): hidden-effect data that are not an
# inverse crime. For every effect of effects.md, none and two pairs, a hidden true valve
# (seven base parameters 5 % off, seeded signs) whose data set (3 amplitudes x 13
# frequencies, 10 Hz to 1 kHz, noise 0.05 dB / 0.3 deg, a leakage curve) is made through
# another path than the fit (fixed settling from rest, step/2, rtol 1e-8, longer windows); the
# diagnosis from the defaults, default options; each case's information limit (what an
# ideal estimator could reach on its data); five follow-up cases measure the same valves as
# the diagnosis' further test asks (low amplitudes, a band to 2 kHz, a second supply). About
# 19 minutes on 2 cores for the 18 cases. Cases and acceptance:
# crates/servovalve-study/src/blind.rs; CI runs a reduced grid (crates/servovalve-study/tests/analysis_blind.rs).
#
# A measurement: prints one line per case and the table (target/blind-study/blind_study.md,
# .json, each case's configuration and data set). Exits non-zero only if a case fails its
# acceptance (the effect named or ambiguous among look-alikes, its parameter within 10 %,
# the extended model within 0.5 dB / 6 deg RMS on the held-out band), never on time.
# Takes several minutes (a data set and a diagnosis per case).
# Usage: bash tools/bench/blind_diagnosis.sh [--out DIR] [--cases NAME,NAME] [--reduced]
set -euo pipefail
cd "$(dirname "$0")/../.."
cargo build --release -q -p servovalve-study --example blind_study
out=target/blind-study
args=("$@")
for ((i = 0; i < ${#args[@]}; i++)); do
  [ "${args[$i]}" = "--out" ] && out=${args[$((i + 1))]:-$out}
done
echo "cores: $(nproc), load average: $(cut -d' ' -f1-3 /proc/loadavg)"
status=0
target/release/examples/blind_study --out "$out" "$@" || status=$?
[ -f "$out/blind_study.md" ] && sed -n '/^| case/,/cases pass/p' "$out/blind_study.md"
exit $status
