#!/usr/bin/env bash
# Installs every Debian 12 package SkinLaser Console needs to build, test and run.
# Idempotent: packages already present are skipped; nothing is downloaded outside apt.
set -euo pipefail

BUILD_PKGS=(
  build-essential cmake ninja-build pkg-config git
  libeigen3-dev        # linear algebra, poses
  libnanoflann-dev     # k-d tree for nearest-neighbour queries (header-only)
  libpcl-dev           # k-d trees, filters, features, registration (only VTK-free modules are linked)
  libopencv-dev        # image I/O, image processing
  libassimp-dev        # mesh import (glTF/GLB, OBJ, PLY)
  libegl-dev libgl-dev libgl1-mesa-dri libegl-mesa0   # EGL + OpenGL (Mesa llvmpipe for headless)
  libimgui-dev         # Dear ImGui with GLFW + OpenGL3 backends
  libglfw3-dev         # desktop window
  libx11-dev libxi-dev # XInput 2.2 raw touch events for the two-finger gestures (GLFW has no touch input)
  fonts-dejavu-core    # the console's UI font (DejaVu Sans)
  libdlib-dev libdlib-data   # HOG face detector + 68-point shape predictor model
  libcli11-dev         # command line
  libtomlplusplus-dev  # cell configuration (TOML)
  nlohmann-json3-dev   # plan.json, scan.json, recordings
  libexpected-dev      # tl::expected for parsers and pipeline results
  liblzf-dev           # PCD binary_compressed
  libopenni2-dev       # OpenNI2 RGB-D camera backend (Orbbec Astra with Orbbec's driver, docs/cameras.md)
  libgtest-dev libgmock-dev libbenchmark-dev   # tests and benchmarks
  python3-skimage      # public-domain portrait (astronaut.png) for the built-in head's texture
  clang-format
)
RUNTIME_TEST_PKGS=(
  xvfb xdotool imagemagick   # GUI test under a virtual display
)
BENCH_PKGS=(
  python3-open3d   # the peer of the registration and frame-rate benchmarks (Open3D 0.16, /usr/bin/python3)
)

want=("${BUILD_PKGS[@]}" "${RUNTIME_TEST_PKGS[@]}" "${BENCH_PKGS[@]}")
missing=()
for p in "${want[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#want[@]} packages present"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
echo "install-deps: installing ${#missing[@]} packages: ${missing[*]}"
$SUDO apt-get update -q
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
