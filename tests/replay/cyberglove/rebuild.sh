#!/usr/bin/env bash
# Regenerates the CyberGlove captures and their expected outputs after a deliberate change, then shows the diff.
# Usage (from the project root): bash tests/replay/cyberglove/rebuild.sh [BUILD_DIR]   (default build)
set -euo pipefail
cd "$(dirname "$0")/../../.."
build=${1:-build}
cmake --build "$build" --target cyberglove_fixture_writer cyberglove_replay_tests graspctl -j2
"$build/tests/replay/cyberglove/cyberglove_fixture_writer" tests/replay/cyberglove
GRASPD_REBUILD_EXPECTED=1 ctest --test-dir "$build" -R cyberglove_replay --output-on-failure
git status --short tests/replay/cyberglove
