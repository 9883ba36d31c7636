#!/usr/bin/env bash
# THE main job (README): set-up, build, package the .fmu, then the demo through fmpy
# (key figures on stdout and in out/key_figures.json, plots in out/*.png), then the
# comparison report on the shipped data set (out/report/) when the CLI has it.
set -euo pipefail
cd "$(dirname "$0")/.."

echo "== set-up (apt packages, pinned .venv)"
bash tools/setup.sh
bash tools/build.sh
mkdir -p out
echo "== demo: the FMU through fmpy"
.venv/bin/python tools/demo.py --fmu target/fmu/servovalve.fmu --out out

echo "== comparison report"
cli=target/release/servovalve
dataset=${DATASET:-tools/data/d765-synthetic}
if ! "$cli" compare --help >/dev/null 2>&1; then
  echo "skipped: $cli has no 'compare' command yet"
elif [ ! -f "$dataset/dataset.json" ]; then
  echo "skipped: no data set at $dataset (no dataset.json; set DATASET=<folder>)"
else
  "$cli" compare --data "$dataset" --out out/report
  echo "report: out/report/report.md (from $dataset)"
fi
echo "== done: key figures and plots in out/, report in out/report/"
