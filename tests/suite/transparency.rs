//! Transparency exactness on a synthetic scene of K overlapping ribbons with known opacity, and the pass lists `--explain` reports.

use super::gpu::{render, renderer};
use comb::groom::{self, load, GuideSet};
use comb::render::{Frame, Layer, Request};
use glam::{Vec2, Vec3};

/// K vertical strands one behind the other on the camera axis (nearest first, so
/// unsorted blending draws them in the wrong order for "over"), 0.4 wide, opacity `a`,
/// with very different brightness per strand, no scalp, no shadows.
fn planes(k: usize, method: &str, layers: u32) -> Frame {
    planes_by(k, method, layers, "auto")
}

/// `planes` with `transparency.raster` set (auto peels up to 8 layers in compute where the device can).
fn planes_by(k: usize, method: &str, layers: u32, raster: &str) -> Frame {
    let overrides: Vec<String> = [
        "guides.count=1",
        "strands.per_guide=1",
        "strands.spread=0",
        "strands.noise_amplitude=0",
        "strands.radius=0.1",
        "strands.opacity=0.5",
        "strands.color_variation=5",
        "strands.vertices=8",
        "shadows.enabled=false",
        "scalp.visible=false",
        "camera.pitch=0",
        "camera.distance=5",
        "outputs.width=64",
        "outputs.height=64",
        "shading.model=kajiya_kay",
    ]
    .iter()
    .map(|s| s.to_string())
    .chain([
        format!("transparency.method={method}"),
        format!("transparency.layers={layers}"),
        format!("transparency.raster={raster}"),
    ])
    .collect();
    let loaded = load::load_default(&overrides).unwrap();
    let mut scene = groom::bake(loaded).unwrap();
    let mut guides = GuideSet {
        control_points: 2,
        ..Default::default()
    };
    for i in 0..k {
        let root = Vec3::new(0.0, -0.6, 1.0 - 0.3 * i as f32);
        guides.roots.push(root);
        guides.normals.push(Vec3::Y);
        guides.uvs.push(Vec2::ZERO);
        guides.lengths.push(1.2);
        guides.points.extend([root, root + Vec3::Y * 1.2]);
    }
    // Distinct guides give distinct per-strand colour variation factors (the hash of the guide index).
    scene.guides = guides;
    let r = renderer();
    let (prepared, _) = r.prepare(&scene).unwrap();
    r.render(
        &scene.loaded.groom,
        &prepared,
        &Request {
            width: 64,
            height: 64,
            layers: vec![Layer::Beauty],
            floor: false,
        },
    )
    .unwrap()
}

/// The pixel where every ribbon overlaps (image centre, a bit below: the ribbons taper upwards).
fn centre(f: &Frame) -> [f32; 4] {
    let b = f.layer(&Layer::Beauty).unwrap();
    let i = (36 * 64 + 32) * 4;
    [b[i], b[i + 1], b[i + 2], b[i + 3]]
}

#[test]
fn depth_peeling_with_k_layers_is_exact() {
    for k in [2usize, 3, 5, 8] {
        let reference = planes(k, "exact", 1);
        // The hardware passes and (where the device has 64-bit atomics) the compute rasterizer, both exact.
        for raster in ["hardware", "compute"] {
            let peeled = planes_by(k, "depth_peel", k as u32, raster);
            let worst = reference
                .layer(&Layer::Beauty)
                .unwrap()
                .iter()
                .zip(peeled.layer(&Layer::Beauty).unwrap())
                .fold(0.0f32, |m, (a, b)| m.max((a - b).abs()));
            assert!(
                worst <= 1e-3,
                "K={k}, {raster}: depth_peel(K) differs from the reference by {worst}"
            );
            assert_eq!(peeled.peel_layers as usize, k, "K={k}, {raster}");
        }
        let peeled = planes(k, "depth_peel", k as u32);
        let fewer = planes(k, "depth_peel", k as u32 - 1);
        let blended = planes(k, "alpha_blend", 1);
        let (r, f, b) = (centre(&reference), centre(&fewer), centre(&blended));
        // Coverage of K layers of opacity 0.5 is exactly 1 - 0.5^K.
        let expect_alpha = 1.0 - 0.5f32.powi(k as i32);
        assert!(
            (r[3] - expect_alpha).abs() < 2e-3,
            "K={k}: reference alpha {} vs {expect_alpha}",
            r[3]
        );
        let worst = reference
            .layer(&Layer::Beauty)
            .unwrap()
            .iter()
            .zip(peeled.layer(&Layer::Beauty).unwrap())
            .fold(0.0f32, |m, (a, b)| m.max((a - b).abs()));
        assert!(
            worst <= 1e-3,
            "K={k}: depth_peel(K) differs from the reference by {worst}"
        );
        // K-1 layers miss exactly the last layer's weight 0.5^(K-1) x 0.5 in alpha.
        let missing = 0.5f32.powi(k as i32 - 1) * 0.5;
        assert!(
            ((r[3] - f[3]) - missing).abs() < 2e-3,
            "K={k}: depth_peel(K-1) misses {} of alpha, expected {missing}",
            r[3] - f[3]
        );
        // Unsorted blending (nearest drawn first, depth written) is wrong: the seed's sorting problem.
        let err = (0..4).map(|c| (b[c] - r[c]).abs()).fold(0.0f32, f32::max);
        assert!(
            err > 0.05,
            "K={k}: alpha_blend should differ from the reference, differs by {err}"
        );
        assert_eq!(peeled.peel_layers as usize, k, "K={k}");
        // Weighted blended OIT gets coverage exactly (revealage is a product) and colour approximately.
        let wb = centre(&planes(k, "weighted_blended", 1));
        assert!(
            (wb[3] - r[3]).abs() < 2e-3,
            "K={k}: weighted alpha {} vs {}",
            wb[3],
            r[3]
        );
        let color_err = (0..3).map(|c| (wb[c] - r[c]).abs()).fold(0.0f32, f32::max);
        assert!(
            color_err < 0.25 * r[0].max(r[1]).max(r[2]),
            "K={k}: weighted colour is off by {color_err}: {wb:?} vs {r:?}"
        );
    }
}

#[test]
fn depth_peel_16_on_a_three_layer_scene_runs_three_peel_passes() {
    let f = planes(3, "depth_peel", 16);
    let shaded: Vec<String> = f
        .passes
        .iter()
        .map(|p| p.name())
        .filter(|n| n.starts_with("peel.") && *n != "peel.end")
        .collect();
    assert_eq!(shaded, ["peel.0", "peel.1", "peel.2"], "{:?}", f.passes);
    assert_eq!(
        f.passes.iter().filter(|p| p.name() == "peel.end").count(),
        1,
        "one depth-only emptiness check"
    );
}

fn pass_names(overrides: &[&str], layers: Vec<Layer>) -> Vec<String> {
    let mut o = vec![
        "outputs.width=48",
        "outputs.height=32",
        "guides.count=20",
        "strands.per_guide=2",
        "shadows.map_size=64",
    ];
    o.extend_from_slice(overrides);
    let (f, _) = render(&o, layers);
    // `compile` (pipelines built on first use) depends on what the renderer drew before, not on the groom; a freshly
    // prepared scene's first frame interpolates the strands it draws first.
    f.passes
        .iter()
        .map(|p| p.name())
        .filter(|n| n != "readback" && n != "compile")
        .collect()
}

#[test]
fn the_frame_runs_only_the_passes_it_needs() {
    // Shadows off, opaque, beauty only: no shadow passes, no peeling.
    let names = pass_names(
        &[
            "shadows.enabled=false",
            "transparency.method=opaque",
            "shading.rate=fragment",
        ],
        vec![Layer::Beauty],
    );
    assert_eq!(names, ["interpolate", "scalp", "occlusion", "hair.opaque"]);
    // Vertex-rate shading (the default) adds its one stage; fragment rate (above) has none.
    let names = pass_names(
        &["shadows.enabled=false", "transparency.method=opaque"],
        vec![Layer::Beauty],
    );
    assert_eq!(
        names,
        ["interpolate", "scalp", "occlusion", "shade.strands", "hair.opaque"]
    );
    // Shadows off but a shadow layer asked for: the maps are made, shading still unshadowed.
    let names = pass_names(
        &[
            "shadows.enabled=false",
            "transparency.method=alpha_blend",
            "shadows.raster=hardware",
        ],
        vec![Layer::Beauty, Layer::Shadow],
    );
    assert_eq!(
        names,
        [
            "interpolate",
            "shadow.scalp",
            "shadow.z0",
            "shadow.opacity.0",
            "scalp",
            "occlusion",
            "shade.strands",
            "hair.blend",
            "shadow.view"
        ]
    );
    // Eight layers fit one opacity pass; the reference map (64 layers) takes eight.
    let names = pass_names(&["shadows.layers=8", "transparency.method=opaque"], vec![Layer::Beauty]);
    assert_eq!(names.iter().filter(|n| n.starts_with("shadow.opacity")).count(), 1);
    let names = pass_names(
        &["shadows.method=many_layers", "transparency.method=opaque"],
        vec![Layer::Beauty],
    );
    assert_eq!(names.iter().filter(|n| n.starts_with("shadow.opacity")).count(), 8);
    // No reference passes unless the reference layer is asked for.
    let names = pass_names(&["shadows.enabled=false"], vec![Layer::Beauty]);
    assert!(!names.iter().any(|n| n.starts_with("exact")), "{names:?}");
    let names = pass_names(&["shadows.enabled=false"], vec![Layer::Beauty, Layer::Exact]);
    assert!(
        names.iter().any(|n| n == "exact.lists") && names.iter().any(|n| n == "exact.resolve"),
        "{names:?}"
    );
}

#[test]
fn fragment_lists_and_peeling_until_empty_agree_and_overflow_falls_back() {
    // The same exact answer two ways: fragment lists (ample budget) and, forced by a budget of
    // one fragment per pixel, the overflow fallback that peels until empty.
    let o = [
        "outputs.width=64",
        "outputs.height=48",
        "guides.count=150",
        "strands.per_guide=6",
        "strands.radius=0.006",
        "shadows.enabled=false",
        "transparency.method=exact",
    ];
    let (lists, _) = render(
        &[&o[..], &["transparency.exact_budget=64"]].concat(),
        vec![Layer::Beauty],
    );
    let (peeled, _) = render(
        &[&o[..], &["transparency.exact_budget=1"]].concat(),
        vec![Layer::Beauty],
    );
    let names = |f: &Frame| f.passes.iter().map(|p| p.name()).collect::<Vec<_>>();
    assert!(
        !names(&lists).iter().any(|n| n.starts_with("exact.0")),
        "lists sufficed: {:?}",
        names(&lists)
    );
    assert!(
        peeled.passes.iter().any(|p| p.why.contains("overflowed")),
        "{:?}",
        names(&peeled)
    );
    assert!(names(&peeled).iter().any(|n| n == "exact.end"));
    let (a, b) = (
        lists.layer(&Layer::Beauty).unwrap(),
        peeled.layer(&Layer::Beauty).unwrap(),
    );
    let mean = a.iter().zip(b).map(|(x, y)| (x - y).abs() as f64).sum::<f64>() / a.len() as f64;
    let worst = a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0f32, f32::max);
    eprintln!("lists vs peeling until empty: mean {mean:e}, max {worst:e}");
    // Half-float node colour and coincident-depth ties are the only differences.
    assert!(mean < 1e-3 && worst < 0.05, "mean {mean}, max {worst}");
}

#[test]
fn every_method_writes_the_nearest_hair_depth() {
    // The depth layer is the nearest hair (or scalp) whatever the method: the fragment lists and
    // weighted blending write none themselves, so a depth-only hair pass supplies it.
    let o = [
        "outputs.width=64",
        "outputs.height=48",
        "guides.count=100",
        "strands.per_guide=4",
        "strands.radius=0.004",
        "shadows.enabled=false",
    ];
    let depth = |method: &str| {
        let m = format!("transparency.method={method}");
        let (f, _) = render(&[&o[..], &[m.as_str()]].concat(), vec![Layer::Beauty, Layer::Depth]);
        f.layer(&Layer::Depth).unwrap().to_vec()
    };
    let opaque = depth("opaque");
    for method in ["exact", "weighted_blended", "depth_peel", "alpha_blend"] {
        let d = depth(method);
        let differ = d
            .iter()
            .zip(&opaque)
            .filter(|(a, b)| (*a - *b).abs() > 1e-4 * b.abs().max(1.0))
            .count();
        assert!(
            differ * 1000 <= d.len(),
            "{method}: {differ} of {} depth pixels differ from the opaque frame's",
            d.len()
        );
    }
}
