#!/usr/bin/env bash
# The fill benchmark (issue 32), run on purpose, never in CI: gaps of 15, 30 and 60 frames in the
# held-out takes of the quality benchmark's splits (bench/quality/run.sh: Bandai-Namco's style
# "old", salsa's take 15), filled by straight lines, a cross-fade, the pose AE's latent walk, the
# RNN and the VAE, scored against the real frames (choreo-fill-bench). Models come from the
# quality benchmark's folder; where they are missing it is run first (it trains them).
#
#   bench/fill/run.sh                        # both datasets, the quick preset, 1 thread
#   OUT=/tmp/quality DATASETS=salsa bench/fill/run.sh
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/../.." && pwd)"
PRESET="${PRESET:-quick}"
export OUT="${OUT:-$ROOT/build/quality-$PRESET}"
DATASETS="${DATASETS:-bandai salsa}"
THREADS="${THREADS:-1}"
BENCH="${BENCH:-$ROOT/build/choreo-fill-bench}"
[[ -x "$BENCH" ]] || { echo "fill: $BENCH is missing: cmake --build build --target choreo-fill-bench" >&2; exit 2; }
for dataset in $DATASETS; do
  dir="$OUT/$dataset"
  if [[ ! -f $dir/rnn.choreo || ! -f $dir/vae.choreo || ! -f $dir/ae.choreo ]]; then
    echo "fill: $dataset: training the models (bench/quality/run.sh)" >&2
    DATASETS=$dataset THREADS=$THREADS PRESET=$PRESET "$ROOT/bench/quality/run.sh" >/dev/null
  fi
  per_take=4
  [[ $dataset == salsa ]] && per_take=8  # two held-out takes there, eleven for Bandai-Namco
  echo "## $dataset"
  "$BENCH" --dir "$dir" --gaps 15,30,60 --per-take $per_take --threads "$THREADS" --strips "$dir/fill-strips"
done
