"""Alembic round trips with Blender's own exporter and importer: hair Curves objects out to .abc, or an .abc's curves in.

In:  `export OUT.abc [--export-hair 0|1] [--evaluation-mode RENDER|VIEWPORT]`: builds two hair
     Curves objects (bpy.types.Curves: 'HairA' at the origin, rooted on the unit sphere;
     'HairB' moved, rotated and uniformly scaled), each point with a 'radius', and writes
     them with bpy.ops.wm.alembic_export.
     `import IN.abc`: reads a file with bpy.ops.wm.alembic_import.
     `animate OUT.abc`: one hair Curves object, 'HairA', moving over frames 1-4: a geometry
     nodes modifier offsets every point by (0.05 x frame, 0, 0.02 x frame x its index along
     the curve) and the object's location is keyed (z = 0.1 x frame); written over frames 1-4.
Out: JSON on stdout: {"blender", "options", "objects": [...]}, one entry per 'CURVES' (or
     legacy 'CURVE') object in name order (animate: "fps" and "frames", each {"frame",
     "objects"} at that frame), as curves_to_dict.py describes (positions in
     WORLD space, Blender's Z-up turned to Y-up as (x, y, z) -> (x, z, -y); radii as stored,
     in object units; curve_type). For export, the objects are the ones written.
Exits 1 when the export or import fails, or the import makes no curves object.

Run:  .venv-blender/bin/python tools/blender/alembic_curves.py export /tmp/b.abc
      .venv-blender/bin/python tools/blender/alembic_curves.py import /tmp/b.abc

What Blender 5.0.1 does, checked with this script:
  * alembic_export writes hair Curves objects in background mode, with export_hair and
    evaluation_mode at their defaults (True, RENDER) or not: export_hair is about particle
    hair, Curves objects are written either way. Each object becomes an IXform (its matrix,
    converted to Y-up) holding an ICurves: P (Y-up), nVertices, width = 2 x radius per
    point, and curveBasisAndType = (linear, nonperiodic, catmullrom) for its Catmull-Rom
    curves, with empty .orders, .knots and w. No uv and no arbGeomParams: Blender's
    surface_uv_coordinate attribute is not written.
  * alembic_import makes one CURVES object per ICurves (an IXform holding one gprim is
    merged into it, the object taking the xform's name), its curve type from the basis
    (catmullrom -> CATMULL_ROM, none -> POLY, bspline -> NURBS, bezier -> BEZIER), radius
    = width / 2, points turned back to Z-up; uv and arbGeomParams are not imported.
"""

import argparse
import json
import math
import os
import sys

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from curves_json import curves_to_dict, stdout_to_stderr  # noqa: E402


def fail(msg):
    print(f"alembic_curves: error: {msg}", file=sys.stderr)
    sys.exit(1)


def hair_object(name, count, points, location, rotation, scale):
    """A Curves object of `count` curves of `points` points rooted on the unit sphere (Blender Z-up)."""
    curves = bpy.data.hair_curves.new(name)
    curves.add_curves([points] * count)
    pos, radius = [], []
    for i in range(count):
        a = i * 2.399963
        z = 1.0 - 2.0 * (i + 0.5) / count
        r = math.sqrt(max(0.0, 1.0 - z * z))
        n = np.array([r * math.cos(a), r * math.sin(a), z])
        for k in range(points):
            u = k / (points - 1)
            pos.append(n * (1.0 + 0.3 * u) - np.array([0.0, 0.0, 0.2 * u * u]))
            radius.append(0.002 * (1.0 - 0.8 * u) + 0.0001 * i)
    curves.attributes["position"].data.foreach_set("vector", np.array(pos, dtype=np.float32).ravel())
    attr = curves.attributes.get("radius") or curves.attributes.new("radius", "FLOAT", "POINT")
    attr.data.foreach_set("value", np.array(radius, dtype=np.float32))
    obj = bpy.data.objects.new(name, curves)
    obj.location = location
    obj.rotation_euler = rotation
    obj.scale = (scale, scale, scale)
    bpy.context.scene.collection.objects.link(obj)
    return obj


def dump(options):
    depsgraph = bpy.context.evaluated_depsgraph_get()
    objects = sorted((o for o in bpy.context.scene.objects if o.type in ("CURVES", "CURVE")),
                     key=lambda o: o.name)
    return {
        "blender": bpy.app.version_string,
        "options": options,
        "objects": [curves_to_dict(o.evaluated_get(depsgraph)) for o in objects],
    }


def export(args):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    hair_object("HairA", 24, 7, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), 1.0)
    hair_object("HairB", 16, 9, (0.5, -1.0, 2.0), (0.3, -0.2, 0.7), 1.5)
    options = {"start": 1, "end": 1, "export_hair": args.export_hair == 1,
               "evaluation_mode": args.evaluation_mode}
    try:
        result = bpy.ops.wm.alembic_export(filepath=os.path.abspath(args.file), **options)
    except RuntimeError as e:
        fail(f"Alembic export failed: {e}")
    if "FINISHED" not in result or not os.path.isfile(args.file):
        fail(f"Alembic export failed: {result}")
    return dump(options)


def moving(obj):
    """A geometry nodes modifier offsetting every point by (0.05 f, 0, 0.02 f x index along the curve) at frame f."""
    ng = bpy.data.node_groups.new("Move", "GeometryNodeTree")
    ng.interface.new_socket("Geometry", in_out="INPUT", socket_type="NodeSocketGeometry")
    ng.interface.new_socket("Geometry", in_out="OUTPUT", socket_type="NodeSocketGeometry")
    nodes, links = ng.nodes, ng.links
    gin, gout = nodes.new("NodeGroupInput"), nodes.new("NodeGroupOutput")
    setp = nodes.new("GeometryNodeSetPosition")
    time = nodes.new("GeometryNodeInputSceneTime")
    index = nodes.new("GeometryNodeInputIndex")
    points = nodes.new("GeometryNodeCurveOfPoint")
    fx, fz, fzi = (nodes.new("ShaderNodeMath") for _ in range(3))
    for m in (fx, fz, fzi):
        m.operation = "MULTIPLY"
    fx.inputs[1].default_value = 0.05
    fz.inputs[1].default_value = 0.02
    xyz = nodes.new("ShaderNodeCombineXYZ")
    links.new(time.outputs["Frame"], fx.inputs[0])
    links.new(time.outputs["Frame"], fz.inputs[0])
    links.new(index.outputs["Index"], points.inputs["Point Index"])
    links.new(fz.outputs[0], fzi.inputs[0])
    links.new(points.outputs["Index in Curve"], fzi.inputs[1])
    links.new(fx.outputs[0], xyz.inputs["X"])
    links.new(fzi.outputs[0], xyz.inputs["Z"])
    links.new(xyz.outputs[0], setp.inputs["Offset"])
    links.new(gin.outputs[0], setp.inputs["Geometry"])
    links.new(setp.outputs[0], gout.inputs[0])
    mod = obj.modifiers.new("Move", "NODES")
    mod.node_group = ng


def animate(args):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    obj = hair_object("HairA", 12, 6, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), 1.0)
    moving(obj)
    frames = [1, 2, 3, 4]
    for f in frames:
        obj.location = (0.0, 0.0, 0.1 * f)
        obj.keyframe_insert("location", frame=f)
    options = {"start": frames[0], "end": frames[-1]}
    try:
        result = bpy.ops.wm.alembic_export(filepath=os.path.abspath(args.file), **options)
    except RuntimeError as e:
        fail(f"Alembic export failed: {e}")
    if "FINISHED" not in result or not os.path.isfile(args.file):
        fail(f"Alembic export failed: {result}")
    out = []
    for f in frames:
        scene.frame_set(f)
        out.append({"frame": f, "objects": dump(options)["objects"]})
    return {"blender": bpy.app.version_string, "options": options,
            "fps": scene.render.fps / scene.render.fps_base, "frames": out}


def import_(args):
    if not os.path.isfile(args.file):
        fail(f"no such file: {args.file}")
    bpy.ops.wm.read_factory_settings(use_empty=True)
    try:
        result = bpy.ops.wm.alembic_import(filepath=os.path.abspath(args.file))
    except RuntimeError as e:
        fail(f"Alembic import failed: {e}")
    if "FINISHED" not in result:
        fail(f"Alembic import failed: {result}")
    doc = dump({})
    if not doc["objects"]:
        fail(f"{args.file}: the importer made no curves object")
    return doc


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("mode", choices=["export", "import", "animate"])
    ap.add_argument("file")
    ap.add_argument("--export-hair", type=int, default=1, choices=[0, 1])
    ap.add_argument("--evaluation-mode", default="RENDER", choices=["RENDER", "VIEWPORT"])
    args = ap.parse_args()
    with stdout_to_stderr():
        doc = {"export": export, "import": import_, "animate": animate}[args.mode](args)
    print(json.dumps(doc, separators=(",", ":")))


if __name__ == "__main__":
    main()
