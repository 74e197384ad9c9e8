//! The seed's simplified Marschner shader (thesis eq. 3.3-3.9, Algorithm 4 "Marschner Shader"), CPU twin of `shaders/shading/seed_marschner.wgsl`: in, unit tangent T, unit directions to the light L and viewer V, base colour, light colour*intensity and [`SeedMarschnerParams`]; out, linear RGB radiance `ka*C*light + kd*C*light*diffuse + ks*(R + TRT + TT)`.
//!
//! The thesis as written, line by line (Algorithm 4 line numbers, equation numbers):
//!
//! | line | thesis | here |
//! |---|---|---|
//! | 1-2, 6-7 | `L`, `V` = normalised directions to light and camera | inputs `l`, `v` |
//! | 3 | `hairColour = colour * lightColour` | `hair_colour = color * light` |
//! | 4 | `Psi_a = hairColour` (eq. 3.3 `k_a(C)`, `k_a` applied at line 15) | `psi_a` |
//! | 5 | `N = normal.xyz` | `t` (see below) |
//! | 8 | `Psi_d = hairColour (N.L)` (eq. 3.8 `k_d (l.n)`) | `psi_d` (see below) |
//! | 9 | `theta = asin(N.L) + asin(N.V)` | `theta` |
//! | 10 | `cos phi = (L - (N.L) N).(V - (N.V) N)` (not normalised, as written) | `cos_phi` |
//! | 11 | `Psi_R = cos(theta - alpha_R)^beta_R` (eq. 3.4) | `psi_r` |
//! | 12 | `Psi_TRT = cos(theta - alpha_TRT)^beta_TRT` (eq. 3.5) | `psi_trt` |
//! | 13 | `Psi_TT = cos phi * cos(theta - alpha_TT)^beta_TT` (eq. 3.6) | `psi_tt` |
//! | 14 | `Psi_s = k_s (Psi_R + Psi_TRT + Psi_TT)` (eq. 3.7) | `psi_s` |
//! | 15 | `Psi = Psi_a k_a + Psi_d k_d + Psi_s k_s` (eq. 3.9) | return value |
//!
//! with Table 2.2's lobe relations `alpha_TRT = alpha_R/2`, `alpha_TT = 3 alpha_R/2`,
//! `beta_TRT = beta_R/2`, `beta_TT = 2 beta_R`. Readings of the places where the thesis
//! is ambiguous or contradicts itself:
//!
//! - **`N` is the strand tangent in lines 9-10.** `asin(N.L)` is Marschner's
//!   longitudinal angle `theta_i` and `L - (N.L) N` the projection onto the normal
//!   plane only when `N` is the fibre axis; with a surface normal both lines would be
//!   meaningless. The model therefore takes no normal, only `t`.
//! - **Diffuse (line 8 / eq. 3.8) is `sin(T, L)`.** Eq. 3.8 is the Lambert term
//!   `k_d (l.n)` of eq. 2.1, which the thesis itself integrates over the fibre's
//!   normals to `k_d sin(t, l)` (eq. 2.3), and the text asks for "the non-negative
//!   dot product between the hair normal and the incident light vector": for the
//!   fibre normal facing the light, `n = l'` of eq. 2.2, `l.n = sin(t, l) >= 0`.
//!   (Substituting the tangent here too would give `max(T.L, 0)`: a diffuse term
//!   that vanishes for light perpendicular to the hair and depends on root-to-tip
//!   direction.)
//! - **`k_s` is applied once.** Eq. 3.7 and eq. 3.9 apply it once; Algorithm 4 applies
//!   it at line 14 and again at line 15 (`k_s^2`). The equations win.
//! - **Angles:** `alpha_R` is in degrees (thesis: `alpha_R = 5 deg`) and is converted
//!   to radians; `beta_R` (thesis: `beta_R = 8 deg`) is used as the `cos^beta`
//!   exponent as it stands, the only reading under which eq. 3.4 is a Phong lobe.
//! - **Light colour:** as Algorithm 4, ambient and diffuse are multiplied by the light
//!   colour (line 3), the specular lobes are not (lines 11-15 never see it).
//!
//! NaN safety, changing nothing where the thesis formula is defined: `asin` arguments
//! are clamped to `[-1, 1]`; a `cos(...)` base below 0 (where GLSL's `pow` is
//! undefined and usually NaN) is clamped to 0, so the lobe is 0 there; `beta = 0`
//! (allowed: `beta_R` in `[0, 30]`) gives a lobe of 1, including at a base of 0
//! ([`super::safe_pow`]); the signed TT lobe (`cos phi` may be negative, as written)
//! can pull the sum below zero, so the final radiance is clamped to `>= 0`, as a
//! UNORM render target would.

use glam::Vec3;

use super::{clamp_cos, safe_asin, safe_pow, safe_sqrt, DEG_TO_RAD};

/// Seed Marschner parameters (WGSL: `struct SeedMarschnerParams`; keep in sync with
/// `shaders/shading/seed_marschner.wgsl`; layout checked by a naga test).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct SeedMarschnerParams {
    /// Ambient intensity, `[0, 5]` (thesis: 0.5).
    pub ka: f32,
    /// Diffuse intensity, `[0, 5]` (thesis: 0.5).
    pub kd: f32,
    /// Specular intensity, `[0, 5]` (thesis: 0.2).
    pub ks: f32,
    /// Longitudinal shift of the R lobe `alpha_R` in degrees, `[5, 10]` (thesis: 5).
    pub alpha_r_deg: f32,
    /// Longitudinal width of the R lobe `beta_R`, `[0, 30]` (thesis: "8 deg"), used
    /// directly as the `cos^beta` exponent.
    pub beta_r_deg: f32,
}

impl Default for SeedMarschnerParams {
    /// The thesis defaults (Table 5.1): ka 0.5, kd 0.5, ks 0.2, alpha_R 5, beta_R 8.
    fn default() -> Self {
        SeedMarschnerParams {
            ka: 0.5,
            kd: 0.5,
            ks: 0.2,
            alpha_r_deg: 5.0,
            beta_r_deg: 8.0,
        }
    }
}

/// Seed Marschner radiance towards the viewer (WGSL: `seed_marschner_shade`).
///
/// `t`: unit tangent; `l`: unit direction to the light; `v`: unit direction to the
/// viewer; `color`: base colour (linear RGB); `light`: light colour times intensity.
pub fn shade(t: Vec3, l: Vec3, v: Vec3, color: Vec3, light: Vec3, params: &SeedMarschnerParams) -> Vec3 {
    // Table 2.2: lobe shifts (degrees -> radians) and widths.
    let alpha_r = params.alpha_r_deg * DEG_TO_RAD;
    let alpha_trt = alpha_r / 2.0;
    let alpha_tt = 3.0 * alpha_r / 2.0;
    let beta_r = params.beta_r_deg;
    let beta_trt = beta_r / 2.0;
    let beta_tt = 2.0 * beta_r;
    // Line 3: hairColour = colour * lightColour.
    let hair_colour = color * light;
    // Line 4 / eq. 3.3: Psi_a = hairColour (times k_a at line 15).
    let psi_a = hair_colour;
    // Line 5: N is the fibre axis (module docs); N.L and N.V clamped for asin/sqrt.
    let n_dot_l = clamp_cos(t.dot(l));
    let n_dot_v = clamp_cos(t.dot(v));
    // Line 8 / eq. 3.8: Psi_d = hairColour (l.n), l.n = sin(t, l) (eq. 2.3).
    let psi_d = hair_colour * safe_sqrt(1.0 - n_dot_l * n_dot_l);
    // Line 9: theta = asin(N.L) + asin(N.V).
    let theta = safe_asin(n_dot_l) + safe_asin(n_dot_v);
    // Line 10: cos phi = (L - (N.L) N) . (V - (N.V) N), unnormalised as written.
    let cos_phi = (l - n_dot_l * t).dot(v - n_dot_v * t);
    // Line 11 / eq. 3.4: Psi_R = cos(theta - alpha_R)^beta_R.
    let psi_r = safe_pow((theta - alpha_r).cos().max(0.0), beta_r);
    // Line 12 / eq. 3.5: Psi_TRT = cos(theta - alpha_TRT)^beta_TRT.
    let psi_trt = safe_pow((theta - alpha_trt).cos().max(0.0), beta_trt);
    // Line 13 / eq. 3.6: Psi_TT = cos phi * cos(theta - alpha_TT)^beta_TT.
    let psi_tt = cos_phi * safe_pow((theta - alpha_tt).cos().max(0.0), beta_tt);
    // Line 14 / eq. 3.7: Psi_s = Psi_R + Psi_TRT + Psi_TT (k_s applied once, below).
    let psi_s = psi_r + psi_trt + psi_tt;
    // Line 15 / eq. 3.9: Psi = Psi_a k_a + Psi_d k_d + Psi_s k_s, clamped to >= 0.
    let psi = psi_a * params.ka + psi_d * params.kd + Vec3::splat(psi_s * params.ks);
    psi.max(Vec3::ZERO)
}

#[cfg(test)]
mod tests {
    use super::super::test_support::*;
    use super::*;
    use proptest::prelude::*;

    const COLOR: Vec3 = Vec3::new(0.6, 0.4, 0.2);
    const LIGHT: Vec3 = Vec3::new(1.5, 1.5, 1.5);

    fn params(ka: f32, kd: f32, ks: f32, alpha_r_deg: f32, beta_r_deg: f32) -> SeedMarschnerParams {
        SeedMarschnerParams {
            ka,
            kd,
            ks,
            alpha_r_deg,
            beta_r_deg,
        }
    }

    /// Hand-computed from eq. 3.3-3.9 with the thesis defaults: T = +Y and
    /// L = V = +X, so theta = 0, cos phi = 1, sin(T,L) = 1;
    /// R = cos(5 deg)^8 = 0.96995996, TRT = cos(2.5 deg)^4 = 0.99619832,
    /// TT = cos(7.5 deg)^16 = 0.87155954, sum 2.83771782;
    /// Psi = 0.5*C*1.5 + 0.5*C*1.5 + 0.2*2.83771782.
    #[test]
    fn spot_value_in_the_normal_plane() {
        let got = shade(Vec3::Y, Vec3::X, Vec3::X, COLOR, LIGHT, &SeedMarschnerParams::default());
        let want = Vec3::new(1.467_543_6, 1.167_543_6, 0.867_543_6);
        assert!((got - want).abs().max_element() < 2e-6, "{got:?} vs {want:?}");
    }

    /// Hand-computed: T = +Y, L 30 deg above the normal plane in XY, V 20 deg below it
    /// with azimuth 60 deg: theta = 10 deg, cos phi (unnormalised) =
    /// cos30 cos20 cos60 = 0.40689884; R = cos(5)^8 = 0.96995996,
    /// TRT = cos(7.5)^4 = 0.96621609, TT = 0.40689884 cos(2.5)^16 = 0.40074644;
    /// diffuse sin(T,L) = cos 30 = 0.86602540.
    #[test]
    fn spot_value_off_the_normal_plane() {
        let d = |x: f32| x.to_radians();
        let l = Vec3::new(d(30.0).cos(), d(30.0).sin(), 0.0);
        let v = Vec3::new(
            d(20.0).cos() * d(60.0).cos(),
            -d(20.0).sin(),
            d(20.0).cos() * d(60.0).sin(),
        );
        let got = shade(Vec3::Y, l, v, COLOR, LIGHT, &SeedMarschnerParams::default());
        let want = Vec3::new(1.307_095_9, 1.027_192_1, 0.747_288_3);
        assert!((got - want).abs().max_element() < 2e-5, "{got:?} vs {want:?}");
        // beta_R = 0: every lobe is 1, so Psi_s = 1 + 1 + cos phi.
        let got = shade(Vec3::Y, l, v, COLOR, LIGHT, &params(0.0, 0.0, 1.0, 5.0, 0.0));
        assert!((got - Vec3::splat(2.406_898_8)).abs().max_element() < 2e-5, "{got:?}");
    }

    /// A negative TT (cos phi < 0, light and viewer on opposite sides) subtracts, as
    /// written, and the sum is clamped at 0 rather than going negative.
    #[test]
    fn signed_tt_lobe_is_kept_and_the_sum_clamped() {
        let l = Vec3::X;
        let v = -Vec3::X;
        let spec_only = params(0.0, 0.0, 1.0, 5.0, 8.0);
        // theta = 0, cos phi = -1: R + TRT - TT = 0.96996 + 0.99620 - 0.87156.
        let got = shade(Vec3::Y, l, v, COLOR, LIGHT, &spec_only);
        assert!((got - Vec3::splat(1.094_598)).abs().max_element() < 2e-5, "{got:?}");
        // With beta = 0 the lobes are 1 + 1 - 1 = 1 (still positive) ...
        let got = shade(Vec3::Y, l, v, COLOR, LIGHT, &params(0.0, 0.0, 1.0, 5.0, 0.0));
        assert!((got - Vec3::ONE).abs().max_element() < 1e-5, "{got:?}");
        // ... and where R and TRT vanish (theta far from alpha) but TT does not, the sum
        // would be negative: clamped to 0. theta = -90 deg + ..., base of R < 0.
        let t = Vec3::new(0.0, 1.0, 0.0);
        let l = Vec3::new(0.0, -1.0, 0.0);
        let got = shade(t, l, l, COLOR, LIGHT, &spec_only);
        assert_finite_non_negative(got, &"anti-parallel");
    }

    #[test]
    fn degenerate_directions_and_parameter_ends_are_finite() {
        let mut rng = Pcg32::new(11, 3);
        for (t, l, v) in degenerate_triples(&mut rng) {
            for k in [0.0, 5.0] {
                for alpha in [5.0, 10.0] {
                    for beta in [0.0, 1e-6, 0.5, 8.0, 30.0] {
                        for color in [Vec3::ZERO, Vec3::ONE, COLOR] {
                            let prm = params(k, k, k, alpha, beta);
                            let c = shade(t, l, v, color, LIGHT, &prm);
                            assert_finite_non_negative(c, &(t, l, v, prm));
                        }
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
            ka in 0f32..=5.0, kd in 0f32..=5.0, ks in 0f32..=5.0,
            alpha in 5f32..=10.0, beta in 0f32..=30.0,
            r in 0f32..=1.0, g in 0f32..=1.0, b in 0f32..=1.0,
            light in 0f32..=10.0,
        ) {
            let prm = params(ka, kd, ks, alpha, beta);
            let c = shade(t, l, v, Vec3::new(r, g, b), Vec3::splat(light), &prm);
            prop_assert!(c.is_finite() && c.min_element() >= 0.0, "{c:?}");
            // Lobes are <= 1 and |cos phi| <= 1: bounded by ka+kd (times light) + 3 ks.
            prop_assert!(c.max_element() <= light * (ka + kd) + 3.0 * ks + 1e-4);
        }
    }
}
