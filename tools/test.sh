#!/usr/bin/env bash
# THE test command (README): set-up, build, package, every Rust test, the Python tests
# on the packaged .fmu. A failed set-up or build stops at once; the two test suites both
# run (every failure is reported), and any failure makes the exit status non-zero.
set -euo pipefail
cd "$(dirname "$0")/.."
start=$(date +%s)

echo "== set-up (apt packages, pinned .venv)"
bash tools/setup.sh
bash tools/build.sh

failed=()
# The tree is rustfmt-clean; a change that is not formatted fails here (run `cargo fmt --all`).
echo "== cargo fmt --all --check"
cargo fmt --all --check || failed+=("cargo fmt --check")
# Clippy-clean too: a warning fails here; where a lint is wrong for the code, a targeted
# #[allow(clippy::...)] at that item says why (no crate-wide allows).
echo "== cargo clippy --workspace --all-targets -- -D warnings"
cargo clippy --workspace --all-targets -- -D warnings || failed+=("cargo clippy")
# The FMI layer's panic test hook is code too: lint every crate that has the feature
# (found in the Cargo.toml files, so a new FMU is included) with it on.
hooks=()
for toml in crates/*/Cargo.toml; do
  if grep -q '^fmi-test-hooks *=' "$toml"; then
    hooks+=(-p "$(sed -n 's/^name = "\(.*\)"/\1/p' "$toml" | head -n1)")
  fi
done
echo "== cargo clippy ${hooks[*]} --all-targets --features fmi-test-hooks -- -D warnings"
cargo clippy "${hooks[@]}" --all-targets --features fmi-test-hooks -- -D warnings || failed+=("cargo clippy --features fmi-test-hooks")
echo "== cargo test --release --workspace"
cargo test --release --workspace --no-fail-fast || failed+=("cargo test")
echo "== tools/win64_check.sh (each .fmu's win64 DLL under wine, by the project's importer built for Windows)"
bash tools/win64_check.sh || failed+=("win64 check")
echo "== pytest tests/python (fmpy, fmutool, libcosim, ecos on target/fmu/servovalve.fmu and cylinder.fmu)"
.venv/bin/pytest -q tests/python || failed+=("pytest")
# Last, so that nothing above uses it: the release build with the FMI layer's panic test
# hook (a separate build of the library; the packaged .fmu never has the hook).
echo "== cargo test --release -p servovalve-fmu --features fmi-test-hooks --test fmi_panic"
cargo test --release -p servovalve-fmu --features fmi-test-hooks --test fmi_panic || failed+=("fmi_panic with test hooks")
echo "== cargo test --release -p servovalve-fmu3 --features fmi-test-hooks --test fmi3_panic"
cargo test --release -p servovalve-fmu3 --features fmi-test-hooks --test fmi3_panic || failed+=("fmi3_panic with test hooks")

took=$(( $(date +%s) - start ))
if [ ${#failed[@]} -gt 0 ]; then
  echo "== FAILED: ${failed[*]} (after $took s)"
  exit 1
fi
echo "== all tests passed in $took s"
