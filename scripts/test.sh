#!/usr/bin/env bash
# Installs the dependencies, builds, and runs every test with ctest (README's test command):
# first the unit tests built with AddressSanitizer and UBSan (build-asan/), then the whole suite
# of the release build (build/), whose closing line ends the output.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install_deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j2
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS=-O1 \
      -DMFLM_SANITIZE=address,undefined
cmake --build build-asan -j2 --target unit_tests
POCL_CACHE_DIR="$PWD/build-asan/pocl-cache" ctest --test-dir build-asan -L unit --output-on-failure -j2
export POCL_CACHE_DIR="$PWD/build/pocl-cache"
ctest --test-dir build --output-on-failure -j2
