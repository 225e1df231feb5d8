#!/usr/bin/env bash
# Data-parallel training on this machine: the gradient all-reduce of a paper-size and of the
# bundled-size denoiser over loopback Gloo (bench_data_parallel), then the bundled recipe's
# training step (small denoiser, count-agnostic, batch 8) in one process with all cores
# against NPROC processes sharing them. Prints ms per step from each run's train_log.jsonl.
# Override CACHE (a prepared dataset cache; default: a small Troupe-Synth one made here),
# STEPS, NPROC, BATCH.
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=${BIN:-build/troupe}
WORK=${WORK:-/tmp/troupe_bench_data_parallel}
STEPS=${STEPS:-20}
NPROC=${NPROC:-2}
BATCH=${BATCH:-8}
rm -rf "$WORK" && mkdir -p "$WORK"
build/bench/bench_data_parallel --preset paper --nproc "$NPROC"
build/bench/bench_data_parallel --preset small --nproc "$NPROC" --repeats 10
if [ -z "${CACHE:-}" ]; then
  "$BIN" --quiet synth --out "$WORK/synth" --sequences 12 --seconds 12 --dancers 2,3,4,5 --seed 3
  "$BIN" --quiet data prepare "$WORK/synth" --out "$WORK/cache"
  CACHE=$WORK/cache
fi
step_ms() {  # mean step_seconds of a run's logged intervals after the first (warm-up)
  /usr/bin/python3 -c "
import json, sys
rows = [json.loads(l) for l in open('$1/train_log.jsonl')]
rows = [r for r in rows if r['split'] == 'train'][1:]
print('%.0f' % (1e3 * sum(r['step_seconds'] for r in rows) / len(rows)))"
}
for n in 1 "$NPROC"; do
  "$BIN" --quiet train motion --data "$CACHE" --config small --fusion count-agnostic --batch "$BATCH" \
    --steps "$STEPS" --log-every 5 --checkpoint-every "$STEPS" --out "$WORK/run$n" --nproc "$n"
  echo "training step, small denoiser, batch $BATCH, $n process(es) on $(nproc) cores: $(step_ms "$WORK/run$n") ms"
done
rm -rf "$WORK"
