#!/usr/bin/env bash
# Configures and builds animkit (Release) in build/.
# Usage: scripts/build.sh [--tests] [cmake --build args]
#   --tests  with the tests, benchmarks and the Python module (scripts/test), warnings as errors
#            (ANIMKIT_WERROR);
#            without it only the library and the CLI are configured (scripts/animkit), so
#            GoogleTest and the rest need not be there.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
jobs=$(nproc 2>/dev/null || echo 2)
tests=OFF
if [ "${1:-}" = "--tests" ]; then
  tests=ON
  shift
fi
# (Re)configured when build/ is new or was configured the other way (a build/ made by one
# script serves the other; -Werror differs, so the library is recompiled once on the switch).
if ! grep -q "^ANIMKIT_BUILD_TESTS:BOOL=$tests\$" "$here/build/CMakeCache.txt" 2>/dev/null ||
   ! grep -q "^ANIMKIT_WERROR:BOOL=$tests\$" "$here/build/CMakeCache.txt" 2>/dev/null ||
   ! grep -q "^ANIMKIT_PYTHON:BOOL=$tests\$" "$here/build/CMakeCache.txt" 2>/dev/null; then
  cmake -S "$here" -B "$here/build" -DCMAKE_BUILD_TYPE=Release -DANIMKIT_BUILD_TESTS=$tests -DANIMKIT_BUILD_BENCH=$tests \
    -DANIMKIT_WERROR=$tests -DANIMKIT_PYTHON=$tests >/dev/null
fi
cmake --build "$here/build" -j"$jobs" "$@"
