//! Kajiya-Kay hair shading (thesis eq. 2.3-2.4), CPU twin of `shaders/shading/kajiya_kay.wgsl`: in, unit tangent T, unit directions to the light L and viewer V, base colour, light colour*intensity and [`KajiyaKayParams`]; out, linear RGB radiance `light * (ka*C + kd*C*sin(T,L) + ks*cos^p(theta - theta'))`.
//!
//! Eq. 2.3: `Psi_diffuse = kd * sin(t, l)` with `sin(t, l) = sqrt(1 - (t.l)^2)`.
//!
//! Eq. 2.4: `Psi_specular = ks * (cos theta cos theta' + sin theta sin theta')^p`, where
//! the thesis calls `theta` "the angle of incidence" and `theta'` "the angle of
//! reflection", and the text says the highlight "follows a mirror angle along the
//! tangent" on a cone that "opened at the same angle as the incident light strikes".
//! Both angles are therefore measured from the tangent along the travelling ray: the
//! incident ray travels along `-L`, so `cos theta = T.(-L) = -(T.L)` and
//! `cos theta' = T.V`, and the lobe peaks (`= 1`) exactly on the mirror cone
//! `T.V = -T.L`. (Writing `cos theta = +T.L` instead would put the highlight on the
//! forward-transmission cone `T.V = T.L`.) The sines are `sin(T,L)` and `sin(T,V)`.
//! This is `cos(theta_i + theta_o)` in Marschner's longitudinal angles
//! (`theta_i = asin(T.L)`, `theta_o = asin(T.V)`), the same `theta` the
//! [`super::seed_marschner`] model uses, so the two models' highlights line up.
//!
//! The thesis gives no ambient term or light colour for Kajiya-Kay; this model uses
//! the seed Marschner's (Algorithm 4 line 3-4: `hairColour = colour * lightColour`,
//! ambient `ka * hairColour`), and scales the white specular by the light too, so the
//! whole result is `light * (...)`.
//!
//! NaN safety: the dot products are clamped to `[-1, 1]`, the square roots to `>= 0`
//! and the `pow` base to `>= 0` ([`super::safe_pow`]); there is no division.

use glam::Vec3;

use super::{clamp_cos, safe_pow, safe_sqrt};

/// Kajiya-Kay parameters (WGSL: `struct KajiyaKayParams`; keep in sync with
/// `shaders/shading/kajiya_kay.wgsl`; layout checked by a naga test).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct KajiyaKayParams {
    /// Ambient intensity, `[0, 5]` (thesis Table 4.6; default 0.5).
    pub ka: f32,
    /// Diffuse intensity, `[0, 5]` (default 0.5).
    pub kd: f32,
    /// Specular intensity, `[0, 5]` (default 0.2).
    pub ks: f32,
    /// Phong specular exponent `p`, `[1, 1024]` (thesis Table 5.1 default 7).
    pub p: f32,
}

impl Default for KajiyaKayParams {
    /// The thesis defaults (Table 5.1): ka 0.5, kd 0.5, ks 0.2, p 7.
    fn default() -> Self {
        KajiyaKayParams {
            ka: 0.5,
            kd: 0.5,
            ks: 0.2,
            p: 7.0,
        }
    }
}

/// Kajiya-Kay radiance towards the viewer (WGSL: `kajiya_kay_shade`).
///
/// `t`: unit tangent; `l`: unit direction to the light; `v`: unit direction to the
/// viewer; `color`: base colour (linear RGB); `light`: light colour times intensity.
pub fn shade(t: Vec3, l: Vec3, v: Vec3, color: Vec3, light: Vec3, params: &KajiyaKayParams) -> Vec3 {
    // cos(T,L) and cos(T,V), clamped so that rounding cannot push sqrt negative.
    let cos_tl = clamp_cos(t.dot(l));
    let cos_tv = clamp_cos(t.dot(v));
    // sin(T,L) = sqrt(1 - (t.l)^2), eq. 2.3 (second-to-last line).
    let sin_tl = safe_sqrt(1.0 - cos_tl * cos_tl);
    let sin_tv = safe_sqrt(1.0 - cos_tv * cos_tv);
    // Eq. 2.3: Psi_diffuse / kd = sin(t, l).
    let diffuse = sin_tl;
    // Eq. 2.4: cos(theta - theta') = cos theta cos theta' + sin theta sin theta',
    // theta = angle(T, -L) (incidence), theta' = angle(T, V) (reflection).
    let cos_cone = -cos_tl * cos_tv + sin_tl * sin_tv;
    // Eq. 2.4: Psi_specular / ks = cos^p(theta - theta'), base clamped to >= 0.
    let specular = safe_pow(cos_cone.max(0.0), params.p);
    // Ambient + eq. 2.3 + eq. 2.4, all lit by the light colour * intensity.
    light * (params.ka * color + params.kd * color * diffuse + Vec3::splat(params.ks * specular))
}

#[cfg(test)]
mod tests {
    use super::super::test_support::*;
    use super::*;
    use proptest::prelude::*;

    const COLOR: Vec3 = Vec3::new(0.6, 0.4, 0.2);
    const LIGHT: Vec3 = Vec3::new(1.5, 1.5, 1.5);

    fn params(ka: f32, kd: f32, ks: f32, p: f32) -> KajiyaKayParams {
        KajiyaKayParams { ka, kd, ks, p }
    }

    /// Hand-computed: T = +Y, L at 60 deg from T in the XY plane
    /// (T.L = 0.5, sin = sqrt(3)/2), V on the mirror cone (T.V = -0.5, sin = sqrt(3)/2):
    /// cos_cone = -(0.5)(-0.5) + 3/4 = 1, specular = 1 for any p.
    #[test]
    fn spot_value_on_the_mirror_cone() {
        let t = Vec3::Y;
        let s3 = 3f32.sqrt() / 2.0;
        let l = Vec3::new(s3, 0.5, 0.0);
        let v = Vec3::new(0.0, -0.5, s3);
        let p = KajiyaKayParams::default();
        let got = shade(t, l, v, COLOR, LIGHT, &p);
        // 1.5 * (0.5*C + 0.5*C*0.8660254 + 0.2*1)
        let want = Vec3::new(
            1.5 * (0.5 * 0.6 + 0.5 * 0.6 * 0.866_025_4 + 0.2),
            1.5 * (0.5 * 0.4 + 0.5 * 0.4 * 0.866_025_4 + 0.2),
            1.5 * (0.5 * 0.2 + 0.5 * 0.2 * 0.866_025_4 + 0.2),
        );
        assert!((got - want).abs().max_element() < 1e-5, "{got:?} vs {want:?}");
        assert!((want.x - 1.139_711_4).abs() < 1e-6);
    }

    /// Hand-computed: T = +Y, L perpendicular to T (sin = 1), V at 45 deg to T
    /// (T.V = sin = 0.70710678): cos_cone = 0 + 0.70710678; p = 7 ->
    /// 0.70710678^7 = 0.08838835.
    #[test]
    fn spot_value_off_the_cone() {
        let t = Vec3::Y;
        let l = Vec3::X;
        let v = Vec3::new(0.0, 1.0, 1.0).normalize();
        let p = params(0.0, 0.0, 1.0, 7.0);
        let got = shade(t, l, v, COLOR, Vec3::ONE, &p);
        assert!((got - Vec3::splat(0.088_388_35)).abs().max_element() < 1e-6, "{got:?}");
        // Diffuse alone: sin(T,L) = 1.
        let got = shade(t, l, v, COLOR, Vec3::ONE, &params(0.0, 1.0, 0.0, 7.0));
        assert!((got - COLOR).abs().max_element() < 1e-6, "{got:?}");
        // Ambient alone: ka * C * light.
        let got = shade(t, l, v, COLOR, LIGHT, &params(2.0, 0.0, 0.0, 7.0));
        assert!((got - 2.0 * COLOR * LIGHT).abs().max_element() < 1e-6, "{got:?}");
    }

    #[test]
    fn highlight_is_on_the_mirror_cone_not_the_transmission_cone() {
        let t = Vec3::Y;
        let l = Vec3::new(0.8, 0.6, 0.0);
        let mirror = Vec3::new(0.0, -0.6, 0.8);
        let forward = Vec3::new(0.0, 0.6, 0.8);
        let p = params(0.0, 0.0, 1.0, 64.0);
        assert!((shade(t, l, mirror, COLOR, Vec3::ONE, &p).x - 1.0).abs() < 1e-5);
        assert!(shade(t, l, forward, COLOR, Vec3::ONE, &p).x < 1e-3);
    }

    #[test]
    fn degenerate_directions_and_parameter_ends_are_finite() {
        let mut rng = Pcg32::new(7, 1);
        let ends = [0.0, 5.0];
        for (t, l, v) in degenerate_triples(&mut rng) {
            for &k in &ends {
                for p in [1.0, 7.0, 1024.0] {
                    for color in [Vec3::ZERO, Vec3::ONE, COLOR] {
                        let prm = params(k, k, k, p);
                        let c = shade(t, l, v, color, LIGHT, &prm);
                        assert_finite_non_negative(c, &(t, l, v, prm));
                    }
                }
            }
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(4000))]
        #[test]
        fn finite_and_non_negative_over_full_ranges(
            t in unit(), l in unit(), v in unit(),
            ka in 0f32..=5.0, kd in 0f32..=5.0, ks in 0f32..=5.0, p in 1f32..=1024.0,
            r in 0f32..=1.0, g in 0f32..=1.0, b in 0f32..=1.0,
            light in 0f32..=10.0,
        ) {
            let prm = params(ka, kd, ks, p);
            let c = shade(t, l, v, Vec3::new(r, g, b), Vec3::splat(light), &prm);
            prop_assert!(c.is_finite() && c.min_element() >= 0.0, "{c:?}");
            // Each term is bounded by its coefficient (sin <= 1, cos^p <= 1).
            prop_assert!(c.max_element() <= light * (ka + kd + ks) + 1e-4);
        }
    }
}
