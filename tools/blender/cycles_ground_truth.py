"""Blender Cycles as comb's external ground truth: a shot comb wrote in, linear premultiplied RGBA EXRs out.

In:  cycles_ground_truth.py DIR
     DIR/scene.json  what `comb ground-truth cycles` wrote (src/ground_truth/cycles.rs): image size,
                     samples, seeds, bounces, the camera (world-to-view matrix, vertical fov,
                     near/far), the point light, the hair fibre parameters already mapped to
                     Cycles' Principled Hair BSDF (Chiang), the strand opacity, the scalp's
                     diffuse colour and whether hair and scalp cast shadows. Everything is in
                     comb's Y-up world; this script turns it into Blender's Z-up one:
                     (x, y, z) -> (x, -z, y).
     DIR/points.f32  every strand vertex, xyz little-endian float32, strand after strand
     DIR/radii.f32   the radius at every vertex (float32)
     DIR/sigma_a.f32 the absorption coefficient at every vertex, RGB float32 (comb's look there)
     DIR/roughness.f32 every vertex's (roughness, radial roughness), float32
     DIR/scalp.f32   scalp triangle corners, xyz float32, 3 per triangle (may be empty)
     DIR/scalp_surface.f32 per corner: normal xyz, uv, the material's linear colour factor RGBA (A 0: no
                     material, scene.json's scalp_color), textured (1: scalp_texture.png multiplies it),
                     the normal map's scale (0: none; glTF's normalTexture.scale)
     DIR/scalp_texture.png the material's base-colour texture (sRGB), when scene.json names it
     DIR/scalp_normal.png the material's tangent-space normal texture (data), when scene.json names it
Out: DIR/seed_<k>.exr for every seed: RGBA float32, linear, premultiplied (film transparent,
     no world light), and on stdout one JSON line {"seconds": [...], "build_seconds": s,
     "blender": version}: the render time of each seed (scene build excluded).

The light has no distance falloff, like comb's: a point light of radius 0 whose power is
4 pi x intensity, emitting through a Light Falloff node's Constant output. Shadows off means
the objects are invisible to shadow rays (Object.visible_shadow), which is what comb's
`shadows.enabled = false` computes: every strand lit as if nothing were in the way.
"""

import json
import math
import os
import sys
import time

import numpy as np

from curves_json import stdout_to_stderr

with stdout_to_stderr():
    import bpy
    import mathutils

# comb (Y-up) -> Blender (Z-up): (x, y, z) -> (x, -z, y).
Y_UP_TO_Z_UP = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])


def fail(msg):
    print(f"cycles_ground_truth.py: {msg}", file=sys.stderr)
    sys.exit(2)


def floats(path, width):
    a = np.fromfile(path, dtype="<f4")
    if a.size % width:
        fail(f"{path}: {a.size} floats is not a multiple of {width}")
    return a.reshape(-1, width) if width > 1 else a


def node(tree, kind, **inputs):
    n = tree.nodes.new(kind)
    for name, value in inputs.items():
        n.inputs[name].default_value = value
    return n


def hair_material(shot):
    h = shot["hair"]
    mat = bpy.data.materials.new("comb_hair")
    mat.use_nodes = True
    tree = mat.node_tree
    tree.nodes.clear()
    bsdf = tree.nodes.new("ShaderNodeBsdfHairPrincipled")
    bsdf.model = "CHIANG"
    bsdf.parametrization = "ABSORPTION"
    # comb's look: the absorption and the roughness per vertex, as curve point attributes.
    for name, socket, output in [
        ("comb_sigma_a", "Absorption Coefficient", "Vector"),
        ("comb_roughness", "Roughness", "Fac"),
        ("comb_radial_roughness", "Radial Roughness", "Fac"),
    ]:
        attr = tree.nodes.new("ShaderNodeAttribute")
        attr.attribute_type = "GEOMETRY"
        attr.attribute_name = name
        tree.links.new(attr.outputs[output], bsdf.inputs[socket])
    bsdf.inputs["Coat"].default_value = 0.0
    bsdf.inputs["IOR"].default_value = h["ior"]
    # Cycles tilts the light direction where pbrt tilts the outgoing one: offset = -alpha.
    bsdf.inputs["Offset"].default_value = math.radians(h["offset_degrees"])
    # comb's roughness per vertex already holds its strand's random roughness (Random Color acts on melanin only).
    bsdf.inputs["Random Roughness"].default_value = 0.0
    transparent = tree.nodes.new("ShaderNodeBsdfTransparent")
    mix = node(tree, "ShaderNodeMixShader", Fac=h["opacity"])
    out = tree.nodes.new("ShaderNodeOutputMaterial")
    tree.links.new(transparent.outputs[0], mix.inputs[1])
    tree.links.new(bsdf.outputs[0], mix.inputs[2])
    tree.links.new(mix.outputs[0], out.inputs["Surface"])
    return mat


def mix(tree, blend, a, b, fac=None, clamp=False):
    """A colour Mix node: blend (MIX, MULTIPLY) of sockets or constants a and b by fac (a socket or a number)."""
    m = tree.nodes.new("ShaderNodeMix")
    m.data_type = "RGBA"
    m.blend_type = blend
    m.clamp_result = clamp
    for socket, value in [(m.inputs[6], a), (m.inputs[7], b)]:
        if isinstance(value, tuple):
            socket.default_value = value
        else:
            tree.links.new(value, socket)
    if fac is None:
        m.inputs[0].default_value = 1.0
    elif isinstance(fac, float):
        m.inputs[0].default_value = fac
    else:
        tree.links.new(fac, m.inputs[0])
    return m.outputs[2]


def diffuse_material(shot, directory):
    """comb's scalp: a diffuse surface of albedo pi x kd x (the material's factor x its texture, else scalp.color)."""
    mat = bpy.data.materials.new("comb_scalp")
    mat.use_nodes = True
    tree = mat.node_tree
    tree.nodes.clear()
    factor = tree.nodes.new("ShaderNodeAttribute")
    factor.attribute_type = "GEOMETRY"
    factor.attribute_name = "comb_factor"
    textured = tree.nodes.new("ShaderNodeAttribute")
    textured.attribute_type = "GEOMETRY"
    textured.attribute_name = "comb_textured"
    surface = factor.outputs["Color"]
    if shot.get("scalp_texture"):
        image = tree.nodes.new("ShaderNodeTexImage")
        image.image = bpy.data.images.load(os.path.join(directory, "scalp_texture.png"))
        image.image.colorspace_settings.name = "sRGB"
        image.interpolation = "Linear"
        image.extension = "REPEAT"
        texel = mix(tree, "MIX", (1.0, 1.0, 1.0, 1.0), image.outputs["Color"], textured.outputs["Fac"])
        surface = mix(tree, "MULTIPLY", surface, texel)
    albedo = mix(tree, "MIX", (*shot["scalp_color"], 1.0), surface, factor.outputs["Alpha"])
    k = shot["scalp_albedo_scale"]
    albedo = mix(tree, "MULTIPLY", albedo, (k, k, k, 1.0), clamp=True)
    bsdf = tree.nodes.new("ShaderNodeBsdfDiffuse")
    tree.links.new(albedo, bsdf.inputs["Color"])
    if shot.get("scalp_normal_texture"):
        tree.links.new(normal_map(tree, directory), bsdf.inputs["Normal"])
    out = tree.nodes.new("ShaderNodeOutputMaterial")
    tree.links.new(bsdf.outputs[0], out.inputs["Surface"])
    return mat


def vector_math(tree, operation, a, b, c=None):
    """A Vector Math node (operation) of sockets or constant 3-tuples a, b (and c for MULTIPLY_ADD)."""
    m = tree.nodes.new("ShaderNodeVectorMath")
    m.operation = operation
    for socket, value in zip(m.inputs, [a, b, c]):
        if value is None:
            continue
        if isinstance(value, tuple):
            socket.default_value = value
        else:
            tree.links.new(value, socket)
    return m.outputs["Vector"]


def normal_map(tree, directory):
    """glTF's normal map as comb reads it: normalize((texel x 2 - 1) x (scale, scale, 1)) in the tangent frame, the
    scale per corner (0: the interpolated normal). Blender's Normal Map node (tangent space, UVMap's MikkTSpace
    tangents) decodes its colour as x 2 - 1 and normalizes, so the scaled vector is encoded back as v / 2 + 1/2."""
    image = tree.nodes.new("ShaderNodeTexImage")
    image.image = bpy.data.images.load(os.path.join(directory, "scalp_normal.png"))
    image.image.colorspace_settings.name = "Non-Color"
    image.interpolation = "Linear"
    image.extension = "REPEAT"
    scale = tree.nodes.new("ShaderNodeAttribute")
    scale.attribute_type = "GEOMETRY"
    scale.attribute_name = "comb_normal_scale"
    xy = tree.nodes.new("ShaderNodeCombineXYZ")
    tree.links.new(scale.outputs["Fac"], xy.inputs["X"])
    tree.links.new(scale.outputs["Fac"], xy.inputs["Y"])
    xy.inputs["Z"].default_value = 1.0
    local = vector_math(tree, "MULTIPLY_ADD", image.outputs["Color"], (2.0, 2.0, 2.0), (-1.0, -1.0, -1.0))
    local = vector_math(tree, "MULTIPLY", local, xy.outputs["Vector"])
    encoded = vector_math(tree, "MULTIPLY_ADD", local, (0.5, 0.5, 0.5), (0.5, 0.5, 0.5))
    node = tree.nodes.new("ShaderNodeNormalMap")
    node.space = "TANGENT"
    node.uv_map = "UVMap"
    node.inputs["Strength"].default_value = 1.0
    tree.links.new(encoded, node.inputs["Color"])
    return node.outputs["Normal"]


def add_hair(scene, shot, points, radii, sigma_a, roughness):
    n = shot["vertices"]
    count = len(points) // n
    curves = bpy.data.hair_curves.new("comb_hair")
    curves.add_curves([n] * count)
    curves.position_data.foreach_set("vector", (points @ Y_UP_TO_Z_UP.T).astype(np.float32).ravel())
    radius = curves.attributes.get("radius") or curves.attributes.new("radius", "FLOAT", "POINT")
    radius.data.foreach_set("value", radii.astype(np.float32))
    if len(sigma_a) != len(points) or len(roughness) != len(points):
        fail(f"{len(sigma_a)} absorptions and {len(roughness)} roughnesses for {len(points)} points")
    absorb = curves.attributes.new("comb_sigma_a", "FLOAT_VECTOR", "POINT")
    absorb.data.foreach_set("vector", sigma_a.astype(np.float32).ravel())
    for k, name in enumerate(["comb_roughness", "comb_radial_roughness"]):
        attr = curves.attributes.new(name, "FLOAT", "POINT")
        attr.data.foreach_set("value", roughness[:, k].astype(np.float32))
    curves.materials.append(hair_material(shot))
    obj = bpy.data.objects.new("comb_hair", curves)
    obj.visible_shadow = shot["shadows"]
    scene.collection.objects.link(obj)
    return count


def add_scalp(scene, shot, corners, surface, directory):
    if len(corners) == 0:
        return
    if len(surface) != len(corners):
        fail(f"{len(surface)} scalp corner surfaces for {len(corners)} corners")
    verts = (corners @ Y_UP_TO_Z_UP.T).tolist()
    faces = [(3 * i, 3 * i + 1, 3 * i + 2) for i in range(len(corners) // 3)]
    mesh = bpy.data.meshes.new("comb_scalp")
    mesh.from_pydata(verts, [], faces)
    # comb's smooth normals, UVs and material per corner (each triangle has its own three corners).
    normals = surface[:, 0:3].astype(np.float64) @ Y_UP_TO_Z_UP.T
    mesh.normals_split_custom_set(normals.tolist())
    uv = mesh.uv_layers.new(name="UVMap")
    # glTF's UV origin is top-left, Blender's bottom-left.
    uvs = np.stack([surface[:, 3], 1.0 - surface[:, 4]], axis=1).astype(np.float32)
    uv.data.foreach_set("uv", uvs.ravel())
    factor = mesh.color_attributes.new("comb_factor", "FLOAT_COLOR", "CORNER")
    factor.data.foreach_set("color", surface[:, 5:9].astype(np.float32).ravel())
    textured = mesh.attributes.new("comb_textured", "FLOAT", "CORNER")
    textured.data.foreach_set("value", surface[:, 9].astype(np.float32))
    normal_scale = mesh.attributes.new("comb_normal_scale", "FLOAT", "CORNER")
    normal_scale.data.foreach_set("value", surface[:, 10].astype(np.float32))
    mesh.materials.append(diffuse_material(shot, directory))
    obj = bpy.data.objects.new("comb_scalp", mesh)
    obj.visible_shadow = shot["shadows"]
    scene.collection.objects.link(obj)


def add_camera(scene, shot):
    c = shot["camera"]
    cam = bpy.data.cameras.new("comb_camera")
    cam.sensor_fit = "VERTICAL"
    cam.angle_y = math.radians(c["fov_degrees"])
    cam.clip_start = c["near"]
    cam.clip_end = c["far"]
    obj = bpy.data.objects.new("comb_camera", cam)
    # comb's view matrix is world -> camera (camera looks down -Z, +Y up, as Blender's camera does).
    view = np.array(c["view"], dtype=np.float64).reshape(4, 4).T  # column-major in, row-major here
    to_world = np.linalg.inv(view)
    m = np.eye(4)
    m[:3, :3] = Y_UP_TO_Z_UP @ to_world[:3, :3]
    m[:3, 3] = Y_UP_TO_Z_UP @ to_world[:3, 3]
    obj.matrix_world = mathutils.Matrix([list(row) for row in m])  # from rows (a bare nested list would be read as columns)
    scene.collection.objects.link(obj)
    scene.camera = obj


def add_light(scene, shot):
    l = shot["light"]
    light = bpy.data.lights.new("comb_light", "POINT")
    light.energy = 4.0 * math.pi * l["intensity"]
    light.color = l["color"]
    light.shadow_soft_size = 0.0
    if hasattr(light, "use_soft_falloff"):
        light.use_soft_falloff = False
    # No distance falloff: the emission's strength is the Light Falloff node's Constant output.
    light.use_nodes = True
    tree = light.node_tree
    tree.nodes.clear()
    falloff = node(tree, "ShaderNodeLightFalloff", Strength=1.0)
    emission = tree.nodes.new("ShaderNodeEmission")
    out = tree.nodes.new("ShaderNodeOutputLight")
    tree.links.new(falloff.outputs["Constant"], emission.inputs["Strength"])
    tree.links.new(emission.outputs[0], out.inputs["Surface"])
    obj = bpy.data.objects.new("comb_light", light)
    obj.location = (Y_UP_TO_Z_UP @ np.array(l["position"], dtype=np.float64)).tolist()
    scene.collection.objects.link(obj)


def settings(scene, shot):
    scene.render.engine = "CYCLES"
    cy = scene.cycles
    cy.device = "CPU"
    cy.samples = shot["samples"]
    cy.use_adaptive_sampling = False
    cy.use_denoising = False
    cy.pixel_filter_type = "BOX"
    cy.filter_width = 1.0
    bounces = shot["bounces"]
    cy.max_bounces = bounces
    cy.diffuse_bounces = bounces
    cy.glossy_bounces = bounces
    cy.transmission_bounces = bounces
    cy.volume_bounces = 0
    cy.transparent_max_bounces = 1024
    cy.sample_clamp_direct = 0.0
    cy.sample_clamp_indirect = 0.0
    cy.caustics_reflective = True
    cy.caustics_refractive = True
    scene.render.threads_mode = "AUTO"
    scene.render.resolution_x = shot["width"]
    scene.render.resolution_y = shot["height"]
    scene.render.resolution_percentage = 100
    scene.render.film_transparent = True
    world = bpy.data.worlds.new("comb_black")
    world.use_nodes = True
    bg = world.node_tree.nodes.get("Background")
    if bg is not None:
        bg.inputs["Strength"].default_value = 0.0
    world.color = (0.0, 0.0, 0.0)
    scene.world = world
    scene.view_settings.view_transform = "Standard"
    img = scene.render.image_settings
    img.file_format = "OPEN_EXR"
    img.color_mode = "RGBA"
    img.color_depth = "32"
    img.exr_codec = "ZIP"


def main():
    if len(sys.argv) != 2:
        fail("usage: cycles_ground_truth.py DIR")
    d = sys.argv[1]
    with open(os.path.join(d, "scene.json")) as f:
        shot = json.load(f)
    t = time.perf_counter()
    with stdout_to_stderr():
        bpy.ops.wm.read_factory_settings(use_empty=True)
        scene = bpy.context.scene
        settings(scene, shot)
        add_hair(
            scene,
            shot,
            floats(os.path.join(d, "points.f32"), 3).astype(np.float64),
            floats(os.path.join(d, "radii.f32"), 1),
            floats(os.path.join(d, "sigma_a.f32"), 3),
            floats(os.path.join(d, "roughness.f32"), 2),
        )
        add_scalp(
            scene,
            shot,
            floats(os.path.join(d, "scalp.f32"), 3).astype(np.float64),
            floats(os.path.join(d, "scalp_surface.f32"), 11),
            d,
        )
        add_camera(scene, shot)
        add_light(scene, shot)
    build = time.perf_counter() - t
    seconds = []
    for k, seed in enumerate(shot["seeds"]):
        scene.cycles.seed = seed
        scene.render.filepath = os.path.join(d, f"seed_{k}.exr")
        t = time.perf_counter()
        with stdout_to_stderr():
            bpy.ops.render.render(write_still=True)
        seconds.append(time.perf_counter() - t)
        if not os.path.exists(scene.render.filepath):
            fail(f"Cycles wrote no {scene.render.filepath}")
    print(json.dumps({"seconds": seconds, "build_seconds": build, "blender": bpy.app.version_string}))


if __name__ == "__main__":
    main()
