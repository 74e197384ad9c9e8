// Ribbon stage: interpolated strand vertices (vertex pulling) + frame uniforms in, camera-facing ribbons out (shaded premultiplied RGBA, or flat for the raster floor).
// One instanced triangle-strip draw per chunk: instance = strand, vertex = 2 x drawn strand vertex + side.
// Strands narrower than min_width_px are widened to it and their alpha scaled by true coverage (TressFX, vkhr).

@group(0) @binding(0) var<uniform> frame: FrameUniforms;
@group(1) @binding(0) var<storage, read> strand_vertices: array<StrandVertex>;
@group(1) @binding(1) var<storage, read> strand_attrs: array<StrandAttr>;
@group(1) @binding(2) var<storage, read> strand_transmittance: array<f32>;
@group(1) @binding(3) var<storage, read> strand_colors: array<vec4<f32>>;
@group(2) @binding(0) var peel_depth: texture_depth_2d;

// Exact reference, pass 1: every hair fragment in front of the scalp appended to its pixel's list.
struct FragmentNode {
    color: vec2<u32>,
    depth: f32,
    next: u32,
}
@group(2) @binding(1) var<storage, read_write> fragment_heads: array<atomic<u32>>;
@group(2) @binding(2) var<storage, read_write> fragment_nodes: array<FragmentNode>;
@group(2) @binding(3) var<storage, read_write> fragment_count: atomic<u32>;

struct RibbonOut {
    // Invariant: the peel depth pass and the shade-at-equal-depth pass must compute bit-identical depths.
    @builtin(position) @invariant clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) tangent: vec3<f32>,
    @location(2) side: f32,
    @location(3) coverage: f32,
    @location(4) @interpolate(flat) strand: u32,
    @location(5) view_depth: f32,
    @location(6) transmittance: f32,
    // shading.rate = vertex: the shade_strands stage's radiance, interpolated along the strand.
    @location(7) color: vec3<f32>,
}

@vertex
fn vs_ribbon(@builtin(vertex_index) vi: u32, @builtin(instance_index) strand: u32) -> RibbonOut {
    let v = frame.vertices;
    // Every vertex_step-th strand vertex from the root, and the tip (render/ribbon.rs drawn_vertices).
    let k = min((vi / 2u) * max(frame.vertex_step, 1u), v - 1u);
    let side = select(-1.0, 1.0, (vi & 1u) == 1u);
    let sv = strand_vertices[strand * v + k];
    let attr = strand_attrs[strand];
    let u = f32(k) / f32(v - 1u);
    let radius = attr.radius * (1.0 - u);
    let to_camera = frame.camera_position - sv.position;
    let view_dir = to_camera * inverseSqrt(max(dot(to_camera, to_camera), 1e-30));
    var across = cross(sv.tangent, view_dir);
    let across_len2 = dot(across, across);
    across = select(shading_perpendicular(view_dir), across * inverseSqrt(max(across_len2, 1e-30)), across_len2 > 1e-12);
    let depth = max(-(frame.view * vec4<f32>(sv.position, 1.0)).z, 1e-7);
    let width_px = 2.0 * radius * frame.focal_px / depth;
    let drawn_px = max(width_px, frame.min_width_px);
    var out: RibbonOut;
    let world = sv.position + across * (side * 0.5 * drawn_px * depth / frame.focal_px);
    out.clip = frame.view_proj * vec4<f32>(world, 1.0);
    out.world = world;
    out.tangent = sv.tangent;
    out.side = side;
    out.coverage = clamp(width_px / max(drawn_px, 1e-30), 0.0, 1.0);
    out.strand = strand;
    out.view_depth = -(frame.view * vec4<f32>(world, 1.0)).z;
    if (frame.shadow_enabled != 0u) {
        let span = transmittance_span(k, v);
        out.transmittance = mix(strand_transmittance[strand * v + span.lo], strand_transmittance[strand * v + span.hi], span.t);
    } else {
        out.transmittance = 1.0;
    }
    if (SHADING_RATE == 1u) {
        out.color = strand_colors[strand * v + k].xyz;
    }
    return out;
}

// Linear radiance of a hair fragment (before opacity): the vertex stage's colour, or the model evaluated here.
fn shade_hair(in: RibbonOut) -> vec3<f32> {
    if (SHADING_RATE == 1u) {
        return in.color;
    }
    return shade_point(in.world, in.tangent, in.side, strand_attrs[in.strand].variation, in.transmittance);
}

// Premultiplied shaded hair (alpha = opacity x coverage).
@fragment
fn fs_shaded(in: RibbonOut) -> @location(0) vec4<f32> {
    let alpha = frame.opacity * in.coverage;
    return vec4<f32>(shade_hair(in) * alpha, alpha);
}

// Opaque hair: nearest fragment wins, no blending.
@fragment
fn fs_opaque(in: RibbonOut) -> @location(0) vec4<f32> {
    return vec4<f32>(shade_hair(in), 1.0);
}

// Depth peeling, one pass per layer: the nearest fragment behind the previous layer, shaded.
// Fragments at or in front of the previous layer are discarded (the ancestor wrote depth 1.0
// instead, which defeats early depth rejection). Depth test Less with writes and no blending
// leave each pixel holding its nearest surviving fragment's colour.
@fragment
fn fs_peel(in: RibbonOut) -> @location(0) vec4<f32> {
    let previous = textureLoad(peel_depth, vec2<i32>(in.clip.xy), 0);
    if (in.clip.z <= previous) {
        discard;
    }
    let alpha = frame.opacity * in.coverage;
    return vec4<f32>(shade_hair(in) * alpha, alpha);
}

// Depth peeling, the first layer: nothing is in front of it, so no test against a previous
// layer and no discard, which keeps early depth rejection (the nearest fragment wins).
@fragment
fn fs_peel_first(in: RibbonOut) -> @location(0) vec4<f32> {
    let alpha = frame.opacity * in.coverage;
    return vec4<f32>(shade_hair(in) * alpha, alpha);
}

// Deep opacity maps, opacity pass (drawn from the light, additive): each fragment adds its
// opacity to every layer whose end lies behind it, so layer k holds the opacity in front of
// its boundary (the last layer holds everything). `peel_depth` is bound to the hair's Z0.
struct OpacityOut {
    @location(0) layers_0123: vec4<f32>,
    @location(1) layers_4567: vec4<f32>,
}

// This fragment's opacity added to layer `frame.shadow_layer_base + j` (0 past the last layer).
fn opacity_add(rel: f32, alpha: f32, j: u32) -> f32 {
    let k = frame.shadow_layer_base + j;
    if (k >= frame.shadow_layers) {
        return 0.0;
    }
    return select(0.0, alpha, rel < shadow_boundary(k) || k + 1u == frame.shadow_layers);
}

fn opacity_fragment(in: RibbonOut) -> vec2<f32> {
    let z0 = light_linear_depth(textureLoad(peel_depth, vec2<i32>(in.clip.xy), 0));
    return vec2<f32>(in.view_depth - z0, frame.opacity * in.coverage);
}

// Up to 8 layers in one pass (2 targets).
@fragment
fn fs_opacity(in: RibbonOut) -> OpacityOut {
    let f = opacity_fragment(in);
    var out: OpacityOut;
    out.layers_0123 = vec4<f32>(opacity_add(f.x, f.y, 0u), opacity_add(f.x, f.y, 1u), opacity_add(f.x, f.y, 2u), opacity_add(f.x, f.y, 3u));
    out.layers_4567 = vec4<f32>(opacity_add(f.x, f.y, 4u), opacity_add(f.x, f.y, 5u), opacity_add(f.x, f.y, 6u), opacity_add(f.x, f.y, 7u));
    return out;
}

// Up to 4 layers (one target): half the blending of fs_opacity.
@fragment
fn fs_opacity4(in: RibbonOut) -> @location(0) vec4<f32> {
    let f = opacity_fragment(in);
    return vec4<f32>(opacity_add(f.x, f.y, 0u), opacity_add(f.x, f.y, 1u), opacity_add(f.x, f.y, 2u), opacity_add(f.x, f.y, 3u));
}

// The `shadow` layer: transmittance from the light at the nearest hair fragment.
@fragment
fn fs_shadow_out(in: RibbonOut) -> @location(0) vec4<f32> {
    let t = shadow_lookup(in.world);
    return vec4<f32>(t, t, t, 1.0);
}

// Weighted blended OIT (McGuire and Bavoil 2013, eq. 10 with depth relative to the orbit
// distance so the weight does not depend on the scene's scale): accumulate w x premultiplied
// colour and w x alpha additively; revealage multiplies by (1 - alpha).
struct WeightedOut {
    @location(0) accum: vec4<f32>,
    @location(1) revealage: vec4<f32>,
}

@fragment
fn fs_weighted(in: RibbonOut) -> WeightedOut {
    let alpha = frame.opacity * in.coverage;
    let z = in.view_depth / max(frame.wboit_depth_scale, 1e-30);
    let w = alpha * clamp(0.03 / (1e-5 + pow(z, 4.0)), 1e-2, 3e3);
    var out: WeightedOut;
    out.accum = vec4<f32>(shade_hair(in) * alpha, alpha) * w;
    out.revealage = vec4<f32>(alpha);
    return out;
}

// Exact reference, pass 1 (no colour target): append the shaded premultiplied fragment to
// its pixel's list. The scalp test is done here (peel_depth holds the scalp depth), since a
// late depth test would not undo the append. Node 0 is the list end; overflow is counted.
@fragment
fn fs_fragment_list(in: RibbonOut) {
    let pixel = vec2<i32>(in.clip.xy);
    if (in.clip.z >= textureLoad(peel_depth, pixel, 0)) {
        return;
    }
    let alpha = frame.opacity * in.coverage;
    if (alpha <= 0.0) {
        return;
    }
    let index = atomicAdd(&fragment_count, 1u) + 1u;
    if (index >= arrayLength(&fragment_nodes)) {
        return;
    }
    let c = vec4<f32>(shade_hair(in) * alpha, alpha);
    let width = u32(frame.viewport.x);
    let head = u32(pixel.y) * width + u32(pixel.x);
    fragment_nodes[index].color = vec2<u32>(pack2x16float(c.xy), pack2x16float(c.zw));
    fragment_nodes[index].depth = in.clip.z;
    fragment_nodes[index].next = atomicExchange(&fragment_heads[head], index);
}

// The raster floor: the same strips in one flat colour, no blending, no shading.
@fragment
fn fs_flat(in: RibbonOut) -> @location(0) vec4<f32> {
    return vec4<f32>(1.0, 1.0, 1.0, 1.0);
}
