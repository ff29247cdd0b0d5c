#!/usr/bin/env bash
# Regenerates data/sessions.tar.gz, the bundled simulated sessions (data/README.md), from this checkout: builds
# graspctl, runs `graspctl sim dataset` with the fixed parameters below, and packs the result as a reproducible
# archive (names sorted, mtime 0, owner root, GNU format) compressed by gzip -9 -n (no name, no time stamp).
# The sessions are deterministic in content: data/sessions.content.sha256 is the SHA-256 of every file in name
# order, each clip read through `graspctl clip export --csv` and every other file as its bytes; the script
# recomputes it and says whether it matches the committed one. The recorder encodes deterministically, so the
# archive's bytes are the same on every run too.
# Usage: bash data/regenerate.sh        (GRASPCTL=path uses that graspctl; BUILD_DIR overrides build/data)
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
subjects=5 attempts=10 seed=1 interval=10

if [ -z "${GRASPCTL:-}" ]; then
  build=${BUILD_DIR:-build/data}
  cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DGRASPD_TESTS=OFF -DGRASPD_BENCH=OFF >/dev/null
  cmake --build "$build" --target graspctl -j 2
  GRASPCTL=$root/$build/tools/graspctl/graspctl
fi
GRASPCTL=$(realpath "$GRASPCTL")

work=$(mktemp -d /tmp/graspd-data.XXXXXX)
trap 'rm -rf "$work"' EXIT
"$GRASPCTL" sim dataset --subjects "$subjects" --attempts "$attempts" --seed "$seed" --interval "$interval" \
  --out "$work/sessions"

# The content digest: every file in name order, clips as their frames' CSV.
content_digest() {
  (cd "$1" && LC_ALL=C find sessions -type f | LC_ALL=C sort | while read -r f; do
    echo "== $f"
    case $f in
      *.clip) "$GRASPCTL" clip export --csv "$f" ;;
      *) cat "$f" ;;
    esac
  done) | sha256sum | cut -d' ' -f1
}
digest=$(content_digest "$work")

LC_ALL=C tar --sort=name --mtime=@0 --owner=0 --group=0 --numeric-owner --mode=u+rw,go+r,go-w --format=gnu \
  -C "$work" -cf - sessions | gzip -9 -n -c >"$work/sessions.tar.gz"
mv "$work/sessions.tar.gz" data/sessions.tar.gz
if [ -f data/sessions.content.sha256 ] && [ "$(cat data/sessions.content.sha256)" = "$digest" ]; then
  echo "regenerate: content digest $digest matches data/sessions.content.sha256"
else
  echo "regenerate: content digest $digest (was $(cat data/sessions.content.sha256 2>/dev/null || echo none)); written"
  echo "$digest" >data/sessions.content.sha256
fi
ls -l data/sessions.tar.gz
