#!/usr/bin/env bash
# clang-tidy (Debian's) with .clang-tidy over animkit's sources (src/), using the compile
# commands of build/ (scripts/build.sh makes them). Exit 1 on any finding.
set -euo pipefail
cd "$(dirname "$0")/.."
[ -f build/compile_commands.json ] || { echo "tidy: run scripts/build.sh first (build/compile_commands.json)" >&2; exit 2; }
mapfile -t files < <(git ls-files 'src/*.cpp')
jobs=$(nproc 2>/dev/null || echo 2)
printf '%s\n' "${files[@]}" | xargs -P "$jobs" -n 4 clang-tidy -p build --quiet 2>/dev/null
