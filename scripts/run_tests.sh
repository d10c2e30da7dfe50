#!/usr/bin/env bash
# The whole test suite of nsr-bullet: installs missing Debian packages, builds (Release) and
# runs every registered test with ctest. Exits with ctest's exit code.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

bash scripts/install_dependencies.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$(nproc)"
status=0
ctest --test-dir build --output-on-failure -j"$(nproc)" || status=$?
exit "${status}"
