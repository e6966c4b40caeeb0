#!/usr/bin/env bash
# Installs the dependencies if missing, builds, and runs every test (unit, DDS, multi-process). Extra
# arguments go to ctest (e.g. -L multiprocess, -R launcher).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bash "$root/scripts/build.sh"
build="${RALC_BUILD_DIR:-$root/build}"
exec ctest --test-dir "$build" --output-on-failure -j 2 --timeout 600 "$@"
