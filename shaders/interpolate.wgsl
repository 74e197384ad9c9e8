// Interpolation stage: guides (control points + root frames) in, every strand's vertices (position, tangent) and attributes out.
// One invocation per strand, one dispatch for all strands of a chunk. Mirror of src/reference/interpolate.rs; keep in sync.

@group(0) @binding(0) var<uniform> params: InterpolateUniforms;
@group(0) @binding(1) var<storage, read> guides: array<Guide>;
@group(0) @binding(2) var<storage, read> points: array<vec4<f32>>;
@group(0) @binding(3) var<storage, read_write> strand_vertices: array<StrandVertex>;
@group(0) @binding(4) var<storage, read_write> strand_attrs: array<StrandAttr>;
@group(0) @binding(5) var<storage, read> guide_uvs: array<vec2<f32>>;

const SALT_OFFSET_R: u32 = 1u;
const SALT_OFFSET_PHI: u32 = 2u;
const SALT_VARIATION: u32 = 3u;
const SALT_NOISE_T: u32 = 0x100u;
const SALT_NOISE_B: u32 = 0x10000u;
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

// Control point i of guide g, with phantom points extended linearly past both ends.
fn control_point(g: u32, i: i32) -> vec3<f32> {
    let c = i32(params.control_points);
    let base = g * params.control_points;
    if (i < 0) {
        return 2.0 * points[base].xyz - points[base + 1u].xyz;
    }
    if (i > c - 1) {
        return 2.0 * points[base + u32(c - 1)].xyz - points[base + u32(c - 2)].xyz;
    }
    return points[base + u32(i)].xyz;
}

// Catmull-Rom (thesis eq. 3.1-3.2, tension 0.5) through guide g at parameter x in [0, C - 1].
fn catmull_rom(g: u32, x: f32) -> vec3<f32> {
    let last = i32(params.control_points) - 1;
    let seg = min(i32(max(floor(x), 0.0)), last - 1);
    let f = x - f32(seg);
    let p0 = control_point(g, seg);
    let p1 = control_point(g, seg + 1);
    let t0 = 0.5 * (control_point(g, seg + 1) - control_point(g, seg - 1));
    let t1 = 0.5 * (control_point(g, seg + 2) - control_point(g, seg));
    let f2 = f * f;
    let f3 = f * f * f;
    return p0 * (2.0 * f3 - 3.0 * f2 + 1.0) + t0 * (f3 - 2.0 * f2 + f) + p1 * (-2.0 * f3 + 3.0 * f2) + t1 * (f3 - f2);
}

// 1D value noise in [-1, 1).
fn value_noise(x: f32, guide: u32, strand: u32, salt: u32) -> f32 {
    let cell = floor(x);
    let f = x - cell;
    let c = u32(i32(cell));
    let a = 2.0 * unit_f32(strand_hash(params.seed, guide, strand, salt + c)) - 1.0;
    let b = 2.0 * unit_f32(strand_hash(params.seed, guide, strand, salt + c + 1u)) - 1.0;
    let w = f * f * (3.0 - 2.0 * f);
    return a + (b - a) * w;
}

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    let local = id.x;
    if (local >= params.strand_count) {
        return;
    }
    let s = params.first_strand + local;
    let guide = s / params.strands_per_guide;
    let strand = s % params.strands_per_guide;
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
    let base = local * v;
    for (var k = 0u; k < v; k++) {
        let u = f32(k) / f32(v - 1u);
        let x = u * params.noise_frequency;
        let nt = value_noise(x, guide, strand, SALT_NOISE_T);
        let nb = value_noise(x, guide, strand, SALT_NOISE_B);
        strand_vertices[base + k].position = catmull_rom(guide, u * span) + offset + (t * nt + b * nb) * (amplitude * u);
    }
    for (var k = 0u; k < v; k++) {
        let lo = select(k - 1u, 0u, k == 0u);
        let hi = min(k + 1u, v - 1u);
        let d = strand_vertices[base + hi].position - strand_vertices[base + lo].position;
        let len2 = dot(d, d);
        strand_vertices[base + k].tangent = select(n, d * inverseSqrt(max(len2, 1e-30)), len2 > 0.0);
    }
    let variation = 2.0 * unit_f32(strand_hash(params.seed, guide, strand, SALT_VARIATION)) - 1.0;
    strand_attrs[local] = StrandAttr(params.radius, variation, guide_uvs[guide]);
}
