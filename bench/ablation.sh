#!/usr/bin/env bash
# The paper's ablation (TCDiff Table 3) on the quality benchmark (docs/quality.md): the full
# denoiser against the same without the Footwork Adaptor, without Fusion Projection, and the
# one-stage (EDGE-style) baseline that denoises the floor path too. Every variant trains with the
# same budget on the bundled model's data (scripts/train_bundled_model.sh builds it), is packed
# with the bundled run's DBN and danced without foot locking (the `dbn-raw` way), so the table
# compares the denoisers alone.
#
# Everything runs at nice 19, and training resumes: run the script again after any stop. Environment: STEPS
# (1000 per variant), BATCH (8), CONFIG (small), BUNDLE (/var/tmp/troupe-bundle-v3: its cache/ and
# dbn/), WORK (/var/tmp/troupe-ablation), VARIANTS (all four), and quality.sh's SONGS (10),
# REFERENCE_SONGS (40), SEED.
set -euo pipefail
cd "$(dirname "$0")/.."
renice -n 19 -p $$ > /dev/null
# Under the kernel's autogroup scheduling, CPU time is shared between sessions before nice is
# looked at: lower this session's group too, or a background run takes a whole core from builds.
if [ -w /proc/self/autogroup ]; then echo 19 > /proc/self/autogroup; fi
T=build/troupe
STEPS=${STEPS:-1000}
BATCH=${BATCH:-8}
CONFIG=${CONFIG:-small}
BUNDLE=${BUNDLE:-/var/tmp/troupe-bundle-v3}
WORK=${WORK:-/var/tmp/troupe-ablation}
VARIANTS=${VARIANTS:-full no-footwork-adaptor no-fusion-projection one-stage}
[ -d "$BUNDLE/cache" ] && [ -f "$BUNDLE/dbn/checkpoint.pt" ] ||
  { echo "$BUNDLE has no cache/ and dbn/: run scripts/train_bundled_model.sh first (or set BUNDLE)" >&2; exit 2; }
mkdir -p "$WORK"

for variant in $VARIANTS; do
  run="$WORK/$variant"
  resume=""
  [ -f "$run/checkpoint.pt" ] && resume=--resume
  "$T" --quiet --threads 1 train motion --data "$BUNDLE/cache" --config "$CONFIG" --fusion count-agnostic \
    --ablation "$variant" --out "$run" --steps "$STEPS" --batch "$BATCH" --checkpoint-every 200 --val-every "$STEPS" \
    $resume
  "$T" --quiet model pack --dbn "$BUNDLE/dbn/checkpoint.pt" --motion "$run/checkpoint.pt" --out "$WORK/models/$variant" \
    --id "ablation-$variant"
done

for variant in $VARIANTS; do
  echo
  echo "##### $variant ($CONFIG, $STEPS steps of batch $BATCH)"
  MODEL="$WORK/models/$variant" WAYS=dbn-raw REAL="" SONGS=${SONGS:-10} REFERENCE_SONGS=${REFERENCE_SONGS:-40} \
    WORK="$WORK/quality-$variant" bash bench/quality.sh
done
