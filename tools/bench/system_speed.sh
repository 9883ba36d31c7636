#!/usr/bin/env bash
# How fast the shipped position servo runs in each engine (issue 20 item 4): CPU and wall
# seconds per simulated second, each engine in its own process (tools/system_speed.py; needs
# the FMUs of tools/build.sh). --baseline DIR runs another build's .fmu files interleaved.
set -euo pipefail
cd "$(dirname "$0")/../.."
exec .venv/bin/python tools/system_speed.py "$@"
