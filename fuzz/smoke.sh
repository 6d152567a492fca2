#!/usr/bin/env bash
# Builds every fuzz target and runs each for N seconds (default 20) from its seeds and
# the corpus left by earlier runs; exits non-zero when a target crashes, trips a sanitizer,
# leaks or allocates past the limits.   fuzz/smoke.sh [N]
# The crashing input is kept in build-fuzz/findings/<target>/; add it to
# tests/unit/fuzz_regressions_test.cpp once fixed. (CI builds and runs them in scripts/test.sh's
# fuzz stage: fuzz/run.sh 15.)
set -uo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
N="${1:-20}"
start=$(date +%s)
"$ROOT/fuzz/build.sh" "${FUZZ_OUT:-$ROOT/build-fuzz}" >/dev/null || { echo "fuzz build failed"; exit 2; }
built=$(date +%s)
FUZZ_NO_BUILD=1 "$ROOT/fuzz/run.sh" "$N"
rc=$?
echo "fuzz smoke: build $((built - start)) s, runs $(( $(date +%s) - built )) s, exit $rc"
exit $rc
