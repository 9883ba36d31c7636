#!/usr/bin/env bash
# Builds everything the two README commands need, the same way for both:
# the library (cdylib, the FMU's binary) and the CLI in release mode, then the .fmu with
# fmu-pack at target/fmu/servovalve.fmu. tools/main.sh and tools/test.sh both call this,
# so the FMU that the tests check is the one the main command ships.
set -euo pipefail
cd "$(dirname "$0")/.."

echo "== cargo build --release --workspace (model, FMU cdylib, CLI, packager)"
cargo build --release --workspace
echo "== fmu-pack: target/fmu/servovalve.fmu"
cargo run --release -q -p fmu-pack -- --lib target/release/libservovalve_fmu.so --out target/fmu/servovalve.fmu
