// Hair radiance at one point: position, tangent, fibre offset h, the strand's look there (look_at: colour, absorption,
// roughness) and the light's transmittance in; linear radiance (before opacity) out.
// shade_multiple adds the physical model's dual scattering (h-independent: once per point, not per Gauss-Legendre node).
// Shared by the per-fragment path (ribbon.wgsl) and the per-vertex path (shade_strands.wgsl); reads the stage's `frame` uniforms.
// The model and the rate are pipeline constants, not uniforms: the driver then drops the models a pipeline does not use
// (on lavapipe a fragment stage carrying all three, even behind a uniform branch, costs about 2.5x one that carries one).

// 0 Kajiya-Kay, 1 seed Marschner, 2 physical.
override SHADING_MODEL: u32 = 1u;
// 0: per fragment; 1: per strand vertex (shade_strands), interpolated.
override SHADING_RATE: u32 = 0u;
// 1: the physical model adds dual scattering (shading/dual.wgsl); a constant, so that off costs nothing.
override MULTIPLE_SCATTERING: u32 = 0u;

// The light's transmittance is looked up at every shadows.vertex_step-th strand vertex and the tip
// (shadow_strands.wgsl); vertex k of a strand of v takes it from grid vertices lo and hi, weight t on hi.
struct TransmittanceSpan {
    lo: u32,
    hi: u32,
    t: f32,
}

fn transmittance_span(k: u32, v: u32) -> TransmittanceSpan {
    let step = max(frame.shadow_vertex_step, 1u);
    // A grid vertex reads only its own value (the stage may look up no others: shadow_strands.wgsl).
    if (k % step == 0u || k + 1u >= v) {
        return TransmittanceSpan(k, k, 0.0);
    }
    let lo = (k / step) * step;
    let hi = min(lo + step, v - 1u);
    return TransmittanceSpan(lo, hi, select(0.0, f32(k - lo) / f32(max(hi - lo, 1u)), hi > lo));
}

fn safe_normalize(x: vec3<f32>, fallback: vec3<f32>) -> vec3<f32> {
    let len2 = dot(x, x);
    return select(fallback, x * inverseSqrt(max(len2, 1e-30)), len2 > 1e-30);
}

// A strand's look at one point: its colour and roughness channel (interpolate.wgsl's StrandAttr at the root, or the
// vertex's own VertexLook where the guides carry one along them) with the root-to-tip change. Mirror of src/twin/color.rs (Look, Tip::look_at).
struct StrandLook {
    color: vec3<f32>,
    sigma_a: vec3<f32>,
    roughness: f32,
}

// A look at `u` along its strand (0 root, 1 tip): colour and absorption blended toward the tip's by
// tip_blend x smoothstep(tip_start, 1, u).
fn tip_look(look: StrandLook, u: f32) -> StrandLook {
    let x = clamp((u - frame.tip_start) / max(1.0 - frame.tip_start, 1e-6), 0.0, 1.0);
    let w = frame.tip_blend * x * x * (3.0 - 2.0 * x);
    return StrandLook(mix(look.color, frame.tip_color, w), mix(look.sigma_a, frame.tip_sigma_a, w), look.roughness);
}

// The look of strand `attr` at `u` along it: its root look with the root-to-tip change.
fn look_at(attr: StrandAttr, u: f32) -> StrandLook {
    return tip_look(StrandLook(attr.color, attr.sigma_a, attr.roughness), u);
}

// The look of a vertex with its own (the guides carry one along them) with the root-to-tip change.
fn vertex_look_at(look: VertexLook, u: f32) -> StrandLook {
    return tip_look(StrandLook(look.color, look.sigma_a, look.roughness), u);
}

// The physical model's parameters for a strand of this look (its absorption, its roughness multiplier).
fn physical_params_of(look: StrandLook) -> PhysicalParams {
    return PhysicalParams(min(frame.beta_m * look.roughness, 1.0), min(frame.beta_n * look.roughness, 1.0), frame.alpha_deg, frame.eta, look.sigma_a, 0.0);
}

fn shade_point(position: vec3<f32>, tangent: vec3<f32>, h: f32, look: StrandLook, transmittance: f32) -> vec3<f32> {
    let v = safe_normalize(frame.camera_position - position, vec3<f32>(0.0, 0.0, 1.0));
    let l = safe_normalize(frame.light_position - position, v);
    let t = safe_normalize(tangent, vec3<f32>(0.0, 1.0, 0.0));
    // Every model is linear in the light, so the transmittance scales the light.
    let light = frame.light_color * frame.light_intensity * transmittance;
    // A rougher strand has a wider specular lobe: the exponents go as 1 / roughness^2 (src/twin/hair.rs MIN_ROUGHNESS2).
    let r2 = max(look.roughness * look.roughness, 1e-3);
    if (SHADING_MODEL == 0u) {
        return kajiya_kay_shade(t, l, v, look.color, light, KajiyaKayParams(frame.ka, frame.kd, frame.ks, frame.kajiya_kay_p / r2));
    }
    if (SHADING_MODEL == 1u) {
        return seed_marschner_shade(t, l, v, look.color, light, SeedMarschnerParams(frame.ka, frame.kd, frame.ks, frame.alpha_r_deg, frame.beta_r / r2));
    }
    return physical_shade(t, l, v, clamp(h, -1.0, 1.0), light, physical_params_of(look));
}

// A strand point in the physical model's hair frame (wo towards the viewer, wi towards the light) with its look's
// lobes: where the average across the width and dual scattering both start.
struct PhysicalPoint {
    lobes: PhysicalLobes,
    wo: vec3<f32>,
    wi: vec3<f32>,
}

fn physical_point(position: vec3<f32>, tangent: vec3<f32>, look: StrandLook) -> PhysicalPoint {
    let v = safe_normalize(frame.camera_position - position, vec3<f32>(0.0, 0.0, 1.0));
    let l = safe_normalize(frame.light_position - position, v);
    let t = safe_normalize(tangent, vec3<f32>(0.0, 1.0, 0.0));
    let hf = physical_frame(t, v);
    let wo = vec3<f32>(dot(v, hf[0]), dot(v, hf[1]), dot(v, hf[2]));
    let wi = vec3<f32>(dot(l, hf[0]), dot(l, hf[1]), dot(l, hf[2]));
    return PhysicalPoint(physical_lobes(physical_params_of(look)), wo, wi);
}

// Dual scattering at a physical point, given the light's direct transmittance there (which also counts the crossings
// in front).
fn dual_at(p: PhysicalPoint, transmittance: f32) -> vec3<f32> {
    return frame.light_color * frame.light_intensity * dual_shade(p.lobes, frame.alpha_deg, frame.crossing_opacity, p.wo, p.wi, transmittance);
}

// The multiply scattered radiance at a point (0 unless the physical model has dual scattering on): the light's
// direct transmittance (shadow_lookup; 1 without shadows) in, which also counts the crossings in front.
fn shade_multiple(position: vec3<f32>, tangent: vec3<f32>, look: StrandLook, transmittance: f32) -> vec3<f32> {
    if (SHADING_MODEL != 2u || MULTIPLE_SCATTERING == 0u) {
        return vec3<f32>(0.0);
    }
    return dual_at(physical_point(position, tangent, look), transmittance);
}

// A strand vertex standing for its whole width (shade_strands.wgsl): the physical model's mean over the offset h in
// [-1, 1] by 8-point Gauss-Legendre, in symmetric pairs (weights sum to 2; the mean halves the sum), its h-independent
// terms (the point, the lobes, M_p) evaluated once, plus its dual scattering once; the other models do not depend on
// h. CPU twin: src/twin/hair.rs shade_vertex (which evaluates every node whole).
fn shade_vertex(position: vec3<f32>, tangent: vec3<f32>, look: StrandLook, transmittance: f32) -> vec3<f32> {
    if (SHADING_MODEL != 2u) {
        return shade_point(position, tangent, 0.0, look, transmittance);
    }
    let p = physical_point(position, tangent, look);
    let light = frame.light_color * frame.light_intensity * transmittance;
    let angles = physical_angles(p.lobes, p.wo, p.wi);
    let x = array<f32, 4>(0.1834346425, 0.5255324099, 0.7966664774, 0.9602898565);
    let w = array<f32, 4>(0.3626837834, 0.3137066459, 0.2223810345, 0.1012285363);
    var c = vec3<f32>(0.0);
    for (var k = 0u; k < 4u; k++) {
        c += w[k] * (physical_eval_at(p.lobes, angles, -x[k]) * light + physical_eval_at(p.lobes, angles, x[k]) * light);
    }
    c = c * 0.5;
    if (MULTIPLE_SCATTERING != 0u) {
        c += dual_at(p, transmittance);
    }
    return c;
}
