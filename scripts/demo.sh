#!/usr/bin/env bash
# The README's demo: set-up, build, then graspd on emulated devices driven by the simulated subject (a CyberGlove
# and a Gypsy exoskeleton on ptys), with a move tree built from the bundled sessions (data/sessions.tar.gz, unpacked
# once into the build directory; `graspctl tree build` over their clips, so the tree serves the blend method), the
# tree loaded and the object
# set over graspd's socket, and live predictions in `graspctl watch` for DEMO_SECONDS (default 20); then everything
# stops cleanly.
# Usage: bash scripts/demo.sh      (as root on a fresh Debian 12; DEMO_BUILD_DIR overrides build/demo)
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
bash scripts/setup.sh
build=${DEMO_BUILD_DIR:-build/demo}
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DGRASPD_TESTS=OFF -DGRASPD_BENCH=OFF >/dev/null
cmake --build "$build" --target graspctl graspd -j "${DEMO_JOBS:-2}"
graspctl=$root/$build/tools/graspctl/graspctl
graspd=$root/$build/daemon/graspd
seconds=${DEMO_SECONDS:-20}
subject=$root/tests/fixtures/subjects/S01.toml

work=$(mktemp -d /tmp/graspd-demo.XXXXXX)
pids=()
cleanup() {
  local rc=$?
  for ((i = ${#pids[@]} - 1; i >= 0; i--)); do kill -TERM "${pids[i]}" 2>/dev/null || true; done
  for pid in "${pids[@]}"; do wait "$pid" 2>/dev/null || true; done
  rm -rf "$work"
  exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

# The bundled sessions (data/README.md), unpacked into the build directory when the archive changed.
archive=$root/data/sessions.tar.gz
data=$root/$build/data
sum=$(sha256sum "$archive" | cut -d' ' -f1)
if [ "$(cat "$data/.unpacked" 2>/dev/null)" != "$sum" ]; then
  echo "demo: unpacking the bundled sessions ($archive)"
  rm -rf "$data" && mkdir -p "$data"
  tar -xzf "$archive" -C "$data"
  echo "$sum" >"$data/.unpacked"
fi
echo "demo: building a move tree from the bundled sessions ($(ls -d "$data"/sessions/*/ | wc -l) subjects)"
"$graspctl" tree build "$data/sessions" -o "$work/tree.gmt" >/dev/null

"$graspctl" emulate subject --subject "$subject" --loop >"$work/ptys" 2>"$work/emulator.log" &
pids+=($!)
for _ in $(seq 100); do [ "$(grep -c . "$work/ptys" 2>/dev/null)" -ge 2 ] && break; sleep 0.05; done
glove=$(awk '$1 == "glove" {print $2}' "$work/ptys")
exo=$(awk '$1 == "exo" {print $2}' "$work/ptys")
[ -n "$glove" ] && [ -n "$exo" ] || { echo "demo: the emulator printed no pty paths" >&2; cat "$work/emulator.log" >&2; exit 1; }
echo "demo: simulated subject on glove $glove, exo $exo"

sock=$work/graspd.sock
cat >"$work/graspd.toml" <<TOML
[server]
name = "graspd-demo"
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
pids+=($!)
for _ in $(seq 100); do [ -S "$sock" ] && break; sleep 0.05; done
[ -S "$sock" ] || { echo "demo: graspd did not start" >&2; cat "$work/graspd.log" >&2; exit 1; }

"$graspctl" tree load --socket "$sock" "$work/tree.gmt"
# The object the simulated subject reaches for (its default, box-60mm: `graspctl emulate subject --list-trials`),
# with a grasp margin that makes the wrist (the end effector) pass through the far, near and inside zones (the
# zones of a 0.26 x 0.26 x 0.32 m box).
"$graspctl" object set --socket "$sock" --name box-60mm --center 0.12,-0.40,1.15 --size 0.06,0.06,0.12 --margin 0.10
"$graspctl" status --socket "$sock"
echo "demo: live predictions for ${seconds}s"
"$graspctl" watch --socket "$sock" --seconds "$seconds"
echo "demo: done; stopping graspd and the emulator"
