// Occlusion culling: the scalp's depth + the camera's uniforms + each chunk's strands (attributes, instance) in, a
// farthest-depth pyramid and one bit per strand (1: wholly behind the scalp, the camera's hair passes skip it) out,
// with how many a chunk hid. CPU twin: src/twin/occlusion.rs (the same levels, rectangle and comparison).
// Level 0 is the farthest depth of each PYRAMID_TILE x PYRAMID_TILE tile, every level above the farthest of 2 x 2 below.

// Keep in sync with src/gpu/types.rs PyramidUniforms: the levels in use, the level this dispatch builds, the image,
// each level's (width, height, first element in the pyramid buffer, 0), and the pixels the base level reads (x0, y0,
// x1, y1, the end exclusive: where the frame's hair can land; every other pixel counts as depth 0, the nearest).
struct PyramidUniforms {
    levels: u32,
    build: u32,
    image: vec2<u32>,
    level: array<vec4<u32>, 16>,
    rect: vec4<u32>,
}

// Keep in sync with src/gpu/types.rs OcclusionChunk: the strands of the chunk this placement draws, its counter.
struct OcclusionChunk {
    strands: u32,
    counter: u32,
    _pad: vec2<u32>,
}

const PYRAMID_TILE: u32 = 4u;
const PYRAMID_MAX_TEXELS: u32 = 4u;

@group(0) @binding(0) var<uniform> frame: FrameUniforms;

// The pyramid's build (pyramid_base, pyramid_reduce).
@group(1) @binding(0) var scalp_depth: texture_depth_2d;
@group(1) @binding(1) var<storage, read_write> pyramid_out: array<f32>;
@group(1) @binding(2) var<uniform> build: PyramidUniforms;

// The strands' test (test_strands).
@group(2) @binding(0) var<storage, read> occ_attrs: array<StrandAttr>;
@group(2) @binding(1) var<storage, read> occ_instance: StrandInstance;
@group(2) @binding(2) var<storage, read_write> occ_hidden: array<u32>;
@group(2) @binding(3) var<uniform> occ_chunk: OcclusionChunk;
@group(3) @binding(0) var<storage, read> pyramid: array<f32>;
@group(3) @binding(1) var<storage, read_write> occ_counts: array<atomic<u32>>;
@group(3) @binding(2) var<uniform> levels: PyramidUniforms;

// Each level is dispatched over its texels over build.rect only, from the first of them (src/twin/occlusion.rs
// Pyramid::texels): every other texel keeps the buffer's 0.

// Level 0: the farthest scalp depth of each tile, over the pixels of build.rect.
@compute @workgroup_size(8, 8)
fn pyramid_base(@builtin(global_invocation_id) id: vec3<u32>) {
    let dst = build.level[0];
    let t = id.xy + build.rect.xy / PYRAMID_TILE;
    if (t.x >= dst.x || t.y >= dst.y) {
        return;
    }
    var far = 0.0;
    let lo = max(t * PYRAMID_TILE, build.rect.xy);
    let hi = min(t * PYRAMID_TILE + PYRAMID_TILE, min(build.rect.zw, build.image));
    for (var y = lo.y; y < hi.y; y++) {
        for (var x = lo.x; x < hi.x; x++) {
            far = max(far, textureLoad(scalp_depth, vec2<i32>(vec2<u32>(x, y)), 0));
        }
    }
    pyramid_out[dst.z + t.y * dst.x + t.x] = far;
}

// Level build.build from the one below it: the farthest of 2 x 2.
@compute @workgroup_size(8, 8)
fn pyramid_reduce(@builtin(global_invocation_id) id: vec3<u32>) {
    let src = build.level[build.build - 1u];
    let dst = build.level[build.build];
    let t = id.xy + build.rect.xy / (PYRAMID_TILE << build.build);
    if (t.x >= dst.x || t.y >= dst.y) {
        return;
    }
    var far = 0.0;
    for (var k = 0u; k < 4u; k++) {
        let s = t * 2u + vec2<u32>(k & 1u, k >> 1u);
        if (s.x < src.x && s.y < src.y) {
            far = max(far, pyramid_out[src.z + s.y * src.x + s.x]);
        }
    }
    pyramid_out[dst.z + t.y * dst.x + t.x] = far;
}

// The farthest scalp depth over a pixel rectangle (x0, y0, x1, y1 inclusive), from the lowest level whose texels over
// it are at most PYRAMID_MAX_TEXELS per side.
fn pyramid_farthest(r: vec4<u32>) -> f32 {
    var level = 0u;
    loop {
        if (level + 1u >= levels.levels) {
            break;
        }
        let span = PYRAMID_TILE << level;
        if (r.z / span - r.x / span < PYRAMID_MAX_TEXELS && r.w / span - r.y / span < PYRAMID_MAX_TEXELS) {
            break;
        }
        level++;
    }
    let span = PYRAMID_TILE << level;
    let l = levels.level[level];
    var far = 0.0;
    for (var ty = r.y / span; ty <= min(r.w / span, l.y - 1u); ty++) {
        for (var tx = r.x / span; tx <= min(r.z / span, l.x - 1u); tx++) {
            far = max(far, pyramid[l.z + ty * l.x + tx]);
        }
    }
    return far;
}

// Whether a placed bounding sphere whose ribbons are widened `widening` times lies wholly behind the scalp (false when
// it reaches the near plane or misses the image: it is drawn).
fn sphere_hidden(b: vec4<f32>, widening: f32) -> bool {
    let c = b.xyz;
    var r = b.w * max(widening, 1.0);
    r += 2.0 * (distance(c, frame.camera_position) + r) / max(frame.focal_px, 1e-30);
    let right = vec3<f32>(frame.view[0].x, frame.view[1].x, frame.view[2].x);
    let up = vec3<f32>(frame.view[0].y, frame.view[1].y, frame.view[2].y);
    let back = vec3<f32>(frame.view[0].z, frame.view[1].z, frame.view[2].z);
    let near = frame.view_proj * vec4<f32>(c + r * back, 1.0);
    if (!(near.w > 1e-6) || near.z <= 0.0) {
        return false;
    }
    let nearest = near.z / near.w;
    let size = frame.viewport;
    var lo = vec2<f32>(3.0e38);
    var hi = vec2<f32>(-3.0e38);
    for (var corner = 0u; corner < 8u; corner++) {
        let s = vec3<f32>(select(-1.0, 1.0, (corner & 1u) != 0u), select(-1.0, 1.0, (corner & 2u) != 0u), select(-1.0, 1.0, (corner & 4u) != 0u));
        let p = frame.view_proj * vec4<f32>(c + r * (s.x * right + s.y * up + s.z * back), 1.0);
        if (!(p.w > 1e-6)) {
            return false;
        }
        let px = vec2<f32>((p.x / p.w + 1.0) * 0.5 * size.x, (1.0 - p.y / p.w) * 0.5 * size.y);
        lo = min(lo, px);
        hi = max(hi, px);
    }
    let a = floor(clamp(lo - 1.0, vec2<f32>(-1.0), size));
    let z = floor(clamp(hi + 1.0, vec2<f32>(-1.0), size));
    if (hi.x != hi.x || lo.x != lo.x || z.x < 0.0 || z.y < 0.0 || a.x >= size.x || a.y >= size.y) {
        return false;
    }
    let rect = vec4<u32>(vec2<u32>(max(a, vec2<f32>(0.0))), vec2<u32>(min(z, size - 1.0)));
    return nearest > pyramid_farthest(rect);
}

// The verdicts of a workgroup's 64 strands, as two words of 32 bits (hidden, and not drawn at all).
var<workgroup> occ_bits: array<atomic<u32>, 2>;
var<workgroup> occ_undrawn: array<atomic<u32>, 2>;

// One invocation per strand: each strand the level of detail keeps and the frustum does not cull is tested; a
// workgroup gathers its 64 verdicts into two words, written whole, and counts the hidden ones. A strand the camera does
// not draw at all (thinned out or outside the view) gets its bit too, uncounted: the camera's passes after this one
// read the bit instead of testing the strand's bounds at every vertex (lod.wgsl camera_exponent).
@compute @workgroup_size(64)
fn test_strands(@builtin(global_invocation_id) id: vec3<u32>, @builtin(local_invocation_index) li: u32, @builtin(num_workgroups) groups: vec3<u32>) {
    let s = id.x + id.y * groups.x * 64u;
    let b = li & 31u;
    let half = li >> 5u;
    if (li < 2u) {
        atomicStore(&occ_bits[li], 0u);
        atomicStore(&occ_undrawn[li], 0u);
    }
    workgroupBarrier();
    if (s < occ_chunk.strands) {
        let inst = occ_instance;
        let attr = occ_attrs[s];
        let e = strand_exponent(attr, inst);
        if (e <= 0.0) {
            atomicOr(&occ_undrawn[half], 1u << b);
        } else if (sphere_hidden(instance_bounds(inst, attr.bounds), e)) {
            atomicOr(&occ_bits[half], 1u << b);
        }
    }
    workgroupBarrier();
    let w = s >> 5u;
    if (b == 0u && w < (occ_chunk.strands + 31u) / 32u) {
        let bits = atomicLoad(&occ_bits[half]);
        occ_hidden[w] = bits | atomicLoad(&occ_undrawn[half]);
        if (bits != 0u) {
            atomicAdd(&occ_counts[occ_chunk.counter], countOneBits(bits));
        }
    }
}
