#!/usr/bin/env bash
# The quality benchmark (issue 12), run on purpose, never in CI: trains every family with a
# shipped recipe on real dance, generates from it, and scores what came out on takes the model
# never saw, beside the same scores for real held-out takes (the real-vs-real baseline).
#
#   bench/quality/run.sh                      # both datasets, the quick preset, 1 thread
#   PRESET=paper DATASETS=salsa bench/quality/run.sh
#   OUT=/tmp/quality THREADS=2 bench/quality/run.sh
#   FAMILIES=seq-vae VAE_ARGS="--latent 64" OUT=/tmp/q-latent64 bench/quality/run.sh   # one experiment
#   PRESET=paper MINUTES=10 bench/quality/run.sh   # the paper's sizes, the quick preset's budget
#
# Held out, as whole takes:
#   bandai  Bandai-Namco dataset 1: every take of the style "old" (11 takes) is held out, the
#           other 163 takes (14 styles) train. 30 fps, 22 joints.
#   salsa   CMU salsa: take 15, lead (60_15) and follower (61_15), is held out; the other 7
#           dances, both partners, train. Resampled from 120 to 30 fps first.
# Prints one JSON line per (dataset, model) on stdout; everything else (logs, models, generated
# takes, strip pictures) stays in $OUT. Needs build/choreo and python3 (standard library only).
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/../.." && pwd)"
CHOREO="${CHOREO:-$ROOT/build/choreo}"
SHARED="${CHOREO_SHARED_DIR:-$ROOT/../shared}"
DATA="$SHARED/data"
PRESET="${PRESET:-quick}"
DATASETS="${DATASETS:-bandai salsa}"
THREADS="${THREADS:-1}"
SEED="${SEED:-1}"
OUT="${OUT:-$ROOT/build/quality-$PRESET}"
# Steps per family: the preset's own unless given (the quick preset fits 10 min on 2 cores).
RNN_STEPS="${RNN_STEPS:-}"
VAE_STEPS="${VAE_STEPS:-}"
AE_STEPS="${AE_STEPS:-}"
SECONDS_GENERATED="${SECONDS_GENERATED:-60}"
MINUTES="${MINUTES:-}"  # a time budget per model (choreo train --minutes); empty = none
FAMILIES="${FAMILIES:-pose-ae rnn seq-vae}"  # the families to train and score
# Extra `choreo train` flags per family, for experiments against the shipped recipe.
AE_ARGS="${AE_ARGS:-}"
RNN_ARGS="${RNN_ARGS:-}"
VAE_ARGS="${VAE_ARGS:-}"

[[ -x "$CHOREO" ]] || { echo "quality: $CHOREO is missing: run scripts/setup.sh" >&2; exit 2; }
[[ -d "$DATA" ]] || { echo "quality: $DATA is missing (the real data beside the checkout)" >&2; exit 2; }
mkdir -p "$OUT"
log() { echo "quality: $*" >&2; }

split_bandai() {  # $1 = folder: train/ and test/ of symlinks (no data is copied)
  mkdir -p "$1/train" "$1/test"
  for f in "$DATA"/bandai-namco-1/*.bvh; do
    b=$(basename "$f")
    if [[ $b == *_old_* ]]; then ln -sf "$f" "$1/test/$b"; else ln -sf "$f" "$1/train/$b"; fi
  done
}
split_salsa() {  # resampled copies live in $OUT only
  mkdir -p "$1/train" "$1/test"
  for f in "$DATA"/cmu-salsa/*.bvh; do
    b=$(basename "$f" .bvh)
    dest=train
    [[ $b == *_15_* ]] && dest=test
    [[ -f "$1/$dest/$b.json" ]] || "$CHOREO" convert "$f" "$1/$dest/$b.json" --fps 30 >/dev/null
  done
}

has() { [[ " $FAMILIES " == *" $1 "* ]]; }

# Trains one model; prints its wall-clock seconds (0 for a family not in $FAMILIES).
train() {  # family model steps extra-flags
  local family=$1 model=$2 steps=$3 extra=$4 start end
  has "$family" || { echo 0; return; }
  local args=(train "$family" --preset "$PRESET" --data "$dir/train" --out "$model"
              --threads "$THREADS" --seed "$SEED")
  [[ -n "$steps" ]] && args+=(--steps "$steps")
  [[ -n "$MINUTES" ]] && args+=(--minutes "$MINUTES")
  # shellcheck disable=SC2206  # the extra flags are meant to split on spaces
  [[ -n "$extra" ]] && args+=($extra)
  start=$(date +%s.%N)
  "$CHOREO" "${args[@]}" >"$model.log" 2>&1 || { cat "$model.log" >&2; exit 1; }
  end=$(date +%s.%N)
  python3 -c "print(round($end - $start, 1))"
}

for dataset in $DATASETS; do
  dir="$OUT/$dataset"
  mkdir -p "$dir"
  case "$dataset" in
    bandai) split_bandai "$dir" ;;
    salsa) split_salsa "$dir" ;;
    *) echo "quality: unknown dataset '$dataset' (bandai, salsa)" >&2; exit 2 ;;
  esac
  fps=30
  frames=$((SECONDS_GENERATED * fps))
  prompt=$(ls -SL "$dir"/test/* | head -1)  # the longest held-out take
  log "$dataset: training $FAMILIES ($PRESET, $THREADS thread(s))"
  t_ae=$(train pose-ae "$dir/ae.choreo" "$AE_STEPS" "$AE_ARGS")
  t_rnn=$(train rnn "$dir/rnn.choreo" "$RNN_STEPS" "$RNN_ARGS")
  t_vae=$(train seq-vae "$dir/vae.choreo" "$VAE_STEPS" "$VAE_ARGS")

  log "$dataset: generating"
  rm -rf "$dir/gen"
  mkdir -p "$dir/gen"
  if has pose-ae; then
    "$CHOREO" eval --model "$dir/ae.choreo" --data "$dir/test" --all --json --threads "$THREADS" >"$dir/gen/ae_eval.json"
  fi
  if has rnn; then
    "$CHOREO" generate --model "$dir/rnn.choreo" --frames "$frames" --count 4 --seed "$SEED" \
      --format json --out "$dir/gen/rnn_free" >/dev/null
    "$CHOREO" generate --model "$dir/rnn.choreo" --prompt "$prompt" --frames "$frames" --count 4 \
      --seed "$SEED" --format json --out "$dir/gen/rnn_prompted" >/dev/null
  fi
  if has seq-vae; then
    "$CHOREO" eval --model "$dir/vae.choreo" --data "$dir/test" --all --json --threads "$THREADS" >"$dir/gen/vae_eval.json"
    for s in 0 0.5 1 2 3 4; do
      "$CHOREO" vary --model "$dir/vae.choreo" --input "$prompt" --start 0 --frames 128 \
        --sigma "$s" --count 4 --seed "$SEED" --format json --out "$dir/gen/vary_$s" >/dev/null
    done
    "$CHOREO" sample --model "$dir/vae.choreo" --count 8 --seed "$SEED" --format json --out "$dir/gen/sample" >/dev/null
  fi

  score() {  # name generated... -> $dir/gen/NAME.json (against the held-out takes)
    local name=$1
    shift
    "$CHOREO" eval-motion "$@" --reference "$dir/test" --json >"$dir/gen/$name.json"
  }
  # The real-vs-real baseline: held-out takes scored against the training takes.
  "$CHOREO" eval-motion "$dir/test" --reference "$dir/train" --json >"$dir/gen/real.json"
  if has rnn; then
    score rnn_free "$dir/gen/rnn_free"
    score rnn_prompted "$dir/gen/rnn_prompted"
  fi
  if has seq-vae; then
    for s in 0 0.5 1 2 3 4; do score "vary_$s" "$dir/gen/vary_$s" --source "$prompt" --start 0; done
    score sample "$dir/gen/sample"
  fi
  # Joint angles against the training takes, the dancer's whole range of motion (the held-out
  # takes are one style's narrower range), in one call so the training takes are read once:
  # summarise.py takes each folder's joint_off_fraction from joints.json.
  joint_dirs=()
  for name in rnn_free rnn_prompted vary_0 vary_1 vary_3 sample; do
    if [[ -d "$dir/gen/$name" ]]; then joint_dirs+=("$dir/gen/$name"); fi
  done
  if ((${#joint_dirs[@]})); then
    "$CHOREO" eval-motion "${joint_dirs[@]}" --reference "$dir/train" --json >"$dir/gen/joints.json"
  fi
  # The classifier two-sample test (eval/discriminate.h) of each kind of generated take against
  # the training takes, with its real-vs-real floor: summarise.py reads discriminate_NAME.json.
  for name in rnn_free rnn_prompted sample; do
    if [[ -d "$dir/gen/$name" ]]; then
      "$CHOREO" eval-motion "$dir/gen/$name" --reference "$dir/train" --discriminate --json \
        >"$dir/gen/discriminate_$name.json"
    fi
  done

  # One picture: real, RNN (free), VAE at σ 0 / 1 / 3, a sample; an RNN-only run draws real and
  # two of its unprompted takes and one prompted one.
  if has rnn && has seq-vae; then
    "$CHOREO" render --strip "$prompt" "$dir/gen/rnn_free/take_000.json" "$dir/gen/vary_0/take_000.json" \
      "$dir/gen/vary_1/take_000.json" "$dir/gen/vary_3/take_000.json" "$dir/gen/sample/take_000.json" \
      "$dir/strip.svg" --labels "real (held out),rnn,vae σ0,vae σ1,vae σ3,vae sample" \
      --columns 10 --seconds 8 >/dev/null
  elif has rnn; then
    "$CHOREO" render --strip "$prompt" "$dir/gen/rnn_free/take_000.json" "$dir/gen/rnn_free/take_001.json" \
      "$dir/gen/rnn_prompted/take_000.json" "$dir/strip.svg" \
      --labels "real (held out),rnn,rnn (another take),rnn (prompted)" --columns 10 --seconds 8 >/dev/null
  fi

  python3 "$ROOT/bench/quality/summarise.py" "$dataset" "$dir" "$PRESET" "$THREADS" \
    "$t_ae" "$t_rnn" "$t_vae"
done
