#!/usr/bin/env bash
# Accuracy per line of the two line constructions on every scene in data/: `mflm study` at LINES
# lines, SEEDS seeds, frame 0 alone, once with lines through the sphere and once with parallel
# bundles of the default side (cells about a patch wide); one line per scene with the mean RMS
# error of each (and its standard error over the seeds) and their ratio. After a build:
#   scripts/bundle_accuracy.sh [LINES] [SEEDS] [SCENE...]   (defaults 1e6, 4, every scene of
#   data/; references are cached)
set -euo pipefail
cd "$(dirname "$0")/.."
LINES=${1:-1e6}
SEEDS=${2:-4}
shift $(( $# < 2 ? $# : 2 ))
SCENES=("$@")
if [[ ${#SCENES[@]} -eq 0 ]]; then SCENES=(data/*.gltf data/*.glb); fi
export POCL_CACHE_DIR="$PWD/build/pocl-cache"
mean_se() {  # the mean and its standard error of the rms_error column of a study.csv
  awk -F, 'NR > 1 { x = $14; s += x; q += x * x; n++ }
           END { m = s / n; v = n > 1 ? (q - n * m * m) / (n - 1) : 0; if (v < 0) v = 0;
                 printf "%.4f %.4f", 100 * m, 100 * sqrt(v / n) }' "$1"
}
printf "%-28s %-9s %18s %18s %8s\n" scene bundles "sphere rms %" "bundles rms %" ratio
for scene in "${SCENES[@]}"; do
  name=$(basename "$scene")
  out="out/bundle_accuracy/${name%.*}"
  mkdir -p "$out"
  ./build/mflm study "$scene" -o "$out/sphere" --lines "$LINES" --frames-together 1 \
    --seeds "$SEEDS" --lines-from sphere > "$out/sphere.log" 2>&1 || { echo "$name: FAILED"; continue; }
  ./build/mflm study "$scene" -o "$out/bundles" --lines "$LINES" --frames-together 1 \
    --seeds "$SEEDS" --lines-from bundles > "$out/bundles.log" 2>&1 || { echo "$name: FAILED"; continue; }
  side=$(awk -F, 'NR == 2 { print $NF }' "$out/bundles/study.csv" | sed 's/bundles //')
  read -r ms ss <<< "$(mean_se "$out/sphere/study.csv")"
  read -r mb sb <<< "$(mean_se "$out/bundles/study.csv")"
  ratio=$(awk -v a="$mb" -v b="$ms" 'BEGIN { if (b > 0) printf "%.3f", a / b; else print "-" }')
  printf "%-28s %-9s %10s +- %-5s %10s +- %-5s %8s\n" "$name" "$side" "$ms" "$ss" "$mb" "$sb" "$ratio"
done
