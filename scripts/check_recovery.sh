#!/usr/bin/env bash
# The checkpointer's checks on plans of your own (issue #8, docs/checkpoints.md): for each PLAN (a built-in
# name, a map_server .yaml or a HouseExpo .json)
#   1. the recovery scenario: an undisturbed R-ALC run, then one with clutter put round the robot during
#      region 2, detected, the robot returned to the dock, the checkpoint restored, the run completed
#      (tests/recovery_scenario_test.cc);
#   2. the kill loop: an R-ALC exploration of PLAN for the state to save, then the checkpointer process
#      SIGKILLed 50 times (RALC_KILLS) at random moments of its saves (tests/checkpointer_kill_test.cc).
# Each plan's output goes to OUT/<plan>.{recovery,kill}.log; a summary is printed at the end. Exit 1 when
# any check failed.
#
#   scripts/check_recovery.sh [--build DIR] [--out DIR] [--only recovery|kill] PLAN...
set -euo pipefail

build=build
out=recovery_checks
only=""
plans=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --build) build="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --only) only="$2"; shift 2 ;;
    -h|--help) sed -n '2,13p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    -*) echo "check_recovery.sh: unknown option $1 (see --help)" >&2; exit 2 ;;
    *) plans+=("$1"); shift ;;
  esac
done
if [[ ${#plans[@]} -eq 0 ]]; then
  echo "check_recovery.sh: no plan given (see --help)" >&2
  exit 2
fi
tests="$build/bin/tests"
for t in recovery_scenario_test checkpointer_kill_test; do
  if [[ ! -x "$tests/$t" ]]; then
    echo "check_recovery.sh: $tests/$t is not built (cmake --build $build -j2)" >&2
    exit 2
  fi
done
mkdir -p "$out"

failed=0
summary=()
for plan in "${plans[@]}"; do
  case "$plan" in
    *.yaml|*.json) [[ -f "$plan" ]] || { echo "check_recovery.sh: no such plan file: $plan" >&2; exit 2; }
                   plan="$(realpath "$plan")" ;;
  esac
  name="$(basename "${plan%.*}")"
  if [[ "$only" != kill ]]; then
    echo "== $name: recovery scenario (two explorations; up to an hour of wall time on a large plan)"
    log="$out/$name.recovery.log"
    if RALC_TEST_DOMAIN=100 RALC_RECOVERY_PLAN="$plan" "$tests/recovery_scenario_test" \
        --gtest_filter='*ClutterDuringRegion2*' >"$log" 2>&1; then r=passed; else r=FAILED; failed=1; fi
    summary+=("$name recovery: $r")
    while IFS= read -r line; do summary+=("  $line"); done < <(grep '^\[ recovery \]' "$log" || true)
  fi
  if [[ "$only" != recovery ]]; then
    echo "== $name: checkpointer kill loop (an exploration, then ${RALC_KILLS:-50} kills)"
    log="$out/$name.kill.log"
    if RALC_TEST_DOMAIN=100 RALC_KILL_PLAN="$plan" "$tests/checkpointer_kill_test" >"$log" 2>&1; then
      r=passed
    else
      r=FAILED
      failed=1
    fi
    summary+=("$name kill loop: $r")
    while IFS= read -r line; do summary+=("  $line"); done < <(grep '^\[ kill \]' "$log" || true)
  fi
done
echo
printf '%s\n' "${summary[@]}"
echo "logs in $out/"
exit $failed
