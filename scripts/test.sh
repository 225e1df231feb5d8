#!/usr/bin/env bash
# Fresh machine to green tests: installs the packages, builds, runs the whole suite.
#   bash scripts/test.sh              Release build in build/, every test; with CI set (as .ci/run
#                                     runs it) also scripts/fuzz.sh: every saved fuzzer finding
#                                     replayed, each parser fuzzed for TROUPE_CI_FUZZ_SECONDS (10)
#   bash scripts/test.sh --sanitize   the same suite built with AddressSanitizer (leaks included)
#                                     and UndefinedBehaviorSanitizer in build-sanitize/
#                                     (docs/reliability.md)
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
if [ "${1:-}" != "--sanitize" ]; then
  bash scripts/build.sh
  (cd build && ctest --output-on-failure -j"$(nproc)")
  [ -z "${CI:-}" ] || bash scripts/fuzz.sh "${TROUPE_CI_FUZZ_SECONDS:-10}"
  exit 0
fi

export CCACHE_SLOPPINESS="pch_defines,time_macros,include_file_mtime,include_file_ctime"
sanitize="-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer"
# ASan brings its own malloc, so the suite links glibc's (not tcmalloc); RelWithDebInfo keeps
# the optimizer on (the suite would be far too slow at -O0) and gives reports line numbers.
cmake -S . -B build-sanitize -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DTROUPE_ALLOCATOR=glibc \
  -DCMAKE_CXX_FLAGS="$sanitize" -DCMAKE_EXE_LINKER_FLAGS="$sanitize" -DTROUPE_BUILD_BENCH=OFF
cmake --build build-sanitize -j"$(nproc)"
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:suppressions=$(pwd)/tests/sanitize/asan.supp"
export LSAN_OPTIONS="suppressions=$(pwd)/tests/sanitize/lsan.supp"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
cd build-sanitize
ctest --output-on-failure -j"$(nproc)"
