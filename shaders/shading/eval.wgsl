// Shading evaluation stage (tests only): a list of (model, t, l, v, h, colour, light, parameters) in, one RGB radiance per entry out.
// Lets tests compare the WGSL shading models with their CPU twins. Mirror of ShadingEvalInput in src/gpu/types.rs.

struct ShadingEvalInput {
    t: vec3<f32>,
    h: f32,
    l: vec3<f32>,
    model: u32,
    v: vec3<f32>,
    ka: f32,
    color: vec3<f32>,
    kd: f32,
    light: vec3<f32>,
    ks: f32,
    sigma_a: vec3<f32>,
    kajiya_kay_p: f32,
    alpha_r_deg: f32,
    beta_r: f32,
    beta_m: f32,
    beta_n: f32,
    alpha_deg: f32,
    eta: f32,
    _pad0: f32,
    _pad1: f32,
}

@group(0) @binding(0) var<storage, read> eval_inputs: array<ShadingEvalInput>;
@group(0) @binding(1) var<storage, read_write> eval_outputs: array<vec4<f32>>;

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    let i = id.x;
    if (i >= arrayLength(&eval_inputs)) {
        return;
    }
    let e = eval_inputs[i];
    var rgb = vec3<f32>(0.0);
    if (e.model == 0u) {
        rgb = kajiya_kay_shade(e.t, e.l, e.v, e.color, e.light, KajiyaKayParams(e.ka, e.kd, e.ks, e.kajiya_kay_p));
    } else if (e.model == 1u) {
        rgb = seed_marschner_shade(e.t, e.l, e.v, e.color, e.light, SeedMarschnerParams(e.ka, e.kd, e.ks, e.alpha_r_deg, e.beta_r));
    } else {
        rgb = physical_shade(e.t, e.l, e.v, e.h, e.light, PhysicalParams(e.beta_m, e.beta_n, e.alpha_deg, e.eta, e.sigma_a, 0.0));
    }
    eval_outputs[i] = vec4<f32>(rgb, 0.0);
}
