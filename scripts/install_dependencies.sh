#!/usr/bin/env bash
# Installs the Debian 12 packages nsr-bullet needs to build and test, and only those that are
# missing (apt-get update runs only when something is). Runs as root, or through sudo.
# `NSR_WITH_RENDER=OFF bash scripts/install_dependencies.sh` leaves out the packages of the
# rendering (OSMesa, FFmpeg, libpng), for a build configured with -DNSR_WITH_RENDER=OFF.
set -euo pipefail

# ---------------------------------------------------------------------------------------------
# The packages
# ---------------------------------------------------------------------------------------------
packages=(
  build-essential   # C++20 compiler and make
  cmake
  pkg-config
  git
  libbullet-dev     # Bullet physics (the double-precision bullet-float64 libraries)
  libeigen3-dev
  liburdfdom-dev    # URDF parsing
  libtinyxml-dev    # the XML parser under urdfdom (error positions)
  libassimp-dev     # mesh loading
  libccd-dev        # MPR convex collision, as MuJoCo collides the Slide puck (sim/mujoco_convex_collision)
  libyaml-cpp-dev
  clang-format      # the format check of the C++ (scripts/check_format.sh)
  libcli11-dev      # the nsr command line
  libgtest-dev
  libgmock-dev
  libbenchmark-dev
  libopenmpi-dev    # MPI for runs over several processes (rl/mpi_reducer; optional to build)
  openmpi-bin       # mpirun, for those runs and the MPI equivalence test
  python3
  python3-matplotlib  # nsr plot's figures (experiments/plot.py)
  python3-dev         # the nsr_bullet Python package's extension (python/)
  python3-numpy       # its arrays
  python3-pybind11    # its C++ bindings
  python3-pytest      # its tests (tests/python)
)
# The rendering (render/, CMake option NSR_WITH_RENDER, ON by default).
render_packages=(
  libosmesa6-dev    # off-screen OpenGL on the CPU (render/)
  libpng-dev        # PNG output (render/)
  libavcodec-dev    # H.264 encoding and decoding of episode videos (render/video_encoder)
  libavformat-dev   # MP4 muxing and demuxing (render/video_encoder)
  libswscale-dev    # RGB24 to YUV420P conversion (render/video_encoder)
  libavutil-dev     # FFmpeg's utilities (render/video_encoder)
)
case "${NSR_WITH_RENDER:-ON}" in
  OFF|off|0|NO|no|FALSE|false) echo "install_dependencies: NSR_WITH_RENDER=OFF: not the rendering's packages" ;;
  *) packages+=("${render_packages[@]}") ;;
esac

# ---------------------------------------------------------------------------------------------
# What is missing
# ---------------------------------------------------------------------------------------------
missing=()
for package in "${packages[@]}"; do
  status="$(dpkg-query -W -f='${Status}' "${package}" 2>/dev/null || true)"
  if [[ "${status}" != "install ok installed" ]]; then
    missing+=("${package}")
  fi
done

if [[ ${#missing[@]} -eq 0 ]]; then
  echo "install_dependencies: all ${#packages[@]} packages are installed, nothing to do"
  exit 0
fi

# ---------------------------------------------------------------------------------------------
# Install
# ---------------------------------------------------------------------------------------------
echo "install_dependencies: missing: ${missing[*]}"
if [[ "$(id -u)" -eq 0 ]]; then
  as_root=()
elif command -v sudo >/dev/null 2>&1; then
  as_root=(sudo)
else
  echo "install_dependencies: error: not root and sudo is not available; install as root:" >&2
  echo "  apt-get update && apt-get install -y ${missing[*]}" >&2
  exit 1
fi

"${as_root[@]}" env DEBIAN_FRONTEND=noninteractive apt-get update
"${as_root[@]}" env DEBIAN_FRONTEND=noninteractive \
  apt-get install -y --no-install-recommends "${missing[@]}"
echo "install_dependencies: installed: ${missing[*]}"
