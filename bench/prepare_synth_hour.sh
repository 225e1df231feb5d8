#!/usr/bin/env bash
# Data benchmark (issue #4): write one hour of Troupe-Synth (120 sequences x 30 s, 2-5 dancers)
# and prepare it as training would (edge35 features, L 120, stride 15), reporting wall time,
# peak memory and sizes of each stage (/usr/bin/time: Debian package `time`). Override with
# SEQUENCES, SECONDS_EACH, THREADS, WORK.
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=${BIN:-build/troupe}
WORK=${WORK:-/tmp/troupe_bench_synth_hour}
SEQUENCES=${SEQUENCES:-120}
SECONDS_EACH=${SECONDS_EACH:-30}
THREADS=${THREADS:-$(nproc)}
rm -rf "$WORK" && mkdir -p "$WORK"
echo "Troupe-Synth: $SEQUENCES x $SECONDS_EACH s, $THREADS threads, $(nproc) cores"
/usr/bin/time -f "synth:   %e s wall, %U s user, %M KB peak RSS" \
  "$BIN" --quiet --threads "$THREADS" synth --out "$WORK/data" --sequences "$SEQUENCES" --seconds "$SECONDS_EACH" --seed 1
/usr/bin/time -f "prepare: %e s wall, %U s user, %M KB peak RSS" \
  "$BIN" --quiet --threads "$THREADS" data prepare "$WORK/data" --out "$WORK/cache"
/usr/bin/time -f "prepare again (up to date): %e s wall" \
  "$BIN" --quiet --threads "$THREADS" data prepare "$WORK/data" --out "$WORK/cache"
echo "dataset: $(du -sh "$WORK/data" | cut -f1), cache: $(du -sh "$WORK/cache" | cut -f1)"
du -b "$WORK"/cache/*.f32 | awk '{printf "  %s %.1f MB\n", $2, $1 / 1e6}'
rm -rf "$WORK"
