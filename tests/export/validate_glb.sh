#!/usr/bin/env bash
# validate_glb.sh TOOLS_DIR FILE.glb: the Khronos glTF validator (npm gltf-validator, pinned) on a
# GLB. Installs the validator into TOOLS_DIR (the build tree, never the checkout) on first use;
# exits 77 ("skipped") when Node.js is absent or the install cannot reach the npm registry.
set -uo pipefail
tools_dir=$1
file=$2
version=2.0.0-dev.3.10
command -v node >/dev/null && command -v npm >/dev/null || { echo "no Node.js/npm"; exit 77; }
if [ ! -f "$tools_dir/node_modules/gltf-validator/package.json" ]; then
  mkdir -p "$tools_dir"
  npm install --prefix "$tools_dir" --no-audit --no-fund --no-save "gltf-validator@$version" >"$tools_dir/npm.log" 2>&1 ||
    { echo "cannot install gltf-validator (see $tools_dir/npm.log)"; exit 77; }
fi
exec node "$(dirname "$0")/validate_glb.js" "$tools_dir" "$file"
