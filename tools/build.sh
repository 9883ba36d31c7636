#!/usr/bin/env bash
# Builds everything the two README commands need, the same way for both:
# the workspace in release mode (models, FMU cdylibs, CLI, packager), the FMUs' binaries
# once more against glibc 2.17, then the .fmu archives with fmu-pack at
# target/fmu/servovalve.fmu and target/fmu/cylinder.fmu. tools/main.sh and tools/test.sh
# both call this, so the FMUs that the tests check are the ones the main command ships.
set -euo pipefail
cd "$(dirname "$0")/.."

echo "== cargo build --release --workspace (models, FMU cdylibs, CLI, packager)"
cargo build --release --workspace
# The shipped binaries: the same crates linked against glibc 2.17 (manylinux2014) with
# cargo-zigbuild and zig from the pinned Python environment, so that they load on older
# Linux distributions too (tests/python/test_package.py checks the symbol versions).
echo "== cargo zigbuild: the FMUs' binaries for glibc 2.17"
PATH="$PWD/.venv/bin:$PATH" cargo zigbuild --release -q --target x86_64-unknown-linux-gnu.2.17 -p servovalve-fmu -p cylinder-fmu
echo "== fmu-pack: target/fmu/servovalve.fmu"
cargo run --release -q -p fmu-pack -- --lib target/x86_64-unknown-linux-gnu/release/libservovalve_fmu.so --out target/fmu/servovalve.fmu
echo "== fmu-pack: target/fmu/cylinder.fmu"
cargo run --release -q -p fmu-pack -- --model cylinder --lib target/x86_64-unknown-linux-gnu/release/libcylinder_fmu.so --out target/fmu/cylinder.fmu
