#!/usr/bin/env bash
# Runs the measurements behind docs/results.md: the paper's Tables 1-4 on our scenes of the same
# make-up (data/test1_room.gltf, test1_sequence.gltf, test2_plane_*.gltf, test3_cubes_*.gltf).
#   scripts/paper_tables.sh [LINES] [REPEATS] [REPEATS_34]   (defaults 200k, 1, 1; after a build)
# REPEATS: Table 1 runs that many seeds and takes each row's best time; each Table 2 row solves
# that many times, multi-frame and independent alternating, best of each (bench_multiframe
# --repeats); REPEATS_34 does the same for Tables 3 and 4 (their 120- and 60-frame independent
# baselines take minutes a row). The machines are noisy.
set -euo pipefail
cd "$(dirname "$0")/.."
LINES=${1:-200k}
REPEATS=${2:-1}
REPEATS_34=${3:-1}
export POCL_CACHE_DIR="$PWD/build/pocl-cache"
echo "== Table 1: time per frame against frames solved together (test 1)"
./build/mflm study data/test1_room.gltf -o out/table1 --lines "$LINES" \
  --frames-together 1,2,4,8,16,32,60,120 --seeds "$REPEATS"
# frames_together, time_per_frame_s (the best of the seeds), rms_error (their mean), speed-up
awk -F, 'NR > 1 { k = $4; if (!(k in t) || $7 < t[k]) t[k] = $7; e[k] += $14; n[k]++ }
         END { for (k in t) printf "%d,%.6f,%.6f,%.2f\n", k, t[k], e[k] / n[k], t[1] / t[k] }' \
  out/table1/study.csv | sort -t, -k1n
echo "== Table 2: a 180-frame sequence in six groups of 30 frames (test 1 sequence)"
for g in 0 30 60 90 120 150; do
  ./build/tests/bench_multiframe data/test1_sequence.gltf --lines "$LINES" --first "$g" --frames 30 --repeats "$REPEATS"
done
echo "== Table 3: motion path length (test 2, 120 frames)"
for r in 0.3 0.2 0.08 0.03; do
  ./build/tests/bench_multiframe "data/test2_plane_$r.gltf" --lines "$LINES" --frames 120 --repeats "$REPEATS_34"
done
echo "== Table 4: several simultaneous motions (test 3, 60 frames)"
for n in 1 3 5 8 10; do
  ./build/tests/bench_multiframe "data/test3_cubes_$n.gltf" --lines "$LINES" --frames 60 --repeats "$REPEATS_34"
done
