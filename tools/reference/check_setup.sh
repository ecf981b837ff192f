#!/usr/bin/env bash
# Installs the reference tool's npm dependencies (three, gltf-validator, three-vrm's spring-bone
# and node-constraint packages) from the committed
# package-lock.json if node_modules/ is missing. Nothing is downloaded at run time afterwards.
# The BVH reference (bvh_pose.mjs, compare_bvh.mjs) needs only `three` (its BVHLoader).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")"
command -v node >/dev/null || { echo "check_setup.sh: node not found" >&2; exit 1; }
command -v npm >/dev/null || { echo "check_setup.sh: npm not found" >&2; exit 1; }
if [ ! -d node_modules ] || [ ! -f node_modules/three/package.json ] || [ ! -f node_modules/gltf-validator/package.json ] ||
   [ ! -f node_modules/@pixiv/three-vrm-springbone/package.json ] || [ ! -f node_modules/@pixiv/three-vrm-node-constraint/package.json ]; then
  # --include=dev: gltf-validator is a devDependency; install it even if NODE_ENV=production.
  npm ci --no-audit --no-fund --include=dev
fi
