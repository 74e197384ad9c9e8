"""A scalp with materials, written by Blender's glTF exporter, for comb's material tests.

In:  make_textured_scalp.py OUT.glb [--normal-map]
Out: OUT.glb: a UV sphere (radius 1 at the origin) whose Principled BSDF Base Color is an
     image texture, its top half (glTF v < 0.5) TOP and its bottom half BOTTOM (sRGB bytes),
     and a cube (half size 0.5 at x = 2.5) whose Base Color is the constant FACTOR (linear);
     with --normal-map, the sphere's Normal is a tangent-space Normal Map node (strength
     NORMAL_SCALE) of an image whose texels tilt the normal by TILT (tangent-space x, y) on the
     image's left half (u < 0.5) and by (-x, -y) on its right half, which the glTF exporter
     writes as the material's normalTexture;
     stdout: {"top": TOP, "bottom": BOTTOM, "factor": FACTOR, "tilt": TILT, "blender": version}.
"""

import json
import sys

import numpy as np

from curves_json import stdout_to_stderr

with stdout_to_stderr():
    import bpy

TOP = (230, 40, 30)
BOTTOM = (30, 60, 220)
FACTOR = (0.2, 0.7, 0.3)
TILT = (0.5, 0.3)
NORMAL_SCALE = 1.0


def normal_image():
    """Tangent-space normals (x, y, z) encoded as (n + 1) / 2: TILT on the left half, mirrored on the right."""
    w, h = 16, 16
    image = bpy.data.images.new("tilt", w, h, alpha=True)
    image.colorspace_settings.name = "Non-Color"
    x, y = TILT
    z = (1.0 - x * x - y * y) ** 0.5
    px = np.zeros((h, w, 4), dtype=np.float32)
    px[:, : w // 2, :3] = (np.array([x, y, z]) + 1.0) / 2.0
    px[:, w // 2:, :3] = (np.array([-x, -y, z]) + 1.0) / 2.0
    px[..., 3] = 1.0
    image.pixels.foreach_set(px.ravel())
    image.file_format = "PNG"
    image.pack()
    return image


def material(name, base, normal=None):
    mat = bpy.data.materials.new(name)
    mat.use_nodes = True
    bsdf = mat.node_tree.nodes["Principled BSDF"]
    if normal is not None:
        tex = mat.node_tree.nodes.new("ShaderNodeTexImage")
        tex.image = normal
        node = mat.node_tree.nodes.new("ShaderNodeNormalMap")
        node.inputs["Strength"].default_value = NORMAL_SCALE
        mat.node_tree.links.new(tex.outputs["Color"], node.inputs["Color"])
        mat.node_tree.links.new(node.outputs["Normal"], bsdf.inputs["Normal"])
    if isinstance(base, tuple):
        bsdf.inputs["Base Color"].default_value = (*base, 1.0)
    else:
        tex = mat.node_tree.nodes.new("ShaderNodeTexImage")
        tex.image = base
        mat.node_tree.links.new(tex.outputs["Color"], bsdf.inputs["Base Color"])
    return mat


def main():
    out = sys.argv[1]
    with_normal = "--normal-map" in sys.argv[2:]
    with stdout_to_stderr():
        bpy.ops.wm.read_factory_settings(use_empty=True)
        w, h = 8, 8
        image = bpy.data.images.new("halves", w, h, alpha=True)
        px = np.zeros((h, w, 4), dtype=np.float32)
        # Blender's image rows run bottom-up: its top rows are glTF's v < 0.5.
        px[h // 2:, :, :3] = np.array(TOP) / 255.0
        px[: h // 2, :, :3] = np.array(BOTTOM) / 255.0
        px[..., 3] = 1.0
        image.pixels.foreach_set(px.ravel())
        image.file_format = "PNG"
        image.pack()
        bpy.ops.mesh.primitive_uv_sphere_add(segments=48, ring_count=24, radius=1.0)
        sphere = bpy.context.active_object
        bpy.ops.object.shade_smooth()
        sphere.data.materials.append(material("halves", image, normal_image() if with_normal else None))
        bpy.ops.mesh.primitive_cube_add(size=1.0, location=(2.5, 0.0, 0.0))
        bpy.context.active_object.data.materials.append(material("factor", FACTOR))
        result = bpy.ops.export_scene.gltf(filepath=out, export_format="GLB", export_yup=True, export_materials="EXPORT")
    if "FINISHED" not in result:
        print(f"make_textured_scalp.py: glTF export failed: {result}", file=sys.stderr)
        sys.exit(1)
    print(
        json.dumps(
            {"top": TOP, "bottom": BOTTOM, "factor": FACTOR, "tilt": TILT, "blender": bpy.app.version_string}
        )
    )


main()
