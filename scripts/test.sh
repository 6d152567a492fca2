#!/usr/bin/env bash
# One command: runs the whole test suite (unit, ml, cli, studio API and browser tests) with
# ctest. Real-data tests read ../shared/data beside the checkout and skip, saying so, without it.
set -euo pipefail
cd "$(dirname "$0")/.."
mkdir -p build/test-artifacts
ctest --preset default "$@"
