#!/usr/bin/env bash
# Builds the bundled model (models/troupe-synth-v3) on CPU: two hours of Troupe-Synth, its cache,
# the small DBN and the small count-agnostic denoiser, then packs them. Every stage resumes:
# run the script again after any stop (a killed process, a reboot, a new session) and it goes on
# from the last checkpoint, so the denoiser's long run can span several sittings. Everything runs
# at the lowest priority (nice 19) so that builds and benchmarks beside it keep the cores.
#
#   bash scripts/train_bundled_model.sh            # train (or go on) to MOTION_STEPS, then pack
#   PACK_ONLY=1 bash scripts/train_bundled_model.sh # pack the newest checkpoints now
#
# WORK holds the data and runs (about 2 GB, outside git). docs/model_card.md has the figures.
set -euo pipefail
cd "$(dirname "$0")/.."
WORK=${WORK:-/var/tmp/troupe-bundle-v3}
MOTION_STEPS=${MOTION_STEPS:-14000}  # the bundled denoiser is this run at step 14,000
DBN_STEPS=${DBN_STEPS:-2000}
MODEL_ID=${MODEL_ID:-troupe-synth-v3}
T=build/troupe
run() { nice -n 19 "$T" --quiet "$@"; }
resume_flag() { [ -f "$1/checkpoint.pt" ] && echo --resume || true; }
mkdir -p "$WORK"
# Under the kernel's autogroup scheduling, CPU time is shared between sessions before nice is
# looked at: lower this session's group too, or a background run takes a whole core from builds.
if [ -w /proc/self/autogroup ]; then echo 19 > /proc/self/autogroup; fi

if [ -z "${PACK_ONLY:-}" ]; then
  [ -d "$WORK/synth" ] || run --threads 2 synth --out "$WORK/synth" --sequences 240 --seconds 30 \
    --dancers 2,3,4,5,6 --seed 1
  [ -d "$WORK/cache" ] || run --threads 2 data prepare "$WORK/synth" --out "$WORK/cache"
  # The two networks train side by side, one thread each.
  pids=()
  run --threads 1 train dbn --data "$WORK/cache" --config small --out "$WORK/dbn" --steps "$DBN_STEPS" --batch 32 \
    --input-noise 0.03 --log-every 100 --checkpoint-every 250 $(resume_flag "$WORK/dbn") &
  pids+=($!)
  run --threads 1 train motion --data "$WORK/cache" --config small --fusion count-agnostic --out "$WORK/motion" \
    --steps "$MOTION_STEPS" --batch 8 --log-every 50 --checkpoint-every 200 --val-every 1000 \
    $(resume_flag "$WORK/motion") &
  pids+=($!)
  for pid in "${pids[@]}"; do wait "$pid"; done
fi
"$T" model pack --dbn "$WORK/dbn/checkpoint.pt" --motion "$WORK/motion/checkpoint.pt" \
  --out "models/$MODEL_ID" --id "$MODEL_ID"
