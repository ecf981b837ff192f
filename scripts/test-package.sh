#!/usr/bin/env bash
# The package as another project sees it (scripts/test runs this after the Release tests):
#  1. build/ installed into a temporary prefix; tests/consumer built against it with
#     find_package(animkit) and run on ../shared/data (glTF, sampling, skinning, IK, a render,
#     a mocap solve);
#  2. animkit configured with render and mocap off and Ceres hidden (CMAKE_DISABLE_FIND_PACKAGE),
#     built, installed, checked to mention neither Ceres nor OSMesa, and the core consumer built
#     against it with CMake and again with pkg-config alone.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
jobs=$(nproc 2>/dev/null || echo 2)
data=$(cd "$here/../shared/data" && pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

echo "-- full package"
cmake --install "$here/build" --prefix "$tmp/full" >/dev/null
cmake -S "$here/tests/consumer" -B "$tmp/consumer-full" -DCMAKE_PREFIX_PATH="$tmp/full" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$tmp/consumer-full" -j"$jobs" >/dev/null
"$tmp/consumer-full/consumer" "$data" "$tmp"
version=$("$tmp/full/bin/animkit" --version)
pc_version=$(PKG_CONFIG_PATH="$tmp/full/lib/pkgconfig" pkg-config --modversion animkit)
[ "$version" = "animkit $pc_version" ] || { echo "animkit --version ($version) is not the package's ($pc_version)" >&2; exit 1; }

if grep -q "^ANIMKIT_PYTHON:BOOL=ON" "$here/build/CMakeCache.txt"; then
  echo "-- the Python package, installed beside the library (imported and run from the prefix alone)"
  pydir=$(sed -n 's/^ANIMKIT_PYTHON_INSTALL_DIR:STRING=//p' "$here/build/CMakeCache.txt")
  (cd "$tmp" && PYTHONPATH="$tmp/full/$pydir" ANIMKIT_CLI= /usr/bin/python3 - "$tmp/full" "$data" <<'PY'
import os, sys
import animkit
from animkit._cli import cli_path
prefix, data = sys.argv[1], sys.argv[2]
assert animkit.__file__.startswith(prefix), animkit.__file__
assert os.path.samefile(cli_path(), os.path.join(prefix, "bin", "animkit")), cli_path()
scene = animkit.load(os.path.join(data, "gltf", "CesiumMan.glb"))
assert scene.sample(0, [0.0, 0.5]).shape == (2, 22, 4, 4)
PY
  )
  # The installed CLI's batch verb finds the installed package: one BVH converted on one worker.
  mkdir -p "$tmp/batch-in"
  cp "$data/bvh/cmu/01_01.bvh" "$tmp/batch-in/take.bvh"
  (cd "$tmp" && env -u PYTHONPATH "$tmp/full/bin/animkit" batch convert --inputs "$tmp/batch-in/*.bvh" --to glb \
    --out "$tmp/batch-out" --workers 1 >/dev/null)
  cmp "$tmp/batch-out/take.glb" <("$tmp/full/bin/animkit" convert "$tmp/batch-in/take.bvh" "$tmp/one.glb" >/dev/null &&
    cat "$tmp/one.glb")
fi

echo "-- core-only package (no render, no mocap, Ceres hidden)"
if ! grep -q "^ANIMKIT_WITH_MOCAP:BOOL=OFF" "$here/build-core/CMakeCache.txt" 2>/dev/null; then
  cmake -S "$here" -B "$here/build-core" -DCMAKE_BUILD_TYPE=Release -DANIMKIT_WITH_RENDER=OFF -DANIMKIT_WITH_MOCAP=OFF \
    -DCMAKE_DISABLE_FIND_PACKAGE_Ceres=ON --no-warn-unused-cli >/dev/null
fi
cmake --build "$here/build-core" -j"$jobs"
cmake --install "$here/build-core" --prefix "$tmp/core" >/dev/null
if grep -rqiE "ceres|osmesa" "$tmp/core/include" "$tmp/core/lib/cmake" "$tmp/core/lib/pkgconfig"; then
  echo "the core-only package mentions Ceres or OSMesa:" >&2
  grep -rliE "ceres|osmesa" "$tmp/core/include" "$tmp/core/lib/cmake" "$tmp/core/lib/pkgconfig" >&2
  exit 1
fi
[ ! -e "$tmp/core/include/animkit/mocap" ] && [ ! -e "$tmp/core/include/animkit/render" ]
cmake -S "$here/tests/consumer" -B "$tmp/consumer-core" -DCMAKE_PREFIX_PATH="$tmp/core" -DCONSUMER_CORE_ONLY=ON \
  -DCMAKE_DISABLE_FIND_PACKAGE_Ceres=ON -DCMAKE_BUILD_TYPE=Release --no-warn-unused-cli >/dev/null
cmake --build "$tmp/consumer-core" -j"$jobs" >/dev/null
"$tmp/consumer-core/consumer" "$data" "$tmp"
# pkg-config alone (no CMake): the same program compiles and links from animkit.pc.
# shellcheck disable=SC2046
c++ -std=c++20 -O1 "$here/tests/consumer/main.cpp" -o "$tmp/consumer-pc" \
  $(PKG_CONFIG_PATH="$tmp/core/lib/pkgconfig" pkg-config --cflags --libs animkit)
"$tmp/consumer-pc" "$data" "$tmp"
echo "-- package: OK"
