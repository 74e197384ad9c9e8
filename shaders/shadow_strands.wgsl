// Strand shadow stage: interpolated strand vertices + deep opacity maps in, one transmittance per strand vertex the light drew (shadows.vertex_step) out.
// Runs once per frame after the maps, so every hair pass (each peel layer) reads a value instead of doing (2r + 1)^2 PCF lookups per fragment.

@group(0) @binding(0) var<uniform> frame: FrameUniforms;
@group(1) @binding(0) var<storage, read> shadow_vertices: array<StrandVertex>;
@group(1) @binding(1) var<storage, read> shadow_attrs: array<StrandAttr>;
@group(1) @binding(2) var<storage, read> shadow_instance: StrandInstance;
@group(1) @binding(3) var<storage, read> shadow_hidden: array<u32>;
@group(1) @binding(4) var<storage, read_write> shadow_out: array<f32>;

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    // Dispatched as rows of at most 65,535 workgroups (the per-dimension limit): invocation j = x + y x row,
    // one per grid vertex: every shadows.vertex_step-th of each strand and the tip (render/ribbon.rs drawn_vertices);
    // the hair stages interpolate between them (transmittance_span). Where the camera draws every n-th vertex of its
    // placement and n is a multiple of the light's step, each vertex it draws is a grid vertex and reads only its own
    // value, so only those are looked up (passes/shadow_lookup.rs lookup_step).
    let j = id.x + id.y * groups.x * 64u;
    let v = frame.vertices;
    let light = max(frame.shadow_vertex_step, 1u);
    let camera = max(max(frame.vertex_step, shadow_instance.vertex_step), 1u);
    let step = select(light, camera, camera % light == 0u);
    let drawn = (v - 1u + step - 1u) / step + 1u;
    let i = (j / drawn) * v + min((j % drawn) * step, v - 1u);
    if (j / drawn >= arrayLength(&shadow_out) / v) {
        return;
    }
    // A strand the camera does not draw (thinned out, outside its view, or wholly behind the scalp) is never looked up.
    let strand = j / drawn;
    if (camera_exponent(shadow_attrs[strand], shadow_instance, shadow_hidden[strand >> 5u], strand) <= 0.0) {
        return;
    }
    shadow_out[i] = shadow_lookup(instance_point(shadow_instance, shadow_vertices[i].position));
}
