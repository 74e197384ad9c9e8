// Dual scattering for the physical model (Zinke et al. 2008): hair-frame directions and the light's direct transmittance (which also counts the crossings in front) in; the multiply scattered radiance per unit light (pbrt's f |cos theta_i|) out. Reads the per-fibre table `frame.dual`.
//
// CPU twin: src/twin/shading/dual.rs (`dual_x` here is `dual::x` there; its module docs say what is Zinke's and what is comb's).
// Needs common.wgsl, physical.wgsl and a `frame: FrameUniforms` global.

const DUAL_BINS: u32 = 16u;
const DUAL_PER_BIN: u32 = 6u;
const DUAL_D_F: f32 = 0.7;
const DUAL_D_B: f32 = 0.7;
const DUAL_V_MIN: f32 = 1e-4;
const DUAL_V_MAX: f32 = 100.0;
const DUAL_MAX_OPACITY: f32 = 0.9999;

// Keep in sync with src/twin/shading/dual.rs (Fibre). Not host-shared.
struct DualFibre {
    a_f: vec3<f32>,
    alpha_f: f32,
    a_b: vec3<f32>,
    alpha_b: f32,
    beta_f2: f32,
    beta_b2: f32,
    lobe0: vec3<f32>,
    lobe1: vec3<f32>,
    lobe2: vec3<f32>,
    lobe3: vec3<f32>,
}

fn dual_luminance(c: vec3<f32>) -> f32 {
    return 0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z;
}

fn dual_shift(p: u32, alpha_rad: f32) -> f32 {
    var shifts = array<f32, 4>(2.0 * alpha_rad, -alpha_rad, -4.0 * alpha_rad, 0.0);
    return shifts[p];
}

fn dual_lookup(sin_theta: f32) -> DualFibre {
    let x = min(abs(sin_theta), 1.0) * f32(DUAL_BINS - 1u);
    let i = min(u32(floor(x)), DUAL_BINS - 2u);
    let t = x - f32(i);
    let a = i * DUAL_PER_BIN;
    let b = a + DUAL_PER_BIN;
    let af = mix(frame.dual[a], frame.dual[b], t);
    let ab = mix(frame.dual[a + 1u], frame.dual[b + 1u], t);
    let l0 = mix(frame.dual[a + 2u], frame.dual[b + 2u], t);
    let l1 = mix(frame.dual[a + 3u], frame.dual[b + 3u], t);
    let l2 = mix(frame.dual[a + 4u], frame.dual[b + 4u], t);
    let l3 = mix(frame.dual[a + 5u], frame.dual[b + 5u], t);
    return DualFibre(af.xyz, af.w, ab.xyz, ab.w, l0.w, l1.w, l0.xyz, l1.xyz, l2.xyz, l3.xyz);
}

// M_p at variance v with theta_o tilted by delta.
fn dual_m_shifted(cos_i: f32, sin_i: f32, sin_o: f32, cos_o: f32, delta: f32, v: f32) -> f32 {
    let sd = sin(delta);
    let cd = cos(delta);
    let s = sin_o * cd - cos_o * sd;
    let c = abs(cos_o * cd + sin_o * sd);
    return physical_mp(cos_i, c, sin_i, s, clamp(v, DUAL_V_MIN, DUAL_V_MAX));
}

// Zinke's back-scattering (A_b, Delta_b, sigma_b^2), clamped finite.
struct DualBack {
    a_b: vec3<f32>,
    delta: f32,
    var_b: f32,
}

fn dual_back_scattering(f: DualFibre) -> DualBack {
    let af2 = f.a_f * f.a_f;
    let den = max(vec3<f32>(1.0) - af2, vec3<f32>(1e-3));
    let ab = f.a_b;
    let ab3 = ab * ab * ab;
    let a_b = min(ab * af2 / den + ab3 * af2 / (den * den * den), vec3<f32>(1.0));
    let lf = clamp(dual_luminance(f.a_f), 0.0, 0.999);
    let lb = max(dual_luminance(f.a_b), 0.0);
    let d = max(1.0 - lf * lf, 1e-3);
    let delta = f.alpha_b * (1.0 - 2.0 * lb * lb / (d * d)) + f.alpha_f * (2.0 * d * d + 4.0 * lf * lf * lb * lb) / (d * d * d);
    let bf = sqrt(max(f.beta_f2, 0.0));
    let bb = sqrt(max(f.beta_b2, 0.0));
    let lb3 = lb * lb * lb;
    let num = (1.0 + DUAL_D_B * lf * lf) * (lb * sqrt(2.0 * bf * bf + bb * bb) + lb3 * sqrt(2.0 * bf * bf + 3.0 * bb * bb));
    let sigma = num / max(lb + lb3 * (2.0 * bf + 3.0 * bb), 1e-6);
    return DualBack(a_b, clamp(delta, -0.25, 0.25), clamp(sigma * sigma, DUAL_V_MIN, DUAL_V_MAX));
}

fn dual_strand_depth(opacity: f32) -> f32 {
    return -log(1.0 - clamp(opacity, 0.0, DUAL_MAX_OPACITY));
}

// The crossings in front of a point, counted from the light's direct transmittance: each passes 1 - opacity, so
// n = ln T / ln(1 - opacity). Not the maps' mean optical depth: under the level of detail the light's maps hold fewer,
// wider strands whose transmittance is every strand's (lod.rs carried_alpha) but whose optical depth is not (a kept
// crossing saturates), and a texel's or a PCF footprint's mean depth overstates the count by Jensen's inequality.
// No light at all (the scalp blocks it) is the cap, 1e4: none of it is forward-scattered either.
fn dual_crossings(t_direct: f32, opacity: f32) -> f32 {
    let n = min(-log(clamp(t_direct, 1e-30, 1.0)) / max(dual_strand_depth(opacity), 1e-6), 1e4);
    return select(n, 1e4, !(t_direct > 0.0));
}

fn dual_shade(lobes: PhysicalLobes, alpha_deg: f32, opacity: f32, wo: vec3<f32>, wi: vec3<f32>, t_direct: f32) -> vec3<f32> {
    let sin_i = clamp(wi.x, -1.0, 1.0);
    let sin_o = clamp(wo.x, -1.0, 1.0);
    let cos_i = sqrt(max(1.0 - sin_i * sin_i, 0.0));
    let cos_o = sqrt(max(1.0 - sin_o * sin_o, 0.0));
    let f = dual_lookup(sin_i);
    let back = dual_back_scattering(f);
    let phi = physical_azimuth(wi) - physical_azimuth(wo);
    // Direct light, back-scattered by the hair around the point.
    let direct_back = back.a_b * (dual_m_shifted(cos_i, sin_i, sin_o, cos_o, back.delta, back.var_b) * (1.0 + cos(phi)) / SHADING_TWO_PI);
    var out = clamp(t_direct, 0.0, 1.0) * DUAL_D_B * direct_back;
    // Forward-scattered light: n crossings in front, each passing 1 - opacity (1 - a_f).
    let n = dual_crossings(t_direct, opacity);
    // No light at all (the scalp blocks it): none reaches the point scattered forward either (not left to the count's cap:
    // faint crossings, opacity near 0, pass nearly all of it even over 1e4 of them).
    if (n > 0.0 && t_direct > 0.0) {
        let c = max(vec3<f32>(1.0) - clamp(opacity, 0.0, DUAL_MAX_OPACITY) * (vec3<f32>(1.0) - clamp(f.a_f, vec3<f32>(0.0), vec3<f32>(1.0))), vec3<f32>(1e-6));
        let scattered = max(exp(log(c) * n) - vec3<f32>(t_direct), vec3<f32>(0.0));
        let spread = n * f.beta_f2;
        let alpha = alpha_deg * SHADING_DEG_TO_RAD;
        let fs = f.lobe0 * dual_m_shifted(cos_i, sin_i, sin_o, cos_o, dual_shift(0u, alpha), lobes.v[0] + spread)
            + f.lobe1 * dual_m_shifted(cos_i, sin_i, sin_o, cos_o, dual_shift(1u, alpha), lobes.v[1] + spread)
            + f.lobe2 * dual_m_shifted(cos_i, sin_i, sin_o, cos_o, dual_shift(2u, alpha), lobes.v[2] + spread)
            + f.lobe3 * dual_m_shifted(cos_i, sin_i, sin_o, cos_o, dual_shift(3u, alpha), lobes.v[3] + spread);
        let back_spread = back.a_b * dual_m_shifted(cos_i, sin_i, sin_o, cos_o, back.delta, back.var_b + spread);
        out += scattered * DUAL_D_F * (fs + DUAL_D_B * back_spread) / SHADING_TWO_PI;
    }
    return out;
}
