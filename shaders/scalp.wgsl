// Scalp stage: mesh vertices (position, normal) + frame uniforms in, a lit opaque surface with depth out (it hides hair behind it).

@group(0) @binding(0) var<uniform> frame: FrameUniforms;

struct ScalpOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
}

@vertex
fn vs_scalp(@location(0) position: vec3<f32>, @location(1) normal: vec3<f32>) -> ScalpOut {
    var out: ScalpOut;
    out.clip = frame.view_proj * vec4<f32>(position, 1.0);
    out.world = position;
    out.normal = normal;
    return out;
}

@fragment
fn fs_scalp(in: ScalpOut) -> @location(0) vec4<f32> {
    let n_len2 = dot(in.normal, in.normal);
    let n = select(vec3<f32>(0.0, 1.0, 0.0), in.normal * inverseSqrt(max(n_len2, 1e-30)), n_len2 > 1e-30);
    let to_light = frame.light_position - in.world;
    let l = to_light * inverseSqrt(max(dot(to_light, to_light), 1e-30));
    let light = frame.light_color * frame.light_intensity * shadow_transmittance(in.world);
    let color = frame.base_color * (frame.ka + frame.kd * max(dot(n, l), 0.0)) * light;
    return vec4<f32>(color, 1.0);
}

// The `shadow` layer on the scalp: transmittance of hair (and the scalp itself) from the light.
@fragment
fn fs_scalp_shadow(in: ScalpOut) -> @location(0) vec4<f32> {
    let t = shadow_lookup(in.world);
    return vec4<f32>(t, t, t, 1.0);
}
