#!/usr/bin/env bash
# Generation benchmark (issue #7): 60 s of music, 5 dancers, the bundled model, on this
# machine's cores; prints report.json's per-stage timings and the end-to-end wall time.
# The Blender exports (.blend, .fbx; written when Blender is installed) are left out: they are
# an export of the finished dance, not its making.
# Override STEPS (DDIM steps per window; default: generate's), OVERLAP (frames), DANCERS, THREADS.
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=${BIN:-build/troupe}
WORK=${WORK:-/tmp/troupe_bench_generate}
DANCERS=${DANCERS:-5}
THREADS=${THREADS:-$(nproc)}
rm -rf "$WORK" && mkdir -p "$WORK"
"$BIN" --quiet synth --out "$WORK/song" --sequences 1 --seconds 60 --dancers 2 --seed 11
song=$(ls "$WORK"/song/musics/*.wav)
start=$(date +%s.%N)
"$BIN" --quiet --threads "$THREADS" generate "$song" --dancers "$DANCERS" --no-blend ${STEPS:+--steps "$STEPS"} ${OVERLAP:+--overlap "$OVERLAP"} --out "$WORK/out" --json \
  > "$WORK/report.json"
end=$(date +%s.%N)
echo "60 s song, $DANCERS dancers, ${STEPS:-default} DDIM steps, ${OVERLAP:-default} overlap, $THREADS threads: $(awk "BEGIN {print $end - $start}") s end to end"
/usr/bin/python3 -c "import json; r = json.load(open('$WORK/report.json')); print('stages (s):', r['timings_s'])"
rm -rf "$WORK"
