"""Import a USD file with Blender's own importer and dump the hair curves it made.

In:  USD_FILE (.usd/.usda/.usdc).
Out: JSON (stdout, or --out F): {"source", "blender", "import_options", "objects": [...]},
     one entry per imported 'CURVES' object (and legacy 'CURVE' object, though
     Blender 5.0 never makes those from USD), in name order, as curves_json.py
     describes: name, curve_count, point_count, points_per_curve, positions
     (WORLD space, Z-up -> Y-up as glTF: (x, y, z) -> (x, z, -y)), radii
     ('radius' attribute or None), curve_type, attributes, matrix_world.
Exits 1 when the import fails or makes no curves object.

Run:  .venv-blender/bin/python tools/blender/read_usd_curves.py FILE.usdc [--out F]

What Blender 5.0.1's USD importer does with curves (its usd_reader_curve.cc,
each point checked on this build with hand-made stages):
  * UsdGeomBasisCurves and UsdGeomNurbsCurves -> one 'CURVES' object each
    (never a legacy 'CURVE'). type/basis pick the curve type: linear -> POLY,
    cubic catmullRom -> CATMULL_ROM, cubic bspline -> NURBS (order 4), cubic
    bezier -> BEZIER (every 3rd USD point a control point; this dump lists
    the control points, not the handles). wrap periodic -> cyclic; pinned
    and nonperiodic both read as open curves (Blender's Catmull-Rom always
    passes through its end points, which is what USD calls pinned).
  * widths -> 'radius' = width / 2. constant: widths[0] / 2 everywhere.
    vertex and varying: widths[i] / 2 for point i (varying is right only where
    its count equals the point count: linear, or pinned Catmull-Rom). uniform
    (one width per curve) is NOT handled: the importer still reads one width
    per point, past the end of the array, and the radii are garbage (2 curves
    of 4 and 5 points: 0.25, 0.35, 0, 0, 7e18, ...). No widths: no 'radius'
    attribute (radii None). Bezier vertex widths: every 3rd.
  * primvars: only array-valued ones are read (a scalar `float primvars:x = 4`
    is skipped without a word). vertex/varying -> POINT domain, uniform and
    constant -> CURVE domain: a one-element constant array is copied to every
    curve (displayColor [(r, g, b)] -> every curve that colour, alpha 1).
    Indexed primvars are expanded. A uniform primvar of the wrong length
    becomes zeros, silently. faceVarying is dropped with a warning. Names are
    kept: st, displayColor, surface_uv_coordinate (uniform texCoord2f[] ->
    CURVE float2), guide_curve_index (uniform int[] -> CURVE int).
  * Transforms: a prim's xformOps become its object's matrix, prims below it
    Blender children; an Xform holding a single gprim is merged into the
    gprim's object (merge_parent_xform, default True; the object takes the
    gprim's name). On a stage with upAxis Y the root objects get a +90 degree
    rotation about X (Y-up -> Z-up); upAxis Z is left alone. The root objects
    are also scaled by the `scale` option (default 1) times, with
    apply_unit_conversion_scale (default True), the stage's metersPerUnit,
    and an unauthored metersPerUnit is USD's fallback 0.01 (centimetres).
    Points and radii stay in the prim's own units: matrix_world carries the
    rotation and scales, so the positions here include them and the radii do
    not. Blender's own exports (upAxis Z; or upAxis Y with a -90 degree X
    rotation on /root when exported with convert_orientation; or a /root
    scale of 100 with metersPerUnit 0.01) all come back at the same world
    positions.
"""

import argparse
import json
import os
import sys

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from curves_json import curves_to_dict, stdout_to_stderr  # noqa: E402


def fail(msg):
    print(f"read_usd_curves: error: {msg}", file=sys.stderr)
    sys.exit(1)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("usd_file")
    ap.add_argument("--out", help="write the JSON here instead of stdout")
    ap.add_argument("--scale", type=float, default=1.0, help="importer 'scale' option")
    ap.add_argument("--no-unit-scale", action="store_true",
                    help="importer apply_unit_conversion_scale=False")
    args = ap.parse_args()

    if not os.path.isfile(args.usd_file):
        fail(f"no such file: {args.usd_file}")
    with stdout_to_stderr():
        doc = read(args)
    text = json.dumps(doc, separators=(",", ":"))
    if args.out:
        with open(args.out, "w") as f:
            f.write(text)
    else:
        print(text)


def read(args):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    options = {"scale": args.scale, "apply_unit_conversion_scale": not args.no_unit_scale,
               "import_curves": True}
    try:
        result = bpy.ops.wm.usd_import(filepath=os.path.abspath(args.usd_file), **options)
    except RuntimeError as e:
        fail(f"USD import failed: {e}")
    if "FINISHED" not in result:
        fail(f"USD import failed: {result}")

    depsgraph = bpy.context.evaluated_depsgraph_get()
    objects = sorted((o for o in bpy.context.scene.objects if o.type in ("CURVES", "CURVE")),
                     key=lambda o: o.name)
    if not objects:
        fail(f"{args.usd_file}: the importer made no curves object")
    return {
        "source": os.path.abspath(args.usd_file),
        "blender": bpy.app.version_string,
        "import_options": options,
        "objects": [curves_to_dict(o.evaluated_get(depsgraph)) for o in objects],
    }


if __name__ == "__main__":
    main()
