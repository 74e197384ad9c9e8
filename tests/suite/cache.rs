//! The simulation cache in USD's crate format (issue 31, item 4): simulated frames written as `.usdc` and read back
//! frame by frame exactly; Pixar's usd-core (.venv) opening it with the same points, and comb reading the crate file
//! Pixar writes from it; truncated, corrupted and foreign caches refused with the reason (never a panic); and
//! `comb simulate -o sim.usdc` feeding `comb render --frames` the same pixels as simulating.

use comb::groom::{self, load, Scene};
use comb::sim::{self, cache, run::Simulation};
use glam::Vec3;
use std::path::Path;

fn scene(overrides: &[&str]) -> Scene {
    let mut o: Vec<String> = vec![
        "guides.count=30".into(),
        "guides.control_points=16".into(),
        "dynamics.enabled=true".into(),
        r#"animation.keys=[(path: "scalp.rotate", frame: 1, value: (0, 0, 0)), (path: "scalp.rotate", frame: 8, value: (0, 90, 0))]"#.into(),
    ];
    o.extend(overrides.iter().map(|s| s.to_string()));
    groom::bake(load::load_default(&o).unwrap()).unwrap()
}

fn python() -> std::path::PathBuf {
    let p = super::repo().join(".venv/bin/python");
    assert!(
        p.exists(),
        "{} is missing: run tools/setup.sh (README's test command does)",
        p.display()
    );
    p
}

/// Run a Python snippet in .venv with `args`; its stdout as JSON.
fn pxr(script: &str, args: &[&Path]) -> serde_json::Value {
    let o = std::process::Command::new(python())
        .arg("-c")
        .arg(script)
        .args(args)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "usd-core: {}{}",
        String::from_utf8_lossy(&o.stdout),
        super::stderr(&o)
    );
    serde_json::from_slice(&o.stdout)
        .unwrap_or_else(|e| panic!("no JSON ({e}): {}", String::from_utf8_lossy(&o.stdout)))
}

#[test]
fn a_usdc_cache_reads_back_every_frame_exactly_and_only_that_frame() {
    let s = scene(&[]);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("sim.usdc");
    let report = sim::simulate_to_cache(&s, 3, 9, None, &path).unwrap();
    assert_eq!(report.frames, 7);
    let bytes = std::fs::read(&path).unwrap();
    assert_eq!(&bytes[..8], b"PXR-USDC");
    assert_eq!(&bytes[8..11], &[0, 8, 0], "crate version 0.8.0");
    let c = cache::Cache::open(&path).unwrap();
    assert_eq!(c.format, cache::Format::Usdc);
    assert_eq!((c.first, c.last(), c.points), (3, 9, s.guides.points.len()));
    assert_eq!(
        c.shape,
        Some(cache::Shape {
            guides: 30,
            points_per_guide: 16
        })
    );
    let mut direct = Simulation::new(&s, &s.loaded.groom, None).unwrap();
    for f in [9, 3, 5] {
        assert_eq!(c.frame(f).unwrap(), direct.advance_to(None, f).unwrap(), "frame {f}");
    }
    assert_eq!(
        c.frame(100).unwrap(),
        c.frame(9).unwrap(),
        "past the end: the last frame"
    );
    assert_eq!(
        c.frame(0).unwrap(),
        c.frame(3).unwrap(),
        "before the start: the first frame"
    );
    // One frame is one seek: the file is the frames' points (12 bytes each, each behind its 8-byte count) and a
    // structure that does not grow with them.
    let points = (7 * s.guides.points.len() * 12) as u64;
    let len = bytes.len() as u64;
    assert!(
        len > points && len < points + 7 * 16 + 4096,
        "{len} bytes for {points} bytes of points"
    );
    // The USDA cache of the same frames reads the same points.
    let text = dir.path().join("sim.usda");
    sim::simulate_to_cache(&s, 3, 9, None, &text).unwrap();
    let t = cache::Cache::open(&text).unwrap();
    assert_eq!(t.format, cache::Format::Usda);
    assert_eq!(t.frame(6).unwrap(), c.frame(6).unwrap());
}

#[test]
fn usd_core_opens_the_usdc_cache_with_the_same_points_and_comb_reads_pixars_crate_file() {
    let s = scene(&["dynamics.fps=30"]);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("sim.usdc");
    sim::simulate_to_cache(&s, 2, 6, None, &path).unwrap();
    let c = cache::Cache::open(&path).unwrap();
    let script = r#"
import json, sys
from pxr import Sdf, Usd, UsdGeom
stage = Usd.Stage.Open(sys.argv[1])
layer = stage.GetRootLayer()
curves = UsdGeom.BasisCurves(stage.GetPrimAtPath('/Groom/Guides'))
pts = curves.GetPointsAttr()
times = pts.GetTimeSamples()
out = {
    'format': layer.GetFileFormat().formatId,
    'default_prim': stage.GetDefaultPrim().GetPath().pathString,
    'xform': stage.GetPrimAtPath('/Groom').GetTypeName(),
    'type': curves.GetTypeAttr().Get(),
    'wrap': curves.GetWrapAttr().Get(),
    'type_uniform': curves.GetTypeAttr().GetVariability() == Sdf.VariabilityUniform,
    'counts': list(curves.GetCurveVertexCountsAttr().Get()),
    'widths': [float(w) for w in curves.GetWidthsAttr().Get()],
    'widths_interp': curves.GetWidthsInterpolation(),
    'times': list(times),
    'start': stage.GetStartTimeCode(), 'end': stage.GetEndTimeCode(),
    'tcps': stage.GetTimeCodesPerSecond(), 'fps': stage.GetFramesPerSecond(),
    'up': UsdGeom.GetStageUpAxis(stage), 'mpu': UsdGeom.GetStageMetersPerUnit(stage),
    'doc': layer.documentation,
    'points': {str(int(t)): [[float(x) for x in p] for p in pts.Get(t)] for t in times},
}
# Pixar's own crate writer from the same layer, for comb's reader.
layer.Export(sys.argv[2])
print(json.dumps(out))
"#;
    let pixar = dir.path().join("pixar.usdc");
    let v = pxr(script, &[&path, &pixar]);
    assert_eq!(v["format"], "usdc");
    assert_eq!(v["default_prim"], "/Groom");
    assert_eq!(v["xform"], "Xform");
    assert_eq!(
        (v["type"].as_str(), v["wrap"].as_str()),
        (Some("linear"), Some("nonperiodic"))
    );
    assert_eq!(v["type_uniform"], true);
    assert_eq!(v["counts"].as_array().unwrap().len(), 30);
    assert!(v["counts"].as_array().unwrap().iter().all(|n| n == 16));
    // Vertex widths, every point its guide's diameter (Blender misreads uniform ones).
    assert_eq!(v["widths_interp"], "vertex");
    assert_eq!(v["widths"].as_array().unwrap().len(), 30 * 16);
    let r = s.guides.radius_of(0, s.loaded.groom.strands.radius);
    assert!((v["widths"][15].as_f64().unwrap() as f32 - 2.0 * r).abs() < 1e-9);
    assert_eq!(v["times"], serde_json::json!([2.0, 3.0, 4.0, 5.0, 6.0]));
    assert_eq!((v["start"].as_f64(), v["end"].as_f64()), (Some(2.0), Some(6.0)));
    assert_eq!((v["tcps"].as_f64(), v["fps"].as_f64()), (Some(30.0), Some(30.0)));
    assert_eq!((v["up"].as_str(), v["mpu"].as_f64()), (Some("Y"), Some(1.0)));
    assert_eq!(v["doc"], "comb simulate: guides at every frame");
    for f in 2..=6u32 {
        let theirs: Vec<Vec3> = v["points"][f.to_string()]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| {
                Vec3::new(
                    p[0].as_f64().unwrap() as f32,
                    p[1].as_f64().unwrap() as f32,
                    p[2].as_f64().unwrap() as f32,
                )
            })
            .collect();
        assert_eq!(theirs, c.frame(f).unwrap(), "frame {f} as usd-core reads it");
    }
    // The crate file Pixar writes (its own layout: compressed ints, deduplicated values) reads the same in comb.
    let p = cache::Cache::open(&pixar).unwrap();
    assert_eq!((p.first, p.last(), p.shape), (2, 6, c.shape));
    for f in 2..=6 {
        assert_eq!(
            p.frame(f).unwrap(),
            c.frame(f).unwrap(),
            "frame {f} of Pixar's crate file"
        );
    }
}

#[test]
fn truncated_corrupt_and_foreign_usdc_caches_are_refused_with_the_reason() {
    let s = scene(&[]);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("sim.usdc");
    sim::simulate_to_cache(&s, 1, 4, None, &path).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    let probe = |name: &str, b: &[u8]| -> Option<String> {
        let p = dir.path().join(name);
        std::fs::write(&p, b).unwrap();
        match cache::Cache::open(&p) {
            Err(e) => Some(e.to_string()),
            Ok(c) => (c.first..=c.last()).find_map(|f| c.frame(f).err().map(|e| e.to_string())),
        }
    };
    // Truncated anywhere: refused (the table of contents is at the end), naming the file.
    for cut in [0, 7, 8, 40, 88, bytes.len() / 2, bytes.len() - 1] {
        let e = probe("cut.usdc", &bytes[..cut]).unwrap_or_else(|| panic!("a file cut at {cut} read"));
        assert!(e.contains("cut.usdc"), "{e}");
    }
    let e = probe("cut.usdc", &bytes[..bytes.len() / 2]).unwrap();
    assert!(e.contains("past the file's end") && e.contains("truncated"), "{e}");
    // The table of contents' offset past the end.
    let mut b = bytes.clone();
    b[16..24].copy_from_slice(&(1u64 << 40).to_le_bytes());
    let e = probe("toc.usdc", &b).unwrap();
    assert!(
        e.contains("table of contents") && e.contains("past the file's end"),
        "{e}"
    );
    // Another crate version.
    let mut b = bytes.clone();
    b[9] = 99;
    assert!(probe("ver.usdc", &b).unwrap().contains("comb reads 0.4.0 to 0.11.0"));
    // Every byte of the structure and of a frame's header overwritten in turn: an error or a cache, never a panic
    // (and a frame read back is always the right length).
    let points = s.guides.points.len();
    for at in (0..bytes.len()).filter(|&i| i < 200 || i + 2048 > bytes.len()) {
        for value in [0x00u8, 0xff, 0x7f] {
            let mut b = bytes.clone();
            b[at] = value;
            let p = dir.path().join("flip.usdc");
            std::fs::write(&p, &b).unwrap();
            if let Ok(c) = cache::Cache::open(&p) {
                if let Ok(frame) = c.frame(c.first) {
                    assert_eq!(frame.len(), c.points, "byte {at} = {value:#x}");
                    assert!(frame.iter().all(|v| v.is_finite()));
                }
            }
        }
    }
    assert_eq!(cache::Cache::open(&path).unwrap().points, points);
    // A cache of another groom: other counts, or the same counts rooted elsewhere. Refused as the groom's error
    // (exit 2 from the command line), naming the field.
    let other = scene(&["guides.count=31"]);
    let moved = scene(&["scalp.hair_map=None"]);
    assert_eq!(moved.guides.points.len(), s.guides.points.len());
    for (what, theirs) in [("counts", &other), ("roots", &moved)] {
        let mut g = theirs.clone();
        g.loaded.groom.dynamics.cache = Some(path.display().to_string());
        let e = sim::open_cache(&g).unwrap_err().to_string();
        assert!(
            e.contains("dynamics.cache") && e.contains("another groom"),
            "{what}: {e}"
        );
    }
    let mut mine = s.clone();
    mine.loaded.groom.dynamics.cache = Some(path.display().to_string());
    assert!(sim::open_cache(&mine).unwrap().is_some());
}

#[test]
fn comb_simulate_writes_usdc_and_render_frames_reads_it_to_the_same_pixels() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let assets = super::repo().join("assets");
    let groom = |cache: &str| {
        format!(
            r#"(
    version: 1,
    scalp: (mesh: "{}", hair_map: None),
    guides: (count: 40, control_points: 12),
    strands: (per_guide: 4, vertices: 12),
    outputs: (width: 96, height: 64),
    dynamics: (enabled: true, cache: {cache}),
    animation: (keys: [
        (path: "scalp.rotate", frame: 1, value: (0, 0, 0)),
        (path: "scalp.rotate", frame: 4, value: (0, 80, 10), interp: smooth),
    ]),
)"#,
            assets.join("sphere.glb").display()
        )
    };
    let s = |p: &Path| p.to_str().unwrap().to_string();
    let simulated = super::write(d, "turn.ron", &groom("None"));
    let run = |args: &[&str]| {
        let o = super::comb(args);
        assert!(o.status.success(), "{args:?}: {}", super::stderr(&o));
        super::stderr(&o)
    };
    run(&[
        "render",
        &s(&simulated),
        "--frames",
        "6",
        "-o",
        &s(&d.join("a.####.exr")),
        "--png",
        &s(&d.join("a.####.png")),
    ]);
    let said = run(&[
        "simulate",
        &s(&simulated),
        "--frames",
        "1-6",
        "-o",
        &s(&d.join("sim.usdc")),
    ]);
    assert!(said.contains("sim.usdc"), "{said}");
    std::fs::create_dir_all(d.join("cached")).unwrap();
    let cached = super::write(&d.join("cached"), "turn.ron", &groom("Some(\"../sim.usdc\")"));
    let log = run(&[
        "render",
        &s(&cached),
        "--frames",
        "6",
        "-o",
        &s(&d.join("c.####.exr")),
        "--png",
        &s(&d.join("c.####.png")),
    ]);
    assert!(
        log.contains("guides simulated for 0 frames and read from the cache for 1"),
        "{log}"
    );
    let a = std::fs::read(d.join("a.0006.png")).unwrap();
    assert_eq!(
        a,
        std::fs::read(d.join("c.0006.png")).unwrap(),
        "frame 6 from the usdc cache"
    );
    // Another extension is refused before anything runs, naming both formats; nothing written.
    let o = super::comb(&[
        "simulate",
        &s(&simulated),
        "--frames",
        "1-2",
        "-o",
        &s(&d.join("sim.abc")),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", super::stderr(&o));
    assert!(
        super::stderr(&o).contains(".usdc") && super::stderr(&o).contains(".usda"),
        "{}",
        super::stderr(&o)
    );
    assert!(!d.join("sim.abc").exists());
    // A cache cut short: exit 2 naming dynamics.cache, no frame written.
    let bytes = std::fs::read(d.join("sim.usdc")).unwrap();
    std::fs::write(d.join("sim.usdc"), &bytes[..bytes.len() / 2]).unwrap();
    let o = super::comb(&["render", &s(&cached), "--frames", "5", "-o", &s(&d.join("e.####.exr"))]);
    assert_eq!(o.status.code(), Some(2), "{}", super::stderr(&o));
    assert!(super::stderr(&o).contains("dynamics.cache"), "{}", super::stderr(&o));
    assert!(!d.join("e.0005.exr").exists());
}

/// Blender 5's USD importer (.venv-blender) on a `.usdc` cache: one Curves object whose Mesh Sequence Cache modifier
/// names the cache and the prim, the scene's range and fps set from the stage, and the samples played: at every frame
/// asked, the evaluated curves hold the cache's points of that frame (Y-up world space, to 1e-5 of the scene) and every
/// point the guide's radius (from the vertex widths).
#[test]
fn blender_plays_the_usdc_cache_through_a_mesh_sequence_cache_modifier() {
    let Some(py) = super::blender::blender() else { return };
    let s = scene(&["guides.count=40"]);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("sim.usdc");
    sim::simulate_to_cache(&s, 1, 12, None, &path).unwrap();
    let c = cache::Cache::open(&path).unwrap();
    let o = std::process::Command::new(&py)
        .arg(super::repo().join("tools/blender/read_usd_cache.py"))
        .arg(&path)
        .arg("1,6,12")
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        super::stderr(&o)
    );
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    eprintln!(
        "Blender {}: objects {}, cache files {}, scene frames {}, fps {}",
        v["blender"], v["objects"], v["cache_files"], v["scene_frames"], v["fps"]
    );
    let objects = v["objects"].as_array().unwrap();
    assert_eq!(objects.len(), 1, "one curves object");
    let modifiers = objects[0]["modifiers"].as_array().unwrap();
    assert!(
        modifiers
            .iter()
            .any(|m| m["type"] == "MESH_SEQUENCE_CACHE" && m["object_path"] == "/Groom/Guides"),
        "{modifiers:?}"
    );
    assert_eq!(v["scene_frames"], serde_json::json!([1, 12]));
    assert_eq!(v["fps"].as_f64(), Some(f64::from(s.loaded.groom.dynamics.fps)));
    let (lo, hi) = s.mesh.bounds();
    let tol = 1e-5 * (hi - lo).length().max(1.0);
    for f in [1u32, 6, 12] {
        let frame = &v["frames"][f.to_string()];
        let theirs: Vec<Vec3> = frame["positions"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| {
                Vec3::new(
                    p[0].as_f64().unwrap() as f32,
                    p[1].as_f64().unwrap() as f32,
                    p[2].as_f64().unwrap() as f32,
                )
            })
            .collect();
        let ours = c.frame(f).unwrap();
        assert_eq!(theirs.len(), ours.len(), "frame {f}: point count");
        let radius = s.guides.radius_of(0, s.loaded.groom.strands.radius);
        let radii = frame["radii"].as_array().expect("a radius attribute");
        assert!(
            radii.iter().all(|x| (x.as_f64().unwrap() as f32 - radius).abs() < 1e-7),
            "frame {f}: every radius {radius}"
        );
        let worst = theirs
            .iter()
            .zip(&ours)
            .map(|(a, b)| (*a - *b).length())
            .fold(0.0f32, f32::max);
        assert!(
            worst <= tol,
            "frame {f}: Blender's points differ from the cache's by {worst} (tolerance {tol})"
        );
    }
    assert_ne!(c.frame(1).unwrap(), c.frame(12).unwrap(), "the guides moved");
}
