// Strand shadow stage: interpolated strand vertices + deep opacity maps in, one transmittance per strand vertex out.
// Runs once per frame after the maps, so every hair pass (each peel layer) reads a value instead of doing (2r + 1)^2 PCF lookups per fragment.

@group(0) @binding(0) var<uniform> frame: FrameUniforms;
@group(1) @binding(0) var<storage, read> shadow_vertices: array<StrandVertex>;
@group(1) @binding(1) var<storage, read_write> shadow_out: array<f32>;

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    // Dispatched as rows of at most 65,535 workgroups (the per-dimension limit): vertex i = x + y x row.
    let i = id.x + id.y * groups.x * 64u;
    if (i >= arrayLength(&shadow_out)) {
        return;
    }
    shadow_out[i] = shadow_lookup(shadow_vertices[i].position);
}
