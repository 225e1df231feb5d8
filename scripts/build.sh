#!/usr/bin/env bash
# Configures and builds Troupe into build/ (Release, Ninja, ccache when present).
#   bash scripts/build.sh            everything: the program, every test and benchmark
#   bash scripts/build.sh TARGET...  only those targets and what they need (demo.sh: troupe)
set -euo pipefail
cd "$(dirname "$0")/.."
# Let ccache reuse objects compiled against the precompiled torch header.
export CCACHE_SLOPPINESS="pch_defines,time_macros,include_file_mtime,include_file_ctime"
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release
targets=()
for target in "$@"; do targets+=(--target "$target"); done
cmake --build build -j"$(nproc)" "${targets[@]}"
