#!/usr/bin/env bash
# The test command of the README: set-up, a -Werror build, the whole ctest suite, then a bounded fuzz run.
# Usage: bash scripts/test.sh      (as root on a fresh Debian 12; about 20 minutes on 2 cores, most of it the two
# builds; ctest itself takes about a minute)
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
jobs=$(nproc)
# -O2 with assertions on and no debug info: the build is most of the run on 2 cores.
cmake -S . -B build/test -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O2 \
  -DGRASPD_WERROR=ON -DGRASPD_BENCH=ON
cmake --build build/test -j "$jobs"
bash scripts/fuzz.sh "${GRASPD_FUZZ_SECONDS:-20}"
ctest --test-dir build/test --output-on-failure -j "$jobs" --timeout 300
