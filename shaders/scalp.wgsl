// Scalp stage: mesh vertices (position, normal, UV0, the material's colour factor and whether its texture applies, the
// normal map's tangent and scale) + frame uniforms + the material's textures in, a lit opaque diffuse surface with depth
// out (it hides hair behind it).

@group(0) @binding(0) var<uniform> frame: FrameUniforms;
@group(1) @binding(0) var scalp_texture: texture_2d<f32>;
@group(1) @binding(1) var scalp_sampler: sampler;
@group(1) @binding(2) var scalp_normal_texture: texture_2d<f32>;

struct ScalpOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) uv: vec2<f32>,
    // The material's linear baseColor factor; alpha 0 without a material (scalp.color).
    @location(3) factor: vec4<f32>,
    @location(4) textured: f32,
    // The normal map's tangent (w: the bitangent's sign) and scale (0: none).
    @location(5) tangent: vec4<f32>,
    @location(6) normal_scale: f32,
}

@vertex
fn vs_scalp(@location(0) position: vec3<f32>, @location(1) normal: vec3<f32>, @location(2) uv: vec2<f32>, @location(3) factor: vec4<f32>, @location(4) textured: f32, @location(9) tangent: vec4<f32>, @location(10) normal_scale: f32, @location(5) m0: vec4<f32>, @location(6) m1: vec4<f32>, @location(7) m2: vec4<f32>, @location(8) m3: vec4<f32>) -> ScalpOut {
    // Placed by its instance (a crowd's placement; identity for a single groom): rotation and uniform scale, so the
    // normal turns with the same matrix.
    let model = mat4x4<f32>(m0, m1, m2, m3);
    let world = (model * vec4<f32>(position, 1.0)).xyz;
    var out: ScalpOut;
    out.clip = frame.view_proj * vec4<f32>(world, 1.0);
    out.world = world;
    out.normal = (model * vec4<f32>(normal, 0.0)).xyz;
    out.uv = uv;
    out.factor = factor;
    out.textured = textured;
    out.tangent = vec4<f32>((model * vec4<f32>(tangent.xyz, 0.0)).xyz, tangent.w);
    out.normal_scale = normal_scale;
    return out;
}

// The scalp's diffuse colour: the material's factor x its texture (sRGB decoded by the sampler), else scalp.color.
// Mirror of src/groom/material.rs (Texture::sample) and src/render/uniforms.rs.
fn scalp_albedo(in: ScalpOut) -> vec3<f32> {
    let texel = textureSample(scalp_texture, scalp_sampler, in.uv).rgb;
    let material = in.factor.rgb * mix(vec3<f32>(1.0), texel, in.textured);
    return select(frame.scalp_color, material, in.factor.a > 0.5);
}

// The light reaching the scalp: the hair's direct transmittance, and with dual scattering also the light the hair in
// front scattered forward (the diffuse scalp takes it from any direction): d_f x ((1 - opacity (1 - a_f))^n - direct),
// a_f the fibre's forward fraction averaged over the light's angle (the table's last entry; w = 1 when it is on).
fn scalp_transmittance(world: vec3<f32>, n_dot_l: f32) -> vec3<f32> {
    if (frame.shadow_enabled == 0u) {
        return vec3<f32>(1.0);
    }
    let s = shadow_lookup_surface(world, n_dot_l);
    let mean = frame.dual[96];
    if (mean.w == 0.0) {
        return vec3<f32>(s);
    }
    // The scalp blocks the light: nothing reaches it, scattered or not.
    if (!(s > 0.0)) {
        return vec3<f32>(0.0);
    }
    // The crossings in front, from the direct transmittance (dual.wgsl dual_crossings).
    let n = min(-log(clamp(s, 1e-30, 1.0)) / max(frame.strand_depth, 1e-6), 1e4);
    let c = max(vec3<f32>(1.0) - clamp(frame.crossing_opacity, 0.0, 0.9999) * (vec3<f32>(1.0) - mean.xyz), vec3<f32>(1e-6));
    return vec3<f32>(s) + 0.7 * max(exp(log(c) * n) - vec3<f32>(s), vec3<f32>(0.0));
}

// The interpolated unit normal (up for a zero normal).
fn scalp_geometric_normal(in: ScalpOut) -> vec3<f32> {
    let n_len2 = dot(in.normal, in.normal);
    return select(vec3<f32>(0.0, 1.0, 0.0), in.normal * inverseSqrt(max(n_len2, 1e-30)), n_len2 > 1e-30);
}

// The shading normal: the normal texture's tangent-space normal in the frame (t, cross(n, t) w, n), its X and Y scaled
// by the map's scale (glTF 2.0); the interpolated normal where there is no map or the frame is degenerate. Mirror of
// src/groom/material.rs (mapped_normal).
fn scalp_normal(in: ScalpOut) -> vec3<f32> {
    let n = scalp_geometric_normal(in);
    let t = in.tangent.xyz - n * dot(n, in.tangent.xyz);
    let texel = textureSample(scalp_normal_texture, scalp_sampler, in.uv).rgb;
    if (in.normal_scale <= 0.0 || dot(t, t) < 1e-12) {
        return n;
    }
    let tangent = normalize(t);
    let bitangent = cross(n, tangent) * select(1.0, -1.0, in.tangent.w < 0.0);
    let local = (texel * 2.0 - vec3<f32>(1.0)) * vec3<f32>(in.normal_scale, in.normal_scale, 1.0);
    let mapped = tangent * local.x + bitangent * local.y + n * local.z;
    let len2 = dot(mapped, mapped);
    return select(n, mapped * inverseSqrt(max(len2, 1e-30)), len2 > 1e-24);
}

// Cosine between a unit normal and the direction to the light.
fn scalp_n_dot_l(in: ScalpOut, n: vec3<f32>) -> f32 {
    let to_light = frame.light_position - in.world;
    let l = to_light * inverseSqrt(max(dot(to_light, to_light), 1e-30));
    return dot(n, l);
}

@fragment
fn fs_scalp(in: ScalpOut) -> @location(0) vec4<f32> {
    // The shadow lookup's bias follows the surface (the geometric normal: a normal map must not bring acne back); the
    // diffuse cosine takes the mapped normal.
    let n_dot_l = scalp_n_dot_l(in, scalp_normal(in));
    let geometric_n_dot_l = scalp_n_dot_l(in, scalp_geometric_normal(in));
    // The ambient term (Kajiya-Kay and the seed's Marschner; 0 under the physical model) is light from everywhere, which
    // no shadow map says is blocked; the diffuse term takes the light's transmittance.
    let light = frame.light_color * frame.light_intensity;
    let diffuse = frame.kd * max(n_dot_l, 0.0) * scalp_transmittance(in.world, geometric_n_dot_l);
    let color = scalp_albedo(in) * (vec3<f32>(frame.ka) + diffuse) * light;
    return vec4<f32>(color, 1.0);
}

// The `shadow` layer on the scalp: transmittance of hair (and the scalp itself) from the light.
@fragment
fn fs_scalp_shadow(in: ScalpOut) -> @location(0) vec4<f32> {
    let t = shadow_lookup_surface(in.world, scalp_n_dot_l(in, scalp_geometric_normal(in)));
    return vec4<f32>(t, t, t, 1.0);
}
