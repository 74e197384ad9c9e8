//! Alembic in and out: Blender 5's own exporter read by comb and comb's `export-abc` read by Blender's importer (both through tools/blender/alembic_curves.py), and hostile `.abc` files (truncated, counts past the end, a cycle of group offsets, a FIFO, mutated bytes) refused with exit 2 and nothing written.

use super::blender::blender;
use super::{comb, repo, stderr, write};
use comb::export::abc::{self, ArchiveInfo, CurveKind};
use comb::export::usd::Curves;
use comb::groom::import::{alembic, Basis, Wrap};
use comb::groom::{self, load};
use glam::{Vec2, Vec3};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// What tools/blender/alembic_curves.py prints for `mode` (export or import) and `file`.
fn blender_json(py: &Path, mode: &str, file: &Path) -> Value {
    let script = repo().join("tools/blender/alembic_curves.py");
    let o = std::process::Command::new(py)
        .arg(script)
        .arg(mode)
        .arg(file)
        .output()
        .unwrap();
    assert!(o.status.success(), "alembic_curves.py {mode} failed: {}", stderr(&o));
    serde_json::from_slice(&o.stdout).expect("alembic_curves.py prints JSON")
}

/// A JSON list of [x, y, z] as points.
fn points(v: &Value) -> Vec<Vec3> {
    let xyz: Vec<[f32; 3]> = serde_json::from_value(v.clone()).unwrap();
    xyz.into_iter().map(Vec3::from).collect()
}

/// 1e-5 of the diagonal of the points' bounding box: how far a point may move in a round trip.
fn tolerance(p: &[Vec3]) -> f32 {
    let lo = p.iter().copied().reduce(Vec3::min).unwrap_or_default();
    let hi = p.iter().copied().reduce(Vec3::max).unwrap_or_default();
    1e-5 * lo.distance(hi)
}

fn options() -> alembic::Options {
    alembic::Options {
        object: None,
        scale: 1.0,
        strict: true,
        time: None,
    }
}

#[test]
fn blender_alembic_export_reads_in_comb() {
    let Some(py) = blender() else { return };
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("blender.abc");
    let made = blender_json(&py, "export", &file);
    let objects = made["objects"].as_array().unwrap();
    let raw = alembic::read(&std::fs::read(&file).unwrap(), "blender.abc", &options()).unwrap();
    assert_eq!(raw.len(), objects.len(), "one RawCurves per Blender object");
    for obj in objects {
        let name = obj["name"].as_str().unwrap();
        let r = raw
            .iter()
            .find(|r| r.name == format!("blender.abc:/{name}/{name}"))
            .unwrap_or_else(|| {
                panic!(
                    "no curves read for {name}: {:?}",
                    raw.iter().map(|r| &r.name).collect::<Vec<_>>()
                )
            });
        let scale = if name == "HairB" { 1.5f32 } else { 1.0 };
        // Blender writes its Catmull-Rom hair as type linear (basis catmullrom): read as linear, every point kept.
        assert_eq!((r.basis, r.wrap), (Basis::Linear, Wrap::Nonperiodic), "{name}");
        let counts: Vec<u32> = obj["points_per_curve"]
            .as_array()
            .unwrap()
            .iter()
            .map(|c| c.as_u64().unwrap() as u32)
            .collect();
        assert_eq!(r.counts, counts, "{name}: curve and point counts");
        let want = points(&obj["positions"]);
        let tol = tolerance(&want);
        for (i, (a, b)) in r.points.iter().zip(&want).enumerate() {
            assert!(
                (*a - *b).length() <= tol,
                "{name} point {i}: comb {a} Blender {b} (tolerance {tol})"
            );
        }
        // Widths are Blender's radii doubled; comb's root radius carries the object's uniform scale.
        let radii: Vec<f32> = serde_json::from_value(obj["radii"].clone()).unwrap();
        let mut first = 0usize;
        for (c, &n) in counts.iter().enumerate() {
            let want = radii[first] * scale;
            assert!(
                (r.radius[c] - want).abs() <= 1e-6 * want,
                "{name} curve {c} radius: comb {} Blender {want}",
                r.radius[c]
            );
            first += n as usize;
        }
    }
    // Through a groom: `comb check` reads the file as guides.source (resampled, bound to the unit sphere).
    let g = groom_reading(dir.path(), &file, "control_points: 9");
    let o = comb(&["check", g.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let (curves, points) = objects.iter().fold((0, 0), |(c, p), o| {
        (
            c + o["curve_count"].as_u64().unwrap(),
            p + o["point_count"].as_u64().unwrap(),
        )
    });
    let said = format!("{curves} curves, {points} points; {curves} guides");
    assert!(stderr(&o).contains(&said), "expected {said:?}: {}", stderr(&o));
}

#[test]
fn blender_animated_alembic_reads_the_sample_nearest_guides_time() {
    let Some(py) = blender() else { return };
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("moving.abc");
    // One hair object over frames 1-4: its points moved by a geometry nodes modifier, its location keyed.
    let made = blender_json(&py, "animate", &file);
    let fps = made["fps"].as_f64().unwrap();
    let bytes = std::fs::read(&file).unwrap();
    let frames = made["frames"].as_array().unwrap();
    assert_eq!(frames.len(), 4);
    let at = |time: Option<f64>| {
        let r = alembic::read(&bytes, "moving.abc", &alembic::Options { time, ..options() }).unwrap();
        assert_eq!(r.len(), 1, "one ICurves object");
        r[0].points.clone()
    };
    let close = |got: &[Vec3], want: &[Vec3], what: &str| {
        let tol = tolerance(want);
        assert_eq!(got.len(), want.len(), "{what}: point count");
        for (i, (a, b)) in got.iter().zip(want).enumerate() {
            assert!(
                (*a - *b).length() <= tol,
                "{what} point {i}: comb {a} Blender {b} (tolerance {tol})"
            );
        }
    };
    let mut previous: Option<Vec<Vec3>> = None;
    for frame in frames {
        let f = frame["frame"].as_f64().unwrap();
        let want = points(&frame["objects"][0]["positions"]);
        // Blender writes frame f at time f / fps (a uniform sampling: start 1 / fps, step 1 / fps); a time between two
        // frames reads the nearer one.
        for t in [f, f - 0.3, f + 0.3] {
            close(&at(Some(t / fps)), &want, &format!("frame {f} at time {t} / fps"));
        }
        if let Some(p) = &previous {
            assert!(
                p.iter().zip(&want).any(|(a, b)| a.distance(*b) > 0.01),
                "frame {f} moved"
            );
        }
        previous = Some(want);
    }
    let first = points(&frames[0]["objects"][0]["positions"]);
    let last = points(&frames[3]["objects"][0]["positions"]);
    // Without a time the first sample; before the first sample the first, after the last the last.
    close(&at(None), &first, "no time");
    close(&at(Some(-100.0)), &first, "before the first sample");
    close(&at(Some(100.0)), &last, "after the last sample");
    // Through a groom: guides.time (seconds for Alembic) picks frame 3, the curves kept as they are.
    let g = groom_reading(dir.path(), &file, "control_points: 6");
    let time = format!("guides.time={}", 3.0 / fps);
    let s = groom::open(Some(&g), &[time, "strands.per_guide=0".into()])
        .and_then(groom::scene)
        .unwrap();
    close(
        &s.guides.points,
        &points(&frames[2]["objects"][0]["positions"]),
        "guides.time = 3 / fps",
    );
    // guides.time that is no number is a located error.
    let o = comb(&["check", g.to_str().unwrap(), "--set", "guides.time=soon"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("guides.time"), "{}", stderr(&o));
    // Hostile headers on Blender's own file: P's header (an array of float32 x 3 with a time sampling index, one-byte
    // sizes: ... samples, time sampling, name length 1, "P") claiming samples its group does not store, or a time
    // sampling the archive does not have: exit 2 naming the property, nothing written.
    let at = bytes
        .windows(4)
        .position(|w| w == [4, 1, 1, b'P'])
        .expect("P's header: 4 samples on time sampling 1");
    for (offset, value, says) in [
        (
            0,
            9u8,
            ".geom/P sample 8: stored sample 8 is not in its group (4 stored)",
        ),
        (1, 7, "time sampling 7 is not one of the archive's 2"),
    ] {
        let mut bad = bytes.clone();
        bad[at + offset] = value;
        let file = write_bytes(dir.path(), "bad.abc", &bad);
        let g = groom_reading(dir.path(), &file, "control_points: 6");
        let out = dir.path().join("bad.guides");
        let o = comb(&[
            "bake",
            g.to_str().unwrap(),
            "--set",
            "guides.time=100",
            "-o",
            out.to_str().unwrap(),
        ]);
        assert_eq!(o.status.code(), Some(2), "{says}: {}", stderr(&o));
        assert!(stderr(&o).contains(says), "expected {says:?}: {}", stderr(&o));
        assert!(!out.exists(), "nothing written");
    }
}

fn write_bytes(dir: &Path, name: &str, bytes: &[u8]) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, bytes).unwrap();
    p
}

#[test]
fn comb_abc_export_imports_into_blender() {
    let Some(py) = blender() else { return };
    let dir = tempfile::tempdir().unwrap();
    let overrides = ["guides.count=30", "strands.per_guide=3", "strands.vertices=6"];
    let scene = groom::bake(load::load_default(&overrides.map(String::from)).unwrap()).unwrap();
    for (flag, curves, kind) in [
        (None, comb::export::curves::guide_curves(&scene), "CATMULL_ROM"),
        (Some("--strands"), comb::export::curves::strand_curves(&scene), "POLY"),
    ] {
        let out = dir.path().join("comb.abc");
        let sets = overrides.iter().flat_map(|o| ["--set", o]);
        let args: Vec<&str> = ["export-abc", "-o", out.to_str().unwrap()]
            .into_iter()
            .chain(sets)
            .chain(flag)
            .collect();
        let o = comb(&args);
        assert!(o.status.success(), "export-abc {flag:?}: {}", stderr(&o));
        let got = blender_json(&py, "import", &out);
        let objects = got["objects"].as_array().unwrap();
        assert_eq!(objects.len(), 1, "{flag:?}: one curves object");
        let obj = &objects[0];
        let shape = |c: &Value, p: &Value, t: &Value| (c.clone(), p.clone(), t.clone());
        assert_eq!(
            shape(&obj["curve_count"], &obj["point_count"], &obj["curve_type"]),
            shape(
                &curves.vertex_counts.len().into(),
                &curves.points.len().into(),
                &serde_json::json!([kind])
            ),
            "{flag:?}: curve count, point count, curve type"
        );
        let radii: Vec<f32> = serde_json::from_value(obj["radii"].clone()).unwrap();
        let tol = tolerance(&curves.points);
        let blender = points(&obj["positions"]).into_iter().zip(radii);
        for (i, ((p, r), (q, w))) in blender.zip(curves.points.iter().zip(&curves.widths)).enumerate() {
            assert!(
                p.distance(*q) <= tol,
                "{flag:?} point {i}: Blender {p} comb {q} (tolerance {tol})"
            );
            assert!(
                (r - w / 2.0).abs() <= 1e-6,
                "{flag:?} radius {i}: Blender {r}, comb width {w}"
            );
        }
    }
}

/// A groom on the bundled unit sphere importing `source`, with `guides` fields.
fn groom_reading(dir: &Path, source: &Path, guides: &str) -> PathBuf {
    let text = format!(
        "(\n    version: 1,\n    scalp: (mesh: \"{}\", hair_map: None),\n    guides: (source: Some(\"{}\"), {guides}),\n    strands: (per_guide: 2, vertices: 8),\n)\n",
        repo().join("assets/sphere.glb").display(),
        source.display()
    );
    write(dir, "abc.ron", &text)
}

/// Curves rooted on the unit sphere, `n` vertices each, with every attribute comb exports.
fn sphere_curves(count: usize, n: usize) -> Curves {
    let mut c = Curves::default();
    for i in 0..count {
        let a = i as f32 * 2.399_963;
        let y = 1.0 - 2.0 * (i as f32 + 0.5) / count as f32;
        let r = (1.0 - y * y).sqrt();
        let normal = Vec3::new(r * a.cos(), y, r * a.sin());
        c.vertex_counts.push(n as u32);
        c.points.extend((0..n).map(|k| normal * (1.0 + 0.04 * k as f32)));
        c.widths.extend((0..n).map(|k| 0.002 * (1.0 - k as f32 / n as f32)));
        c.colors.push(Vec3::new(0.3, 0.2, 0.1));
        c.root_uvs.push(Vec2::new(0.5, 0.5));
        c.guide.push(i % 2 == 0);
        c.group.push((i % 3) as u32);
    }
    c
}

fn good_file() -> Vec<u8> {
    abc::to_abc(
        &sphere_curves(12, 6),
        &ArchiveInfo {
            object_name: "guides".into(),
            kind: CurveKind::CatmullRom,
            description: "hostile test".into(),
        },
    )
}

fn u64_at(b: &[u8], at: u64) -> u64 {
    u64::from_le_bytes(b[at as usize..at as usize + 8].try_into().unwrap())
}

/// The child references of the group at `at`.
fn children(b: &[u8], at: u64) -> Vec<u64> {
    (0..u64_at(b, at)).map(|i| u64_at(b, at + 8 + 8 * i)).collect()
}

fn set_u64(b: &mut [u8], at: u64, v: u64) {
    b[at as usize..at as usize + 8].copy_from_slice(&v.to_le_bytes());
}

/// Run comb under coreutils' `timeout` (a hang exits 124, a failure, not a stuck suite).
fn comb_within(args: &[&str], limit_s: u32) -> std::process::Output {
    std::process::Command::new("timeout")
        .arg(limit_s.to_string())
        .arg(env!("CARGO_BIN_EXE_comb"))
        .args(args)
        .output()
        .unwrap()
}

/// `comb export-abc` of a groom whose guides come from `bytes` (or from a FIFO when None): its exit code and stderr; asserts it wrote nothing unless it succeeded.
fn export_from(bytes: Option<&[u8]>) -> (Option<i32>, String) {
    let dir = tempfile::tempdir().unwrap();
    let source = dir.path().join("hostile.abc");
    match bytes {
        Some(b) => std::fs::write(&source, b).unwrap(),
        None => {
            let c = std::ffi::CString::new(source.to_str().unwrap()).unwrap();
            // SAFETY: a valid C string.
            assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
        }
    }
    let g = groom_reading(dir.path(), &source, "control_points: 6");
    let out = dir.path().join("out.abc");
    let o = comb_within(&["export-abc", g.to_str().unwrap(), "-o", out.to_str().unwrap()], 60);
    let err = stderr(&o);
    if !o.status.success() {
        assert!(!out.exists(), "a failed export wrote {}", out.display());
        let left: Vec<_> = std::fs::read_dir(dir.path())
            .unwrap()
            .flatten()
            .map(|e| e.file_name())
            .collect();
        assert_eq!(
            left.len(),
            2,
            "nothing but the source and the groom, no temp file: {left:?}"
        );
    } else {
        assert!(out.exists());
    }
    (o.status.code(), err)
}

#[test]
fn a_good_file_exports_and_hostile_ones_exit_2_naming_the_problem() {
    let good = good_file();
    let (code, err) = export_from(Some(&good));
    assert_eq!(code, Some(0), "the untouched file imports: {err}");
    let top = u64_at(&good, 8);
    let root = children(&good, top);
    let object = children(&good, root[2]); // the top object: properties, /Groom, headers
    let mut cases: Vec<(String, Vec<u8>, Vec<&str>)> = vec![];
    for cut in [0, 10, 17, good.len() / 3, good.len() / 2, good.len() - 1] {
        cases.push((format!("truncated to {cut} bytes"), good[..cut].to_vec(), vec![]));
    }
    let mut b = good.clone();
    set_u64(&mut b, root[2], 1 << 40);
    cases.push((
        "a child count past the end".into(),
        b,
        vec!["claims 1099511627776 children", "hostile.abc"],
    ));
    let mut b = good.clone();
    set_u64(&mut b, root[3] & !(1 << 63), 1 << 40);
    cases.push((
        "a data size past the end".into(),
        b,
        vec!["claims 1099511627776 bytes", "archive metadata"],
    ));
    let mut b = good.clone();
    set_u64(&mut b, object[1] + 8 + 8, root[2]); // /Groom's child object is the top object again
    cases.push((
        "a cycle of group offsets".into(),
        b,
        vec!["cycle of group offsets", "object /Groom/guides"],
    ));
    let mut b = good.clone();
    b[5] = 0; // not frozen
    cases.push(("an unfinished file".into(), b, vec!["not closed by its writer"]));
    for (what, bytes, needles) in &cases {
        let (code, err) = export_from(Some(bytes));
        assert_eq!(code, Some(2), "{what}: {err}");
        assert!(err.contains("hostile.abc"), "{what}: the message names the file: {err}");
        for n in needles {
            assert!(err.contains(n), "{what}: expected {n:?} in {err}");
        }
    }
    let (code, err) = export_from(None);
    assert_eq!(code, Some(2), "a FIFO: {err}");
    assert!(err.contains("FIFO"), "{err}");
    let pointer = b"version https://git-lfs.github.com/spec/v1\noid sha256:abc123\nsize 4096\n";
    let (code, err) = export_from(Some(pointer));
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("Git LFS pointer"), "{err}");
}

/// An edit that spoils curves.
type Spoil = dyn FnOnce(&mut Curves);

/// The error reading back 4 curves of 5 points once `edit` has spoilt them (None when they read).
fn error_after(edit: impl FnOnce(&mut Curves), opts: &alembic::Options) -> Option<String> {
    let mut c = sphere_curves(4, 5);
    edit(&mut c);
    let info = ArchiveInfo {
        object_name: "hair".into(),
        kind: CurveKind::Linear,
        description: String::new(),
    };
    alembic::read(&abc::to_abc(&c, &info), "t.abc", opts)
        .err()
        .map(|e| e.to_string())
}

#[test]
fn points_past_the_curves_and_bad_values_name_the_object_property_and_index() {
    let strict = options();
    let cases: Vec<(Box<Spoil>, &str)> = vec![
        (
            Box::new(|c| c.points[7].x = f32::NAN),
            "t.abc:/Groom/hair: .geom/P[7] (curve 1)",
        ),
        (
            Box::new(|c| c.vertex_counts[3] = 9),
            "the first 4 curves already need 24 points but P holds 20",
        ),
        (
            Box::new(|c| c.vertex_counts[2..].copy_from_slice(&[1, 9])),
            ".geom/nVertices[2] = 1 vertices",
        ),
        (
            Box::new(|c| {
                c.widths.pop();
            }),
            ".geom/width: 19 values at geoScope \"vtx\"; the 4 curves of 20 points need 20",
        ),
        (
            Box::new(|c| c.colors[2].y = f32::INFINITY),
            "groom_color of curve 2 = inf",
        ),
        (Box::new(|c| c.group[1] = u32::MAX), ""), // written clamped to i32::MAX: a valid id
    ];
    for (edit, want) in cases {
        let got = error_after(edit, &strict);
        match want {
            "" => assert_eq!(got, None),
            _ => assert!(
                got.as_deref().is_some_and(|e| e.contains(want)),
                "expected {want:?}, got {got:?}"
            ),
        }
    }
    // Without guides.strict the unusable curve is skipped, its attributes with it, and the rest are read.
    let lenient = alembic::Options {
        strict: false,
        ..options()
    };
    let mut c = sphere_curves(4, 5);
    c.vertex_counts[2..].copy_from_slice(&[1, 9]);
    let info = ArchiveInfo {
        object_name: "hair".into(),
        kind: CurveKind::Linear,
        description: String::new(),
    };
    let r = alembic::read(&abc::to_abc(&c, &info), "t.abc", &lenient).unwrap();
    assert_eq!(
        (r[0].counts.clone(), r[0].group.clone()),
        (vec![5, 5, 9], vec![0, 1, 0])
    );
    // An object path that is not there.
    let only = alembic::Options {
        object: Some("/Groom/other".into()),
        ..options()
    };
    assert!(error_after(|_| {}, &only).is_some_and(|e| e.contains("no ICurves object at that path")));
}

#[test]
fn every_single_byte_spoilt_and_every_truncation_is_an_error_or_a_read_never_a_panic() {
    let good = good_file();
    let start = Instant::now();
    let mut refused = 0usize;
    for at in 0..good.len() {
        for spoil in [0x00u8, 0xff, 0x80, good[at] ^ 0x01, good[at].wrapping_add(8)] {
            let mut bytes = good.clone();
            bytes[at] = spoil;
            refused += usize::from(alembic::read(&bytes, "m.abc", &options()).is_err());
        }
        refused += usize::from(alembic::read(&good[..at], "m.abc", &options()).is_err());
    }
    assert!(refused > good.len(), "most spoilt files are refused ({refused})");
    assert!(start.elapsed() < Duration::from_secs(60), "took {:?}", start.elapsed());
}
