#!/usr/bin/env bash
# One-time (idempotent) set-up of a fresh Debian machine for this project:
# the Debian packages that the build and the tests need, and a pinned Python
# environment in .venv. Safe to run again; it skips what is already there.
set -euo pipefail
cd "$(dirname "$0")/.."

# Debian packages: libclang for bindgen (build.rs), libtbb12 for ecospy,
# a C compiler for the header-compatibility test, binutils (nm) for the symbol test,
# mingw-w64 (the linker of the FMUs' win64 DLLs, objdump for their exports) and wine64
# (tools/win64_check.sh runs the Windows build of the project's importer under it).
need=()
for p in libclang1-14 libclang-common-14-dev libtbb12 gcc binutils gcc-mingw-w64-x86-64 wine64; do
  dpkg -s "$p" >/dev/null 2>&1 || need+=("$p")
done
if [ ${#need[@]} -gt 0 ]; then
  SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${need[@]}"
fi

# rustfmt and clippy: tools/test.sh checks the format and the lints with them.
for c in rustfmt clippy; do
  rustup component list --installed | grep -q "^$c-" || rustup component add "$c"
done

# The Rust standard library for the FMUs' Windows binaries (linker: .cargo/config.toml).
rustup target list --installed | grep -qx x86_64-pc-windows-gnu || rustup target add x86_64-pc-windows-gnu

# Python environment, pinned in tools/requirements.txt.
stamp=.venv/.requirements.sha
want=$(sha256sum tools/requirements.txt | cut -d' ' -f1)
if [ ! -f "$stamp" ] || [ "$(cat "$stamp")" != "$want" ]; then
  python3 -m venv .venv
  .venv/bin/pip install -q --upgrade pip
  .venv/bin/pip install -q -r tools/requirements.txt
  echo "$want" > "$stamp"
fi
