// Physically based hair fibre scattering, pbrt-v4's HairBxDF (d'Eon 2011 M_p, Chiang 2016 N_p, Fresnel A_p, p = 0..3, cuticle tilt): in, unit tangent t, unit directions to the light l and viewer v, offset h across the fibre, light colour*intensity and PhysicalParams; out, linear RGB radiance f(wo, wi)|cos theta_i|*light. Needs common.wgsl.
//
// CPU twin: src/twin/shading/physical.rs (keep in sync with
// src/twin/shading/*.rs: WGSL `physical_x` is Rust `physical::x`; the module
// docs there list every guard added to pbrt's math). Hair frame: x along the fibre,
// z = the fibre normal facing the viewer, y = z cross x; h is measured along y.

const PHYSICAL_P_MAX: i32 = 3;
const PHYSICAL_BETA_MIN: f32 = 0.01;
const PHYSICAL_MIN_COS: f32 = 1e-6;
const PHYSICAL_AXIS_EPS2: f32 = 1e-12;
const PHYSICAL_COLOR_MIN: f32 = 1e-6;
const PHYSICAL_SQRT_PI_OVER_8: f32 = 0.626657069;
const PHYSICAL_LN_TWO_PI: f32 = 1.8378770664093453;
const PHYSICAL_MIN_POSITIVE: f32 = 1.17549435e-38;

// Keep in sync with src/twin/shading/physical.rs (PhysicalParams, #[repr(C)]).
struct PhysicalParams {
    beta_m: f32,
    beta_n: f32,
    alpha_deg: f32,
    eta: f32,
    sigma_a: vec3<f32>,
    // Padding (src/twin/shading/physical.rs has it too); the model has no ambient term.
    _pad: f32,
}

// Keep in sync with src/twin/shading/physical.rs (HairLobes). Not host-shared.
struct PhysicalLobes {
    v: vec4<f32>,
    s: f32,
    sin2k_alpha: vec3<f32>,
    cos2k_alpha: vec3<f32>,
    eta: f32,
    sigma_a: vec3<f32>,
}

// Chiang et al. 2016 colour -> sigma_a fit (pbrt SigmaAFromReflectance).
fn physical_sigma_a_from_color(color: vec3<f32>, beta_n: f32) -> vec3<f32> {
    let bn = clamp(beta_n, 0.0, 1.0);
    let bn2 = bn * bn;
    let bn3 = bn2 * bn;
    let bn4 = bn2 * bn2;
    let bn5 = bn4 * bn;
    let denom = 5.969 - 0.215 * bn + 2.532 * bn2 - 10.73 * bn3 + 5.574 * bn4 + 0.245 * bn5;
    let c = clamp(color, vec3<f32>(PHYSICAL_COLOR_MIN), vec3<f32>(1.0));
    let x = log(c) / denom;
    return x * x;
}

// Melanin concentrations -> sigma_a (pbrt SigmaAFromConcentration).
fn physical_sigma_a_from_melanin(eumelanin: f32, pheomelanin: f32) -> vec3<f32> {
    let eumelanin_sigma_a = vec3<f32>(0.419, 0.697, 1.37);
    let pheomelanin_sigma_a = vec3<f32>(0.187, 0.4, 1.05);
    return max(eumelanin, 0.0) * eumelanin_sigma_a + max(pheomelanin, 0.0) * pheomelanin_sigma_a;
}

// pbrt's HairBxDF constructor: variances, logistic scale, tilt terms.
fn physical_lobes(params: PhysicalParams) -> PhysicalLobes {
    let bm = clamp(params.beta_m, PHYSICAL_BETA_MIN, 1.0);
    let bn = clamp(params.beta_n, PHYSICAL_BETA_MIN, 1.0);
    // Longitudinal variance from beta_m.
    let bm2 = bm * bm;
    let bm4 = bm2 * bm2;
    let bm5 = bm4 * bm;
    let bm10 = bm5 * bm5;
    let bm20 = bm10 * bm10;
    let v_root = 0.726 * bm + 0.812 * bm2 + 3.7 * bm20;
    let v0 = v_root * v_root;
    // Azimuthal logistic scale from beta_n.
    let bn2 = bn * bn;
    let bn4 = bn2 * bn2;
    let bn5 = bn4 * bn;
    let bn10 = bn5 * bn5;
    let bn20 = bn10 * bn10;
    let bn22 = bn20 * bn2;
    let s = PHYSICAL_SQRT_PI_OVER_8 * (0.265 * bn + 1.194 * bn2 + 5.372 * bn22);
    // sin/cos of alpha, 2 alpha, 4 alpha by double angles.
    let sin0 = sin(params.alpha_deg * SHADING_DEG_TO_RAD);
    let cos0 = shading_safe_sqrt(1.0 - sin0 * sin0);
    let sin1 = 2.0 * cos0 * sin0;
    let cos1 = cos0 * cos0 - sin0 * sin0;
    let sin2 = 2.0 * cos1 * sin1;
    let cos2 = cos1 * cos1 - sin1 * sin1;
    return PhysicalLobes(
        vec4<f32>(v0, 0.25 * v0, 4.0 * v0, 4.0 * v0),
        s,
        vec3<f32>(sin0, sin1, sin2),
        vec3<f32>(cos0, cos1, cos2),
        max(params.eta, 1.0),
        max(params.sigma_a, vec3<f32>(0.0)),
    );
}

// I0(x): the first 10 terms of sum_i (x^2/4)^i / (i!)^2.
fn physical_i0(x: f32) -> f32 {
    let q = x * x * 0.25;
    var term = 1.0;
    var val = 1.0;
    for (var i = 1; i < 10; i++) {
        term *= q / f32(i * i);
        val += term;
    }
    return val;
}

// ln I0(x), asymptotic for x > 12.
fn physical_log_i0(x: f32) -> f32 {
    if (x > 12.0) {
        return x + 0.5 * (-PHYSICAL_LN_TWO_PI + log(1.0 / x) + 1.0 / (8.0 * x));
    }
    return log(physical_i0(x));
}

// Longitudinal scattering M_p (d'Eon 2011), log form for v <= 0.1.
fn physical_mp(cos_theta_i: f32, cos_theta_o: f32, sin_theta_i: f32, sin_theta_o: f32, v: f32) -> f32 {
    let a = cos_theta_i * cos_theta_o / v;
    let b = sin_theta_i * sin_theta_o / v;
    if (v <= 0.1) {
        return exp(physical_log_i0(a) - b - 1.0 / v + 0.6931 + log(1.0 / (2.0 * v)));
    }
    return (exp(-b) * physical_i0(a)) / (sinh(1.0 / v) * 2.0 * v);
}

// Dielectric Fresnel reflectance, unpolarised (pbrt-v4 FrDielectric).
fn physical_fr_dielectric(cos_theta_i: f32, eta_in: f32) -> f32 {
    var cos_i = clamp(cos_theta_i, -1.0, 1.0);
    var eta = eta_in;
    // Potentially flip the interface orientation.
    if (cos_i < 0.0) {
        eta = 1.0 / eta;
        cos_i = -cos_i;
    }
    // Snell's law; total internal reflection.
    let sin2_i = 1.0 - cos_i * cos_i;
    let sin2_t = sin2_i / (eta * eta);
    if (sin2_t >= 1.0) {
        return 1.0;
    }
    let cos_t = shading_safe_sqrt(1.0 - sin2_t);
    let r_parl = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
    let r_perp = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
    return (r_parl * r_parl + r_perp * r_perp) / 2.0;
}

// Attenuation A_p, p = 0..3 (pbrt Ap).
fn physical_ap(cos_theta_o: f32, eta: f32, h: f32, transmittance: vec3<f32>) -> array<vec3<f32>, 4> {
    // p = 0: reflection at the first intersection.
    let cos_gamma_o = shading_safe_sqrt(1.0 - h * h);
    let cos_theta = cos_theta_o * cos_gamma_o;
    let f = physical_fr_dielectric(cos_theta, eta);
    let ap0 = vec3<f32>(f);
    // p = 1: two transmissions.
    let ap1 = (1.0 - f) * (1.0 - f) * transmittance;
    // p = 2: one more internal reflection.
    let ap2 = ap1 * transmittance * f;
    // p >= 3: geometric series of further internal reflections, 0 where T f = 1.
    let denom = vec3<f32>(1.0) - transmittance * f;
    let ap3 = select(
        vec3<f32>(0.0),
        ap2 * f * transmittance / max(denom, vec3<f32>(PHYSICAL_MIN_POSITIVE)),
        denom > vec3<f32>(0.0),
    );
    return array<vec3<f32>, 4>(ap0, ap1, ap2, ap3);
}

// Azimuthal exit offset Phi(p) = 2 p gamma_t - 2 gamma_o + p pi.
fn physical_phi(p: i32, gamma_o: f32, gamma_t: f32) -> f32 {
    let pf = f32(p);
    return 2.0 * pf * gamma_t - 2.0 * gamma_o + pf * SHADING_PI;
}

// Logistic density with scale s.
fn physical_logistic(x_in: f32, s: f32) -> f32 {
    let x = abs(x_in);
    let e = exp(-x / s);
    return e / (s * (1.0 + e) * (1.0 + e));
}

// Logistic CDF with scale s, never overflowing.
fn physical_logistic_cdf(x: f32, s: f32) -> f32 {
    let e = exp(-abs(x) / s);
    if (x >= 0.0) {
        return 1.0 / (1.0 + e);
    }
    return e / (1.0 + e);
}

// Logistic density restricted and renormalised to [a, b].
fn physical_trimmed_logistic(x: f32, s: f32, a: f32, b: f32) -> f32 {
    return physical_logistic(x, s) / (physical_logistic_cdf(b, s) - physical_logistic_cdf(a, s));
}

// Azimuthal scattering N_p (Chiang 2016).
fn physical_np(phi_rel: f32, p: i32, s: f32, gamma_o: f32, gamma_t: f32) -> f32 {
    let dphi_raw = phi_rel - physical_phi(p, gamma_o, gamma_t);
    // Wrap to [-pi, pi).
    let dphi = dphi_raw - SHADING_TWO_PI * floor((dphi_raw + SHADING_PI) / SHADING_TWO_PI);
    return physical_trimmed_logistic(dphi, s, -SHADING_PI, SHADING_PI);
}

// vec2(sin, cos) of theta_o tilted by the cuticle scales for order p.
fn physical_tilt(p: i32, sin_theta_o: f32, cos_theta_o: f32, lobes: PhysicalLobes) -> vec2<f32> {
    let s = lobes.sin2k_alpha;
    let c = lobes.cos2k_alpha;
    if (p == 0) {
        return vec2<f32>(sin_theta_o * c.y - cos_theta_o * s.y, cos_theta_o * c.y + sin_theta_o * s.y);
    }
    if (p == 1) {
        return vec2<f32>(sin_theta_o * c.x + cos_theta_o * s.x, cos_theta_o * c.x - sin_theta_o * s.x);
    }
    if (p == 2) {
        return vec2<f32>(sin_theta_o * c.z + cos_theta_o * s.z, cos_theta_o * c.z - sin_theta_o * s.z);
    }
    return vec2<f32>(sin_theta_o, cos_theta_o);
}

// Azimuth atan2(w.z, w.y) in the hair frame; 0 within 1e-6 rad of the fibre axis.
fn physical_azimuth(w: vec3<f32>) -> f32 {
    let along_axis = w.y * w.y + w.z * w.z < PHYSICAL_AXIS_EPS2;
    if (along_axis) {
        return 0.0;
    }
    return atan2(w.z, w.y);
}

// vec3(sin gamma_t, cos gamma_t, gamma_t) of the refracted ray.
fn physical_gamma_t(sin_theta_o: f32, cos_theta_o: f32, eta: f32, h: f32) -> vec3<f32> {
    let etap = max(shading_safe_sqrt(eta * eta - sin_theta_o * sin_theta_o) / max(cos_theta_o, PHYSICAL_MIN_COS), 1.0);
    let sin_gamma_t = h / etap;
    let cos_gamma_t = shading_safe_sqrt(1.0 - sin_gamma_t * sin_gamma_t);
    return vec3<f32>(sin_gamma_t, cos_gamma_t, shading_safe_asin(sin_gamma_t));
}

// Transmittance of one pass through the fibre.
fn physical_transmittance(sigma_a: vec3<f32>, sin_theta_o: f32, eta: f32, cos_gamma_t: f32) -> vec3<f32> {
    let sin_theta_t = sin_theta_o / eta;
    let cos_theta_t = shading_safe_sqrt(1.0 - sin_theta_t * sin_theta_t);
    let x = -sigma_a * (2.0 * cos_gamma_t / max(cos_theta_t, PHYSICAL_MIN_COS));
    return exp(x);
}

// The part of f(wo, wi) |cos theta_i| that does not depend on the offset h: the longitudinal terms M_p (p = 0..P_MAX,
// the last untilted) and the angles of wo and wi. pbrt evaluates them per call; a strand vertex's average over h
// (hair.wgsl shade_vertex) evaluates them once.
struct PhysicalAngles {
    mp: vec4<f32>,
    sin_theta_o: f32,
    cos_theta_o: f32,
    phi_rel: f32,
}

fn physical_angles(lobes: PhysicalLobes, wo: vec3<f32>, wi: vec3<f32>) -> PhysicalAngles {
    // Hair coordinate system terms of wo and wi.
    let sin_theta_o = wo.x;
    let cos_theta_o = shading_safe_sqrt(1.0 - sin_theta_o * sin_theta_o);
    let phi_o = physical_azimuth(wo);
    let sin_theta_i = wi.x;
    let cos_theta_i = shading_safe_sqrt(1.0 - sin_theta_i * sin_theta_i);
    let phi_i = physical_azimuth(wi);
    var mp = vec4<f32>(0.0);
    for (var p = 0; p < PHYSICAL_P_MAX; p++) {
        let tilted = physical_tilt(p, sin_theta_o, cos_theta_o, lobes);
        mp[p] = physical_mp(cos_theta_i, abs(tilted.y), sin_theta_i, tilted.x, lobes.v[p]);
    }
    // Orders beyond P_MAX: untilted.
    mp[PHYSICAL_P_MAX] = physical_mp(cos_theta_i, cos_theta_o, sin_theta_i, sin_theta_o, lobes.v[PHYSICAL_P_MAX]);
    return PhysicalAngles(mp, sin_theta_o, cos_theta_o, phi_i - phi_o);
}

// f(wo, wi) |cos theta_i| (pbrt's fsum) in the hair frame at offset h, for precomputed lobes and angles.
fn physical_eval_at(lobes: PhysicalLobes, a: PhysicalAngles, h_in: f32) -> vec3<f32> {
    let h = clamp(h_in, -1.0, 1.0);
    let gamma_o = shading_safe_asin(h);
    // Refracted ray and one pass of absorption.
    let gt = physical_gamma_t(a.sin_theta_o, a.cos_theta_o, lobes.eta, h);
    let cos_gamma_t = gt.y;
    let gamma_t = gt.z;
    let t = physical_transmittance(lobes.sigma_a, a.sin_theta_o, lobes.eta, cos_gamma_t);
    // Sum the lobes.
    var ap = physical_ap(a.cos_theta_o, lobes.eta, h, t);
    var fsum = vec3<f32>(0.0);
    for (var p = 0; p < PHYSICAL_P_MAX; p++) {
        fsum += a.mp[p] * ap[p] * physical_np(a.phi_rel, p, lobes.s, gamma_o, gamma_t);
    }
    // Orders beyond P_MAX: azimuthally uniform.
    fsum += a.mp[PHYSICAL_P_MAX] * ap[PHYSICAL_P_MAX] / SHADING_TWO_PI;
    return fsum;
}

// f(wo, wi) |cos theta_i| (pbrt's fsum) in the hair frame, for precomputed lobes.
fn physical_eval_lobes(lobes: PhysicalLobes, wo: vec3<f32>, wi: vec3<f32>, h: f32) -> vec3<f32> {
    return physical_eval_at(lobes, physical_angles(lobes, wo, wi), h);
}

// f(wo, wi) |cos theta_i| in the hair frame.
fn physical_eval_bsdf_projected(params: PhysicalParams, wo: vec3<f32>, wi: vec3<f32>, h: f32) -> vec3<f32> {
    return physical_eval_lobes(physical_lobes(params), wo, wi, h);
}

// pbrt's HairBxDF::f(wo, wi) in the hair frame: fsum / |wi.z| (fsum where wi.z = 0).
fn physical_eval_bsdf(params: PhysicalParams, wo: vec3<f32>, wi: vec3<f32>, h: f32) -> vec3<f32> {
    let fsum = physical_eval_bsdf_projected(params, wo, wi, h);
    let cos_i = abs(wi.z);
    if (cos_i > 0.0) {
        return fsum / cos_i;
    }
    return fsum;
}

// Hair frame as columns (x, y, z): x = t, z = v projected onto the normal plane, y = z cross x.
fn physical_frame(t: vec3<f32>, v: vec3<f32>) -> mat3x3<f32> {
    let t_len2 = dot(t, t);
    var x = vec3<f32>(1.0, 0.0, 0.0);
    if (t_len2 > 1e-12) {
        x = t / sqrt(t_len2);
    }
    let v_perp = v - dot(v, x) * x;
    let v_len2 = dot(v_perp, v_perp);
    var z = shading_perpendicular(x);
    if (v_len2 > 1e-12) {
        z = v_perp / sqrt(v_len2);
    }
    let y = cross(z, x);
    return mat3x3<f32>(x, y, z);
}

// Physical hair radiance towards the viewer: f |cos theta_i| * light.
fn physical_shade(t: vec3<f32>, l: vec3<f32>, v: vec3<f32>, h: f32, light: vec3<f32>, params: PhysicalParams) -> vec3<f32> {
    let frame = physical_frame(t, v);
    let wo = vec3<f32>(dot(v, frame[0]), dot(v, frame[1]), dot(v, frame[2]));
    let wi = vec3<f32>(dot(l, frame[0]), dot(l, frame[1]), dot(l, frame[2]));
    let fsum = physical_eval_bsdf_projected(params, wo, wi, h);
    return fsum * light;
}
