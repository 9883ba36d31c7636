#!/usr/bin/env bash
# The per-step cost of the valve's Rodas4 against an earlier build, in one run (issue 20,
# item 2): builds examples/step_cost.rs of this tree and the same file against the base
# commit (default: the merge base with main; exported with `git archive` into
# target/step-base, no worktree), runs the two binaries alternately ROUNDS times on the
# standard case and prints, per tolerance, each build's best figures and the ratios
# base / this (above 1: this build is faster). Timings are figures, never test assertions:
# on a loaded machine only the ratios of one run mean something.
#
#   bash tools/bench/step_cost.sh [BASE_COMMIT] [ROUNDS]      (defaults: merge-base main, 5)
set -euo pipefail
cd "$(dirname "$0")/../.."
root=$(pwd)
base=${1:-$(git merge-base HEAD main)}
rounds=${2:-5}
dir="$root/target/step-base"
src="$dir/src-$(git rev-parse --short "$base")"
if [ ! -d "$src" ]; then
  mkdir -p "$src"
  git archive "$base" | tar -x -C "$src"
fi
cp examples/step_cost.rs "$src/examples/step_cost.rs"
echo "building base $(git rev-parse --short "$base") and this tree ($(git rev-parse --short HEAD)$(git diff --quiet || echo ', with local changes'))" >&2
(cd "$src" && CARGO_TARGET_DIR="$dir/target" cargo build --release -q --example step_cost)
cargo build --release -q --example step_cost
old="$dir/target/release/examples/step_cost"
new="$root/target/release/examples/step_cost"
out=$(mktemp -d)
for r in $(seq 1 "$rounds"); do
  "$old" --reps 1 >>"$out/old"
  "$new" --reps 1 >>"$out/new"
done
python3 - "$out/old" "$out/new" "$(git rev-parse --short "$base")" <<'EOF'
import sys
def load(path):
    runs = {}
    for line in open(path):
        f = dict(kv.split("=") for kv in line.split())
        runs.setdefault(f["rtol"], []).append(f)
    return runs
old, new, base = load(sys.argv[1]), load(sys.argv[2]), sys.argv[3]
keys = ["us_per_step", "us_rhs", "us_linearization", "us_drain"]
for rtol in old:
    o, n = old[rtol], new[rtol]
    work = lambda runs: {(r["steps"], r["attempts"], r["rhs_evals"]) for r in runs}
    same = work(o) == work(n) and len(work(o)) == 1
    steps, attempts, rhs = next(iter(work(n)))
    print(f"rtol {rtol}: {steps} steps, {attempts} attempts, {rhs} rhs evaluations"
          f" ({'same work in both builds' if same else 'THE WORK DIFFERS: ' + str(work(o)) + ' vs ' + str(work(n))})")
    print(f"  {'':18} {'base ' + base:>12} {'this':>12} {'base/this':>10}")
    for k in keys:
        bo = min(float(r[k]) for r in o)
        bn = min(float(r[k]) for r in n)
        print(f"  {k:18} {bo:12.4f} {bn:12.4f} {bo / bn:10.2f}")
    ro = min(float(r["us_per_step"]) for r in o) / min(float(r["us_rhs"]) for r in o)
    rn = min(float(r["us_per_step"]) for r in n) / min(float(r["us_rhs"]) for r in n)
    print(f"  {'step / rhs':18} {ro:12.2f} {rn:12.2f}")
EOF
rm -rf "$out"
