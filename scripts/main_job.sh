#!/usr/bin/env bash
# Installs the dependencies, builds, and runs the main job: the default scene of data/ (the
# Cornell box, a block and the camera moving over 48 frames) solved and rendered to PNG frames.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install_deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j2
export POCL_CACHE_DIR="$PWD/build/pocl-cache"
./build/mflm run -o out/cornell_box
echo "the frames are in out/cornell_box/frame_0000.png ... frame_0047.png"
