#!/usr/bin/env bash
# Builds the libFuzzer harnesses with clang (AddressSanitizer + UBSan) and runs each for
# SECONDS (default 600). New inputs that add coverage are merged into the kept corpus in
# tests/fuzz/corpus/<target>/; a crash leaves its input in tests/fuzz/crashes/ and fails the run.
#   bash scripts/fuzz.sh [SECONDS] [scene|radani ...]
set -euo pipefail
cd "$(dirname "$0")/.."
SECONDS_EACH="${1:-600}"
shift || true
TARGETS=("$@")
[[ ${#TARGETS[@]} -gt 0 ]] || TARGETS=(scene radani)
command -v clang++ >/dev/null || { echo "fuzz.sh: clang++ is needed (apt-get install clang)" >&2; exit 2; }
cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
      -DMFLM_FUZZ=ON -DMFLM_SANITIZE=address,undefined -DMFLM_TESTS=OFF >/dev/null
cmake --build build-fuzz -j2 --target "${TARGETS[@]/#/fuzz_}"
mkdir -p tests/fuzz/crashes
status=0
for t in "${TARGETS[@]}"; do
  work="build-fuzz/corpus/$t"
  mkdir -p "$work"
  echo "fuzz.sh: $t for ${SECONDS_EACH}s"
  # -rss_limit_mb and -timeout turn blow-ups and hangs into findings too
  if ! ASAN_OPTIONS=detect_leaks=1:allocator_may_return_null=1 \
       "build-fuzz/tests/fuzz/fuzz_$t" "$work" "tests/fuzz/corpus/$t" \
       -max_total_time="$SECONDS_EACH" -max_len=65536 -timeout=20 -rss_limit_mb=4096 \
       -print_final_stats=1 -artifact_prefix="tests/fuzz/crashes/$t-" 2>"build-fuzz/$t.log"; then
    echo "fuzz.sh: $t found a crash; see build-fuzz/$t.log and tests/fuzz/crashes/" >&2
    tail -40 "build-fuzz/$t.log" >&2
    status=1
  fi
  grep -E "stat::number_of_executed_units|stat::peak_rss_mb" "build-fuzz/$t.log" || true
  # keep only inputs that add coverage
  "build-fuzz/tests/fuzz/fuzz_$t" -merge=1 "tests/fuzz/corpus/$t" "$work" \
      >/dev/null 2>"build-fuzz/$t.merge.log" || true
  echo "fuzz.sh: tests/fuzz/corpus/$t holds $(ls "tests/fuzz/corpus/$t" | wc -l) inputs"
done
exit $status
