//! Tests of the physical hair model (pbrt-v4 bsdfs_test.cpp style): white furnace, sampling, normalisation, degenerate inputs, full parameter ranges.

use super::super::test_support::*;
use super::*;
use proptest::prelude::*;

fn hair(beta_m: f32, beta_n: f32, sigma_a: Vec3, alpha_deg: f32, eta: f32) -> PhysicalParams {
    PhysicalParams {
        beta_m,
        beta_n,
        alpha_deg,
        eta,
        sigma_a,
        _pad: 0.0,
    }
}

/// pbrt's roughness grid: 0.1, 0.3, 0.5, 0.7, 0.9.
const BETAS: [f32; 5] = [0.1, 0.3, 0.5, 0.7, 0.9];

/// pbrt's `WhiteFurnace` estimator: `int f(wo, wi) |cos theta_i| dwi` by uniform
/// sphere sampling, `h` uniform in `[-1, 1]` (Halton points: bases 2 for h, 3 and 5
/// for wi; the first point has h = -1 exactly). Per channel.
fn furnace_uniform(params: &PhysicalParams, wo: Vec3, count: u64) -> Vec3 {
    let lobes = lobes(params);
    let mut sum = [0f64; 3];
    for i in 0..count {
        let h = -1.0 + 2.0 * radical_inverse(2, i);
        let wi = uniform_sphere(radical_inverse(3, i), radical_inverse(5, i));
        // eval_bsdf(params, ..) * |wi.z|, with the lobes computed once.
        let f = eval_lobes(&lobes, wo, wi, h);
        assert!(f.is_finite() && f.min_element() >= 0.0, "{f:?} at h {h} wi {wi:?}");
        for c in 0..3 {
            sum[c] += f[c] as f64;
        }
    }
    let scale = 4.0 * std::f64::consts::PI / count as f64;
    Vec3::new(
        (sum[0] * scale) as f32,
        (sum[1] * scale) as f32,
        (sum[2] * scale) as f32,
    )
}

/// pbrt's `WhiteFurnaceSampled` estimator: `f |cos| / pdf` with `sample_f`.
fn furnace_sampled(params: &PhysicalParams, wo: Vec3, count: u64, rng: &mut Pcg32) -> Vec3 {
    let mut sum = [0f64; 3];
    for _ in 0..count {
        let h = rng.range(-1.0, 1.0);
        let (uc, u) = (rng.uniform(), [rng.uniform(), rng.uniform()]);
        if let Some(s) = sample_f(params, wo, h, uc, u) {
            if s.pdf > 0.0 {
                let w = s.f * s.wi.z.abs() / s.pdf;
                assert!(w.is_finite(), "{s:?}");
                for c in 0..3 {
                    sum[c] += w[c] as f64;
                }
            }
        }
    }
    Vec3::new(
        (sum[0] / count as f64) as f32,
        (sum[1] / count as f64) as f32,
        (sum[2] / count as f64) as f32,
    )
}

/// Halton points needed for a 5 % furnace estimate. Roughness-0.1 lobes in both
/// directions cover ~1e-4 of the sphere: 1M points are within 1.5 % there, where
/// 100k points are only within 7 %.
fn furnace_count(beta_m: f32, beta_n: f32) -> u64 {
    if beta_m.max(beta_n) < 0.2 {
        1_000_000
    } else if beta_m.min(beta_n) < 0.2 {
        400_000
    } else {
        150_000
    }
}

/// pbrt's `WhiteFurnace`: sigma_a = 0, beta_m and beta_n over pbrt's grid, one
/// random wo, h uniform in [-1, 1]: the estimate is within [0.95, 1.05].
#[test]
fn white_furnace_uniform_sampling_integrates_to_one() {
    let wo = Pcg32::new(2016, 5).unit();
    let mut report = Vec::new();
    for &beta_m in &BETAS {
        for &beta_n in &BETAS {
            let params = hair(beta_m, beta_n, Vec3::ZERO, 0.0, 1.55);
            let est = furnace_uniform(&params, wo, furnace_count(beta_m, beta_n));
            report.push(format!("beta_m {beta_m} beta_n {beta_n}: {:.4}", est.x));
            assert!(
                est.min_element() >= 0.95 && est.max_element() <= 1.05,
                "furnace {est:?} for beta_m {beta_m} beta_n {beta_n} wo {wo:?}"
            );
        }
    }
    eprintln!("white furnace (uniform), wo {wo:.4?}:\n  {}", report.join("\n  "));
}

/// The furnace also holds with cuticle tilt, at both ends of the eta range and for
/// a viewer in the normal plane or near the fibre axis.
#[test]
fn white_furnace_holds_for_tilt_ior_and_view_ends() {
    let mut report = Vec::new();
    let cases = [
        (2.0, 1.55, Vec3::Z),
        (10.0, 1.55, Vec3::new(0.3, -0.4, 0.87).normalize()),
        (0.0, 1.0, Vec3::new(0.9, 0.1, 0.3).normalize()),
        (5.0, 3.0, Vec3::new(-0.2, 0.7, -0.6).normalize()),
        (10.0, 1.0, Vec3::new(0.999, 0.0, 0.0447).normalize()),
    ];
    for (alpha, eta, wo) in cases {
        for (beta_m, beta_n) in [(0.3, 0.3), (0.5, 0.9), (0.9, 0.3)] {
            let params = hair(beta_m, beta_n, Vec3::ZERO, alpha, eta);
            let est = furnace_uniform(&params, wo, furnace_count(beta_m, beta_n));
            report.push(format!(
                "alpha {alpha} eta {eta} wo.x {:.3} beta_m {beta_m} beta_n {beta_n}: {:.4}",
                wo.x, est.x
            ));
            assert!(
                est.min_element() >= 0.95 && est.max_element() <= 1.05,
                "{est:?} {alpha} {eta} {wo:?}"
            );
        }
    }
    eprintln!("white furnace (tilt / ior / view):\n  {}", report.join("\n  "));
}

/// pbrt's `WhiteFurnaceSampled`: the same with importance sampling, within 1 %.
#[test]
fn white_furnace_importance_sampling_integrates_to_one() {
    let mut rng = Pcg32::new(1, 9);
    let wo = rng.unit();
    let mut report = Vec::new();
    for &beta_m in &BETAS {
        for &beta_n in &BETAS {
            let est = furnace_sampled(&hair(beta_m, beta_n, Vec3::ZERO, 0.0, 1.55), wo, 20_000, &mut rng);
            report.push(format!("beta_m {beta_m} beta_n {beta_n}: {:.4}", est.x));
            assert!(est.min_element() >= 0.99 && est.max_element() <= 1.01, "{est:?}");
        }
    }
    eprintln!("white furnace (sampled), wo {wo:.4?}:\n  {}", report.join("\n  "));
}

/// pbrt's `SamplingWeights`: with sigma_a = 0 every sample's weight f |cos| / pdf
/// is 1 within 1 %.
#[test]
fn sampling_weights_are_one() {
    let mut rng = Pcg32::new(3, 1);
    for &beta_m in &BETAS {
        for beta_n in [0.4, 0.6, 0.8] {
            let params = hair(beta_m, beta_n, Vec3::ZERO, 0.0, 1.55);
            for _ in 0..2_000 {
                let h = rng.range(-1.0, 1.0);
                let wo = rng.unit();
                let (uc, u) = (rng.uniform(), [rng.uniform(), rng.uniform()]);
                if let Some(s) = sample_f(&params, wo, h, uc, u) {
                    if s.pdf > 0.0 {
                        let w = s.f * s.wi.z.abs() / s.pdf;
                        assert!(w.min_element() > 0.99 && w.max_element() < 1.01, "{w:?} {s:?}");
                    }
                }
            }
        }
    }
}

/// pbrt's `SamplingConsistency`: importance and uniform estimates of the light
/// `Li(w) = w.z^2` scattered by an absorbing fibre agree within 5 %.
#[test]
fn importance_and_uniform_sampling_agree() {
    let mut rng = Pcg32::new(4, 2);
    for beta_m in [0.2, 0.4, 0.6, 0.8] {
        for beta_n in [0.4, 0.6, 0.8] {
            let params = hair(beta_m, beta_n, Vec3::splat(0.25), 0.0, 1.55);
            let wo = rng.unit();
            let count = 64 * 1024;
            let (mut importance, mut uniform) = (0f64, 0f64);
            for _ in 0..count {
                let h = rng.range(-1.0, 1.0);
                let (uc, u) = (rng.uniform(), [rng.uniform(), rng.uniform()]);
                if let Some(s) = sample_f(&params, wo, h, uc, u) {
                    if s.pdf > 0.0 {
                        importance += (s.f.x * s.wi.z * s.wi.z * s.wi.z.abs() / s.pdf) as f64;
                    }
                }
                let wi = uniform_sphere(u[0], u[1]);
                let f = eval_bsdf(&params, wo, wi, h).x * wi.z * wi.z * wi.z.abs();
                uniform += f as f64 * 4.0 * std::f64::consts::PI; // / count for both
            }
            let err = (importance - uniform).abs() / uniform;
            assert!(err < 0.05, "{importance} vs {uniform} beta_m {beta_m} beta_n {beta_n}");
        }
    }
}

/// `pdf` is the density `sample_f` reports.
#[test]
fn pdf_matches_sample_f() {
    let mut rng = Pcg32::new(8, 8);
    for _ in 0..2_000 {
        let params = hair(rng.range(0.1, 1.0), rng.range(0.1, 1.0), Vec3::splat(0.5), 2.0, 1.55);
        let (wo, h) = (rng.unit(), rng.range(-1.0, 1.0));
        if let Some(s) = sample_f(&params, wo, h, rng.uniform(), [rng.uniform(), rng.uniform()]) {
            let p = pdf(&params, wo, s.wi, h);
            assert!((p - s.pdf).abs() <= 1e-3 * s.pdf.max(1.0), "{p} vs {s:?}");
        }
    }
}

/// Absorbing fibres never reflect more than they receive: furnace <= 1.05.
#[test]
fn absorbing_furnace_is_bounded_by_one() {
    let wo = Pcg32::new(77, 3).unit();
    let mut report = Vec::new();
    let sigmas = [
        Vec3::splat(0.25),
        Vec3::splat(20.0),
        sigma_a_from_melanin(1.3, 0.2),
        sigma_a_from_color(Vec3::new(0.9, 0.6, 0.3), 0.3),
        Vec3::new(0.0, 1e-4, 20.0),
    ];
    for sigma_a in sigmas {
        for (beta_m, beta_n) in [(0.1, 0.5), (0.3, 0.3), (0.9, 0.5)] {
            let params = hair(beta_m, beta_n, sigma_a, 2.0, 1.55);
            let est = furnace_uniform(&params, wo, furnace_count(beta_m, beta_n) / 2);
            report.push(format!(
                "sigma_a {sigma_a:.3?} beta_m {beta_m} beta_n {beta_n}: {est:.4?}"
            ));
            assert!(
                est.max_element() <= 1.05 && est.min_element() >= 0.0,
                "{est:?} {sigma_a:?}"
            );
        }
    }
    eprintln!("absorbing furnace, wo {wo:.4?}:\n  {}", report.join("\n  "));
}

/// pbrt's `HOnTheEdge`: h = -1 must not produce NaN or Inf.
#[test]
fn h_on_the_edge_is_finite() {
    let wo = Vec3::new(0.549_869_66, 0.033_590_17, 0.834_574_76);
    let wi = Vec3::new(-0.373_833_57, -0.919_200_84, 0.123_766_96);
    for h in [-1.0, 1.0] {
        let f = eval_bsdf(&hair(0.1, 0.1, Vec3::ZERO, 0.0, 1.55), wo, wi, h);
        assert!(f.is_finite() && f.min_element() >= 0.0, "{f:?}");
        let f = eval_bsdf(&PhysicalParams::default(), wo, wi, h);
        assert!(f.is_finite() && f.min_element() >= 0.0, "{f:?}");
    }
}

/// `M_p` is a density in theta_i: `int M_p cos theta_i dtheta_i = 1`, on both sides of
/// the `v = 0.1` switch to the log form and at the variances the parameter range
/// reaches (beta_m = 0.01 gives v_1 = 1.3e-5, beta_m = 1 gives v_2 = 110).
#[test]
fn mp_is_normalised() {
    let lo = lobes(&hair(BETA_MIN, 0.3, Vec3::ZERO, 0.0, 1.55));
    let hi = lobes(&hair(1.0, 0.3, Vec3::ZERO, 0.0, 1.55));
    for v in [lo.v[1], lo.v[0], 0.001, 0.02, 0.05, 0.1, 0.100_01, 0.3, 2.0, hi.v[2]] {
        for theta_o in [0.0f32, 0.4, -1.1, 1.5] {
            let n = 100_000;
            let mut sum = 0f64;
            for k in 0..n {
                let theta_i = -PI / 2.0 + PI * (k as f32 + 0.5) / n as f32;
                let m = mp(theta_i.cos(), theta_o.cos(), theta_i.sin(), theta_o.sin(), v);
                assert!(m.is_finite() && m >= 0.0, "{m} v {v}");
                sum += (m * theta_i.cos()) as f64;
            }
            let integral = sum * std::f64::consts::PI / n as f64;
            // pbrt's 10-term I0 is 2 % low near a = 12 (0.083 < v <= 0.1).
            assert!(
                (integral - 1.0).abs() < 0.03,
                "int M_p = {integral} for v {v} theta_o {theta_o}"
            );
        }
    }
}

/// `N_p` is a density in phi over the circle, at every scale beta_n reaches.
#[test]
fn np_is_normalised() {
    for beta_n in [BETA_MIN, 0.1, 0.3, 0.7, 1.0] {
        let s = lobes(&hair(0.3, beta_n, Vec3::ZERO, 0.0, 1.55)).s;
        for p in 0..P_MAX {
            let n = 200_000;
            let mut sum = 0f64;
            for k in 0..n {
                let phi_rel = -PI + TWO_PI * (k as f32 + 0.5) / n as f32;
                sum += np(phi_rel, p, s, 0.3, 0.2) as f64;
            }
            let integral = sum * std::f64::consts::TAU / n as f64;
            assert!(
                (integral - 1.0).abs() < 2e-3,
                "int N_p = {integral} beta_n {beta_n} p {p}"
            );
        }
    }
}

/// With no absorption the orders' attenuations sum to 1 (energy conservation),
/// including at the grazing edges h = +-1 where pbrt's A_3 is 0/0.
#[test]
fn ap_sums_to_one_without_absorption() {
    for eta in [1.0, 1.55, 3.0] {
        for h in [-1.0, -0.5, 0.0, 0.999, 1.0] {
            for cos_theta_o in [0.0, 0.3, 1.0] {
                let a = ap(cos_theta_o, eta, h, Vec3::ONE);
                let sum = a[0] + a[1] + a[2] + a[3];
                assert!((sum - Vec3::ONE).abs().max_element() < 1e-5, "{a:?} eta {eta} h {h}");
            }
        }
    }
}

#[test]
fn fresnel_matches_known_values() {
    // Normal incidence: ((eta-1)/(eta+1))^2.
    assert!((fr_dielectric(1.0, 1.5) - 0.04).abs() < 1e-6);
    assert!((fr_dielectric(1.0, 1.55) - 0.046_520_6).abs() < 1e-6);
    assert_eq!(fr_dielectric(0.0, 1.55), 1.0);
    // From inside beyond the critical angle: total internal reflection.
    assert_eq!(fr_dielectric(-0.1, 1.55), 1.0);
    assert_eq!(fr_dielectric(0.5, 1.0), 0.0);
}

#[test]
fn sigma_a_helpers() {
    // White hair absorbs nothing; black stays finite; darker absorbs more.
    assert_eq!(sigma_a_from_color(Vec3::ONE, 0.3), Vec3::ZERO);
    let black = sigma_a_from_color(Vec3::ZERO, 0.3);
    assert!(black.is_finite() && black.min_element() > 5.0, "{black:?}");
    let mid = sigma_a_from_color(Vec3::splat(0.5), 0.3);
    // (ln 0.5 / 5.888415)^2, the denominator the polynomial gives at beta_n = 0.3.
    assert!((mid.x - 0.013_856_5).abs() < 1e-6, "{mid:?}");
    assert!(sigma_a_from_color(Vec3::splat(0.2), 0.3).x > mid.x);
    for beta_n in [0.0, 0.01, 0.5, 1.0, -1.0, 2.0] {
        for c in [0.0, 1e-9, 0.5, 1.0, 2.0] {
            let s = sigma_a_from_color(Vec3::splat(c), beta_n);
            assert!(s.is_finite() && s.min_element() >= 0.0, "{s:?}");
        }
    }
    // pbrt's melanin absorption, linear in the concentrations.
    assert_eq!(sigma_a_from_melanin(1.0, 0.0), Vec3::new(0.419, 0.697, 1.37));
    assert_eq!(sigma_a_from_melanin(0.0, 1.0), Vec3::new(0.187, 0.4, 1.05));
    assert_eq!(sigma_a_from_melanin(-1.0, -1.0), Vec3::ZERO);
    let s = sigma_a_from_melanin(8.0, 0.0);
    assert!((s - Vec3::new(3.352, 5.576, 10.96)).abs().max_element() < 1e-5);
}

/// The frame is orthonormal and right-handed for every input, with `x = T` and
/// the viewer in the `xz` half-plane `z >= 0`.
#[test]
fn frame_is_orthonormal_for_degenerate_inputs() {
    let mut rng = Pcg32::new(5, 5);
    for (t, _, v) in degenerate_triples(&mut rng) {
        let (x, y, z) = frame(t, v);
        for (a, b) in [(x, y), (y, z), (z, x)] {
            assert!(a.dot(b).abs() < 1e-5, "{t:?} {v:?}");
        }
        for a in [x, y, z] {
            assert!((a.length() - 1.0).abs() < 1e-5, "{t:?} {v:?}");
        }
        assert!((x.cross(y) - z).length() < 1e-5);
        assert!(v.dot(z) >= -1e-6 && v.dot(y).abs() < 1e-5, "{t:?} {v:?} -> {z:?}");
    }
    let (x, _, z) = frame(Vec3::ZERO, Vec3::Z);
    assert_eq!((x, z), (Vec3::X, Vec3::Z));
}

/// `shade` is `eval_bsdf_projected` of the frame's directions, times the light,
/// plus the ambient term.
#[test]
fn shade_is_the_projected_bsdf_times_light() {
    let t = Vec3::Y;
    let l = Vec3::new(0.3, 0.2, 0.9).normalize();
    let v = Vec3::new(-0.2, -0.1, 0.95).normalize();
    let light = Vec3::new(1.5, 1.0, 0.5);
    let p = PhysicalParams::default();
    let (x, y, z) = frame(t, v);
    let wo = Vec3::new(v.dot(x), v.dot(y), v.dot(z));
    let wi = Vec3::new(l.dot(x), l.dot(y), l.dot(z));
    let f = eval_bsdf(&p, wo, wi, 0.2) * wi.z.abs();
    let got = shade(t, l, v, 0.2, light, &p);
    assert!(
        (got - f * light).abs().max_element() < 1e-5 * got.max_element().max(1.0),
        "{got:?}"
    );
}

#[test]
fn degenerate_directions_and_parameter_ends_are_finite() {
    let mut rng = Pcg32::new(13, 7);
    let triples = degenerate_triples(&mut rng);
    for beta_m in [BETA_MIN, 1.0, 0.0] {
        for beta_n in [BETA_MIN, 1.0, 0.0] {
            for alpha in [0.0, 10.0] {
                for eta in [1.0, 3.0] {
                    for sigma in [0.0, 20.0] {
                        let p = hair(beta_m, beta_n, Vec3::splat(sigma), alpha, eta);
                        for (k, &(t, l, v)) in triples.iter().enumerate() {
                            let h = [-1.0, 0.0, 1.0, 0.5][k % 4];
                            let c = shade(t, l, v, h, Vec3::splat(1.5), &p);
                            assert_finite_non_negative(c, &(t, l, v, h, p));
                        }
                    }
                }
            }
        }
    }
}

#[test]
fn sample_f_is_finite_at_the_ends() {
    let mut rng = Pcg32::new(21, 1);
    for beta_m in [BETA_MIN, 1.0] {
        for beta_n in [BETA_MIN, 1.0] {
            for eta in [1.0, 3.0] {
                for sigma in [0.0, 20.0] {
                    let p = hair(beta_m, beta_n, Vec3::splat(sigma), 10.0, eta);
                    for wo in special_units() {
                        for h in [-1.0, 0.0, 1.0] {
                            for (uc, u0, u1) in [(0.0, 0.0, 0.0), (ONE_MINUS_EPSILON, ONE_MINUS_EPSILON, 0.5)]
                                .into_iter()
                                .chain((0..4).map(|_| (rng.uniform(), rng.uniform(), rng.uniform())))
                            {
                                if let Some(s) = sample_f(&p, wo, h, uc, [u0, u1]) {
                                    assert!(
                                        s.wi.is_finite() && s.f.is_finite() && s.pdf.is_finite(),
                                        "{s:?} {p:?} {wo:?} {h}"
                                    );
                                    assert!(s.f.min_element() >= 0.0 && s.pdf >= 0.0);
                                }
                            }
                        }
                    }
                }
            }
        }
    }
}

fn h_value() -> impl Strategy<Value = f32> {
    prop_oneof![Just(-1.0f32), Just(1.0f32), -1f32..=1.0]
}

fn params() -> impl Strategy<Value = PhysicalParams> {
    (
        0.01f32..=1.0,
        0.01f32..=1.0,
        0f32..=10.0,
        1f32..=3.0,
        (0f32..=20.0, 0f32..=20.0, 0f32..=20.0),
    )
        .prop_map(|(beta_m, beta_n, alpha_deg, eta, (r, g, b))| PhysicalParams {
            beta_m,
            beta_n,
            alpha_deg,
            eta,
            sigma_a: Vec3::new(r, g, b),
            _pad: 0.0,
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(3000))]
    #[test]
    fn finite_and_non_negative_over_full_ranges(
        t in unit(), l in unit(), v in unit(), h in h_value(), p in params(),
        light in 0f32..=10.0,
    ) {
        let c = shade(t, l, v, h, Vec3::splat(light), &p);
        prop_assert!(c.is_finite() && c.min_element() >= 0.0, "{c:?}");
        let f = eval_bsdf(&p, v, l, h);
        prop_assert!(f.is_finite() && f.min_element() >= 0.0, "{f:?}");
    }

    #[test]
    fn sampling_is_finite_over_full_ranges(
        wo in unit(), h in h_value(), p in params(), uc in 0f32..1.0, u0 in 0f32..1.0, u1 in 0f32..1.0,
    ) {
        if let Some(s) = sample_f(&p, wo, h, uc, [u0, u1]) {
            prop_assert!(s.wi.is_finite() && s.f.is_finite() && s.pdf.is_finite(), "{s:?}");
            prop_assert!(s.f.min_element() >= 0.0 && s.pdf >= 0.0);
            prop_assert!((s.wi.length() - 1.0).abs() < 1e-3, "{s:?}");
        }
    }
}
