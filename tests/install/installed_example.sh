#!/usr/bin/env bash
# ctest Install.ExampleBuildsAndRuns: the library as another program uses it. Installs the
# build tree into a scratch prefix, checks that the installed headers include no LibTorch
# header, configures and builds examples/dance against the installed package
# (find_package(choreo) -> choreo::choreo), runs it (read, train, load, generate, write), and
# checks that pkg-config resolves the installed choreo.pc.
#   installed_example.sh BUILD_DIR SOURCE_DIR SCRATCH_DIR
set -euo pipefail
build="$1" source="$2" scratch="$3"
rm -rf "$scratch"
mkdir -p "$scratch"
prefix="$scratch/prefix"

cmake --install "$build" --prefix "$prefix" >"$scratch/install.log"
test -f "$prefix/include/choreo/choreo.h"
if grep -rlE '#include <(torch|ATen|c10)/' "$prefix/include"; then
  echo "installed_example.sh: the public headers above include LibTorch" >&2
  exit 1
fi

cmake -S "$source/examples/dance" -B "$scratch/build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_PREFIX_PATH="$prefix" >"$scratch/configure.log"
cmake --build "$scratch/build"
"$scratch/build/dance" "$scratch/out" | tee "$scratch/run.log"
grep -q "^wrote $scratch/out/continued.npy: 60 frames of 8 points, continuing the prompt$" "$scratch/run.log"

pc=$(find "$prefix" -name choreo.pc)
PKG_CONFIG_PATH="$(dirname "$pc")" pkg-config --cflags --libs choreo | tee "$scratch/pkg-config.txt"
found=0
for flag in $(PKG_CONFIG_PATH="$(dirname "$pc")" pkg-config --cflags-only-I choreo); do
  [[ -f "${flag#-I}/choreo/choreo.h" ]] && found=1
done
((found)) || { echo "installed_example.sh: pkg-config's -I flags do not reach choreo/choreo.h" >&2; exit 1; }
echo "installed_example.sh: ok"
