// Deep opacity map lookup: a world position + the light-space maps (hair Z0, scalp depth, cumulative layer opacity) in, transmittance exp(-k x opacity) out.
// Used by the ribbon and scalp stages; needs a `frame: FrameUniforms` global. Layer boundaries and light depths: shadow_layers.wgsl.

@group(3) @binding(0) var shadow_z0: texture_depth_2d;
@group(3) @binding(1) var shadow_scalp: texture_depth_2d;
@group(3) @binding(2) var shadow_opacity: texture_2d_array<f32>;

// Cumulative opacity in front of light-space distance `depth` at one texel, interpolated between layer boundaries.
fn shadow_opacity_at(texel: vec2<i32>, depth: f32) -> f32 {
    let z0 = light_linear_depth(textureLoad(shadow_z0, texel, 0));
    let rel = depth - z0;
    if (rel <= 0.0) {
        return 0.0;
    }
    var prev_b = 0.0;
    var prev_o = 0.0;
    // Four layers per texel of the array: one load per four layers.
    var group = textureLoad(shadow_opacity, texel, 0, 0);
    for (var k = 0u; k < frame.shadow_layers; k++) {
        let b = shadow_boundary(k);
        if (k > 0u && k % 4u == 0u) {
            group = textureLoad(shadow_opacity, texel, i32(k / 4u), 0);
        }
        let o = group[k % 4u];
        if (rel < b) {
            return mix(prev_o, o, (rel - prev_b) / max(b - prev_b, 1e-30));
        }
        prev_b = b;
        prev_o = o;
    }
    return prev_o;
}

// Transmittance from the light to `world`, PCF over (2r + 1)^2 texels; the scalp is an opaque occluder.
fn shadow_lookup(world: vec3<f32>) -> f32 {
    let clip = frame.light_view_proj * vec4<f32>(world, 1.0);
    if (clip.w <= 0.0) {
        return 1.0;
    }
    let ndc = clip.xy / clip.w;
    if (abs(ndc.x) > 1.0 || abs(ndc.y) > 1.0) {
        return 1.0;
    }
    let size = i32(frame.shadow_map_size);
    let uv = vec2<f32>(ndc.x * 0.5 + 0.5, 0.5 - ndc.y * 0.5);
    let center = vec2<i32>(floor(uv * frame.shadow_map_size));
    let depth = clip.w;
    let r = i32(frame.pcf_radius);
    var sum = 0.0;
    var count = 0.0;
    for (var dy = -r; dy <= r; dy++) {
        for (var dx = -r; dx <= r; dx++) {
            let texel = clamp(center + vec2<i32>(dx, dy), vec2<i32>(0), vec2<i32>(size - 1));
            var t = exp(-frame.shadow_k * shadow_opacity_at(texel, depth));
            let scalp = light_linear_depth(textureLoad(shadow_scalp, texel, 0));
            if (depth > scalp + frame.scalp_bias) {
                t = 0.0;
            }
            sum += t;
            count += 1.0;
        }
    }
    return sum / count;
}

// Transmittance used for shading: 1 when shadows are off.
fn shadow_transmittance(world: vec3<f32>) -> f32 {
    if (frame.shadow_enabled == 0u) {
        return 1.0;
    }
    return shadow_lookup(world);
}
