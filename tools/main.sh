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
dataset=${DATASET:-$( (find data -name dataset.json -print -quit 2>/dev/null || true) | xargs -r dirname)}
if ! "$cli" compare --help >/dev/null 2>&1; then
  echo "skipped: $cli has no 'compare' command yet"
elif [ -z "$dataset" ]; then
  echo "skipped: no data set found (no data/**/dataset.json; set DATASET=<folder>)"
else
  "$cli" compare "$dataset" --out out/report
  echo "report: out/report/"
fi
echo "== done: figures and plots in out/"
