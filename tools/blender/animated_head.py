"""A keyframed head for comb's glTF node-animation test: Blender 5 (bpy) makes Suzanne on an animated empty, keys her
moving and turning, exports the glTF as Blender's exporter does for a keyframed object, and prints (as JSON) the
evaluated mesh's vertices and its world matrix (row-major) at the frames asked for, in glTF's Y-up axes, to OUT.json.

    python animated_head.py OUT.glb OUT.json MODE FRAME [FRAME ...]

MODE: `sampled` (Blender's default export: every frame sampled, LINEAR) or `step` (CONSTANT keys, sampled as STEP).
One animation (export_animation_mode SCENE, not split by object) holds the empty's and the head's channels, sampled
at every frame f at f / fps seconds.
"""
import json
import sys

import bpy
from mathutils import Matrix


def main():
    out, json_out, mode = sys.argv[1], sys.argv[2], sys.argv[3]
    frames = [int(f) for f in sys.argv[4:]]
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    scene.render.fps = 24
    scene.frame_start, scene.frame_end = 1, 40
    bpy.ops.mesh.primitive_monkey_add(size=1.0, calc_uvs=True)
    head = bpy.context.active_object
    head.name = "Head"
    bpy.ops.object.empty_add(location=(0.0, 0.0, 0.0))
    rig = bpy.context.active_object
    rig.name = "Rig"
    head.parent = rig
    # The head turns about two axes and moves; the rig carries it up and turns it about Blender's Z (glTF's Y).
    head_keys = [
        (1, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)),
        (12, (0.4, -0.2, 0.1), (0.3, 0.2, 1.1)),
        (25, (-0.3, 0.5, 0.0), (-0.4, 0.1, -0.8)),
        (40, (0.1, 0.0, 0.3), (0.0, 0.0, 0.2)),
    ]
    def key(obj, f, loc, rot):
        scene.frame_set(f)
        obj.location, obj.rotation_euler = loc, rot
        obj.keyframe_insert("location")
        obj.keyframe_insert("rotation_euler")

    for f, loc, rot in head_keys:
        key(head, f, loc, rot)
    for f, loc, rot_z in [(1, (0.0, 0.0, 0.0), 0.0), (40, (0.5, 0.0, 1.0), 1.5)]:
        key(rig, f, loc, (0.0, 0.0, rot_z))
    if mode == "step":
        for obj in (head, rig):
            set_constant(obj)
    scene.frame_set(1)
    result = bpy.ops.export_scene.gltf(
        filepath=out, export_format="GLB", export_yup=True, export_texcoords=True, export_normals=True,
        export_materials="NONE", export_animations=True, export_animation_mode="SCENE",
        export_anim_scene_split_object=False,
        export_sampling_interpolation_fallback="STEP" if mode == "step" else "LINEAR")
    if "FINISHED" not in result:
        raise SystemExit(f"glTF export failed: {result}")
    evaluated, matrices = {}, {}
    # Blender's Z-up world to glTF's Y-up: (x, y, z) -> (x, z, -y).
    to_gl = Matrix(((1, 0, 0, 0), (0, 0, 1, 0), (0, -1, 0, 0), (0, 0, 0, 1)))
    for f in frames:
        scene.frame_set(f)
        depsgraph = bpy.context.evaluated_depsgraph_get()
        obj = head.evaluated_get(depsgraph)
        mesh = obj.to_mesh()
        world = obj.matrix_world
        pts = []
        for v in mesh.vertices:
            p = world @ v.co
            pts.append([p.x, p.z, -p.y])  # Blender Z-up to glTF Y-up
        obj.to_mesh_clear()
        evaluated[str(f)] = pts
        m = to_gl @ world @ to_gl.inverted()
        matrices[str(f)] = [list(row) for row in m]
    with open(json_out, "w") as f:
        json.dump({"fps": scene.render.fps, "frames": evaluated, "matrices": matrices}, f)


def set_constant(obj):
    """Every key of the object's action CONSTANT (Blender 5 keeps F-curves in the action's layered channelbags)."""
    action = obj.animation_data.action
    curves = []
    for layer in getattr(action, "layers", []):
        for strip in layer.strips:
            for bag in strip.channelbags:
                curves.extend(bag.fcurves)
    curves.extend(getattr(action, "fcurves", []))
    for fc in curves:
        for k in fc.keyframe_points:
            k.interpolation = "CONSTANT"


if __name__ == "__main__":
    main()
