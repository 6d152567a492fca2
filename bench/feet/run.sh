#!/usr/bin/env bash
# Feet that stay planted (issue 33): the RNN's takes with and without --clean-feet, their foot
# skating and physical foot contact (PFC) beside the real held-out takes', on the quality
# benchmark's held-out split (bench/quality/run.sh). Run on purpose, never in CI.
#
#   bench/feet/run.sh                         # OUT=build/feet, both datasets, 1 thread, seed 1
#   OUT=/work/q/feet THREADS=2 bench/feet/run.sh
#
# A dataset whose $OUT/DATASET/rnn.choreo is missing is first trained by bench/quality/run.sh
# (FAMILIES=rnn, the quick preset); one that has it is reused. Then 4 takes of 60 s unprompted
# and 4 prompted by the longest held-out take are generated twice with the same seed, plain and
# with --clean-feet, and scored against the held-out takes. Prints one JSON line per dataset
# (bench/feet/summarise.py); everything else stays in $OUT/DATASET/feet.
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/../.." && pwd)"
CHOREO="${CHOREO:-$ROOT/build/choreo}"
OUT="${OUT:-$ROOT/build/feet}"
DATASETS="${DATASETS:-bandai salsa}"
THREADS="${THREADS:-1}"
SEED="${SEED:-1}"
SECONDS_GENERATED="${SECONDS_GENERATED:-60}"

[[ -x "$CHOREO" ]] || { echo "feet: $CHOREO is missing: run scripts/setup.sh" >&2; exit 2; }
mkdir -p "$OUT"
for dataset in $DATASETS; do
  dir="$OUT/$dataset"
  if [[ ! -f "$dir/rnn.choreo" ]]; then
    echo "feet: $dataset: training the quick rnn (bench/quality/run.sh)" >&2
    OUT="$OUT" DATASETS="$dataset" FAMILIES=rnn THREADS="$THREADS" SEED="$SEED" \
      SECONDS_GENERATED="$SECONDS_GENERATED" "$ROOT/bench/quality/run.sh" >"$dir.quality.json"
  fi
  feet="$dir/feet"
  rm -rf "$feet"
  mkdir -p "$feet"
  frames=$((SECONDS_GENERATED * 30))
  prompt=$(ls -SL "$dir"/test/* | head -1)  # the longest held-out take, as quality/run.sh
  for clean in "" "--clean-feet"; do
    suffix=${clean:+_clean}
    "$CHOREO" generate --model "$dir/rnn.choreo" --frames "$frames" --count 4 --seed "$SEED" \
      --format json --out "$feet/rnn_free$suffix" $clean >"$feet/rnn_free$suffix.log"
    "$CHOREO" generate --model "$dir/rnn.choreo" --prompt "$prompt" --frames "$frames" --count 4 \
      --seed "$SEED" --format json --out "$feet/rnn_prompted$suffix" $clean >"$feet/rnn_prompted$suffix.log"
  done
  "$CHOREO" eval-motion "$dir/test" --reference "$dir/train" --json >"$feet/real.json"
  for name in rnn_free rnn_prompted rnn_free_clean rnn_prompted_clean; do
    "$CHOREO" eval-motion "$feet/$name" --reference "$dir/test" --json >"$feet/$name.json"
  done
  python3 "$ROOT/bench/feet/summarise.py" "$dataset" "$feet" "$THREADS"
done
