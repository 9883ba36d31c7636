#!/usr/bin/env bash
# Builds everything the two README commands need, the same way for both:
# the workspace in release mode (model, FMU cdylib, CLI, packager), the FMU's binary once
# more against glibc 2.17, then the .fmu with fmu-pack at target/fmu/servovalve.fmu. tools/main.sh and tools/test.sh both call this,
# so the FMU that the tests check is the one the main command ships.
set -euo pipefail
cd "$(dirname "$0")/.."

echo "== cargo build --release --workspace (model, FMU cdylib, CLI, packager)"
cargo build --release --workspace
# The shipped binary: the same crate linked against glibc 2.17 (manylinux2014) with
# cargo-zigbuild and zig from the pinned Python environment, so that it loads on older
# Linux distributions too (tests/python/test_package.py checks its symbol versions).
echo "== cargo zigbuild: the FMU's binary for glibc 2.17"
PATH="$PWD/.venv/bin:$PATH" cargo zigbuild --release -q --target x86_64-unknown-linux-gnu.2.17 -p servovalve-fmu
echo "== fmu-pack: target/fmu/servovalve.fmu"
cargo run --release -q -p fmu-pack -- --lib target/x86_64-unknown-linux-gnu/release/libservovalve_fmu.so --out target/fmu/servovalve.fmu
