#!/usr/bin/env bash
# Installs the Debian packages animkit needs, only those missing; with --with-test-tools also
# those of the tests and benchmarks and the npm tools the tests use (the independent glTF
# reference and the Khronos validator). Safe to run repeatedly.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)

# What building and running animkit needs (scripts/animkit installs only these)...
packages=(
  cmake g++ make            # build
  libeigen3-dev             # linear algebra, quaternions
  libtinygltf-dev libstb-dev nlohmann-json3-dev  # glTF container + JSON
  libcli11-dev              # command line
  libceres-dev              # sparse nonlinear least squares (marker calibration)
  libosmesa6-dev            # headless OpenGL (Mesa OSMesa) for animkit render
  ffmpeg                    # GIF/MP4 output of animkit render and demo
  fonts-dejavu-core         # captions and labels in pictures (DejaVu Sans through stb_truetype)
)
# ...and what the tests and benchmarks add (scripts/test: --with-test-tools).
test_packages=(
  libgtest-dev libbenchmark-dev  # tests, benchmarks
  liborocos-kdl-dev         # Orocos KDL: the peer in the IK benchmark (bench/ik_vs_kdl)
  clang libclang-rt-14-dev  # libFuzzer + sanitizers for the ASan stage
  python3                   # the hostile-input suite (standard library only)
  pkgconf                   # the pkg-config consumer (scripts/test-package.sh)
  python3-dev pybind11-dev python3-pybind11 python3-numpy  # the Python module (ANIMKIT_PYTHON)
  python3-pytest python3-distributed python3-tqdm          # its tests and the Dask batch runner
  blender                   # an independent importer: BVH → glTF shows as an armature with a skinned mesh
)
with_tests=0
[ "${1:-}" = "--with-test-tools" ] && with_tests=1
((with_tests)) && packages+=("${test_packages[@]}")
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
# Node.js and npm (test-only: the three.js reference poser and the Khronos gltf-validator) are
# wanted as commands: a machine may have them from another packaging (e.g. a nodejs package that
# bundles npm and conflicts with Debian's npm), so ask for Debian's only when a command is absent.
if ((with_tests)); then
  command -v node >/dev/null 2>&1 || missing+=(nodejs)
  command -v npm >/dev/null 2>&1 || missing+=(npm)
fi
if ((${#missing[@]})); then
  echo "animkit: installing Debian packages: ${missing[*]}" >&2
  sudo_cmd=()
  [ "$(id -u)" = 0 ] || sudo_cmd=(sudo)
  "${sudo_cmd[@]}" apt-get update -q
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

if ((with_tests)); then
  bash "$here/tools/reference/check_setup.sh"
fi
