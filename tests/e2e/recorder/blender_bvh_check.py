# Run by Blender (blender -b --python THIS -- BVH CSV): imports `graspctl clip export --bvh` output with Blender's
# own BVH importer and checks that the armature's wrist follows the clip's fused wrist (CSV, metres) frame by frame.
import builtins
import csv
import sys

import bpy

# Debian's Blender 3.4 BVH importer opens files with mode 'rU', which its Python 3.11 rejects; drop the 'U'.
_open = builtins.open
builtins.open = lambda f, mode="r", *a, **k: _open(f, mode.replace("U", ""), *a, **k)

bvh_path, csv_path = sys.argv[sys.argv.index("--") + 1:][:2]
bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.ops.import_anim.bvh(filepath=bvh_path, global_scale=1.0)
arm = next(o for o in bpy.data.objects if o.type == "ARMATURE")
with _open(csv_path) as f:
    rows = list(csv.DictReader(f))
first, last = (int(v) for v in arm.animation_data.action.frame_range)
if last - first + 1 != len(rows):
    sys.exit(f"blender: {last - first + 1} frames imported, the clip has {len(rows)}")
worst = 0.0
for i in range(0, len(rows), max(1, len(rows) // 25)):
    bpy.context.scene.frame_set(first + i)
    w = arm.matrix_world @ arm.pose.bones["Wrist"].head  # BVH units are centimetres
    want = [float(rows[i][k]) for k in ("wrist_x", "wrist_y", "wrist_z")]
    worst = max(worst, max(abs(w[j] / 100.0 - want[j]) for j in range(3)))
print(f"blender: {len(arm.data.bones)} bones, {len(rows)} frames, wrist worst {worst * 1000:.3f} mm")
if worst > 0.001:
    sys.exit(f"blender: the wrist is {worst * 1000:.3f} mm off the clip's fused wrist (limit 1 mm)")
