"""Shared by the Blender tools: a curves object as a JSON-ready dict.

In:  a Blender object of type 'CURVES' (hair curves, bpy.types.Curves data) or a
     legacy 'CURVE' object (bpy.types.Curve splines), usually the evaluated one
     (obj.evaluated_get(depsgraph)).
Out: {"name", "type", "curve_count", "point_count", "points_per_curve",
      "positions", "radii", "curve_type", "attributes", "matrix_world"}:
  positions  every point in WORLD space (matrix_world applied), converted from
             Blender's Z-up to Y-up the way the glTF exporter does:
             (x, y, z) -> (x, z, -y).
  radii      the 'radius' point attribute as stored (object units, not scaled
             by matrix_world), or None when the object has no such attribute.
  curve_type the Blender curve types present ("CATMULL_ROM", "POLY", ...).
  attributes the other (non-internal) attributes: name, domain, data type.
Values are rounded to 7 decimals to keep the files small.
"""

import contextlib
import ctypes
import os
import sys

import numpy as np

DIGITS = 7

# Blender Z-up -> glTF Y-up: (x, y, z) -> (x, z, -y).
Z_UP_TO_Y_UP = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]])


# Values of the 'curve_type' curve attribute (rna_enum_curves_type_items).
CURVE_TYPES = {0: "CATMULL_ROM", 1: "POLY", 2: "BEZIER", 3: "NURBS"}


@contextlib.contextmanager
def stdout_to_stderr():
    """Send what Blender prints (at the C level too) to stderr, keeping stdout for JSON."""
    sys.stdout.flush()
    saved = os.dup(1)
    os.dup2(2, 1)
    try:
        yield
    finally:
        sys.stdout.flush()
        ctypes.CDLL(None).fflush(None)  # C stdio buffers (printf, std::cout)
        os.dup2(saved, 1)
        os.close(saved)


def to_y_up_world(obj, local):
    """(N, 3) object-space points -> (N, 3) world-space, Y-up."""
    m = np.array(obj.matrix_world, dtype=np.float64)
    world = local @ m[:3, :3].T + m[:3, 3]
    return world @ Z_UP_TO_Y_UP.T


def _round(a):
    return np.round(np.asarray(a, dtype=np.float64), DIGITS).tolist()


def _hair_curves(data):
    n_points = len(data.points)
    offsets = np.zeros(len(data.curves) + 1, dtype=np.int32)
    data.curve_offset_data.foreach_get("value", offsets)
    local = np.zeros(n_points * 3, dtype=np.float32)
    data.attributes["position"].data.foreach_get("vector", local)
    radius_attr = data.attributes.get("radius")
    radii = None
    if radius_attr is not None:
        radii = np.zeros(n_points, dtype=np.float32)
        radius_attr.data.foreach_get("value", radii)
    types = ["CATMULL_ROM"] if len(data.curves) else []  # the default when unset
    type_attr = data.attributes.get("curve_type")
    if type_attr is not None:
        values = np.zeros(len(data.curves), dtype=np.int32)
        type_attr.data.foreach_get("value", values)
        types = sorted({CURVE_TYPES[v] for v in values.tolist()})
    attributes = [
        {"name": a.name, "domain": a.domain, "data_type": a.data_type}
        for a in data.attributes
        if not a.name.startswith(".") and a.name not in ("position", "radius", "curve_type")
    ]
    return np.diff(offsets).tolist(), local.reshape(-1, 3), radii, types, attributes


def _legacy_curve(data):
    counts, local, radii, types = [], [], [], set()
    for spline in data.splines:
        types.add(spline.type)
        pts = spline.bezier_points if spline.type == "BEZIER" else spline.points
        counts.append(len(pts))
        for p in pts:
            local.append(tuple(p.co)[:3])
            radii.append(p.radius)
    local = np.array(local, dtype=np.float64).reshape(-1, 3)
    return counts, local, np.array(radii), sorted(types), []


def curves_to_dict(obj):
    if obj.type == "CURVES":
        counts, local, radii, types, attributes = _hair_curves(obj.data)
    elif obj.type == "CURVE":
        counts, local, radii, types, attributes = _legacy_curve(obj.data)
    else:
        raise ValueError(f"{obj.name}: not a curves object (type {obj.type})")
    return {
        "name": obj.name,
        "type": obj.type,
        "curve_count": len(counts),
        "point_count": int(sum(counts)),
        "points_per_curve": counts,
        "positions": _round(to_y_up_world(obj, local.astype(np.float64))),
        "radii": None if radii is None else _round(radii),
        "curve_type": types,
        "attributes": attributes,
        "matrix_world": _round(np.array(obj.matrix_world)),
    }
