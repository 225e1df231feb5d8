#!/usr/bin/env bash
# Fresh machine to the main job: installs the packages, builds, and runs Troupe on its bundled
# defaults.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh
build/troupe model info --config paper --dancers 5
build/troupe skeleton
