#!/usr/bin/env bash
# Regenerates the Gypsy replay captures and their expected outputs. Usage: bash tests/replay/gypsy/rebuild.sh BUILD_DIR
set -euo pipefail
cd "$(dirname "$0")/../../.."
build=${1:?usage: rebuild.sh BUILD_DIR}
cmake --build "$build" --target gypsy_fixture_writer gypsy_replay_tests -j2
"$build"/tests/replay/gypsy/gypsy_fixture_writer tests/replay/gypsy/cases
GRASPD_REBUILD_EXPECTED=1 "$build"/tests/replay/gypsy/gypsy_replay_tests
"$build"/tests/replay/gypsy/gypsy_replay_tests
