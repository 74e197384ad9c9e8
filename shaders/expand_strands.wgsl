// Expansion stage: interpolated strand vertices, attributes and per-vertex radiance + one camera's frame uniforms in, both corners of every ribbon vertex (clip position; radiance and coverage packed as half floats) out.
// Runs once per camera per frame (the light's, then the eye's), on every core, so the raster passes that follow
// (Z0, opacity, each peel layer) pull two values per vertex instead of rebuilding the ribbon in the single-threaded vertex stage.
// Ribbon vertex j = 2 x strand vertex + (side + 1) / 2, the order of the strip vs_ribbon draws.

@group(0) @binding(0) var<uniform> frame: FrameUniforms;
@group(1) @binding(0) var<storage, read> expand_vertices: array<StrandVertex>;
@group(1) @binding(1) var<storage, read> expand_attrs: array<StrandAttr>;
@group(1) @binding(2) var<storage, read> expand_colors: array<vec4<f32>>;
@group(1) @binding(3) var<storage, read_write> expand_clip: array<vec4<f32>>;
@group(1) @binding(4) var<storage, read_write> expand_payload: array<vec2<u32>>;

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    // Dispatched as rows of at most 65,535 workgroups (the per-dimension limit): vertex i = x + y x row.
    let i = id.x + id.y * groups.x * 64u;
    if (i >= arrayLength(&expand_vertices)) {
        return;
    }
    let v = frame.vertices;
    let sv = expand_vertices[i];
    let root_radius = expand_attrs[i / v].radius;
    let u = f32(i % v) / f32(v - 1u);
    let color = expand_colors[i].xyz;
    for (var s = 0u; s < 2u; s++) {
        let c = ribbon_corner(sv, root_radius, u, select(-1.0, 1.0, s == 1u));
        expand_clip[2u * i + s] = c.clip;
        expand_payload[2u * i + s] = vec2<u32>(pack2x16float(color.xy), pack2x16float(vec2<f32>(color.z, c.coverage)));
    }
}
