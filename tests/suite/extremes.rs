//! Numerical extremes: every numeric groom field (read from the schema table, so new fields are covered) rendered at both ends of its range, plus hostile combinations; every EXR value must be finite.

use super::gpu::renderer;
use comb::groom::{self, load, schema};
use comb::render::{Layer, Request};

/// Tiny and cheap: the point is the numbers, not the picture.
const BASE: [&str; 7] = ["outputs.width=32", "outputs.height=24", "guides.count=12", "strands.per_guide=3", "shadows.map_size=32", "transparency.layers=2", "strands.vertices=6"];

fn render_finite(extra: &[String], with_reference: bool) -> Result<(), String> {
    let o: Vec<String> = BASE.iter().map(|s| s.to_string()).chain(extra.iter().cloned()).collect();
    let loaded = load::load_default(&o).map_err(|e| format!("rejected: {e}"))?;
    let scene = groom::bake(loaded).map_err(|e| format!("bake: {e}"))?;
    let mut g = scene.loaded.groom.clone();
    // Sizes beyond the test's budget are clamped (their validation is what the range test checks).
    g.outputs.width = g.outputs.width.min(64);
    g.outputs.height = g.outputs.height.min(48);
    g.shadows.map_size = g.shadows.map_size.min(64);
    let r = renderer();
    let (prepared, _) = r.prepare(&scene).map_err(|e| e.to_string())?;
    let mut layers = vec![Layer::Beauty, Layer::Depth, Layer::Shadow, Layer::Opacity(0)];
    if with_reference {
        layers.push(Layer::Reference);
    }
    let f = r.render(&g, &prepared, &Request { width: g.outputs.width, height: g.outputs.height, layers, floor: false }).map_err(|e| e.to_string())?;
    let (verts, _) = r.read_strands(&prepared).map_err(|e| e.to_string())?;
    if verts.iter().any(|v| !v.position.iter().chain(&v.tangent).all(|x| x.is_finite())) {
        return Err("non-finite strand vertex".into());
    }
    for (layer, pixels) in &f.layers {
        let bad = pixels.iter().filter(|v| !v.is_finite()).count();
        if bad > 0 {
            return Err(format!("{}: {bad} non-finite values", layer.name()));
        }
    }
    let parts = comb::cli::exr_parts(&f);
    comb::export::exr::encode(&parts).map_err(|e| e.to_string())?;
    Ok(())
}

#[test]
fn every_numeric_field_at_both_ends_of_its_range_renders_finite() {
    let mut failures = Vec::new();
    let mut count = 0;
    for f in schema::fields() {
        let (Some((lo, hi)), Some(get)) = (f.range, f.get) else { continue };
        if f.path == "guides.seed" {
            continue; // any seed is a valid seed; covered by placement property tests
        }
        let n = get(&schema::Groom::default()).len();
        for end in [lo, hi] {
            let v = if n == 1 { format!("{end}") } else { format!("({})", vec![format!("{end}"); n].join(",")) };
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
    assert!(failures.is_empty(), "{} of {count} extremes failed:\n{}", failures.len(), failures.join("\n"));
}

#[test]
fn hostile_combinations_render_finite() {
    let cases: &[&[&str]] = &[
        &["strands.radius=0", "strands.opacity=1"],
        &["strands.noise_amplitude=1", "strands.max_length=2"],
        &["strands.vertices=2"],
        &["strands.vertices=64"],
        &["strands.per_guide=0"],
        &["strands.per_guide=64"],
        &["shading.alpha_r=5", "shading.beta_r=0", "shading.model=seed_marschner"],
        &["shading.alpha_r=10", "shading.beta_r=30", "shading.model=seed_marschner"],
        &["shading.model=physical", "shading.beta_m=0.01", "shading.beta_n=0.01"],
        &["camera.distance=0.0001", "camera.near=0.000001"],
        &["camera.distance=1000000", "camera.far=10000000"],
        // The light along the strands (straight up through the pole) and the view along them.
        &["light.position=(0,10000,0)", "strands.noise_amplitude=0", "shading.model=kajiya_kay"],
        &["camera.pitch=89.9", "strands.noise_amplitude=0", "shading.model=physical"],
        &["light.position=(0,0,0)"],
        &["transparency.method=weighted_blended", "strands.opacity=1"],
        &["transparency.method=alpha_blend", "strands.opacity=0"],
        &["shadows.intensity=50", "shadows.layer_size=0.00001", "shadows.layers=8"],
        &["shadows.layer_size=1", "shadows.layers=1"],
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
