#!/usr/bin/env bash
# graspd's memory under the demo load, the figure the systemd unit's MemoryHigh= and MemoryMax= are sized from:
# the demo's set-up (the simulated subject on two emulator ptys, the move tree built from the bundled sessions,
# the tree loaded and the object set over the socket) with SUBSCRIBERS `graspctl watch` clients for SECONDS, then
# graspd's VmHWM (peak resident set) and VmRSS from /proc. Uses an existing build's binaries.
# Usage: bash scripts/measure_memory.sh BUILD_DIR [SECONDS (default 30)] [SUBSCRIBERS (default 10)]
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
build=${1:?usage: measure_memory.sh BUILD_DIR [SECONDS] [SUBSCRIBERS]}
seconds=${2:-30}
subscribers=${3:-10}
graspctl=$root/$build/tools/graspctl/graspctl
graspd=$root/$build/daemon/graspd
subject=$root/tests/fixtures/subjects/S01.toml
work=$(mktemp -d /tmp/graspd-memory.XXXXXX)
pids=()
cleanup() {
  local rc=$?
  for ((i = ${#pids[@]} - 1; i >= 0; i--)); do kill -TERM "${pids[i]}" 2>/dev/null || true; done
  for pid in "${pids[@]}"; do wait "$pid" 2>/dev/null || true; done
  rm -rf "$work"
  exit "$rc"
}
trap cleanup EXIT
mkdir -p "$work/data"
tar -xzf data/sessions.tar.gz -C "$work/data"
"$graspctl" tree build --tags "$work/data/sessions/tags.jsonl" -o "$work/tree.gmt" >/dev/null
rm -rf "$work/data"
"$graspctl" emulate subject --subject "$subject" --loop >"$work/ptys" 2>"$work/emulator.log" &
pids+=($!)
for _ in $(seq 100); do [ "$(grep -c . "$work/ptys" 2>/dev/null)" -ge 2 ] && break; sleep 0.05; done
glove=$(awk '$1 == "glove" {print $2}' "$work/ptys")
exo=$(awk '$1 == "exo" {print $2}' "$work/ptys")
sock=$work/graspd.sock
cat >"$work/graspd.toml" <<TOML
[listen.unix]
path = "$sock"
group = ""
[listen.tcp]
enabled = false
[files]
subject = "$subject"
clips_dir = "$work/clips"
[[device]]
name = "glove"
kind = "cyberglove"
path = "$glove"
[[device]]
name = "exo"
kind = "gypsy"
path = "$exo"
TOML
"$graspd" --config "$work/graspd.toml" 2>"$work/graspd.log" &
graspd_pid=$!
pids+=($graspd_pid)
for _ in $(seq 100); do [ -S "$sock" ] && break; sleep 0.05; done
"$graspctl" tree load --socket "$sock" "$work/tree.gmt" >/dev/null
"$graspctl" object set --socket "$sock" --name box-60mm --center 0.12,-0.40,1.15 --size 0.06,0.06,0.12 --margin 0.10 >/dev/null
watchers=()
for _ in $(seq "$subscribers"); do
  "$graspctl" watch --socket "$sock" --json --seconds "$seconds" >/dev/null &
  watchers+=($!)
done
for pid in "${watchers[@]}"; do wait "$pid"; done
grep -E '^(VmHWM|VmRSS)' "/proc/$graspd_pid/status" | tr -s ' \t' ' '
echo "measure_memory: $subscribers subscribers for ${seconds}s, the demo's tree: $("$graspctl" tree info "$work/tree.gmt" | grep -m1 '^tags')"
