"""Import a comb simulation cache (time-sampled BasisCurves) with Blender's USD importer and play it.

In:  CACHE (.usdc or .usda, `comb simulate -o`), FRAMES (comma-separated frame numbers to play).
Out: JSON on stdout: {"blender", "objects": [{"name", "type", "modifiers": [{"type", "name", "cache_file",
     "object_path", "read_data"}]}], "cache_files": [{"name", "filepath", "is_sequence", "object_paths"}],
     "scene_frames": [start, end], "fps", "frames": {"F": curves_json dict of the evaluated curves object at F}}.
     Positions are world space, Y-up (curves_json.py), so they compare with the cache's points directly.
Exits 1 when the import fails or makes no curves object.

Run:  .venv-blender/bin/python tools/blender/read_usd_cache.py sim.usdc 1,6,12
"""

import json
import os
import sys

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from curves_json import curves_to_dict, stdout_to_stderr  # noqa: E402


def fail(msg):
    print(f"read_usd_cache: error: {msg}", file=sys.stderr)
    sys.exit(1)


def read(path, frames):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    try:
        result = bpy.ops.wm.usd_import(filepath=os.path.abspath(path), import_curves=True,
                                       set_frame_range=True)
    except RuntimeError as e:
        fail(f"USD import failed: {e}")
    if "FINISHED" not in result:
        fail(f"USD import failed: {result}")
    scene = bpy.context.scene
    objects = sorted((o for o in scene.objects if o.type == "CURVES"), key=lambda o: o.name)
    if not objects:
        fail(f"{path}: the importer made no curves object")
    doc = {
        "blender": bpy.app.version_string,
        "objects": [
            {
                "name": o.name,
                "type": o.type,
                "modifiers": [
                    {
                        "type": m.type,
                        "name": m.name,
                        "cache_file": m.cache_file.name if getattr(m, "cache_file", None) else None,
                        "object_path": getattr(m, "object_path", None),
                        "read_data": sorted(getattr(m, "read_data", set()) or []),
                    }
                    for m in o.modifiers
                ],
            }
            for o in objects
        ],
        "cache_files": [
            {
                "name": c.name,
                "filepath": c.filepath,
                "is_sequence": c.is_sequence,
                "object_paths": [p.path for p in c.object_paths],
            }
            for c in bpy.data.cache_files
        ],
        "scene_frames": [scene.frame_start, scene.frame_end],
        "fps": scene.render.fps / scene.render.fps_base,
        "frames": {},
    }
    for f in frames:
        scene.frame_set(f)
        depsgraph = bpy.context.evaluated_depsgraph_get()
        doc["frames"][str(f)] = curves_to_dict(objects[0].evaluated_get(depsgraph))
    return doc


def main():
    if len(sys.argv) != 3:
        fail("usage: read_usd_cache.py CACHE FRAMES")
    path, frames = sys.argv[1], [int(f) for f in sys.argv[2].split(",")]
    if not os.path.isfile(path):
        fail(f"no such file: {path}")
    with stdout_to_stderr():
        doc = read(path, frames)
    print(json.dumps(doc, separators=(",", ":")))


if __name__ == "__main__":
    main()
