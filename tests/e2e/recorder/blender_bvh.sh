#!/usr/bin/env bash
# The BVH export opened by Blender itself: a simulated clip exported with `graspctl clip export --bvh`, imported by
# Blender's BVH importer, its wrist compared with the clip's fused frames. Skips (exit 77) without Blender, which the
# set-up does not install (a large package); `apt-get install --no-install-recommends blender` enables it.
# Usage: blender_bvh.sh GRASPCTL
set -euo pipefail
graspctl=$1
here=$(dirname "$(readlink -f "$0")")
if ! command -v blender >/dev/null; then
  echo "SKIP: blender is not installed (apt-get install --no-install-recommends blender to run this check)"
  exit 77
fi
work=$(mktemp -d /tmp/graspd-bvh.XXXXXX)
trap 'rm -rf "$work"' EXIT
"$graspctl" sim dataset --subjects 1 --attempts 1 --out "$work/ds" >/dev/null
clip=$(ls "$work"/ds/P01/*.clip | head -1)
"$graspctl" clip export --bvh "$clip" -o "$work/clip.bvh"
"$graspctl" clip export --csv "$clip" -o "$work/clip.csv"
out=$(blender -b --factory-startup --python-exit-code 1 --python "$here/blender_bvh_check.py" -- "$work/clip.bvh" \
  "$work/clip.csv" 2>&1) || { echo "$out" | tail -20; exit 1; }
echo "$out" | grep '^blender:'
