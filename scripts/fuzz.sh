#!/usr/bin/env bash
# Fuzzes every parser of untrusted input (fuzz/, docs/fuzzing.md) with libFuzzer under
# AddressSanitizer (leaks included) and UndefinedBehaviorSanitizer:
#   bash scripts/fuzz.sh [SECONDS] [HARNESS...]   SECONDS per harness (default 60), all harnesses
#   bash scripts/fuzz.sh 0                        only replay the saved regression inputs
# Builds into build-fuzz/ (clang, its own folder: build/ is untouched), first replays the saved
# inputs of fuzz/regressions/<harness>/, then fuzzes from a working corpus seeded with our own
# test data. Fails on any crash, leak, sanitizer report, timeout or escaped non-troupe exception;
# the input that did it is left in build-fuzz/findings/<harness>/ (add it to fuzz/regressions/
# once fixed).
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-60}"
shift || true
harnesses=("$@")
[ ${#harnesses[@]} -gt 0 ] || harnesses=(pickle npy npz audio plan motion aioz model_json model_file checkpoint)
shared="${TROUPE_SHARED_DIR:-$(pwd)/../shared}"

export CCACHE_SLOPPINESS="pch_defines,time_macros,include_file_mtime,include_file_ctime"
sanitize="-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer"
cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
  -DCMAKE_CXX_FLAGS="$sanitize -fsanitize=fuzzer-no-link" -DCMAKE_EXE_LINKER_FLAGS="$sanitize" \
  -DTROUPE_BUILD_FUZZ=ON -DTROUPE_BUILD_TESTS=OFF -DTROUPE_BUILD_BENCH=OFF -DTROUPE_ALLOCATOR=glibc >/dev/null
targets=()
for h in "${harnesses[@]}"; do targets+=(--target "fuzz_$h"); done
nice -n 5 cmake --build build-fuzz -j"$(nproc)" "${targets[@]}"

# Seeds: the test data each parser already reads.
seeds() {
  case "$1" in
    pickle) echo tests/data/pickle ;;
    npy) echo tests/data/savgol ;;
    npz) echo tests/data/npz tests/data/smpl ;;
    audio) echo "$shared/audio_golden_librosa092" ;;
    plan) echo examples/plans ;;
    motion) echo tests/data/npz fuzz/regressions/motion ;;
    aioz) echo tests/data/pickle ;;
    model_json) echo fuzz/seeds/model_json ;;
    model_file) echo fuzz/seeds/model_file ;;  # a tiny model's; the bundled denoiser.npz is past -max_len
    checkpoint) echo fuzz/seeds/checkpoint ;;
  esac
}

export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1"
# The suite's leak suppressions: one known leak inside libtorch, none of ours.
export LSAN_OPTIONS="suppressions=$(pwd)/tests/sanitize/lsan.supp:print_suppressions=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
for h in "${harnesses[@]}"; do
  binary="build-fuzz/fuzz/fuzz_$h"
  findings="build-fuzz/findings/$h"
  corpus="build-fuzz/corpus/$h"
  mkdir -p "$findings" "$corpus"
  if compgen -G "fuzz/regressions/$h/*" >/dev/null; then
    echo "== $h: replaying fuzz/regressions/$h"
    "$binary" fuzz/regressions/"$h"/* >"build-fuzz/$h.replay.log" 2>&1 || {
      grep -aE "ERROR|escaped|SUMMARY" "build-fuzz/$h.replay.log" | head -n 5
      echo "fuzz.sh: $h: a saved input of fuzz/regressions/$h fails (log: build-fuzz/$h.replay.log)" >&2
      exit 1
    }
  fi
  [ "$seconds" -gt 0 ] || continue  # libFuzzer reads 0 as "no time limit"
  seed_dirs=()
  for dir in $(seeds "$h"); do [ -d "$dir" ] && seed_dirs+=("$dir"); done
  echo "== $h: fuzzing for ${seconds} s (seeds: ${seed_dirs[*]:-none})"
  # The plan and audio harnesses write one scratch file per process: one job each.
  "$binary" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=1048576 -print_final_stats=1 \
    -artifact_prefix="$findings/" "$corpus" "${seed_dirs[@]}" 2>"build-fuzz/$h.log" || {
    tail -n 40 "build-fuzz/$h.log"
    echo "fuzz.sh: $h found a problem; the input is in $findings/" >&2
    exit 1
  }
  grep -E "stat::number_of_executed_units|stat::peak_rss_mb|cov: " "build-fuzz/$h.log" | tail -n 3
done
echo "fuzz.sh: ${harnesses[*]}: no findings (regressions replayed, ${seconds} s of fuzzing each)"
