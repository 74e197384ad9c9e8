// Vertex shading stage (shading.rate = vertex): interpolated strand vertices, attributes (the look, or each vertex's own) and the light's transmittance (at every shadows.vertex_step-th vertex, interpolated between) in, one linear radiance per strand vertex out.
// Runs once per frame, so every hair pass (each peel layer) interpolates a colour instead of evaluating the model per fragment.
// The physical model depends on the offset h across the fibre; a strand vertex stands for the whole width, so it averages h over [-1, 1]
// with 8-point Gauss-Legendre (hair.wgsl shade_vertex): the lobes near the fibre's edges are far from polynomial, and 2 points (exact
// for cubics) came out 6.5 % darker than a dense average over random directions, 8 points 0.3 % (src/twin/hair.rs). The other models
// do not depend on h.

@group(0) @binding(0) var<uniform> frame: FrameUniforms;
@group(1) @binding(0) var<storage, read> shade_vertices: array<StrandVertex>;
@group(1) @binding(1) var<storage, read> shade_attrs: array<StrandAttr>;
@group(1) @binding(2) var<storage, read> shade_transmittance: array<f32>;
@group(1) @binding(3) var<storage, read> shade_instance: StrandInstance;
// Every vertex's own look when the guides carry one along them; one unused element otherwise (passes/interpolate.rs).
@group(1) @binding(4) var<storage, read> shade_looks: array<VertexLook>;
// One bit per strand: not drawn by the camera (the occlusion pass's verdict; lod.wgsl camera_exponent).
@group(1) @binding(5) var<storage, read> shade_hidden: array<u32>;
@group(1) @binding(6) var<storage, read_write> shade_out: array<vec4<f32>>;

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    // Dispatched as rows of at most 65,535 workgroups (the per-dimension limit): invocation j = x + y x row, one per vertex
    // the ribbons draw (every vertex_step-th of each strand and the tip, render/ribbon.rs drawn_vertices), so no
    // invocation idles on a skipped vertex.
    let j = id.x + id.y * groups.x * 64u;
    let inst = shade_instance;
    let v = frame.vertices;
    let step = max(max(frame.vertex_step, inst.vertex_step), 1u);
    let drawn = (v - 1u + step - 1u) / step + 1u;
    let strand = j / drawn;
    if (strand >= arrayLength(&shade_out) / v) {
        return;
    }
    let i = strand * v + min((j % drawn) * step, v - 1u);
    // A strand the camera does not draw (thinned out, outside its view, or wholly behind the scalp) is not shaded.
    if (camera_exponent(shade_attrs[strand], inst, shade_hidden[strand >> 5u], strand) <= 0.0) {
        return;
    }
    var sv = shade_vertices[i];
    sv.position = instance_point(inst, sv.position);
    sv.tangent = instance_direction(inst, sv.tangent);
    let u = f32(i % frame.vertices) / f32(max(frame.vertices, 2u) - 1u);
    var look = look_at(shade_attrs[i / frame.vertices], u);
    if (arrayLength(&shade_looks) > 1u) {
        look = vertex_look_at(shade_looks[i], u);
    }
    var transmittance = 1.0;
    if (frame.shadow_enabled != 0u) {
        let v = frame.vertices;
        let span = transmittance_span(i % v, v);
        let base = i - i % v;
        transmittance = mix(shade_transmittance[base + span.lo], shade_transmittance[base + span.hi], span.t);
    }
    shade_out[i] = vec4<f32>(shade_vertex(sv.position, sv.tangent, look, transmittance), 1.0);
}
