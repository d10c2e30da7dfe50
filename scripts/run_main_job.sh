#!/usr/bin/env bash
# The main job of nsr-bullet: installs missing Debian packages, builds (Release) and runs
# `nsr demo`, which drives the Fetch gripper through a fixed path over the table and prints
# the grip point after every env step. Later issues turn this into a short training run that
# also writes a learning-curve plot and a video.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

bash scripts/install_dependencies.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$(nproc)"
./build/experiments/nsr demo
