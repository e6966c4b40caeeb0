#!/usr/bin/env bash
# Builds ralc with AddressSanitizer, LeakSanitizer and UndefinedBehaviorSanitizer into build-asan and runs
# the tests there (a separate command: slower than scripts/test.sh). Extra arguments go to ctest.
# Fast DDS 2.9 itself trips ASan's new-delete-type-mismatch check when deleting a writer (inside
# libfastrtps, not ralc code), so that one check is turned off.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bash "$root/scripts/install_deps.sh"
build="${RALC_ASAN_BUILD_DIR:-$root/build-asan}"
# EIGEN_MALLOC_ALREADY_ALIGNED: Eigen stops trusting glibc's 16-byte malloc alignment under
# __SANITIZE_ADDRESS__ and frees with its own aligned_free, while Debian's libceres (not instrumented)
# allocated with plain malloc: matrices filled inside Ceres (GradientChecker's results) would be freed
# wrongly. The flag keeps our code on Ceres' convention (glibc x86-64 malloc is 16-byte aligned).
flags="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -DEIGEN_MALLOC_ALREADY_ALIGNED=1"
# RelWithDebInfo: -O2 keeps the multi-process scenarios within (scaled) time; timeouts are stretched 4x.
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DRALC_TEST_TIMEOUT_SCALE=4 \
  -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined"
cmake --build "$build" -j "${RALC_JOBS:-2}"
export ASAN_OPTIONS="detect_leaks=1:new_delete_type_mismatch=0"
export UBSAN_OPTIONS="print_stacktrace=1"
exec ctest --test-dir "$build" --output-on-failure -j 2 --timeout 900 "$@"
