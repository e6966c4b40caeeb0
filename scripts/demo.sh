#!/usr/bin/env bash
# The main job: installs the dependencies if missing, builds, and runs the demo stack (two components
# exchanging checked messages over Fast DDS on this host only). Extra arguments go to `ralc launch`.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bash "$root/scripts/build.sh"
build="${RALC_BUILD_DIR:-$root/build}"
exec "$build/bin/ralc" launch "$root/deploy/stacks/demo.yaml" --max-runtime 120 "$@"
