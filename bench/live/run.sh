#!/usr/bin/env bash
# `choreo live` on loopback, 60 fps for 60 s, with an untrained paper-size RNN and a quick VAE
# (untrained weights time the same as trained ones). Results: docs/benchmarks.md, "Live".
#   bench/live/run.sh [SECONDS]   (needs build/choreo and build/choreo-live-bench)
set -euo pipefail
cd "$(dirname "$0")/../.."
seconds="${1:-60}"
data="${CHOREO_SHARED_DIR:-../shared}/data/mariel/mariel_selected_15x2000.json"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
./build/choreo train rnn --preset paper --steps 1 --data "$data" --out "$work/paper-rnn.choreo" --device cpu >/dev/null
./build/choreo train seq-vae --preset quick --steps 1 --data "$data" --out "$work/quick-vae.choreo" --device cpu >/dev/null
for model in paper-rnn quick-vae; do
  echo "load average before: $(cut -d' ' -f1-3 /proc/loadavg)"
  ./build/choreo-live-bench --model "$work/$model.choreo" --seconds "$seconds" --fps 60
done
