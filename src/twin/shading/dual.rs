//! Dual scattering for the physical model (Zinke et al. 2008, "Dual Scattering Approximation for Fast Multiple Scattering in Hair"), CPU twin of `shaders/shading/dual.wgsl`: in, the fibre parameters (tabulated once per frame over the light's longitudinal angle), the directions in the hair frame and the light's direct transmittance toward the point; out, the multiply scattered radiance per unit light (pbrt's convention: `f |cos theta_i|`, like `physical::eval_lobes`).
//!
//! What is Zinke's and what is comb's:
//! - **Per-fibre averages** (Zinke's `a_f`, `a_b`, `alpha_f/b`, `beta_f/b`): the fraction of light a fibre
//!   scatters forward (azimuth within 90 degrees of straight through) and backward, averaged over the
//!   fibre's width, and the energy-weighted longitudinal shift and variance of each, computed from the
//!   same `A_p` and `N_p` as single scattering (8 Gauss-Legendre points over h, 128 over azimuth), at
//!   [`BINS`] values of `|sin theta|` and interpolated linearly. pbrt's variances `v_p` stand for
//!   Zinke's `beta^2` and the cuticle tilts (`2 alpha`, `-alpha`, `-4 alpha`) for his shifts.
//! - **Global forward scattering**: Zinke counts the strands between the point and the light with a
//!   ray or a deep opacity map; comb counts them from the direct transmittance the maps give, each full
//!   crossing passing `1 - opacity`: `n = ln T_direct / ln(1 - opacity)` ([`crossings`]). Not from the
//!   maps' mean optical depth: a texel's or a PCF footprint's mean depth overstates the count (Jensen),
//!   and under the level of detail the maps hold fewer, wider strands whose transmittance is every
//!   strand's but whose optical depth is not (a kept crossing saturates near opacity 1; at 8x
//!   suzanne_long's distance the depth's count made the frame 8 % darker than every strand's).
//!   A crossing passes `1 - opacity` of the
//!   light untouched and scatters `opacity x a_f` forward, so `T_f = (1 - opacity (1 - a_f))^n`
//!   (Zinke's `d_f a_f^n` for opaque strands); what reaches the point scattered is `T_f - T_direct`,
//!   spread longitudinally by `n beta_f^2` and, as in Zinke, over the azimuths of the forward half: comb
//!   takes it as isotropic in azimuth (`1 / 2 pi`), which is the average of Zinke's `N^G` over the view.
//! - **Local back-scattering** (`A_b`, `Delta_b`, `sigma_b`): Zinke's closed forms (his eq. 12-14),
//!   scaled by his density factors `d_f = d_b = 0.7`; its azimuthal distribution is the smooth
//!   `(1 + cos phi) / 2 pi` peaked at the light's side, not a hard half-circle, so shading has no seam.
//!
//! Everything is finite for every parameter in range: denominators are clamped, `A_b` to at most 1,
//! the shift to a quarter radian and the variances to [`V_MIN`], [`V_MAX`].

use super::physical::{self, HairLobes, PhysicalParams};
use super::quadrature::GAUSS_LEGENDRE_8;
use super::{DEG_TO_RAD, PI, TWO_PI};
use glam::Vec3;

/// Bins of `|sin theta|` over [0, 1] (bin i at i / (BINS - 1)).
pub const BINS: usize = 16;
/// `vec4`s per bin in the table.
pub const PER_BIN: usize = 6;
/// `vec4`s in the table: the bins, then `(mean a_f over the bins, 1)` (the scalp's forward-scattered light).
pub const TABLE: usize = BINS * PER_BIN + 1;
const _: () = assert!(TABLE == crate::gpu::types::DUAL_TABLE, "the frame uniforms' table size");
/// Zinke's density factor of forward scattering.
pub const D_F: f32 = 0.7;
/// Zinke's density factor of back-scattering.
pub const D_B: f32 = 0.7;
/// Smallest longitudinal variance used.
pub const V_MIN: f32 = 1e-4;
/// Largest longitudinal variance used (a uniform spread long before this).
pub const V_MAX: f32 = 100.0;
/// Azimuth samples of the forward/backward split.
const AZIMUTHS: usize = 128;
/// Largest opacity counted as a crossing (opacity 1 would be an infinite optical depth).
pub const MAX_OPACITY: f32 = 0.9999;

/// A fibre's averages at one longitudinal angle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fibre {
    /// Forward-scattered fraction `a_f` (RGB).
    pub a_f: Vec3,
    /// Back-scattered fraction `a_b` (RGB).
    pub a_b: Vec3,
    /// Energy-weighted longitudinal shift of the forward lobes (radians).
    pub alpha_f: f32,
    /// Of the backward lobes.
    pub alpha_b: f32,
    /// Energy-weighted longitudinal variance of the forward lobes.
    pub beta_f2: f32,
    /// Of the backward lobes.
    pub beta_b2: f32,
    /// Each order's attenuation averaged over the fibre's width, `p = 0..=3`.
    pub lobes: [Vec3; 4],
}

fn luminance(c: Vec3) -> f32 {
    0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z
}

/// Longitudinal shift of order `p` (radians): the tilts `physical::tilt` applies to theta_o.
pub fn shift(p: usize, alpha_rad: f32) -> f32 {
    [2.0 * alpha_rad, -alpha_rad, -4.0 * alpha_rad, 0.0][p]
}

/// The fibre's averages for light at `|sin theta| = sin_theta`.
pub fn fibre(params: &PhysicalParams, sin_theta: f32) -> Fibre {
    let lobes = physical::lobes(params);
    let sin_t = sin_theta.clamp(0.0, 1.0);
    let cos_t = (1.0 - sin_t * sin_t).max(0.0).sqrt();
    let alpha = params.alpha_deg * DEG_TO_RAD;
    let mut mean = [Vec3::ZERO; 4];
    let mut forward = [Vec3::ZERO; 4];
    for &(x, w) in &GAUSS_LEGENDRE_8 {
        for h in [-x, x] {
            let gamma_o = super::safe_asin(h);
            let (_, cos_gamma_t, gamma_t) = physical::gamma_t(sin_t, cos_t, lobes.eta, h);
            let t = physical::transmittance(lobes.sigma_a, sin_t, lobes.eta, cos_gamma_t);
            let ap = physical::ap(cos_t, lobes.eta, h, t);
            for p in 0..4 {
                // Fraction of N_p beyond 90 degrees from the incident side (phi_rel near pi is straight through).
                let f = if p < 3 {
                    forward_fraction(p, lobes.s, gamma_o, gamma_t)
                } else {
                    0.5
                };
                mean[p] += 0.5 * w * ap[p];
                forward[p] += 0.5 * w * ap[p] * f;
            }
        }
    }
    let backward: [Vec3; 4] = std::array::from_fn(|p| mean[p] - forward[p]);
    let weighted = |e: &[Vec3; 4], of: &dyn Fn(usize) -> f32| {
        let total: f32 = e.iter().map(|x| luminance(*x)).sum();
        if total > 0.0 {
            e.iter().enumerate().map(|(p, x)| luminance(*x) * of(p)).sum::<f32>() / total
        } else {
            0.0
        }
    };
    Fibre {
        a_f: forward.iter().copied().sum(),
        a_b: backward.iter().copied().sum(),
        alpha_f: weighted(&forward, &|p| shift(p, alpha)),
        alpha_b: weighted(&backward, &|p| shift(p, alpha)),
        beta_f2: weighted(&forward, &|p| lobes.v[p]),
        beta_b2: weighted(&backward, &|p| lobes.v[p]),
        lobes: mean,
    }
}

/// The part of `N_p` (it integrates to 1 over the circle) more than 90 degrees from `phi_rel = 0`.
fn forward_fraction(p: usize, s: f32, gamma_o: f32, gamma_t: f32) -> f32 {
    let d = TWO_PI / AZIMUTHS as f32;
    let (mut fwd, mut all) = (0.0, 0.0);
    for k in 0..AZIMUTHS {
        let phi = -PI + (k as f32 + 0.5) * d;
        let n = physical::np(phi, p, s, gamma_o, gamma_t) * d;
        all += n;
        if phi.abs() > 0.5 * PI {
            fwd += n;
        }
    }
    if all > 0.0 {
        fwd / all
    } else {
        0.5
    }
}

/// The table the shaders read (`FrameUniforms.dual`): per bin, `(a_f, alpha_f)`, `(a_b, alpha_b)`,
/// `(A_0, beta_f^2)`, `(A_1, beta_b^2)`, `(A_2, 0)`, `(A_3, 0)`; then `(mean a_f, 1)`.
pub fn table(params: &PhysicalParams) -> [[f32; 4]; TABLE] {
    let mut out = [[0.0; 4]; TABLE];
    let mut mean = Vec3::ZERO;
    for i in 0..BINS {
        let f = fibre(params, i as f32 / (BINS - 1) as f32);
        mean += f.a_f / BINS as f32;
        let row = [
            f.a_f.extend(f.alpha_f),
            f.a_b.extend(f.alpha_b),
            f.lobes[0].extend(f.beta_f2),
            f.lobes[1].extend(f.beta_b2),
            f.lobes[2].extend(0.0),
            f.lobes[3].extend(0.0),
        ];
        for (j, v) in row.iter().enumerate() {
            out[i * PER_BIN + j] = v.to_array();
        }
    }
    out[TABLE - 1] = mean.extend(1.0).to_array();
    out
}

/// The scalp's light per unit light (WGSL: `scalp_transmittance` in scalp.wgsl): the direct transmittance, plus with
/// dual scattering the light the hair in front scattered forward, `d_f ((1 - opacity (1 - mean a_f))^n - direct)`.
pub fn scalp_light(table: &[[f32; 4]], opacity: f32, t_direct: f32) -> Vec3 {
    let mean = table[TABLE - 1];
    if mean[3] == 0.0 {
        return Vec3::splat(t_direct);
    }
    // The scalp blocks the light: nothing reaches it, scattered or not.
    if t_direct.is_nan() || t_direct <= 0.0 {
        return Vec3::ZERO;
    }
    let n = crossings(t_direct, opacity);
    let c = crossing(opacity, Vec3::new(mean[0], mean[1], mean[2])).max(Vec3::splat(1e-6));
    let total = Vec3::new(c.x.ln(), c.y.ln(), c.z.ln()) * n;
    Vec3::splat(t_direct)
        + D_F * (Vec3::new(total.x.exp(), total.y.exp(), total.z.exp()) - Vec3::splat(t_direct)).max(Vec3::ZERO)
}

/// The table at `|sin theta|`, interpolated linearly between bins (WGSL: `dual_lookup`).
pub fn lookup(table: &[[f32; 4]], sin_theta: f32) -> Fibre {
    let x = sin_theta.abs().min(1.0) * (BINS - 1) as f32;
    let i = (x.floor() as usize).min(BINS - 2);
    let t = x - i as f32;
    let at =
        |j: usize| glam::Vec4::from(table[i * PER_BIN + j]).lerp(glam::Vec4::from(table[(i + 1) * PER_BIN + j]), t);
    let (af, ab, l0, l1, l2, l3) = (at(0), at(1), at(2), at(3), at(4), at(5));
    Fibre {
        a_f: af.truncate(),
        a_b: ab.truncate(),
        alpha_f: af.w,
        alpha_b: ab.w,
        beta_f2: l0.w,
        beta_b2: l1.w,
        lobes: [l0.truncate(), l1.truncate(), l2.truncate(), l3.truncate()],
    }
}

/// `M_p` at variance `v` with theta_o tilted by `delta` (d'Eon's normalised longitudinal lobe).
fn m_shifted(cos_i: f32, sin_i: f32, sin_o: f32, cos_o: f32, delta: f32, v: f32) -> f32 {
    let (sd, cd) = delta.sin_cos();
    let s = sin_o * cd - cos_o * sd;
    let c = (cos_o * cd + sin_o * sd).abs();
    physical::mp(cos_i, c, sin_i, s, v.clamp(V_MIN, V_MAX))
}

/// Zinke's back-scattering from the averages: `(A_b, Delta_b, sigma_b^2)` (eq. 12-14), clamped finite.
pub fn back_scattering(f: &Fibre) -> (Vec3, f32, f32) {
    let af2 = f.a_f * f.a_f;
    let den = (Vec3::ONE - af2).max(Vec3::splat(1e-3));
    let ab = f.a_b;
    let ab3 = ab * ab * ab;
    let a_b = (ab * af2 / den + ab3 * af2 / (den * den * den)).min(Vec3::ONE);
    // The shift and width are scalars: Zinke's formulas on the luminance of a_f and a_b.
    let (lf, lb) = (luminance(f.a_f).clamp(0.0, 0.999), luminance(f.a_b).max(0.0));
    let d = (1.0 - lf * lf).max(1e-3);
    let delta =
        f.alpha_b * (1.0 - 2.0 * lb * lb / (d * d)) + f.alpha_f * (2.0 * d * d + 4.0 * lf * lf * lb * lb) / (d * d * d);
    let (bf, bb) = (f.beta_f2.max(0.0).sqrt(), f.beta_b2.max(0.0).sqrt());
    let lb3 = lb * lb * lb;
    let num =
        (1.0 + D_B * lf * lf) * (lb * (2.0 * bf * bf + bb * bb).sqrt() + lb3 * (2.0 * bf * bf + 3.0 * bb * bb).sqrt());
    let sigma = num / (lb + lb3 * (2.0 * bf + 3.0 * bb)).max(1e-6);
    (a_b, delta.clamp(-0.25, 0.25), (sigma * sigma).clamp(V_MIN, V_MAX))
}

/// What one crossing lets through, untouched or forward-scattered: `1 - opacity (1 - a_f)`.
pub fn crossing(opacity: f32, a_f: Vec3) -> Vec3 {
    Vec3::ONE - opacity.clamp(0.0, MAX_OPACITY) * (Vec3::ONE - a_f.clamp(Vec3::ZERO, Vec3::ONE))
}

/// The optical depth of one full-coverage crossing, `-ln(1 - opacity)` (opacity capped at [`MAX_OPACITY`]).
pub fn strand_depth(opacity: f32) -> f32 {
    -(1.0 - opacity.clamp(0.0, MAX_OPACITY)).ln()
}

/// The crossings in front of a point from the light's direct transmittance `t_direct` (WGSL: `dual_crossings`):
/// `ln T / ln(1 - opacity)`, capped at 1e4. No light at all (`t_direct` 0: the scalp blocks it) is the cap, so none of
/// it is forward-scattered either.
pub fn crossings(t_direct: f32, opacity: f32) -> f32 {
    if t_direct.is_nan() || t_direct <= 0.0 {
        return 1e4;
    }
    (-t_direct.clamp(1e-30, 1.0).ln() / strand_depth(opacity).max(1e-6)).min(1e4)
}

/// Multiply scattered radiance per unit light at hair-frame directions `wo`, `wi` (WGSL: `dual_shade`):
/// the direct light's local back-scattering plus the forward-scattered light (and its back-scattering),
/// given the direct transmittance `t_direct` toward the light.
#[allow(clippy::too_many_arguments)] // one argument per input of its WGSL twin `dual_shade`, and the table it reads
pub fn shade(
    table: &[[f32; 4]],
    lobes: &HairLobes,
    alpha_deg: f32,
    opacity: f32,
    wo: Vec3,
    wi: Vec3,
    t_direct: f32,
) -> Vec3 {
    let (sin_i, sin_o) = (wi.x.clamp(-1.0, 1.0), wo.x.clamp(-1.0, 1.0));
    let (cos_i, cos_o) = (
        (1.0 - sin_i * sin_i).max(0.0).sqrt(),
        (1.0 - sin_o * sin_o).max(0.0).sqrt(),
    );
    let f = lookup(table, sin_i);
    let (a_b, delta_b, var_b) = back_scattering(&f);
    let phi = physical::azimuth(wi) - physical::azimuth(wo);
    // Direct light, back-scattered by the hair around the point.
    let back = a_b * (m_shifted(cos_i, sin_i, sin_o, cos_o, delta_b, var_b) * (1.0 + phi.cos()) / TWO_PI);
    let mut out = t_direct.clamp(0.0, 1.0) * D_B * back;
    // Forward-scattered light: n crossings in front, each passing 1 - opacity (1 - a_f).
    let n = crossings(t_direct, opacity);
    // No light at all (the scalp blocks it): none reaches the point scattered forward either (not left to the count's
    // cap: faint crossings, opacity near 0, pass nearly all of it even over 1e4 of them).
    if n > 0.0 && t_direct > 0.0 {
        let c = crossing(opacity, f.a_f).max(Vec3::splat(1e-6));
        let t_f = Vec3::new(c.x.ln(), c.y.ln(), c.z.ln()) * n;
        let scattered = (Vec3::new(t_f.x.exp(), t_f.y.exp(), t_f.z.exp()) - Vec3::splat(t_direct)).max(Vec3::ZERO);
        let spread = n * f.beta_f2;
        let alpha = alpha_deg * DEG_TO_RAD;
        let mut fs = Vec3::ZERO;
        for p in 0..4 {
            fs += f.lobes[p] * m_shifted(cos_i, sin_i, sin_o, cos_o, shift(p, alpha), lobes.v[p] + spread);
        }
        let back_spread = a_b * m_shifted(cos_i, sin_i, sin_o, cos_o, delta_b, var_b + spread);
        out += scattered * D_F * (fs + D_B * back_spread) / TWO_PI;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params(sigma_a: Vec3) -> PhysicalParams {
        PhysicalParams {
            beta_m: 0.3,
            beta_n: 0.3,
            alpha_deg: 2.0,
            eta: 1.55,
            sigma_a,
            _pad: 0.0,
        }
    }

    #[test]
    fn averages_conserve_the_fibres_energy() {
        for sigma in [Vec3::ZERO, Vec3::new(0.1, 0.3, 0.8), Vec3::splat(5.0)] {
            for s in [0.0, 0.5, 0.95] {
                let f = fibre(&params(sigma), s);
                let total = f.a_f + f.a_b;
                assert!((total - f.lobes.iter().copied().sum::<Vec3>()).abs().max_element() < 1e-5);
                assert!(total.max_element() <= 1.0 + 1e-4, "{sigma} {s}: {total}");
                if sigma == Vec3::ZERO {
                    // No absorption: a fibre scatters everything (pbrt's white furnace), mostly forward.
                    assert!((total - Vec3::ONE).abs().max_element() < 0.02, "{s}: {total}");
                    assert!(f.a_f.x > f.a_b.x, "{s}: {f:?}");
                }
            }
        }
        // Dark hair scatters little forward.
        assert!(fibre(&params(Vec3::splat(5.0)), 0.2).a_f.x < 0.05);
    }

    #[test]
    fn multiple_scattering_is_finite_non_negative_and_grows_with_lighter_hair() {
        let mut rng = 12345u32;
        let mut next = || {
            rng = rng.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            rng as f32 / u32::MAX as f32
        };
        for _ in 0..300 {
            let p = PhysicalParams {
                beta_m: 0.01 + next(),
                beta_n: 0.01 + next(),
                alpha_deg: 10.0 * next(),
                eta: 1.0 + 2.0 * next(),
                sigma_a: Vec3::new(next(), next(), next()) * 10.0 * next(),
                _pad: 0.0,
            };
            let t = table(&p);
            let lobes = physical::lobes(&p);
            let dir = |a: f32, b: f32| Vec3::new(a.sin(), a.cos() * b.cos(), a.cos() * b.sin());
            let (wo, wi) = (
                dir(3.0 * next() - 1.5, 6.3 * next()),
                dir(3.0 * next() - 1.5, 6.3 * next()),
            );
            for td in [1.0, 0.3, 1e-3, 1e-6, 0.0] {
                let o = next();
                let c = shade(&t, &lobes, p.alpha_deg, o, wo, wi, td);
                assert!(c.is_finite() && c.min_element() >= 0.0, "{p:?} {o} {td}: {c}");
            }
        }
        let (wo, wi) = (
            Vec3::new(0.1, 0.0, 1.0).normalize(),
            Vec3::new(-0.2, 0.3, -0.9).normalize(),
        );
        let at = |sigma: f32| {
            let p = params(Vec3::splat(sigma));
            shade(&table(&p), &physical::lobes(&p), 2.0, 0.7, wo, wi, 0.2).x
        };
        assert!(
            at(0.1) > at(1.0) && at(1.0) > at(5.0),
            "{} {} {}",
            at(0.1),
            at(1.0),
            at(5.0)
        );
    }

    #[test]
    fn crossings_invert_the_transmittance_of_n_crossings_and_stay_finite() {
        // n full crossings of opacity o pass (1 - o)^n: counting them from that transmittance gives n back.
        for o in [0.01f32, 0.1, 0.5, 0.9, 0.9999] {
            for n in [0.0f32, 0.5, 1.0, 3.0, 10.0] {
                let t = (1.0 - o).powf(n);
                if t < 1e-6 {
                    continue;
                }
                let got = crossings(t, o);
                assert!((got - n).abs() <= 1e-3 * n.max(1.0), "o {o} n {n}: {got}");
            }
        }
        // The extremes: no light (the scalp blocks it) and no opacity stay finite, capped at 1e4 crossings.
        for (t, o) in [
            (0.0, 0.5),
            (0.0, 0.0),
            (1.0, 0.0),
            (1e-30, 1e-30),
            (f32::MIN_POSITIVE, 1.0),
            (-1.0, 0.5),
            (2.0, 0.5),
            (f32::NAN, 0.5),
        ] {
            let n = crossings(t, o);
            assert!(n.is_finite() && (0.0..=1e4).contains(&n), "t {t} o {o}: {n}");
        }
        // Where the scalp blocks the light nothing is forward-scattered, onto the scalp or the hair, whatever the
        // crossings' opacity (faint ones would pass most of it even over the count's cap).
        let p = params(Vec3::new(0.2, 0.4, 0.9));
        let (table, lobes) = (table(&p), physical::lobes(&p));
        let (wo, wi) = (
            Vec3::new(0.1, 0.0, 1.0).normalize(),
            Vec3::new(-0.2, 0.3, -0.9).normalize(),
        );
        for o in [0.0, 1e-5, 0.3, 1.0] {
            assert_eq!(scalp_light(&table, o, 0.0), Vec3::ZERO, "opacity {o}");
            assert_eq!(shade(&table, &lobes, 2.0, o, wo, wi, 0.0), Vec3::ZERO, "opacity {o}");
            assert!(shade(&table, &lobes, 2.0, o, wo, wi, 1e-3).is_finite());
        }
        // Fewer crossings in front (more direct light) never scatter less light forward onto the scalp.
        let lit: Vec<f32> = [0.01, 0.1, 0.5, 1.0]
            .iter()
            .map(|&t| scalp_light(&table, 0.3, t).x)
            .collect();
        assert!(lit.windows(2).all(|w| w[0] <= w[1] + 1e-6), "{lit:?}");
    }

    #[test]
    fn lookup_reproduces_the_bins() {
        let p = params(Vec3::new(0.2, 0.4, 0.9));
        let t = table(&p);
        let f = fibre(&p, 5.0 / (BINS - 1) as f32);
        let g = lookup(&t, 5.0 / (BINS - 1) as f32);
        assert!((f.a_f - g.a_f).abs().max_element() < 1e-5 && (f.beta_b2 - g.beta_b2).abs() < 1e-5);
    }
}
