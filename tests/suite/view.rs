//! The viewer: which stages rerun for which change, panel edits, reload with unsaved edits, save-back (no reload loop, nothing lost), 100 rapid saves with 30 invalid, camera controls, the panel built from the schema, and in a real window under Xvfb: `comb view --screenshot`, reload on save, and mouse/keyboard driven by xdotool.

use comb::groom::{load, schema};
use comb::view::live::{at_quality, stage_for, Edit, Live, Quality, Reloaded, Stage};
use comb::view::{image, orbit, panel};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// A small groom in `dir` (assets by absolute path, hair map copied beside it) with `body` in its strands section.
fn groom(dir: &Path, strands: &str) -> String {
    let assets = super::repo().join("assets");
    let _ = std::fs::copy(assets.join("hairmap.png"), dir.join("map.png"));
    format!(
        "(version: 1, scalp: (mesh: \"{}\", hair_map: \"map.png\"), guides: (count: 20), strands: (per_guide: 2{strands}), shadows: (map_size: 64))",
        assets.join("sphere.glb").display()
    )
}

fn open(dir: &Path, strands: &str) -> (PathBuf, Live) {
    let path = dir.join("g.ron");
    std::fs::write(&path, groom(dir, strands)).unwrap();
    let live = Live::open(Some(&path), &[]).unwrap();
    (path, live)
}

#[test]
fn only_the_stages_that_depend_on_a_change_rerun() {
    let base = schema::Groom::default();
    let with = |f: &dyn Fn(&mut schema::Groom)| {
        let mut g = base.clone();
        f(&mut g);
        stage_for(&base, &g)
    };
    assert_eq!(with(&|_| {}), Stage::None);
    // The strands' colour is their look, which interpolation fills (issue 28): it re-interpolates, nothing is baked.
    assert_eq!(
        with(&|g| g.strands.color = [0.9, 0.1, 0.1]),
        Stage::Prepare,
        "colour re-fills the strands' look"
    );
    assert_eq!(with(&|g| g.variation.grey_fraction = 0.5), Stage::Prepare);
    assert_eq!(with(&|g| g.shading.ks = 1.0), Stage::Render);
    assert_eq!(with(&|g| g.light.position = [1.0, 2.0, 3.0]), Stage::Render);
    assert_eq!(with(&|g| g.transparency.layers = 2), Stage::Render);
    assert_eq!(with(&|g| g.scalp.visible = false), Stage::Render);
    assert_eq!(with(&|g| g.camera.yaw = 30.0), Stage::Render);
    assert_eq!(
        with(&|g| g.strands.per_guide = 8),
        Stage::Prepare,
        "strands per guide re-interpolates"
    );
    assert_eq!(with(&|g| g.strands.vertices = 8), Stage::Prepare);
    assert_eq!(with(&|g| g.strands.spread = 0.5), Stage::Prepare);
    assert_eq!(with(&|g| g.strands.noise_amplitude = 0.5), Stage::Prepare);
    assert_eq!(with(&|g| g.strands.radius = 0.002), Stage::Prepare);
    assert_eq!(with(&|g| g.guides.count = 100), Stage::Bake, "guide count re-bakes");
    assert_eq!(with(&|g| g.strands.max_length = 1.0), Stage::Bake);
    assert_eq!(with(&|g| g.scalp.hair_map = None), Stage::Bake);
    // Every numeric field moved inside its range lands on some stage, never on None.
    for spec in schema::fields() {
        let (Some(get), Some(set), Some((lo, hi))) = (spec.get, spec.set, spec.range) else {
            continue;
        };
        let mut g = base.clone();
        let now = get(&g);
        let target: Vec<f64> = now
            .iter()
            .map(|&v| if (v - hi).abs() > 1e-6 { hi } else { lo })
            .collect();
        set(&mut g, &target);
        if g != base {
            assert_ne!(stage_for(&base, &g), Stage::None, "{}", spec.path);
        }
    }
}

#[test]
fn panel_edits_are_validated_and_bake_only_when_the_guides_change() {
    let dir = tempfile::tempdir().unwrap();
    let (_, mut live) = open(dir.path(), "");
    assert_eq!(live.scene.guides.count(), 20);
    assert_eq!(
        live.apply(&Edit::Numeric("strands.color", vec![1.0, 0.0, 0.0])),
        Ok(Stage::Prepare)
    );
    assert_eq!(live.groom.strands.color, [1.0, 0.0, 0.0]);
    assert_eq!(
        live.apply(&Edit::Numeric("strands.per_guide", vec![4.0])),
        Ok(Stage::Prepare)
    );
    assert_eq!(live.pending, Stage::Prepare);
    assert_eq!(live.apply(&Edit::Numeric("guides.count", vec![30.0])), Ok(Stage::Bake));
    assert_eq!(live.scene.guides.count(), 30, "baked at once");
    assert_eq!(
        live.apply(&Edit::Choice("transparency.method", "weighted_blended".into())),
        Ok(Stage::Render)
    );
    assert_eq!(
        live.apply(&Edit::Choice("shadows.enabled", "false".into())),
        Ok(Stage::Render)
    );
    assert!(!live.groom.shadows.enabled);
    // Out of range, wrong arity, unknown choice: rejected, nothing changes.
    let before = live.groom.clone();
    let e = live.apply(&Edit::Numeric("strands.radius", vec![5.0])).unwrap_err();
    assert!(e.contains("strands.radius") && e.contains("0 ..= 0.1"), "{e}");
    assert!(live.edit_error.is_some());
    assert!(live.apply(&Edit::Numeric("light.position", vec![1.0])).is_err());
    assert!(live.apply(&Edit::Choice("shading.model", "phong".into())).is_err());
    assert!(
        live.apply(&Edit::Numeric("camera.near", vec![1000.0])).is_err(),
        "near must stay below far"
    );
    assert_eq!(live.groom, before);
    let dirty: Vec<_> = live.dirty.iter().copied().collect();
    assert_eq!(
        dirty,
        [
            "guides.count",
            "shadows.enabled",
            "strands.color",
            "strands.per_guide",
            "transparency.method"
        ]
    );
    assert_eq!(live.counts(), (30, 120, 120 * 20));
    // Revert goes back to the file (and re-bakes its guides).
    assert_eq!(live.revert(), Ok(Stage::Bake));
    assert_eq!(live.groom, live.file_groom);
    assert_eq!(live.scene.guides.count(), 20);
}

#[test]
fn set_overrides_start_as_unsaved_edits() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("g.ron");
    std::fs::write(&path, groom(dir.path(), "")).unwrap();
    let live = Live::open(Some(&path), &["guides.count=12".into(), "strands.radius=0.004".into()]).unwrap();
    assert_eq!(live.scene.guides.count(), 12);
    assert_eq!(live.groom.strands.radius, 0.004);
    assert_eq!(live.file_groom.strands.radius, 0.001);
    assert!(live.dirty.contains("guides.count") && live.dirty.contains("strands.radius"));
    let e = Live::open(Some(&path), &["strands.radius=7".into()])
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("--set") && e.contains("strands.radius"), "{e}");
    let e = Live::open(Some(&dir.path().join("missing.ron")), &[])
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("missing.ron"), "{e}");
}

#[test]
fn a_reload_keeps_unsaved_edits_and_our_own_save_changes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let (path, mut live) = open(dir.path(), "");
    live.apply(&Edit::Numeric("shading.ks", vec![2.5])).unwrap();
    // An editor saves another field: the file's value comes in, the panel's edit stays.
    std::fs::write(&path, groom(dir.path(), ", radius: 0.003")).unwrap();
    let before = live.groom.clone();
    assert_eq!(live.reload(), Reloaded::Swapped(Stage::Prepare));
    assert_eq!(live.groom.strands.radius, 0.003);
    assert_eq!(
        comb::view::live::changes(&before, &live.groom),
        ["strands.radius: 0.001 -> 0.003"]
    );
    assert_eq!(live.groom.shading.ks, 2.5);
    assert_eq!(live.generation, 2);
    // An invalid save: the error is located, the groom on screen stays.
    std::fs::write(&path, groom(dir.path(), ", radius: 0.003, opacity: 3")).unwrap();
    assert_eq!(live.reload(), Reloaded::Kept);
    let e = live.file_error.clone().unwrap();
    assert!(e.contains("g.ron:1:") && e.contains("strands.opacity = 3"), "{e}");
    assert_eq!(live.groom.shading.ks, 2.5);
    // Our own save: pretty RON; the watcher's reload of it is a no-op (no loop), edits made since survive.
    let saved = live.save().unwrap();
    assert_eq!(saved, path);
    assert!(live.dirty.is_empty());
    let text = std::fs::read_to_string(&path).unwrap();
    assert_eq!(text, live.save_text());
    assert!(text.lines().count() > 40, "pretty, one field a line:\n{text}");
    live.apply(&Edit::Numeric("shading.kd", vec![1.5])).unwrap();
    assert_eq!(
        live.reload(),
        Reloaded::Unchanged,
        "reloading our own save reruns nothing"
    );
    assert!(live.file_error.is_none(), "the good save clears the error");
    assert_eq!(live.groom.shading.kd, 1.5, "an edit made after the save is not lost");
    assert_eq!(live.groom.shading.ks, 2.5);
    assert_eq!(live.reload(), Reloaded::Unchanged);
}

#[test]
fn saving_is_atomic_stable_and_reads_back_exactly() {
    let dir = tempfile::tempdir().unwrap();
    let (path, mut live) = open(dir.path(), ", radius: 0.0123, color: (0.1, 0.2, 0.3)");
    live.apply(&Edit::Numeric("light.position", vec![1.25, -3.5, 7.0]))
        .unwrap();
    live.apply(&Edit::Choice("shading.model", "kajiya_kay".into())).unwrap();
    live.apply(&Edit::Choice("hair_type", "curly".into())).unwrap();
    live.save().unwrap();
    let first = std::fs::read_to_string(&path).unwrap();
    let back = load::load_file(&path, &[]).unwrap();
    assert_eq!(back.groom, live.groom, "the file loads back to what is on screen");
    live.save().unwrap();
    assert_eq!(
        std::fs::read_to_string(&path).unwrap(),
        first,
        "saving again writes the same bytes"
    );
    // Sections in schema order; no temp file left behind.
    let at: Vec<usize> = schema::SECTIONS
        .iter()
        .map(|s| {
            first
                .find(&format!("{s}: ("))
                .unwrap_or_else(|| panic!("{s} in\n{first}"))
        })
        .collect();
    assert!(at.windows(2).all(|w| w[0] < w[1]), "{at:?}");
    let names: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    assert!(names.iter().all(|n| !n.ends_with(".tmp")), "{names:?}");
    // Nothing to save into: the embedded default and baked files.
    let mut embedded = Live::open(None, &[]).unwrap();
    assert!(embedded.save().is_err());
    assert_eq!(embedded.reload(), Reloaded::NoFile);
}

#[test]
fn a_hundred_rapid_saves_with_thirty_invalid_end_on_the_last_valid_one() {
    let dir = tempfile::tempdir().unwrap();
    let (path, mut live) = open(dir.path(), "");
    let mut watcher = comb::reload::Watcher::new(&live.watched(), comb::reload::DEBOUNCE).unwrap();
    std::thread::sleep(Duration::from_millis(100));
    live.apply(&Edit::Numeric("shading.ks", vec![3.0])).unwrap();
    let mut rng = 0x2545_f491_u32;
    let mut next = || {
        rng ^= rng << 13;
        rng ^= rng >> 17;
        rng ^= rng << 5;
        rng
    };
    let mut invalid_left = 30;
    let mut last_valid = None;
    let (mut reloads, mut kept, mut swapped) = (0, 0, 0);
    let poll = |live: &mut Live,
                watcher: &mut comb::reload::Watcher,
                wait: Duration,
                reloads: &mut u32,
                kept: &mut u32,
                swapped: &mut u32| {
        if watcher.wait(wait) {
            *reloads += 1;
            match live.reload() {
                Reloaded::Kept => *kept += 1,
                Reloaded::Swapped(_) => *swapped += 1,
                _ => {}
            }
        }
    };
    for i in 0..100u32 {
        // The last save is valid; 30 of the 99 before it are not (syntax errors, out of range, truncated, deleted).
        let invalid = i < 99 && (next() % (99 - i)) < invalid_left;
        if invalid {
            invalid_left -= 1;
            match next() % 4 {
                0 => std::fs::write(&path, groom(dir.path(), ", radus: 0.002")).unwrap(),
                1 => std::fs::write(&path, groom(dir.path(), ", radius: 9")).unwrap(),
                2 => std::fs::write(&path, &groom(dir.path(), "")[..40]).unwrap(),
                _ => {
                    let _ = std::fs::remove_file(&path);
                }
            }
        } else {
            let radius = 0.001 + i as f32 * 1e-5;
            let tmp = dir.path().join(".g.ron.swp");
            std::fs::write(&tmp, groom(dir.path(), &format!(", radius: {radius}"))).unwrap();
            std::fs::rename(&tmp, &path).unwrap(); // as editors save
            last_valid = Some(radius);
        }
        // Mostly faster than the debounce window; now and then a pause long enough for a reload mid-burst.
        let pause = if i % 10 == 9 { 300 } else { (next() % 40) as u64 };
        poll(
            &mut live,
            &mut watcher,
            Duration::from_millis(pause),
            &mut reloads,
            &mut kept,
            &mut swapped,
        );
    }
    assert_eq!(invalid_left, 0, "30 invalid saves were written");
    let t = Instant::now();
    while t.elapsed() < Duration::from_secs(3) {
        poll(
            &mut live,
            &mut watcher,
            Duration::from_millis(400),
            &mut reloads,
            &mut kept,
            &mut swapped,
        );
    }
    eprintln!("100 saves: {reloads} reloads, {swapped} swapped, {kept} kept the last good groom");
    assert!(
        reloads >= 5 && swapped >= 1 && kept >= 1,
        "reloads {reloads}, swapped {swapped}, kept {kept}"
    );
    assert_eq!(
        live.groom.strands.radius,
        last_valid.unwrap(),
        "the final state is the last valid save"
    );
    assert!(live.file_error.is_none(), "{:?}", live.file_error);
    assert_eq!(
        live.groom.shading.ks, 3.0,
        "the unsaved panel edit survived every reload"
    );
    assert_eq!(live.groom, {
        let mut g = load::load_file(&path, &[]).unwrap().groom;
        g.shading.ks = 3.0;
        g
    });
}

#[test]
fn the_last_good_scene_renders_after_invalid_saves() {
    let dir = tempfile::tempdir().unwrap();
    let (path, mut live) = open(dir.path(), "");
    let r = super::gpu::renderer();
    let first = live.render(&r, 48, 32, Quality::Groom).unwrap();
    std::fs::write(&path, "(version: 1, strands: (").unwrap();
    assert_eq!(live.reload(), Reloaded::Kept);
    let kept = live.render(&r, 48, 32, Quality::Groom).unwrap();
    assert_eq!(
        kept.layer(&comb::render::Layer::Beauty),
        first.layer(&comb::render::Layer::Beauty),
        "the same picture"
    );
    live.apply(&Edit::Numeric("strands.per_guide", vec![6.0])).unwrap();
    let denser = live.render(&r, 48, 32, Quality::Groom).unwrap();
    assert_eq!(denser.passes[0].name(), "interpolate", "re-interpolated");
    live.apply(&Edit::Numeric("shading.ks", vec![1.5])).unwrap();
    let reshaded = live.render(&r, 48, 32, Quality::Groom).unwrap();
    assert!(
        reshaded.passes.iter().all(|p| p.name() != "interpolate"),
        "a shading change only re-renders: {:?}",
        reshaded.passes.iter().map(|p| p.name()).collect::<Vec<_>>()
    );
    // The colour is the strands' look, filled by interpolation: it re-interpolates (and bakes nothing).
    live.apply(&Edit::Numeric("strands.color", vec![0.9, 0.2, 0.1]))
        .unwrap();
    let recoloured = live.render(&r, 48, 32, Quality::Groom).unwrap();
    assert_eq!(recoloured.passes[0].name(), "interpolate", "re-interpolated");
    assert_ne!(
        recoloured.layer(&comb::render::Layer::Beauty),
        reshaded.layer(&comb::render::Layer::Beauty)
    );
}

/// The progressive path: the preview is the preset's settings on the groom on screen, with strands of its own; each quality
/// interpolates again only after a change that needs it, and a light change re-renders both without interpolating.
#[test]
fn the_preview_keeps_its_own_strands_and_follows_every_change() {
    let dir = tempfile::tempdir().unwrap();
    let (_, mut live) = open(dir.path(), "");
    let r = super::gpu::renderer();
    assert!(live.preview_differs());
    let preview = at_quality(&live.groom, Quality::Preview);
    assert_eq!(
        (preview.strands.vertices, preview.shadows.layers),
        (8, 1),
        "the preview preset's settings"
    );
    assert_eq!(preview.light, live.groom.light, "on top of the groom on screen");
    assert_eq!(
        (
            Quality::Preview.size(1280, 720),
            Quality::Preview.size(1, 1),
            Quality::Groom.size(1280, 720)
        ),
        ((640, 360), (1, 1), (1280, 720)),
        "the preview at half resolution"
    );
    let ran = |f: &comb::render::Frame| f.passes.iter().map(|p| p.name()).collect::<Vec<_>>();
    let first = live.render(&r, 48, 32, Quality::Preview).unwrap();
    assert!(ran(&first).contains(&"interpolate".to_string()), "{:?}", ran(&first));
    assert!(
        ran(&first).contains(&"hair.blend".to_string()),
        "alpha blending: {:?}",
        ran(&first)
    );
    let groom = live.render(&r, 48, 32, Quality::Groom).unwrap();
    assert_eq!(
        groom.passes[0].name(),
        "interpolate",
        "the groom's own strands (20 vertices)"
    );
    assert_ne!(
        first.layer(&comb::render::Layer::Beauty),
        groom.layer(&comb::render::Layer::Beauty),
        "a preview is not the groom's frame"
    );
    live.apply(&Edit::Numeric("light.intensity", vec![3.0])).unwrap();
    for q in [Quality::Preview, Quality::Groom] {
        let f = live.render(&r, 48, 32, q).unwrap();
        assert!(
            !ran(&f).contains(&"interpolate".to_string()),
            "{q:?}: a light change keeps the strands: {:?}",
            ran(&f)
        );
    }
    live.apply(&Edit::Numeric("strands.per_guide", vec![6.0])).unwrap();
    for q in [Quality::Preview, Quality::Groom] {
        let f = live.render(&r, 48, 32, q).unwrap();
        assert_eq!(
            f.passes[0].name(),
            "interpolate",
            "{q:?}: denser strands are interpolated again"
        );
    }
    let again = live.render(&r, 48, 32, Quality::Preview).unwrap();
    assert_ne!(again.passes[0].name(), "interpolate");
    live.apply(&Edit::Choice("preset", "preview".into())).unwrap();
    assert!(
        !live.preview_differs(),
        "a groom at the preview's settings has no preview"
    );
}

#[test]
fn camera_controls_follow_the_mouse_and_stay_in_range() {
    let c = schema::Camera::default();
    let o = orbit::orbit(&c, 100.0, 50.0);
    assert!((o.yaw - (c.yaw - 40.0)).abs() < 1e-4 && (o.pitch - (c.pitch + 20.0)).abs() < 1e-4);
    assert_eq!(
        orbit::orbit(&c, 0.0, 1e6).pitch,
        89.9,
        "pitch clamped to the schema range"
    );
    let far = orbit::orbit(&c, 1e5, 0.0);
    assert!((-180.0..=180.0).contains(&far.yaw));
    let closer = orbit::zoom(&c, 100.0);
    assert!(closer.distance < c.distance);
    let sensitive = orbit::zoom(
        &schema::Camera {
            zoom_sensitivity: 2.0,
            ..c.clone()
        },
        100.0,
    );
    let ratio = (c.distance / sensitive.distance).ln() / (c.distance / closer.distance).ln();
    assert!((ratio - 2.0).abs() < 1e-3, "zoom scales with the sensitivity: {ratio}");
    assert!(orbit::zoom(&c, -1e9).distance <= 1e6);
    // Panning moves the target in the view plane by the pointer's distance at the target.
    let p = orbit::pan(&c, 10.0, 0.0, 100.0);
    let moved = glam::Vec3::from(p.target) - glam::Vec3::from(c.target);
    let expect = 2.0 * c.distance * (c.fov.to_radians() * 0.5).tan() / 100.0 * 10.0;
    assert!(
        (moved.length() - expect).abs() < 1e-4 && moved.y.abs() < 1e-5,
        "{moved:?}"
    );
}

#[test]
fn the_camera_is_an_unsaved_edit_until_reset() {
    let dir = tempfile::tempdir().unwrap();
    let (path, mut live) = open(dir.path(), "");
    let file_camera = live.groom.camera.clone();
    live.set_camera(orbit::zoom(&orbit::orbit(&live.groom.camera, 50.0, 10.0), 120.0));
    assert!(live.pending >= Stage::Render, "the frame reruns");
    assert!(
        live.dirty.contains("camera.yaw")
            && live.dirty.contains("camera.pitch")
            && live.dirty.contains("camera.distance")
    );
    let moved = live.groom.camera.clone();
    // A save in the editor does not throw the view away.
    std::fs::write(&path, groom(dir.path(), ", opacity: 0.5")).unwrap();
    assert!(matches!(live.reload(), Reloaded::Swapped(_)));
    assert_eq!(live.groom.camera, moved);
    // The reset key: back to the file's camera, nothing dirty.
    live.reset_camera();
    assert_eq!(live.groom.camera, file_camera);
    assert!(live.dirty.is_empty(), "{:?}", live.dirty);
    // An out-of-range camera (near beyond far) is refused.
    let mut bad = live.groom.camera.clone();
    bad.near = bad.far * 2.0;
    live.set_camera(bad);
    assert_eq!(live.groom.camera, file_camera);
}

#[test]
fn the_viewport_image_composites_premultiplied_beauty_over_the_background() {
    let bg = image::BACKGROUND;
    let px = image::beauty_to_srgb8(
        &[
            0.0,
            0.0,
            0.0,
            0.0,
            1.0,
            1.0,
            1.0,
            1.0,
            0.5,
            0.0,
            0.0,
            0.5,
            f32::NAN,
            0.0,
            0.0,
            f32::NAN,
        ],
        bg,
    );
    assert_eq!(
        &px[0..4],
        &[
            image::encode_srgb(bg[0]),
            image::encode_srgb(bg[1]),
            image::encode_srgb(bg[2]),
            255
        ]
    );
    assert_eq!(&px[4..8], &[255, 255, 255, 255]);
    assert_eq!(px[8], image::encode_srgb(0.5 + 0.5 * bg[0]));
    assert_eq!(px[12], 0, "NaN is black, not a panic");
    assert_eq!(image::encode_srgb(0.214), 128);
}

#[test]
fn the_panel_is_generated_from_the_schema_table() {
    // Every control the issue (and the seed's Table 4.6) asks for is a schema field.
    for path in panel::SETTINGS
        .iter()
        .chain(panel::LIGHT)
        .chain(panel::HAIR)
        .chain(panel::STYLING)
    {
        assert!(schema::field(path).is_some(), "{path}");
    }
    // The styling section shows every field of every styling stage.
    for f in schema::fields().iter().filter(|f| {
        [
            "length.",
            "comb.",
            "gravity.",
            "collision.",
            "clump.",
            "curl.",
            "frizz.",
        ]
        .iter()
        .any(|s| f.path.starts_with(s))
    }) {
        assert!(
            panel::STYLING.contains(&f.path),
            "{} is missing from the Styling section",
            f.path
        );
    }
    for path in [
        "strands.per_guide",
        "strands.vertices",
        "strands.max_length",
        "strands.radius",
        "strands.spread",
        "strands.color",
        "strands.noise_amplitude",
        "shadows.intensity",
        "shading.ka",
        "strands.opacity",
        "strands.color_variation",
        "shading.alpha_r",
        "shading.beta_r",
        "camera.zoom_sensitivity",
        "light.position",
        "light.color",
    ] {
        assert!(
            panel::HAIR.contains(&path) || panel::LIGHT.contains(&path) || panel::SETTINGS.contains(&path),
            "{path}"
        );
    }
    // Every other field is reachable under "More fields" (the viewer ignores outputs.*).
    let shown = panel::SETTINGS.len()
        + panel::LIGHT.len()
        + panel::HAIR.len()
        + panel::STYLING.len()
        + panel::other_fields().len();
    assert_eq!(
        shown,
        schema::fields()
            .iter()
            .filter(|f| !f.path.starts_with("outputs."))
            .count()
    );
    // The panel lays out headless (no window) and asks for nothing by itself.
    let live = Live::open(None, &[]).unwrap();
    let ctx = egui::Context::default();
    let mut fonts = egui::FontDefinitions::empty();
    fonts.font_data.insert(
        "f".into(),
        std::sync::Arc::new(egui::FontData::from_static(comb::view::FONT)),
    );
    fonts.families.insert(egui::FontFamily::Proportional, vec!["f".into()]);
    fonts.families.insert(egui::FontFamily::Monospace, vec!["f".into()]);
    ctx.set_fonts(fonts);
    let mut settings = panel::Settings {
        continuous: true,
        progressive: true,
    };
    for _ in 0..2 {
        let mut actions = Vec::new();
        let mut output = ctx.run_ui(egui::RawInput::default(), |ui| {
            actions = panel::show(ui, &live, &panel::Stats::default(), &mut settings)
        });
        assert!(!output.shapes.is_empty(), "the panel draws something");
        output.textures_delta.clear();
        assert!(actions.is_empty(), "{actions:?}");
    }
}

#[test]
fn comb_view_reports_a_bad_groom_before_opening_a_window() {
    let dir = tempfile::tempdir().unwrap();
    let bad = super::write(
        dir.path(),
        "bad.ron",
        "(\n    version: 1,\n    strands: (radius: 5),\n)\n",
    );
    let o = super::comb(&["view", bad.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    let e = super::stderr(&o);
    assert!(e.contains("bad.ron:3:") && e.contains("strands.radius = 5"), "{e}");
}

/// Run `comb view` in a real window on a virtual X server; the viewer's process id is written to `pid`
/// (so a test can stop it and xvfb-run then stops its X server).
fn xvfb_view(args: &[&str], log: &Path, pid: &Path) -> std::process::Child {
    assert!(
        std::process::Command::new("sh")
            .args(["-c", "command -v xvfb-run"])
            .output()
            .map(|o| o.status.success())
            .unwrap_or(false),
        "xvfb-run is needed for the window tests: run `bash tools/setup.sh` (apt xvfb xauth)"
    );
    std::process::Command::new("xvfb-run")
        .args([
            "-a",
            "-s",
            "-screen 0 1280x720x24",
            "sh",
            "-c",
            "echo $$ > \"$0\"; exec \"$@\"",
        ])
        .arg(pid)
        .args([env!("CARGO_BIN_EXE_comb"), "view"])
        .args(args)
        .stderr(std::fs::File::create(log).unwrap())
        .stdout(std::process::Stdio::null())
        .spawn()
        .expect("xvfb-run starts")
}

/// Wait up to 60 s for the viewer's log to show `what`.
fn log_shows(log: &Path, what: &str) -> bool {
    let t = Instant::now();
    while t.elapsed() < Duration::from_secs(60) {
        if std::fs::read_to_string(log).unwrap_or_default().contains(what) {
            return true;
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    false
}

/// Stop a viewer started by `xvfb_view` (SIGTERM to the viewer itself), and reap xvfb-run.
fn stop(mut child: std::process::Child, pid: &Path) {
    if let Ok(id) = std::fs::read_to_string(pid) {
        let _ = std::process::Command::new("kill").args(["-TERM", id.trim()]).status();
    }
    let t = Instant::now();
    while t.elapsed() < Duration::from_secs(10) {
        if let Ok(Some(_)) = child.try_wait() {
            return;
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    let _ = child.kill();
    let _ = child.wait();
}

#[test]
fn comb_view_screenshot_shows_hair_and_the_panel_under_xvfb() {
    let dir = tempfile::tempdir().unwrap();
    let shot = dir.path().join("shot.png");
    let log = dir.path().join("log.txt");
    let groom = super::groom_path("hairball.ron");
    let pid = dir.path().join("pid");
    let mut child = xvfb_view(
        &[
            groom.to_str().unwrap(),
            "--set",
            "guides.count=100",
            "--set",
            "strands.per_guide=8",
            "--set",
            "shadows.map_size=256",
            "--width",
            "256",
            "--height",
            "256",
            "--screenshot",
            shot.to_str().unwrap(),
            "--frames",
            "3",
        ],
        &log,
        &pid,
    );
    let status = child.wait().unwrap();
    let text = std::fs::read_to_string(&log).unwrap_or_default();
    assert!(status.success(), "comb view failed: {text}");
    assert!(
        text.contains("screenshot") && text.contains("hair frame: median"),
        "{text}"
    );
    let img = ::image::open(&shot).unwrap_or_else(|e| panic!("{e}: {text}")).to_rgb8();
    let panel_px = comb::view::app::PANEL_WIDTH as u32;
    assert_eq!(
        (img.width(), img.height()),
        (256 + panel_px, 256),
        "the whole window: viewport + panel"
    );
    // The hair: most of the viewport's centre differs from the background, and looks like hair (warm, not grey).
    let bg = image::BACKGROUND.map(image::encode_srgb);
    let differs = |p: &::image::Rgb<u8>| p.0.iter().zip(bg).any(|(a, b)| (*a as i32 - b as i32).abs() > 12);
    let centre: Vec<_> = (96..160)
        .flat_map(|y| (96..160).map(move |x| (x, y)))
        .map(|(x, y)| *img.get_pixel(x, y))
        .collect();
    let hair = centre.iter().filter(|p| differs(p)).count();
    assert!(
        hair > centre.len() / 2,
        "{hair} of {} centre pixels are not background",
        centre.len()
    );
    // The corners of the viewport are background (the hairball is in the middle).
    assert!(!differs(img.get_pixel(2, 2)), "{:?}", img.get_pixel(2, 2));
    // The panel: egui's dark panel with text (many distinct light pixels), not the viewport.
    let panel: Vec<_> = (0..256)
        .flat_map(|y| (256 + 8..256 + panel_px - 8).map(move |x| (x, y)))
        .map(|(x, y)| *img.get_pixel(x, y))
        .collect();
    let text_px = panel.iter().filter(|p| p.0.iter().all(|&c| c > 150)).count();
    let fill = panel
        .iter()
        .filter(|p| p.0.iter().all(|&c| (20..=60).contains(&c)))
        .count();
    assert!(text_px > 300, "panel text pixels: {text_px}");
    assert!(
        fill > panel.len() / 2,
        "panel background pixels: {fill} of {}",
        panel.len()
    );
}

#[test]
fn comb_view_reloads_a_saved_groom_in_the_window_and_keeps_the_picture_on_errors() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("g.ron");
    std::fs::write(&path, groom(dir.path(), "")).unwrap();
    let log = dir.path().join("log.txt");
    let pid = dir.path().join("pid");
    let child = xvfb_view(&[path.to_str().unwrap(), "--width", "96", "--height", "64"], &log, &pid);
    let wait_for = |s: &str| log_shows(&log, s);
    let started = wait_for("watching");
    std::fs::write(&path, groom(dir.path(), ", radius: 0.01")).unwrap();
    let reloaded = wait_for("reload: generation 2 on screen");
    std::fs::write(&path, groom(dir.path(), ", radius: 99")).unwrap();
    let error_shown = wait_for("reload: error");
    std::fs::write(&path, groom(dir.path(), ", radius: 0.02")).unwrap();
    let recovered = wait_for("reload: generation 3 on screen");
    stop(child, &pid);
    let text = std::fs::read_to_string(&log).unwrap_or_default();
    assert!(started, "{text}");
    assert!(reloaded, "a valid save is shown: {text}");
    assert!(
        error_shown && text.contains("strands.radius = 99"),
        "the error is reported with its location: {text}"
    );
    assert!(recovered, "the next valid save is shown: {text}");
    assert!(!text.contains("panicked"), "{text}");
}

/// The window tests that drive the mouse and keyboard with xdotool run one at a time (each finds its own window by
/// its title, the groom's path; one at a time keeps a busy machine from starving a drag).
static XDOTOOL: std::sync::Mutex<()> = std::sync::Mutex::new(());

#[test]
fn comb_view_orbits_zooms_and_saves_from_mouse_and_keyboard_under_xvfb() {
    let _one = XDOTOOL.lock().unwrap_or_else(|e| e.into_inner());
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("g.ron");
    std::fs::write(&path, groom(dir.path(), "")).unwrap();
    let log = dir.path().join("log.txt");
    assert!(
        std::process::Command::new("sh")
            .args(["-c", "command -v xvfb-run && command -v xdotool"])
            .output()
            .map(|o| o.status.success())
            .unwrap_or(false),
        "xvfb-run and xdotool are needed: run `bash tools/setup.sh` (apt xvfb xauth xdotool)"
    );
    // Drag right across the viewport (orbit), two wheel steps up (zoom in), Ctrl+S (save).
    let script = format!(
        r#"
"{bin}" view "{groom}" --width 320 --height 240 2>"{log}" &
P=$!
for i in $(seq 600); do grep -q watching "{log}" && break; sleep 0.1; done
sleep 2
WID=$(xdotool search --name "comb view: {groom}" | head -1)
xdotool mousemove --window $WID 160 120 mousedown 1
for x in 170 180 190 200 220 240; do xdotool mousemove --window $WID $x 120; sleep 0.2; done
xdotool mouseup 1; sleep 1
xdotool mousemove --window $WID 160 120 click 4; sleep 0.5; xdotool click 4; sleep 1
xdotool windowfocus --sync $WID; sleep 0.3; xdotool key ctrl+s
for i in $(seq 100); do grep -q "^saved" "{log}" && break; sleep 0.1; done
sleep 1.5
kill -TERM $P; wait $P
"#,
        bin = env!("CARGO_BIN_EXE_comb"),
        groom = path.display(),
        log = log.display()
    );
    let o = std::process::Command::new("xvfb-run")
        .args(["-a", "-s", "-screen 0 1280x720x24", "bash", "-c", &script])
        .output()
        .expect("xvfb-run runs");
    let text = std::fs::read_to_string(&log).unwrap_or_default();
    assert!(
        text.contains("saved "),
        "Ctrl+S saved: {text}\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let saved = load::load_file(&path, &[]).unwrap().groom;
    assert!(saved.camera.yaw < -10.0, "the drag orbited: yaw {}", saved.camera.yaw);
    assert!(
        saved.camera.distance < 4.0,
        "the wheel zoomed in: distance {}",
        saved.camera.distance
    );
    assert_eq!(saved.strands.per_guide, 2, "the rest of the groom is as it was");
    assert!(
        !text.contains("reload: generation 2 ("),
        "our own save reloaded as a change: {text}"
    );
    assert!(!text.contains("panicked"), "{text}");
}

#[test]
fn comb_view_shows_an_imported_groom_and_reloads_when_its_curves_file_changes() {
    use comb::groom::import::cyhair;
    let dir = tempfile::tempdir().unwrap();
    // A cyHair file of strands on the bundled sphere (cyHair is Z-up: stored as (x, -z, y)).
    let hair = |strands: usize| {
        let points: Vec<[f32; 3]> = (0..strands)
            .flat_map(|i| {
                let (a, y) = (i as f32 * 2.4, 1.0 - 2.0 * (i as f32 + 0.5) / strands as f32);
                let r = (1.0 - y * y).sqrt();
                (0..5).map(move |k| {
                    let s = 1.0 + 0.1 * k as f32;
                    [r * a.cos() * s, -(r * a.sin() * s), y * s]
                })
            })
            .collect();
        cyhair::encode(&cyhair::HairFile {
            segments: Some(vec![4; strands]),
            points,
            default_thickness: 0.01,
            default_color: [0.3, 0.2, 0.1],
            ..Default::default()
        })
    };
    let source = dir.path().join("model.hair");
    std::fs::write(&source, hair(200)).unwrap();
    let path = dir.path().join("g.ron");
    let text = format!(
        "(\n    version: 1,\n    scalp: (mesh: \"{}\", hair_map: None),\n    guides: (source: Some(\"model.hair\"), control_points: 5),\n    strands: (per_guide: 4, spread: 0.05),\n    shadows: (map_size: 256),\n)\n",
        super::repo().join("assets/sphere.glb").display()
    );
    std::fs::write(&path, text).unwrap();
    let log = dir.path().join("log.txt");
    let pid = dir.path().join("pid");
    let child = xvfb_view(&[path.to_str().unwrap(), "--width", "96", "--height", "64"], &log, &pid);
    let wait_for = |s: &str| log_shows(&log, s);
    let started = wait_for("watching");
    // The viewer watches the curves file: a new file is a new groom on screen; a truncated one keeps it.
    std::fs::write(&source, hair(300)).unwrap();
    let reloaded = wait_for("reload: generation 2 on screen");
    let bytes = hair(300);
    std::fs::write(&source, &bytes[..bytes.len() / 2]).unwrap();
    let error_shown = wait_for("reload: error");
    stop(child, &pid);
    let text = std::fs::read_to_string(&log).unwrap_or_default();
    assert!(
        started && text.contains("model.hair"),
        "the curves file is watched: {text}"
    );
    assert!(reloaded, "a changed curves file is shown: {text}");
    assert!(
        error_shown && text.contains("model.hair"),
        "a truncated curves file is reported, naming it: {text}"
    );
    assert!(!text.contains("panicked"), "{text}");
}

#[test]
fn every_styling_field_is_a_live_edit_that_reruns_the_right_stage() {
    // Bake-time stages re-bake the guides; strand stages only interpolate again.
    let base = load::load_default(&[]).unwrap().groom;
    for path in panel::STYLING {
        let spec = schema::field(path).unwrap();
        let mut g = base.clone();
        if let (Some(set), Some((lo, hi))) = (spec.set, spec.range) {
            // The end of the range the default is not at.
            let now = spec.get.unwrap()(&g);
            let to = if now.iter().all(|v| *v == hi) { lo } else { hi };
            set(&mut g, &vec![to; now.len()]);
        } else {
            let other = spec
                .choices
                .iter()
                .find(|c| format!("\"{c}\"") != spec.default && **c != spec.default)
                .unwrap();
            load::apply_override(&mut g, &format!("{path}={other}")).unwrap();
        }
        assert_ne!(g, base, "{path}: the edit changes the groom");
        let bake_stage = ["length.", "comb.", "gravity.", "collision."]
            .iter()
            .any(|s| path.starts_with(s));
        let want = if bake_stage { Stage::Bake } else { Stage::Prepare };
        assert_eq!(stage_for(&base, &g), want, "{path}");
    }
}

/// A small simulated groom in `dir`: 20 guides on the sphere whose head turns 90 degrees over frames 1-10 (keyed).
fn sim_groom(dir: &Path, extra: &str) -> PathBuf {
    let assets = super::repo().join("assets");
    let path = dir.join("sim.ron");
    std::fs::write(
        &path,
        format!(
            "(version: 1, scalp: (mesh: \"{}\", hair_map: None), guides: (count: 20, control_points: 8), strands: (per_guide: 2{extra}), shadows: (map_size: 64), dynamics: (enabled: true, substeps: 4), animation: (keys: [(path: \"scalp.rotate\", frame: 1, value: (0, 0, 0)), (path: \"scalp.rotate\", frame: 10, value: (0, 90, 0))]))",
            assets.join("sphere.glb").display()
        ),
    )
    .unwrap();
    path
}

#[test]
fn the_live_simulation_steps_resets_and_restarts_on_a_valid_save() {
    use comb::view::live::SimAction;
    let dir = tempfile::tempdir().unwrap();
    let path = sim_groom(dir.path(), "");
    let mut live = Live::open(Some(&path), &[]).unwrap();
    let r = super::gpu::renderer();
    assert!(live.sync_sim(&r.gpu), "dynamics.enabled starts a simulation");
    assert!(!live.sync_sim(&r.gpu), "once");
    let rest = live.sim.as_ref().unwrap().digest();
    assert_eq!(live.sim.as_ref().unwrap().offset_from_rest(), 0.0);
    let still = live.render(&r, 48, 32, Quality::Groom).unwrap();
    for _ in 0..6 {
        assert!(live.sim_action(&r.gpu, SimAction::Step));
    }
    let sim = live.sim.as_ref().unwrap();
    assert_eq!(sim.frame, 7);
    assert!(
        sim.offset_from_rest() > 1e-3,
        "the turning head swings the hair: {}",
        sim.offset_from_rest()
    );
    let swung = live.render(&r, 48, 32, Quality::Groom).unwrap();
    assert_eq!(
        swung.passes[0].name(),
        "interpolate",
        "a simulated frame re-interpolates"
    );
    assert_ne!(
        swung.layer(&comb::render::Layer::Beauty),
        still.layer(&comb::render::Layer::Beauty)
    );
    // Paused (never played): rendering again changes nothing.
    let again = live.render(&r, 48, 32, Quality::Groom).unwrap();
    assert_eq!(
        again.layer(&comb::render::Layer::Beauty),
        swung.layer(&comb::render::Layer::Beauty)
    );
    // A head turn acts as the simulation runs: the head is the keyed one turned by 30 degrees more.
    live.sim_action(&r.gpu, SimAction::Turn(30.0, 0.0));
    live.sim_action(&r.gpu, SimAction::Step);
    let sim = live.sim.as_ref().unwrap();
    let keyed = comb::sim::head_at(&live.scene.mesh, &comb::groom::animation::at_frame(&live.groom, 8), 8.0);
    let angle = sim.head().rotation.angle_between(keyed.rotation).to_degrees();
    assert!((angle - 30.0).abs() < 1e-2, "turned by {angle} degrees");
    // Reset: the rest pose at the start frame, bit for bit.
    live.sim_action(&r.gpu, SimAction::Reset);
    let sim = live.sim.as_ref().unwrap();
    assert_eq!((sim.frame, sim.digest(), sim.turn_deg), (1, rest, [0.0, 0.0]));
    let reset = live.render(&r, 48, 32, Quality::Groom).unwrap();
    assert_eq!(
        reset.layer(&comb::render::Layer::Beauty),
        still.layer(&comb::render::Layer::Beauty)
    );
    // An invalid save keeps the simulation where it is; a valid one restarts it from rest.
    for _ in 0..3 {
        live.sim_action(&r.gpu, SimAction::Step);
    }
    std::fs::write(&path, "(version: 1, strands: (").unwrap();
    assert_eq!(live.reload(), Reloaded::Kept);
    assert!(!live.sync_sim(&r.gpu));
    assert_eq!(live.sim.as_ref().unwrap().frame, 4);
    sim_groom(dir.path(), ", radius: 0.002");
    assert!(matches!(live.reload(), Reloaded::Swapped(_)));
    assert!(live.sync_sim(&r.gpu), "a valid save restarts the simulation");
    let sim = live.sim.as_ref().unwrap();
    assert_eq!((sim.frame, sim.offset_from_rest()), (1, 0.0));
    // Dynamics off: no simulation.
    live.apply(&Edit::Choice("dynamics.enabled", "false".into())).unwrap();
    assert!(live.sync_sim(&r.gpu) && live.sim.is_none());
}

/// One line of the viewer's `COMB_VIEW_TRACE`.
#[derive(Debug, Clone, PartialEq)]
struct Traced {
    frame: u32,
    playing: bool,
    turn_yaw: f32,
    camera_yaw: f32,
    state: String,
    offset: f32,
    image: String,
}

fn read_trace(path: &Path) -> Vec<Traced> {
    std::fs::read_to_string(path)
        .unwrap_or_default()
        .lines()
        .filter_map(|line| {
            let field = |k: &str| {
                line.split_whitespace()
                    .find_map(|kv| kv.strip_prefix(&format!("{k}=")))
                    .map(str::to_string)
            };
            Some(Traced {
                frame: field("frame")?.parse().ok()?,
                playing: field("playing")? == "1",
                turn_yaw: field("turn_yaw")?.parse().ok()?,
                camera_yaw: field("camera_yaw")?.parse().ok()?,
                state: field("state")?,
                offset: field("offset")?.parse().ok()?,
                image: field("image")?,
            })
        })
        .collect()
}

#[test]
fn comb_view_plays_pauses_steps_resets_and_turns_the_head_under_xvfb() {
    let _one = XDOTOOL.lock().unwrap_or_else(|e| e.into_inner());
    let dir = tempfile::tempdir().unwrap();
    let path = sim_groom(dir.path(), "");
    let log = dir.path().join("log.txt");
    let trace = dir.path().join("trace.txt");
    assert!(
        std::process::Command::new("sh")
            .args(["-c", "command -v xvfb-run && command -v xdotool"])
            .output()
            .map(|o| o.status.success())
            .unwrap_or(false),
        "xvfb-run and xdotool are needed: run `bash tools/setup.sh` (apt xvfb xauth xdotool)"
    );
    // Space plays until frame 8 or later, Space pauses, Home resets, `.` steps, Shift+drag turns the head.
    let script = format!(
        r#"
COMB_VIEW_TRACE="{trace}" "{bin}" view "{groom}" --width 96 --height 64 --continuous 2>"{log}" &
P=$!
for i in $(seq 600); do grep -q "sim: at rest" "{log}" && grep -q watching "{log}" && break; sleep 0.1; done
sleep 1
WID=$(xdotool search --name "comb view: {groom}" | head -1)
xdotool windowfocus --sync $WID; sleep 0.3
xdotool key space
for i in $(seq 600); do tail -1 "{trace}" | grep -Eq "frame=([89]|[1-9][0-9]+) " && break; sleep 0.05; done
xdotool key space
for i in $(seq 100); do grep -q "sim: paused" "{log}" && break; sleep 0.1; done
sleep 1.5
xdotool key Home
for i in $(seq 100); do grep -q "sim: reset" "{log}" && break; sleep 0.1; done
sleep 1
xdotool key period
for i in $(seq 100); do grep -q "sim: stepped" "{log}" && break; sleep 0.1; done
sleep 0.5
xdotool mousemove --window $WID 48 32 keydown shift mousedown 1
for x in 52 58 64 70 76 82 88; do xdotool mousemove --window $WID $x 32; sleep 0.2; done
xdotool mouseup 1 keyup shift
sleep 0.5
xdotool key period
for i in $(seq 100); do [ $(grep -c "sim: stepped" "{log}") -ge 2 ] && break; sleep 0.1; done
sleep 1
kill -TERM $P; wait $P
"#,
        bin = env!("CARGO_BIN_EXE_comb"),
        groom = path.display(),
        log = log.display(),
        trace = trace.display()
    );
    let o = std::process::Command::new("xvfb-run")
        .args(["-a", "-s", "-screen 0 1280x720x24", "bash", "-c", &script])
        .output()
        .expect("xvfb-run runs");
    let text = std::fs::read_to_string(&log).unwrap_or_default();
    let lines = read_trace(&trace);
    let context = format!("{text}\n{}\ntrace:\n{lines:#?}", String::from_utf8_lossy(&o.stderr));
    assert!(!text.contains("panicked"), "{context}");
    for said in [
        "sim: at rest at frame 1",
        "sim: playing from frame 1",
        "sim: paused at frame",
        "sim: reset to rest at frame 1",
        "sim: stepped to frame 2",
        "sim: head turn yaw",
    ] {
        assert!(text.contains(said), "the log says `{said}`: {context}");
    }
    // At rest before play (the first frames may be drawn before the viewport has its final size: the last one is the
    // picture of the rest pose).
    let before_play: Vec<&Traced> = lines.iter().take_while(|l| !l.playing).collect();
    let rest = (*before_play.last().expect("frames were traced before play")).clone();
    assert!(
        before_play
            .iter()
            .all(|l| l.frame == 1 && l.offset == 0.0 && l.state == rest.state),
        "{context}"
    );
    // Playing advances frames and the hair moves (the keyed head turns, the hair lags).
    let played: Vec<&Traced> = lines.iter().filter(|l| l.playing).collect();
    assert!(played.iter().any(|l| l.frame >= 8), "{context}");
    assert!(
        played.iter().any(|l| l.offset > 1e-3 && l.state != rest.state),
        "the hair moved: {context}"
    );
    // Paused: every frame drawn while paused at that frame reads back the same state and the same picture.
    let paused_at: u32 = text
        .split("sim: paused at frame ")
        .nth(1)
        .and_then(|t| t.split_whitespace().next())
        .and_then(|t| t.parse().ok())
        .expect("the pause frame");
    let held: Vec<&Traced> = lines.iter().filter(|l| !l.playing && l.frame == paused_at).collect();
    assert!(held.len() >= 3, "frames kept drawing while paused: {context}");
    assert!(
        held.windows(2)
            .all(|w| w[0].state == w[1].state && w[0].image == w[1].image),
        "pause holds it still: {context}"
    );
    // Reset: the rest pose (the state and the picture of the first frame).
    let after_pause = lines.iter().position(|l| l.frame == paused_at && !l.playing).unwrap();
    let reset = lines[after_pause..]
        .iter()
        .find(|l| l.frame == 1)
        .expect("a frame after the reset");
    assert_eq!(
        (reset.state.as_str(), reset.offset),
        (rest.state.as_str(), 0.0),
        "{context}"
    );
    assert_eq!(reset.image, rest.image, "the rest pose's picture: {context}");
    // Step, then the Shift+drag turns the head (the camera stays), felt by the next step.
    assert!(lines.iter().any(|l| l.frame == 2 && !l.playing), "{context}");
    let last = lines.last().unwrap();
    assert!(
        last.frame == 3 && last.turn_yaw > 0.0,
        "the head turned right: {context}"
    );
    assert_eq!(
        last.camera_yaw, rest.camera_yaw,
        "Shift+drag does not orbit the camera: {context}"
    );
}
