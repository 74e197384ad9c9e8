// GPU structs shared by the stages. Mirror of src/gpu/types.rs; a test checks sizes and offsets with naga.

struct InterpolateUniforms {
    guide_count: u32,
    strands_per_guide: u32,
    vertices: u32,
    control_points: u32,
    seed: u32,
    first_strand: u32,
    strand_count: u32,
    mode: u32,
    spread: f32,
    noise_amplitude: f32,
    noise_frequency: f32,
    radius: f32,
    clump_strength: f32,
    clump_shape: f32,
    curl_radius: f32,
    curl_frequency: f32,
    curl_start: f32,
    curl_phase_variation: f32,
    frizz_amplitude: f32,
    frizz_frequency: f32,
    base_color: vec3<f32>,
    color_variation: f32,
    sigma_a: vec3<f32>,
    melanin_variation: f32,
    grey_color: vec3<f32>,
    grey_fraction: f32,
    grey_sigma_a: vec3<f32>,
    roughness_variation: f32,
    beta_n: f32,
    // 1: every strand vertex gets its own VertexLook from the guides' point_looks; 0: the look is per strand only.
    vertex_look: u32,
    first_local: u32,
    _pad2: u32,
}

struct BlendStrand {
    root: vec3<f32>,
    w0: f32,
    normal: vec3<f32>,
    w1: f32,
    uv: vec2<f32>,
    w2: f32,
    _pad0: u32,
    guides: vec4<u32>,
}

struct Guide {
    root: vec3<f32>,
    length: f32,
    normal: vec3<f32>,
    // Root radius of this guide's strands (an imported file's widths / 2); negative: params.radius.
    radius: f32,
    // Linear colour of this guide's strands (an imported file's colour); a negative first component: params.base_color.
    color: vec3<f32>,
    // Multiplier of this guide's strands' roughness (an imported file's groom_roughness at the root; 1 without).
    roughness: f32,
}

struct StrandVertex {
    position: vec3<f32>,
    // The ribbon's radius here when the strand's vertex_radius is 1 (else 0: the taper is drawn).
    radius: f32,
    tangent: vec3<f32>,
    _pad1: f32,
}

// A strand's look at one vertex (the guides carry one along them: an imported file's colour or roughness per control
// point), before the root-to-tip change: StrandAttr's colour, absorption and roughness there.
struct VertexLook {
    color: vec3<f32>,
    roughness: f32,
    sigma_a: vec3<f32>,
    _pad0: f32,
}

// The strand's size and its look: the colour and roughness channel every shading model reads (interpolate.wgsl fills it).
struct StrandAttr {
    radius: f32,
    // Multiplier of the shading model's roughness (1: the groom's).
    roughness: f32,
    root_uv: vec2<f32>,
    // Linear colour at the root (Kajiya-Kay, seed Marschner).
    color: vec3<f32>,
    // 1: each vertex carries its own radius (StrandVertex.radius); 0: radius tapers linearly to 0 at the tip.
    vertex_radius: u32,
    // The physical model's absorption at the root.
    sigma_a: vec3<f32>,
    // Normalized rank (slot + 0.5) / strands: the level of detail keeps the lowest (src/twin/lod.rs).
    lod_rank: f32,
    // Bounding sphere: centre, radius.
    bounds: vec4<f32>,
}

// One placement of a chunk of strands (src/gpu/types.rs StrandInstance): object to world and the level of detail there.
struct StrandInstance {
    model: mat4x4<f32>,
    scale: f32,
    lod_fraction: f32,
    lod_fade: f32,
    lod_scale: f32,
    vertex_step: u32,
    _pad0: u32,
    _pad1: u32,
    _pad2: u32,
}

struct FrameUniforms {
    view_proj: mat4x4<f32>,
    view: mat4x4<f32>,
    camera_position: vec3<f32>,
    focal_px: f32,
    light_position: vec3<f32>,
    light_intensity: f32,
    light_color: vec3<f32>,
    opacity: f32,
    scalp_color: vec3<f32>,
    tip_blend: f32,
    viewport: vec2<f32>,
    vertices: u32,
    _pad_model: u32,
    ka: f32,
    kd: f32,
    ks: f32,
    kajiya_kay_p: f32,
    alpha_r_deg: f32,
    beta_r: f32,
    beta_m: f32,
    beta_n: f32,
    sigma_a: vec3<f32>,
    alpha_deg: f32,
    eta: f32,
    min_width_px: f32,
    shadow_enabled: u32,
    shadow_layers: u32,
    light_view_proj: mat4x4<f32>,
    shadow_near: f32,
    shadow_far: f32,
    shadow_k: f32,
    shadow_step: f32,
    shadow_spacing: u32,
    shadow_layer_base: u32,
    shadow_map_size: f32,
    pcf_radius: u32,
    scalp_bias: f32,
    wboit_depth_scale: f32,
    vertex_step: u32,
    shadow_vertex_step: u32,
    shadow_optical_depth: u32,
    strand_depth: f32,
    scalp_slope_bias: f32,
    tip_start: f32,
    tip_color: vec3<f32>,
    _pad_scalp: f32,
    tip_sigma_a: vec3<f32>,
    crossing_opacity: f32,
    _pad_lod: vec2<f32>,
    occlusion: u32,
    cull: u32,
    cull_planes: array<vec4<f32>, 6>,
    // Dual scattering's table (src/twin/shading/dual.rs): DUAL_BINS bins of DUAL_PER_BIN vec4s, then (mean a_f, 1).
    dual: array<vec4<f32>, 97>,
}
