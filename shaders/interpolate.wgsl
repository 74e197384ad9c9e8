// Interpolation stage: guides (control points + root frames) in, every strand's vertices (position, tangent) and attributes out.
// One invocation per strand (a 2D grid of workgroups, rows of at most 65,535), one dispatch per chunk. The vertex loop is the same
// in every invocation, so each noise cell's lattice is hashed once and each spline segment's control points are loaded once
// (not per vertex), and positions stay in registers until the next vertex gives the central-difference tangent: each vertex is
// written once, never read back. Mirror of src/twin/interpolate.rs (same formulas, same results up to float rounding).

@group(0) @binding(0) var<uniform> params: InterpolateUniforms;
@group(0) @binding(1) var<storage, read> guides: array<Guide>;
@group(0) @binding(2) var<storage, read> points: array<vec4<f32>>;
@group(0) @binding(3) var<storage, read_write> strand_vertices: array<StrandVertex>;
@group(0) @binding(4) var<storage, read_write> strand_attrs: array<StrandAttr>;
@group(0) @binding(5) var<storage, read> guide_uvs: array<vec2<f32>>;
@group(0) @binding(6) var<storage, read> blend_strands: array<BlendStrand>;
// The guides in rank order (src/twin/lod.rs guide_order): slot s holds strand s / G of guide guide_order[s % G].
@group(0) @binding(7) var<storage, read> guide_order: array<u32>;
// The guides' look along them (params.vertex_look = 1): per control point, guide-major, the linear colour (a negative x:
// none, the guide's or the groom's) and the roughness multiplier in w. One unused element when params.vertex_look = 0.
@group(0) @binding(8) var<storage, read> point_looks: array<vec4<f32>>;
// Every strand vertex's look (params.vertex_look = 1; one unused element otherwise), as strand_vertices.
@group(0) @binding(9) var<storage, read_write> vertex_looks: array<VertexLook>;

// The strand's bounds so far (write_vertex grows them).
var<private> box_lo: vec3<f32>;
var<private> box_hi: vec3<f32>;

const SALT_OFFSET_R: u32 = 1u;
const SALT_OFFSET_PHI: u32 = 2u;
const SALT_VARIATION: u32 = 3u;
const SALT_NOISE_T: u32 = 0x100u;
const SALT_NOISE_B: u32 = 0x10000u;
const SALT_CURL_GUIDE: u32 = 4u;
const SALT_CURL_STRAND: u32 = 5u;
const SALT_MELANIN: u32 = 6u;
const SALT_ROUGHNESS: u32 = 7u;
const SALT_GREY: u32 = 8u;
const SALT_FRIZZ_T: u32 = 0x01000000u;
const SALT_FRIZZ_B: u32 = 0x02000000u;
const TAU: f32 = 6.28318530717958647692;

// Orthonormal (t, b) completing unit n (Duff et al. 2017).
fn root_frame_t(n: vec3<f32>) -> vec3<f32> {
    let sign = select(-1.0, 1.0, n.z >= 0.0);
    let a = -1.0 / (sign + n.z);
    return vec3<f32>(1.0 + sign * n.x * n.x * a, sign * n.x * n.y * a, -sign * n.x);
}

fn root_frame_b(n: vec3<f32>) -> vec3<f32> {
    let sign = select(-1.0, 1.0, n.z >= 0.0);
    let a = -1.0 / (sign + n.z);
    return vec3<f32>(n.x * n.y * a, sign + n.y * n.y * a, -n.y);
}

// Catmull-Rom (thesis eq. 3.1-3.2, tension 0.5) through a guide's C control points at parameter x in [0, C - 1]: segment
// seg = min(floor(x), C - 2), then the cubic Hermite of its end points P_seg, P_seg+1 and tangents m_i = 0.5 (P_i+1 - P_i-1) at
// f = x - seg. The curve is clamped by phantom points extended linearly past both ends: P_-1 = 2 P_0 - P_1, P_C = 2 P_C-1 - P_C-2.
fn segment(x: f32) -> u32 {
    return min(u32(max(floor(x), 0.0)), params.control_points - 2u);
}

fn hermite(p0: vec3<f32>, m0: vec3<f32>, p1: vec3<f32>, m1: vec3<f32>, f: f32) -> vec3<f32> {
    let f2 = f * f;
    let f3 = f * f * f;
    return p0 * (2.0 * f3 - 3.0 * f2 + 1.0) + m0 * (f3 - 2.0 * f2 + f) + p1 * (-2.0 * f3 + 3.0 * f2) + m1 * (f3 - f2);
}

// The derivative of hermite() with respect to f.
fn hermite_tangent(p0: vec3<f32>, m0: vec3<f32>, p1: vec3<f32>, m1: vec3<f32>, f: f32) -> vec3<f32> {
    let f2 = f * f;
    return p0 * (6.0 * f2 - 6.0 * f) + m0 * (3.0 * f2 - 4.0 * f + 1.0) + p1 * (-6.0 * f2 + 6.0 * f) + m1 * (3.0 * f2 - 2.0 * f);
}

// 1D value noise in [-1, 1) at x, lattice hashed per call (frizz: its cells are too many to hash once per cell).
fn value_noise(x: f32, guide: u32, strand: u32, salt: u32) -> f32 {
    let cell = floor(x);
    let c = u32(i32(cell));
    return blend(lattice(guide, strand, salt, c), lattice(guide, strand, salt, c + 1u), x - cell);
}

// Clump, curl and frizz at parameter u: the guide point gp with the strand's disc offset pulled toward it, plus the
// helix and the frizz in the frame (frame_t, cross(along, frame_t)), frame_t carried along the guide. Mirror of
// src/twin/interpolate.rs.
fn styled(gp: vec3<f32>, along_raw: vec3<f32>, offset: vec3<f32>, u: f32, n: vec3<f32>, phase: f32, frizz: f32, guide: u32, strand: u32, frame_t: ptr<function, vec3<f32>>) -> vec3<f32> {
    var pos = gp + offset * (1.0 - params.clump_strength * pow(u, params.clump_shape));
    if (params.curl_radius > 0.0 || frizz > 0.0) {
        let len2 = dot(along_raw, along_raw);
        let along = select(n, along_raw * inverseSqrt(max(len2, 1e-30)), len2 > 1e-20);
        let projected = *frame_t - along * dot(*frame_t, along);
        let plen2 = dot(projected, projected);
        if (plen2 > 1e-12) {
            *frame_t = projected * inverseSqrt(plen2);
        }
        let frame_b = cross(along, *frame_t);
        if (params.curl_radius > 0.0) {
            var ramp = 1.0;
            if (params.curl_start > 0.0) {
                let x = clamp(u / params.curl_start, 0.0, 1.0);
                ramp = x * x * (3.0 - 2.0 * x);
            }
            let angle = TAU * params.curl_frequency * u + phase;
            pos += (*frame_t * cos(angle) + frame_b * sin(angle)) * (params.curl_radius * ramp);
        }
        if (frizz > 0.0) {
            let y = u * params.frizz_frequency;
            let ft = value_noise(y, guide, strand, SALT_FRIZZ_T);
            let fb = value_noise(y, guide, strand, SALT_FRIZZ_B);
            pos += (*frame_t * ft + frame_b * fb) * (frizz * u * u);
        }
    }
    return pos;
}

// Lattice value of 1D value noise (in [-1, 1)) at integer c.
fn lattice(guide: u32, strand: u32, salt: u32, c: u32) -> f32 {
    return 2.0 * unit_f32(strand_hash(params.seed, guide, strand, salt + c)) - 1.0;
}

// Smoothstep blend of two lattice values at fraction f.
fn blend(a: f32, b: f32, f: f32) -> f32 {
    let w = f * f * (3.0 - 2.0 * f);
    return a + (b - a) * w;
}

// Parameter u = k / (V - 1) in [0, 1] of vertex k, and its noise cell floor(u * frequency).
fn vertex_u(k: u32) -> f32 {
    return f32(k) / f32(params.vertices - 1u);
}

fn noise_cell(k: u32) -> u32 {
    return u32(i32(floor(vertex_u(k) * params.noise_frequency)));
}

// Store one vertex; the padding (and the radius, without per-point radii) is left as the buffer's zero initialisation
// (fewer scalar stores on lavapipe).
fn write_vertex(i: u32, position: vec3<f32>, tangent: vec3<f32>) {
    box_lo = min(box_lo, position);
    box_hi = max(box_hi, position);
    strand_vertices[i].position = position;
    strand_vertices[i].tangent = tangent;
}

// True when guide gi's points carry their radius in w (an imported file's widths along the curve; else w = -1).
fn has_point_radius(gi: u32) -> bool {
    return points[gi * params.control_points].w >= 0.0;
}

// Guide gi's radius at each vertex, linear between its control points' (the w of each point), written to every vertex
// of the strand at `base`. Mirror of vertex_radius in src/twin/interpolate.rs.
fn write_radii(gi: u32, base: u32) {
    let span = f32(params.control_points - 1u);
    let cp = gi * params.control_points;
    for (var k = 0u; k < params.vertices; k++) {
        let sx = vertex_u(k) * span;
        let seg = segment(sx);
        strand_vertices[base + k].radius = max(mix(points[cp + seg].w, points[cp + seg + 1u].w, sx - f32(seg)), 0.0);
    }
}

// Unit central difference d (one-sided at the ends), the root normal n for a zero difference.
fn tangent(d: vec3<f32>, n: vec3<f32>) -> vec3<f32> {
    let len2 = dot(d, d);
    return select(n, d * inverseSqrt(max(len2, 1e-30)), len2 > 0.0);
}

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    // Strand of the chunk = first_local + x + y x row, up to strand_count (a frame fills the prefix it draws).
    let local = params.first_local + id.x + id.y * groups.x * 64u;
    if (local >= params.strand_count) {
        return;
    }
    // Rank order: slot `slot` is strand k of guide guide_order[j] (the groom's strand s = guide x per_guide + k).
    let slot = params.first_strand + local;
    let k_round = slot / params.guide_count;
    let guide = guide_order[slot - k_round * params.guide_count];
    let strand = k_round;
    let s = guide * params.strands_per_guide + strand;
    box_lo = vec3<f32>(3.4e38);
    box_hi = vec3<f32>(-3.4e38);
    if (params.mode == 1u) {
        blend_main(local, s, guide, strand);
        finish_attr(local, slot, blend_strands[s].guides.x);
        return;
    }
    let g = guides[guide];
    let n = g.normal;
    let t = root_frame_t(n);
    let b = root_frame_b(n);
    var offset = vec3<f32>(0.0);
    if (strand != 0u) {
        let r = params.spread * sqrt(unit_f32(strand_hash(params.seed, guide, strand, SALT_OFFSET_R)));
        let phi = TAU * unit_f32(strand_hash(params.seed, guide, strand, SALT_OFFSET_PHI));
        offset = t * (r * cos(phi)) + b * (r * sin(phi));
    }
    let v = params.vertices;
    let span = f32(params.control_points - 1u);
    let amplitude = params.noise_amplitude * g.length;
    let cp = guide * params.control_points;
    let base = local * v;
    // Positions of vertices k - 2 and k - 1.
    var before = vec3<f32>(0.0);
    var last = vec3<f32>(0.0);
    // k is the same in every invocation, so the three nested loops are uniform: the outer one runs once per noise cell (and
    // hashes its lattice values), the middle one once per spline segment within the cell (and loads its control points), the
    // inner one once per vertex. Each loop takes at least its first vertex, so they terminate whatever the rounding.
    let phase = TAU * (unit_f32(strand_hash(params.seed, guide, 0u, SALT_CURL_GUIDE)) + params.curl_phase_variation * unit_f32(strand_hash(params.seed, guide, strand, SALT_CURL_STRAND)));
    let frizz = params.frizz_amplitude * g.length;
    var frame_t = t;
    var k = 0u;
    loop {
        if (k >= v) {
            break;
        }
        let c = noise_cell(k);
        let t0 = lattice(guide, strand, SALT_NOISE_T, c);
        let t1 = lattice(guide, strand, SALT_NOISE_T, c + 1u);
        let b0 = lattice(guide, strand, SALT_NOISE_B, c);
        let b1 = lattice(guide, strand, SALT_NOISE_B, c + 1u);
        let cell_start = k;
        loop {
            if (k >= v || (k != cell_start && noise_cell(k) != c)) {
                break;
            }
            let seg = segment(vertex_u(k) * span);
            let p0 = points[cp + seg].xyz;
            let p1 = points[cp + seg + 1u].xyz;
            // Clamped loads, replaced by the phantom points at the ends.
            let pm = select(points[cp + max(seg, 1u) - 1u].xyz, 2.0 * p0 - p1, seg == 0u);
            let p2 = select(points[cp + min(seg + 2u, params.control_points - 1u)].xyz, 2.0 * p1 - p0, seg + 2u == params.control_points);
            let m0 = 0.5 * (p1 - pm);
            let m1 = 0.5 * (p2 - p0);
            let seg_start = k;
            loop {
                if (k >= v) {
                    break;
                }
                let u = vertex_u(k);
                let x = u * params.noise_frequency;
                let floor_x = floor(x);
                let sx = u * span;
                if (k != seg_start && (u32(i32(floor_x)) != c || segment(sx) != seg)) {
                    break;
                }
                let nt = blend(t0, t1, x - floor_x);
                let nb = blend(b0, b1, x - floor_x);
                let f = sx - f32(seg);
                let gp = hermite(p0, m0, p1, m1, f);
                let p = styled(gp, hermite_tangent(p0, m0, p1, m1, f), offset, u, n, phase, frizz, guide, strand, &frame_t) + (t * nt + b * nb) * (amplitude * u);
                if (k > 0u) {
                    // Vertex k - 1 is complete: its tangent is p(k) - p(k - 2), one-sided at the root.
                    let lo = select(before, last, k == 1u);
                    write_vertex(base + k - 1u, last, tangent(p - lo, n));
                }
                before = last;
                last = p;
                k++;
            }
        }
    }
    // The tip: one-sided.
    write_vertex(base + v - 1u, last, tangent(last - before, n));
    let own_radii = has_point_radius(guide);
    var attr = strand_attr(select(params.radius, g.radius, g.radius >= 0.0), guide_uvs[guide], g.color, guide, strand, own_radii);
    attr.roughness = attr.roughness * g.roughness;
    strand_attrs[local] = attr;
    if (own_radii) {
        write_radii(guide, base);
    }
    if (params.vertex_look != 0u) {
        write_looks(guide, g.color, guide, strand, base);
    }
    finish_attr(local, slot, guide);
}

// The strand's rank and bounding sphere (its vertices' box, grown by its widest radius), after its vertices.
fn finish_attr(local: u32, slot: u32, radius_guide: u32) {
    var widest = strand_attrs[local].radius;
    if (strand_attrs[local].vertex_radius != 0u) {
        let cp = radius_guide * params.control_points;
        for (var c = 0u; c < params.control_points; c++) {
            widest = max(widest, points[cp + c].w);
        }
    }
    strand_attrs[local].lod_rank = (f32(slot) + 0.5) / f32(max(params.guide_count * params.strands_per_guide, 1u));
    strand_attrs[local].bounds = vec4<f32>(0.5 * (box_lo + box_hi), 0.5 * length(box_hi - box_lo) + max(widest, 0.0));
}

// The random draws of a strand's look (hashes of its indices): brightness variation factor, melanin factor m, grey or
// not, roughness factor. Mirror of look_draws in src/twin/color.rs.
struct LookDraws {
    variation: f32,
    melanin: f32,
    grey: bool,
    roughness: f32,
}

fn look_draws(guide: u32, strand: u32) -> LookDraws {
    let variation = 2.0 * unit_f32(strand_hash(params.seed, guide, strand, SALT_VARIATION)) - 1.0;
    let m = max(1.0 + 2.0 * (unit_f32(strand_hash(params.seed, guide, strand, SALT_MELANIN)) - 0.5) * params.melanin_variation, 0.0);
    let grey = unit_f32(strand_hash(params.seed, guide, strand, SALT_GREY)) < params.grey_fraction;
    let roughness = max(1.0 + 2.0 * (unit_f32(strand_hash(params.seed, guide, strand, SALT_ROUGHNESS)) - 0.5) * params.roughness_variation, 0.0);
    return LookDraws(variation, m, grey, roughness);
}

// The look draws d give a base colour (own_color: a guide's or a point's own; a negative x: the groom's): the colour with
// its brightness variation, random melanin (absorption x m, colour^sqrt(m)), grey strands, random roughness. Mirror of
// drawn_look in src/twin/color.rs.
fn drawn_look(own_color: vec3<f32>, d: LookDraws) -> VertexLook {
    let own = own_color.x >= 0.0;
    let base = select(params.base_color, max(own_color, vec3<f32>(0.0)), own);
    var sigma_a = select(params.sigma_a, physical_sigma_a_from_color(own_color, params.beta_n), own);
    var color = base * max(1.0 + 0.1 * params.color_variation * d.variation, 0.0);
    sigma_a = sigma_a * d.melanin;
    color = pow(max(color, vec3<f32>(1e-8)), vec3<f32>(sqrt(d.melanin)));
    if (d.grey) {
        color = params.grey_color;
        sigma_a = params.grey_sigma_a;
    }
    return VertexLook(color, d.roughness, sigma_a, 0.0);
}

// A strand's look, its colour and roughness channel: the guide's colour (else the groom's) with its draws (the callers
// then multiply the roughness by the guide's own, an imported file's groom_roughness). Mirror of strand_look in
// src/twin/color.rs.
fn strand_attr(radius: f32, uv: vec2<f32>, guide_color: vec3<f32>, guide: u32, strand: u32, own_radii: bool) -> StrandAttr {
    let look = drawn_look(guide_color, look_draws(guide, strand));
    return StrandAttr(radius, look.roughness, uv, look.color, u32(own_radii), look.sigma_a, 0.0, vec4<f32>(0.0));
}

// Guide gi's look along it at every vertex of strand (guide, strand) at `base`: colour and roughness linear between the
// control points' (point_looks), the guide's own colour (guide_color, negative x: the groom's) where the file has none,
// composed with the strand's draws. Mirror of vertex_looks in src/twin/interpolate.rs.
fn write_looks(gi: u32, guide_color: vec3<f32>, guide: u32, strand: u32, base: u32) {
    let d = look_draws(guide, strand);
    let span = f32(params.control_points - 1u);
    let cp = gi * params.control_points;
    for (var k = 0u; k < params.vertices; k++) {
        let sx = vertex_u(k) * span;
        let seg = segment(sx);
        let a = point_looks[cp + seg];
        let b = point_looks[cp + seg + 1u];
        let at = mix(a, b, sx - f32(seg));
        // A file either has colours along every curve or none (a.x and b.x negative together).
        var look = drawn_look(select(guide_color, at.xyz, a.x >= 0.0), d);
        look.roughness = look.roughness * at.w;
        vertex_looks[base + k] = look;
    }
}

// Guide gi's Hermite segment seg: its end points and tangents (minus the guide's root from the points).
fn guide_segment(gi: u32, seg: u32) -> array<vec3<f32>, 4> {
    let cp = gi * params.control_points;
    let p0 = points[cp + seg].xyz;
    let p1 = points[cp + seg + 1u].xyz;
    let pm = select(points[cp + max(seg, 1u) - 1u].xyz, 2.0 * p0 - p1, seg == 0u);
    let p2 = select(points[cp + min(seg + 2u, params.control_points - 1u)].xyz, 2.0 * p1 - p0, seg + 2u == params.control_points);
    let root = points[cp].xyz;
    return array<vec3<f32>, 4>(p0 - root, 0.5 * (p1 - pm), p1 - root, 0.5 * (p2 - p0));
}

// Blend mode: the strand's own root plus the weighted shapes (offsets from their roots) of its three guides, then noise,
// curl and frizz in the frame of its root normal. Mirror of blend_strand in src/twin/interpolate.rs.
fn blend_main(local: u32, s: u32, guide: u32, strand: u32) {
    let bs = blend_strands[s];
    let n = bs.normal;
    let t = root_frame_t(n);
    let b = root_frame_b(n);
    let ids = bs.guides.xyz;
    let w = vec3<f32>(bs.w0, bs.w1, bs.w2);
    let length = guides[ids.x].length * w.x + guides[ids.y].length * w.y + guides[ids.z].length * w.z;
    let amplitude = params.noise_amplitude * length;
    let phase = TAU * (unit_f32(strand_hash(params.seed, guide, 0u, SALT_CURL_GUIDE)) + params.curl_phase_variation * unit_f32(strand_hash(params.seed, guide, strand, SALT_CURL_STRAND)));
    let frizz = params.frizz_amplitude * length;
    let v = params.vertices;
    let span = f32(params.control_points - 1u);
    let base = local * v;
    var frame_t = t;
    var before = vec3<f32>(0.0);
    var last = vec3<f32>(0.0);
    var loaded = 0u;
    var s0: array<vec3<f32>, 4>;
    var s1: array<vec3<f32>, 4>;
    var s2: array<vec3<f32>, 4>;
    var cell = 0u;
    var t0 = 0.0;
    var t1 = 0.0;
    var b0 = 0.0;
    var b1 = 0.0;
    for (var k = 0u; k < v; k++) {
        let u = vertex_u(k);
        // The three guides share the control point count, so they change segment together: load them only then.
        let sx = u * span;
        let seg = segment(sx);
        if (seg != loaded || k == 0u) {
            loaded = seg;
            s0 = guide_segment(ids.x, seg);
            s1 = guide_segment(ids.y, seg);
            s2 = guide_segment(ids.z, seg);
        }
        let f = sx - f32(seg);
        let shape = bs.root + hermite(s0[0], s0[1], s0[2], s0[3], f) * w.x + hermite(s1[0], s1[1], s1[2], s1[3], f) * w.y + hermite(s2[0], s2[1], s2[2], s2[3], f) * w.z;
        let along = hermite_tangent(s0[0], s0[1], s0[2], s0[3], f) * w.x + hermite_tangent(s1[0], s1[1], s1[2], s1[3], f) * w.y + hermite_tangent(s2[0], s2[1], s2[2], s2[3], f) * w.z;
        // Noise as in clump mode, each cell's lattice hashed once (the cell changes every few vertices at most).
        let x = u * params.noise_frequency;
        let floor_x = floor(x);
        let c = u32(i32(floor_x));
        if (c != cell || k == 0u) {
            cell = c;
            t0 = lattice(guide, strand, SALT_NOISE_T, c);
            t1 = lattice(guide, strand, SALT_NOISE_T, c + 1u);
            b0 = lattice(guide, strand, SALT_NOISE_B, c);
            b1 = lattice(guide, strand, SALT_NOISE_B, c + 1u);
        }
        let noise = (t * blend(t0, t1, x - floor_x) + b * blend(b0, b1, x - floor_x)) * (amplitude * u);
        let p = styled(shape, along, vec3<f32>(0.0), u, n, phase, frizz, guide, strand, &frame_t) + noise;
        if (k > 0u) {
            let lo = select(before, last, k == 1u);
            write_vertex(base + k - 1u, last, tangent(p - lo, n));
        }
        before = last;
        last = p;
    }
    write_vertex(base + v - 1u, last, tangent(last - before, n));
    let r = guides[ids.x].radius;
    let own_radii = has_point_radius(ids.x);
    var attr = strand_attr(select(params.radius, r, r >= 0.0), bs.uv, guides[ids.x].color, guide, strand, own_radii);
    attr.roughness = attr.roughness * guides[ids.x].roughness;
    strand_attrs[local] = attr;
    if (own_radii) {
        write_radii(ids.x, base);
    }
    if (params.vertex_look != 0u) {
        write_looks(ids.x, guides[ids.x].color, guide, strand, base);
    }
}
