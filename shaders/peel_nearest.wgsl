// Depth peeling by nearest-k selection in compute (transparency.peel_by = nearest): the ribbons of one strand chunk, the scalp depth and
// frame uniforms in; every pixel's k nearest hair fragments in front of the scalp (select), then those fragments shaded into k
// premultiplied layers and the nearest depth (resolve) out. The same layers depth peeling gives, in two passes instead of k.
//
// The ribbons are ribbon_geometry.wgsl's, rasterized here the way the raster passes do: corners snapped to 1/256 pixel, pixel
// centres tested with exact 64-bit edge functions and the top-left rule, depth interpolated linearly in screen space,
// attributes perspective-correctly. A fragment is the key (depth bits << 32 | segment id); each pixel keeps its k smallest
// keys with a cascade of 64-bit atomics (a slot only ever improves; what it displaces moves on to the next slot), so the
// result is exact whatever order the invocations run in. Slots hold the keys inverted (!key, atomicMax), so a cleared
// (zero) slot is empty.

struct PeelParams {
    // Layers kept per pixel (k).
    layers: u32,
    // Global segment id of this chunk's first segment (chunks' ids follow on).
    first_segment: u32,
    // Segments per strand (drawn ribbon vertices - 1).
    segments: u32,
    // Strands in this chunk.
    strands: u32,
}

@group(2) @binding(0) var scalp_depth: texture_depth_2d;
@group(2) @binding(1) var<storage, read_write> slots: array<atomic<u64>>;
@group(2) @binding(2) var layers_out: texture_storage_2d_array<rgba16float, write>;
@group(2) @binding(3) var depth_out: texture_storage_2d<r32float, write>;
@group(2) @binding(4) var<storage, read_write> occupied: array<atomic<u32>>;
@group(2) @binding(5) var<uniform> peel: PeelParams;

// A slot nothing has reached (slots are cleared to zero and hold inverted keys).
const EMPTY: u64 = 0lu;
// Sub-pixel precision of the snapped corners (lavapipe and most GPUs use 8 bits).
const SUBPIXEL: f32 = 256.0;

// A ribbon corner in window space: fixed-point x, y (1/256 px, y down), NDC depth, 1/w.
struct Corner {
    p: vec2<i32>,
    z: f32,
    inv_w: f32,
}

fn window_corner(clip: vec4<f32>) -> Corner {
    let inv_w = 1.0 / clip.w;
    let ndc = clip.xyz * inv_w;
    let x = (ndc.x * 0.5 + 0.5) * frame.viewport.x;
    let y = (0.5 - ndc.y * 0.5) * frame.viewport.y;
    // Far outside the window a corner only needs to stay on its side: clamp before converting (no i32 overflow).
    let limit = 4.0e6;
    return Corner(vec2<i32>(round(clamp(vec2<f32>(x, y) * SUBPIXEL, vec2<f32>(-limit), vec2<f32>(limit)))), ndc.z, inv_w);
}

// Twice the signed area of (a, b, p), exact.
fn edge(a: vec2<i32>, b: vec2<i32>, p: vec2<i32>) -> i64 {
    return i64(b.x - a.x) * i64(p.y - a.y) - i64(b.y - a.y) * i64(p.x - a.x);
}

// Top-left rule for edge a -> b of a triangle with positive edge() area (y down): a top edge runs right, a left edge runs up.
fn owns_boundary(a: vec2<i32>, b: vec2<i32>) -> bool {
    let d = b - a;
    return (d.y == 0 && d.x > 0) || d.y < 0;
}

// Barycentric weights of pixel centre `p` in triangle (a, b, c), or negative x when p is not covered.
fn cover(a: vec2<i32>, b: vec2<i32>, c: vec2<i32>, p: vec2<i32>) -> vec3<f32> {
    var area = edge(a, b, c);
    if (area == 0li) {
        return vec3<f32>(-1.0);
    }
    var b2 = b;
    var c2 = c;
    var flip = false;
    if (area < 0li) {
        b2 = c;
        c2 = b;
        area = -area;
        flip = true;
    }
    let w0 = edge(b2, c2, p);
    let w1 = edge(c2, a, p);
    let w2 = edge(a, b2, p);
    let in0 = w0 > 0li || (w0 == 0li && owns_boundary(b2, c2));
    let in1 = w1 > 0li || (w1 == 0li && owns_boundary(c2, a));
    let in2 = w2 > 0li || (w2 == 0li && owns_boundary(a, b2));
    if (!(in0 && in1 && in2)) {
        return vec3<f32>(-1.0);
    }
    let inv = 1.0 / f32(area);
    let l = vec3<f32>(f32(w0) * inv, f32(w1) * inv, f32(w2) * inv);
    // Weights in the caller's (a, b, c) order.
    return select(l, l.xzy, flip);
}

fn pixel_centre(x: u32, y: u32) -> vec2<i32> {
    return vec2<i32>(i32(x) * 256 + 128, i32(y) * 256 + 128);
}

// Strand and first drawn vertex of a chunk-local segment; the segment runs to the next drawn vertex.
struct Segment {
    strand: u32,
    k0: u32,
    k1: u32,
}

fn segment_of(local: u32) -> Segment {
    let step = max(frame.vertex_step, 1u);
    let j = local % peel.segments;
    return Segment(local / peel.segments, min(j * step, frame.vertices - 1u), min((j + 1u) * step, frame.vertices - 1u));
}

// The ribbon quad of a segment as the raster passes draw it: a strip (k0 -, k0 +, k1 -, k1 +), triangles (0, 1, 2) and (1, 2, 3).
struct Quad {
    v: array<RibbonOut, 4>,
    c: array<Corner, 4>,
}

fn quad_of(s: Segment) -> Quad {
    var q: Quad;
    q.v[0] = ribbon_vertex(s.strand, s.k0, -1.0);
    q.v[1] = ribbon_vertex(s.strand, s.k0, 1.0);
    q.v[2] = ribbon_vertex(s.strand, s.k1, -1.0);
    q.v[3] = ribbon_vertex(s.strand, s.k1, 1.0);
    for (var i = 0u; i < 4u; i++) {
        q.c[i] = window_corner(q.v[i].clip);
    }
    return q;
}

// Which triangle of the quad covers p (0 or 1, -1: neither) and its weights on corners (first, first+1, first+2).
struct Hit {
    first: i32,
    l: vec3<f32>,
}

fn hit(q: Quad, p: vec2<i32>) -> Hit {
    let l0 = cover(q.c[0].p, q.c[1].p, q.c[2].p, p);
    if (l0.x >= 0.0) {
        return Hit(0, l0);
    }
    let l1 = cover(q.c[1].p, q.c[2].p, q.c[3].p, p);
    if (l1.x >= 0.0) {
        return Hit(1, l1);
    }
    return Hit(-1, vec3<f32>(0.0));
}

fn hit_depth(q: Quad, h: Hit) -> f32 {
    let i = u32(h.first);
    return h.l.x * q.c[i].z + h.l.y * q.c[i + 1u].z + h.l.z * q.c[i + 2u].z;
}

// Keep key among a pixel's k smallest: the inverted key atomicMax'd down the slots, carrying whatever each slot gives up.
fn insert(base: u32, key: u64) {
    var v = ~key;
    let k = peel.layers;
    if (v <= atomicLoad(&slots[base + k - 1u])) {
        return;
    }
    for (var i = 0u; i < k; i++) {
        let old = atomicMax(&slots[base + i], v);
        if (old == EMPTY) {
            return;
        }
        v = min(old, v);
    }
}

// Pass 1: one invocation per ribbon segment; every pixel centre its quad covers, in front of the scalp, offered to the pixel's slots.
@compute @workgroup_size(64)
fn select_nearest(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let local = id.x + id.y * groups.x * 64u;
    if (local >= peel.strands * peel.segments) {
        return;
    }
    let q = quad_of(segment_of(local));
    for (var i = 0u; i < 4u; i++) {
        // Behind the eye: the raster passes would clip; such a segment is dropped (hair this close to the camera is not framed).
        if (q.v[i].clip.w <= 1e-6) {
            return;
        }
    }
    let lo = min(min(q.c[0].p, q.c[1].p), min(q.c[2].p, q.c[3].p));
    let hi = max(max(q.c[0].p, q.c[1].p), max(q.c[2].p, q.c[3].p));
    let size = vec2<i32>(frame.viewport);
    // Pixels whose centres (256 i + 128) lie in the bounds.
    let first = max((lo - vec2<i32>(128) + vec2<i32>(255)) >> vec2<u32>(8u), vec2<i32>(0));
    let last = min((hi - vec2<i32>(128)) >> vec2<u32>(8u), size - vec2<i32>(1));
    let key_id = u64(peel.first_segment + local);
    for (var y = first.y; y <= last.y; y++) {
        for (var x = first.x; x <= last.x; x++) {
            let h = hit(q, pixel_centre(u32(x), u32(y)));
            if (h.first < 0) {
                continue;
            }
            let z = hit_depth(q, h);
            // Depth clipping, and the scalp bounds every layer (its depth test is Less).
            if (z < 0.0 || z > 1.0 || z >= textureLoad(scalp_depth, vec2<i32>(x, y), 0)) {
                continue;
            }
            let pixel = u32(y) * u32(size.x) + u32(x);
            insert(pixel * peel.layers, (u64(bitcast<u32>(z)) << 32u) | key_id);
        }
    }
}

// Perspective-correct interpolation of a hit's corner attributes (what the raster passes hand their fragment stage).
fn fragment_of(q: Quad, h: Hit) -> RibbonOut {
    let i = u32(h.first);
    let w = h.l * vec3<f32>(q.c[i].inv_w, q.c[i + 1u].inv_w, q.c[i + 2u].inv_w);
    let p = w / max(w.x + w.y + w.z, 1e-30);
    let a = q.v[i];
    let b = q.v[i + 1u];
    let c = q.v[i + 2u];
    var out = a;
    out.world = p.x * a.world + p.y * b.world + p.z * c.world;
    out.tangent = p.x * a.tangent + p.y * b.tangent + p.z * c.tangent;
    out.side = p.x * a.side + p.y * b.side + p.z * c.side;
    out.coverage = p.x * a.coverage + p.y * b.coverage + p.z * c.coverage;
    out.view_depth = p.x * a.view_depth + p.y * b.view_depth + p.z * c.view_depth;
    out.transmittance = p.x * a.transmittance + p.y * b.transmittance + p.z * c.transmittance;
    out.color = p.x * a.color + p.y * b.color + p.z * c.color;
    return out;
}

// Pass 2: one invocation per pixel (per chunk): each kept fragment of this chunk shaded into its layer; the first chunk also
// clears the empty slots' layers and writes the nearest depth where no hair is (the scalp's).
@compute @workgroup_size(8, 8)
fn resolve_nearest(@builtin(global_invocation_id) id: vec3<u32>) {
    let size = vec2<u32>(frame.viewport);
    if (id.x >= size.x || id.y >= size.y) {
        return;
    }
    let base = (id.y * size.x + id.x) * peel.layers;
    let first_chunk = peel.first_segment == 0u;
    let chunk_end = peel.first_segment + peel.strands * peel.segments;
    for (var i = 0u; i < peel.layers; i++) {
        let stored = atomicLoad(&slots[base + i]);
        let key = ~stored;
        if (stored == EMPTY) {
            if (first_chunk) {
                textureStore(layers_out, id.xy, i, vec4<f32>(0.0));
                if (i == 0u) {
                    textureStore(depth_out, id.xy, vec4<f32>(textureLoad(scalp_depth, id.xy, 0), 0.0, 0.0, 0.0));
                }
            }
            continue;
        }
        let segment = u32(key & 0xFFFFFFFFlu);
        if (segment < peel.first_segment || segment >= chunk_end) {
            continue;
        }
        let q = quad_of(segment_of(segment - peel.first_segment));
        let h = hit(q, pixel_centre(id.x, id.y));
        if (h.first < 0) {
            // Cannot happen (the same exact test as select); leave the layer transparent rather than guess.
            textureStore(layers_out, id.xy, i, vec4<f32>(0.0));
            continue;
        }
        let f = fragment_of(q, h);
        let alpha = frame.opacity * f.coverage;
        textureStore(layers_out, id.xy, i, vec4<f32>(shade_hair(f) * alpha, alpha));
        if (i == 0u) {
            textureStore(depth_out, id.xy, vec4<f32>(bitcast<f32>(u32(key >> 32u)), 0.0, 0.0, 0.0));
        }
        // Marked once per layer, not once per pixel (one address shared by every invocation).
        if (atomicLoad(&occupied[i]) == 0u) {
            atomicMax(&occupied[i], 1u);
        }
    }
}
