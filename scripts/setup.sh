#!/usr/bin/env bash
# One command: installs every Debian and npm dependency choreo needs (the tests' too), then
# builds what using choreo needs: the `choreo` executable (library, CLI, studio server) and the
# studio's front-end. The tests, benchmarks, the sanitizer tree and the fuzz targets are built by
# scripts/test.sh, stage by stage. Safe to run again.
#   CHOREO_JOBS=N   parallel compile jobs (default: all cores)
set -euo pipefail
cd "$(dirname "$0")/.."

DEBIAN_PACKAGES=(
  build-essential cmake ninja-build ccache pkg-config git
  libtorch-dev libopenblas0-pthread          # models; OpenBLAS, or BLAS falls back to reference
  libgloo-dev                                # torch.distributed's Gloo headers (src/train/distributed.cpp)
  nlohmann-json3-dev libcli11-dev libfmt-dev libeigen3-dev
  libcpp-httplib-dev libsqlite3-dev libssl-dev zlib1g-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  liblo-dev liblo-tools                      # `choreo live`: OSC (src/live); oscdump/oscsend (docs/live.md)
  chromium                                   # the studio's browser tests (headless)
  blender python3-numpy                      # tests/blender: Blender imports the BVH and GLB exports
  clang-14 libclang-rt-14-dev                # the libFuzzer targets (fuzz/build.sh)
)

missing=()
for pkg in "${DEBIAN_PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed" || missing+=("$pkg")
done
# Node.js and npm build the studio front-end. Many machines have them from elsewhere (nodesource,
# nvm), where Debian's packages would conflict: only install Debian's when the commands are absent.
command -v node >/dev/null 2>&1 || missing+=(nodejs)
command -v npm >/dev/null 2>&1 || missing+=(npm)
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get update
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y --no-install-recommends "${missing[@]}"
fi

if [ -f web/package-lock.json ]; then
  echo "setup: installing and building the studio front-end (web/)"
  npm ci --prefix web --no-audit --no-fund
  npm run build --prefix web
fi

source scripts/ccache-env.sh
cmake --preset default
cmake --build --preset default --target choreo -j "${CHOREO_JOBS:-$(nproc)}"
echo "setup: done. Run ./build/choreo --help or ./build/choreo studio; the tests: ./scripts/test.sh"
