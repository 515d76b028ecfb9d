#!/usr/bin/env bash
# Installs the dependencies, builds, and solves the default scene of data/ (README's first command).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install_deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j2
mkdir -p out
export POCL_CACHE_DIR="$PWD/build/pocl-cache"
./build/mflm solve data/test1_room.gltf -o out/test1_room.radani --lines 1M
./build/mflm stats out/test1_room.radani --json > out/test1_room.stats.json
echo "wrote out/test1_room.radani and its figures in out/test1_room.stats.json"
