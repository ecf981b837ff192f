#!/usr/bin/env bash
# Configures and builds animkit (Release) in build/. Usage: scripts/build.sh [cmake --build args]
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
jobs=$(nproc 2>/dev/null || echo 2)
if [ ! -f "$here/build/CMakeCache.txt" ]; then
  cmake -S "$here" -B "$here/build" -DCMAKE_BUILD_TYPE=Release >/dev/null
fi
cmake --build "$here/build" -j"$jobs" "$@"
