#!/usr/bin/env bash
# scale_parts.sh — a solve split into parts as a farm runs it, on this machine: the one-process
# solve, then N parts by frames and by chains (each part run alone, one after another, as one node
# would run it), each part's wall time and peak memory, the merge's time, and whether the merged
# file is the one-process file byte for byte. Figures for docs/benchmarks.md.
#   scripts/scale_parts.sh [SCENE] [LINES] [TASKS...]     (default: data/test1_sequence.gltf 10M 4 16)
set -euo pipefail
cd "$(dirname "$0")/.."
scene=${1:-data/test1_sequence.gltf}
lines=${2:-10M}
if [ $# -gt 2 ]; then shift 2; tasks=("$@"); else tasks=(4 16); fi
mflm=build/mflm
export POCL_CACHE_DIR=${POCL_CACHE_DIR:-$PWD/build/pocl-cache}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
most=16
for n in "${tasks[@]}"; do [ "$n" -gt "$most" ] && most=$n; done
opts=(--lines "$lines" --error-batches "$most")   # chains enough for the most tasks by chains

# "wall peak_mb" of one solve, from its closing line
run() {
  local line
  line=$("$mflm" solve "$scene" "${opts[@]}" "$@" 2>&1 | grep '^solved')
  echo "$line" | sed -E 's/.* in ([0-9.]+)s .*peak memory ([0-9.]+) MB.*/\1 \2/'
}

read -r w m < <(run -o "$work/whole.radani")
frames=$("$mflm" stats "$work/whole.radani" --json | python3 -c 'import json,sys; print(len(json.load(sys.stdin)["frames"]))')
# the answer's relative standard error: the median over frame 0's lit patches of each patch's
# stderr over its radiosity (green); it falls as 1 / sqrt(lines)
rse=$("$mflm" stats "$work/whole.radani" --json --patches | python3 -c '
import json, sys
d = json.load(sys.stdin); r = []
for m in d["frames"][0]["meshes"].values():
    for b, e in zip(m["patch_radiosity"], m["patch_stderr"]):
        if b[1] > 0: r.append(e[1] / b[1])
r.sort(); print("%.3g" % (100 * r[len(r) // 2]))')
echo "scene $scene, $lines lines, $most chains, $frames frames; one process: ${w} s, peak ${m} MB;" \
     "median relative standard error of a patch ${rse}%; file $(stat -c %s "$work/whole.radani") bytes"
printf '%-6s %-7s %-26s %-12s %-10s %-8s %s\n' tasks by "wall per task min/med/max" "sum of walls" "peak MB" "merge s" "= one process"
for n in "${tasks[@]}"; do
  for by in frames chains; do
    rm -f "$work"/p_*.radani
    walls=() peak=0
    for k in $(seq 0 $((n - 1))); do
      if [ "$by" = frames ]; then
        a=$(( k * frames / n )); b=$(( (k + 1) * frames / n - 1 ))
        part=(--frames "$a-$b")
      else
        a=$(( k * most / n )); b=$(( (k + 1) * most / n - 1 ))
        part=(--chains "$a-$b")
      fi
      read -r w m < <(run -o "$work/p_$k.radani" "${part[@]}")
      walls+=("$w")
      peak=$(python3 -c "print(max($peak, $m))")
    done
    t0=$(date +%s.%N)
    "$mflm" merge "$work"/p_*.radani -o "$work/merged.radani" 2>/dev/null
    t1=$(date +%s.%N)
    same=no; cmp -s "$work/merged.radani" "$work/whole.radani" && same=yes
    stats=$(printf '%s\n' "${walls[@]}" | sort -g | python3 -c 'import sys; v=[float(x) for x in sys.stdin]; print("%.2f/%.2f/%.2f %.1f" % (v[0], v[len(v)//2], v[-1], sum(v)))')
    printf '%-6s %-7s %-26s %-12s %-10s %-8.2f %s\n' "$n" "$by" "${stats% *}" "${stats#* }" "$peak" "$(python3 -c "print($t1-$t0)")" "$same"
  done
done
