#!/usr/bin/env bash
# Builds the libFuzzer targets with clang under ASan + UBSan, straight from the sources (the
# main CMake build is not involved):  fuzz/build.sh [OUT_DIR]   (default build-fuzz/)
# Needs Debian clang-14 and libclang-rt-14-dev. Prints the binaries it built.
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
OUT="${1:-$ROOT/build-fuzz}"
CXX="${CXX_FUZZ:-clang++-14}"
# Compiles go through ccache when it is installed (scripts/setup.sh exports its settings), so a
# fresh checkout, whose build-fuzz/ is empty, does not recompile every importer from scratch.
LAUNCHER=""
command -v ccache >/dev/null 2>&1 && LAUNCHER="ccache"
JOBS="${JOBS:-2}"
TARGETS="${TARGETS:-bvh c3d npy json csv model}"
mkdir -p "$OUT/obj"

# -O1 keeps the sanitizers' reports readable while running ~3x faster than -O0; UBSan aborts
# on the first report so that libFuzzer records it as a crash with its input.
FLAGS=(-std=c++20 -g -O1 -fno-omit-frame-pointer -fsanitize=address,undefined
       -fno-sanitize-recover=undefined -I "$ROOT/src" -I "$ROOT/fuzz" -isystem /usr/include/eigen3)

# The importers and what they use. An object is rebuilt when its source or any header of src/
# is newer: a header that changed a struct's layout (options.h) under an object compiled before
# it made the model target crash in a destructor (ccache, when there, keeps this cheap).
SOURCES=("$ROOT"/src/motion/*.cpp)
# The model file's metadata reader uses the options and the preprocessing state it stores.
MODEL_SOURCES=("$ROOT/src/models/model_file.cpp" "$ROOT/src/models/options.cpp" "$ROOT/src/models/family.cpp"
               "$ROOT"/src/preprocess/*.cpp)
[[ " $TARGETS " == *" model "* ]] && SOURCES+=("${MODEL_SOURCES[@]}")
compile() {
  local src="$1" obj="$OUT/obj/$(basename "${1%.cpp}").o"
  if [[ ! -f "$obj" || "$src" -nt "$obj" || "$NEWEST_HEADER" -nt "$obj" ]]; then
    $LAUNCHER "$CXX" "${FLAGS[@]}" -fsanitize=fuzzer-no-link -c "$src" -o "$obj"
  fi
}
NEWEST_HEADER="$(ls -t "$ROOT"/src/*/*.h | head -1)"
export -f compile; export OUT CXX ROOT LAUNCHER NEWEST_HEADER
pids=()
for src in "${SOURCES[@]}"; do
  compile "$src" &
  pids+=($!)
  if (( ${#pids[@]} >= JOBS )); then wait "${pids[0]}"; pids=("${pids[@]:1}"); fi
done
for p in "${pids[@]}"; do wait "$p"; done

MOTION_OBJS=()
for src in "$ROOT"/src/motion/*.cpp; do MOTION_OBJS+=("$OUT/obj/$(basename "${src%.cpp}").o"); done
for t in $TARGETS; do
  objs=("${MOTION_OBJS[@]}")
  libs=(-lfmt)  # motion/take_record.cpp and the model's metadata format their messages
  if [[ "$t" == model ]]; then
    for src in "${MODEL_SOURCES[@]}"; do objs+=("$OUT/obj/$(basename "${src%.cpp}").o"); done
  fi
  bin="$OUT/fuzz_$t" stale=0
  for dep in "${objs[@]}" "$ROOT/fuzz/fuzz_$t.cpp" "$ROOT/fuzz/fuzz_common.h"; do
    [[ ! -f "$bin" || "$dep" -nt "$bin" ]] && stale=1
  done
  (( stale )) && "$CXX" "${FLAGS[@]}" -fsanitize=fuzzer "$ROOT/fuzz/fuzz_$t.cpp" "${objs[@]}" "${libs[@]}" -o "$bin"
  echo "$OUT/fuzz_$t"
done
