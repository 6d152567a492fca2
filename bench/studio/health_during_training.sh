#!/usr/bin/env bash
# Issue 13: does a training job in the studio leave it answering? Starts `choreo studio` over a
# scratch workspace, imports Bandai-Namco takes, times N requests each of /health and /api/takes
# with no job, then starts a training job through /api/train (the studio trains in-process, with
# the thread policy's `serving` rule) and times them again while it runs. Prints p50 / p95 / max
# milliseconds per route and phase (curl's time_total, one request at a time). Run on purpose:
#
#   bench/studio/health_during_training.sh                     # quick seq-vae, 200 requests
#   FAMILY=rnn PRESET=paper N=300 bench/studio/health_during_training.sh
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/../.." && pwd)"
CHOREO="${CHOREO:-$ROOT/build/choreo}"
DATA="${CHOREO_SHARED_DIR:-$ROOT/../shared}/data/bandai-namco-1"
FAMILY="${FAMILY:-seq-vae}"
PRESET="${PRESET:-quick}"
TAKES="${TAKES:-20}"
N="${N:-200}"
PORT="${PORT:-18737}"
[[ -x "$CHOREO" ]] || { echo "health: $CHOREO is missing: run scripts/setup.sh" >&2; exit 2; }
[[ -d "$DATA" ]] || { echo "health: $DATA is missing (the real data beside the checkout)" >&2; exit 2; }
command -v curl >/dev/null || { echo "health: needs curl" >&2; exit 2; }

ws=$(mktemp -d)
"$CHOREO" studio --workspace "$ws" --port "$PORT" --open-browser no >"$ws.log" 2>&1 &
studio=$!
trap 'kill $studio 2>/dev/null; wait $studio 2>/dev/null; rm -rf "$ws" "$ws.log"' EXIT
url="http://127.0.0.1:$PORT"
for _ in $(seq 100); do curl -sf "$url/health" >/dev/null && break; sleep 0.1; done

ids=()
for f in $(ls "$DATA"/*.bvh | head -n "$TAKES"); do
  id=$(curl -sf -H 'Content-Type: application/octet-stream' --data-binary @"$f" "$url/api/import?name=$(basename "$f")" |
       python3 -c 'import json,sys; print(json.load(sys.stdin)["take"]["id"])')
  ids+=("$id")
done
take_ids=$(IFS=,; echo "${ids[*]}")

times() {  # route -> one line of p50 / p95 / max ms over N requests
  local route=$1
  for _ in $(seq "$N"); do curl -s -o /dev/null -w '%{time_total}\n' "$url$route"; done |
    python3 -c '
import sys
t = sorted(float(x) * 1000 for x in sys.stdin)
print("p50 %.1f ms  p95 %.1f ms  max %.1f ms  (%d requests)" % (t[len(t) // 2], t[int(len(t) * 0.95)], t[-1], len(t)))'
}

echo "# studio over $TAKES Bandai-Namco takes; $(nproc) cores; $(uptime | sed 's/.*load/load/')"
echo "no job:   /health     $(times /health)"
echo "no job:   /api/takes  $(times /api/takes)"
job=$(curl -sf -H 'Content-Type: application/json' \
  -d "{\"take_ids\": [$take_ids], \"family\": \"$FAMILY\", \"preset\": \"$PRESET\", \"settings\": {\"steps\": 1000000}}" \
  "$url/api/train" | python3 -c 'import json,sys; print(json.load(sys.stdin)["job"]["id"])')
sleep 5  # past data preparation, into the steps
cpu0=$(ps -o cputimes= -p "$studio")
start=$(date +%s.%N)
echo "training: /health     $(times /health)"
echo "training: /api/takes  $(times /api/takes)"
python3 -c "print('# the studio used %.0f %% of a core while the requests were timed' % (100 * ($(ps -o cputimes= -p "$studio") - $cpu0) / ($(date +%s.%N) - $start)))"
curl -sf "$url/api/jobs" | python3 -c "
import json, sys
for j in json.load(sys.stdin)['jobs']:
    if j.get('id') == $job: print('# job', $job, '($FAMILY $PRESET):', json.dumps(j)[:400])"
