//! Physically based hair fibre scattering, a port of pbrt-v4's `HairBxDF` (d'Eon et al. 2011 longitudinal `M_p`, Chiang et al. 2016 azimuthal `N_p`, Fresnel `A_p`, `p = 0..3`, cuticle tilt `alpha`), CPU twin of `shaders/shading/physical.wgsl`: in, unit tangent T, unit directions to the light L and viewer V, offset `h` across the fibre, light colour*intensity and [`PhysicalParams`]; out, linear RGB radiance `f * |cos theta_i| * light`.
//!
//! Local hair frame (pbrt's): `x` along the fibre (root to tip), `z` the fibre normal
//! facing the viewer (V projected onto the normal plane), `y = z x x` across the
//! fibre; `h` is the offset along `y` in units of the radius. `sin theta = w.x`,
//! `phi = atan2(w.z, w.y)`.
//!
//! What is pbrt's and what is not:
//!
//! - [`eval_bsdf`] is pbrt's `HairBxDF::f`: `sum_p M_p A_p N_p / |cos theta_i|` with
//!   `cos theta_i = wi.z`; [`eval_bsdf_projected`] is the same sum before that
//!   division (`f * |wi.z|`), which is what [`shade`] multiplies by the light: the
//!   cosine of the rendering equation cancels pbrt's division exactly.
//! - [`sample_f`] / [`pdf`] are pbrt's `Sample_f` / `PDF` (`ComputeApPDF`,
//!   `SampleDiscrete`, `SampleTrimmedLogistic`), CPU only (the GPU shades with point
//!   lights and never samples).
//! - there is no ambient `ka` and no `kd`: the fibre's diffuse look comes from the
//!   `TT`/`TRT`/`p >= 3` lobes and `sigma_a`, and light scattered by other fibres from
//!   dual scattering (dual.rs).
//! - NaN-safety guards, each a no-op wherever pbrt's formula is finite:
//!   - `beta_m`, `beta_n` clamped to `[0.01, 1]` (pbrt divides by `v` and `s`, which
//!     are 0 at `beta = 0`); `eta` clamped to `>= 1`, `sigma_a` to `>= 0`, `h` to
//!     `[-1, 1]`;
//!   - the divisions by `cos theta_o` (for `eta'`) and `cos theta_t` (for the path
//!     length) use `max(cos, 1e-6)`, and `eta' >= 1` (true for any `eta >= 1`), so a
//!     direction along the fibre with `eta = 1` or `sigma_a = 0` gives no `0/0`;
//!   - `A_3 = A_2 f T / (1 - T f)` is 0 per channel where `T f = 1` (h = +-1 without
//!     absorption: pbrt skips the division only when all channels are 1);
//!   - the azimuth of a direction within 1e-6 rad of the fibre axis is 0
//!     (`atan2(0, 0)` is undefined in SPIR-V, and near it the angle is rounding noise);
//!   - the logistic CDF is `1/(1+e)` or `e/(1+e)` with `e = exp(-|x|/s)`, which never
//!     overflows; `dphi` is wrapped to `[-pi, pi)` in closed form rather than by
//!     pbrt's `while` loops (same result, no loop to hang on a non-finite input);
//!   - [`sample_f`] clamps the sampled `sin theta_i` to `[-1, 1]` and returns `None`
//!     where every `A_p` is 0 (pbrt would divide by 0).
//! - `I0` sums the same 10 series terms as pbrt, by the ratio of successive terms
//!   (`x^2/4 / i^2`) instead of integer factorials, so that WGSL (no `i64`) computes
//!   it identically. pbrt's small-`v` care is kept: `M_p` uses the log form
//!   `exp(log I0(a) - b - 1/v + 0.6931 + ln(1/(2v)))` when `v <= 0.1`. (pbrt's 10-term
//!   `I0` is up to 2 % low for `a` just below 12, which `M_p` reaches when
//!   `0.083 < v <= 0.1`, e.g. `beta_m = 0.3`; kept, as in pbrt.)

use glam::Vec3;

use super::{perpendicular, safe_asin, safe_sqrt, DEG_TO_RAD, PI, TWO_PI};

/// Scattering orders evaluated explicitly (`R`, `TT`, `TRT`); order `P_MAX` holds all
/// higher orders, as pbrt's `pMax`.
pub const P_MAX: usize = 3;
/// Smallest roughness used: `beta_m` and `beta_n` are clamped to `[BETA_MIN, 1]`.
pub const BETA_MIN: f32 = 0.01;
/// Floor of the divisors `cos theta_o` and `cos theta_t` (WGSL: `PHYSICAL_MIN_COS`).
pub const MIN_COS: f32 = 1e-6;
/// Squared distance from the fibre axis below which a direction's azimuth is 0
/// (WGSL: `PHYSICAL_AXIS_EPS2`).
pub const AXIS_EPS2: f32 = 1e-12;
/// Floor of the colour in [`sigma_a_from_color`], so black stays finite.
pub const COLOR_MIN: f32 = 1e-6;
/// `sqrt(pi / 8)` (pbrt's `SqrtPiOver8`).
const SQRT_PI_OVER_8: f32 = 0.626_657_07;
/// `ln(2 pi)`.
const LN_TWO_PI: f32 = 1.837_877;
/// The largest `f32` below 1 (pbrt's `OneMinusEpsilon`).
const ONE_MINUS_EPSILON: f32 = 1.0 - f32::EPSILON / 2.0;

/// Physical hair parameters (WGSL: `struct PhysicalParams`; keep in sync with
/// `shaders/shading/physical.wgsl`; layout checked by a naga test).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct PhysicalParams {
    /// Longitudinal roughness `beta_m`, `[0.01, 1]` (pbrt default 0.3).
    pub beta_m: f32,
    /// Azimuthal roughness `beta_n`, `[0.01, 1]` (pbrt default 0.3).
    pub beta_n: f32,
    /// Cuticle scale tilt `alpha` in degrees, `[0, 10]` (pbrt default 2).
    pub alpha_deg: f32,
    /// Index of refraction of the fibre interior, `[1, 3]` (pbrt default 1.55).
    pub eta: f32,
    /// Absorption coefficient per unit radius, linear RGB, each `[0, 20]`: see
    /// [`sigma_a_from_color`] and [`sigma_a_from_melanin`].
    pub sigma_a: Vec3,
    /// Padding (the WGSL struct is 32 bytes); the physical model has no ambient term.
    pub _pad: f32,
}

impl Default for PhysicalParams {
    /// pbrt's defaults (`beta_m = beta_n = 0.3`, `alpha = 2`, `eta = 1.55`) with the
    /// thesis's hair colour (97, 87, 77) sRGB = (0.119538, 0.095307, 0.074214) linear
    /// turned into `sigma_a`, and no ambient.
    fn default() -> Self {
        PhysicalParams {
            beta_m: 0.3,
            beta_n: 0.3,
            alpha_deg: 2.0,
            eta: 1.55,
            sigma_a: sigma_a_from_color(Vec3::new(0.119_538, 0.095_307, 0.074_214), 0.3),
            _pad: 0.0,
        }
    }
}

/// Absorption `sigma_a` that gives a fibre (with multiple scattering) the colour
/// `color` (linear RGB in `[0, 1]`) at azimuthal roughness `beta_n`: Chiang et al.
/// 2016's fit, as pbrt-v4's `HairBxDF::SigmaAFromReflectance`. The colour is clamped
/// to `[COLOR_MIN, 1]` and `beta_n` to `[0, 1]` (WGSL: `physical_sigma_a_from_color`).
pub fn sigma_a_from_color(color: Vec3, beta_n: f32) -> Vec3 {
    let bn = beta_n.clamp(0.0, 1.0);
    let bn2 = bn * bn;
    let bn3 = bn2 * bn;
    let bn4 = bn2 * bn2;
    let bn5 = bn4 * bn;
    let denom = 5.969 - 0.215 * bn + 2.532 * bn2 - 10.73 * bn3 + 5.574 * bn4 + 0.245 * bn5;
    let c = color.clamp(Vec3::splat(COLOR_MIN), Vec3::ONE);
    let x = Vec3::new(c.x.ln(), c.y.ln(), c.z.ln()) / denom;
    x * x
}

/// Absorption `sigma_a` from eumelanin and pheomelanin concentrations (clamped to
/// `>= 0`; ~0-8 black to blond), pbrt-v4's `HairBxDF::SigmaAFromConcentration`
/// (WGSL: `physical_sigma_a_from_melanin`).
pub fn sigma_a_from_melanin(eumelanin: f32, pheomelanin: f32) -> Vec3 {
    let eumelanin_sigma_a = Vec3::new(0.419, 0.697, 1.37);
    let pheomelanin_sigma_a = Vec3::new(0.187, 0.4, 1.05);
    eumelanin.max(0.0) * eumelanin_sigma_a + pheomelanin.max(0.0) * pheomelanin_sigma_a
}

/// The per-parameter constants of pbrt's `HairBxDF` constructor (WGSL:
/// `struct PhysicalLobes`, `v` a `vec4`, the alpha terms `vec3`s).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HairLobes {
    /// Longitudinal variance `v_p` per order `p = 0..=P_MAX`.
    pub v: [f32; 4],
    /// Azimuthal logistic scale `s`.
    pub s: f32,
    /// `sin(2^k alpha)` for `k = 0, 1, 2`.
    pub sin2k_alpha: [f32; 3],
    /// `cos(2^k alpha)` for `k = 0, 1, 2`.
    pub cos2k_alpha: [f32; 3],
    /// Clamped index of refraction.
    pub eta: f32,
    /// Clamped absorption.
    pub sigma_a: Vec3,
}

/// pbrt's `HairBxDF` constructor: variances, logistic scale and tilt terms from the
/// (clamped) parameters (WGSL: `physical_lobes`).
pub fn lobes(params: &PhysicalParams) -> HairLobes {
    let bm = params.beta_m.clamp(BETA_MIN, 1.0);
    let bn = params.beta_n.clamp(BETA_MIN, 1.0);
    // Longitudinal variance from beta_m (d'Eon 2011 fit, pbrt).
    let bm2 = bm * bm;
    let bm4 = bm2 * bm2;
    let bm5 = bm4 * bm;
    let bm10 = bm5 * bm5;
    let bm20 = bm10 * bm10;
    let v_root = 0.726 * bm + 0.812 * bm2 + 3.7 * bm20;
    let v0 = v_root * v_root;
    // Azimuthal logistic scale from beta_n (Chiang 2016 fit, pbrt).
    let bn2 = bn * bn;
    let bn4 = bn2 * bn2;
    let bn5 = bn4 * bn;
    let bn10 = bn5 * bn5;
    let bn20 = bn10 * bn10;
    let bn22 = bn20 * bn2;
    let s = SQRT_PI_OVER_8 * (0.265 * bn + 1.194 * bn2 + 5.372 * bn22);
    // sin/cos of alpha, 2 alpha, 4 alpha by double angles.
    let sin0 = (params.alpha_deg * DEG_TO_RAD).sin();
    let cos0 = safe_sqrt(1.0 - sin0 * sin0);
    let sin1 = 2.0 * cos0 * sin0;
    let cos1 = cos0 * cos0 - sin0 * sin0;
    let sin2 = 2.0 * cos1 * sin1;
    let cos2 = cos1 * cos1 - sin1 * sin1;
    HairLobes {
        v: [v0, 0.25 * v0, 4.0 * v0, 4.0 * v0],
        s,
        sin2k_alpha: [sin0, sin1, sin2],
        cos2k_alpha: [cos0, cos1, cos2],
        eta: params.eta.max(1.0),
        sigma_a: params.sigma_a.max(Vec3::ZERO),
    }
}

/// Modified Bessel function of the first kind, order 0: the first 10 terms of
/// `sum_i (x^2/4)^i / (i!)^2`, as pbrt's `I0` (WGSL: `physical_i0`).
pub fn i0(x: f32) -> f32 {
    let q = x * x * 0.25;
    let mut term = 1.0;
    let mut val = 1.0;
    for i in 1..10 {
        term *= q / (i * i) as f32;
        val += term;
    }
    val
}

/// `ln I0(x)`, asymptotic for `x > 12`, as pbrt's `LogI0` (WGSL: `physical_log_i0`).
pub fn log_i0(x: f32) -> f32 {
    if x > 12.0 {
        return x + 0.5 * (-LN_TWO_PI + (1.0 / x).ln() + 1.0 / (8.0 * x));
    }
    i0(x).ln()
}

/// Longitudinal scattering `M_p` (d'Eon et al. 2011), pbrt's `Mp`, log form for
/// `v <= 0.1` (WGSL: `physical_mp`). `0.6931` is pbrt's literal for `ln 2`, kept so
/// that the port (and its WGSL twin) matches pbrt to the digit.
#[allow(clippy::approx_constant)] // pbrt's literal 0.6931 for ln 2, kept to match pbrt and the WGSL twin to the digit
pub fn mp(cos_theta_i: f32, cos_theta_o: f32, sin_theta_i: f32, sin_theta_o: f32, v: f32) -> f32 {
    let a = cos_theta_i * cos_theta_o / v;
    let b = sin_theta_i * sin_theta_o / v;
    if v <= 0.1 {
        return (log_i0(a) - b - 1.0 / v + 0.6931 + (1.0 / (2.0 * v)).ln()).exp();
    }
    ((-b).exp() * i0(a)) / ((1.0 / v).sinh() * 2.0 * v)
}

/// Dielectric Fresnel reflectance for unpolarised light, pbrt-v4's `FrDielectric`
/// (WGSL: `physical_fr_dielectric`).
pub fn fr_dielectric(cos_theta_i: f32, eta: f32) -> f32 {
    let mut cos_i = cos_theta_i.clamp(-1.0, 1.0);
    let mut eta = eta;
    // Potentially flip the interface orientation.
    if cos_i < 0.0 {
        eta = 1.0 / eta;
        cos_i = -cos_i;
    }
    // Snell's law; total internal reflection.
    let sin2_i = 1.0 - cos_i * cos_i;
    let sin2_t = sin2_i / (eta * eta);
    if sin2_t >= 1.0 {
        return 1.0;
    }
    let cos_t = safe_sqrt(1.0 - sin2_t);
    let r_parl = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
    let r_perp = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
    (r_parl * r_parl + r_perp * r_perp) / 2.0
}

/// Attenuation `A_p` for `p = 0..=P_MAX`, pbrt's `Ap`; `transmittance` is one pass
/// through the fibre (WGSL: `physical_ap`).
pub fn ap(cos_theta_o: f32, eta: f32, h: f32, transmittance: Vec3) -> [Vec3; 4] {
    // p = 0: reflection at the first intersection.
    let cos_gamma_o = safe_sqrt(1.0 - h * h);
    let cos_theta = cos_theta_o * cos_gamma_o;
    let f = fr_dielectric(cos_theta, eta);
    let ap0 = Vec3::splat(f);
    // p = 1: two transmissions.
    let ap1 = (1.0 - f) * (1.0 - f) * transmittance;
    // p = 2: one more internal reflection.
    let ap2 = ap1 * transmittance * f;
    // p >= 3: geometric series of further internal reflections, 0 where T f = 1.
    let denom = Vec3::ONE - transmittance * f;
    let ap3 = Vec3::select(
        denom.cmpgt(Vec3::ZERO),
        ap2 * f * transmittance / denom.max(Vec3::splat(f32::MIN_POSITIVE)),
        Vec3::ZERO,
    );
    [ap0, ap1, ap2, ap3]
}

/// Azimuthal exit offset `Phi(p, gamma_o, gamma_t) = 2 p gamma_t - 2 gamma_o + p pi`
/// (WGSL: `physical_phi`).
pub fn phi(p: usize, gamma_o: f32, gamma_t: f32) -> f32 {
    let pf = p as f32;
    2.0 * pf * gamma_t - 2.0 * gamma_o + pf * PI
}

/// Logistic density with scale `s` (WGSL: `physical_logistic`).
pub fn logistic(x: f32, s: f32) -> f32 {
    let x = x.abs();
    let e = (-x / s).exp();
    e / (s * (1.0 + e) * (1.0 + e))
}

/// Logistic CDF with scale `s`, in a form that never overflows
/// (WGSL: `physical_logistic_cdf`).
pub fn logistic_cdf(x: f32, s: f32) -> f32 {
    let e = (-x.abs() / s).exp();
    if x >= 0.0 {
        return 1.0 / (1.0 + e);
    }
    e / (1.0 + e)
}

/// Logistic density restricted (and renormalised) to `[a, b]`
/// (WGSL: `physical_trimmed_logistic`).
pub fn trimmed_logistic(x: f32, s: f32, a: f32, b: f32) -> f32 {
    logistic(x, s) / (logistic_cdf(b, s) - logistic_cdf(a, s))
}

/// Azimuthal scattering `N_p` (Chiang et al. 2016), pbrt's `Np`
/// (WGSL: `physical_np`).
pub fn np(phi_rel: f32, p: usize, s: f32, gamma_o: f32, gamma_t: f32) -> f32 {
    let dphi = phi_rel - phi(p, gamma_o, gamma_t);
    // Wrap to [-pi, pi).
    let dphi = dphi - TWO_PI * ((dphi + PI) / TWO_PI).floor();
    trimmed_logistic(dphi, s, -PI, PI)
}

/// `(sin, cos)` of `theta_o` tilted by the cuticle scales for order `p`, as pbrt
/// (`R`: `-2 alpha`, `TT`: `+alpha`, `TRT`: `+4 alpha`, `p >= 3`: none)
/// (WGSL: `physical_tilt`, returning `vec2(sin, cos)`).
pub fn tilt(p: usize, sin_theta_o: f32, cos_theta_o: f32, lobes: &HairLobes) -> (f32, f32) {
    let s = &lobes.sin2k_alpha;
    let c = &lobes.cos2k_alpha;
    if p == 0 {
        return (
            sin_theta_o * c[1] - cos_theta_o * s[1],
            cos_theta_o * c[1] + sin_theta_o * s[1],
        );
    }
    if p == 1 {
        return (
            sin_theta_o * c[0] + cos_theta_o * s[0],
            cos_theta_o * c[0] - sin_theta_o * s[0],
        );
    }
    if p == 2 {
        return (
            sin_theta_o * c[2] + cos_theta_o * s[2],
            cos_theta_o * c[2] - sin_theta_o * s[2],
        );
    }
    (sin_theta_o, cos_theta_o)
}

/// Azimuth `phi = atan2(w.z, w.y)` in the hair frame; 0 within `1e-6` rad of the
/// fibre axis, where `atan2` of two rounding-noise components (undefined in SPIR-V at
/// `(0, 0)`) would differ between CPU and GPU (WGSL: `physical_azimuth`).
pub fn azimuth(w: Vec3) -> f32 {
    let along_axis = w.y * w.y + w.z * w.z < AXIS_EPS2;
    if along_axis {
        return 0.0;
    }
    w.z.atan2(w.y)
}

/// The refracted ray's `(sin gamma_t, cos gamma_t, gamma_t)` for an outgoing
/// `sin theta_o` (Bravais: `eta' = sqrt(eta^2 - sin^2 theta_o) / cos theta_o`)
/// (WGSL: `physical_gamma_t`, returning a `vec3`).
pub fn gamma_t(sin_theta_o: f32, cos_theta_o: f32, eta: f32, h: f32) -> (f32, f32, f32) {
    let etap = (safe_sqrt(eta * eta - sin_theta_o * sin_theta_o) / cos_theta_o.max(MIN_COS)).max(1.0);
    let sin_gamma_t = h / etap;
    let cos_gamma_t = safe_sqrt(1.0 - sin_gamma_t * sin_gamma_t);
    (sin_gamma_t, cos_gamma_t, safe_asin(sin_gamma_t))
}

/// Transmittance of one pass through the fibre, `exp(-sigma_a 2 cos gamma_t / cos theta_t)`
/// (WGSL: `physical_transmittance`).
pub fn transmittance(sigma_a: Vec3, sin_theta_o: f32, eta: f32, cos_gamma_t: f32) -> Vec3 {
    let sin_theta_t = sin_theta_o / eta;
    let cos_theta_t = safe_sqrt(1.0 - sin_theta_t * sin_theta_t);
    let x = -sigma_a * (2.0 * cos_gamma_t / cos_theta_t.max(MIN_COS));
    Vec3::new(x.x.exp(), x.y.exp(), x.z.exp())
}

/// `f(wo, wi) * |cos theta_i|` (pbrt's `fsum` before its final division) in the hair
/// frame, for precomputed [`HairLobes`] (WGSL: `physical_eval_lobes`).
#[allow(clippy::needless_range_loop)] // indexed by order p, as the WGSL twin
pub fn eval_lobes(lobes: &HairLobes, wo: Vec3, wi: Vec3, h: f32) -> Vec3 {
    let h = h.clamp(-1.0, 1.0);
    let gamma_o = safe_asin(h);
    // Hair coordinate system terms of wo and wi.
    let sin_theta_o = wo.x;
    let cos_theta_o = safe_sqrt(1.0 - sin_theta_o * sin_theta_o);
    let phi_o = azimuth(wo);
    let sin_theta_i = wi.x;
    let cos_theta_i = safe_sqrt(1.0 - sin_theta_i * sin_theta_i);
    let phi_i = azimuth(wi);
    // Refracted ray and one pass of absorption.
    let (_, cos_gamma_t, gamma_t) = gamma_t(sin_theta_o, cos_theta_o, lobes.eta, h);
    let t = transmittance(lobes.sigma_a, sin_theta_o, lobes.eta, cos_gamma_t);
    // Sum the lobes.
    let phi_rel = phi_i - phi_o;
    let ap = ap(cos_theta_o, lobes.eta, h, t);
    let mut fsum = Vec3::ZERO;
    for p in 0..P_MAX {
        let (sin_thetap_o, cos_thetap_o) = tilt(p, sin_theta_o, cos_theta_o, lobes);
        fsum += mp(cos_theta_i, cos_thetap_o.abs(), sin_theta_i, sin_thetap_o, lobes.v[p])
            * ap[p]
            * np(phi_rel, p, lobes.s, gamma_o, gamma_t);
    }
    // Orders beyond P_MAX: untilted, azimuthally uniform.
    fsum += mp(cos_theta_i, cos_theta_o, sin_theta_i, sin_theta_o, lobes.v[P_MAX]) * ap[P_MAX] / TWO_PI;
    fsum
}

/// `f(wo, wi) * |cos theta_i|` in the hair frame: the BSDF with the rendering
/// equation's cosine applied (WGSL: `physical_eval_bsdf_projected`).
pub fn eval_bsdf_projected(params: &PhysicalParams, wo: Vec3, wi: Vec3, h: f32) -> Vec3 {
    eval_lobes(&lobes(params), wo, wi, h)
}

/// pbrt's `HairBxDF::f(wo, wi)` in the hair frame (unit `wo`, `wi`; `x` along the
/// fibre): `fsum / |wi.z|`, or `fsum` where `wi.z = 0` (WGSL: `physical_eval_bsdf`).
pub fn eval_bsdf(params: &PhysicalParams, wo: Vec3, wi: Vec3, h: f32) -> Vec3 {
    let fsum = eval_bsdf_projected(params, wo, wi, h);
    let cos_i = wi.z.abs();
    if cos_i > 0.0 {
        return fsum / cos_i;
    }
    fsum
}

/// The hair frame `(x, y, z)` from the tangent and the direction to the viewer:
/// `x = T`, `z` = V projected onto the normal plane, `y = z x x`; with fallbacks for
/// a zero tangent (`+X`) and a viewer along the fibre ([`perpendicular`])
/// (WGSL: `physical_frame`, returning a `mat3x3` with columns x, y, z).
pub fn frame(t: Vec3, v: Vec3) -> (Vec3, Vec3, Vec3) {
    let t_len2 = t.dot(t);
    let x = if t_len2 > 1e-12 { t / t_len2.sqrt() } else { Vec3::X };
    let v_perp = v - v.dot(x) * x;
    let v_len2 = v_perp.dot(v_perp);
    let z = if v_len2 > 1e-12 {
        v_perp / v_len2.sqrt()
    } else {
        perpendicular(x)
    };
    let y = z.cross(x);
    (x, y, z)
}

/// Physical hair radiance towards the viewer (WGSL: `physical_shade`):
/// `f(wo, wi) |cos theta_i| * light`, where `light` is the light's
/// colour times intensity (irradiance-normalised, as for a point light `I / r^2`).
pub fn shade(t: Vec3, l: Vec3, v: Vec3, h: f32, light: Vec3, params: &PhysicalParams) -> Vec3 {
    let (x, y, z) = frame(t, v);
    let wo = Vec3::new(v.dot(x), v.dot(y), v.dot(z));
    let wi = Vec3::new(l.dot(x), l.dot(y), l.dot(z));
    let fsum = eval_bsdf_projected(params, wo, wi, h);
    fsum * light
}

/// Test hook: compares this file's private constants with the WGSL twin's.
#[cfg(test)]
pub(super) fn check_private_constants(wgsl: impl Fn(&str) -> f32) {
    assert_eq!(wgsl("PHYSICAL_SQRT_PI_OVER_8"), SQRT_PI_OVER_8);
    assert_eq!(SQRT_PI_OVER_8, 0.626_657_069_f64 as f32);
    assert_eq!(wgsl("PHYSICAL_LN_TWO_PI"), LN_TWO_PI);
    assert_eq!(LN_TWO_PI, std::f64::consts::TAU.ln() as f32);
    assert_eq!(ONE_MINUS_EPSILON, f32::from_bits(1.0f32.to_bits() - 1));
}

/// A sampled incident direction with its BSDF value and density.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HairSample {
    /// Sampled unit `wi` in the hair frame.
    pub wi: Vec3,
    /// `f(wo, wi)` ([`eval_bsdf`], pbrt's convention: divided by `|wi.z|`).
    pub f: Vec3,
    /// Solid-angle density of `wi`.
    pub pdf: f32,
}

/// pbrt's `ComputeApPDF`: the probability of choosing each order `p`, `None` where
/// every `A_p` is 0.
pub fn ap_pdf(lobes: &HairLobes, cos_theta_o: f32, h: f32) -> Option<[f32; 4]> {
    let sin_theta_o = safe_sqrt(1.0 - cos_theta_o * cos_theta_o);
    let (_, cos_gamma_t, _) = gamma_t(sin_theta_o, cos_theta_o, lobes.eta, h);
    let t = transmittance(lobes.sigma_a, sin_theta_o, lobes.eta, cos_gamma_t);
    let ap = ap(cos_theta_o, lobes.eta, h, t);
    let avg = ap.map(|a| (a.x + a.y + a.z) / 3.0);
    let sum_y: f32 = avg.iter().sum();
    if sum_y.is_nan() || sum_y <= 0.0 {
        return None;
    }
    Some(avg.map(|a| a / sum_y))
}

/// pbrt's `SampleDiscrete`: an index drawn with probability `weights[i] / sum`, and
/// `u` remapped to `[0, 1)` within the chosen bucket.
fn sample_discrete(weights: &[f32; 4], u: f32) -> (usize, f32) {
    let sum: f32 = weights.iter().sum();
    let mut up = u * sum;
    if up >= sum {
        up = f32::from_bits(sum.to_bits() - 1);
    }
    let mut offset = 0;
    let mut acc = 0.0;
    while offset < 3 && acc + weights[offset] <= up {
        acc += weights[offset];
        offset += 1;
    }
    let w = weights[offset];
    let u_remapped = if w > 0.0 {
        ((up - acc) / w).clamp(0.0, ONE_MINUS_EPSILON)
    } else {
        0.0
    };
    (offset, u_remapped)
}

/// pbrt's `SampleTrimmedLogistic`: invert the logistic CDF restricted to `[a, b]`.
fn sample_trimmed_logistic(u: f32, s: f32, a: f32, b: f32) -> f32 {
    let cdf_a = logistic_cdf(a, s);
    let cdf_b = logistic_cdf(b, s);
    let u = (1.0 - u) * cdf_a + u * cdf_b;
    let x = -s * (1.0 / u - 1.0).ln();
    if x.is_nan() {
        return 0.0;
    }
    x.clamp(a, b)
}

/// Density of the orders' lobes at `(sin, cos) theta_i`, azimuth offset `dphi`.
#[allow(clippy::needless_range_loop)] // indexed by order p, as eval_lobes
fn lobes_pdf(
    lobes: &HairLobes,
    ap_pdf: &[f32; 4],
    (sin_theta_o, cos_theta_o): (f32, f32),
    (sin_theta_i, cos_theta_i): (f32, f32),
    dphi: f32,
    gamma_o: f32,
    gamma_t: f32,
) -> f32 {
    let mut pdf = 0.0;
    for p in 0..P_MAX {
        let (sin_thetap_o, cos_thetap_o) = tilt(p, sin_theta_o, cos_theta_o, lobes);
        pdf += mp(cos_theta_i, cos_thetap_o.abs(), sin_theta_i, sin_thetap_o, lobes.v[p])
            * ap_pdf[p]
            * np(dphi, p, lobes.s, gamma_o, gamma_t);
    }
    pdf += mp(cos_theta_i, cos_theta_o, sin_theta_i, sin_theta_o, lobes.v[P_MAX]) * ap_pdf[P_MAX] / TWO_PI;
    pdf
}

/// pbrt's `HairBxDF::Sample_f`: importance-sample `wi` for `wo` (hair frame) from
/// uniform `uc` and `u` in `[0, 1)`; `None` where the BSDF is 0 for every order.
pub fn sample_f(params: &PhysicalParams, wo: Vec3, h: f32, uc: f32, u: [f32; 2]) -> Option<HairSample> {
    let lobes = lobes(params);
    let h = h.clamp(-1.0, 1.0);
    let gamma_o = safe_asin(h);
    let sin_theta_o = wo.x;
    let cos_theta_o = safe_sqrt(1.0 - sin_theta_o * sin_theta_o);
    let phi_o = azimuth(wo);
    // Choose the order p.
    let ap_pdf = ap_pdf(&lobes, cos_theta_o, h)?;
    let (p, uc) = sample_discrete(&ap_pdf, uc);
    let (sin_thetap_o, cos_thetap_o) = tilt(p, sin_theta_o, cos_theta_o, &lobes);
    // Sample M_p for theta_i.
    let v = lobes.v[p];
    let cos_theta = 1.0 + v * (u[0].max(1e-5) + (1.0 - u[0]) * (-2.0 / v).exp()).ln();
    let sin_theta = safe_sqrt(1.0 - cos_theta * cos_theta);
    let cos_phi = (TWO_PI * u[1]).cos();
    let sin_theta_i = (-cos_theta * sin_thetap_o + sin_theta * cos_phi * cos_thetap_o).clamp(-1.0, 1.0);
    let cos_theta_i = safe_sqrt(1.0 - sin_theta_i * sin_theta_i);
    // Sample N_p for the azimuth offset.
    let (_, _, gamma_t) = gamma_t(sin_theta_o, cos_theta_o, lobes.eta, h);
    let dphi = if p < P_MAX {
        phi(p, gamma_o, gamma_t) + sample_trimmed_logistic(uc, lobes.s, -PI, PI)
    } else {
        TWO_PI * uc
    };
    let phi_i = phi_o + dphi;
    let wi = Vec3::new(sin_theta_i, cos_theta_i * phi_i.cos(), cos_theta_i * phi_i.sin());
    let pdf = lobes_pdf(
        &lobes,
        &ap_pdf,
        (sin_theta_o, cos_theta_o),
        (sin_theta_i, cos_theta_i),
        dphi,
        gamma_o,
        gamma_t,
    );
    let fsum = eval_lobes(&lobes, wo, wi, h);
    let cos_i = wi.z.abs();
    let f = if cos_i > 0.0 { fsum / cos_i } else { fsum };
    Some(HairSample { wi, f, pdf })
}

/// pbrt's `HairBxDF::PDF`: the density [`sample_f`] samples `wi` with, for `wo`.
pub fn pdf(params: &PhysicalParams, wo: Vec3, wi: Vec3, h: f32) -> f32 {
    let lobes = lobes(params);
    let h = h.clamp(-1.0, 1.0);
    let gamma_o = safe_asin(h);
    let sin_theta_o = wo.x;
    let cos_theta_o = safe_sqrt(1.0 - sin_theta_o * sin_theta_o);
    let sin_theta_i = wi.x;
    let cos_theta_i = safe_sqrt(1.0 - sin_theta_i * sin_theta_i);
    let Some(ap_pdf) = ap_pdf(&lobes, cos_theta_o, h) else {
        return 0.0;
    };
    let (_, _, gamma_t) = gamma_t(sin_theta_o, cos_theta_o, lobes.eta, h);
    let dphi = azimuth(wi) - azimuth(wo);
    lobes_pdf(
        &lobes,
        &ap_pdf,
        (sin_theta_o, cos_theta_o),
        (sin_theta_i, cos_theta_i),
        dphi,
        gamma_o,
        gamma_t,
    )
}

#[cfg(test)]
#[path = "physical_tests.rs"]
mod tests;
