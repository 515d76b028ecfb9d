#!/usr/bin/env bash
# Every pair of estimators (first shot on/off, multi-path/Jacobi, sphere lines/bundles) on every
# scene of data/ in its three variants (as given, double-sided, double-sided and flipped),
# including what the ctest run leaves out (the 200k-triangle room, the 20k one's two-sided variants,
# the test-2 plane's middle speeds); prints each comparison's worst
# distance in combined standard errors. Needs a built build/.
set -euo pipefail
cd "$(dirname "$0")/.."
export POCL_CACHE_DIR="$PWD/build/pocl-cache"
MFLM_ESTIMATORS_ALL=1 build/tests/scene_tests --gtest_filter='Estimators*:Data/Estimators*'
