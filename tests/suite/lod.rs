//! Level of detail and culling (issue 29): the kept strands are a deterministic, nested prefix of a fixed rank order
//! (CPU twin and the GPU's `lod_rank` and `bounds`); coverage and brightness stay where they were across fractions (the
//! GPU's exact composite, and the CPU twin over Poisson pixels, light-map footprints included: dual scattering's
//! forward light); culling changes no pixel (camera and light, the
//! compute and the hardware rasterizers); a dolly's luminance changes smoothly; one strand per guide and imported
//! curves thin too. Small images and few strands: lavapipe is slow.

use super::gpu::renderer;
use comb::groom::rng::Pcg32;
use comb::groom::schema::{self, Groom, LodMode};
use comb::groom::{self, load};
use comb::render::{camera::Camera, Frame, Layer, Renderer, Request, SceneGpu};
use comb::twin::interpolate::{self as cpu, InterpolateParams};
use comb::twin::lod::{self, Thinning};
use glam::{Vec3, Vec4};

fn scene(overrides: &[&str]) -> groom::Scene {
    let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    groom::bake(load::load_default(&o).unwrap()).unwrap()
}

/// The groom of `overrides` and `extra` (render-time fields only: the scene baked from `overrides` stays valid).
fn groom_of(overrides: &[&str], extra: &[&str]) -> Groom {
    let o: Vec<String> = overrides.iter().chain(extra).map(|s| s.to_string()).collect();
    load::load_default(&o).unwrap().groom
}

fn request(g: &Groom, layers: &[Layer]) -> Request {
    Request {
        width: g.outputs.width,
        height: g.outputs.height,
        layers: layers.to_vec(),
        floor: false,
    }
}

fn render(r: &Renderer, g: &Groom, prepared: &SceneGpu, layers: &[Layer]) -> Frame {
    r.render(g, prepared, &request(g, layers)).unwrap()
}

/// `g` with level of detail off.
fn off(g: &Groom) -> Groom {
    let mut g = g.clone();
    g.lod.mode = LodMode::Off;
    g
}

/// `g` with the kept fraction forced to `f` (before the fade): a target far below the density (bias -8, 0.5 strands
/// per pixel), so `min_fraction` decides.
fn forced(g: &Groom, f: f32) -> Groom {
    let mut g = g.clone();
    g.lod.mode = LodMode::Auto;
    g.lod.bias = -8.0;
    g.lod.strands_per_pixel = 0.5;
    g.lod.min_fraction = f;
    g
}

fn mean(v: impl Iterator<Item = f32>) -> f64 {
    let (mut s, mut n) = (0.0f64, 0usize);
    for x in v {
        s += x as f64;
        n += 1;
    }
    s / n.max(1) as f64
}

fn mean_alpha(f: &Frame) -> f64 {
    mean(f.layer(&Layer::Alpha).unwrap().iter().copied())
}

fn mean_luminance(f: &Frame) -> f64 {
    mean(
        f.layer(&Layer::Beauty)
            .unwrap()
            .chunks_exact(4)
            .map(|p| 0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2]),
    )
}

fn all_finite(f: &Frame) -> bool {
    f.layers.iter().all(|(_, p)| p.iter().all(|x| x.is_finite()))
}

fn max_abs_diff(a: &[f32], b: &[f32]) -> f32 {
    assert_eq!(a.len(), b.len());
    a.iter().zip(b).fold(0.0f32, |m, (x, y)| m.max((x - y).abs()))
}

/// Test 1: The kept strands are a prefix of a fixed rank order: deterministic, nested across fractions, every guide
/// thinned evenly; the GPU's ranks and bounding spheres are the CPU's.
#[test]
fn the_kept_strands_are_deterministic_nested_and_the_gpu_ranks_and_bounds_are_the_twins() {
    let s = scene(&[
        "guides.count=37",
        "strands.per_guide=6",
        "strands.vertices=9",
        "outputs.width=160",
        "outputs.height=90",
        "camera.distance=60",
    ]);
    let g = &s.loaded.groom;
    let params = InterpolateParams::from_groom(g);
    let (guides, per_guide) = (s.guides.count() as u32, params.strands_per_guide);
    let n = guides * per_guide;
    let r = renderer();
    let (a, _) = r.prepare(&s).unwrap();
    let (b, _) = r.prepare(&s).unwrap();
    let (_, attrs) = r.read_strands(&a).unwrap();
    let (_, attrs_b) = r.read_strands(&b).unwrap();
    assert_eq!(attrs.len(), n as usize);
    // Deterministic: two runs give the same ranks and bounds, bit for bit.
    for (x, y) in attrs.iter().zip(&attrs_b) {
        assert_eq!(x.lod_rank.to_bits(), y.lod_rank.to_bits());
        assert_eq!(x.bounds.map(f32::to_bits), y.bounds.map(f32::to_bits));
    }
    // The GPU's rank of every strand is the CPU order's.
    let order = lod::guide_order(guides, params.seed);
    assert_eq!(a.strands.guide_order, order);
    let by_slot = lod::strands_in_rank_order(per_guide, &order);
    let mut rank_of = vec![f32::NAN; n as usize];
    for (slot, &strand) in by_slot.iter().enumerate() {
        rank_of[strand as usize] = lod::rank(slot as u32, n);
    }
    for (i, at) in attrs.iter().enumerate() {
        assert!(
            (at.lod_rank - rank_of[i]).abs() <= 1e-6,
            "strand {i}: GPU rank {} vs CPU {}",
            at.lod_rank,
            rank_of[i]
        );
    }
    // Nested and even: the strands of rank below f, for growing f, only gain strands, every guide within one of the
    // others.
    let mut last: Vec<f32> = vec![0.0; n as usize];
    for f in [0.01f32, 0.05, 0.1, 0.2, 0.3, 0.5, 0.7, 0.9, 1.0] {
        let t = Thinning::new(f, g.lod.fade);
        let weights: Vec<f32> = attrs.iter().map(|at| t.weight(at.lod_rank)).collect();
        for (i, (was, now)) in last.iter().zip(&weights).enumerate() {
            assert!(
                now >= was,
                "f {f}: strand {i} weighs {now}, {was} at a smaller fraction"
            );
        }
        let kept: Vec<bool> = weights.iter().map(|w| *w > 0.0).collect();
        // Whole (weight 1) strands: every guide keeps the same number within one.
        let mut per = vec![0u32; guides as usize];
        for (i, at) in attrs.iter().enumerate() {
            if t.weight(at.lod_rank) >= 1.0 {
                per[i / per_guide as usize] += 1;
            }
        }
        let (lo, hi) = (per.iter().min().unwrap(), per.iter().max().unwrap());
        assert!(hi - lo <= 1, "f {f}: whole strands per guide from {lo} to {hi}");
        // Every strand with a weight lies in the drawn prefix.
        let drawn = t.drawn(n);
        let prefix: std::collections::HashSet<u32> = by_slot[..drawn as usize].iter().copied().collect();
        for (i, k) in kept.iter().enumerate() {
            assert!(
                !k || prefix.contains(&(i as u32)),
                "f {f}: kept strand {i} outside the {drawn} drawn"
            );
        }
        last = weights;
    }
    // The plan at forced fractions: the fraction asked, its drawn count, nested.
    let req = request(g, &[Layer::Beauty]);
    let mut last_drawn = 0;
    for f in [0.05f32, 0.2, 0.6] {
        let plan = r.plan(&forced(g, f), &a, &req);
        let d = *plan.lod.decision();
        assert!((d.thinning.fraction - f).abs() < 1e-6, "forced {f}: {:?}", d.thinning);
        assert_eq!(plan.lod.drawn(), Thinning::new(f, g.lod.fade).drawn(n));
        assert!(
            plan.lod.drawn() > last_drawn && plan.lod.drawn() < n,
            "{}",
            plan.lod.why
        );
        last_drawn = plan.lod.drawn();
        // The same plan twice.
        assert_eq!(r.plan(&forced(g, f), &a, &req).lod.drawn(), last_drawn);
    }
    assert_eq!(r.plan(&off(g), &a, &req).lod.drawn(), n);
    drop(r);
    // Bounds: every vertex of the twin's strand (grown by its radius) inside the GPU's sphere, the sphere no larger
    // than half its box's diagonal plus the widest radius (and not much larger than the box at all).
    let twin = cpu::interpolate(&s.guides, &params);
    let v = twin.vertices as usize;
    // The GPU's vertices are the twin's within 1e-4 of the scene's size (tests/suite/gpu.rs).
    let (glo, ghi) = s.guides.bounds();
    let eps = 1e-4 * (ghi - glo).length();
    for (i, at) in attrs.iter().enumerate() {
        let pts = &twin.positions[i * v..(i + 1) * v];
        let (lo, hi) = pts
            .iter()
            .fold((Vec3::splat(f32::MAX), Vec3::splat(f32::MIN)), |(l, h), p| {
                (l.min(*p), h.max(*p))
            });
        let widest = (0..v).map(|k| twin.radius_at(i, k)).fold(0.0f32, f32::max);
        let (c, rad) = (Vec3::new(at.bounds[0], at.bounds[1], at.bounds[2]), at.bounds[3]);
        for (k, p) in pts.iter().enumerate() {
            let d = (*p - c).length() + twin.radius_at(i, k);
            assert!(
                d <= rad + eps,
                "strand {i} vertex {k} at {d} from the centre, sphere radius {rad}"
            );
        }
        let half_diagonal = 0.5 * (hi - lo).length();
        assert!(
            rad <= half_diagonal + widest + eps && rad >= half_diagonal - eps,
            "strand {i}: radius {rad}, box half diagonal {half_diagonal}, widest {widest}"
        );
        assert!(
            (c - 0.5 * (lo + hi)).length() <= eps,
            "strand {i}: centre {c} vs box centre"
        );
    }
}

/// The far framing the coverage test uses: the default groom (its 25,600 strands, fewer vertices), a narrow field of
/// view so the hair covers a few thousand pixels of a 320x180 image at eight times the groom's distance, and no scalp
/// (its opaque pixels would hide the hair's coverage in the mean alpha).
const FAR: [&str; 10] = [
    "guides.count=400",
    "strands.per_guide=64",
    "strands.vertices=10",
    "outputs.width=320",
    "outputs.height=180",
    "camera.fov=15",
    "camera.distance=33.6",
    "shadows.map_size=256",
    "transparency.method=exact",
    "scalp.visible=false",
];

/// The exact composite's mean alpha and mean luminance at forced fractions (0.4, 0.15) and at auto's own, each as
/// (fraction, relative alpha error, relative luminance error) against lod off.
fn gpu_coverage_errors() -> Vec<(f32, f64, f64)> {
    let s = scene(&FAR);
    let g = &s.loaded.groom;
    let r = renderer();
    let (prepared, _) = r.prepare(&s).unwrap();
    let layers = [Layer::Beauty, Layer::Alpha];
    let full = render(&r, &off(g), &prepared, &layers);
    let (alpha0, lum0) = (mean_alpha(&full), mean_luminance(&full));
    assert!(
        alpha0 > 0.01 && lum0 > 0.0,
        "the hair is in view: alpha {alpha0}, luminance {lum0}"
    );
    let hair: Vec<bool> = full.layer(&Layer::Alpha).unwrap().iter().map(|a| *a > 0.0).collect();
    let on_hair = mean(
        full.layer(&Layer::Alpha)
            .unwrap()
            .iter()
            .zip(&hair)
            .filter(|p| *p.1)
            .map(|p| *p.0),
    );
    eprintln!(
        "hair pixels: {} of {}, their mean alpha {on_hair:.3}",
        hair.iter().filter(|h| **h).count(),
        hair.len()
    );
    let auto = r.plan(g, &prepared, &request(g, &layers)).lod;
    eprintln!("auto at the far framing: {}", auto.why);
    let mut out = Vec::new();
    for f in [0.4f32, 0.15, auto.decision().thinning.fraction] {
        let gf = if f == auto.decision().thinning.fraction {
            g.clone()
        } else {
            forced(g, f)
        };
        let frame = render(&r, &gf, &prepared, &layers);
        let plan = frame.plan.as_ref().unwrap();
        let d = *plan.lod.decision();
        assert!(
            (d.thinning.fraction - f).abs() < 1e-6,
            "asked {f}, planned {:?}",
            d.thinning
        );
        assert!(plan.lod.drawn() < plan.lod.strands, "{}", plan.lod.why);
        assert!(all_finite(&frame));
        let (alpha, lum) = (mean_alpha(&frame), mean_luminance(&frame));
        let (ea, el) = (alpha / alpha0 - 1.0, lum / lum0 - 1.0);
        eprintln!(
            "fraction {f:.3} ({} of {} strands): alpha {alpha:.5} vs {alpha0:.5} ({:+.2} %), luminance {lum:.5} vs {lum0:.5} ({:+.2} %)",
            plan.lod.drawn(),
            plan.lod.strands,
            100.0 * ea,
            100.0 * el
        );
        out.push((f, ea, el));
    }
    out
}

/// Test 2a: GPU: the exact composite's mean alpha and mean luminance at forced fractions within 2 % of lod off.
#[test]
fn coverage_and_brightness_are_kept_across_fractions_on_the_gpu() {
    let failures: Vec<String> = gpu_coverage_errors()
        .into_iter()
        .filter(|e| e.1.abs() > 0.02 || e.2.abs() > 0.02)
        .map(|(f, ea, el)| {
            format!(
                "fraction {f}: alpha {:+.2} %, luminance {:+.2} %",
                100.0 * ea,
                100.0 * el
            )
        })
        .collect();
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// Test 2a': The bound the GPU meets today (a guard until the 2 % one above passes): auto's own fraction within 2 %,
/// the forced ones within 4 % (alpha and luminance).
#[test]
fn coverage_at_autos_fraction_is_kept_on_the_gpu() {
    let errors = gpu_coverage_errors();
    for (i, (f, ea, el)) in errors.iter().enumerate() {
        let tolerance = if i + 1 == errors.len() { 0.02 } else { 0.04 };
        assert!(
            ea.abs() <= tolerance && el.abs() <= tolerance,
            "fraction {f}: alpha {:+.2} %, luminance {:+.2} % (tolerance {:.0} %)",
            100.0 * ea,
            100.0 * el,
            100.0 * tolerance
        );
    }
}

/// Mean transmittance over `pixels` random pixels, each crossed by a Poisson number of strands (mean `n`) of alpha `a`
/// and uniform random rank, all strands (the first value) and thinned by `t` with carried alpha (the second): the same
/// strands in both (common random numbers).
fn poisson_pixels(n: f64, a: f32, t: &Thinning, pixels: usize, rng: &mut Pcg32) -> (f64, f64) {
    let (mut full, mut thin) = (0.0f64, 0.0f64);
    for _ in 0..pixels {
        // Poisson(n): arrivals of a unit-rate process before n.
        let (mut clock, mut tf, mut tt) = (0.0f64, 1.0f64, 1.0f64);
        loop {
            clock -= (1.0 - rng.next_f64()).ln();
            if clock > n {
                break;
            }
            let u = rng.next_f32();
            tf *= 1.0 - a as f64;
            tt *= 1.0 - lod::carried_alpha(a, t.exponent(u)) as f64;
        }
        full += tf;
        thin += tt;
    }
    (full / pixels as f64, thin / pixels as f64)
}

/// The twin's coverage over Poisson pixels, all strands against thinned: (n, depth, fraction, relative error) for the
/// fractions auto picks (strands_per_pixel 8 kept of n) and the per-pixel optical depths hair has (0.1 to 3).
fn twin_coverage_errors() -> Vec<(f64, f64, f32, f64)> {
    let defaults = schema::Lod::default();
    let target = defaults.strands_per_pixel as f64;
    let mut rng = Pcg32::new(29, 7);
    let mut out = Vec::new();
    for n in [12.0f64, 32.0, 96.0] {
        for depth in [0.1f64, 0.5, 1.5, 3.0] {
            // Each crossing's alpha such that n of them make the pixel's optical depth.
            let a = 1.0 - (-depth / n).exp() as f32;
            let t = Thinning::new((target / n) as f32, defaults.fade);
            let (tf, tt) = poisson_pixels(n, a, &t, 4000, &mut rng);
            let err = (1.0 - tt) / (1.0 - tf) - 1.0;
            eprintln!(
                "n {n:>4} depth {depth:.1} fraction {:.3}: coverage {:.4} all, {:.4} thinned ({:+.2} %)",
                t.fraction,
                1.0 - tf,
                1.0 - tt,
                100.0 * err
            );
            out.push((n, depth, t.fraction, err));
        }
    }
    out
}

/// Test 2b: CPU twin: over random pixels with Poisson strand counts, the expected coverage with the kept strands
/// carrying the dropped ones (twin::lod's thinning and carried alpha) is within 2 % of every strand's.
#[test]
fn the_twin_keeps_expected_coverage_over_poisson_pixels() {
    let failures: Vec<String> = twin_coverage_errors()
        .into_iter()
        .filter(|e| e.3.abs() > 0.02)
        .map(|(n, depth, f, err)| format!("n {n} depth {depth} fraction {f}: coverage {:+.2} %", 100.0 * err))
        .collect();
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// The forward-scattered light dual scattering takes from a light map's PCF footprint (9 texels, each crossed by a
/// Poisson number of strands, mean `n`, of alpha `a`): the crossings in front counted from the footprint's mean
/// transmittance (`dual::crossings`, what comb does) and, for comparison, from its mean optical depth (what it did), each
/// as the mean over footprints of `(1 - a (1 - a_f))^n - T`: (every strand, thinned by `t`) for both counts; and the
/// same from every strand with each tap's own crossings counted, the exact value both counts approximate.
fn forward_scattered(n: f64, a: f32, t: &Thinning, footprints: usize, rng: &mut Pcg32) -> ([(f64, f64); 2], f64) {
    use comb::twin::shading::dual;
    let a_f = 0.6f32;
    let c = 1.0 - a as f64 * (1.0 - a_f as f64);
    let taps = 9;
    let mut sums = [(0.0f64, 0.0f64); 2];
    let mut exact = 0.0f64;
    for _ in 0..footprints {
        // Per tap: (T all, T thinned, depth all, depth thinned).
        let mut m = [0.0f64; 4];
        for _ in 0..taps {
            let (mut clock, mut tf, mut tt, mut df, mut dt, mut k) = (0.0f64, 1.0f64, 1.0f64, 0.0f64, 0.0f64, 0);
            loop {
                clock -= (1.0 - rng.next_f64()).ln();
                if clock > n {
                    break;
                }
                let carried = lod::carried_alpha(a, t.exponent(rng.next_f32())) as f64;
                tf *= 1.0 - a as f64;
                tt *= 1.0 - carried;
                k += 1;
                df += dual::strand_depth(a) as f64;
                dt += dual::strand_depth(carried as f32) as f64;
            }
            for (i, v) in [tf, tt, df, dt].into_iter().enumerate() {
                m[i] += v / taps as f64;
            }
            exact += (c.powi(k) - tf).max(0.0) / (taps * footprints) as f64;
        }
        let by_depth = |d: f64| (d / dual::strand_depth(a) as f64).min(1e4);
        let counts = [
            (
                dual::crossings(m[0] as f32, a) as f64,
                dual::crossings(m[1] as f32, a) as f64,
            ),
            (by_depth(m[2]), by_depth(m[3])),
        ];
        for (k, (nf, nt)) in counts.into_iter().enumerate() {
            sums[k].0 += (c.powf(nf) - m[0]).max(0.0) / footprints as f64;
            sums[k].1 += (c.powf(nt) - m[1]).max(0.0) / footprints as f64;
        }
    }
    (sums, exact)
}

/// Test 2c: CPU twin: a thinned light map's strands scatter the light forward (dual scattering) as every strand does,
/// with the crossings counted from the transmittance the thinning keeps: within 2 % up to an optical depth of 1.5 per
/// texel and 10 % at 3 (measured: -8 % there, from -ln of a footprint's mean transmittance, whose spread the thinning
/// widens); and every strand's count from the footprint's transmittance gives what each tap's own count gives within
/// 4 % up to depth 1.5, 10 % at 3 (measured +3.3 % and +8.8 % with 12 crossings a texel). Counted from the optical
/// depth, which the thinning does not keep (a kept crossing's alpha saturates), they scattered 11-18 % less at depth 1.5
/// and up to 57 % less at 3 (printed).
#[test]
fn thinned_light_maps_scatter_forward_as_every_strand() {
    let defaults = schema::Lod::default();
    let mut rng = Pcg32::new(29, 11);
    let mut failures = Vec::new();
    for n in [12.0f64, 32.0, 96.0] {
        for depth in [0.5f64, 1.5, 3.0] {
            let a = 1.0 - (-depth / n).exp() as f32;
            let t = Thinning::new((defaults.strands_per_pixel as f64 / n) as f32, defaults.fade);
            let ([by_t, by_depth], exact) = forward_scattered(n, a, &t, 3000, &mut rng);
            let err = by_t.1 / by_t.0 - 1.0;
            let err_exact = by_t.0 / exact - 1.0;
            eprintln!(
                "n {n:>4} depth {depth:.1} fraction {:.3}: forward-scattered {:.4} exact, {:.4} all ({:+.1} %), {:.4} thinned ({:+.1} %); counted from the depth {:.4}, {:.4} ({:+.1} %)",
                t.fraction,
                exact,
                by_t.0,
                100.0 * err_exact,
                by_t.1,
                100.0 * err,
                by_depth.0,
                by_depth.1,
                100.0 * (by_depth.1 / by_depth.0 - 1.0)
            );
            let tolerance = if depth <= 1.5 { 0.02 } else { 0.10 };
            if err.abs() > tolerance || !err.is_finite() {
                failures.push(format!("n {n} depth {depth}: thinned {:+.1} % of all", 100.0 * err));
            }
            // The count itself: every strand's, from the footprint's transmittance, near the taps' own counts'.
            let tolerance = if depth <= 1.5 { 0.04 } else { 0.10 };
            if err_exact.abs() > tolerance || !err_exact.is_finite() {
                failures.push(format!("n {n} depth {depth}: all {:+.1} % of exact", 100.0 * err_exact));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// Each strand's bounding sphere against the camera's view volume (the test of shaders/shared/lod.wgsl, on the CPU):
/// Some(false) wholly outside, Some(true) inside by more than `slack` (a share of the scene's size), None between.
fn in_view(g: &Groom, attrs: &[comb::gpu::types::StrandAttr], slack: f32) -> Vec<Option<bool>> {
    let cam = Camera::orbit(&g.camera, g.outputs.width, g.outputs.height);
    let planes = comb::render::camera::view_planes(cam.proj * cam.view);
    attrs
        .iter()
        .map(|at| {
            let c = Vec3::new(at.bounds[0], at.bounds[1], at.bounds[2]);
            let margin = at.bounds[3] + 2.0 * (c.distance(cam.eye) + at.bounds[3]) / cam.focal_px;
            let worst = planes
                .iter()
                .map(|p| Vec4::from(*p).dot(c.extend(1.0)) + margin)
                .fold(f32::MAX, f32::min);
            if worst < -slack {
                Some(false)
            } else if worst > slack {
                Some(true)
            } else {
                None
            }
        })
        .collect()
}

/// Test 3: Culling changes no pixel: half the hair outside the view, cull on and off (level of detail off), beauty,
/// alpha and the light's shadow layer and first opacity map identical, on the compute peel and two hardware raster
/// paths.
#[test]
fn culling_changes_no_visible_pixel_camera_or_light() {
    let base = [
        "guides.count=200",
        "strands.per_guide=8",
        "strands.vertices=10",
        "outputs.width=160",
        "outputs.height=90",
        "shadows.map_size=256",
        "camera.target=(3.4,0.6,0)",
        "lod.mode=off",
    ];
    let s = scene(&base);
    let r = renderer();
    let (prepared, _) = r.prepare(&s).unwrap();
    let (_, attrs) = r.read_strands(&prepared).unwrap();
    let view = in_view(&s.loaded.groom, &attrs, 1e-3);
    let outside = view.iter().filter(|v| **v == Some(false)).count();
    assert!(
        outside * 3 >= attrs.len(),
        "only {outside} of {} strands outside the view: the framing culls too little to test",
        attrs.len()
    );
    let layers = [Layer::Beauty, Layer::Alpha, Layer::Shadow, Layer::Opacity(0)];
    let mut failures = Vec::new();
    for (method, raster) in [
        ("depth_peel", "auto"),
        ("depth_peel", "hardware"),
        ("alpha_blend", "auto"),
    ] {
        let mut g = groom_of(
            &base,
            &[
                &format!("transparency.method={method}"),
                &format!("transparency.raster={raster}"),
                &format!("shadows.raster={raster}"),
            ],
        );
        g.lod.cull = false;
        let all = render(&r, &g, &prepared, &layers);
        g.lod.cull = true;
        let culled = render(&r, &g, &prepared, &layers);
        let plan = culled.plan.as_ref().unwrap();
        assert!(
            plan.lod.cull && plan.lod.drawn() == plan.lod.strands,
            "{}",
            plan.lod.why
        );
        assert!(all_finite(&culled));
        let alpha = mean_alpha(&all);
        assert!(alpha > 0.01, "{method}/{raster}: the hair is in view (alpha {alpha})");
        for l in &layers {
            let d = max_abs_diff(all.layer(l).unwrap(), culled.layer(l).unwrap());
            eprintln!("{method}/{raster} {}: max difference {d:e}", l.name());
            if d > 1e-6 {
                failures.push(format!(
                    "{method}/{raster} {}: culling changes a pixel by {d}",
                    l.name()
                ));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    // The culled strands' per-vertex shading is skipped (shade_strands returns early for them): the cull is real.
    // The scalp hidden: no occlusion pass, so the bounds alone decide (occlusion.rs tests the strands behind it).
    let g = groom_of(&base, &["shading.rate=vertex", "lod.cull=true", "scalp.visible=false"]);
    let (fresh, _) = r.prepare(&s).unwrap();
    render(&r, &g, &fresh, &[Layer::Beauty]);
    let colors = r.read_strand_colors(&fresh).unwrap();
    let v = fresh.strands.vertices_per_strand as usize;
    let mut wrong = Vec::new();
    for (i, (c, seen)) in colors.chunks_exact(v).zip(&view).enumerate() {
        // The stage writes (radiance, 1); the buffer starts zeroed.
        let shaded = c.iter().any(|x| x[3] != 0.0);
        if seen.is_some_and(|seen| seen != shaded) {
            wrong.push(format!("strand {i}: in view {seen:?}, shaded {shaded}"));
        }
    }
    assert!(
        wrong.is_empty(),
        "{} of {} strands shaded against their bounds:\n{}",
        wrong.len(),
        attrs.len(),
        wrong.join("\n")
    );
}

/// Test 4: A slow dolly from the groom's distance to 16 times it, level of detail auto: the luminance against the same
/// frame with every strand changes smoothly. Stated: no frame-to-frame step of ln(auto / off) larger than 3x the
/// median of its four neighbouring steps plus 0.5 % (the floor for steps that are all noise), and every frame within
/// 5 % of off.
/// Interpolation fills only what a frame draws: prepare interpolates nothing, a far frame the prefix it keeps, a close-up
/// after it the rest (and its interpolate pass says which), a frame that draws no more interpolates nothing; the
/// close-up is the same picture as from a freshly prepared scene, and a read-back gets every strand, as the twin's.
#[test]
fn frames_interpolate_the_prefix_they_draw_and_a_closer_one_adds_the_rest() {
    let s = scene(&[
        "guides.count=200",
        "strands.per_guide=8",
        "strands.vertices=8",
        "outputs.width=160",
        "outputs.height=90",
        "shadows.map_size=128",
    ]);
    let r = renderer();
    let total = 200 * 8;
    let near = s.loaded.groom.clone();
    let mut far = near.clone();
    far.camera.distance *= 8.0;
    let (prepared, upload) = r.prepare(&s).unwrap();
    assert_eq!(
        prepared.interpolated(),
        0,
        "prepare interpolates nothing: {}",
        upload.why
    );
    let interpolated = |f: &Frame| {
        f.passes
            .iter()
            .find(|p| p.id == comb::render::PassId::Interpolate)
            .map(|p| p.why.clone())
    };
    let f = render(&r, &far, &prepared, &[Layer::Beauty]);
    let kept = f.plan.as_ref().unwrap().lod.instances[0].decision.drawn;
    assert!(kept < total / 2, "the far frame keeps {kept} of {total}");
    assert_eq!(prepared.interpolated(), kept);
    let why = interpolated(&f).expect("the far frame interpolates");
    assert!(why.contains(&format!("strands 0..{kept} of {total}")), "{why}");
    let again = render(&r, &far, &prepared, &[Layer::Beauty]);
    assert_eq!(interpolated(&again), None, "nothing more to interpolate");
    assert_eq!(again.layer(&Layer::Beauty), f.layer(&Layer::Beauty));
    let close = render(&r, &near, &prepared, &[Layer::Beauty, Layer::Alpha]);
    let why = interpolated(&close).expect("the close-up interpolates the rest");
    assert!(why.contains(&format!("strands {kept}..{total} of {total}")), "{why}");
    assert_eq!(prepared.interpolated(), total);
    let (fresh, _) = r.prepare(&s).unwrap();
    let first = render(&r, &near, &fresh, &[Layer::Beauty, Layer::Alpha]);
    for layer in [Layer::Beauty, Layer::Alpha] {
        assert_eq!(
            close.layer(&layer),
            first.layer(&layer),
            "{layer:?}: filled in two steps or one, the same"
        );
    }
    let (far_only, _) = r.prepare(&s).unwrap();
    render(&r, &far, &far_only, &[Layer::Beauty]);
    let (vertices, attrs) = r.read_strands(&far_only).unwrap();
    assert_eq!(
        (far_only.interpolated(), attrs.len()),
        (total, total as usize),
        "a read-back fills every strand"
    );
    let twin = cpu::interpolate(&s.guides, &InterpolateParams::from_groom(&s.loaded.groom));
    let worst = vertices
        .iter()
        .zip(&twin.positions)
        .map(|(v, p)| (Vec3::from(v.position) - *p).length())
        .fold(0.0f32, f32::max);
    let (lo, hi) = s.guides.bounds();
    assert!(
        worst <= 1e-4 * (hi - lo).length(),
        "read back against the twin: {worst}"
    );
}

#[test]
fn a_slow_dolly_changes_luminance_smoothly() {
    let s = scene(&[
        "guides.count=300",
        "strands.per_guide=16",
        "strands.vertices=8",
        "outputs.width=160",
        "outputs.height=90",
        "camera.fov=20",
        "shadows.map_size=128",
    ]);
    let r = renderer();
    let (prepared, _) = r.prepare(&s).unwrap();
    let frames = 18;
    let (d0, mut ratio, mut fractions) = (s.loaded.groom.camera.distance, Vec::new(), Vec::new());
    for i in 0..frames {
        let mut g = s.loaded.groom.clone();
        g.camera.distance = d0 * 16f32.powf(i as f32 / (frames - 1) as f32);
        let auto = render(&r, &g, &prepared, &[Layer::Beauty]);
        let full = render(&r, &off(&g), &prepared, &[Layer::Beauty]);
        assert!(all_finite(&auto));
        let (la, lo) = (mean_luminance(&auto), mean_luminance(&full));
        assert!(lo > 0.0, "frame {i}: nothing in view");
        let plan = auto.plan.as_ref().unwrap();
        fractions.push(plan.lod.decision().thinning.fraction);
        ratio.push((la / lo).ln());
        eprintln!(
            "frame {i:>2} distance {:>6.2}: {} of {} strands, step {}, luminance {la:.5} vs {lo:.5} off ({:+.2} %)",
            g.camera.distance,
            plan.lod.drawn(),
            plan.lod.strands,
            plan.lod.decision().vertex_step,
            100.0 * (la / lo - 1.0)
        );
    }
    // The dolly does thin: from every strand to a small share.
    assert_eq!(fractions[0], 1.0);
    assert!(*fractions.last().unwrap() < 0.2, "{fractions:?}");
    let steps: Vec<f64> = ratio.windows(2).map(|w| (w[1] - w[0]).abs()).collect();
    let mut failures = Vec::new();
    for (i, &st) in steps.iter().enumerate() {
        let mut near: Vec<f64> = (i.saturating_sub(2)..(i + 3).min(steps.len()))
            .filter(|&j| j != i)
            .map(|j| steps[j])
            .collect();
        near.sort_by(|a, b| a.total_cmp(b));
        let median = near[near.len() / 2];
        if st > 3.0 * median + 0.005 {
            failures.push(format!(
                "step {i}->{}: {:.2} % against a neighbours' median of {:.2} %",
                i + 1,
                100.0 * st,
                100.0 * median
            ));
        }
    }
    for (i, q) in ratio.iter().enumerate() {
        if q.abs() > 0.05f64.ln_1p() {
            failures.push(format!("frame {i}: luminance {:+.2} % of off", 100.0 * q.exp_m1()));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// Test 5: The extremes suite reads its numeric fields from the schema table, so it covers every ranged `lod` field at
/// both ends; the three that are not numbers (mode, cull, occlusion) are in its hostile combinations. Here: the table has them all.
#[test]
fn every_lod_field_is_in_the_table_the_extremes_suite_reads() {
    let ranged: Vec<&str> = schema::fields()
        .iter()
        .filter(|f| f.path.starts_with("lod.") && f.range.is_some() && f.get.is_some())
        .map(|f| f.path)
        .collect();
    for p in [
        "lod.bias",
        "lod.screen_size",
        "lod.strands_per_pixel",
        "lod.fade",
        "lod.min_fraction",
        "lod.segment_px",
        "lod.chord_px",
    ] {
        assert!(ranged.contains(&p), "{p} has no range in the field table: {ranged:?}");
    }
    let all: Vec<&str> = schema::fields()
        .iter()
        .filter(|f| f.path.starts_with("lod."))
        .map(|f| f.path)
        .collect();
    assert_eq!(all.len(), 10, "{all:?}: a new lod field needs its extremes");
    let extremes = std::fs::read_to_string(super::repo().join("tests/suite/extremes.rs")).unwrap();
    for p in ["lod.mode=off", "lod.cull=false", "lod.occlusion=false"] {
        assert!(extremes.contains(p), "extremes.rs has no case with {p}");
    }
}

/// A far framing's coverage at auto against off, for a scene with its own guides: thinned, finite, within `tolerance`.
fn thins_and_keeps_coverage(s: &groom::Scene, what: &str, tolerance: f64) {
    let g = &s.loaded.groom;
    let r = renderer();
    let (prepared, _) = r.prepare(s).unwrap();
    let layers = [Layer::Beauty, Layer::Alpha];
    let auto = render(&r, g, &prepared, &layers);
    let full = render(&r, &off(g), &prepared, &layers);
    let plan = auto.plan.as_ref().unwrap();
    eprintln!("{what}: {}", plan.lod.why);
    assert!(
        plan.lod.drawn() < plan.lod.strands,
        "{what}: auto does not thin: {}",
        plan.lod.why
    );
    assert!(all_finite(&auto), "{what}: non-finite pixels");
    let (a, a0) = (mean_alpha(&auto), mean_alpha(&full));
    let (l, l0) = (mean_luminance(&auto), mean_luminance(&full));
    eprintln!(
        "{what}: alpha {a:.5} vs {a0:.5} ({:+.2} %), luminance {l:.5} vs {l0:.5} ({:+.2} %)",
        100.0 * (a / a0 - 1.0),
        100.0 * (l / l0 - 1.0)
    );
    assert!(a0 > 0.005, "{what}: the hair is in view");
    assert!(
        (a / a0 - 1.0).abs() <= tolerance && (l / l0 - 1.0).abs() <= tolerance,
        "{what}: alpha {:+.2} %, luminance {:+.2} % of off (tolerance {:.0} %)",
        100.0 * (a / a0 - 1.0),
        100.0 * (l / l0 - 1.0),
        100.0 * tolerance
    );
}

/// Test 6a: One strand per guide: the rank order is the guides' shuffle alone; a far framing thins it.
#[test]
fn one_strand_per_guide_thins_at_a_far_framing() {
    let s = scene(&[
        "guides.count=4000",
        "strands.per_guide=1",
        "strands.vertices=8",
        "outputs.width=320",
        "outputs.height=180",
        "camera.fov=30",
        "camera.distance=33.6",
        "shadows.map_size=256",
        "transparency.method=exact",
    ]);
    thins_and_keeps_coverage(&s, "per_guide 1", 0.03);
}

/// Test 6b: Imported curves (a cyHair file, per_guide 0: the curves are the strands): a far framing thins them.
#[test]
fn imported_curves_thin_at_a_far_framing() {
    use comb::groom::import::cyhair;
    let (count, segments) = (4000usize, 7u16);
    let curves = super::import::sphere_curves(count, segments as usize + 1);
    let file = cyhair::HairFile {
        segments: Some(vec![segments; count]),
        // cyHair is Z-up: (x, -z, y) imports back as the sphere's curves.
        points: curves.iter().flatten().map(|p| [p.x, -p.z, p.y]).collect(),
        thickness: Some(vec![0.004; count * (segments as usize + 1)]),
        default_thickness: 1.0,
        default_transparency: 0.0,
        color: Some(vec![[0.2, 0.1, 0.05]; count * (segments as usize + 1)]),
        default_color: [1.0, 1.0, 1.0],
        ..Default::default()
    };
    let dir = tempfile::tempdir().unwrap();
    let hair = dir.path().join("model.hair");
    std::fs::write(&hair, cyhair::encode(&file)).unwrap();
    let text = format!(
        "(\n    version: 1,\n    scalp: (mesh: \"{}\", hair_map: None),\n    guides: (source: Some(\"{}\"), control_points: 8),\n    strands: (per_guide: 0, vertices: 8),\n    outputs: (width: 320, height: 180),\n    camera: (fov: 30, distance: 33.6),\n    shadows: (map_size: 256),\n    transparency: (method: exact),\n)\n",
        super::repo().join("assets/sphere.glb").display(),
        hair.display()
    );
    let groom = super::write(dir.path(), "import.ron", &text);
    let s = groom::open(Some(&groom), &[]).and_then(groom::scene).unwrap();
    assert_eq!(s.guides.count(), count);
    thins_and_keeps_coverage(&s, "imported curves", 0.03);
}
