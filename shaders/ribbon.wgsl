// Ribbon stage: interpolated strand vertices (vertex pulling) + frame uniforms in, camera-facing ribbons out (shaded premultiplied RGBA, or flat for the raster floor).
// One instanced triangle-strip draw per chunk: instance = strand, vertex = 2 x drawn strand vertex + side.
// Geometry and shading inputs (group 0 and 1, RibbonOut, ribbon_vertex, shade_hair) come from ribbon_geometry.wgsl.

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
// The deep image's lists (passes/deep.rs) also keep each fragment's strand: the chunk's first strand + the instance.
struct DeepChunk {
    first_strand: u32,
    _pad0: u32,
    _pad1: u32,
    _pad2: u32,
}
@group(2) @binding(4) var<storage, read_write> fragment_strands: array<u32>;
@group(2) @binding(5) var<uniform> deep_chunk: DeepChunk;

@vertex
fn vs_ribbon(@builtin(vertex_index) vi: u32, @builtin(instance_index) strand: u32) -> RibbonOut {
    // Every vertex_step-th strand vertex from the root, and the tip (render/ribbon.rs drawn_vertices).
    let k = min((vi / 2u) * max(max(frame.vertex_step, strand_instance.vertex_step), 1u), frame.vertices - 1u);
    return ribbon_vertex(strand, k, select(-1.0, 1.0, (vi & 1u) == 1u));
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

// This fragment's opacity added to layers `frame.shadow_layer_base + j` .. + 3 (0 past the last layer): every layer
// whose end lies behind it, and the last layer always.
fn opacity_add4(rel: f32, alpha: f32, j: u32) -> vec4<f32> {
    let base = frame.shadow_layer_base + j;
    let k = vec4<u32>(base) + vec4<u32>(0u, 1u, 2u, 3u);
    let layers = vec4<u32>(frame.shadow_layers);
    let adds = (vec4<f32>(rel) < shadow_boundaries4(base)) | (k + 1u == layers);
    return select(vec4<f32>(0.0), vec4<f32>(alpha), adds & (k < layers));
}

fn opacity_fragment(in: RibbonOut) -> vec2<f32> {
    let z0 = light_linear_depth(textureLoad(peel_depth, vec2<i32>(in.clip.xy), 0));
    return vec2<f32>(in.view_depth - z0, light_opacity(frame.opacity * in.coverage));
}

// Up to 8 layers in one pass (2 targets).
@fragment
fn fs_opacity(in: RibbonOut) -> OpacityOut {
    let f = opacity_fragment(in);
    var out: OpacityOut;
    out.layers_0123 = opacity_add4(f.x, f.y, 0u);
    out.layers_4567 = opacity_add4(f.x, f.y, 4u);
    return out;
}

// Up to 4 layers (one target): half the blending of fs_opacity.
@fragment
fn fs_opacity4(in: RibbonOut) -> @location(0) vec4<f32> {
    let f = opacity_fragment(in);
    return opacity_add4(f.x, f.y, 0u);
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
    append_fragment(in);
}

// The deep image's lists: the same append, and the fragment's strand beside its node.
@fragment
fn fs_deep_list(in: RibbonOut) {
    let index = append_fragment(in);
    if (index != 0u) {
        fragment_strands[index] = deep_chunk.first_strand + in.strand;
    }
}

// The fragment appended to its pixel's list unless the scalp hides it: its node index, 0 when none was written.
fn append_fragment(in: RibbonOut) -> u32 {
    let pixel = vec2<i32>(in.clip.xy);
    if (in.clip.z >= textureLoad(peel_depth, pixel, 0)) {
        return 0u;
    }
    let alpha = frame.opacity * in.coverage;
    if (alpha <= 0.0) {
        return 0u;
    }
    let index = atomicAdd(&fragment_count, 1u) + 1u;
    if (index >= arrayLength(&fragment_nodes)) {
        return 0u;
    }
    let c = vec4<f32>(shade_hair(in) * alpha, alpha);
    let width = u32(frame.viewport.x);
    let head = u32(pixel.y) * width + u32(pixel.x);
    fragment_nodes[index].color = vec2<u32>(pack2x16float(c.xy), pack2x16float(c.zw));
    fragment_nodes[index].depth = in.clip.z;
    fragment_nodes[index].next = atomicExchange(&fragment_heads[head], index);
    return index;
}

// The raster floor: the same strips in one flat colour, no blending, no shading.
@fragment
fn fs_flat(in: RibbonOut) -> @location(0) vec4<f32> {
    return vec4<f32>(1.0, 1.0, 1.0, 1.0);
}
