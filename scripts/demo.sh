#!/usr/bin/env bash
# Fresh machine to the main job: installs the packages, builds, and runs `troupe demo` with the
# bundled model: a Troupe-Synth song danced by four dancers with a formation plan, written to
# troupe-demo/ (motion, music, viewer, exports, report; exports/dance.blend opens in Blender).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh troupe  # the program alone; the tests and benchmarks are test.sh's
build/troupe demo --out troupe-demo
