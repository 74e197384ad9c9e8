//! Numerical extremes: every numeric groom field (read from the schema table, so new fields are covered) rendered at both ends of its range and rejected just beyond them (exit 2), hostile combinations, scaled scenes, near-plane cameras and zero-length guides; every EXR value must be finite and every EXR must read back.

use super::gpu::renderer;
use super::{comb, stderr};
use comb::groom::{self, load, schema};
use comb::render::{Layer, Request};

/// Tiny and cheap: the point is the numbers, not the picture.
const BASE: [&str; 7] = [
    "outputs.width=32",
    "outputs.height=24",
    "guides.count=12",
    "strands.per_guide=3",
    "shadows.map_size=32",
    "transparency.layers=2",
    "strands.vertices=6",
];

fn render_finite(extra: &[String], with_reference: bool) -> Result<(), String> {
    let o: Vec<String> = BASE
        .iter()
        .map(|s| s.to_string())
        .chain(extra.iter().cloned())
        .collect();
    let loaded = load::load_default(&o).map_err(|e| format!("rejected: {e}"))?;
    let scene = groom::bake(loaded).map_err(|e| format!("bake: {e}"))?;
    scene_finite(&scene, with_reference)
}

/// Render a baked scene (whatever was done to it after validation) and check every value and file.
fn scene_finite(scene: &groom::Scene, with_reference: bool) -> Result<(), String> {
    let mut g = scene.loaded.groom.clone();
    // Sizes beyond the test's budget are clamped (their validation is what the range test checks).
    g.outputs.width = g.outputs.width.min(64);
    g.outputs.height = g.outputs.height.min(48);
    if let Some(n) = g.shadows.map_size.fixed() {
        g.shadows.map_size = schema::MapSize::Fixed(n.min(64));
    }
    let r = renderer();
    let (prepared, _) = r.prepare(scene).map_err(|e| e.to_string())?;
    let mut layers = vec![Layer::Beauty, Layer::Depth, Layer::Shadow, Layer::Opacity(0)];
    if with_reference {
        layers.push(Layer::Exact);
    }
    let f = r
        .render(
            &g,
            &prepared,
            &Request {
                width: g.outputs.width,
                height: g.outputs.height,
                layers,
                floor: false,
            },
        )
        .map_err(|e| e.to_string())?;
    let (verts, _) = r.read_strands(&prepared).map_err(|e| e.to_string())?;
    if verts
        .iter()
        .any(|v| !v.position.iter().chain(&v.tangent).all(|x| x.is_finite()))
    {
        return Err("non-finite strand vertex".into());
    }
    for (layer, pixels) in &f.layers {
        let bad = pixels.iter().filter(|v| !v.is_finite()).count();
        if bad > 0 {
            return Err(format!("{}: {bad} non-finite values", layer.name()));
        }
    }
    let parts = comb::render::output::exr_parts(&f);
    let (bytes, _) = comb::export::exr::encode(&parts).map_err(|e| e.to_string())?;
    // The file must read back, with the same parts and only finite values (half overflow is clamped, not Inf).
    let dir = tempfile::tempdir().map_err(|e| e.to_string())?;
    let path = dir.path().join("frame.exr");
    std::fs::write(&path, &bytes).map_err(|e| e.to_string())?;
    let (w, h, back) = comb::export::exr::read_parts(&path).map_err(|e| format!("EXR does not read back: {e}"))?;
    if (w, h) != (g.outputs.width, g.outputs.height) || back.len() != parts.len() {
        return Err(format!(
            "EXR read back as {w}x{h} with {} parts, wrote {}x{} with {}",
            back.len(),
            g.outputs.width,
            g.outputs.height,
            parts.len()
        ));
    }
    if let Some(p) = back
        .iter()
        .find(|p| p.channels.iter().any(|(_, v)| v.iter().any(|x| !x.is_finite())))
    {
        return Err(format!("EXR part {} reads back non-finite", p.name));
    }
    Ok(())
}

#[test]
fn every_numeric_field_at_both_ends_of_its_range_renders_finite() {
    let mut failures = Vec::new();
    let mut count = 0;
    for f in schema::fields() {
        let (Some((lo, hi)), Some(get)) = (f.range, f.get) else {
            continue;
        };
        if f.path == "guides.seed" {
            continue; // any seed is a valid seed; covered by placement property tests
        }
        let n = get(&schema::Groom::default()).len();
        for end in [lo, hi] {
            let v = if n == 1 {
                format!("{end}")
            } else {
                format!("({})", vec![format!("{end}"); n].join(","))
            };
            let mut o = vec![format!("{}={v}", f.path)];
            if f.path.starts_with("camera.near") {
                o.push(format!("camera.far={}", (end * 10.0).max(1e-3)));
            }
            if f.path == "camera.far" && end < 1.0 {
                o.push("camera.near=0.000001".into());
            }
            if f.path == "guides.count" && end == hi {
                // A million guides: one two-vertex strand each keeps the render inside the test budget.
                o.extend(["strands.per_guide=1".into(), "strands.vertices=2".into()]);
            }
            count += 1;
            let t = std::time::Instant::now();
            let result = render_finite(&o, false);
            eprintln!("{:<28} {v:<24} {:>7.0} ms", f.path, t.elapsed().as_secs_f64() * 1e3);
            if let Err(e) = result {
                failures.push(format!("{} = {v}: {e}", f.path));
            }
        }
    }
    assert!(count > 80, "only {count} cases");
    assert!(
        failures.is_empty(),
        "{} of {count} extremes failed:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

#[test]
fn hostile_combinations_render_finite() {
    let cases: &[&[&str]] = &[
        &["strands.radius=0", "strands.opacity=1"],
        &["strands.noise_amplitude=1", "strands.max_length=2"],
        &["strands.vertices=2"],
        // shadows.map_size is a number or auto: auto at both ends of the hair's size on screen, and with the light
        // inside the scene (the window is then the whole cone).
        &["shadows.map_size=auto"],
        &["shadows.map_size=auto", "camera.distance=0.05", "camera.near=0.001"],
        &["shadows.map_size=auto", "camera.distance=1000", "camera.far=2000"],
        &["shadows.map_size=auto", "light.position=(0, 0, 0)"],
        &["strands.vertices=64"],
        &["strands.per_guide=0"],
        &["strands.per_guide=64"],
        &["shading.alpha_r=5", "shading.beta_r=0", "shading.model=seed_marschner"],
        &[
            "shading.alpha_r=10",
            "shading.beta_r=30",
            "shading.model=seed_marschner",
        ],
        &["shading.alpha_r=5", "shading.beta_r=30", "shading.model=seed_marschner"],
        &["shading.alpha_r=10", "shading.beta_r=0", "shading.model=seed_marschner"],
        &[
            "strands.radius=0",
            "strands.opacity=1",
            "transparency.method=weighted_blended",
        ],
        &[
            "strands.vertices=2",
            "strands.per_guide=64",
            "strands.noise_amplitude=1",
        ],
        &["strands.vertices=64", "strands.per_guide=0"],
        &[
            "strands.noise_amplitude=1",
            "strands.max_length=2",
            "strands.noise_frequency=32",
            "strands.vertices=64",
        ],
        // The camera's near plane slicing through the hair, and at the target itself.
        &["camera.near=3.2"],
        &["camera.near=4.2", "camera.far=4.3"],
        &["shading.model=physical", "shading.beta_m=0.01", "shading.beta_n=0.01"],
        &["camera.distance=0.0001", "camera.near=0.000001"],
        &["camera.distance=1000000", "camera.far=10000000"],
        // The light along the strands (straight up through the pole) and the view along them.
        &[
            "light.position=(0,10000,0)",
            "strands.noise_amplitude=0",
            "shading.model=kajiya_kay",
        ],
        &[
            "light.position=(0,10000,0)",
            "strands.noise_amplitude=0",
            "shading.model=seed_marschner",
        ],
        &[
            "light.position=(0,10000,0)",
            "strands.noise_amplitude=0",
            "shading.model=physical",
            "shading.rate=vertex",
        ],
        &[
            "camera.pitch=89.9",
            "strands.noise_amplitude=0",
            "shading.model=physical",
        ],
        &[
            "camera.pitch=89.9",
            "strands.noise_amplitude=0",
            "shading.model=seed_marschner",
            "light.position=(0,10000,0)",
        ],
        &[
            "camera.pitch=-89.9",
            "strands.noise_amplitude=0",
            "shading.model=kajiya_kay",
        ],
        &["light.position=(0,0,0)"],
        &["transparency.method=weighted_blended", "strands.opacity=1"],
        &["transparency.method=alpha_blend", "strands.opacity=0"],
        &["shadows.intensity=50", "shadows.layer_size=0.00001", "shadows.layers=8"],
        &["shadows.layer_size=1", "shadows.layers=1"],
        // Level of detail: the fields that are not numbers (the table covers the numeric ones at both ends), a single
        // drawn strand widened a million times with and without the fade, the largest vertex step,
        // and every strand culled.
        &["lod.mode=off", "lod.cull=false"],
        &["lod.mode=off", "camera.target=(1000,0,0)"],
        &["lod.cull=false", "camera.target=(0,1000,0)"],
        // Occlusion off with the frustum culling on; on with the camera just outside the scalp (its near plane reaching
        // every strand's sphere: none testable) and from behind (most of the hair hidden).
        &["lod.occlusion=false", "camera.yaw=180"],
        &["camera.distance=1.02", "camera.near=0.001"],
        &["camera.yaw=180", "transparency.method=exact"],
        &[
            "lod.bias=-8",
            "lod.strands_per_pixel=0.5",
            "lod.min_fraction=0.000001",
            "lod.fade=0",
            "transparency.method=exact",
        ],
        &[
            "lod.bias=-8",
            "lod.strands_per_pixel=0.5",
            "lod.min_fraction=0.000001",
            "lod.fade=1",
            "transparency.method=weighted_blended",
        ],
        &[
            "lod.segment_px=64",
            "lod.chord_px=16",
            "lod.strands_per_pixel=1024",
            "lod.bias=8",
            "camera.distance=1000",
            "camera.far=10000",
        ],
    ];
    let mut failures = Vec::new();
    for case in cases {
        let o: Vec<String> = case.iter().map(|s| s.to_string()).collect();
        if let Err(e) = render_finite(&o, true) {
            failures.push(format!("{case:?}: {e}"));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// A value just beyond each end of a field's range (None where the type cannot hold one, e.g. below 0 for u32 is a parse error, covered too).
fn beyond(spec: &schema::FieldSpec, lo: f64, hi: f64) -> Vec<String> {
    let n = spec.get.map(|g| g(&schema::Groom::default()).len()).unwrap_or(1);
    let step = |v: f64| if spec.integer { 1.0 } else { (v.abs() * 0.01).max(1e-3) };
    let mut values = vec![lo - step(lo)];
    if !(spec.integer && hi >= u32::MAX as f64) {
        values.push(hi + step(hi));
    }
    values
        .into_iter()
        .map(|v| {
            let v = if spec.integer { format!("{v}") } else { format!("{v:e}") };
            if n == 1 {
                v
            } else {
                format!("({})", vec![v; n].join(","))
            }
        })
        .collect()
}

#[test]
fn every_numeric_field_just_beyond_its_range_exits_2() {
    let mut count = 0;
    for f in schema::fields() {
        let (Some((lo, hi)), Some(_)) = (f.range, f.get) else {
            continue;
        };
        for v in beyond(f, lo, hi) {
            let arg = format!("{}={v}", f.path);
            assert!(
                load::load_default(std::slice::from_ref(&arg)).is_err(),
                "{arg} accepted"
            );
            let o = comb(&["check", "--set", &arg]);
            assert_eq!(o.status.code(), Some(2), "{arg}: {}", stderr(&o));
            assert!(
                stderr(&o).contains(f.path),
                "{arg}: the error names the field: {}",
                stderr(&o)
            );
            count += 1;
        }
    }
    assert!(count > 80, "only {count} cases");
}

/// Scale a baked scene's geometry, camera and light by `s` (after validation: the point is the numbers).
pub fn scaled(mut scene: groom::Scene, s: f32) -> groom::Scene {
    for p in scene
        .guides
        .points
        .iter_mut()
        .chain(scene.guides.roots.iter_mut())
        .chain(scene.mesh.positions.iter_mut())
    {
        *p *= s;
    }
    scene.guides.lengths.iter_mut().for_each(|l| *l *= s);
    let g = &mut scene.loaded.groom;
    g.strands.spread *= s;
    g.strands.max_length *= s;
    g.strands.radius *= s;
    g.camera.distance *= s;
    g.camera.near *= s;
    g.camera.far *= s;
    g.camera.target = g.camera.target.map(|c| c * s);
    g.light.position = g.light.position.map(|c| c * s);
    scene
}

fn base_scene(extra: &[&str]) -> groom::Scene {
    let o: Vec<String> = BASE.iter().chain(extra).map(|s| s.to_string()).collect();
    groom::bake(load::load_default(&o).unwrap()).unwrap()
}

#[test]
fn the_scene_scaled_by_1e_minus_3_and_1e3_renders_finite() {
    let mut failures = Vec::new();
    for s in [1e-3f32, 1e3] {
        for extra in [
            &["transparency.method=depth_peel"][..],
            &["transparency.method=exact", "shading.model=physical"],
            &["transparency.method=weighted_blended", "shading.model=kajiya_kay"],
        ] {
            if let Err(e) = scene_finite(&scaled(base_scene(extra), s), true) {
                failures.push(format!("scale {s} {extra:?}: {e}"));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn zero_length_guides_render_finite() {
    let mut failures = Vec::new();
    for extra in [
        &["shading.model=seed_marschner"][..],
        &["shading.model=physical", "transparency.method=exact"],
        &["shading.model=kajiya_kay", "shading.rate=vertex"],
    ] {
        let mut scene = base_scene(extra);
        let n = scene.guides.control_points as usize;
        for (i, root) in scene.guides.roots.clone().into_iter().enumerate() {
            scene.guides.points[i * n..(i + 1) * n]
                .iter_mut()
                .for_each(|p| *p = root);
        }
        scene.guides.lengths.iter_mut().for_each(|l| *l = 0.0);
        if let Err(e) = scene_finite(&scene, true) {
            failures.push(format!("{extra:?}: {e}"));
        }
        // Half of them zero-length, next to ordinary ones.
        let mut mixed = base_scene(extra);
        for i in (0..mixed.guides.count()).step_by(2) {
            let root = mixed.guides.roots[i];
            mixed.guides.points[i * n..(i + 1) * n]
                .iter_mut()
                .for_each(|p| *p = root);
        }
        if let Err(e) = scene_finite(&mixed, false) {
            failures.push(format!("mixed {extra:?}: {e}"));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
