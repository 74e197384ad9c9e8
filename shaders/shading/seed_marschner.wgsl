// The seed's simplified Marschner shader (thesis eq. 3.3-3.9, Algorithm 4): in, unit tangent t, unit directions to the light l and viewer v, base colour, light colour*intensity and SeedMarschnerParams; out, linear RGB radiance ka*C*light + kd*C*light*sin(t,l) + ks*(R + TRT + TT), clamped to >= 0. Needs common.wgsl.
//
// CPU twin: src/twin/shading/seed_marschner.rs (keep in sync with
// src/twin/shading/*.rs; its module docs map every line to the thesis and list
// the readings of the thesis's ambiguities).

// Keep in sync with src/twin/shading/seed_marschner.rs (SeedMarschnerParams, #[repr(C)]).
struct SeedMarschnerParams {
    ka: f32,
    kd: f32,
    ks: f32,
    alpha_r_deg: f32,
    beta_r_deg: f32,
}

fn seed_marschner_shade(t: vec3<f32>, l: vec3<f32>, v: vec3<f32>, color: vec3<f32>, light: vec3<f32>, params: SeedMarschnerParams) -> vec3<f32> {
    // Table 2.2: lobe shifts (degrees -> radians) and widths.
    let alpha_r = params.alpha_r_deg * SHADING_DEG_TO_RAD;
    let alpha_trt = alpha_r / 2.0;
    let alpha_tt = 3.0 * alpha_r / 2.0;
    let beta_r = params.beta_r_deg;
    let beta_trt = beta_r / 2.0;
    let beta_tt = 2.0 * beta_r;
    // Line 3: hairColour = colour * lightColour.
    let hair_colour = color * light;
    // Line 4 / eq. 3.3: Psi_a = hairColour (times k_a at line 15).
    let psi_a = hair_colour;
    // Line 5: N is the fibre axis; N.L and N.V clamped for asin/sqrt.
    let n_dot_l = shading_clamp_cos(dot(t, l));
    let n_dot_v = shading_clamp_cos(dot(t, v));
    // Line 8 / eq. 3.8: Psi_d = hairColour (l.n), l.n = sin(t, l) (eq. 2.3).
    let psi_d = hair_colour * shading_safe_sqrt(1.0 - n_dot_l * n_dot_l);
    // Line 9: theta = asin(N.L) + asin(N.V).
    let theta = shading_safe_asin(n_dot_l) + shading_safe_asin(n_dot_v);
    // Line 10: cos phi = (L - (N.L) N) . (V - (N.V) N), unnormalised as written.
    let cos_phi = dot(l - n_dot_l * t, v - n_dot_v * t);
    // Line 11 / eq. 3.4: Psi_R = cos(theta - alpha_R)^beta_R.
    let psi_r = shading_safe_pow(max(cos(theta - alpha_r), 0.0), beta_r);
    // Line 12 / eq. 3.5: Psi_TRT = cos(theta - alpha_TRT)^beta_TRT.
    let psi_trt = shading_safe_pow(max(cos(theta - alpha_trt), 0.0), beta_trt);
    // Line 13 / eq. 3.6: Psi_TT = cos phi * cos(theta - alpha_TT)^beta_TT.
    let psi_tt = cos_phi * shading_safe_pow(max(cos(theta - alpha_tt), 0.0), beta_tt);
    // Line 14 / eq. 3.7: Psi_s = Psi_R + Psi_TRT + Psi_TT (k_s applied once, below).
    let psi_s = psi_r + psi_trt + psi_tt;
    // Line 15 / eq. 3.9: Psi = Psi_a k_a + Psi_d k_d + Psi_s k_s, clamped to >= 0.
    let psi = psi_a * params.ka + psi_d * params.kd + vec3<f32>(psi_s * params.ks);
    return max(psi, vec3<f32>(0.0));
}
