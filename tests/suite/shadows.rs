//! Deep opacity maps: error against the many-layer reference falls as layers go from 1 to 8, and a groom scaled by 100 shadows the same way.

use super::gpu::renderer;
use comb::groom::{self, load};
use comb::render::{Layer, Request};

const SCENE: [&str; 6] = [
    "outputs.width=96",
    "outputs.height=64",
    "guides.count=150",
    "strands.per_guide=8",
    "shadows.map_size=256",
    "strands.radius=0.003",
];

/// One layer of the scene's frame at the groom's size.
fn layer_image(scene: &groom::Scene, layer: Layer) -> Vec<f32> {
    let r = renderer();
    let (prepared, _) = r.prepare(scene).unwrap();
    let g = &scene.loaded.groom;
    let request = Request {
        width: g.outputs.width,
        height: g.outputs.height,
        layers: vec![layer.clone()],
        floor: false,
    };
    r.render(g, &prepared, &request)
        .unwrap()
        .layer(&layer)
        .unwrap()
        .to_vec()
}

fn shadow_image(scene: &groom::Scene) -> Vec<f32> {
    let img = layer_image(scene, Layer::Shadow);
    assert!(img.iter().all(|t| t.is_finite() && (0.0..=1.0).contains(t)));
    img
}

fn scene(extra: &[&str]) -> groom::Scene {
    let o: Vec<String> = SCENE.iter().chain(extra).map(|s| s.to_string()).collect();
    groom::bake(load::load_default(&o).unwrap()).unwrap()
}

fn rmse(a: &[f32], b: &[f32]) -> f64 {
    (a.iter().zip(b).map(|(x, y)| ((x - y) as f64).powi(2)).sum::<f64>() / a.len() as f64).sqrt()
}

#[test]
fn dom_error_falls_as_layers_grow() {
    let reference = shadow_image(&scene(&["shadows.method=many_layers"]));
    assert!(reference.iter().any(|t| *t < 0.5), "the reference shows some shadow");
    let mut errors = Vec::new();
    for layers in [1, 2, 4, 8] {
        // Layers spread geometrically; 0.004 x (2^8 - 1) covers the whole depth extent at 8 layers.
        let img = shadow_image(&scene(&[
            &format!("shadows.layers={layers}"),
            "shadows.layer_size=0.004",
        ]));
        errors.push((layers, rmse(&img, &reference)));
    }
    eprintln!("DOM transmittance RMSE vs the 64-layer reference: {errors:?}");
    for w in errors.windows(2) {
        assert!(
            w[1].1 <= w[0].1 + 1e-3,
            "error grew from {} to {} layers: {errors:?}",
            w[0].0,
            w[1].0
        );
    }
    assert!(
        errors[3].1 < 0.6 * errors[0].1,
        "8 layers should be clearly better than 1: {errors:?}"
    );
}

#[test]
fn a_groom_scaled_by_100_shadows_the_same() {
    let base = scene(&[]);
    let big = super::extremes::scaled(base.clone(), 100.0);
    let (a, b) = (shadow_image(&base), shadow_image(&big));
    let err = rmse(&a, &b);
    let differing = a.iter().zip(&b).filter(|(x, y)| (*x - *y).abs() > 0.05).count() as f64 / a.len() as f64;
    eprintln!(
        "scaled x100: transmittance RMSE {err:.5}, {:.3} % of pixels differ by more than 0.05",
        100.0 * differing
    );
    assert!(err < 0.02, "scaled groom shadows differently: RMSE {err}");
}

#[test]
fn a_coarser_light_polyline_costs_little_shadow_accuracy() {
    // shadows.vertex_step draws every n-th strand vertex into the light's maps. The error it adds
    // against the reference stays a fraction of the DOM's own, grows with n, and the reference
    // itself ignores the knob (it always draws every vertex).
    let reference = shadow_image(&scene(&["shadows.method=many_layers", "strands.vertices=24"]));
    assert_eq!(
        reference,
        shadow_image(&scene(&[
            "shadows.method=many_layers",
            "strands.vertices=24",
            "shadows.vertex_step=4"
        ])),
        "the reference drew a coarser polyline"
    );
    let errors: Vec<(u32, f64)> = [1u32, 2, 4, 8]
        .iter()
        .map(|&step| {
            (
                step,
                rmse(
                    &shadow_image(&scene(&["strands.vertices=24", &format!("shadows.vertex_step={step}")])),
                    &reference,
                ),
            )
        })
        .collect();
    eprintln!("DOM transmittance RMSE vs the reference by vertex step: {errors:?}");
    let every = errors[0].1;
    assert!(
        errors[1].1 < 1.25 * every,
        "step 2 adds more than a quarter of the DOM's own error: {errors:?}"
    );
    assert!(
        errors[3].1 > errors[0].1,
        "dropping 7 of 8 vertices should cost something: {errors:?}"
    );
}

#[test]
fn the_strand_shadow_stage_writes_only_the_vertices_the_light_drew() {
    // shadows.vertex_step = 3 with 20 vertices: vertices 0, 3, ..., 18 and the tip 19 get a lookup,
    // the others keep the buffer's initial 1 (the hair stages interpolate them, transmittance_span).
    // No culling: every strand is looked up (hidden ones are not; tests/suite/occlusion.rs).
    let s = scene(&[
        "strands.vertices=20",
        "shadows.vertex_step=3",
        "guides.count=40",
        "lod.cull=false",
    ]);
    let r = renderer();
    let (prepared, _) = r.prepare(&s).unwrap();
    let g = &s.loaded.groom;
    r.render(
        g,
        &prepared,
        &Request {
            width: 32,
            height: 24,
            layers: vec![Layer::Beauty],
            floor: false,
        },
    )
    .unwrap();
    let t: Vec<f32> = r.read_strand_transmittance(&prepared).unwrap();
    drop(r);
    let drawn = |k: usize| k % 3 == 0 || k == 19;
    let shadowed_drawn = t
        .iter()
        .enumerate()
        .filter(|(i, v)| drawn(i % 20) && **v < 0.999)
        .count();
    assert!(
        shadowed_drawn > t.len() / 20,
        "too few drawn vertices are in shadow: {shadowed_drawn} of {}",
        t.len()
    );
    for (i, v) in t.iter().enumerate() {
        assert!(v.is_finite() && (0.0..=1.0).contains(v), "vertex {i}: {v}");
        if !drawn(i % 20) {
            assert_eq!(*v, 1.0, "vertex {i} (strand vertex {}) was looked up", i % 20);
        }
    }
}

/// The beauty of the default hairball's bare sphere (one guide of radius 0: no hair to shade or shadow).
fn bare_sphere(extra: &[&str]) -> Vec<f32> {
    let mut o: Vec<String> = [
        "guides.count=1",
        "strands.radius=0",
        "outputs.width=320",
        "outputs.height=180",
    ]
    .iter()
    .chain(extra)
    .map(|s| s.to_string())
    .collect();
    o.push("strands.per_guide=1".into());
    layer_image(&groom::bake(load::load_default(&o).unwrap()).unwrap(), Layer::Beauty)
}

#[test]
fn a_convex_scalp_never_shadows_its_own_lit_side() {
    // A sphere cannot shadow itself where it faces the light: shadows on and off differ by at most 0.01 anywhere, at
    // every map size and light distance (no acne near the terminator, where the surface slopes away from the light).
    for extra in [
        &[][..],
        &["shadows.map_size=128"][..],
        &["shadows.map_size=4096"][..],
        &["light.position=(0.3, 0.2, 6)"][..],
        &["shadows.pcf_radius=0"][..],
    ] {
        let on = bare_sphere(extra);
        let off = bare_sphere(&[extra, &["shadows.enabled=false"][..]].concat());
        let worst = on.iter().zip(&off).map(|(a, b)| (a - b).abs()).fold(0.0f32, f32::max);
        let over = on.iter().zip(&off).filter(|(a, b)| (*a - *b).abs() > 0.01).count();
        assert!(
            worst <= 0.01,
            "{extra:?}: {over} channels differ by more than 0.01 (worst {worst})"
        );
    }
}

/// The `shadow` layer and the plan of the default hairball at w x h.
fn shadow_frame(w: u32, h: u32, extra: &[&str]) -> (Vec<f32>, comb::render::plan::FramePlan) {
    let o: Vec<String> = [
        "guides.count=150",
        "strands.per_guide=8",
        "strands.radius=0.003",
        "shadows.map_size=256",
    ]
    .iter()
    .chain(extra)
    .map(|s| s.to_string())
    .collect();
    let scene = groom::bake(load::load_default(&o).unwrap()).unwrap();
    let r = renderer();
    let (prepared, _) = r.prepare(&scene).unwrap();
    let frame = r
        .render(
            &scene.loaded.groom,
            &prepared,
            &Request {
                width: w,
                height: h,
                layers: vec![Layer::Shadow],
                floor: false,
            },
        )
        .unwrap();
    let img = frame.layer(&Layer::Shadow).unwrap().to_vec();
    (img, frame.plan.unwrap())
}

#[test]
fn a_cropped_view_fits_the_light_to_what_it_shows() {
    // A camera with a quarter of the field of view at a quarter of the size shows the centre of the wider frame, pixel
    // for pixel. Its light window holds only the hair and scalp that centre shows, so it is narrower and its texels
    // denser; every visible pixel still reads its shadow: the crop's transmittance matches the wide frame's there, and
    // no pixel the wide frame shadows comes out lit (a receiver left out of the window would).
    let (wide_px, narrow_px) = (512u32, 128u32);
    let fov = 40.0f64;
    let narrow_fov = 2.0 * ((fov.to_radians() * 0.5).tan() / 4.0).atan().to_degrees();
    // The light near the camera, so that a crop of the image is a crop of the light's view too (a light at right
    // angles to the view sees the crop's whole depth, front to back, and its window narrows less).
    let light = "light.position=(0.6, 0.8, 9)";
    let (wide, wide_plan) = shadow_frame(wide_px, wide_px, &[light, &format!("camera.fov={fov}")]);
    let (narrow, narrow_plan) = shadow_frame(narrow_px, narrow_px, &[light, &format!("camera.fov={narrow_fov}")]);
    let (ws, ns) = (wide_plan.light_setup.cone_share, narrow_plan.light_setup.cone_share);
    // Not a quarter: the crop's view volume runs through the whole depth of the hair (its hidden back included), which
    // the light sees from another place.
    assert!(ns < 0.8 * ws, "the crop's window is not narrower: {ns} against {ws}");
    let at = ((wide_px - narrow_px) / 2) as usize;
    let (mut sum, mut n, mut lit) = (0.0f64, 0usize, 0usize);
    for y in 0..narrow_px as usize {
        for x in 0..narrow_px as usize {
            // Transmittance at the nearest surface, 1 where nothing is (or nothing shadows it in both).
            let (a, b) = (
                narrow[y * narrow_px as usize + x],
                wide[(y + at) * wide_px as usize + x + at],
            );
            if a == 1.0 && b == 1.0 {
                continue;
            }
            sum += (a - b).abs() as f64;
            n += 1;
            lit += (a > 0.999 && b < 0.5) as usize;
        }
    }
    let mean = sum / n.max(1) as f64;
    eprintln!("window {ns:.3} of the cone against {ws:.3}; {n} pixels, mean |difference| {mean:.4}, {lit} lit where the wide frame is shadowed");
    assert!(n > 500, "the crop shows too little shadow: {n} pixels");
    assert!(
        mean < 0.05,
        "the crop's shadows differ from the wide frame's: mean {mean}"
    );
    assert!(lit * 500 < n, "{lit} of {n} pixels lost their shadow");
}

#[test]
fn auto_map_size_follows_the_hair_on_screen() {
    // shadows.map_size = auto: no more texels across the hair than the stated factor times the pixels across it, a
    // power of two in range, and smaller for a smaller image; --explain says what it chose and why.
    use comb::groom::schema::MapSize;
    let (lo, hi) = MapSize::AUTO_MAP_SIZES;
    let mut sizes = Vec::new();
    for h in [64, 512] {
        let (img, plan) = shadow_frame(h * 16 / 9, h, &["shadows.map_size=auto"]);
        assert!(img.iter().all(|t| t.is_finite()));
        let light = plan.light.as_ref().unwrap();
        let n = light.map_size;
        assert!(n.is_power_of_two() && (lo..=hi).contains(&n), "{n}");
        assert_eq!(plan.light_setup.map_size, n);
        assert!(
            plan.explain().contains(&format!("{n}² (auto: the visible hair spans")),
            "{}",
            plan.explain()
        );
        sizes.push(n);
    }
    assert!(sizes[0] < sizes[1], "{sizes:?}");
}
