#!/usr/bin/env bash
# Installs the dependencies if missing, then configures and builds ralc into build/ (executables in
# build/bin). Environment: RALC_BUILD_DIR (default build), RALC_BUILD_TYPE (default RelWithDebInfo),
# RALC_JOBS (default 2), RALC_SKIP_DEPS=1 to skip the dependency check.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
if [ "${RALC_SKIP_DEPS:-0}" != "1" ]; then
  bash "$root/scripts/install_deps.sh"
fi
build="${RALC_BUILD_DIR:-$root/build}"
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE="${RALC_BUILD_TYPE:-RelWithDebInfo}"
cmake --build "$build" -j "${RALC_JOBS:-2}"
