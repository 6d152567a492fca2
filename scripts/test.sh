#!/usr/bin/env bash
# One command: runs the whole test suite, in three stages, after scripts/setup.sh built them:
#   default   ctest --preset default: unit, ml, cli, studio API and browser tests (build/)
#   sanitize  ctest --preset sanitize: the unit tests under ASan + UBSan (build-sanitize/);
#             any sanitizer report or leak fails its test
#   fuzz      every libFuzzer target for CHOREO_FUZZ_SECONDS (default 15) from its seeds and
#             corpus (build-fuzz/); a crash, sanitizer report, leak or OOM fails the stage
# Real-data tests read ../shared/data beside the checkout and skip, saying so, without it.
#
#   scripts/test.sh                       all three stages
#   scripts/test.sh -R Bvh                arguments go to the default ctest, and then only that
#                                         stage runs (a filtered run is a developer's quick check)
#   CHOREO_TEST_STAGES="sanitize fuzz" scripts/test.sh    choose the stages explicitly
# Every stage runs even when an earlier one failed; the summary names the failed ones and the
# exit status is non-zero if any failed.
set -uo pipefail
cd "$(dirname "$0")/.."

if [[ -n "${CHOREO_TEST_STAGES:-}" ]]; then
  stages="$CHOREO_TEST_STAGES"
elif (($# > 0)); then
  stages="default"
else
  stages="default sanitize fuzz"
fi

run_default() {
  mkdir -p build/test-artifacts
  ctest --preset default "$@"
}
run_sanitize() {
  [[ -x build-sanitize/tests/choreo_unit_tests ]] || {
    echo "test.sh: build-sanitize/tests/choreo_unit_tests is missing: run scripts/setup.sh"
    return 2
  }
  ctest --preset sanitize
}
run_fuzz() {
  FUZZ_NO_BUILD=1 fuzz/run.sh "${CHOREO_FUZZ_SECONDS:-15}"
}

failed=()
summary=()
for stage in $stages; do
  case "$stage" in
    default | sanitize | fuzz) ;;
    *) echo "test.sh: unknown stage '$stage' (expected default, sanitize or fuzz)"; exit 2 ;;
  esac
  echo "=== test.sh: stage '$stage'"
  start=$(date +%s)
  if [[ "$stage" == default ]]; then run_default "$@"; else "run_$stage"; fi
  rc=$?
  took=$(($(date +%s) - start))
  if ((rc == 0)); then
    summary+=("  $stage: passed (${took} s)")
  else
    summary+=("  $stage: FAILED, exit $rc (${took} s)")
    failed+=("$stage")
  fi
done

echo "=== test.sh: summary"
printf '%s\n' "${summary[@]}"
if ((${#failed[@]} > 0)); then
  echo "test.sh: FAILED stage(s): ${failed[*]}"
  exit 1
fi
echo "test.sh: all stages passed"
