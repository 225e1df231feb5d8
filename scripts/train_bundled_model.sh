#!/usr/bin/env bash
# Rebuilds the bundled model (models/troupe-synth-v2) from scratch on CPU: one hour of
# Troupe-Synth, its cache, the small DBN and the small count-agnostic denoiser, then packs them.
# The committed model was made by exactly these commands (docs/model_card.md has the figures).
# Takes about 1 h on 2 cores; WORK holds the data and runs (about 1 GB).
set -euo pipefail
cd "$(dirname "$0")/.."
WORK=${WORK:-/tmp/troupe-bundle}
MOTION_STEPS=${MOTION_STEPS:-3000}
T=build/troupe
mkdir -p "$WORK"
$T --threads 2 synth --out "$WORK/synth" --sequences 120 --seconds 30 --dancers 2,3,4,5,6 --seed 1
$T --threads 2 data prepare "$WORK/synth" --out "$WORK/cache"
# The two networks train side by side, one thread each.
$T --threads 1 train dbn --data "$WORK/cache" --config small --out "$WORK/dbn" --steps 2000 --batch 32 --input-noise 0.03 \
  --log-every 100 --checkpoint-every 250 &
$T --threads 1 train motion --data "$WORK/cache" --config small --fusion count-agnostic --out "$WORK/motion" \
  --steps "$MOTION_STEPS" --batch 4 --log-every 25 --checkpoint-every 100 --val-every 500 &
wait
$T model pack --dbn "$WORK/dbn/checkpoint.pt" --motion "$WORK/motion/checkpoint.pt" \
  --out models/troupe-synth-v2 --id troupe-synth-v2
