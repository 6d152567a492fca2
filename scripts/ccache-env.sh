# Sourced by scripts/setup.sh and scripts/test.sh: ccache survives between builds and CI runs on
# one machine; make hits independent of where the checkout lives, and let it cache objects built
# against CMake's precompiled torch header.
export CCACHE_DIR="${CCACHE_DIR:-$HOME/.cache/ccache}"
export CCACHE_BASEDIR="$PWD" CCACHE_NOHASHDIR=true
export CCACHE_SLOPPINESS="pch_defines,time_macros,include_file_mtime,include_file_ctime"
export CCACHE_MAXSIZE="${CCACHE_MAXSIZE:-10G}"
