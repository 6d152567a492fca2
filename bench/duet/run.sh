#!/usr/bin/env bash
# Duets (issue 34): the partner model on couples it never saw. The 12 CMU salsa couples are
# joined at 30 fps; 60_13/61_13, 60_14/61_14 and 60_15/61_15 are held out whole, the other 9
# train the quick partner (`choreo train duet`, its defaults). For every held-out couple the
# model makes the follower of the real lead and the lead of the real follower; each generated
# couple is scored against the real one (placement and facing frame by frame, beside the real
# followers of the other held-out takes laid beside the same lead), and the generated dancer's
# own dance against the real held-out dancers of that role; then each held-out lead is replayed
# live over OSC (choreo-partner-live-bench, one core). Run on purpose, never in CI.
#
#   bench/duet/run.sh                        # OUT=build/duet, 2 threads, seed 0
#   OUT=/work/q/duet THREADS=2 SEED=1 bench/duet/run.sh
#
# A $OUT/partner.choreo that exists is reused (delete it to retrain). Prints one JSON object
# (bench/duet/summarise.py); everything else stays in $OUT.
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/../.." && pwd)"
CHOREO="${CHOREO:-$ROOT/build/choreo}"
OUT="${OUT:-$ROOT/build/duet}"
DATA="${DATA:-$ROOT/../shared/data/cmu-salsa}"
THREADS="${THREADS:-2}"
SEED="${SEED:-0}"
HELD="${HELD:-13 14 15}"
TRAIN_FLAGS="${TRAIN_FLAGS:-}"

[[ -x "$CHOREO" ]] || { echo "duet: $CHOREO is missing: run scripts/setup.sh" >&2; exit 2; }
[[ -d "$DATA" ]] || { echo "duet: $DATA is missing (../shared/data/cmu-salsa)" >&2; exit 2; }
mkdir -p "$OUT/train" "$OUT/held" "$OUT/solo/lead" "$OUT/solo/follow"
for lead in "$DATA"/60_*_scaled.bvh; do
  take=$(basename "$lead" | cut -d_ -f2)
  side=train
  [[ " $HELD " == *" $take "* ]] && side=held
  out="$OUT/$side/couple_$take.json"
  [[ -f "$out" ]] || "$CHOREO" duet join "$lead" "$DATA/61_${take}_scaled.bvh" "$out" --fps 30 >/dev/null
  if [[ $side == held && ! -f "$OUT/solo/follow/couple_$take.json" ]]; then
    "$CHOREO" duet split "$out" "$OUT/solo/lead/couple_$take.json" "$OUT/solo/follow/couple_$take.json" >/dev/null
  fi
done
if [[ ! -f "$OUT/partner.choreo" ]]; then
  start=$(date +%s.%N)
  # shellcheck disable=SC2086
  "$CHOREO" train duet --data "$OUT/train" --out "$OUT/partner.choreo" --threads "$THREADS" \
    --seed "$SEED" $TRAIN_FLAGS >"$OUT/train.log" 2>&1
  echo "{\"train_wall_s\": $(echo "$(date +%s.%N) - $start" | bc)}" >"$OUT/train_time.json"
fi
rm -rf "$OUT/gen"
mkdir -p "$OUT/gen/follow" "$OUT/gen/lead" "$OUT/gen/follow_solo" "$OUT/gen/lead_solo" "$OUT/eval"
for couple in "$OUT"/held/*.json; do
  name=$(basename "$couple")
  for role in follow lead; do
    "$CHOREO" generate --model "$OUT/partner.choreo" --partner "$couple" --role "$role" --as-duet \
      --out "$OUT/gen/$role/$name" >/dev/null
    "$CHOREO" generate --model "$OUT/partner.choreo" --partner "$couple" --role "$role" \
      --out "$OUT/gen/${role}_solo/$name" >/dev/null
  done
  "$CHOREO" eval-motion --duet "$OUT/gen/follow/$name" "$OUT/gen/lead/$name" --reference "$OUT/held" \
    --source "$couple" --json >"$OUT/eval/$name"
  "$CHOREO" eval-motion --duet "$couple" --reference "$OUT/held" --source "$couple" --json >"$OUT/eval/real_$name"
done
for role in follow lead; do
  "$CHOREO" eval-motion "$OUT/gen/${role}_solo" --reference "$OUT/solo/$role" --json >"$OUT/eval/solo_$role.json"
done
# Live: each held-out lead replayed over OSC at 60 fps to the partner on one core.
LIVE_BENCH="${LIVE_BENCH:-$ROOT/build/choreo-partner-live-bench}"
if [[ -x "$LIVE_BENCH" ]]; then
  for couple in "$OUT"/held/*.json; do
    others=$(ls "$OUT"/held/*.json | grep -v "$(basename "$couple")" | paste -sd,)
    taskset -c 0 "$LIVE_BENCH" --model "$OUT/partner.choreo" --couple "$couple" --others "$others" --fps 60
  done >"$OUT/eval/live.jsonl"
fi
python3 "$ROOT/bench/duet/summarise.py" "$OUT" "$THREADS"
