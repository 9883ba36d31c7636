#!/usr/bin/env bash
# Builds everything the two README commands need, the same way for both:
# the workspace in release mode (models, FMU cdylibs, CLI, packager, the systems' monolithic
# reference), the FMUs' binaries once more against glibc 2.17 and for Windows (x86-64,
# mingw-w64), then the .fmu archives with fmu-pack at
# target/fmu/{servovalve,cylinder,supply,controller}.fmu (binaries/linux64 and win64), and their
# FMI 3.0 archives target/fmu/<model>-fmi3.fmu (crates/<model>-fmu3, fmu-pack --fmi3;
# binaries/x86_64-linux and x86_64-windows). tools/main.sh and tools/test.sh
# both call this, so the FMUs that the tests check are the ones the main command ships.
# The packed binaries are stripped of debug information (target/ship).
set -euo pipefail
cd "$(dirname "$0")/.."

echo "== cargo build --release --workspace (models, FMU cdylibs, CLI, packager)"
cargo build --release --workspace
# The shipped binaries: the same crates linked against glibc 2.17 (manylinux2014) with
# cargo-zigbuild and zig from the pinned Python environment, so that they load on older
# Linux distributions too (tests/python/test_package.py checks the symbol versions).
echo "== cargo zigbuild: the FMUs' binaries for glibc 2.17"
PATH="$PWD/.venv/bin:$PATH" cargo zigbuild --release -q --target x86_64-unknown-linux-gnu.2.17 -p servovalve-fmu -p cylinder-fmu -p supply-fmu -p controller-fmu -p servovalve-fmu3 -p cylinder-fmu3 -p supply-fmu3 -p controller-fmu3
# The Windows DLLs (binaries/win64): the same crates cross-compiled with Debian's mingw-w64,
# libgcc and winpthreads linked statically (.cargo/config.toml), so that each DLL imports
# only Windows' own DLLs (tools/win64_check.sh checks that, and runs them under wine).
echo "== cargo build --target x86_64-pc-windows-gnu: the FMUs' Windows DLLs"
cargo build --release -q --target x86_64-pc-windows-gnu -p servovalve-fmu -p cylinder-fmu -p supply-fmu -p controller-fmu -p servovalve-fmu3 -p cylinder-fmu3 -p supply-fmu3 -p controller-fmu3
# The shipped binaries without their debug information (the release profile keeps it for
# profiling): stripped copies in target/ship, the exported (dynamic) symbols untouched.
echo "== strip: the shipped binaries without debug information (target/ship)"
mkdir -p target/ship
for model in servovalve cylinder supply controller; do
  for lib in ${model}_fmu ${model}_fmu3; do
    strip --strip-debug -o target/ship/lib$lib.so target/x86_64-unknown-linux-gnu/release/lib$lib.so
    x86_64-w64-mingw32-strip --strip-debug -o target/ship/$lib.dll target/x86_64-pc-windows-gnu/release/$lib.dll
  done
done
for model in servovalve cylinder supply controller; do
  echo "== fmu-pack: target/fmu/$model.fmu"
  cargo run --release -q -p fmu-pack -- --model $model --lib target/ship/lib${model}_fmu.so --win64-lib target/ship/${model}_fmu.dll --out target/fmu/$model.fmu
  echo "== fmu-pack --fmi3: target/fmu/$model-fmi3.fmu"
  cargo run --release -q -p fmu-pack -- --model $model --fmi3 --lib target/ship/lib${model}_fmu3.so --win64-lib target/ship/${model}_fmu3.dll --out target/fmu/$model-fmi3.fmu
done
