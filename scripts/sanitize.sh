#!/usr/bin/env bash
# Sanitizer builds of ralc and its tests (separate commands: slower than scripts/test.sh).
#   bash scripts/sanitize.sh [asan] [CTEST ARGS...]   AddressSanitizer + LeakSanitizer + UBSan, build-asan/
#   bash scripts/sanitize.sh tsan [CTEST ARGS...]     ThreadSanitizer, build-tsan/
# Extra arguments go to ctest (e.g. -L unit, -R mapper). docs/testing.md "Sanitizers".
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
mode=asan
if [[ $# -gt 0 && ( $1 == asan || $1 == tsan ) ]]; then
  mode=$1
  shift
fi
bash "$root/scripts/install_deps.sh"
if [[ $mode == asan ]]; then
  build="${RALC_ASAN_BUILD_DIR:-$root/build-asan}"
  # EIGEN_MALLOC_ALREADY_ALIGNED: Eigen stops trusting glibc's 16-byte malloc alignment under
  # __SANITIZE_ADDRESS__ and frees with its own aligned_free, while Debian's libceres (not instrumented)
  # allocated with plain malloc: matrices filled inside Ceres (GradientChecker's results) would be freed
  # wrongly. The flag keeps our code on Ceres' convention (glibc x86-64 malloc is 16-byte aligned).
  flags="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -DEIGEN_MALLOC_ALREADY_ALIGNED=1"
  link="-fsanitize=address,undefined"
  scale=4
  # Fast DDS 2.9 itself trips ASan's new-delete-type-mismatch check when deleting a writer (inside
  # libfastrtps, not ralc code), so that one check is turned off.
  export ASAN_OPTIONS="detect_leaks=1:new_delete_type_mismatch=0"
  # Leaks inside uninstrumented libraries, each justified in tests/lsan.supp.
  export LSAN_OPTIONS="suppressions=$root/tests/lsan.supp"
  export UBSAN_OPTIONS="print_stacktrace=1"
else
  build="${RALC_TSAN_BUILD_DIR:-$root/build-tsan}"
  flags="-fsanitize=thread -fno-omit-frame-pointer"
  link="-fsanitize=thread"
  scale=8
  # A report fails the test (exit code 66); suppressions only for the uninstrumented libraries, each
  # justified in tests/tsan.supp.
  export TSAN_OPTIONS="suppressions=$root/tests/tsan.supp halt_on_error=0 exitcode=66 second_deadlock_stack=1 history_size=4"
fi
# RelWithDebInfo: -O2 keeps the multi-process scenarios within (scaled) time; timeouts are stretched.
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DRALC_TEST_TIMEOUT_SCALE=$scale \
  -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_EXE_LINKER_FLAGS="$link"
cmake --build "$build" -j "${RALC_JOBS:-2}"
if [[ $mode == tsan ]]; then
  # GCC 12's libtsan does not intercept pthread_mutex_clocklock, which libstdc++'s timed mutexes (most of
  # Fast DDS's) lock with: the shim turns it into the intercepted timedlock (tests/support/tsan_clocklock.c).
  cc -shared -fPIC -O2 -o "$build/libralc_tsan_clocklock.so" "$root/tests/support/tsan_clocklock.c"
  export LD_PRELOAD="$build/libralc_tsan_clocklock.so${LD_PRELOAD:+:$LD_PRELOAD}"
fi
exec ctest --test-dir "$build" --output-on-failure -j 2 --timeout 1800 "$@"
