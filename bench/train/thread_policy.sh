#!/usr/bin/env bash
# Does the default thread choice (no --threads: train/thread_policy.h) come within 10 % of the
# best --threads value? Trains a few steps of each family at 1 and 2 threads and with the
# default, on an idle machine and next to a competing 2-thread training, and prints one JSON
# line per run. Run on purpose (not in CI); needs build/choreo and ../shared/data.
#
#   bench/train/thread_policy.sh            # idle and loaded
#   LOADS=idle bench/train/thread_policy.sh
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/../.." && pwd)"
CHOREO="${CHOREO:-$ROOT/build/choreo}"
DATA="${CHOREO_SHARED_DIR:-$ROOT/../shared}/data/bandai-namco-1"
LOADS="${LOADS:-idle loaded}"
OUT="$(mktemp -d)"
trap 'kill $(jobs -p) 2>/dev/null || true; rm -rf "$OUT"' EXIT

# family preset steps [flags]
RUNS=("pose-ae quick 3000" "pose-ae paper 3000" "rnn quick 40" "rnn paper 20" "seq-vae quick 150"
      "seq-vae paper 6" "seq-vae paper 6 --no-bf16")

frames_per_s() {  # family preset steps threads ("default": leave --threads out) [flags]
  local threads=(--threads "$4")
  [[ $4 == default ]] && threads=()
  # shellcheck disable=SC2086  # the flags are meant to split on spaces
  "$CHOREO" train "$1" --preset "$2" --steps "$3" "${threads[@]}" ${5:-} --data "$DATA" \
    --out "$OUT/m.choreo" --checkpoint-every 1000000 2>"$OUT/log" |
    sed -n 's/.*(\([0-9.]*\) frames\/s).*/\1/p'
}

for load in $LOADS; do
  competitor=""
  if [[ $load == loaded ]]; then
    # Another user's training next to ours: 2 threads, endless, killed at the end.
    "$CHOREO" train seq-vae --preset paper --threads 2 --steps 100000 --data "$DATA" \
      --out "$OUT/other.choreo" --checkpoint-every 1000000 >/dev/null 2>&1 &
    competitor=$!
    sleep 20  # let it start and the load average rise
  fi
  for run in "${RUNS[@]}"; do
    read -r family preset steps flags <<<"$run"
    one=$(frames_per_s "$family" "$preset" "$steps" 1 "$flags")
    two=$(frames_per_s "$family" "$preset" "$steps" 2 "$flags")
    auto=$(frames_per_s "$family" "$preset" "$steps" default "$flags")
    # The choice goes in through the environment: it quotes ("OpenBLAS's pool").
    CHOSE=$(sed -n 's/^threads: //p' "$OUT/log") python3 -c "import json, os; one, two, auto = $one, $two, $auto; best = max(one, two)
print(json.dumps({'load': '$load', 'family': '$family', 'preset': '$preset', 'flags': '$flags', 'steps': $steps,
  'frames_per_s': {'1': one, '2': two, 'default': auto}, 'default_chose': os.environ['CHOSE'],
  'default_over_best': round(auto / best, 3)}))"
  done
  [[ -n $competitor ]] && kill "$competitor" && wait "$competitor" 2>/dev/null || true
done
