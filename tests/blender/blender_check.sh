#!/usr/bin/env bash
# Blender (Debian's, headless) imports choreo's BVH and GLB exports and must put every joint
# within 1 mm of choreo's positions, on a real take and on a generated one, for the capture's rig
# and Mixamo's. CTest: blender_clients (label export). Usage: blender_check.sh CHOREO SHARED_DIR
set -euo pipefail
choreo=$1
shared=$2
here=$(cd "$(dirname "$0")" && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
bandai=$shared/data/bandai-namco-1/dataset-1_bow_active_001.bvh
salsa=$shared/data/cmu-salsa/60_02_scaled.bvh
if [ ! -f "$bandai" ]; then echo "skip: $bandai is absent"; exit 0; fi

failures=0
# check LABEL FILE REF.json: Blender's import of FILE against choreo's positions in REF.json.
check() {
  local line
  line=$(blender -b --factory-startup --python "$here/joint_positions.py" -- "$2" "$3" 2>&1 |
         grep CHOREO_BLENDER || true)
  local worst=${line#*worst_mm=}
  worst=${worst%% *}
  if [ -n "$line" ] && awk -v w="$worst" 'BEGIN { exit !(w <= 1.0) }'; then
    echo "ok   $1: ${line#CHOREO_BLENDER }"
  else
    echo "FAIL $1: ${line:-Blender did not finish the import}"
    failures=$((failures + 1))
  fi
}

for rig in source mixamo; do
  for take in bandai salsa; do
    in=${!take}
    "$choreo" export "$in" "$work/$take-$rig.json" --rig "$rig" >/dev/null 2>&1
    for ext in glb bvh; do
      "$choreo" export "$in" "$work/$take-$rig.$ext" --rig "$rig" >/dev/null 2>&1
      check "$take $rig .$ext" "$work/$take-$rig.$ext" "$work/$take-$rig.json"
    done
  done
done

# A generated take: a tiny RNN trained on the Bandai-Namco take. choreo's positions of a file are
# its own reading of the exported BVH (forward kinematics of the written rotations).
"$choreo" train rnn --data "$bandai" --out "$work/tiny.choreo" --preset quick --layers 1 --hidden 16 \
  --steps 30 --threads 1 --device cpu >/dev/null 2>&1
"$choreo" generate --model "$work/tiny.choreo" --frames 150 --seed 3 --out "$work/gen.json" >/dev/null 2>&1
for rig in source mixamo; do
  "$choreo" export "$work/gen.json" "$work/gen-$rig.bvh" --rig "$rig" >/dev/null 2>&1
  "$choreo" export "$work/gen.json" "$work/gen-$rig.glb" --rig "$rig" >/dev/null 2>&1
  "$choreo" convert "$work/gen-$rig.bvh" "$work/gen-$rig-ref.json" -q
  check "generated $rig .glb" "$work/gen-$rig.glb" "$work/gen-$rig-ref.json"
  check "generated $rig .bvh" "$work/gen-$rig.bvh" "$work/gen-$rig-ref.json"
done

if [ "$failures" -gt 0 ]; then echo "$failures Blender check(s) failed"; exit 1; fi
echo "all Blender checks passed"
