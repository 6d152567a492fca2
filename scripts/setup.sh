#!/usr/bin/env bash
# One command: installs every Debian and npm dependency choreo needs, then builds everything
# (library, `choreo`, tests, benchmarks, the studio's front-end, the unit tests under ASan +
# UBSan and the fuzz targets). Safe to run again.
set -euo pipefail
cd "$(dirname "$0")/.."

DEBIAN_PACKAGES=(
  build-essential cmake ninja-build ccache pkg-config git
  libtorch-dev libopenblas0-pthread          # models; OpenBLAS, or BLAS falls back to reference
  nlohmann-json3-dev libcli11-dev libfmt-dev libeigen3-dev
  libcpp-httplib-dev libsqlite3-dev libssl-dev zlib1g-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  chromium                                   # the studio's browser tests (headless)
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

# ccache survives between builds and CI runs on one machine; make hits independent of where the
# checkout lives, and let it cache objects built against CMake's precompiled torch header.
export CCACHE_DIR="${CCACHE_DIR:-$HOME/.cache/ccache}"
export CCACHE_BASEDIR="$PWD" CCACHE_NOHASHDIR=true
export CCACHE_SLOPPINESS="pch_defines,time_macros,include_file_mtime,include_file_ctime"
export CCACHE_MAXSIZE="${CCACHE_MAXSIZE:-10G}"
cmake --preset default
cmake --build --preset default -j "$(nproc)"

# What scripts/test.sh runs besides the default suite: the unit tests under ASan + UBSan
# (build-sanitize/; only that target: the whole tree under ASan is `cmake --build --preset
# sanitize`) and the fuzz targets (build-fuzz/). CHOREO_SETUP_SANITIZERS=0 skips both.
if [[ "${CHOREO_SETUP_SANITIZERS:-1}" != 0 ]]; then
  echo "setup: building the unit tests under ASan + UBSan (build-sanitize/)"
  cmake --preset sanitize
  cmake --build --preset sanitize-unit -j "$(nproc)"
  echo "setup: building the fuzz targets (build-fuzz/)"
  JOBS="$(nproc)" fuzz/build.sh >/dev/null
fi
echo "setup: done. Run ./build/choreo --help, or the tests with ./scripts/test.sh"
