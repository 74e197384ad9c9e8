// Strand level of detail and culling: a strand's attributes (its rank, its bounding sphere) + this frame's uniforms and its
// instance in, the factor its width (so its coverage) takes out, 0 when it is not drawn. Mirror of src/twin/lod.rs (Thinning,
// carried_alpha).
// Every stage that draws or visits strands includes it after `frame` is declared: ribbons, the compute rasterizer, the
// vertex shading and the strand shadow lookups.

// 1 below the instance's kept fraction, falling linearly to 0 over its fade.
fn lod_weight(u: f32, inst: StrandInstance) -> f32 {
    if (u < inst.lod_fraction) {
        return 1.0;
    }
    if (inst.lod_fade <= 0.0) {
        return 0.0;
    }
    return clamp((inst.lod_fraction + inst.lod_fade - u) / inst.lod_fade, 0.0, 1.0);
}

// A strand point, direction and bounding sphere placed by the instance (object to world).
fn instance_point(inst: StrandInstance, p: vec3<f32>) -> vec3<f32> {
    return (inst.model * vec4<f32>(p, 1.0)).xyz;
}

fn instance_direction(inst: StrandInstance, d: vec3<f32>) -> vec3<f32> {
    return (inst.model * vec4<f32>(d, 0.0)).xyz / max(inst.scale, 1e-30);
}

fn instance_bounds(inst: StrandInstance, b: vec4<f32>) -> vec4<f32> {
    return vec4<f32>(instance_point(inst, b.xyz), b.w * inst.scale);
}

// Whether any of a bounding sphere can show in this frame's view volume (its six planes, from the CPU, grown by the
// sphere's radius and two pixels for ribbons widened to min_width_px): false only when none of it can.
fn sphere_in_view(b: vec4<f32>) -> bool {
    let c = vec4<f32>(b.xyz, 1.0);
    let margin = b.w + 2.0 * (distance(b.xyz, frame.camera_position) + b.w) / max(frame.focal_px, 1e-30);
    for (var i = 0u; i < 6u; i++) {
        if (dot(frame.cull_planes[i], c) < -margin) {
            return false;
        }
    }
    return true;
}

// The factor e of a strand's width: its fade weight x lod_scale (the dropped strands' coverage it carries), 0 when the
// level of detail drops it or, placed by its instance, it lies outside the view.
fn strand_exponent(attr: StrandAttr, inst: StrandInstance) -> f32 {
    let e = lod_weight(attr.lod_rank, inst) * inst.lod_scale;
    if (e <= 0.0) {
        return 0.0;
    }
    if (frame.cull != 0u && !sphere_in_view(instance_bounds(inst, attr.bounds))) {
        return 0.0;
    }
    return e;
}

// The factor of strand `s`'s width in a camera pass, 0 when the camera does not draw it. After the occlusion pass
// (frame.occlusion set) its bit s % 32 of `word` (the chunk's hidden word s / 32) already says whether the strand is
// drawn at all (thinned out, outside the view, or wholly behind the scalp: shaders/occlusion.wgsl), so only the fade
// weight is left to compute, once per strand there instead of the bounds test per vertex here; before it (or without
// it), strand_exponent.
fn camera_exponent(attr: StrandAttr, inst: StrandInstance, word: u32, s: u32) -> f32 {
    if (frame.occlusion != 0u) {
        if (((word >> (s & 31u)) & 1u) != 0u) {
            return 0.0;
        }
        return lod_weight(attr.lod_rank, inst) * inst.lod_scale;
    }
    return strand_exponent(attr, inst);
}
