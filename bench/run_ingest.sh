#!/usr/bin/env bash
# Ingest benchmark: choreo-bench against the three.js BVHLoader peer on the same BVH files, in
# the same session, and the ratio. Results go in docs/benchmarks.md ("Ingest").
#
#   bench/run_ingest.sh [BUILD_DIR] [FILE...]
#     BUILD_DIR  where choreo-bench was built (default: build)
#     FILE...    BVH files (default: every take in ../shared/data/bandai-namco-1)
#   REPEAT=N     passes for choreo-bench, the fastest is reported (default 5)
#
# The peer folder under ../shared is read-only, so it is copied to a temporary directory and
# its npm dependency (three) is installed there.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
shared="${CHOREO_SHARED_DIR:-$root/../shared}"
build="${1:-$root/build}"
shift || true
bench="$build/choreo-bench"
[[ -x "$bench" ]] || { echo "run_ingest.sh: $bench not found; build the choreo-bench target" >&2; exit 1; }
if (($# > 0)); then files=("$@"); else files=("$shared"/data/bandai-namco-1/*.bvh); fi
[[ -f "${files[0]}" ]] || { echo "run_ingest.sh: no input files (is $shared/data there?)" >&2; exit 1; }

peer_dir="$(mktemp -d)"
trap 'rm -rf "$peer_dir"' EXIT
cp -r "$shared/peers/three-bvh/." "$peer_dir"
(cd "$peer_dir" && npm install --silent >/dev/null)

echo "# peer: node bvh_fk.mjs (three.js BVHLoader + AnimationMixer), ${#files[@]} files" >&2
peer_json="$(node "$peer_dir/bvh_fk.mjs" "${files[@]}")"
echo "peer:   $peer_json"
echo "# choreo: choreo-bench ingest --repeat ${REPEAT:-5}" >&2
ours_json="$("$bench" ingest --repeat "${REPEAT:-5}" "${files[@]}")"
echo "choreo: $ours_json"

node -e '
const peer = JSON.parse(process.argv[1]), ours = JSON.parse(process.argv[2]);
const r = (k) => (ours[k] / peer[k]).toFixed(1);
console.log(`ratio:  ${r("mb_per_s")}x MB/s, ${r("frames_per_s")}x frames/s ` +
            `(choreo ${ours.mb_per_s.toFixed(0)} MB/s ${ours.frames_per_s.toFixed(0)} frames/s, ` +
            `peer ${peer.mb_per_s.toFixed(1)} MB/s ${peer.frames_per_s.toFixed(0)} frames/s)`);
if (ours.frames !== peer.frames) { console.error(`frame counts differ: ${ours.frames} vs ${peer.frames}`); process.exit(1); }
' "$peer_json" "$ours_json"
