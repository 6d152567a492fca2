#!/usr/bin/env bash
# One command: builds and runs the whole test suite, in four stages, after scripts/setup.sh
# installed the dependencies and built `choreo`. Each stage builds what it runs first (through
# ccache, so a warm machine rebuilds little):
#   default   builds the rest of build/ (tests, benchmarks), then ctest --preset default: unit,
#             ml, cli, studio API and browser tests
#   packages  ../shared/tools/check-setup-packages build scripts/setup.sh: every system header
#             the build included and every shared library its executables load comes from a
#             Debian package that setup.sh installs (or gets as a dependency), so a fresh
#             machine builds too; skipped, saying so, where ../shared/tools is absent
#   sanitize  builds the unit tests under ASan + UBSan (build-sanitize/), then ctest --preset
#             sanitize; any sanitizer report or leak fails its test
#   fuzz      builds the libFuzzer targets (build-fuzz/), then runs each for CHOREO_FUZZ_SECONDS
#             (default 15) from its seeds and corpus; a crash, sanitizer report, leak or OOM
#             fails the stage
# Real-data tests read ../shared/data beside the checkout and skip, saying so, without it.
#
#   scripts/test.sh                       all four stages
#   scripts/test.sh -R Bvh                arguments go to the default ctest, and then only that
#                                         stage runs (a filtered run is a developer's quick check)
#   CHOREO_TEST_STAGES="sanitize fuzz" scripts/test.sh    choose the stages explicitly
#   CHOREO_JOBS=N                         parallel compile jobs (default: all cores)
# Every stage runs even when an earlier one failed; the summary names the failed ones and the
# exit status is non-zero if any failed.
set -uo pipefail
cd "$(dirname "$0")/.."
source scripts/ccache-env.sh
jobs="${CHOREO_JOBS:-$(nproc)}"

if [[ -n "${CHOREO_TEST_STAGES:-}" ]]; then
  stages="$CHOREO_TEST_STAGES"
elif (($# > 0)); then
  stages="default"
else
  stages="default packages sanitize fuzz"
fi

# The whole default tree; a no-op when it is up to date.
build_default() {
  { [[ -f build/build.ninja ]] || cmake --preset default; } && cmake --build --preset default -j "$jobs"
}
run_default() {
  build_default || return 2
  mkdir -p build/test-artifacts
  ctest --preset default "$@"
}
run_packages() {
  local check=../shared/tools/check-setup-packages
  if [[ ! -x "$check" ]]; then
    echo "test.sh: $check is absent: the setup package check is skipped"
    note="skipped: $check is absent"
    return 0
  fi
  build_default || return 2
  "$check" build scripts/setup.sh
}
run_sanitize() {
  { cmake --preset sanitize && cmake --build --preset sanitize-unit -j "$jobs"; } || return 2
  ctest --preset sanitize
}
run_fuzz() {
  JOBS="$jobs" fuzz/run.sh "${CHOREO_FUZZ_SECONDS:-15}"
}

failed=()
summary=()
for stage in $stages; do
  case "$stage" in
    default | packages | sanitize | fuzz) ;;
    *) echo "test.sh: unknown stage '$stage' (expected default, packages, sanitize or fuzz)"; exit 2 ;;
  esac
  echo "=== test.sh: stage '$stage'"
  start=$(date +%s)
  note=""
  if [[ "$stage" == default ]]; then run_default "$@"; else "run_$stage"; fi
  rc=$?
  took=$(($(date +%s) - start))
  if ((rc == 0)); then
    summary+=("  $stage: ${note:-passed} (${took} s)")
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
