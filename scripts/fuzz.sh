#!/usr/bin/env bash
# Builds the libFuzzer targets with clang-14 (ASan + UBSan) and runs each for a bounded time on its seed corpus.
# Usage: bash scripts/fuzz.sh [SECONDS_PER_TARGET]    Fails on any crash or sanitizer report.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
shopt -s nullglob
cmake -S . -B build/fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g" \
  -DCMAKE_CXX_COMPILER=clang++-14 \
  -DCMAKE_C_COMPILER=clang-14 -DGRASPD_FUZZ=ON -DGRASPD_TESTS=OFF -DGRASPD_BENCH=OFF >/dev/null
cmake --build build/fuzz --target fuzz_targets -j "$(nproc)"
# The targets run $(nproc) at a time, each single-threaded; each one's last lines are printed when it ends.
jobs=$(nproc)
found=0
failed=0
pids=()
names=()
finish_batch() {
  local i
  for i in "${!pids[@]}"; do
    if wait "${pids[i]}"; then
      echo "fuzz: ${names[i]} done:"
      tail -n 4 "$logs/${names[i]}.log"
    else
      echo "fuzz: ${names[i]} FAILED; its log:" >&2
      tail -n 60 "$logs/${names[i]}.log" >&2
      failed=$((failed + 1))
    fi
  done
  pids=()
  names=()
}
logs=$(mktemp -d)
trap 'rm -rf "$logs"' EXIT
for corpus in tests/fuzz/*/corpus; do
  name=$(basename "$(dirname "$corpus")")
  bin=$(find build/fuzz/tests/fuzz -type f -name "fuzz_${name}" -perm -u+x | head -n 1)
  [ -n "$bin" ] || { echo "fuzz: no binary for $name" >&2; exit 1; }
  found=$((found + 1))
  echo "fuzz: $name for ${seconds}s"
  (
    work=$(mktemp -d)
    trap 'rm -rf "$work"' EXIT
    cp -r "$corpus"/. "$work"/
    "$bin" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 "$work"
  ) >"$logs/$name.log" 2>&1 &
  pids+=($!)
  names+=("$name")
  [ "${#pids[@]}" -lt "$jobs" ] || finish_batch
done
finish_batch
[ "$failed" = 0 ] || { echo "fuzz: $failed of $found targets failed" >&2; exit 1; }
echo "fuzz: $found targets ran without a crash"
