#!/usr/bin/env bash
# Builds the fuzz targets (fuzz/build.sh) and runs each for SECONDS (default 60), one at a time
# in a single process (libFuzzer's default; -jobs=N would fork and log to ./fuzz-N.log):
#   fuzz/run.sh 30            every target for 30 s
#   fuzz/run.sh 300 bvh c3d   only those targets
# Each target's corpus grows in build-fuzz/corpus/<target> (seeded from fuzz/seeds/<target>);
# a crashing input is saved as build-fuzz/findings/<target>/crash-<sha1>. Exits 1 if any
# target found something. A summary line per target (runs, coverage, result) ends the output.
set -uo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
OUT="${FUZZ_OUT:-$ROOT/build-fuzz}"
SECONDS_EACH="${1:-60}"
shift || true
TARGETS="${*:-bvh c3d npy json csv model}"
if [[ -z "${FUZZ_NO_BUILD:-}" ]]; then  # FUZZ_NO_BUILD=1 runs the binaries already built
  TARGETS="$TARGETS" "$ROOT/fuzz/build.sh" "$OUT" >/dev/null || exit 2
fi

status=0
summary=()
for t in $TARGETS; do
  corpus="$OUT/corpus/$t" findings="$OUT/findings/$t" log="$OUT/logs/$t.log"
  if [[ ! -x "$OUT/fuzz_$t" ]]; then
    summary+=("fuzz_$t: MISSING $OUT/fuzz_$t (run fuzz/build.sh)")
    status=1
    continue
  fi
  mkdir -p "$corpus" "$findings" "$OUT/logs"
  dict=()
  [[ -f "$ROOT/fuzz/dicts/$t.dict" ]] && dict=(-dict="$ROOT/fuzz/dicts/$t.dict")
  # Sanitizer reports abort; a leak is a finding too. -rss_limit_mb / -malloc_limit_mb turn an
  # importer that believes a header's size claim into a finding instead of an OOM kill.
  ASAN_OPTIONS="abort_on_error=1:detect_leaks=1:allocator_may_return_null=0" \
  UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1" \
    "$OUT/fuzz_$t" "$corpus" "$ROOT/fuzz/seeds/$t" -max_total_time="$SECONDS_EACH" \
      -rss_limit_mb=2048 -malloc_limit_mb=1024 -timeout=10 -max_len=65536 \
      -artifact_prefix="$findings/" -print_final_stats=1 "${dict[@]}" >"$log" 2>&1
  rc=$?
  runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' | tail -1)
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 | grep -o '[0-9]*')
  if (( rc == 0 )); then result="ok"; else result="FOUND (rc $rc, see $log)"; status=1; fi
  summary+=("fuzz_$t: ${SECONDS_EACH}s, ${runs:-?} runs, cov ${cov:-?}: $result")
done
printf '%s\n' "${summary[@]}"
exit $status
