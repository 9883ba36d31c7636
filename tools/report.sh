#!/usr/bin/env bash
# The comparison report step of tools/main.sh: `servovalve compare` on a data set, into
# out/report (or the folder given as $1). Any problem is a failure with one line saying
# why, never a skip: a missing or broken CLI, a missing data set, a failed comparison.
#   SERVOVALVE_CLI  the CLI to run (default target/release/servovalve, built by tools/build.sh)
#   DATASET         the data-set folder (default tools/data/d765-synthetic)
set -euo pipefail
cd "$(dirname "$0")/.."
cli=${SERVOVALVE_CLI:-target/release/servovalve}
dataset=${DATASET:-tools/data/d765-synthetic}
out=${1:-out/report}
if [ ! -x "$cli" ]; then
  echo "report: $cli is missing or not executable: build it with 'bash tools/build.sh'" >&2
  exit 1
fi
if ! help=$("$cli" compare --help 2>&1); then
  echo "report: '$cli compare --help' failed, so the CLI is broken: ${help%%$'\n'*}" >&2
  exit 1
fi
if [ ! -f "$dataset/dataset.json" ]; then
  echo "report: no data set at $dataset (no dataset.json; set DATASET=<folder>)" >&2
  exit 1
fi
if ! "$cli" compare --data "$dataset" --out "$out"; then
  echo "report: '$cli compare --data $dataset --out $out' failed (see above)" >&2
  exit 1
fi
echo "report: $out/report.md (from $dataset)"
