#!/usr/bin/env bash
# Runs `mflm study` on every scene in data/ (a short sweep: LINES, 1 and 2 frames together, one
# seed) and prints one summary line per scene; fails if any study fails. After a build:
#   scripts/study_all.sh [LINES]   (default 2e4,5e4; references are converged solves, cached)
set -euo pipefail
cd "$(dirname "$0")/.."
LINES=${1:-2e4,5e4}
export POCL_CACHE_DIR="$PWD/build/pocl-cache"
failed=0
for scene in data/*.gltf data/*.glb; do
  name=$(basename "$scene")
  out="out/study_all/${name%.*}"
  if ./build/mflm study "$scene" -o "$out" --lines "$LINES" --frames-together 1,2 --seeds 1 \
       > "$out.log" 2>&1 || { mkdir -p "$(dirname "$out")"; false; }; then
    echo "$name: $(tail -n 1 "$out.log" | sed 's/; wrote.*//')"
  else
    echo "$name: FAILED (see $out.log)"
    failed=1
  fi
done
exit $failed
