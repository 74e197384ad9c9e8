// The guide dynamics: one invocation per guide runs a frame's sub-steps root to tip (integrate, global shape, local
// shape, collision with the scalp's signed distance field, follow the leader). CPU twin: src/twin/simulate.rs (the
// same order and math); host side: src/render/passes/simulate.rs (keep SimUniforms in sync with its Rust struct).

struct SimUniforms {
    from_rotation: vec4<f32>,
    to_rotation: vec4<f32>,
    from_translation: vec3<f32>,
    dt: f32,
    to_translation: vec3<f32>,
    global_stiffness: f32,
    gravity: vec3<f32>,
    local_stiffness: f32,
    wind: vec3<f32>,
    damping: f32,
    sdf_origin: vec3<f32>,
    sdf_voxel: f32,
    sdf_dims: vec3<u32>,
    has_sdf: u32,
    guides: u32,
    points: u32,
    substeps: u32,
    first_step: u32,
    drag: f32,
    margin: f32,
    friction: f32,
    gust_strength: f32,
    gust_frequency: f32,
    _pad0: f32,
    _pad1: f32,
    _pad2: f32,
}

@group(0) @binding(0) var<uniform> u: SimUniforms;
// xyz: the styled point (head frame); w: its clearance, min(margin, its rest distance).
@group(0) @binding(1) var<storage, read> rest_points: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read> rest_normals: array<vec4<f32>>;
@group(0) @binding(3) var<storage, read_write> positions: array<vec4<f32>>;
@group(0) @binding(4) var<storage, read_write> previous: array<vec4<f32>>;
@group(0) @binding(5) var<storage, read> sdf: array<f32>;

fn rotate(q: vec4<f32>, v: vec3<f32>) -> vec3<f32> {
    let t = 2.0 * cross(q.xyz, v);
    return v + q.w * t + cross(q.xyz, t);
}

fn conjugate(q: vec4<f32>) -> vec4<f32> {
    return vec4<f32>(-q.xyz, q.w);
}

fn normalize_or_zero(v: vec3<f32>) -> vec3<f32> {
    let l2 = dot(v, v);
    if l2 > 0.0 && l2 < 3.0e38 {
        return v * inverseSqrt(l2);
    }
    return vec3<f32>(0.0);
}

fn arc(a: vec3<f32>, b: vec3<f32>) -> vec4<f32> {
    let d = dot(a, b);
    if d < -0.999999 || all(a == vec3<f32>(0.0)) || all(b == vec3<f32>(0.0)) {
        return vec4<f32>(0.0, 0.0, 0.0, 1.0);
    }
    return normalize(vec4<f32>(cross(a, b), 1.0 + d));
}

fn gust(x: f32) -> f32 {
    let tau = 6.283185307179586;
    return 0.6 * sin(tau * x) + 0.4 * sin(tau * 2.13 * x + 1.3);
}

fn cell(x: i32, y: i32, z: i32) -> f32 {
    let n = vec3<i32>(u.sdf_dims);
    let c = clamp(vec3<i32>(x, y, z), vec3<i32>(0), n - 1);
    return sdf[c.x + n.x * (c.y + n.y * c.z)];
}

fn distance_at(p: vec3<f32>) -> f32 {
    let hi = vec3<f32>(u.sdf_dims) - 1.0;
    let g = (p - u.sdf_origin) / u.sdf_voxel;
    let c = clamp(g, vec3<f32>(0.0), hi);
    let outside = length(g - c) * u.sdf_voxel;
    let f = floor(c);
    let t = c - f;
    let i = vec3<i32>(f);
    let c00 = mix(cell(i.x, i.y, i.z), cell(i.x + 1, i.y, i.z), t.x);
    let c10 = mix(cell(i.x, i.y + 1, i.z), cell(i.x + 1, i.y + 1, i.z), t.x);
    let c01 = mix(cell(i.x, i.y, i.z + 1), cell(i.x + 1, i.y, i.z + 1), t.x);
    let c11 = mix(cell(i.x, i.y + 1, i.z + 1), cell(i.x + 1, i.y + 1, i.z + 1), t.x);
    return mix(mix(c00, c10, t.y), mix(c01, c11, t.y), t.z) + outside;
}

fn gradient_at(p: vec3<f32>) -> vec3<f32> {
    let h = u.sdf_voxel * 0.5;
    let dx = distance_at(p + vec3<f32>(h, 0.0, 0.0)) - distance_at(p - vec3<f32>(h, 0.0, 0.0));
    let dy = distance_at(p + vec3<f32>(0.0, h, 0.0)) - distance_at(p - vec3<f32>(0.0, h, 0.0));
    let dz = distance_at(p + vec3<f32>(0.0, 0.0, h)) - distance_at(p - vec3<f32>(0.0, 0.0, h));
    return normalize_or_zero(vec3<f32>(dx, dy, dz));
}

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let g = id.x + id.y * groups.x * 64u;
    if g >= u.guides {
        return;
    }
    let n = u.points;
    let base = g * n;
    let dt = u.dt;
    let keep = clamp(1.0 - u.damping * dt, 0.0, 1.0);
    let toward_wind = clamp(u.drag * dt, 0.0, 1.0);
    let s = max(u.substeps, 1u);
    var q_to = u.to_rotation;
    if dot(u.from_rotation, q_to) < 0.0 {
        q_to = -q_to;
    }
    for (var k = 1u; k <= s; k++) {
        let a = f32(k) / f32(s);
        var q = u.from_rotation * (1.0 - a) + q_to * a;
        if dot(q, q) > 0.0 {
            q = normalize(q);
        } else {
            q = u.from_rotation;
        }
        let tr = mix(u.from_translation, u.to_translation, a);
        let t = f32(u.first_step + k - 1u) * dt;
        let wind_step = u.wind * (1.0 + u.gust_strength * gust(t * u.gust_frequency)) * dt;
        let accel = (u.gravity - rotate(q, u.gravity)) * dt * dt;
        // 1. The root rides on the scalp.
        let root = rotate(q, rest_points[base].xyz) + tr;
        positions[base] = vec4<f32>(root, 0.0);
        previous[base] = vec4<f32>(root, 0.0);
        // 2. Verlet.
        for (var i = 1u; i < n; i++) {
            let x = positions[base + i].xyz;
            var v = (x - previous[base + i].xyz) * keep;
            v = v + (wind_step - v) * toward_wind;
            previous[base + i] = vec4<f32>(x, 0.0);
            positions[base + i] = vec4<f32>(x + v + accel, 0.0);
        }
        // 3. Global shape.
        for (var i = 1u; i < n; i++) {
            let goal = rotate(q, rest_points[base + i].xyz) + tr;
            let x = positions[base + i].xyz;
            positions[base + i] = vec4<f32>(x + (goal - x) * u.global_stiffness, 0.0);
        }
        // 4. Local shape, root to tip.
        var parent_now = rotate(q, rest_normals[g].xyz);
        var parent_rest = parent_now;
        for (var i = 1u; i < n; i++) {
            let p0 = positions[base + i - 1u].xyz;
            let seg_rest = rotate(q, rest_points[base + i].xyz - rest_points[base + i - 1u].xyz);
            let goal = p0 + rotate(arc(parent_rest, parent_now), seg_rest);
            var x = positions[base + i].xyz;
            x = x + (goal - x) * u.local_stiffness;
            positions[base + i] = vec4<f32>(x, 0.0);
            parent_rest = normalize_or_zero(seg_rest);
            parent_now = normalize_or_zero(x - p0);
        }
        // 5. Collision, 6. follow the leader.
        let qi = conjugate(q);
        for (var i = 1u; i < n; i++) {
            var x = positions[base + i].xyz;
            if u.has_sdf != 0u {
                let local = rotate(qi, x - tr);
                let depth = min(rest_points[base + i].w, u.margin) - distance_at(local);
                if depth > 0.0 {
                    let normal = rotate(q, gradient_at(local));
                    x = x + normal * depth;
                    let v = x - previous[base + i].xyz;
                    let vn = dot(v, normal);
                    let tangential = v - normal * vn;
                    let v2 = tangential * (1.0 - u.friction) + normal * max(vn, 0.0);
                    previous[base + i] = vec4<f32>(x - v2, 0.0);
                }
            }
            let p0 = positions[base + i - 1u].xyz;
            let length_rest = length(rest_points[base + i].xyz - rest_points[base + i - 1u].xyz);
            var dir = normalize_or_zero(x - p0);
            if all(dir == vec3<f32>(0.0)) {
                dir = normalize_or_zero(rotate(q, rest_points[base + i].xyz - rest_points[base + i - 1u].xyz));
            }
            positions[base + i] = vec4<f32>(p0 + dir * length_rest, 0.0);
        }
    }
}
