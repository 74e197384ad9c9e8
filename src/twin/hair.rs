//! CPU twin of the hair shading point and the vertex shading stage (shaders/shading/hair.wgsl, shaders/shade_strands.wgsl): frame uniforms, the shading model, a strand vertex (position, tangent), its strand's look there (colour, absorption, roughness: twin/color.rs) and the light's transmittance in; linear radiance before opacity out.

use super::shading::quadrature::GAUSS_LEGENDRE_8;
use super::shading::{dual, kajiya_kay, physical, seed_marschner};
use crate::gpu::types::FrameUniforms;
use crate::twin::color::Look;
use glam::Vec3;

/// Floor of a squared roughness multiplier: the Kajiya-Kay and seed Marschner exponents are divided by it.
const MIN_ROUGHNESS2: f32 = 1e-3;

/// The physical model's parameters at a point of a strand of look `look` (its absorption, its roughness multiplier).
pub fn physical_params(u: &FrameUniforms, look: &Look) -> physical::PhysicalParams {
    physical::PhysicalParams {
        beta_m: (u.beta_m * look.roughness).min(1.0),
        beta_n: (u.beta_n * look.roughness).min(1.0),
        alpha_deg: u.alpha_deg,
        eta: u.eta,
        sigma_a: look.sigma_a,
        _pad: 0.0,
    }
}

/// The frame's root-to-tip change (`tip_look` in hair.wgsl).
fn tip_of(uniforms: &FrameUniforms) -> crate::twin::color::Tip {
    crate::twin::color::Tip {
        blend: uniforms.tip_blend,
        start: uniforms.tip_start,
        color: Vec3::from(uniforms.tip_color),
        sigma_a: Vec3::from(uniforms.tip_sigma_a),
    }
}

/// The look of strand `attr` at `u` along it (0 root, 1 tip): `look_at` in hair.wgsl.
pub fn look_at(uniforms: &FrameUniforms, attr: &crate::gpu::types::StrandAttr, u: f32) -> Look {
    let root = Look {
        color: Vec3::from(attr.color),
        sigma_a: Vec3::from(attr.sigma_a),
        roughness: attr.roughness,
    };
    tip_of(uniforms).look_at(&root, u)
}

/// The look of a vertex with its own (`VertexLook`: the guides carry one along them) at `u` along its strand:
/// `vertex_look_at` in hair.wgsl.
pub fn vertex_look_at(uniforms: &FrameUniforms, look: &crate::gpu::types::VertexLook, u: f32) -> Look {
    let own = Look {
        color: Vec3::from(look.color),
        sigma_a: Vec3::from(look.sigma_a),
        roughness: look.roughness,
    };
    tip_of(uniforms).look_at(&own, u)
}

/// The look a fragment at `u` along a strand of `vertices` reads from its vertices' own `looks` (strand-major, that
/// strand's): linear between the two vertices around `u`, then the root-to-tip change (`strand_look` in
/// ribbon_geometry.wgsl).
pub fn look_between(uniforms: &FrameUniforms, looks: &[crate::gpu::types::VertexLook], u: f32) -> Look {
    let v = looks.len();
    let x = u.clamp(0.0, 1.0) * (v - 1) as f32;
    let k0 = (x as usize).min(v - 2);
    let (a, b, t) = (&looks[k0], &looks[k0 + 1], x - k0 as f32);
    let mix = |a: [f32; 3], b: [f32; 3]| Vec3::from(a).lerp(Vec3::from(b), t);
    let own = Look {
        color: mix(a.color, b.color),
        sigma_a: mix(a.sigma_a, b.sigma_a),
        roughness: a.roughness + (b.roughness - a.roughness) * t,
    };
    tip_of(uniforms).look_at(&own, u)
}

fn safe_normalize(x: Vec3, fallback: Vec3) -> Vec3 {
    let len2 = x.dot(x);
    if len2 > 1e-30 {
        x * (1.0 / len2.max(1e-30).sqrt())
    } else {
        fallback
    }
}

/// `shade_point`: one point of a strand at fibre offset `h`; `model` is 0 Kajiya-Kay, 1 seed Marschner, 2 physical.
pub fn shade_point(
    u: &FrameUniforms,
    model: u32,
    position: Vec3,
    tangent: Vec3,
    h: f32,
    look: &Look,
    transmittance: f32,
) -> Vec3 {
    let v = safe_normalize(Vec3::from(u.camera_position) - position, Vec3::Z);
    let l = safe_normalize(Vec3::from(u.light_position) - position, v);
    let t = safe_normalize(tangent, Vec3::Y);
    let color = look.color;
    // A rougher strand has a wider specular lobe: the exponents go as 1 / roughness^2.
    let r2 = (look.roughness * look.roughness).max(MIN_ROUGHNESS2);
    let light = Vec3::from(u.light_color) * u.light_intensity * transmittance;
    match model {
        0 => kajiya_kay::shade(
            t,
            l,
            v,
            color,
            light,
            &kajiya_kay::KajiyaKayParams {
                ka: u.ka,
                kd: u.kd,
                ks: u.ks,
                p: u.kajiya_kay_p / r2,
            },
        ),
        1 => seed_marschner::shade(
            t,
            l,
            v,
            color,
            light,
            &seed_marschner::SeedMarschnerParams {
                ka: u.ka,
                kd: u.kd,
                ks: u.ks,
                alpha_r_deg: u.alpha_r_deg,
                beta_r_deg: u.beta_r / r2,
            },
        ),
        _ => physical::shade(t, l, v, h.clamp(-1.0, 1.0), light, &physical_params(u, look)),
    }
}

/// `shade_multiple`: the physical model's dual scattering at a point (0 for the other models or when `dual` is off),
/// given the light's direct transmittance, which also counts the crossings in front (`dual::crossings`).
pub fn shade_multiple(
    u: &FrameUniforms,
    model: u32,
    dual_on: bool,
    position: Vec3,
    tangent: Vec3,
    look: &Look,
    transmittance: f32,
) -> Vec3 {
    if model != 2 || !dual_on {
        return Vec3::ZERO;
    }
    let v = safe_normalize(Vec3::from(u.camera_position) - position, Vec3::Z);
    let l = safe_normalize(Vec3::from(u.light_position) - position, v);
    let t = safe_normalize(tangent, Vec3::Y);
    let (x, y, z) = physical::frame(t, v);
    let wo = Vec3::new(v.dot(x), v.dot(y), v.dot(z));
    let wi = Vec3::new(l.dot(x), l.dot(y), l.dot(z));
    let p = physical_params(u, look);
    Vec3::from(u.light_color)
        * u.light_intensity
        * dual::shade(
            &u.dual.0,
            &physical::lobes(&p),
            u.alpha_deg,
            u.crossing_opacity,
            wo,
            wi,
            transmittance,
        )
}

/// `shade_strands`: a strand vertex standing for the whole fibre width (the physical model averaged over h, plus its
/// dual scattering once; the others do not depend on h), given the light's direct transmittance there.
pub fn shade_vertex(
    u: &FrameUniforms,
    model: u32,
    dual_on: bool,
    position: Vec3,
    tangent: Vec3,
    look: &Look,
    transmittance: f32,
) -> Vec3 {
    shade_vertex_single(u, model, position, tangent, look, transmittance)
        + shade_multiple(u, model, dual_on, position, tangent, look, transmittance)
}

fn shade_vertex_single(
    u: &FrameUniforms,
    model: u32,
    position: Vec3,
    tangent: Vec3,
    look: &Look,
    transmittance: f32,
) -> Vec3 {
    if model == 2 {
        0.5 * GAUSS_LEGENDRE_8.iter().fold(Vec3::ZERO, |acc, &(x, w)| {
            acc + w
                * (shade_point(u, model, position, tangent, -x, look, transmittance)
                    + shade_point(u, model, position, tangent, x, look, transmittance))
        })
    } else {
        shade_point(u, model, position, tangent, 0.0, look, transmittance)
    }
}

/// The step between the strand vertices the shadow_strands stage looks up (shaders/shadow_strands.wgsl), given the
/// light's grid step (`shadows.vertex_step`) and the step the camera draws the placement at: the camera's own when each
/// vertex it draws is a grid vertex (its step a multiple of the light's), so that no lookup goes unread, else the grid's.
pub fn lookup_step(light: u32, camera: u32) -> u32 {
    let (light, camera) = (light.max(1), camera.max(1));
    if camera % light == 0 {
        camera
    } else {
        light
    }
}

/// `transmittance_span` (shaders/shading/hair.wgsl): strand vertex `k` of `v` takes the light's transmittance
/// from the drawn vertices `lo` and `hi` (every `step`-th and the tip), weight `t` on `hi`.
pub fn transmittance_span(k: u32, v: u32, step: u32) -> (u32, u32, f32) {
    let step = step.max(1);
    // A grid vertex reads only its own value (the stage may look up no others: `lookup_step`).
    if k % step == 0 || k + 1 >= v {
        return (k, k, 0.0);
    }
    let lo = (k / step) * step;
    let hi = (lo + step).min(v.saturating_sub(1));
    let t = if hi > lo {
        (k - lo) as f32 / (hi - lo) as f32
    } else {
        0.0
    };
    (lo, hi, t)
}
