#!/usr/bin/env bash
# Installs every Debian package Troupe needs to build, test and run. Idempotent, non-interactive.
set -euo pipefail

packages=(
  build-essential cmake ninja-build ccache pkg-config
  libtorch-dev libopenblas0-openmp
  libtcmalloc-minimal4
  libcli11-dev libspdlog-dev libfmt-dev nlohmann-json3-dev
  libsndfile1-dev libfftw3-dev
  libzip-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libtinygltf-dev assimp-utils
  libfcl-dev
  python3 python3-numpy python3-scipy
  libpng-dev chromium
  blender
  clang libclang-rt-14-dev  # scripts/fuzz.sh: libFuzzer, ASan and UBSan
  libgloo-dev  # the headers of c10d's Gloo process group (data-parallel training)
)
# The viewer bundles three.js with npm at build time. A Node.js from elsewhere (e.g. NodeSource,
# whose nodejs package carries npm and conflicts with Debian's) is fine.
command -v npm >/dev/null || packages+=(nodejs npm)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ ${#missing[@]} -gt 0 ]; then
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  export DEBIAN_FRONTEND=noninteractive
  $sudo apt-get update -qq
  $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# Debian's reference BLAS is ~40x slower than OpenBLAS; make sure libtorch picks OpenBLAS.
if command -v update-alternatives >/dev/null; then
  for alt in libblas.so.3-x86_64-linux-gnu liblapack.so.3-x86_64-linux-gnu; do
    target=$(update-alternatives --list "$alt" 2>/dev/null | grep openblas-openmp | head -n1 || true)
    [ -z "$target" ] || ${sudo:-} update-alternatives --set "$alt" "$target" >/dev/null
  done
fi
