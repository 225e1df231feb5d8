#!/usr/bin/env bash
# Checks Troupe on a CUDA GPU, for a machine that has one (CUDA is untested otherwise):
# builds against a CUDA libtorch into build-gpu/, runs the reference-path comparison of the
# whole networks, then a short training of both networks and a generation on --device cuda,
# and a 2-process NCCL training when there are two GPUs.
#
#   TORCH_DIR=/path/to/share/cmake/Torch bash scripts/gpu_check.sh
#
# TORCH_DIR: the CMake folder of a CUDA libtorch, e.g. of a PyTorch 2.x install:
#   python3 -c 'import torch, os; print(os.path.join(torch.utils.cmake_prefix_path, "Torch"))'
# Its C++ ABI must match the Debian libraries Troupe links (PyTorch's pip wheels use the new
# ABI since 2.4; older ones need the cxx11-ABI libtorch zip from pytorch.org).
set -euo pipefail
cd "$(dirname "$0")/.."
: "${TORCH_DIR:?set TORCH_DIR to the share/cmake/Torch folder of a CUDA libtorch}"
WORK=${WORK:-/tmp/troupe_gpu_check}
cmake -S . -B build-gpu -G Ninja -DCMAKE_BUILD_TYPE=Release -DTorch_DIR="$TORCH_DIR" -DTROUPE_BUILD_BENCH=OFF
cmake --build build-gpu -j"$(nproc)" --target troupe troupe_reference_path_tests
T=build-gpu/troupe
"$T" --version
build-gpu/tests/model/ops/troupe_reference_path_tests

rm -rf "$WORK" && mkdir -p "$WORK"
"$T" --quiet synth --out "$WORK/synth" --sequences 6 --dancers 2,3 --seconds 8 --seed 5
"$T" --quiet data prepare "$WORK/synth" --out "$WORK/cache" --window 90 --stride 45
for device in cpu cuda; do
  "$T" --quiet train dbn --data "$WORK/cache" --config tiny --out "$WORK/dbn_$device" --steps 20 --device "$device"
  "$T" --quiet train motion --data "$WORK/cache" --config tiny --fusion count-agnostic --out "$WORK/motion_$device" \
    --steps 20 --batch 4 --device "$device"
done
# The first logged losses on both devices (equal up to the two devices' random streams).
head -n 1 "$WORK"/motion_cpu/train_log.jsonl "$WORK"/motion_cuda/train_log.jsonl
"$T" model pack --dbn "$WORK/dbn_cuda/checkpoint.pt" --motion "$WORK/motion_cuda/checkpoint.pt" --out "$WORK/model" --id gpu-check
song=$(ls "$WORK"/synth/musics/*.wav | head -n 1)
for precision in fp32 bf16; do
  "$T" --quiet generate "$song" --dancers 3 --model "$WORK/model" --device cuda --precision "$precision" --no-blend \
    --out "$WORK/dance_$precision" --json > "$WORK/report_$precision.json"
  echo "generate --device cuda --precision $precision: $(grep -o '"foot_skate_mps": [0-9.e-]*' "$WORK/report_$precision.json")"
done
if [ "$(nvidia-smi -L 2>/dev/null | wc -l)" -ge 2 ]; then
  "$T" --quiet train motion --data "$WORK/cache" --config tiny --fusion count-agnostic --out "$WORK/motion_nccl" \
    --steps 20 --batch 4 --device cuda --nproc 2
  echo "2-process NCCL training: $(tail -n 1 "$WORK/motion_nccl/train_log.jsonl")"
fi
echo "gpu_check: all steps ran"
