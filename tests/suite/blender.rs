//! Round trips through real Blender 5 (the `bpy` module in .venv-blender, background mode): comb's USD export imported by Blender's USD importer, and a groom made in Blender (its bundled hair node groups, its USD and glTF exporters) imported and rendered by comb.
//!
//! tools/setup.sh installs Blender; with COMB_SKIP_BLENDER=1 (a quick local setup) these tests say so and pass,
//! otherwise a missing Blender is a failure. CI always installs it.

use super::{comb, repo, stderr, write};
use comb::groom;
use glam::Vec3;
use serde_json::Value;
use std::path::{Path, PathBuf};

/// Blender's Python, or None when the setup skipped Blender on purpose.
pub fn blender() -> Option<PathBuf> {
    if std::env::var("COMB_SKIP_BLENDER").as_deref() == Ok("1") {
        eprintln!("COMB_SKIP_BLENDER=1: Blender round-trip test skipped");
        return None;
    }
    let p = repo().join(".venv-blender/bin/python");
    assert!(
        p.exists(),
        "{} is missing: run tools/setup.sh (README's test command does), or set COMB_SKIP_BLENDER=1",
        p.display()
    );
    Some(p)
}

fn run_script(py: &Path, script: &str, args: &[&std::ffi::OsStr]) -> Value {
    let o = std::process::Command::new(py)
        .arg(repo().join("tools/blender").join(script))
        .args(args)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "{script} failed: {}{}",
        String::from_utf8_lossy(&o.stdout),
        stderr(&o)
    );
    serde_json::from_slice(&o.stdout)
        .unwrap_or_else(|e| panic!("{script} printed no JSON ({e}): {}", String::from_utf8_lossy(&o.stdout)))
}

fn vec3s(v: &Value) -> Vec<Vec3> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|p| {
            Vec3::new(
                p[0].as_f64().unwrap() as f32,
                p[1].as_f64().unwrap() as f32,
                p[2].as_f64().unwrap() as f32,
            )
        })
        .collect()
}

fn floats(v: &Value) -> Vec<f32> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap() as f32)
        .collect()
}

/// The size of a point set (its bounding box diagonal).
fn size(points: &[Vec3]) -> f32 {
    let (lo, hi) = points
        .iter()
        .fold((Vec3::splat(f32::MAX), Vec3::splat(f32::MIN)), |(lo, hi), p| {
            (lo.min(*p), hi.max(*p))
        });
    (hi - lo).length()
}

#[test]
fn comb_usd_export_imports_into_blender() {
    let Some(py) = blender() else { return };
    let dir = tempfile::tempdir().unwrap();
    let overrides = ["guides.count=30", "strands.per_guide=3", "strands.vertices=6"];
    let scene = groom::bake(groom::load::load_default(&overrides.map(String::from)).unwrap()).unwrap();
    for (flag, curves) in [
        (None, comb::export::curves::guide_curves(&scene)),
        (Some("--strands"), comb::export::curves::strand_curves(&scene)),
    ] {
        let out = dir.path().join("comb.usda");
        let mut args = vec!["export-usd", "-o", out.to_str().unwrap()];
        for o in &overrides {
            args.extend(["--set", o]);
        }
        args.extend(flag);
        let o = comb(&args);
        assert!(o.status.success(), "{}", stderr(&o));
        let got = run_script(&py, "read_usd_curves.py", &[out.as_os_str()]);
        let obj = &got["objects"][0];
        assert_eq!(
            got["objects"].as_array().unwrap().len(),
            1,
            "{flag:?}: one curves object"
        );
        assert_eq!(
            obj["curve_count"].as_u64().unwrap() as usize,
            curves.vertex_counts.len(),
            "{flag:?}: curve count"
        );
        assert_eq!(
            obj["point_count"].as_u64().unwrap() as usize,
            curves.points.len(),
            "{flag:?}: point count"
        );
        let (points, radii) = (vec3s(&obj["positions"]), floats(&obj["radii"]));
        let tol = 1e-5 * size(&curves.points);
        for (i, (a, b)) in points.iter().zip(&curves.points).enumerate() {
            assert!(
                (*a - *b).length() <= tol,
                "{flag:?} point {i}: Blender {a} comb {b} (tolerance {tol})"
            );
        }
        for (i, (r, w)) in radii.iter().zip(&curves.widths).enumerate() {
            assert!(
                (r - w / 2.0).abs() <= 1e-6,
                "{flag:?} radius {i}: Blender {r}, comb width {w}"
            );
        }
    }
}

#[test]
fn a_blender_groom_imports_and_renders_in_comb() {
    let Some(py) = blender() else { return };
    let dir = tempfile::tempdir().unwrap();
    // A small groom: few guides and children keep Blender and comb quick.
    let summary = run_script(
        &py,
        "make_groom.py",
        &[
            "--out-dir".as_ref(),
            dir.path().as_os_str(),
            "--guides".as_ref(),
            "12".as_ref(),
            "--children".as_ref(),
            "150".as_ref(),
        ],
    );
    let expected: Value = serde_json::from_slice(&std::fs::read(dir.path().join("expected.json")).unwrap()).unwrap();
    let obj = &expected["objects"][0];
    let per_curve = obj["points_per_curve"].as_array().unwrap();
    let n = per_curve[0].as_u64().unwrap() as u32;
    assert!(
        per_curve.iter().all(|c| c.as_u64() == Some(n as u64)),
        "Blender's curves share one point count"
    );
    let text = format!(
        "(\n    version: 1,\n    scalp: (mesh: \"head.glb\", hair_map: None),\n    guides: (source: Some(\"groom.usdc\"), control_points: {n}),\n    strands: (per_guide: 2, vertices: {n}, spread: 0.01),\n    camera: (yaw: 30.0, distance: 5.0),\n    outputs: (width: 128, height: 96),\n)\n"
    );
    let ron = write(dir.path(), "blender.ron", &text);
    let scene = groom::open(Some(&ron), &[]).and_then(groom::scene).unwrap();
    let want = vec3s(&obj["positions"]);
    assert_eq!(
        scene.guides.count(),
        obj["curve_count"].as_u64().unwrap() as usize,
        "curve count ({summary})"
    );
    assert_eq!(scene.guides.points.len(), want.len(), "point count");
    let tol = 1e-5 * size(&want);
    for (i, (a, b)) in scene.guides.points.iter().zip(&want).enumerate() {
        assert!(
            (*a - *b).length() <= tol,
            "point {i}: comb {a} Blender {b} (tolerance {tol})"
        );
    }
    let radii = floats(&obj["radii"]);
    for i in 0..scene.guides.count() {
        let r = radii[i * n as usize];
        assert!(
            (scene.guides.radius[i] - r).abs() <= 1e-6 * r.max(1e-3),
            "root radius {i}: comb {} Blender {r}",
            scene.guides.radius[i]
        );
    }
    let report = scene.import.as_ref().unwrap();
    assert_eq!(report.far, 0, "Blender's roots sit on its head mesh: {report:?}");
    let g = ron.to_str().unwrap();
    let (exr, usd) = (dir.path().join("b.exr"), dir.path().join("b.usda"));
    for args in [
        vec!["check", g],
        vec!["render", g, "-o", exr.to_str().unwrap()],
        vec!["export-usd", g, "-o", usd.to_str().unwrap(), "--scene"],
    ] {
        let o = comb(&args);
        assert!(o.status.success(), "{args:?}: {}", stderr(&o));
    }
    assert!(std::fs::metadata(&exr).unwrap().len() > 0);
}

#[test]
fn blender_opens_comb_exr_as_a_multilayer_image_with_every_layer() {
    let Some(py) = blender() else { return };
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("layers.exr");
    // Light-space parts no larger than the image (Blender 5 overruns its buffer on a larger part: comb warns).
    let o = comb(&[
        "render",
        "-o",
        out.to_str().unwrap(),
        "--width",
        "96",
        "--height",
        "64",
        "--set",
        "guides.count=60",
        "--set",
        "shadows.map_size=64",
        "--layers",
        "beauty,alpha,depth,peel.0,peel.1,opacity.0,shadow,exact,crypto_guide",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!stderr(&o).contains("Blender 5 cannot"), "{}", stderr(&o));
    let big = comb(&[
        "render",
        "-o",
        dir.path().join("big.exr").to_str().unwrap(),
        "--width",
        "96",
        "--height",
        "64",
        "--set",
        "guides.count=20",
        "--set",
        "shadows.map_size=128",
        "--layers",
        "beauty,opacity.0",
    ]);
    assert!(
        big.status.success() && stderr(&big).contains("Blender 5 cannot"),
        "{}",
        stderr(&big)
    );
    let got = run_script(
        &py,
        "read_exr_layers.py",
        &[
            out.as_os_str(),
            "peel".as_ref(),
            "opacity".as_ref(),
            "crypto_guide".as_ref(),
        ],
    );
    assert_eq!(got["type"], "MULTILAYER", "{got}");
    // Blender reads `beauty.R` as pass `beauty`, `peel.0.R` as layer `peel`, pass `0` (OpenEXR's layer.pass.channel).
    let passes = |v: &Value| {
        v.as_array()
            .unwrap_or_else(|| panic!("{got}"))
            .iter()
            .map(|p| p.as_str().unwrap().to_string())
            .collect::<Vec<_>>()
    };
    let default = passes(&got["default"]);
    for pass in ["beauty", "alpha", "depth", "shadow", "exact"] {
        assert!(default.contains(&pass.to_string()), "{pass} missing from {default:?}");
    }
    assert_eq!(passes(&got["layers"]["peel"]), ["0", "1"]);
    assert_eq!(passes(&got["layers"]["opacity"]), ["0"]);
    assert!(
        passes(&got["layers"]["crypto_guide"])
            .iter()
            .all(|p| p.starts_with("crypto_guide")),
        "{got}"
    );
}

/// The beauty part of a comb EXR as interleaved RGBA.
fn beauty(path: &Path) -> (u32, u32, Vec<[f32; 4]>) {
    let (w, h, parts) = comb::export::exr::read_parts(path).unwrap();
    let part = parts.iter().find(|p| p.name == "beauty").expect("a beauty part");
    let ch = |c: &str| {
        &part
            .channels
            .iter()
            .find(|(n, _)| n.ends_with(&format!(".{c}")))
            .unwrap()
            .1
    };
    let (r, g, b, a) = (ch("R"), ch("G"), ch("B"), ch("A"));
    (w, h, (0..r.len()).map(|i| [r[i], g[i], b[i], a[i]]).collect())
}

#[test]
fn the_scalp_takes_its_gltf_material_and_cycles_the_same() {
    let Some(py) = blender() else { return };
    let dir = tempfile::tempdir().unwrap();
    let glb = dir.path().join("scalp.glb");
    let made = run_script(&py, "make_textured_scalp.py", &[glb.as_os_str()]);
    let srgb = |v: &Value| {
        let c = floats(v);
        Vec3::new(c[0], c[1], c[2]).map(|c| comb::twin::color::srgb_to_linear(c / 255.0))
    };
    let (top, bottom) = (srgb(&made["top"]), srgb(&made["bottom"]));
    let factor = Vec3::from_slice(&floats(&made["factor"]));
    // Hair drawn fully transparent: only the scalp (a textured sphere and a cube of constant colour) shows.
    let groom = write(
        dir.path(),
        "t.ron",
        r#"(version: 1, scalp: (mesh: "scalp.glb", hair_map: None), guides: (count: 1),
            strands: (per_guide: 1, opacity: 0.0), shadows: (enabled: false), shading: (model: physical),
            camera: (pitch: 0.0, distance: 7.0, target: (1.25, 0.0, 0.0)), outputs: (width: 160, height: 90))"#,
    );
    let render = |out: &str, extra: &[&str]| {
        let out = dir.path().join(out);
        let mut args = vec!["render", groom.to_str().unwrap(), "-o", out.to_str().unwrap()];
        args.extend(extra.iter().flat_map(|s| ["--set", s]));
        let o = comb(&args);
        assert!(o.status.success(), "{}", stderr(&o));
        beauty(&out)
    };
    let (w, h, material) = render("material.exr", &[]);
    // The same light on a white scalp: the ratio of the two is the material's colour wherever the scalp is lit.
    let (_, _, white) = render("white.exr", &["scalp.use_material=false", "scalp.color=(1, 1, 1)"]);
    let ratio_at = |x: u32, y: u32| {
        let (m, wt) = (material[(y * w + x) as usize], white[(y * w + x) as usize]);
        (wt[1] > 0.02).then(|| Vec3::new(m[0] / wt[0], m[1] / wt[1], m[2] / wt[2]))
    };
    // Where each part lands: the sphere (radius 1 at the origin) left of the centre, the cube at x = 2.5 to the right.
    let (mut upper, mut lower, mut cube) = (vec![], vec![], vec![]);
    for y in 0..h {
        for x in 0..w {
            let Some(r) = ratio_at(x, y) else { continue };
            if x > w / 2 + 10 {
                cube.push(r);
            } else if y + 4 < h / 2 {
                upper.push(r);
            } else if y > h / 2 + 4 {
                lower.push(r);
            }
        }
    }
    let mean = |v: &[Vec3]| v.iter().copied().sum::<Vec3>() / v.len().max(1) as f32;
    for (name, got, want, n) in [
        (
            "the sphere's upper half (the texture's top, glTF v < 0.5)",
            mean(&upper),
            top,
            upper.len(),
        ),
        ("the sphere's lower half", mean(&lower), bottom, lower.len()),
        ("the cube (baseColorFactor)", mean(&cube), factor, cube.len()),
    ] {
        assert!(n > 20, "{name}: only {n} lit pixels");
        assert!(
            (got - want).abs().max_element() < 0.03,
            "{name}: colour {got} (mean of {n} pixels), material {want}"
        );
    }
    // Cycles gets the same material: its direct light on this diffuse scene within 5 % of comb's mean luminance.
    let o = cycles_direct(&groom, &dir.path().join("cycles.exr"), &["--compare"]);
    let text = String::from_utf8_lossy(&o.stdout).into_owned();
    let ratio: f64 = text
        .split("mean luminance ratio ")
        .nth(1)
        .and_then(|s| s.split_whitespace().next())
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| panic!("no luminance ratio in {text}"));
    eprintln!("textured scalp against Cycles: mean luminance ratio {ratio}");
    assert!(
        (0.95..=1.05).contains(&ratio),
        "comb / Cycles mean luminance {ratio}:\n{text}"
    );
}

/// `comb ground-truth cycles GROOM -o OUT --level direct --samples 16` and `extra`, which must succeed.
fn cycles_direct(groom: &Path, out: &Path, extra: &[&str]) -> std::process::Output {
    let mut args = vec![
        "ground-truth",
        "cycles",
        groom.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--level",
        "direct",
        "--samples",
        "16",
    ];
    args.extend_from_slice(extra);
    let o = comb(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    o
}

/// Mean luminance of the lit pixels (luminance > 0.002) in each quadrant around the image's centre: upper left, upper
/// right, lower left, lower right.
fn quadrant_luminance(w: u32, h: u32, rgba: &[[f32; 4]]) -> [f64; 4] {
    let mut sum = [0f64; 4];
    let mut n = [0u32; 4];
    for y in 0..h {
        for x in 0..w {
            let p = rgba[(y * w + x) as usize];
            let l = 0.2126 * p[0] as f64 + 0.7152 * p[1] as f64 + 0.0722 * p[2] as f64;
            if l > 0.002 && x != w / 2 && y != h / 2 {
                let q = usize::from(x > w / 2) + 2 * usize::from(y > h / 2);
                sum[q] += l;
                n[q] += 1;
            }
        }
    }
    std::array::from_fn(|q| {
        assert!(n[q] > 50, "quadrant {q}: only {} lit pixels", n[q]);
        sum[q] / n[q] as f64
    })
}

#[test]
fn the_scalp_takes_its_normal_texture_and_cycles_the_same() {
    let Some(py) = blender() else { return };
    let dir = tempfile::tempdir().unwrap();
    // The same sphere with and without a normal map that tilts its normals one way on the texture's left half (u < 0.5)
    // and the other way on its right half (tangent-space x and y both, so a wrong tangent or bitangent sign shows); the
    // camera looks at the UV seam (glTF +Z), so the image's left and right halves take opposite tilts.
    run_script(
        &py,
        "make_textured_scalp.py",
        &[dir.path().join("mapped.glb").as_os_str(), "--normal-map".as_ref()],
    );
    run_script(
        &py,
        "make_textured_scalp.py",
        &[dir.path().join("plain.glb").as_os_str()],
    );
    let groom = |mesh: &str| {
        write(
            dir.path(),
            &format!("{mesh}.ron"),
            &format!(
                r#"(version: 1, scalp: (mesh: "{mesh}.glb", hair_map: None), guides: (count: 1),
                strands: (per_guide: 1, opacity: 0.0), shadows: (enabled: false), shading: (model: physical),
                light: (position: (2.0, 3.0, 4.0)),
                camera: (pitch: 0.0, distance: 4.0, target: (0.0, 0.0, 0.0)), outputs: (width: 128, height: 96))"#
            ),
        )
    };
    let (mapped, plain) = (groom("mapped"), groom("plain"));
    let render = |g: &Path, out: &str| {
        let out = dir.path().join(out);
        let o = comb(&["render", g.to_str().unwrap(), "-o", out.to_str().unwrap()]);
        assert!(o.status.success(), "{}", stderr(&o));
        let (w, h, rgba) = beauty(&out);
        quadrant_luminance(w, h, &rgba)
    };
    let (with_map, without) = (render(&mapped, "mapped.exr"), render(&plain, "plain.exr"));
    let changed = (0..4)
        .map(|q| (with_map[q] / without[q] - 1.0).abs())
        .fold(0.0, f64::max);
    assert!(
        changed > 0.1,
        "the normal map changes no quadrant by 10 %: {with_map:?} against {without:?}"
    );
    // Cycles reads the same normal texture through its own tangents (MikkTSpace on the same UVs). The map's effect,
    // each quadrant's luminance with the map over without it, is compared: the textured sphere itself differs from
    // Cycles by up to 20 % in its lower quadrants with or without a normal map (the base texture's colour band at the
    // equator), which is not what this test is about.
    let cycles = |g: &Path, out: &str| {
        let gt = dir.path().join(out);
        cycles_direct(g, &gt, &[]);
        let (w, h, rgba) = beauty(&gt);
        quadrant_luminance(w, h, &rgba)
    };
    let (cycles_map, cycles_plain) = (cycles(&mapped, "cycles_mapped.exr"), cycles(&plain, "cycles_plain.exr"));
    let effect = |a: [f64; 4], b: [f64; 4]| std::array::from_fn::<f64, 4, _>(|q| a[q] / b[q]);
    let (ours, theirs) = (effect(with_map, without), effect(cycles_map, cycles_plain));
    eprintln!("normal map's effect per quadrant (with / without): comb {ours:?}, Cycles {theirs:?}");
    assert!(
        theirs.iter().any(|e| (e - 1.0).abs() > 0.1),
        "Cycles' sphere did not change with its normal map: {theirs:?}"
    );
    // Measured within 1 % in three quadrants and 6.7 % in the upper left, where comb's per-vertex tangents and Cycles'
    // MikkTSpace differ most (normals up to 0.1 apart near the silhouette); the effects themselves run from 0.9 to 2.0.
    for q in 0..4 {
        let ratio = ours[q] / theirs[q];
        assert!(
            (0.9..=1.1).contains(&ratio),
            "quadrant {q}: the normal map's effect in comb over Cycles' {ratio:.3} (comb {ours:?}, Cycles {theirs:?})"
        );
    }
}
