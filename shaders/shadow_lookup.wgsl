// Deep opacity map lookup: a world position + the light-space maps (hair Z0, scalp depth, cumulative layer opacity or optical depth) in, transmittance exp(-k x opacity) out (which also counts dual scattering's crossings in front: dual.wgsl `dual_crossings`).
// Used by the ribbon and scalp stages; needs a `frame: FrameUniforms` global. Layer boundaries and light depths: shadow_layers.wgsl.

@group(3) @binding(0) var shadow_z0: texture_depth_2d;
@group(3) @binding(1) var shadow_scalp: texture_depth_2d;
@group(3) @binding(2) var shadow_opacity: texture_2d_array<f32>;

// Cumulative opacity in front of light-space distance `depth` at one texel: piecewise linear between the layer
// boundaries (shadow_layers.wgsl), 0 up to Z0 and the last layer's value beyond the last boundary. Written as a sum of
// clamped ramps, four layers (one texel of the array) per step, with no branch and no dynamic vector index: on lavapipe
// both cost every lane of a SIMD group (measured: scalp 148 -> 115 ms), and this is the inner loop of every PCF tap.
fn shadow_opacity_at(texel: vec2<i32>, depth: f32) -> f32 {
    let rel = depth - light_linear_depth(textureLoad(shadow_z0, texel, 0));
    // Layer k spans [start_k, start_k + width_k) beyond Z0. Exponential spacing (shadow_boundary): width_k = step x 2^k,
    // start_k = step x (2^k - 1); linear: width_k = step, start_k = step x k. Four layers on: start x g4 + shift, width x g4.
    // Stepped, not taken from shadow_boundary per tap: its exp2 and a division per layer took the scalp pass from 131 to 149 ms.
    let exponential = frame.shadow_spacing == 0u;
    let step = frame.shadow_step;
    let g4 = select(1.0, 16.0, exponential);
    let shift = step * select(4.0, 15.0, exponential);
    var start = step * select(vec4<f32>(0.0, 1.0, 2.0, 3.0), vec4<f32>(0.0, 1.0, 3.0, 7.0), exponential);
    var inv_width = select(vec4<f32>(1.0), vec4<f32>(1.0, 0.5, 0.25, 0.125), exponential) / max(step, 1e-30);
    var prev = 0.0;
    var sum = 0.0;
    for (var k = 0u; k < frame.shadow_layers; k += 4u) {
        let o = textureLoad(shadow_opacity, texel, i32(k / 4u), 0);
        let live = vec4<f32>(vec4<u32>(k) + vec4<u32>(0u, 1u, 2u, 3u) < vec4<u32>(frame.shadow_layers));
        let ramp = clamp((vec4<f32>(rel) - start) * inv_width, vec4<f32>(0.0), vec4<f32>(1.0));
        sum += dot((o - vec4<f32>(prev, o.xyz)) * live, ramp);
        prev = o.w;
        start = start * g4 + shift;
        inv_width /= g4;
    }
    return sum;
}

// Transmittance from the light to `world`, PCF over (2r + 1)^2 texels of the hair's maps; the scalp is an opaque
// occluder tested at the centre texel only (transmittance 0: dual scattering then scatters none of the light forward
// either, dual.wgsl `dual_shade`). Testing it per PCF tap shadowed hair near its roots wherever the scalp slopes away
// from the light by more than the bias over one texel: on a small hairball that made comb's shadowed direct light 9.5 %
// darker than Cycles' ray-traced shadows, 1 % with the centre test.
fn shadow_lookup(world: vec3<f32>) -> f32 {
    return shadow_lookup_biased(world, 0.0, true);
}

// [`shadow_lookup`] at a point of the opaque scalp whose normal makes cosine `n_dot_l` with the light: its own test
// against the scalp's map also takes a slope-scaled bias, so that a surface never shadows its own lit side. A texel of
// the map holds the depth at its centre; anywhere else in it a surface at angle theta to the light lies up to
// (texel / sqrt 2) x tan(theta) deeper: 1.5 texels x tan(theta), tan capped at 64 (at grazing light the diffuse term,
// which the shadow scales, is near zero there anyway). A surface turned away from the light (n_dot_l <= 0) takes no
// direct light, so its own occlusion test is skipped: it would only take away the ambient term that shadows-off keeps
// there (hair in front still dims it, as everywhere).
fn shadow_lookup_surface(world: vec3<f32>, n_dot_l: f32) -> f32 {
    let c = clamp(n_dot_l, 0.0, 1.0);
    let tan_theta = min(sqrt(max(1.0 - c * c, 0.0)) / max(c, 1e-6), 64.0);
    return shadow_lookup_biased(world, frame.scalp_slope_bias * tan_theta, n_dot_l > 0.0);
}

// [`shadow_lookup`] with `slope_bias` x the light distance added to the scalp test's constant bias (a texel's
// footprint grows with the distance from the light), and the scalp test only when `scalp_test`.
fn shadow_lookup_biased(world: vec3<f32>, slope_bias: f32, scalp_test: bool) -> f32 {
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
    // The scalp test `depth > linear(scalp) + bias`, done on the raw depth-buffer value: one conversion per lookup, not per tap.
    let scalp_raw = light_buffer_depth(depth - frame.scalp_bias - slope_bias * depth);
    if (scalp_test && textureLoad(shadow_scalp, clamp(center, vec2<i32>(0), vec2<i32>(size - 1)), 0) < scalp_raw) {
        return 0.0;
    }
    let r = i32(frame.pcf_radius);
    var sum = 0.0;
    for (var dy = -r; dy <= r; dy++) {
        for (var dx = -r; dx <= r; dx++) {
            let texel = clamp(center + vec2<i32>(dx, dy), vec2<i32>(0), vec2<i32>(size - 1));
            sum += exp(-frame.shadow_k * shadow_opacity_at(texel, depth));
        }
    }
    let taps = f32(2 * r + 1);
    return sum / (taps * taps);
}

// Transmittance used for shading: 1 when shadows are off.
fn shadow_transmittance(world: vec3<f32>) -> f32 {
    if (frame.shadow_enabled == 0u) {
        return 1.0;
    }
    return shadow_lookup(world);
}
