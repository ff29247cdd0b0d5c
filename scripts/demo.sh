#!/usr/bin/env bash
# The README's demo: set-up, build, then a CyberGlove emulator on a pty with the real driver reading it in
# `graspctl monitor` (live per-sensor bars, rate and health) for DEMO_SECONDS (default 15), then a clean stop.
# Usage: bash scripts/demo.sh      (as root on a fresh Debian 12)
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cmake -S . -B build/demo -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DGRASPD_TESTS=OFF -DGRASPD_BENCH=OFF >/dev/null
cmake --build build/demo --target graspctl -j "$(nproc)"
graspctl=build/demo/tools/graspctl/graspctl
seconds=${DEMO_SECONDS:-15}

out=$(mktemp)
"$graspctl" emulate cyberglove --pty --sensors 22 --rate 100 >"$out" &
emu=$!
trap 'kill "$emu" 2>/dev/null || true; wait "$emu" 2>/dev/null || true; rm -f "$out"' EXIT
for _ in $(seq 50); do [ -s "$out" ] && break; sleep 0.1; done
port=$(head -n 1 "$out")
[ -n "$port" ] || { echo "demo: the emulator printed no pty path" >&2; exit 1; }
echo "demo: emulated CyberGlove on $port; monitoring for ${seconds}s"
"$graspctl" monitor --device cyberglove --port "$port" --seconds "$seconds"
