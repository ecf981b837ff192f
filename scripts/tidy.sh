#!/usr/bin/env bash
# clang-tidy (Debian's) with .clang-tidy over animkit's sources (src/). Compile commands come
# from build-tidy/, configured (not built) without precompiled headers, whose GCC-made files
# clang cannot read. Exit 1 on any finding.
set -euo pipefail
cd "$(dirname "$0")/.."
if [ ! -f build-tidy/compile_commands.json ]; then
  cmake -S . -B build-tidy -DCMAKE_BUILD_TYPE=Release -DANIMKIT_PCH=OFF -DANIMKIT_BUILD_TESTS=OFF \
    -DANIMKIT_BUILD_BENCH=OFF >/dev/null
fi
mapfile -t files < <(git ls-files 'src/*.cpp')
jobs=$(nproc 2>/dev/null || echo 2)
printf '%s\n' "${files[@]}" |
  xargs -P "$jobs" -n 4 clang-tidy -p build-tidy --quiet --extra-arg=-Wno-unknown-warning-option 2>/dev/null
