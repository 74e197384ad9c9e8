// Kajiya-Kay hair shading (thesis eq. 2.3-2.4): in, unit tangent t, unit directions to the light l and viewer v, base colour, light colour*intensity and KajiyaKayParams; out, linear RGB radiance light * (ka*C + kd*C*sin(t,l) + ks*cos^p(theta - theta')). Needs common.wgsl.
//
// CPU twin: src/twin/shading/kajiya_kay.rs (keep in sync with
// src/twin/shading/*.rs; the doc comment there explains the cone's sign).

// Keep in sync with src/twin/shading/kajiya_kay.rs (KajiyaKayParams, #[repr(C)]).
struct KajiyaKayParams {
    ka: f32,
    kd: f32,
    ks: f32,
    p: f32,
}

fn kajiya_kay_shade(t: vec3<f32>, l: vec3<f32>, v: vec3<f32>, color: vec3<f32>, light: vec3<f32>, params: KajiyaKayParams) -> vec3<f32> {
    // cos(T,L) and cos(T,V), clamped so that rounding cannot push sqrt negative.
    let cos_tl = shading_clamp_cos(dot(t, l));
    let cos_tv = shading_clamp_cos(dot(t, v));
    // sin(T,L) = sqrt(1 - (t.l)^2), eq. 2.3.
    let sin_tl = shading_safe_sqrt(1.0 - cos_tl * cos_tl);
    let sin_tv = shading_safe_sqrt(1.0 - cos_tv * cos_tv);
    // Eq. 2.3: Psi_diffuse / kd = sin(t, l).
    let diffuse = sin_tl;
    // Eq. 2.4: cos(theta - theta'), theta = angle(T, -L), theta' = angle(T, V).
    let cos_cone = -cos_tl * cos_tv + sin_tl * sin_tv;
    // Eq. 2.4: Psi_specular / ks = cos^p(theta - theta'), base clamped to >= 0.
    let specular = shading_safe_pow(max(cos_cone, 0.0), params.p);
    // Ambient + eq. 2.3 + eq. 2.4, all lit by the light colour * intensity.
    return light * (params.ka * color + params.kd * color * diffuse + vec3<f32>(params.ks * specular));
}
