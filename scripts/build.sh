#!/usr/bin/env bash
# Installs the dependencies if missing, then configures and builds ralc into build/ (executables in
# build/bin). Environment: RALC_BUILD_DIR (default build), RALC_BUILD_TYPE (default RelWithDebInfo),
# RALC_JOBS (default 2), RALC_SKIP_DEPS=1 to skip the dependency check. A build directory configured
# before (e.g. by hand with Makefiles and Release, as docs/deploy.md shows) keeps its generator and its
# build type unless RALC_BUILD_TYPE is set: cmake refuses to switch the generator of an existing cache.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
if [ "${RALC_SKIP_DEPS:-0}" != "1" ]; then
  bash "$root/scripts/install_deps.sh"
fi
build="${RALC_BUILD_DIR:-$root/build}"
args=()
if [ -f "$build/CMakeCache.txt" ]; then
  [ -n "${RALC_BUILD_TYPE:-}" ] && args+=(-DCMAKE_BUILD_TYPE="$RALC_BUILD_TYPE")
else
  args+=(-G Ninja -DCMAKE_BUILD_TYPE="${RALC_BUILD_TYPE:-RelWithDebInfo}")
fi
cmake -S "$root" -B "$build" "${args[@]}"
cmake --build "$build" -j "${RALC_JOBS:-2}"
