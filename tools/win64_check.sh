#!/usr/bin/env bash
# The win64 check (tools/test.sh runs it after tools/build.sh): each .fmu's Windows DLL,
# binaries/win64/<id>.dll, as a Windows importer meets it, under wine.
#
# For each of target/fmu/{servovalve,cylinder,supply,controller}.fmu:
#  1. the DLL's export table (mingw-w64 objdump) is exactly the dynamic symbols of the
#     linux64 binary, which fmi_symbols.rs checks are the 44 FMI 2.0 functions: the plain
#     names, undecorated; and it imports only Windows' own DLLs (no libgcc, winpthreads,
#     libstdc++ or other mingw runtime DLL);
#  2. fmu-check (crates/fmi-import, the project's importer) on Linux, on the linux64
#     binary, reproduces the cross-check result <id>_ref.csv bit for bit (the reference is
#     that binary's own run, recorded by fmu-pack);
#  3. fmu-check built for x86_64-pc-windows-gnu, run under wine on the win64 DLL: it loads,
#     has the 44 functions, refuses the bad calls, and reproduces <id>_ref.csv, the Linux
#     run, within 1e-9 of each column's magnitude (a thousandth of the experiment's RelTol,
#     1e-6: round-off in the two platforms' maths libraries, not a different solution).
#
# wine is started with no time limit (its first start creates the prefix in
# target/wine-prefix, which can take a minute on a loaded machine). Without wine this
# check fails: tools/setup.sh installs it.
set -euo pipefail
cd "$(dirname "$0")/.."

WINE=/usr/lib/wine/wine64
[ -x "$WINE" ] || WINE=$(command -v wine64 || command -v wine || true)
if [ -z "$WINE" ]; then
  echo "win64_check: NO WINE FOUND: the Windows DLLs are NOT checked (install it with bash tools/setup.sh)" >&2
  exit 1
fi
OBJDUMP=x86_64-w64-mingw32-objdump

WIN=x86_64-pc-windows-gnu
echo "-- fmu-check for Linux and for Windows (crates/fmi-import)"
cargo build --release -q -p fmi-import --bin fmu-check
cargo build --release -q --target $WIN -p fmi-import --bin fmu-check
work=target/win64-check
rm -rf "$work"
mkdir -p "$work"
cp target/$WIN/release/fmu-check.exe "$work/"
# Debian 12's wine 8.0 has no bcryptprimitives.dll, which Rust's std imports (every
# Windows 10 has it): a stand-in beside the .exe, for this check only (see the source).
x86_64-w64-mingw32-gcc -O2 -shared -o "$work/bcryptprimitives.dll" tools/wine/bcryptprimitives.c -ladvapi32

export WINEPREFIX="$PWD/target/wine-prefix" WINEDEBUG=-all WINEDLLOVERRIDES="mscoree,mshtml="

# The DLL names a DLL imports, lower case.
imports() { "$OBJDUMP" -p "$1" | sed -n 's/^\s*DLL Name: //p' | tr 'A-Z' 'a-z' | sort -u; }
# The names in a DLL's export table.
exports() { "$OBJDUMP" -p "$1" | sed -n '/\[Ordinal\/Name Pointer\] Table/,/^$/p' | sed -n 's/^\s*\[ *[0-9]*\] //p' | sort; }
# Windows' own DLLs (and its api-ms-win-* API sets) that Rust's std links to.
system_dll='^(kernel32|ntdll|msvcrt|userenv|ws2_32|advapi32|bcrypt|bcryptprimitives|api-ms-win-[a-z0-9-]+)\.dll$'

fail=0
for m in servovalve cylinder supply controller; do
  fmu=target/fmu/$m.fmu
  dir=$work/$m
  python3 -m zipfile -e "$fmu" "$dir"
  dll=$dir/binaries/win64/$m.dll
  so=$dir/binaries/linux64/$m.so
  if [ ! -f "$dll" ]; then
    echo "win64_check $m: $fmu has no binaries/win64/$m.dll" >&2; fail=1; continue
  fi
  want=$(nm -D --defined-only "$so" | awk '{print $NF}' | sort)
  got=$(exports "$dll")
  if [ "$got" != "$want" ] || [ "$(echo "$got" | wc -l)" -ne 44 ]; then
    echo "win64_check $m: the DLL's exports differ from the 44 of the linux64 binary:" >&2
    diff <(echo "$want") <(echo "$got") >&2 || true
    fail=1
  else
    echo "win64_check $m: the DLL exports the 44 FMI 2.0 functions (34 common and co-simulation, 10 Model Exchange), plain names, nothing else"
  fi
  bad=$(imports "$dll" | grep -Ev "$system_dll" || true)
  if [ -n "$bad" ]; then
    echo "win64_check $m: the DLL needs DLLs that are not Windows' own: $bad" >&2; fail=1
  else
    echo "win64_check $m: it imports Windows' own DLLs only: $(imports "$dll" | tr '\n' ' ')"
  fi
  target/release/fmu-check "$dir" --platform linux64 || fail=1
  "$WINE" "$work/fmu-check.exe" "$dir" --platform win64 --tolerance 1e-9 || fail=1
done
# The FMI 3.0 archives: each DLL statically (the project's importer speaks FMI 2.0 only,
# so they are not run under wine): the export table is exactly the linux binary's dynamic
# symbols, the 75 functions of FMI 3.0, and it imports Windows' own DLLs only.
for m in servovalve cylinder supply controller; do
  fmu3=target/fmu/$m-fmi3.fmu
  dir=$work/$m-fmi3
  python3 -m zipfile -e "$fmu3" "$dir"
  dll=$dir/binaries/x86_64-windows/${m}_fmi3.dll
  so=$dir/binaries/x86_64-linux/${m}_fmi3.so
  if [ ! -f "$dll" ]; then
    echo "win64_check $m-fmi3: $fmu3 has no binaries/x86_64-windows/${m}_fmi3.dll" >&2; fail=1; continue
  fi
  want=$(nm -D --defined-only "$so" | awk '{print $NF}' | sort)
  got=$(exports "$dll")
  if [ "$got" != "$want" ] || [ "$(echo "$got" | grep -c '^fmi3')" -ne 75 ]; then
    echo "win64_check $m-fmi3: the DLL's exports differ from the 75 FMI 3.0 functions of the linux binary:" >&2
    diff <(echo "$want") <(echo "$got") >&2 || true
    fail=1
  else
    echo "win64_check $m-fmi3: the DLL exports the 75 FMI 3.0 functions, plain names, nothing else (not run: no FMI 3.0 importer for Windows here)"
  fi
  bad=$(imports "$dll" | grep -Ev "$system_dll" || true)
  if [ -n "$bad" ]; then
    echo "win64_check $m-fmi3: the DLL needs DLLs that are not Windows' own: $bad" >&2; fail=1
  fi
done
# Let the wine server go (it would linger a few seconds otherwise).
"$(dirname "$WINE")/wineserver" -k 2>/dev/null || wineserver -k 2>/dev/null || true
if [ $fail -ne 0 ]; then
  echo "win64_check: FAILED" >&2
  exit 1
fi
echo "win64_check: the four win64 DLLs load under wine and reproduce the Linux cross-check results; the FMI 3.0 DLLs export and import what they should"
