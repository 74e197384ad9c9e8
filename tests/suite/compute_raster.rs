//! The compute rasterizer against the hardware passes it replaces: the same peel layers, nearest depth, light maps and shadow on a real groom, and the pass list that says which one ran.
//!
//! Its twin is the hardware raster path (itself checked against the exact reference in transparency.rs), not a CPU
//! rasterizer: both draw the ribbons of shaders/ribbon_geometry.wgsl, so any difference is the compute passes' own.

use super::gpu::{render, renderer};
use comb::render::{Frame, Layer};

const SCENE: [&str; 9] = [
    "outputs.width=160",
    "outputs.height=96",
    "guides.count=200",
    "strands.per_guide=8",
    "strands.radius=0.004",
    "strands.opacity=0.4",
    "shadows.map_size=128",
    "transparency.method=depth_peel",
    "transparency.layers=3",
];

fn frame(raster: &str, layers: Vec<Layer>, extra: &[&str]) -> Frame {
    let t = format!("transparency.raster={raster}");
    let s = format!("shadows.raster={raster}");
    render(&[&SCENE[..], &[t.as_str(), s.as_str()], extra].concat(), layers).0
}

fn names(f: &Frame) -> Vec<String> {
    f.passes
        .iter()
        .map(|p| p.name())
        .filter(|n| n != "readback" && n != "compile")
        .collect()
}

/// The peel layers, depth and the first and last opacity layers, with the shadow layer or without.
fn peel_and_light_layers(shadow: bool) -> Vec<Layer> {
    let mut layers = vec![
        Layer::Beauty,
        Layer::Peel(0),
        Layer::Peel(1),
        Layer::Peel(2),
        Layer::Depth,
    ];
    if shadow {
        layers.push(Layer::Shadow);
    }
    layers.extend([Layer::Opacity(0), Layer::Opacity(3)]);
    layers
}

/// (RMSE, fraction of values differing by more than `tol`).
fn difference(a: &[f32], b: &[f32], tol: f32) -> (f64, f64) {
    assert_eq!(a.len(), b.len());
    let rmse = (a.iter().zip(b).map(|(x, y)| ((x - y) as f64).powi(2)).sum::<f64>() / a.len() as f64).sqrt();
    let off = a.iter().zip(b).filter(|(x, y)| (*x - *y).abs() > tol).count();
    (rmse, off as f64 / a.len() as f64)
}

fn has_compute() -> bool {
    renderer().gpu.int64_atomics
}

/// Render the scene (with `extra` on top) by both rasterizers and check `layers` agree (depth, scene units, within
/// `depth_tol`).
fn compare_rasterizers(extra: &[&str], layers: Vec<Layer>, depth_tol: f32) {
    let hardware = frame("hardware", layers.clone(), extra);
    let compute = frame("compute", layers.clone(), extra);
    assert!(
        names(&compute).iter().any(|n| *n == "peel.select"),
        "{:?}",
        names(&compute)
    );
    assert!(
        !names(&hardware).iter().any(|n| n.ends_with("expand")),
        "{:?}",
        names(&hardware)
    );
    assert_eq!(
        hardware.peel_layers, compute.peel_layers,
        "both peel the same number of layers"
    );
    for layer in &layers {
        let (a, b) = (hardware.layer(layer).unwrap(), compute.layer(layer).unwrap());
        assert!(b.iter().all(|v| v.is_finite()), "{}: non-finite values", layer.name());
        // Depth is in scene units (a hair pixel against the far plane differs by ~100): only count pixels.
        let tol = if *layer == Layer::Depth { depth_tol } else { 2e-3 };
        let (rmse, off) = difference(a, b, tol);
        eprintln!(
            "{extra:?} {}: RMSE {rmse:.2e}, {:.4}% of values differ by more than {tol}",
            layer.name(),
            100.0 * off
        );
        // The same coverage rules: only pixels whose centres sit on an edge to within the two paths' rounding of the
        // corner positions may differ, and the opacity maps' sums differ by the hardware's half-float blending.
        assert!(off < 0.005, "{}: {:.3}% of values differ", layer.name(), 100.0 * off);
        if *layer != Layer::Depth {
            assert!(rmse < 5e-3, "{}: RMSE {rmse}", layer.name());
        }
    }
}

#[test]
fn compute_peeling_gives_the_hardware_layers() {
    if !has_compute() {
        eprintln!("skipped: this adapter has no 64-bit atomics, so only the hardware path exists");
        return;
    }
    compare_rasterizers(&[], peel_and_light_layers(true), 1e-3);
}

/// The compute peel sets slots and lists tiles only inside the hair's rectangle on the image (render/plan.rs
/// `hair_rect`): hair far away (a small rectangle) and hair half outside the frame (a rectangle on one side) give the
/// hardware's layers all the same, and the plan's rectangle holds every pixel the hardware drew hair on.
#[test]
fn compute_peeling_of_hair_in_part_of_the_frame_gives_the_hardware_layers() {
    if !has_compute() {
        eprintln!("skipped: this adapter has no 64-bit atomics, so only the hardware path exists");
        return;
    }
    for extra in [
        &["camera.distance=16", "lod.mode=off"][..],
        &["camera.target=(1.4,0.3,0)", "lod.mode=off"][..],
        &["camera.distance=16", "camera.target=(1.5,0,0)"][..],
    ] {
        // Depth is linearised from NDC: one NDC step near 1 is about z^2 / near x 6e-8 scene units, 1.5e-4 at 16 units
        // (at the groom's own 4.2, 1e-5): a few steps of the two paths' different interpolation reach 1e-3 there.
        // The camera's layers only: the light's maps are the other test's (far away, the fitted map is a few texels
        // wide and the hardware's half-float sums differ more).
        let layers = vec![
            Layer::Beauty,
            Layer::Peel(0),
            Layer::Peel(1),
            Layer::Peel(2),
            Layer::Depth,
        ];
        compare_rasterizers(extra, layers, 1e-2);
        let hardware = frame("hardware", vec![Layer::Alpha], extra);
        let plan = hardware.plan.as_ref().expect("a rendered frame carries its plan");
        let [x0, y0, x1, y1] = plan.lod.hair_rect.expect("the hair lies in front of the camera");
        let alpha = hardware.layer(&Layer::Alpha).unwrap();
        let (w, h) = (160usize, 96usize);
        let mut inside = 0;
        for y in 0..h {
            for x in 0..w {
                if alpha[y * w + x] > 0.0 {
                    assert!(
                        (x0 as usize..x1 as usize).contains(&x) && (y0 as usize..y1 as usize).contains(&y),
                        "{extra:?}: hair at ({x}, {y}) outside the plan's rectangle {:?}",
                        [x0, y0, x1, y1]
                    );
                    inside += 1;
                }
            }
        }
        assert!(inside > 0, "{extra:?}: no hair drawn");
        assert!(
            ((x1 - x0) * (y1 - y0)) < (w * h) as u32,
            "{extra:?}: the rectangle {:?} is the whole image",
            [x0, y0, x1, y1]
        );
    }
}

#[test]
fn auto_takes_compute_only_where_it_applies() {
    if !has_compute() {
        eprintln!("skipped: this adapter has no 64-bit atomics");
        return;
    }
    let base = [
        "outputs.width=48",
        "outputs.height=32",
        "guides.count=20",
        "strands.per_guide=2",
        "shadows.map_size=64",
        "transparency.method=depth_peel",
    ];
    let run = |extra: &[&str]| {
        let (f, _) = render(&[&base[..], extra].concat(), vec![Layer::Beauty]);
        f.passes.iter().map(|p| (p.name(), p.why.clone())).collect::<Vec<_>>()
    };
    let auto = run(&["transparency.layers=3"]);
    let auto_names: Vec<&str> = auto
        .iter()
        .map(|(n, _)| n.as_str())
        .filter(|n| *n != "readback" && *n != "compile")
        .collect();
    assert_eq!(
        auto_names,
        [
            "interpolate",
            "shadow.scalp",
            "shadow.expand",
            "shadow.z0",
            "shadow.opacity.0",
            "scalp",
            "occlusion",
            "shadow.strands",
            "shade.strands",
            "peel.expand",
            "peel.select",
            "peel.resolve"
        ],
        "auto on a device with 64-bit atomics"
    );
    // More than 8 layers, or asked for: the hardware passes, and --explain says why.
    // A camera inside the hair: only the hardware passes clip at the near plane (compute would drop segments behind the eye).
    for (extra, reason) in [
        ("transparency.layers=9", "more than 8 layers"),
        ("transparency.raster=hardware", "transparency.raster: hardware"),
        ("camera.distance=0.3", "near plane"),
    ] {
        let passes = run(&[extra]);
        let peel0 = passes
            .iter()
            .find(|(n, _)| n == "peel.0" || n == "peel.end")
            .unwrap_or_else(|| panic!("{extra}: {passes:?}"));
        assert!(peel0.1.contains(reason), "{extra}: {}", peel0.1);
        assert!(!passes.iter().any(|(n, _)| n == "peel.select"), "{extra}: {passes:?}");
    }
    // The 64-layer shadow reference always takes the hardware passes.
    let passes = run(&["shadows.method=many_layers"]);
    assert!(!passes.iter().any(|(n, _)| n == "shadow.expand"), "{passes:?}");
    assert!(
        passes
            .iter()
            .any(|(n, why)| n == "shadow.z0" && why.contains("many_layers")),
        "{passes:?}"
    );
}

#[test]
fn compute_peeling_stops_counting_at_the_first_empty_layer() {
    if !has_compute() {
        eprintln!("skipped: this adapter has no 64-bit atomics");
        return;
    }
    // Two strands seen side by side never overlap: asking for 8 layers fills one.
    let o = [
        "outputs.width=64",
        "outputs.height=48",
        "guides.count=1",
        "strands.per_guide=1",
        "strands.spread=0",
        "strands.noise_amplitude=0",
        "strands.radius=0.02",
        "shadows.enabled=false",
        "scalp.visible=false",
        "transparency.layers=8",
    ];
    let (f, _) = render(&o, vec![Layer::Beauty, Layer::Peel(0), Layer::Peel(7)]);
    assert!(f.passes.iter().any(|p| p.name() == "peel.select"), "{:?}", f.passes);
    assert_eq!(f.peel_layers, 1);
    assert!(
        f.layer(&Layer::Peel(0)).unwrap().iter().any(|v| *v > 0.0),
        "the one layer holds the strand"
    );
    assert!(
        f.layer(&Layer::Peel(7)).unwrap().iter().all(|v| *v == 0.0),
        "an empty layer is transparent"
    );
}

#[test]
fn images_with_more_tiles_than_one_dispatch_resolve_every_tile() {
    if !has_compute() {
        eprintln!("skipped: this adapter has no 64-bit atomics");
        return;
    }
    // 2,100 x 2,100 px is 263 x 263 = 69,169 tiles of 8 x 8: more than one indirect dispatch dimension holds, so resolve
    // runs over every tile instead of the listed ones; the layers must not change.
    let o = [
        "outputs.width=2100",
        "outputs.height=2100",
        "guides.count=20",
        "strands.per_guide=2",
        "strands.radius=0.01",
        "shadows.enabled=false",
        "transparency.method=depth_peel",
        "transparency.layers=2",
    ];
    let run = |raster: &str| {
        let r = format!("transparency.raster={raster}");
        render(&[&o[..], &[r.as_str()]].concat(), vec![Layer::Beauty, Layer::Depth]).0
    };
    let (hardware, compute) = (run("hardware"), run("compute"));
    assert!(
        names(&compute).iter().any(|n| n == "peel.resolve"),
        "{:?}",
        names(&compute)
    );
    for layer in [Layer::Beauty, Layer::Depth] {
        let (rmse, off) = difference(hardware.layer(&layer).unwrap(), compute.layer(&layer).unwrap(), 2e-3);
        assert!(
            off < 0.001,
            "{}: {:.4}% differ (RMSE {rmse})",
            layer.name(),
            100.0 * off
        );
    }
}

/// The compute passes' large buffers are kept from frame to frame (render/compute_raster.rs `BufferPool`): a frame that gets
/// another scene's slots, layers, window corners and light maps of the same sizes must not see any of their contents.
#[test]
fn a_frame_on_buffers_another_scene_used_gives_the_same_layers() {
    if !has_compute() {
        eprintln!("skipped: this adapter has no 64-bit atomics, so only the hardware path exists");
        return;
    }
    let layers = peel_and_light_layers(false);
    let first = frame("compute", layers.clone(), &[]);
    // The same sizes (image, layers, strands, vertices, map), denser and more opaque hair elsewhere in the frame.
    let other = [
        &SCENE[..],
        &[
            "transparency.raster=compute",
            "shadows.raster=compute",
            "strands.radius=0.02",
            "strands.opacity=0.9",
            "camera.yaw=70",
        ],
    ]
    .concat();
    let (busy, _) = render(&other, layers.clone());
    let again = frame("compute", layers.clone(), &[]);
    for layer in &layers {
        let (a, b, c) = (
            first.layer(layer).unwrap(),
            again.layer(layer).unwrap(),
            busy.layer(layer).unwrap(),
        );
        assert!(
            a != c,
            "{}: the other scene must fill these buffers differently",
            layer.name()
        );
        assert!(
            a == b,
            "{}: a frame after another scene's differs from the first ({} values)",
            layer.name(),
            a.iter().zip(b).filter(|(x, y)| x != y).count()
        );
    }
}

/// The hardware passes' targets and maps come from a texture pool too (render/targets.rs `TexturePool`): a frame whose
/// scalp, peel layers, hair depth and light maps were another scene's must give the layers of a first frame exactly.
#[test]
fn a_frame_on_textures_another_scene_used_gives_the_same_layers() {
    let common = [
        Layer::Beauty,
        Layer::Depth,
        Layer::Shadow,
        Layer::Opacity(0),
        Layer::Opacity(3),
    ];
    for (method, peels) in [
        ("transparency.method=depth_peel", &[Layer::Peel(0), Layer::Peel(2)][..]),
        ("transparency.method=weighted_blended", &[]),
    ] {
        let layers: Vec<Layer> = common.iter().chain(peels).cloned().collect();
        let scene = [
            &SCENE[..],
            &[method, "transparency.raster=hardware", "shadows.raster=hardware"],
        ]
        .concat();
        let first = render(&scene, layers.clone()).0;
        let other = [
            &scene[..],
            &[
                "strands.radius=0.02",
                "strands.opacity=0.9",
                "camera.yaw=70",
                "light.position=(5,5,0)",
            ],
        ]
        .concat();
        let busy = render(&other, layers.clone()).0;
        let again = render(&scene, layers.clone()).0;
        for layer in &layers {
            let (a, b, c) = (
                first.layer(layer).unwrap(),
                again.layer(layer).unwrap(),
                busy.layer(layer).unwrap(),
            );
            assert!(
                a != c,
                "{method} {}: the other scene must fill these textures differently",
                layer.name()
            );
            assert!(
                a == b,
                "{method} {}: a frame after another scene's differs from the first ({} values)",
                layer.name(),
                a.iter().zip(b).filter(|(x, y)| x != y).count()
            );
        }
    }
}
