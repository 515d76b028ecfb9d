#!/usr/bin/env bash
# Runs the measurements behind docs/results.md: the paper's Tables 1, 3 and 4 on our scenes of the
# same make-up (data/test1_room.gltf, data/test2_plane_*.gltf, data/test3_cubes_*.gltf).
#   scripts/paper_tables.sh [LINES] [REPEATS]     (defaults 200k and 1; after a build)
# REPEATS: each Table 2-4 row's solves that many times, multi-frame and independent alternating,
# best of each (bench_multiframe --repeats; the machines are noisy).
set -euo pipefail
cd "$(dirname "$0")/.."
LINES=${1:-200k}
REPEATS=${2:-1}
export POCL_CACHE_DIR="$PWD/build/pocl-cache"
echo "== Table 1: time per frame against frames solved together (test 1)"
./build/mflm study data/test1_room.gltf -o out/table1 --lines "$LINES" \
  --frames-together 1,2,4,8,16,32,60,120
# frames_together, time_per_frame_s, rms_error
cut -d, -f4,7,14 out/table1/study.csv
echo "== Table 2: a 180-frame sequence in six groups of 30 frames (test 1 sequence)"
for g in 0 30 60 90 120 150; do
  ./build/tests/bench_multiframe data/test1_sequence.gltf --lines "$LINES" --first "$g" --frames 30 --repeats "$REPEATS"
done
echo "== Table 3: motion path length (test 2, 120 frames)"
for r in 0.3 0.2 0.08 0.03; do
  ./build/tests/bench_multiframe "data/test2_plane_$r.gltf" --lines "$LINES" --frames 120 --repeats "$REPEATS"
done
echo "== Table 4: several simultaneous motions (test 3, 60 frames)"
for n in 1 3 5 8 10; do
  ./build/tests/bench_multiframe "data/test3_cubes_$n.gltf" --lines "$LINES" --frames 60 --repeats "$REPEATS"
done
