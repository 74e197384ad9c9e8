"""Build a small groom in Blender, deterministically, and export it for comb's tests.

In:  --out-dir DIR [--guides N] [--points P] [--children C] [--seed S]
Out: DIR/head.glb       Suzanne, subdivided once (applied), smooth normals,
                        UVMap; glTF binary, Y-up, no hair, no materials.
     DIR/groom.usdc     the hair Curves object AFTER its modifiers (evaluated),
                        written by Blender's USD exporter (stage upAxis Z,
                        metersPerUnit 1: Blender's defaults).
     DIR/scalp.png      a hair map for comb (scalp.hair_map): 256 x 256, 8-bit
                        grey + alpha, both the 'hair_mask' (1 full-length hair,
                        0 none) over head.glb's TEXCOORD_0 (glTF UV0: origin
                        top-left, v = 1 - Blender's v; pixel (i, j) centred at
                        ((i + 0.5) / 256, (j + 0.5) / 256), as HairMap::sample
                        reads it), interpolated over each triangle from its
                        vertices' mask (so it ramps across the hairline's
                        triangles, a few pixels), grown HAIR_MAP_DILATE pixels
                        past the UV islands' borders (u wraps, as comb's
                        sampler does) so bilinear samples at seams don't crack.
     DIR/expected.json  what Blender had: {"blender", "groom", "objects": [one
                        entry as curves_json.py describes]}, with every
                        evaluated point in WORLD space, Y-up (x, y, z) ->
                        (x, z, -y), and its radius. Compare an import against
                        it with compare_curves.py.
     stdout: a JSON summary (counts, file sizes, node groups and inputs set).
Exits 1 with a message when a step fails.

Run:  .venv-blender/bin/python tools/blender/make_groom.py --out-dir /tmp/blender_groom

The groom: N guide curves (P points each) rooted on the top, sides and back of
the head (area-weighted random triangles of a 'hair_mask' region, seeded), each
laid along the scalp, combed back and to the sides, lifted a little, falling
under a gravity-like pull, kept out of the head (a BVH of it) and cut near the
jaw line (make_guides); then Blender's bundled Essentials hair node groups
(procedural_hair_node_assets.blend in the bpy package) as Geometry Nodes
modifiers, in this order:
  Interpolate Hair Curves  about C children over the same mask (guides dropped),
                           following the surface normal
  Clump Hair Curves        clumps chosen among the children (guide_curve_index)
  Curl Hair Curves         no subdivision: P points per curve
  Frizz Hair Curves
  Set Hair Curve Profile   radius 0.001 at the root, tapering to 0.00015 at the tip
Defaults (120 guides, 15 points, about 1200 children) keep head.glb + groom.usdc
near 415 KB.
MODIFIERS below lists the exact inputs set.
"""

import argparse
import json
import math
import os
import random
import sys

import bpy
import numpy as np
from mathutils import Vector
from mathutils.bvhtree import BVHTree

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from curves_json import curves_to_dict, stdout_to_stderr  # noqa: E402

HAIR_ASSETS = "assets/nodes/procedural_hair_node_assets.blend"
# Suzanne is about 2.7 x 1.7 x 2 units (top of the head z = 0.94, chin z = -0.97).
GUIDE_LENGTH = 2.0  # longest guide, root to tip along the curve, +-10 % per guide
CUT_Z = -0.72  # guides are cut at about this height (jaw line), +- CUT_JITTER
CUT_JITTER = 0.12
LIFT = 0.3  # how much the first segment leans off the scalp (along the root normal)
GRAVITY = 0.5  # how much the direction turns toward -Z over one output segment
COMB = 0.15  # ... and toward the comb direction
SUBSTEPS = 4  # simulation steps per output segment (before resampling)
COMB_FROM_Y = -1.6  # hair is combed away from a point in front of the face
COMB_SIDE = 3.5  # ... and to the side: x weighs this much more than y
COMB_FLOW = 0.6  # the comb direction's weight against -Z at the root (1: equal)
MARGIN = 0.035  # how far guide points are kept out of the head (+ up to 50 %)
HAIR_MASK = "hair_mask"
HAIR_MAP_SIZE = 256  # scalp.png, pixels a side
HAIR_MAP_DILATE = 2  # pixels the map grows past the UV islands

# (node group, {input name: value}); "attr:NAME" makes the input read that
# attribute; "out:NAME" stores that output as a named attribute; "SURFACE" and
# "SEED" are filled in at run time, "DENSITY" from the mask area and --children.
MODIFIERS = [
    ("Interpolate Hair Curves", {
        "Surface": "SURFACE", "Surface UV Map": "attr:UVMap",
        "Interpolation Guides": 3, "Follow Surface Normal": True, "Density": "DENSITY",
        "Density Mask": "attr:" + HAIR_MASK, "Seed": "SEED"}),
    ("Clump Hair Curves", {
        "Factor": 0.75, "Shape": 0.4, "Tip Spread": 0.03, "Guide Distance": 0.12,
        "Seed": "SEED", "Guide Index": "out:guide_curve_index"}),
    ("Curl Hair Curves", {
        "Subdivision": 0, "Curl Start": 0.3, "Radius": 0.06, "Frequency": 4.0,
        "Factor Start": 0.3, "Seed": "SEED"}),
    ("Frizz Hair Curves", {"Distance": 0.012, "Shape": 0.5, "Seed": "SEED"}),
    ("Set Hair Curve Profile", {"Radius": 0.001, "Shape": 0.3, "Factor Min": 0.15}),
]


def fail(msg):
    print(f"make_groom: error: {msg}", file=sys.stderr)
    sys.exit(1)


def make_head():
    """Suzanne, subdivided once (applied), smooth, with a 'hair_mask' vertex attribute."""
    bpy.ops.mesh.primitive_monkey_add(size=2.0)
    head = bpy.context.active_object
    head.name = head.data.name = "Head"
    sub = head.modifiers.new("Subdivision", "SUBSURF")
    sub.levels = sub.render_levels = 1
    bpy.ops.object.modifier_apply(modifier=sub.name)
    bpy.ops.object.shade_smooth()
    mesh = head.data
    if "UVMap" not in mesh.uv_layers:
        fail("Suzanne has no 'UVMap'")

    n = len(mesh.vertices)
    co = np.zeros(n * 3)
    nrm = np.zeros(n * 3)
    mesh.vertices.foreach_get("co", co)
    mesh.vertex_normals.foreach_get("vector", nrm)
    co, nrm = co.reshape(-1, 3), nrm.reshape(-1, 3)
    # Top, sides and back (Suzanne looks down -Y): behind the brow (the eyes
    # are at y < -0.56), above the nape, off the ears (|x| > 0.68 below the
    # temples), nowhere facing down.
    up_back = np.array([0.0, 0.6, 1.0]) / math.hypot(0.6, 1.0)
    ax, y, z = np.abs(co[:, 0]), co[:, 1], co[:, 2]
    mask = ((nrm @ up_back > -0.15) & (nrm[:, 2] > -0.3) & (y > -0.55) & (z > -0.2)
            & (ax < 0.86) & ~((ax > 0.66) & (z < 0.5)))
    attr = mesh.attributes.new(HAIR_MASK, "FLOAT", "POINT")
    attr.data.foreach_set("value", mask.astype(np.float32))
    return head, mask


def sample_roots(mesh, mask, count, rng):
    """count (position, normal, uv) on triangles whose 3 vertices are all in the mask."""
    mesh.calc_loop_triangles()
    uvs = mesh.uv_layers["UVMap"].uv
    tris = [t for t in mesh.loop_triangles if all(mask[v] for v in t.vertices)]
    if not tris:
        fail("the hair mask holds no triangle")
    areas = [t.area for t in tris]
    roots = []
    for tri in rng.choices(tris, weights=areas, k=count):
        a, b = rng.random(), rng.random()
        if a + b > 1.0:
            a, b = 1.0 - a, 1.0 - b
        w = (1.0 - a - b, a, b)
        pos = sum((mesh.vertices[v].co * wi for v, wi in zip(tri.vertices, w)), Vector())
        nrm = sum((mesh.vertices[v].normal * wi for v, wi in zip(tri.vertices, w)), Vector())
        uv = sum((uvs[loop].vector * wi for loop, wi in zip(tri.loops, w)), Vector((0, 0)))
        roots.append((pos, nrm.normalized(), uv))
    return roots


def masked_area(mesh, mask):
    """The surface integral of the mask (linear over each triangle)."""
    return sum(t.area * sum(float(mask[v]) for v in t.vertices) / 3.0
               for t in mesh.loop_triangles)


class Collider:
    """Keeps points out of the head: MARGIN (or more) outside its surface."""

    def __init__(self, head):
        mesh = head.data
        self.bvh = BVHTree.FromPolygons([v.co for v in mesh.vertices],
                                        [p.vertices for p in mesh.polygons])

    def step(self, prev, p, margin):
        """p moved out of the head, seen from prev (itself outside)."""
        d = p - prev
        # From just past prev: a root lies on the surface itself.
        start = prev + d.normalized() * 1e-3
        hit, nrm, _, _ = self.bvh.ray_cast(start, d.normalized(), d.length + margin)
        if hit is not None:  # the segment goes into the surface: stop short of it
            if nrm.dot(d) > 0.0:
                nrm = -nrm
            p = hit + nrm * margin
        for _ in range(3):
            loc, nrm, _, _ = self.bvh.find_nearest(p)
            if loc is None or (p - loc).dot(nrm) >= margin:
                break
            p = p + nrm * (margin - (p - loc).dot(nrm))
        return p


def comb_direction(pos):
    """Horizontal direction the hair at pos is combed to: back and to the side."""
    # Along the hairline the hair goes back more than sideways (not over the eyes).
    front = min(max((pos.y + 0.55) / 0.5, 0.3), 1.0)
    c = Vector((COMB_SIDE * front * pos.x, pos.y - COMB_FROM_Y, 0.0))
    return c.normalized()


def resample(path, points):
    """points points evenly spaced by arc length along the polyline path."""
    lengths = [0.0]
    for a, b in zip(path, path[1:]):
        lengths.append(lengths[-1] + (b - a).length)
    out, j = [], 0
    for i in range(points):
        s = lengths[-1] * i / (points - 1)
        while j < len(path) - 2 and lengths[j + 1] < s:
            j += 1
        span = lengths[j + 1] - lengths[j]
        f = 0.0 if span <= 0.0 else min(max((s - lengths[j]) / span, 0.0), 1.0)
        out.append(path[j].lerp(path[j + 1], f))
    return out


def make_guides(head, roots, points, rng):
    """A hair Curves object on head: one guide of `points` points per root.

    Each guide leaves the root along the scalp toward the comb direction and
    -Z, lifted off it a little along the normal (LIFT); then, in SUBSTEPS steps
    a segment, its direction turns toward -Z (GRAVITY) and the comb direction
    (COMB), a smooth fall, while points that would enter the head are put back
    MARGIN outside it, so the hair drapes over the head and ears. It stops a
    little below CUT_Z (but keeps a third of GUIDE_LENGTH at least) and is
    resampled to `points` points evenly spaced along its length."""
    collider = Collider(head)
    curves = bpy.data.hair_curves.new("Hair")
    curves.add_curves([points] * len(roots))
    curves.surface = head
    curves.surface_uv_map = "UVMap"
    positions, uvs = [], []
    down = Vector((0.0, 0.0, -1.0))
    steps = SUBSTEPS * (points - 1)
    for pos, nrm, uv in roots:
        seg = GUIDE_LENGTH * rng.uniform(0.9, 1.1) / steps
        margin = MARGIN * rng.uniform(1.0, 1.5)
        gravity = GRAVITY * rng.uniform(0.8, 1.2) / SUBSTEPS
        comb_turn = COMB / SUBSTEPS
        cut = CUT_Z + rng.uniform(-CUT_JITTER, CUT_JITTER)
        comb = comb_direction(pos)
        # Off the scalp a little, along it toward where the hair is combed and falls.
        flow = comb * COMB_FLOW + down
        flow = (flow - nrm * flow.dot(nrm)).normalized()
        d = (flow + nrm * LIFT).normalized()
        path = [pos.copy()]
        for _ in range(steps):
            p = path[-1]
            q = collider.step(p, p + d * seg, margin)
            q = p + (q - p).normalized() * seg  # keep the segment's length
            q = collider.step(p, q, margin)
            # The pull acts on the free direction; where the head is in the
            # way the points slide over it (it never lifts the direction).
            d = (d + down * gravity + comb * comb_turn).normalized()
            path.append(q)
            if q.z < cut and len(path) > steps // 3:
                break
        positions.extend(c for p in resample(path, points) for c in p)
        uvs.extend(uv)
    curves.attributes["position"].data.foreach_set("vector", positions)
    uv_attr = curves.attributes.new("surface_uv_coordinate", "FLOAT2", "CURVE")
    uv_attr.data.foreach_set("vector", uvs)
    hair = bpy.data.objects.new("Hair", curves)
    bpy.context.scene.collection.objects.link(hair)
    return hair


def rasterize_hair_map(mesh, mask, size):
    """The mask over UV0 in glTF's convention, a size x size float array (row 0 at v = 0, the top).

    Each loop triangle is filled at the pixel centres inside it (its edges
    included, so neighbours leave no cracks) with its corners' mask values
    interpolated barycentrically; where UV islands overlap the larger value
    wins. Then uncovered pixels next to covered ones take the mean of their
    covered 8-neighbours, HAIR_MAP_DILATE times (u wraps, v clamps, as comb
    samples); what is still uncovered is 0."""
    mesh.calc_loop_triangles()
    n = len(mesh.loop_triangles)
    loops = np.zeros(n * 3, dtype=np.int64)
    verts = np.zeros(n * 3, dtype=np.int64)
    mesh.loop_triangles.foreach_get("loops", loops)
    mesh.loop_triangles.foreach_get("vertices", verts)
    uv = np.zeros(len(mesh.loops) * 2)
    mesh.uv_layers["UVMap"].uv.foreach_get("vector", uv)
    uv = uv.reshape(-1, 2)
    # glTF's exporter writes (u, 1 - v); comb's pixel (i, j) is centred at uv ((i + .5) / size, (j + .5) / size).
    px = np.stack([uv[:, 0], 1.0 - uv[:, 1]], axis=1)[loops.reshape(-1, 3)] * size - 0.5
    val = mask.astype(np.float64)[verts.reshape(-1, 3)]
    out = np.zeros((size, size))
    covered = np.zeros((size, size), dtype=bool)
    eps = 1e-9
    for (a, b, c), (va, vb, vc) in zip(px, val):
        lo = np.maximum(np.floor(np.minimum(np.minimum(a, b), c)), 0).astype(int)
        hi = np.minimum(np.ceil(np.maximum(np.maximum(a, b), c)), size - 1).astype(int)
        if (hi < lo).any():
            continue
        det = (b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1])
        if abs(det) < 1e-12:
            continue
        xs, ys = np.meshgrid(np.arange(lo[0], hi[0] + 1), np.arange(lo[1], hi[1] + 1))
        dx, dy = xs - a[0], ys - a[1]
        wb = (dx * (c[1] - a[1]) - (c[0] - a[0]) * dy) / det
        wc = ((b[0] - a[0]) * dy - dx * (b[1] - a[1])) / det
        wa = 1.0 - wb - wc
        inside = (wa >= -eps) & (wb >= -eps) & (wc >= -eps)
        if not inside.any():
            continue
        y, x = ys[inside], xs[inside]
        v = np.clip(wa[inside] * va + wb[inside] * vb + wc[inside] * vc, 0.0, 1.0)
        out[y, x] = np.where(covered[y, x], np.maximum(out[y, x], v), v)
        covered[y, x] = True
    for _ in range(HAIR_MAP_DILATE):
        total = np.zeros_like(out)
        count = np.zeros_like(out)
        # v clamps: no neighbours above the top row or below the bottom one.
        pv = np.pad(out * covered, ((1, 1), (0, 0)))
        pc = np.pad(covered.astype(np.float64), ((1, 1), (0, 0)))
        for dy in (-1, 0, 1):
            for dx in (-1, 0, 1):
                if dx or dy:
                    # u wraps.
                    total += np.roll(pv[1 + dy:1 + dy + size], -dx, axis=1)
                    count += np.roll(pc[1 + dy:1 + dy + size], -dx, axis=1)
        grow = ~covered & (count > 0)
        out[grow] = total[grow] / count[grow]
        covered = covered | grow
    return out


def write_png_grey_alpha(path, value):
    """value (rows top first, [0, 1]) as an 8-bit grey + alpha PNG, both channels the value."""
    import struct
    import zlib
    h, w = value.shape
    q = np.round(np.clip(value, 0.0, 1.0) * 255.0).astype(np.uint8)
    rows = np.repeat(q, 2, axis=1)  # (grey, alpha) pairs
    raw = b"".join(b"\x00" + rows[j].tobytes() for j in range(h))  # filter type 0 (None) a row

    def chunk(kind, data):
        return (struct.pack(">I", len(data)) + kind + data
                + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF))

    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n"
                + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 4, 0, 0, 0))
                + chunk(b"IDAT", zlib.compress(raw, 9))
                + chunk(b"IEND", b""))


def export_hair_map(head, mask, path):
    """scalp.png from the head's mask; returns a few numbers about it."""
    value = rasterize_hair_map(head.data, mask, HAIR_MAP_SIZE)
    write_png_grey_alpha(path, value)
    return {"size": HAIR_MAP_SIZE, "dilate": HAIR_MAP_DILATE,
            "coverage": round(float((np.round(value * 255) / 255 >= 0.05).mean()), 4)}


def load_node_groups(names):
    path = os.path.join(bpy.utils.system_resource("DATAFILES"), HAIR_ASSETS)
    if not os.path.isfile(path):
        fail(f"no hair node assets at {path}")
    with bpy.data.libraries.load(path) as (src, dst):
        missing = [n for n in names if n not in src.node_groups]
        if missing:
            fail(f"{path} lacks node groups {missing}; it has {sorted(src.node_groups)}")
        dst.node_groups = list(names)


def add_modifier(obj, group_name, inputs, fill):
    """A Geometry Nodes modifier running group_name; returns the inputs as set."""
    group = bpy.data.node_groups[group_name]
    mod = obj.modifiers.new(group_name, "NODES")
    mod.node_group = group
    sockets = {(s.in_out, s.name): s.identifier
               for s in group.interface.items_tree if s.item_type == "SOCKET"}
    used = {}
    for name, value in inputs.items():
        value = fill.get(value, value) if isinstance(value, str) else value
        if isinstance(value, str) and value.startswith("out:"):
            mod[sockets[("OUTPUT", name)] + "_attribute_name"] = value[4:]
        elif isinstance(value, str) and value.startswith("attr:"):
            ident = sockets[("INPUT", name)]
            mod[ident + "_use_attribute"] = True
            mod[ident + "_attribute_name"] = value[5:]
        else:
            # Several inputs share a name (Surface: geometry and object); take
            # the one whose type fits the value.
            want = "NodeSocketObject" if isinstance(value, bpy.types.Object) else None
            idents = [s.identifier for s in group.interface.items_tree
                      if s.item_type == "SOCKET" and s.in_out == "INPUT" and s.name == name
                      and (want is None or s.socket_type == want)]
            if not idents:
                fail(f"{group_name} has no input {name!r}")
            mod[idents[0]] = value
        used[name] = value.name if isinstance(value, bpy.types.ID) else value
    return used


def export_head(head, path):
    bpy.ops.object.select_all(action="DESELECT")
    head.select_set(True)
    bpy.context.view_layer.objects.active = head
    result = bpy.ops.export_scene.gltf(
        filepath=path, export_format="GLB", use_selection=True, export_yup=True,
        export_apply=True, export_texcoords=True, export_normals=True,
        export_materials="NONE", export_animations=False, export_attributes=False)
    if "FINISHED" not in result:
        fail(f"glTF export of {path} failed: {result}")


def export_hair(hair, path):
    bpy.ops.object.select_all(action="DESELECT")
    hair.select_set(True)
    bpy.context.view_layer.objects.active = hair
    result = bpy.ops.wm.usd_export(
        filepath=path, selected_objects_only=True, evaluation_mode="VIEWPORT",
        export_curves=True, export_meshes=False, export_materials=False,
        export_lights=False, export_cameras=False, export_hair=False,
        export_uvmaps=True, export_animation=False, export_custom_properties=False)
    if "FINISHED" not in result:
        fail(f"USD export of {path} failed: {result}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out-dir", required=True)
    ap.add_argument("--guides", type=int, default=120, help="guide curves (default 120)")
    ap.add_argument("--points", type=int, default=15,
                    help="points per guide and per exported curve (default 15)")
    ap.add_argument("--children", type=int, default=1200,
                    help="about how many interpolated curves (default 1200)")
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args()
    if args.guides < 1 or args.points < 2 or args.children < 1:
        fail("need --guides >= 1, --points >= 2, --children >= 1")
    os.makedirs(args.out_dir, exist_ok=True)
    with stdout_to_stderr():
        summary = build(args)
    print(json.dumps(summary, indent=1))


def build(args):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    rng = random.Random(args.seed)
    head, mask = make_head()
    roots = sample_roots(head.data, mask, args.guides, rng)
    area = masked_area(head.data, mask)
    hair = make_guides(head, roots, args.points, rng)

    load_node_groups([name for name, _ in MODIFIERS])
    fill = {"SURFACE": head, "SEED": args.seed, "DENSITY": args.children / area}
    modifiers = [{"group": name, "inputs": add_modifier(hair, name, inputs, fill)}
                 for name, inputs in MODIFIERS]

    depsgraph = bpy.context.evaluated_depsgraph_get()
    curves = curves_to_dict(hair.evaluated_get(depsgraph))
    if curves["curve_count"] == 0:
        fail("the modifiers made no curves")

    files = {k: os.path.join(args.out_dir, k)
             for k in ("head.glb", "groom.usdc", "scalp.png", "expected.json")}
    export_head(head, files["head.glb"])
    export_hair(hair, files["groom.usdc"])
    hair_map = export_hair_map(head, mask, files["scalp.png"])
    groom = {"guides": args.guides, "guide_points": args.points, "seed": args.seed,
             "mask_area": round(area, 6), "node_assets": "datafiles/" + HAIR_ASSETS,
             "modifiers": modifiers}
    with open(files["expected.json"], "w") as f:
        json.dump({"blender": bpy.app.version_string, "groom": groom, "objects": [curves]},
                  f, separators=(",", ":"))
    return {
        "curves": curves["curve_count"], "points": curves["point_count"],
        "points_per_curve": sorted(set(curves["points_per_curve"])),
        "attributes": curves["attributes"],
        "files": {k: os.path.getsize(p) for k, p in files.items()},
        "hair_map": hair_map, **groom}


if __name__ == "__main__":
    main()
