//! Styling stages at bake (length, comb, gravity, collision) on the bundled sphere: their invariants over many random grooms (lengths kept, nothing inside the scalp, byte-for-byte determinism, stages off changing nothing), and golden images of two styled grooms.

use comb::groom::{self, load, style};
use proptest::prelude::*;

fn bake(overrides: &[String]) -> groom::Scene {
    groom::bake(load::load_default(overrides).unwrap()).unwrap()
}

fn segment_lengths(g: &groom::GuideSet) -> Vec<f32> {
    (0..g.count())
        .flat_map(|i| g.guide(i).windows(2).map(|w| w[0].distance(w[1])).collect::<Vec<_>>())
        .collect()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    #[test]
    fn styled_guides_keep_their_lengths_stay_outside_the_scalp_and_are_deterministic(
        seed in 0u32..1000,
        gravity in 0.0f32..100.0,
        ratio in 1.0f32..100.0,
        comb in 0.0f32..1.0,
        blend in 0.01f32..1.0,
        gx in -1.0f32..1.0,
        gz in -1.0f32..1.0,
        control_points in 2u32..24,
    ) {
        let base = vec![format!("guides.seed={seed}"), "guides.count=60".into(), format!("guides.control_points={control_points}")];
        let mut styled = base.clone();
        styled.extend([
            format!("gravity.strength={gravity}"),
            format!("gravity.stiffness_ratio={ratio}"),
            format!("gravity.direction=({gx}, -1, {gz})"),
            format!("comb.strength={comb}"),
            format!("comb.root_blend={blend}"),
            "collision.enabled=true".to_string(),
        ]);
        let (plain, a, b) = (bake(&base), bake(&styled), bake(&styled));
        // Determinism: byte for byte.
        prop_assert_eq!(groom::baked::encode(&groom::to_baked(&a)), groom::baked::encode(&groom::to_baked(&b)));
        // Lengths: every segment within 1e-4 relative of the unstyled guide's.
        for (x, y) in segment_lengths(&plain.guides).iter().zip(segment_lengths(&a.guides)) {
            prop_assert!((x - y).abs() <= 1e-4 * x.max(1e-6), "segment {} -> {}", x, y);
        }
        prop_assert!(a.guides.points.iter().all(|p| p.is_finite()));
        // Nothing inside the scalp (a unit sphere: the mesh's own triangles are a little inside it).
        let report = a.style.clone().unwrap();
        prop_assert_eq!(report.inside, 0, "{:?}", report);
        prop_assert_eq!(report.stages.last().copied(), Some("collision"));
        prop_assert_eq!(&a.guides.roots, &plain.guides.roots);
    }
}

#[test]
fn stages_that_are_off_change_nothing() {
    let plain = bake(&[]);
    assert!(plain.style.is_none(), "no stage on: no styling ran");
    let zeroed = bake(&[
        "gravity.strength=0".into(),
        "comb.strength=0".into(),
        "length.keep=1".into(),
        "clump.strength=0".into(),
    ]);
    assert_eq!(
        groom::baked::encode(&groom::to_baked(&plain)),
        groom::baked::encode(&groom::to_baked(&zeroed))
    );
    assert!(!style::any(&zeroed.loaded.groom));
}

#[test]
fn length_cuts_and_varies_per_guide() {
    let plain = bake(&["guides.count=50".into()]);
    let cut = bake(&[
        "guides.count=50".into(),
        "length.keep=0.5".into(),
        "length.variation=0.5".into(),
    ]);
    for i in 0..50 {
        let (full, kept) = (plain.guides.lengths[i], cut.guides.lengths[i]);
        let f = kept / full;
        assert!((0.25 - 1e-4..=0.5 + 1e-4).contains(&f), "guide {i} keeps {f}");
        assert!((style::polyline_length(cut.guides.guide(i)) - kept).abs() < 1e-5);
    }
    let spread = cut
        .guides
        .lengths
        .iter()
        .zip(&plain.guides.lengths)
        .map(|(k, f)| k / f)
        .fold((1.0f32, 0.0f32), |(lo, hi), f| (lo.min(f), hi.max(f)));
    assert!(spread.1 - spread.0 > 0.1, "lengths vary per guide: {spread:?}");
}

#[test]
fn gravity_makes_hair_hang_and_the_tip_height_converges_with_control_points() {
    // A long guide on the equator hangs: its tip is well below its root.
    let tip = |cp: u32| {
        let s = bake(&[
            "guides.count=200".into(),
            "strands.max_length=1".into(),
            "gravity.strength=20".into(),
            format!("guides.control_points={cp}"),
        ]);
        let g = &s.guides;
        let i = (0..g.count())
            .min_by(|a, b| g.roots[*a].y.abs().total_cmp(&g.roots[*b].y.abs()))
            .unwrap();
        (g.roots[i], g.guide(i)[cp as usize - 1])
    };
    let (root, tip16) = tip(16);
    assert!(tip16.y < root.y - 0.5, "root {root}, tip {tip16}");
    let (_, tip64) = tip(64);
    assert!(tip16.distance(tip64) < 0.01, "16 control points {tip16} vs 64 {tip64}");
}

#[test]
fn golden_images_of_styled_grooms() {
    use comb::render::{Layer, Request};
    for name in ["long", "curly"] {
        let loaded = load::load_file(
            &super::groom_path(&format!("{name}.ron")),
            &[
                "guides.count=150".into(),
                "strands.per_guide=12".into(),
                "shadows.map_size=128".into(),
                "strands.radius=0.004".into(),
            ],
        )
        .unwrap();
        let scene = groom::bake(loaded).unwrap();
        let r = super::gpu::renderer();
        let (prepared, _) = r.prepare(&scene).unwrap();
        let f = r
            .render(
                &scene.loaded.groom,
                &prepared,
                &Request {
                    width: 160,
                    height: 120,
                    layers: vec![Layer::Beauty],
                    floor: false,
                },
            )
            .unwrap();
        let beauty = f.layer(&Layer::Beauty).unwrap();
        let png = comb::export::exr::png_preview(f.width, f.height, beauty).unwrap();
        super::gpu::golden(&format!("styled_{name}"), &png);
    }
}

#[test]
fn blend_mode_strands_vary_smoothly_across_the_scalp_and_keep_to_their_side_of_a_parting() {
    use comb::twin::interpolate::{interpolate, InterpolateParams};
    let o: Vec<String> = [
        "guides.count=120",
        "strands.per_guide=16",
        "strands.mode=blend",
        "strands.noise_amplitude=0",
        "gravity.strength=6",
        "comb.strength=0.8",
        "comb.vector=(1, 0, 0)",
        "comb.parting=true",
    ]
    .map(String::from)
    .to_vec();
    let scene = bake(&o);
    let blend = scene.guides.blend.as_deref().expect("blend roots");
    assert_eq!(blend.count(), 120 * 16);
    // Every strand blends guides of one side only.
    for (s, g) in blend.guides.iter().enumerate() {
        let groups: Vec<u32> = g.iter().map(|i| scene.guides.group[*i as usize]).collect();
        assert!(
            groups.iter().all(|x| *x == groups[0]),
            "strand {s} mixes groups {groups:?}"
        );
    }
    let strands = interpolate(&scene.guides, &InterpolateParams::from_groom(&scene.loaded.groom));
    let v = strands.vertices as usize;
    let shape = |s: usize| strands.positions[s * v + v - 1] - strands.positions[s * v];
    // Neighbouring strands (roots within 0.05, on one side) have shapes that differ in proportion to their distance:
    // no jumps where the set of nearest guides changes.
    let mut worst = 0.0f32;
    for a in 0..blend.count() {
        for b in a + 1..blend.count() {
            let d = blend.roots[a].distance(blend.roots[b]);
            let same_side =
                scene.guides.group[blend.guides[a][0] as usize] == scene.guides.group[blend.guides[b][0] as usize];
            if d < 0.05 && d > 1e-4 && same_side {
                worst = worst.max(shape(a).distance(shape(b)) / d);
            }
        }
    }
    eprintln!("blend mode: largest change of a strand's shape per unit of root distance {worst:.2}");
    // Measured 7.4 on this groom; a jump of the weights would give hundreds.
    assert!(
        worst < 15.0,
        "a blend-mode strand's shape jumps: {worst} per unit root distance"
    );
}

/// The look's parameters from a groom with these variation settings (absorption from melanin or from the colour).
fn look_params(
    melanin: f32,
    roughness: f32,
    grey: f32,
    color_variation: f32,
    absorb_melanin: bool,
) -> comb::twin::color::LookParams {
    let mut g = groom::Groom::default();
    g.variation.melanin = melanin;
    g.variation.roughness = roughness;
    g.variation.grey_fraction = grey;
    g.strands.color_variation = color_variation;
    if absorb_melanin {
        g.shading.absorption = groom::schema::Absorption::Melanin;
        g.shading.eumelanin = 8.0;
    }
    comb::twin::color::LookParams::from_groom(&g)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    /// Every strand's look stays finite and physical over the whole range of the variation section (and the colour's
    /// brightness variation), in both absorption sources, and is a pure function of (seed, guide, strand).
    #[test]
    fn a_strands_look_is_finite_bounded_and_deterministic_over_every_variation(
        melanin in 0.0f32..=1.0,
        roughness in 0.0f32..=1.0,
        grey in 0.0f32..=1.0,
        color_variation in 0.0f32..=5.0,
        absorb_melanin in any::<bool>(),
        seed in any::<u32>(),
        guide in any::<u32>(),
        strand in 0u32..64,
        factor in -1.0f32..1.0,
        tip_blend in 0.0f32..=1.0,
        tip_start in 0.0f32..=1.0,
        u in 0.0f32..=1.0,
    ) {
        let p = look_params(melanin, roughness, grey, color_variation, absorb_melanin);
        let look = comb::twin::color::strand_look(&p, seed, guide, strand, None, factor);
        prop_assert_eq!(look, comb::twin::color::strand_look(&p, seed, guide, strand, None, factor));
        prop_assert!(look.color.is_finite() && look.color.min_element() >= 0.0 && look.color.max_element() <= 1.5 + 1e-5, "{look:?}");
        prop_assert!(look.sigma_a.is_finite() && look.sigma_a.min_element() >= 0.0, "{look:?}");
        prop_assert!((0.0..=2.0).contains(&look.roughness), "{look:?}");
        let tip = comb::twin::color::Tip { blend: tip_blend, start: tip_start, color: glam::Vec3::splat(0.5), sigma_a: glam::Vec3::splat(0.3) };
        let w = tip.weight(u);
        prop_assert!((0.0..=tip_blend + 1e-6).contains(&w), "tip weight {w}");
        let at = tip.look_at(&look, u);
        prop_assert!(at.color.is_finite() && at.sigma_a.is_finite() && at.sigma_a.min_element() >= 0.0);
    }
}

/// Over many strands the variation is an unbiased, uniform sample: the grey fraction is what was asked, the mean
/// absorption and roughness multipliers are 1, and the ends of each range are reached.
#[test]
fn the_variation_over_many_strands_is_the_fraction_and_the_range_asked() {
    let p = look_params(1.0, 0.5, 0.25, 0.0, true);
    let base = p.sigma_a;
    let (mut grey, mut m_sum, mut m_n, mut r_sum, mut m_lo, mut m_hi) = (0, 0.0f64, 0, 0.0f64, f32::MAX, 0.0f32);
    let n = 40_000u32;
    for s in 0..n {
        let look = comb::twin::color::strand_look(&p, 1, s / 64, s % 64, None, 0.0);
        r_sum += look.roughness as f64;
        if look.sigma_a == p.grey_sigma_a {
            grey += 1;
        } else {
            let m = look.sigma_a.x / base.x;
            (m_sum, m_n, m_lo, m_hi) = (m_sum + m as f64, m_n + 1, m_lo.min(m), m_hi.max(m));
        }
    }
    let share = grey as f64 / n as f64;
    assert!((share - 0.25).abs() < 0.01, "grey share {share}");
    let mean_m = m_sum / m_n as f64;
    assert!((mean_m - 1.0).abs() < 0.01, "mean absorption multiplier {mean_m}");
    assert!(m_lo < 0.01 && m_hi > 1.99, "absorption multipliers span {m_lo}..{m_hi}");
    let mean_r = r_sum / n as f64;
    assert!((mean_r - 1.0).abs() < 0.01, "mean roughness multiplier {mean_r}");
}
