// Compute rasterization of hair ribbons: the ribbons of one strand chunk (ribbon_geometry.wgsl), frame uniforms (the camera's or
// the light's) and, for peeling, the scalp depth in. Out, by entry point:
//   expand_nearest   both ribbon corners of every drawn vertex in window space, once per pass that follows;
//   raster_segments  every pixel centre each ribbon segment covers, offered to RASTER_TARGET:
//                      0 peeling (transparency.raster = compute): each pixel's k nearest fragments in front of the scalp,
//                      1 the light's Z0: each texel's nearest depth,
//                      2 deep opacity: each fragment's opacity added to the first layer whose end lies behind it;
//   init_nearest     (peeling) every pixel's slots set to its scalp sentinel and its nearest depth to the scalp's, before raster_segments;
//   tile_nearest     (peeling) the list of 8x8 tiles that hold kept fragments;
//   resolve_nearest  the kept fragments shaded into k premultiplied layers and the nearest depth (listed tiles only);
//   fs_z0 / fs_opacity4 / fs_opacity8  full-screen copies of the light's buffers into the map textures the lookups read.
// The same layers and maps the raster passes give: on lavapipe a raster pass pays about 0.27 us of single-threaded triangle
// setup per triangle, and these passes run on every core.
//
// Ribbons are rasterized the way the raster passes do: corners snapped to 1/256 pixel, pixel centres tested with exact
// integer edge functions and the top-left rule, depth interpolated linearly in window space, attributes perspective-correctly.
// A peeled fragment is the key (depth bits << 32 | fragment id); each pixel keeps its k smallest keys with a cascade of
// 64-bit atomics (a slot only ever improves; what it displaces moves on to the next slot), so the result is exact whatever
// order the invocations run in. Slots hold the keys inverted (!key, atomicMax) and start as the pixel's scalp sentinel.

// 0 peel, 1 light Z0, 2 deep opacity (see above).
override RASTER_TARGET: u32 = 0u;

struct PeelParams {
    // Layers kept per pixel (k), or deep opacity layers.
    layers: u32,
    // Global segment id of this chunk's first segment (chunks' ids follow on).
    first_segment: u32,
    // Segments per strand (drawn ribbon vertices - 1).
    segments: u32,
    // Strands in this chunk.
    strands: u32,
    // Deep opacity layers per opacity binding (the maps are split over up to four, each within the device's binding limit).
    layers_per_binding: u32,
    // 1: resolve runs only over the tiles tile_nearest listed (an indirect dispatch); 0: over every tile.
    tiles_listed: u32,
    // Floats per row of depth_out (the width rounded up to 64).
    depth_pitch: u32,
    // A chunk's own rectangle of tiles (its placement's bounds on screen): resolve's grid starts at this tile (x low
    // 16 bits, y high).
    tile_origin: u32,
    // The tiles any hair can land in (x0, y0, x1, y1, the end exclusive): init_nearest sets the slots and tile_nearest
    // visits only these (render/plan.rs hair_rect; the peel's CPU read-back takes every slot outside as empty).
    hair_tiles: vec4<u32>,
}

@group(2) @binding(0) var scalp_depth: texture_depth_2d;
@group(2) @binding(1) var<storage, read_write> slots: array<atomic<u64>>;
// Layer i of pixel (x, y) at i x width x height + y x width + x: premultiplied RGBA as four halves (pack2x16float).
@group(2) @binding(2) var<storage, read_write> layers_out: array<vec2<u32>>;
// Each pixel's nearest depth (the scalp's where no hair is), rows of depth_pitch floats: a buffer, not a storage texture
// (on lavapipe a storage-texture store costs several times a buffer store); copied into the depth texture after resolve.
@group(2) @binding(3) var<storage, read_write> depth_out: array<f32>;
@group(2) @binding(4) var<storage, read_write> occupied: array<atomic<u32>>;
@group(2) @binding(5) var<uniform> peel: PeelParams;
// Both window corners of every drawn vertex of the chunk (expand writes them once; select and resolve read them).
@group(2) @binding(6) var<storage, read_write> window_vertices: array<WindowVertex>;
// The light's maps while they are drawn: Z0 as inverted depth bits (0: nothing), and what layer k of texel t receives, in
// units of 1 / OPACITY_UNIT, in binding 8 + k / layers_per_binding at (k % layers_per_binding) x texels + t.
@group(2) @binding(7) var<storage, read_write> light_z0: array<atomic<u32>>;
@group(2) @binding(8) var<storage, read_write> light_opacity_0: array<atomic<u32>>;
@group(2) @binding(9) var<storage, read_write> light_opacity_1: array<atomic<u32>>;
@group(2) @binding(10) var<storage, read_write> light_opacity_2: array<atomic<u32>>;
@group(2) @binding(11) var<storage, read_write> light_opacity_3: array<atomic<u32>>;

// Opacity bindings in use (1..4, the light pass's split): with one, the switch over bindings is compiled out.
override OPACITY_SPLIT: u32 = 4u;

fn opacity_add(layer: u32, texel: u32, units: u32) {
    let lpb = max(peel.layers_per_binding, 1u);
    let i = (layer % lpb) * u32(frame.viewport.x) * u32(frame.viewport.y) + texel;
    if (OPACITY_SPLIT == 1u) {
        atomicAdd(&light_opacity_0[i], units);
        return;
    }
    switch (layer / lpb) {
        case 0u: { atomicAdd(&light_opacity_0[i], units); }
        case 1u: { atomicAdd(&light_opacity_1[i], units); }
        case 2u: { atomicAdd(&light_opacity_2[i], units); }
        default: { atomicAdd(&light_opacity_3[i], units); }
    }
}

fn opacity_load(layer: u32, texel: u32) -> u32 {
    let lpb = max(peel.layers_per_binding, 1u);
    let i = (layer % lpb) * u32(frame.viewport.x) * u32(frame.viewport.y) + texel;
    if (OPACITY_SPLIT == 1u) {
        return atomicLoad(&light_opacity_0[i]);
    }
    switch (layer / lpb) {
        case 0u: { return atomicLoad(&light_opacity_0[i]); }
        case 1u: { return atomicLoad(&light_opacity_1[i]); }
        case 2u: { return atomicLoad(&light_opacity_2[i]); }
        default: { return atomicLoad(&light_opacity_3[i]); }
    }
}

// 1/4096 per unit: a texel overflows only past a million fragments of full opacity.
// The 8x8 tiles that hold kept fragments (tile_nearest lists them; resolve runs only on those: lavapipe executes every
// instruction for every invocation it runs, so pixels without hair cost as much as pixels with it), and their count, which is
// the x of resolve's indirect dispatch ([count, 1, 1]).
@group(2) @binding(12) var<storage, read_write> tile_list: array<u32>;
@group(2) @binding(13) var<storage, read_write> tile_count: array<atomic<u32>>;
var<workgroup> tile_has_hair: atomic<u32>;

const OPACITY_UNIT: f32 = 4096.0;

// Pixels per side of a resolve tile (compute_raster.rs `TILE`, checked by a test).
const TILE: u32 = 8u;

struct WindowVertex {
    // Fixed-point window positions of the - and + corners.
    minus: vec2<i32>,
    plus: vec2<i32>,
    // NDC depth and 1/w of the - and + corners.
    z: vec2<f32>,
    inv_w: vec2<f32>,
    // The ribbon's coverage at this vertex (ribbon_vertex: true width over drawn width).
    coverage: f32,
    // 1 when a corner is behind the eye (w <= 1e-6).
    clipped: u32,
    _pad: vec2<u32>,
}

// Slots start as the pixel's scalp sentinel: the key (scalp depth bits << 32 | 0), inverted. Fragment ids start at 1, so a
// fragment at or behind the scalp never gets in (the scalp's depth test is Less), and a slot whose id is 0 is empty.
fn is_sentinel(key: u64) -> bool {
    return u32(key & 0xFFFFFFFFlu) == 0u;
}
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

// Top-left rule for edge a -> b of a triangle with positive area (y down): a top edge runs right, a left edge runs up.
fn owns_boundary(a: vec2<i32>, b: vec2<i32>) -> bool {
    let d = b - a;
    return (d.y == 0 && d.x > 0) || d.y < 0;
}

// A triangle set up for exact coverage tests: edge functions over its corners' fixed-point coordinates relative to the first
// one, shifted right by `shift` bits so that every product fits 32 bits. The shift is 0 (exact to the raster passes' 1/256 px)
// for triangles under about 60 px a side; only larger ones give up sub-pixel bits.
//
// Select and resolve run the same setup and test, so they agree on every pixel. There is no 64-bit path on purpose: lavapipe
// runs 8 invocations in SIMD lanes under a mask and executes a branch whenever any lane takes it, so a rare path costs every
// lane of its group.
struct Tri {
    origin: vec2<i32>,
    shift: u32,
    // E_i(q) = a_i q.x + b_i q.y + c_i for the edges opposite corners 0, 1, 2 (after the winding is made positive).
    a: vec3<i32>,
    b: vec3<i32>,
    c: vec3<i32>,
    // 0 where the top-left rule gives the triangle the edge, -1 where it does not (covered iff every E + bias >= 0).
    bias: vec3<i32>,
    // Twice the area (0: degenerate, covers nothing).
    area: i32,
    // Corners 1 and 2 were swapped to make the winding positive.
    flipped: bool,
    // Depth plane over shifted coordinates.
    z0: f32,
    dz: vec2<f32>,
}

fn setup(p0: vec2<i32>, p1: vec2<i32>, p2: vec2<i32>, z0: f32, z1: f32, z2: f32) -> Tri {
    var t: Tri;
    let ext = max(max(max(p0, p1), p2) - min(min(p0, p1), p2), vec2<i32>(0));
    // Shifted coordinates of pixel centres near the triangle (a pixel of margin around its span) stay under 2^14.
    t.shift = u32(max(i32(32u - countLeadingZeros(u32(max(ext.x, ext.y) + 1024))) - 14, 0));
    t.origin = p0;
    let s = vec2<u32>(t.shift);
    var q1 = (p1 - p0) >> s;
    var q2 = (p2 - p0) >> s;
    var y1 = z1;
    var y2 = z2;
    let area = q1.x * q2.y - q1.y * q2.x;
    t.flipped = area < 0;
    if (t.flipped) {
        let q = q1;
        q1 = q2;
        q2 = q;
        y1 = z2;
        y2 = z1;
    }
    t.area = abs(area);
    // Edge f -> g: E(q) = (g.x - f.x)(q.y - f.y) - (g.y - f.y)(q.x - f.x).
    let q0 = vec2<i32>(0);
    let d0 = q2 - q1;
    let d1 = q0 - q2;
    let d2 = q1 - q0;
    t.a = -vec3<i32>(d0.y, d1.y, d2.y);
    t.b = vec3<i32>(d0.x, d1.x, d2.x);
    t.c = vec3<i32>(d0.y * q1.x - d0.x * q1.y, d1.y * q2.x - d1.x * q2.y, 0);
    t.bias = vec3<i32>(select(-1, 0, owns_boundary(q1, q2)), select(-1, 0, owns_boundary(q2, q0)), select(-1, 0, owns_boundary(q0, q1)));
    let inv = 1.0 / f32(max(t.area, 1));
    let f1 = vec2<f32>(q1);
    let f2 = vec2<f32>(q2);
    t.z0 = z0;
    t.dz = vec2<f32>((y1 - z0) * f2.y - (y2 - z0) * f1.y, (y2 - z0) * f1.x - (y1 - z0) * f2.x) * inv;
    return t;
}

// Pixel centre p (fixed point) in a triangle's shifted coordinates.
fn tri_q(t: Tri, p: vec2<i32>) -> vec2<i32> {
    return (p - t.origin) >> vec2<u32>(t.shift);
}

fn tri_edges(t: Tri, q: vec2<i32>) -> vec3<i32> {
    return t.a * q.x + t.b * q.y + t.c;
}

fn tri_covers(t: Tri, e: vec3<i32>) -> bool {
    let b = e + t.bias;
    return t.area > 0 && (b.x | b.y | b.z) >= 0;
}

fn tri_depth(t: Tri, q: vec2<i32>) -> f32 {
    return t.z0 + dot(t.dz, vec2<f32>(q));
}

// Window-space barycentric weights of a covered point, in the order the corners were given to setup.
fn tri_weights(t: Tri, e: vec3<i32>) -> vec3<f32> {
    let l = vec3<f32>(e) / f32(max(t.area, 1));
    return select(l, l.xzy, t.flipped);
}

fn pixel_centre(x: i32, y: i32) -> vec2<i32> {
    return vec2<i32>(x * 256 + 128, y * 256 + 128);
}

// Strand and drawn vertices of a chunk-local segment.
struct Segment {
    strand: u32,
    k0: u32,
    k1: u32,
    // Index of its first drawn vertex in window_vertices.
    first: u32,
}

fn segment_of(local: u32) -> Segment {
    let step = max(max(frame.vertex_step, strand_instance.vertex_step), 1u);
    let j = local % peel.segments;
    let strand = local / peel.segments;
    return Segment(strand, min(j * step, frame.vertices - 1u), min((j + 1u) * step, frame.vertices - 1u), strand * (peel.segments + 1u) + j);
}

fn corner_minus(w: WindowVertex) -> Corner {
    return Corner(w.minus, w.z.x, w.inv_w.x);
}

fn corner_plus(w: WindowVertex) -> Corner {
    return Corner(w.plus, w.z.y, w.inv_w.y);
}

// One invocation per drawn strand vertex: its two ribbon corners in window space, once for select and resolve.
@compute @workgroup_size(64)
fn expand_nearest(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let i = id.x + id.y * groups.x * 64u;
    let drawn = peel.segments + 1u;
    if (i >= peel.strands * drawn) {
        return;
    }
    let strand = i / drawn;
    let k = min((i % drawn) * max(max(frame.vertex_step, strand_instance.vertex_step), 1u), frame.vertices - 1u);
    let centre = ribbon_centre(strand, k);
    let m = ribbon_corner(centre, -1.0);
    let p = ribbon_corner(centre, 1.0);
    let cm = window_corner(m.clip);
    let cp = window_corner(p.clip);
    var w: WindowVertex;
    w.minus = cm.p;
    w.plus = cp.p;
    w.z = vec2<f32>(cm.z, cp.z);
    w.inv_w = vec2<f32>(cm.inv_w, cp.inv_w);
    w.coverage = m.coverage;
    w.clipped = select(0u, 1u, min(m.clip.w, p.clip.w) <= 1e-6);
    window_vertices[i] = w;
}

// An edge a -> b set up for row crossings: its lower and upper y, and x at y as x0 + (y - y0) x slope (no crossing when flat).
struct RowEdge {
    y_lo: i32,
    y_hi: i32,
    y0: f32,
    x0: f32,
    slope: f32,
}

fn row_edge(a: vec2<i32>, b: vec2<i32>) -> RowEdge {
    let flat = a.y == b.y;
    let dy = select(f32(b.y - a.y), 1.0, flat);
    // A flat edge gets an empty y range: the other edges give its row's crossings.
    return RowEdge(select(min(a.y, b.y), 1, flat), select(max(a.y, b.y), 0, flat), f32(a.y), f32(a.x), f32(b.x - a.x) / dy);
}

// Where the row of fixed-point height y crosses edge e (x in fixed point), folded into span = [lo, hi].
fn cross_row(e: RowEdge, y: i32, span: vec2<f32>) -> vec2<f32> {
    let x = e.x0 + (f32(y) - e.y0) * e.slope;
    let crosses = y >= e.y_lo && y <= e.y_hi;
    return select(span, vec2<f32>(min(span.x, x), max(span.y, x)), crosses);
}

// Whether pixel (x, y) lies in the hair's rectangle of tiles, the only slots init_nearest sets (and so the only ones
// raster_segments offers to and resolve may read).
fn in_hair_tiles(p: vec2<u32>) -> bool {
    let tile = p / TILE;
    return all(tile >= peel.hair_tiles.xy) && all(tile < peel.hair_tiles.zw);
}

// Before select, over the tiles of peel.hair_tiles only (dispatched from its first): every slot of a pixel set to its
// scalp sentinel (one depth fetch per pixel, not one per fragment) and its layers transparent. Every other pixel keeps
// nothing (NearestLayers reads it so), and the nearest depth starts as the scalp's everywhere (copied before this).
@compute @workgroup_size(TILE, TILE)
fn init_nearest(@builtin(local_invocation_id) lid: vec3<u32>, @builtin(workgroup_id) wg: vec3<u32>) {
    let size = vec2<u32>(frame.viewport);
    let id = (wg.xy + peel.hair_tiles.xy) * TILE + lid.xy;
    if (id.x >= size.x || id.y >= size.y || !in_hair_tiles(id.xy)) {
        return;
    }
    let scalp = textureLoad(scalp_depth, id.xy, 0);
    let sentinel = ~(u64(bitcast<u32>(scalp)) << 32u);
    // The nearest depth starts as the scalp's; resolve_nearest writes the hair's where it kept some.
    depth_out[id.y * peel.depth_pitch + id.x] = scalp;
    let pixel = id.y * size.x + id.x;
    let base = pixel * peel.layers;
    for (var i = 0u; i < peel.layers; i++) {
        atomicStore(&slots[base + i], sentinel);
        layers_out[i * size.x * size.y + pixel] = vec2<u32>(0u);
    }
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
        // It displaced the scalp sentinel: every later slot holds one too (a slot only ever improves on it).
        if (is_sentinel(~old)) {
            return;
        }
        v = min(old, v);
    }
}

// A covered pixel's fragment offered to its slots unless it is clipped (the slots' sentinel keeps out what the scalp hides).
fn offer(x: i32, y: i32, z: f32, key_id: u64) {
    if (z < 0.0 || z > 1.0) {
        return;
    }
    let pixel = u32(y) * u32(frame.viewport.x) + u32(x);
    insert(pixel * peel.layers, (u64(bitcast<u32>(z)) << 32u) | key_id);
}

// The light's Z0: the nearest depth of each texel (the raster pass's depth test Less, cleared to 1).
fn offer_z0(x: i32, y: i32, z: f32) {
    if (z < 0.0 || z > 1.0) {
        return;
    }
    atomicMax(&light_z0[u32(y) * u32(frame.viewport.x) + u32(x)], ~bitcast<u32>(z));
}

// Light depth of a Z0 buffer entry (1 where nothing was drawn, like the cleared depth target).
fn z0_depth(stored: u32) -> f32 {
    return select(bitcast<f32>(~stored), 1.0, stored == 0u);
}

// Deep opacity: the fragment's opacity added to the first layer whose end lies behind it (the last takes everything beyond);
// the copy into the map sums layers 0..k, which is what the raster opacity pass's additive blending into every later layer
// gives, for one atomic add per fragment instead of one per layer. `depth` is its light-space distance.
fn offer_opacity(x: i32, y: i32, z: f32, depth: f32, alpha: f32) {
    if (z < 0.0 || z > 1.0) {
        return;
    }
    let texel = u32(y) * u32(frame.viewport.x) + u32(x);
    let rel = depth - light_linear_depth(z0_depth(atomicLoad(&light_z0[texel])));
    // The number of layer ends (all but the last layer's) at or in front of it, counted without a branch.
    var layer = 0u;
    for (var k = 0u; k + 1u < peel.layers; k++) {
        layer += u32(rel >= shadow_boundary(k));
    }
    opacity_add(layer, texel, u32(round(alpha * OPACITY_UNIT)));
}

// One invocation per ribbon segment, whose quad is the strip (k0 -, k0 +, k1 -, k1 +) the raster passes draw as triangles
// (0, 1, 2) and (1, 2, 3). Row by row, the pixel centres between the quad's edge crossings are tested exactly; each covered
// one is offered to RASTER_TARGET.
@compute @workgroup_size(64)
fn raster_segments(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let local = id.x + id.y * groups.x * 64u;
    if (local >= peel.strands * peel.segments) {
        return;
    }
    let s = segment_of(local);
    let a = window_vertices[s.first];
    let b = window_vertices[s.first + 1u];
    // Behind the eye: the raster passes would clip; such a segment is dropped (hair this close to the camera is not framed).
    if ((a.clipped | b.clipped) != 0u) {
        return;
    }
    let c0 = corner_minus(a);
    let c1 = corner_plus(a);
    let c2 = corner_minus(b);
    let c3 = corner_plus(b);
    let size = vec2<i32>(frame.viewport);
    // The pixels a segment may offer to: the image, or for peeling the hair's rectangle (the only slots init_nearest
    // sets; no hair fragment lies outside it).
    var first_px = vec2<i32>(0);
    var last_px = size - 1;
    if (RASTER_TARGET == 0u) {
        first_px = vec2<i32>(peel.hair_tiles.xy * TILE);
        last_px = min(last_px, vec2<i32>(peel.hair_tiles.zw * TILE) - 1);
    }
    let lo = min(min(c0.p, c1.p), min(c2.p, c3.p));
    let hi = max(max(c0.p, c1.p), max(c2.p, c3.p));
    let t0 = setup(c0.p, c1.p, c2.p, c0.z, c1.z, c2.z);
    let t1 = setup(c1.p, c2.p, c3.p, c1.z, c2.z, c3.z);
    // Rows whose centres (256 y + 128) lie in the quad's height.
    let first_row = max((lo.y - 128 + 255) >> 8u, first_px.y);
    let last_row = min((hi.y - 128) >> 8u, last_px.y);
    // Fragment ids: 1 + segment x 2 + which triangle of its quad (0 is the scalp sentinel).
    let key_id = (u64(peel.first_segment + local) << 1u) + 1lu;
    // The outline's edges and the shared diagonal, for each row's crossings.
    let e01 = row_edge(c0.p, c1.p);
    let e13 = row_edge(c1.p, c3.p);
    let e32 = row_edge(c3.p, c2.p);
    let e20 = row_edge(c2.p, c0.p);
    let e12 = row_edge(c1.p, c2.p);
    for (var y = first_row; y <= last_row; y++) {
        let cy = y * 256 + 128;
        // The row's extent over both triangles: crossings of the outline and the shared diagonal. Only the pixel centres inside it
        // (with 2/256 px of slack for the crossings' rounding) are tested: lavapipe runs every test's whole body, covered or not.
        var span = vec2<f32>(3.4e38, -3.4e38);
        span = cross_row(e01, cy, span);
        span = cross_row(e13, cy, span);
        span = cross_row(e32, cy, span);
        span = cross_row(e20, cy, span);
        span = cross_row(e12, cy, span);
        if (span.x > span.y) {
            continue;
        }
        let x0 = max(i32(ceil((span.x - 130.0) / 256.0)), first_px.x);
        let x1 = min(i32(floor((span.y - 126.0) / 256.0)), last_px.x);
        for (var x = x0; x <= x1; x++) {
            let p = pixel_centre(x, y);
            let q0 = tri_q(t0, p);
            let q1 = tri_q(t1, p);
            let e0 = tri_edges(t0, q0);
            let e1 = tri_edges(t1, q1);
            let first = tri_covers(t0, e0);
            let z = select(select(-1.0, tri_depth(t1, q1), tri_covers(t1, e1)), tri_depth(t0, q0), first);
            if (RASTER_TARGET == 0u) {
                offer(x, y, z, key_id + select(1lu, 0lu, first));
            } else if (RASTER_TARGET == 1u) {
                offer_z0(x, y, z);
            } else {
                // Perspective-correct light distance (w) and coverage, as the raster pass interpolates them.
                let l = select(tri_weights(t1, e1), tri_weights(t0, e0), first);
                let w = l * select(vec3<f32>(c1.inv_w, c2.inv_w, c3.inv_w), vec3<f32>(c0.inv_w, c1.inv_w, c2.inv_w), first);
                let sum = max(w.x + w.y + w.z, 1e-30);
                let on_k1 = select(w.y + w.z, w.z, first) / sum;
                offer_opacity(x, y, z, 1.0 / sum, light_opacity(frame.opacity * mix(a.coverage, b.coverage, on_k1)));
            }
        }
    }
}

// Perspective-correct interpolation of three corners' attributes at window weights l (what a raster pass hands its fragment stage).
fn interpolate3(a: RibbonOut, b: RibbonOut, c: RibbonOut, ca: Corner, cb: Corner, cc: Corner, l: vec3<f32>) -> RibbonOut {
    let w = l * vec3<f32>(ca.inv_w, cb.inv_w, cc.inv_w);
    let p = w / max(w.x + w.y + w.z, 1e-30);
    var out = a;
    out.world = p.x * a.world + p.y * b.world + p.z * c.world;
    out.tangent = p.x * a.tangent + p.y * b.tangent + p.z * c.tangent;
    out.side = p.x * a.side + p.y * b.side + p.z * c.side;
    out.coverage = p.x * a.coverage + p.y * b.coverage + p.z * c.coverage;
    out.view_depth = p.x * a.view_depth + p.y * b.view_depth + p.z * c.view_depth;
    out.transmittance = p.x * a.transmittance + p.y * b.transmittance + p.z * c.transmittance;
    out.color = p.x * a.color + p.y * b.color + p.z * c.color;
    out.along = p.x * a.along + p.y * b.along + p.z * c.along;
    return out;
}

// Premultiplied colour of a kept fragment (chunk-local segment x 2 + triangle): its corners reread, the weights from select's exact test.
fn shade_kept(fragment: u32, p: vec2<i32>) -> vec4<f32> {
    let s = segment_of(fragment >> 1u);
    let second = (fragment & 1u) == 1u;
    let a = window_vertices[s.first];
    let b = window_vertices[s.first + 1u];
    let c0 = corner_minus(a);
    let c1 = corner_plus(a);
    let c2 = corner_minus(b);
    let c3 = corner_plus(b);
    // The covering triangle's window weights; corners 0, 1 are vertex k0, 2, 3 are k1.
    var ta = c0;
    var tb = c1;
    var tc = c2;
    if (second) {
        ta = c1;
        tb = c2;
        tc = c3;
    }
    let tri = setup(ta.p, tb.p, tc.p, ta.z, tb.z, tc.z);
    let l = tri_weights(tri, tri_edges(tri, tri_q(tri, p)));
    if (SHADING_RATE == 1u) {
        // Colour and coverage are per strand vertex: only the perspective-correct weight on k1 is needed.
        let w = l * select(vec3<f32>(c0.inv_w, c1.inv_w, c2.inv_w), vec3<f32>(c1.inv_w, c2.inv_w, c3.inv_w), second);
        let q = w / max(w.x + w.y + w.z, 1e-30);
        let t = select(q.z, q.y + q.z, second);
        let base = s.strand * frame.vertices;
        let color = mix(strand_colors[base + s.k0].xyz, strand_colors[base + s.k1].xyz, t);
        let alpha = frame.opacity * mix(a.coverage, b.coverage, t);
        return vec4<f32>(color * alpha, alpha);
    }
    let r0 = ribbon_centre(s.strand, s.k0);
    let r1 = ribbon_centre(s.strand, s.k1);
    let v0 = ribbon_corner(r0, -1.0);
    let v1 = ribbon_corner(r0, 1.0);
    let v2 = ribbon_corner(r1, -1.0);
    let v3 = ribbon_corner(r1, 1.0);
    var f: RibbonOut;
    if (second) {
        f = interpolate3(v1, v2, v3, c1, c2, c3, l);
    } else {
        f = interpolate3(v0, v1, v2, c0, c1, c2, l);
    }
    let alpha = frame.opacity * f.coverage;
    return vec4<f32>(shade_hair(f) * alpha, alpha);
}

// After select, one workgroup per 8x8 tile of the hair's rectangle (peel.hair_tiles): the tile listed for resolve when
// any of its pixels kept a fragment.
@compute @workgroup_size(TILE, TILE)
fn tile_nearest(@builtin(local_invocation_id) lid: vec3<u32>, @builtin(local_invocation_index) li: u32, @builtin(workgroup_id) wg: vec3<u32>) {
    let size = vec2<u32>(frame.viewport);
    let tile = wg.xy + peel.hair_tiles.xy;
    let id = tile * TILE + lid.xy;
    var hair = false;
    if (id.x < size.x && id.y < size.y) {
        hair = !is_sentinel(~atomicLoad(&slots[(id.y * size.x + id.x) * peel.layers]));
    }
    if (hair) {
        atomicOr(&tile_has_hair, 1u);
    }
    workgroupBarrier();
    if (li == 0u && atomicLoad(&tile_has_hair) != 0u) {
        tile_list[atomicAdd(&tile_count[0], 1u)] = tile.y * ((size.x + TILE - 1u) / TILE) + tile.x;
    }
}

// One invocation per pixel of a listed tile (or of every tile), per chunk: each kept fragment of this chunk shaded into its
// layer, and the nearest depth where it is hair.
@compute @workgroup_size(TILE, TILE)
fn resolve_nearest(@builtin(local_invocation_id) lid: vec3<u32>, @builtin(workgroup_id) wg: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let size = vec2<u32>(frame.viewport);
    let tiles_x = (size.x + TILE - 1u) / TILE;
    let origin = vec2<u32>(peel.tile_origin & 0xFFFFu, peel.tile_origin >> 16u);
    if (peel.tiles_listed == 0u && origin.x + wg.x >= tiles_x) {
        return;
    }
    let tile = select((origin.y + wg.y) * tiles_x + origin.x + wg.x, tile_list[wg.x], peel.tiles_listed != 0u);
    let id = vec2<u32>(tile % tiles_x, tile / tiles_x) * TILE + lid.xy;
    if (id.x >= size.x || id.y >= size.y) {
        return;
    }
    if (!in_hair_tiles(id)) {
        return;
    }
    let pixel = id.y * size.x + id.x;
    let base = pixel * peel.layers;
    let chunk_end = peel.first_segment + peel.strands * peel.segments;
    let p = pixel_centre(i32(id.x), i32(id.y));
    for (var i = 0u; i < peel.layers; i++) {
        let key = ~atomicLoad(&slots[base + i]);
        if (is_sentinel(key)) {
            continue;
        }
        let fragment = u32(key & 0xFFFFFFFFlu) - 1u;
        let segment = fragment >> 1u;
        if (segment < peel.first_segment || segment >= chunk_end) {
            continue;
        }
        let c = shade_kept(fragment - 2u * peel.first_segment, p);
        layers_out[i * size.x * size.y + pixel] = vec2<u32>(pack2x16float(c.xy), pack2x16float(c.zw));
        if (i == 0u) {
            depth_out[id.y * peel.depth_pitch + id.x] = bitcast<f32>(u32(key >> 32u));
        }
        // Marked once per layer, not once per pixel (one address shared by every invocation).
        if (atomicLoad(&occupied[i]) == 0u) {
            atomicMax(&occupied[i], 1u);
        }
    }
}

// Full-screen copies of the light's buffers into the map textures (a triangle covering the target).
@vertex
fn vs_fullscreen(@builtin(vertex_index) i: u32) -> @builtin(position) vec4<f32> {
    let uv = vec2<f32>(f32((i << 1u) & 2u), f32(i & 2u));
    return vec4<f32>(uv * 2.0 - 1.0, 0.0, 1.0);
}

@fragment
fn fs_z0(@builtin(position) at: vec4<f32>) -> @builtin(frag_depth) f32 {
    return z0_depth(atomicLoad(&light_z0[copy_texel(at)]));
}

// Cumulative opacity of layers 0..N-1 at a texel (N = 4 or 8, one or two targets): layer k holds what was added to layers
// 0..k (each layer loaded once). The loads are selected, not branched on; those beyond the groom's layers read a wrapped
// (modulo the layers per binding) or bounds-clamped index and are not counted.
fn opacity_sums4(texel: u32, first: u32, below: u32) -> vec4<u32> {
    var out = vec4<u32>(0u);
    var sum = below;
    for (var j = 0u; j < 4u; j++) {
        let k = first + j;
        sum += select(0u, opacity_load(k, texel), k < peel.layers);
        out[j] = select(0u, sum, k < peel.layers);
    }
    return out;
}

fn opacity_units(sums: vec4<u32>) -> vec4<f32> {
    return vec4<f32>(sums) / OPACITY_UNIT;
}

fn copy_texel(at: vec4<f32>) -> u32 {
    return u32(at.y) * u32(frame.viewport.x) + u32(at.x);
}

@fragment
fn fs_opacity4(@builtin(position) at: vec4<f32>) -> @location(0) vec4<f32> {
    return opacity_units(opacity_sums4(copy_texel(at), 0u, 0u));
}

struct Opacity8 {
    @location(0) layers_0123: vec4<f32>,
    @location(1) layers_4567: vec4<f32>,
}

@fragment
fn fs_opacity8(@builtin(position) at: vec4<f32>) -> Opacity8 {
    let texel = copy_texel(at);
    let low = opacity_sums4(texel, 0u, 0u);
    var out: Opacity8;
    out.layers_0123 = opacity_units(low);
    out.layers_4567 = opacity_units(opacity_sums4(texel, 4u, low.w));
    return out;
}
