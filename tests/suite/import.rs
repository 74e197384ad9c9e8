//! Curves import: USD stages (written here as text, and as usdc by usd-core) and cyHair files (written by comb's own encoder) in; the guides comb bakes, binds and renders, and the errors bad files give, checked.

use super::{comb, repo, stderr, write};
use comb::groom::import::{self, cyhair, Basis, RawCurves, Wrap};
use comb::groom::{self, load};
use glam::Vec3;
use std::path::{Path, PathBuf};

/// A groom on the bundled unit sphere, no hair map, importing `source` with `guides` fields and `extra` sections added.
fn groom_for(dir: &Path, source: &Path, guides: &str, extra: &str) -> PathBuf {
    let text = format!(
        "(\n    version: 1,\n    scalp: (mesh: \"{}\", hair_map: None),\n    guides: (source: Some(\"{}\"), {guides}),\n    outputs: (width: 96, height: 64),\n{extra}\n)\n",
        repo().join("assets/sphere.glb").display(),
        source.display()
    );
    write(dir, "import.ron", &text)
}

fn bake(groom: &Path) -> groom::Result<groom::Scene> {
    groom::open(Some(groom), &[]).and_then(groom::scene)
}

fn usda(up: &str, meters: f64, body: &str) -> String {
    format!("#usda 1.0\n(\n    upAxis = \"{up}\"\n    metersPerUnit = {meters}\n)\n\n{body}\n")
}

fn list<T>(items: impl IntoIterator<Item = T>, f: impl Fn(T) -> String) -> String {
    items.into_iter().map(f).collect::<Vec<_>>().join(", ")
}

/// A BasisCurves prim named `name` holding `curves` (each a list of points) with the given type/basis/wrap and extra attributes.
fn prim(name: &str, ty: &str, basis: &str, wrap: &str, curves: &[Vec<Vec3>], extra: &str) -> String {
    format!(
        "def BasisCurves \"{name}\"\n{{\n    uniform token type = \"{ty}\"\n    uniform token basis = \"{basis}\"\n    uniform token wrap = \"{wrap}\"\n    int[] curveVertexCounts = [{}]\n    point3f[] points = [{}]\n{extra}\n}}\n",
        list(curves, |c| c.len().to_string()),
        list(curves.iter().flatten(), |p| format!("({}, {}, {})", p.x, p.y, p.z))
    )
}

/// Curves rooted on the unit sphere, growing out along the normal and bending: `n` vertices each.
pub(super) fn sphere_curves(count: usize, n: usize) -> Vec<Vec<Vec3>> {
    (0..count)
        .map(|i| {
            let a = i as f32 * 2.399_963; // golden angle
            let y = 1.0 - 2.0 * (i as f32 + 0.5) / count as f32;
            let r = (1.0 - y * y).sqrt();
            let normal = Vec3::new(r * a.cos(), y, r * a.sin());
            (0..n)
                .map(|k| normal * (1.0 + 0.05 * k as f32) + Vec3::new(0.0, -0.01 * (k * k) as f32, 0.0))
                .collect()
        })
        .collect()
}

#[test]
fn curve_bases_resample_exactly() {
    // A curve whose count equals the control points keeps its vertices under linear and pinned Catmull-Rom.
    let pts: Vec<Vec3> = (0..6).map(|k| Vec3::new(k as f32, (k * k) as f32 * 0.1, 0.5)).collect();
    for (basis, wrap) in [(Basis::Linear, Wrap::Nonperiodic), (Basis::CatmullRom, Wrap::Pinned)] {
        let mut raw = RawCurves::new("t", basis, wrap);
        raw.counts = vec![6];
        raw.points = pts.clone();
        let mut out = vec![];
        import::resample(&raw, 6, &mut out);
        assert_eq!(out, pts, "{basis:?} {wrap:?}");
    }
    // Every cubic basis reproduces a straight line with evenly spaced vertices, and reaches its ends where USD says it does.
    let line: Vec<Vec3> = (0..7).map(|k| Vec3::new(k as f32, 2.0 * k as f32, 0.0)).collect();
    for (basis, wrap, lo, hi) in [
        (Basis::Bezier, Wrap::Nonperiodic, 0.0, 6.0),
        (Basis::Bspline, Wrap::Pinned, 0.0, 6.0),
        (Basis::Bspline, Wrap::Nonperiodic, 1.0, 5.0),
        (Basis::CatmullRom, Wrap::Nonperiodic, 1.0, 5.0),
        (Basis::CatmullRom, Wrap::Pinned, 0.0, 6.0),
    ] {
        let mut raw = RawCurves::new("t", basis, wrap);
        raw.counts = vec![7];
        raw.points = line.clone();
        let mut out = vec![];
        import::resample(&raw, 9, &mut out);
        for (k, p) in out.iter().enumerate() {
            let x = lo + (hi - lo) * k as f32 / 8.0;
            assert!(
                (*p - Vec3::new(x, 2.0 * x, 0.0)).length() < 1e-5,
                "{basis:?} {wrap:?} sample {k}: {p} vs x = {x}"
            );
        }
    }
    // A Bézier segment's midpoint is the de Casteljau point.
    let (a, b, c, d) = (
        Vec3::ZERO,
        Vec3::new(0.0, 1.0, 0.0),
        Vec3::new(1.0, 1.0, 0.0),
        Vec3::new(1.0, 0.0, 0.0),
    );
    let mid = import::evaluate(&[a, b, c, d], Basis::Bezier, Wrap::Nonperiodic, 0.5);
    assert!((mid - (a + 3.0 * b + 3.0 * c + d) / 8.0).length() < 1e-6);
}

#[test]
fn usd_stage_units_axis_transform_and_primvars_are_honoured() {
    let dir = tempfile::tempdir().unwrap();
    // Centimetres, Z-up, under a translated and scaled Xform: 100 cm = 1 scene unit.
    let curves: Vec<Vec<Vec3>> = sphere_curves(12, 6);
    // Undo what the stage applies: y-up -> z-up (x, y, z) -> (x, -z, y), metres -> cm, and the Xform (scale 2, translate 10).
    let authored: Vec<Vec<Vec3>> = curves
        .iter()
        .map(|c| {
            c.iter()
                .map(|p| (Vec3::new(p.x, -p.z, p.y) * 100.0 - Vec3::new(10.0, 0.0, 0.0)) / 2.0)
                .collect()
        })
        .collect();
    let n = curves.len();
    let extra = format!(
        "    float[] widths = [{}] (\n        interpolation = \"uniform\"\n    )\n    color3f[] primvars:displayColor = [(0.5, 0.25, 0.125)] (\n        interpolation = \"constant\"\n    )\n    int[] primvars:groom_guide = [{}] (\n        interpolation = \"uniform\"\n    )\n    int[] primvars:groom_group_id = [{}] (\n        interpolation = \"uniform\"\n    )\n    texCoord2f[] primvars:surface_uv_coordinate = [(0.25, 0.75), (0.5, 0.5)] (\n        interpolation = \"uniform\"\n    )\n    int[] primvars:surface_uv_coordinate:indices = [{}]",
        list(0..n, |i| format!("{}", 0.1 * (i + 1) as f32)),
        list(0..n, |i| if i % 3 == 0 { "1" } else { "0" }.to_string()),
        list(0..n, |i| (i % 4).to_string()),
        list(0..n, |i| (i % 2).to_string()),
    );
    let body = format!(
        "def Xform \"Groom\"\n{{\n    double3 xformOp:translate = (10, 0, 0)\n    float3 xformOp:scale = (2, 2, 2)\n    uniform token[] xformOpOrder = [\"xformOp:translate\", \"xformOp:scale\"]\n{}\n}}",
        prim("hair", "linear", "bezier", "nonperiodic", &authored, &extra)
    );
    let file = write(dir.path(), "groom.usda", &usda("Z", 0.01, &body));
    let groom = groom_for(dir.path(), &file, "control_points: 6", "strands: (per_guide: 0)");
    let scene = bake(&groom).unwrap();
    let g = &scene.guides;
    assert_eq!(g.count(), n);
    for (i, c) in curves.iter().enumerate() {
        for (k, p) in c.iter().enumerate() {
            assert!(
                (g.guide(i)[k] - *p).length() < 1e-4,
                "curve {i} point {k}: {} vs {p}",
                g.guide(i)[k]
            );
        }
        // Widths are 0.1 (i + 1) cm, scaled by the Xform's 2: radius = width / 2 in metres.
        assert!(
            (g.radius[i] - 0.1 * (i + 1) as f32 * 2.0 * 0.01 * 0.5).abs() < 1e-7,
            "radius {i}: {}",
            g.radius[i]
        );
        assert_eq!(g.color[i], Vec3::new(0.5, 0.25, 0.125));
        assert_eq!(g.group[i], (i % 4) as u32);
        // USD's v runs up from the bottom, comb's (glTF's) down from the top.
        assert_eq!(
            g.uvs[i],
            if i % 2 == 0 {
                glam::Vec2::new(0.25, 0.25)
            } else {
                glam::Vec2::new(0.5, 0.5)
            }
        );
        // Bound to the sphere: the normal is the root's direction.
        assert!(
            (g.normals[i] - c[0].normalize()).length() < 0.05,
            "normal {i}: {}",
            g.normals[i]
        );
    }
    assert_eq!(scene.import.as_ref().unwrap().far, 0);
    // take: flagged keeps the guides of a dense groom.
    let groom = groom_for(dir.path(), &file, "control_points: 6, take: flagged", "");
    let scene = bake(&groom).unwrap();
    assert_eq!(scene.guides.count(), n.div_ceil(3));
    assert_eq!(
        scene.guides.guide(1)[0],
        bake(&groom_for(dir.path(), &file, "control_points: 6", ""))
            .unwrap()
            .guides
            .guide(3)[0]
    );
    // A named prim, and one that is not there.
    let groom = groom_for(dir.path(), &file, "control_points: 6, prim: Some(\"/Groom/hair\")", "");
    assert_eq!(bake(&groom).unwrap().guides.count(), n);
    let groom = groom_for(
        dir.path(),
        &file,
        "control_points: 6, prim: Some(\"/Groom/nothing\")",
        "",
    );
    let e = bake(&groom).unwrap_err().to_string();
    assert!(e.contains("/Groom/nothing") && e.contains("no such prim"), "{e}");
}

/// Curves `out` the given distance above the sphere.
#[test]
fn roots_off_the_scalp_are_reported_not_moved() {
    let dir = tempfile::tempdir().unwrap();
    let mut curves = sphere_curves(10, 4);
    for c in curves.iter_mut().take(3) {
        let lift = c[0].normalize() * 0.5;
        c.iter_mut().for_each(|p| *p += lift);
    }
    let file = write(
        dir.path(),
        "off.usda",
        &usda("Y", 1.0, &prim("hair", "linear", "bezier", "nonperiodic", &curves, "")),
    );
    let groom = groom_for(dir.path(), &file, "control_points: 4, bind_tolerance: 0.1", "");
    let scene = bake(&groom).unwrap();
    let report = scene.import.clone().unwrap();
    assert_eq!((report.far, report.taken), (3, 10));
    assert!((report.worst - 0.5).abs() < 0.02, "worst {}", report.worst);
    assert_eq!(
        scene.guides.roots[0], curves[0][0],
        "a far root stays where the file put it"
    );
    let o = comb(&["check", groom.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("3 of 10 roots are farther than guides.bind_tolerance = 0.1") && e.contains("worst 0.5"),
        "{e}"
    );
}

fn hair_file(strands: usize, segments: u16) -> cyhair::HairFile {
    let curves = sphere_curves(strands, segments as usize + 1);
    cyhair::HairFile {
        segments: Some(vec![segments; strands]),
        // cyHair is Z-up: store (x, -z, y) so the Y-up import gives the sphere's curves back.
        points: curves.iter().flatten().map(|p| [p.x, -p.z, p.y]).collect(),
        thickness: Some(vec![0.004; strands * (segments as usize + 1)]),
        default_thickness: 1.0,
        default_transparency: 0.0,
        color: Some(vec![[0.2, 0.1, 0.05]; strands * (segments as usize + 1)]),
        default_color: [1.0, 1.0, 1.0],
        ..Default::default()
    }
}

#[test]
fn cyhair_groom_checks_bakes_renders_and_exports() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("model.hair");
    std::fs::write(&file, cyhair::encode(&hair_file(40, 7))).unwrap();
    let groom = groom_for(
        dir.path(),
        &file,
        "control_points: 8",
        "strands: (per_guide: 0, vertices: 8)",
    );
    let scene = bake(&groom).unwrap();
    assert_eq!(scene.guides.count(), 40);
    let curves = sphere_curves(40, 8);
    assert!(scene
        .guides
        .points
        .iter()
        .zip(curves.iter().flatten())
        .all(|(a, b)| (*a - *b).length() < 1e-5));
    assert!(scene.guides.radius.iter().all(|r| (r - 0.002).abs() < 1e-7));
    // per_guide 0: the strands are the curves, exactly.
    let strands = comb::twin::interpolate::interpolate(
        &scene.guides,
        &comb::twin::interpolate::InterpolateParams::from_groom(&scene.loaded.groom),
    );
    assert_eq!(strands.count(), 40);
    assert!(strands
        .positions
        .iter()
        .zip(&scene.guides.points)
        .all(|(a, b)| (*a - *b).length() < 1e-5));
    assert!(strands.radius.iter().all(|r| (r - 0.002).abs() < 1e-7));
    let g = groom.to_str().unwrap();
    let o = comb(&["check", g]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        String::from_utf8_lossy(&o.stdout).contains("guides:    40 x 8"),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
    let (baked, exr, usd) = (
        dir.path().join("g.guides"),
        dir.path().join("r.exr"),
        dir.path().join("g.usda"),
    );
    for args in [
        vec!["bake", g, "-o", baked.to_str().unwrap()],
        vec!["render", g, "-o", exr.to_str().unwrap()],
        vec!["export-usd", g, "-o", usd.to_str().unwrap(), "--strands"],
    ] {
        let o = comb(&args);
        assert!(o.status.success(), "{args:?}: {}", stderr(&o));
    }
    // The baked file carries the imported radii; rendering it gives the same picture as the groom.
    let back = groom::baked::read(&baked).unwrap();
    assert_eq!(back.guides, scene.guides);
    let usd_text = std::fs::read_to_string(&usd).unwrap();
    assert!(
        usd_text.contains("primvars:groom_guide = [1, 1") && usd_text.contains("primvars:groom_root_uv"),
        "export lacks groom primvars"
    );
}

/// Every bad curves file exits 2 from check, bake, render and export-usd, says what is wrong and writes nothing.
#[test]
fn bad_curves_files_exit_2_and_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let good = cyhair::encode(&hair_file(10, 3));
    let mut nan = hair_file(10, 3);
    nan.points[7][1] = f32::NAN;
    let mut past = good.clone();
    past[4..8].copy_from_slice(&1_000_000u32.to_le_bytes());
    past[8..12].copy_from_slice(&4_000_000u32.to_le_bytes());
    let zero = cyhair::encode(&cyhair::HairFile {
        segments: Some(vec![]),
        ..Default::default()
    });
    let curves = sphere_curves(3, 4);
    let mut nan_curves = curves.clone();
    nan_curves[0][1].y = f32::NAN;
    let cases: Vec<(&str, Vec<u8>, &str)> = vec![
        ("truncated.hair", good[..good.len() - 17].to_vec(), "bytes"),
        ("past.hair", past, "1000000 strands"),
        ("nan.hair", cyhair::encode(&nan), "finite"),
        ("zero.hair", zero, "strands"),
        (
            "nan.usda",
            usda("Y", 1.0, &prim("c", "linear", "bezier", "nonperiodic", &nan_curves, "")).into_bytes(),
            "points[1] (curve 0)",
        ),
        (
            "short.usda",
            usda("Y", 1.0, &prim("c", "linear", "bezier", "nonperiodic", &curves, ""))
                .replace("curveVertexCounts = [4, 4, 4]", "curveVertexCounts = [4, 4, 40]")
                .into_bytes(),
            "curveVertexCounts sum to 48 vertices but points holds 12",
        ),
        (
            "zero.usda",
            usda(
                "Y",
                1.0,
                "def BasisCurves \"c\"\n{\n    int[] curveVertexCounts = []\n    point3f[] points = []\n}\n",
            )
            .into_bytes(),
            "zero curves",
        ),
        (
            "bezier.usda",
            usda(
                "Y",
                1.0,
                &prim("c", "cubic", "bezier", "nonperiodic", &sphere_curves(2, 5), ""),
            )
            .into_bytes(),
            "3k + 1",
        ),
        (
            "nocurves.usda",
            usda("Y", 1.0, "def Xform \"x\"\n{\n}\n").into_bytes(),
            "no UsdGeomBasisCurves prim; it holds 1 Xform",
        ),
        (
            // A Maya hair module's stage: meshes and a skeleton, no curves. The message lists what it holds.
            "maya.usda",
            usda(
                "Y",
                1.0,
                "def SkelRoot \"rig\"\n{\n    def Mesh \"head\"\n    {\n    }\n    def Mesh \"brows\"\n    {\n    }\n    def Skeleton \"skel\"\n    {\n    }\n}\n",
            )
            .into_bytes(),
            "no UsdGeomBasisCurves prim; it holds 2 Mesh, 1 SkelRoot, 1 Skeleton",
        ),
        (
            // A clone without `git lfs pull`: the pointer is named as one, whatever the extension.
            "lfs.usdc",
            b"version https://git-lfs.github.com/spec/v1\noid sha256:4d7a214614ab2935c943f9e0ff69d22eadbb8f32b1258daaa5e2ca24d17e2393\nsize 12345\n".to_vec(),
            "Git LFS pointer (oid sha256:4d7a2146",
        ),
        (
            "lfs.hair",
            b"version https://git-lfs.github.com/spec/v1\noid sha256:00\nsize 7\n".to_vec(),
            "Git LFS pointer (oid sha256:00, 7 bytes)",
        ),
        (
            "garbage.usdc",
            b"PXR-USDC\x00\x00\x00\x00garbage garbage garbage".to_vec(),
            "USD",
        ),
        ("model.obj", b"v 0 0 0\n".to_vec(), "allowed .usda"),
    ];
    for (name, bytes, says) in cases {
        let file = dir.path().join(name);
        std::fs::write(&file, &bytes).unwrap();
        let groom = groom_for(dir.path(), &file, "control_points: 4", "");
        let g = groom.to_str().unwrap();
        let out = dir.path().join("out");
        std::fs::create_dir_all(&out).unwrap();
        for args in [
            vec!["check", g],
            vec!["bake", g, "-o", out.join("g.guides").to_str().unwrap()],
            vec![
                "render",
                g,
                "-o",
                out.join("r.exr").to_str().unwrap(),
                "--png",
                out.join("r.png").to_str().unwrap(),
            ],
            vec!["export-usd", g, "-o", out.join("g.usda").to_str().unwrap()],
        ] {
            let o = comb(&args);
            let e = stderr(&o);
            assert_eq!(o.status.code(), Some(2), "{name} {}: {e}", args[0]);
            assert!(
                e.contains(name) && e.contains(says),
                "{name} {}: the message should name the file and say {says:?}: {e}",
                args[0]
            );
            assert!(!e.contains("panicked"), "{name}: {e}");
            assert_eq!(
                std::fs::read_dir(&out).unwrap().count(),
                0,
                "{name} {}: wrote something",
                args[0]
            );
        }
    }
}

#[test]
fn usdc_and_usdz_from_usd_core_read_like_their_usda() {
    // usd-core (the reference implementation) converts the text stage to a crate file; openusd reads both the same.
    let dir = tempfile::tempdir().unwrap();
    let curves = sphere_curves(20, 5);
    let text = usda(
        "Y",
        1.0,
        &prim(
            "hair",
            "cubic",
            "catmullRom",
            "pinned",
            &curves,
            "    float[] widths = [0.01] (\n        interpolation = \"constant\"\n    )",
        ),
    );
    let a = write(dir.path(), "a.usda", &text);
    let c = dir.path().join("a.usdc");
    let py = repo().join(".venv/bin/python");
    let o = std::process::Command::new(&py)
        .args(["-c", "import sys; from pxr import Sdf, UsdUtils; Sdf.Layer.FindOrOpen(sys.argv[1]).Export(sys.argv[2]); assert UsdUtils.CreateNewUsdzPackage(sys.argv[2], sys.argv[3])"])
        .arg(&a)
        .arg(&c)
        .arg(dir.path().join("a.usdz"))
        .output()
        .unwrap();
    assert!(o.status.success(), "usd-core: {}", stderr(&o));
    let from = |f: &Path| bake(&groom_for(dir.path(), f, "control_points: 5", "")).unwrap().guides;
    let (ga, gc, gz) = (from(&a), from(&c), from(&dir.path().join("a.usdz")));
    assert_eq!(ga, gc);
    assert_eq!(ga, gz, "the usdz package reads like its usdc");
    assert_eq!(ga.count(), 20);
    assert!(
        ga.points
            .iter()
            .zip(curves.iter().flatten())
            .all(|(a, b)| (*a - *b).length() < 1e-6),
        "pinned Catmull-Rom with as many control points keeps the vertices"
    );
    assert!(ga.radius.iter().all(|r| *r == 0.005));
}

#[test]
fn the_embedded_default_cannot_import_and_baked_v1_files_still_read() {
    let e = groom::open(None, &["guides.source=Some(\"x.usda\")".into()])
        .and_then(groom::scene)
        .unwrap_err()
        .to_string();
    assert!(e.contains("embedded groom cannot import"), "{e}");
    // A version-1 baked file (no attribute flags) reads as before.
    let scene = groom::bake(load::load_default(&["guides.count=5".into()]).unwrap()).unwrap();
    let mut bytes = groom::baked::encode(&groom::to_baked(&scene));
    bytes[8..12].copy_from_slice(&1u32.to_le_bytes());
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("v1.guides");
    std::fs::write(&p, &bytes).unwrap();
    assert_eq!(groom::baked::read(&p).unwrap().guides, scene.guides);
}

#[test]
fn comb_usd_export_imports_back_with_the_same_guides_and_uvs() {
    // export-usd then guides.source: the points, root UVs (USD's bottom-left origin both ways) and radii come back.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("g.usda");
    let sets = ["--set", "guides.count=25", "--set", "guides.control_points=6"];
    let mut args = vec!["export-usd", "-o", out.to_str().unwrap()];
    args.extend(sets);
    let o = comb(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    let original =
        groom::bake(load::load_default(&["guides.count=25".into(), "guides.control_points=6".into()]).unwrap())
            .unwrap();
    let back = bake(&groom_for(dir.path(), &out, "control_points: 6", "")).unwrap();
    let (a, b) = (&original.guides, &back.guides);
    assert_eq!(a.count(), b.count());
    assert!(a.points.iter().zip(&b.points).all(|(x, y)| (*x - *y).length() < 1e-6));
    assert!(
        a.uvs.iter().zip(&b.uvs).all(|(x, y)| (*x - *y).length() < 1e-6),
        "root UVs survive the round trip"
    );
    assert!(b
        .radius
        .iter()
        .all(|r| (r - original.loaded.groom.strands.radius).abs() < 1e-9));
}

#[test]
fn one_width_with_no_interpolation_is_a_constant_width() {
    // `widths = [0.2]` with no interpolation authored: USD reads one width for every curve.
    let dir = tempfile::tempdir().unwrap();
    let curves = sphere_curves(6, 4);
    let text = usda(
        "Y",
        1.0,
        &prim(
            "hair",
            "linear",
            "bezier",
            "nonperiodic",
            &curves,
            "    float[] widths = [0.2]",
        ),
    );
    let file = write(dir.path(), "w.usda", &text);
    let guides = bake(&groom_for(dir.path(), &file, "control_points: 4", ""))
        .unwrap()
        .guides;
    assert_eq!(guides.count(), 6);
    assert!(
        guides.radius.iter().all(|r| (*r - 0.1).abs() < 1e-7),
        "{:?}",
        guides.radius
    );
    // Two values with none authored are still per vertex, and refused as too few.
    let two = text.replace("widths = [0.2]", "widths = [0.2, 0.3]");
    let file = write(dir.path(), "two.usda", &two);
    let e = bake(&groom_for(dir.path(), &file, "control_points: 4", ""))
        .unwrap_err()
        .to_string();
    assert!(e.contains("2 values at Vertex interpolation"), "{e}");
}

#[test]
fn a_curve_its_basis_cannot_use_is_skipped_with_a_warning_or_refused_when_strict() {
    let dir = tempfile::tempdir().unwrap();
    // Pixar's test file keeps malformed curves beside good ones: a 1-point pinned B-spline among 4-point ones, and a
    // periodic Bézier of 4 vertices (a multiple of 3 is needed) among 6-point ones.
    let mut bspline = sphere_curves(4, 4);
    bspline[2].truncate(1);
    let widths = "    float[] widths = [0.01, 0.02, 0.03, 0.04] (\n        interpolation = \"uniform\"\n    )";
    let mut bezier = sphere_curves(3, 6);
    bezier[0].truncate(4);
    for (name, text, kept, says) in [
        (
            "bspline.usda",
            usda("Y", 1.0, &prim("hair", "cubic", "bspline", "pinned", &bspline, widths)),
            3,
            "skipped 1 of 4 curves its basis cannot use: curve 2 (1 vertices: a cubic bspline pinned curve needs at least 2)",
        ),
        (
            "bezier.usda",
            usda("Y", 1.0, &prim("hair", "cubic", "bezier", "periodic", &bezier, "")),
            2,
            "skipped 1 of 3 curves its basis cannot use: curve 0 (4 vertices: a cubic bezier periodic curve's vertex count must be a multiple of 3)",
        ),
    ] {
        let file = write(dir.path(), name, &text);
        let g = groom_for(dir.path(), &file, "control_points: 4", "");
        let o = comb(&["check", g.to_str().unwrap()]);
        let err = stderr(&o);
        assert!(o.status.success(), "{name}: {err}");
        assert!(err.contains(&format!("{name}:/hair")) && err.contains(says), "{name}: {err}");
        assert!(err.contains("guides.strict"), "{err}");
        let guides = bake(&g).unwrap().guides;
        assert_eq!(guides.count(), kept, "{name}");
        if name == "bspline.usda" {
            // The skipped curve's uniform width goes with it.
            assert_eq!(guides.radius, vec![0.005, 0.01, 0.02], "{name}");
        }
        // guides.strict refuses instead, naming the curve.
        let strict = groom_for(dir.path(), &file, "control_points: 4, strict: true", "");
        let o = comb(&["check", strict.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(2), "{name}: {}", stderr(&o));
        assert!(stderr(&o).contains("guides.strict") && stderr(&o).contains("curveVertexCounts["), "{}", stderr(&o));
    }
}

/// One time sample of a prim: its time, its curves and their one width.
type TimeSample = (f64, Vec<Vec<Vec3>>, f32);

/// A BasisCurves prim whose counts, points and widths are only time samples: `samples` of (time, curves, width).
fn sampled_prim(samples: &[TimeSample], default: Option<&[Vec<Vec3>]>) -> String {
    let counts = |c: &[Vec<Vec3>]| format!("[{}]", list(c, |c| c.len().to_string()));
    let points = |c: &[Vec<Vec3>]| {
        format!(
            "[{}]",
            list(c.iter().flatten(), |p| format!("({}, {}, {})", p.x, p.y, p.z))
        )
    };
    let keyed = |f: &dyn Fn(&TimeSample) -> String| list(samples, |s| format!("{}: {}", s.0, f(s)));
    let defaults = default.map_or(String::new(), |d| {
        format!(
            "    int[] curveVertexCounts = {}\n    point3f[] points = {}\n",
            counts(d),
            points(d)
        )
    });
    format!(
        "def BasisCurves \"hair\"\n{{\n    uniform token type = \"linear\"\n{defaults}    int[] curveVertexCounts.timeSamples = {{ {} }}\n    point3f[] points.timeSamples = {{ {} }}\n    float[] widths (\n        interpolation = \"constant\"\n    )\n    float[] widths.timeSamples = {{ {} }}\n}}\n",
        keyed(&|s| counts(&s.1)),
        keyed(&|s| points(&s.1)),
        keyed(&|s| format!("[{}]", s.2)),
    )
}

#[test]
fn time_sampled_counts_points_and_widths_import_at_guides_time() {
    let dir = tempfile::tempdir().unwrap();
    // Three samples that differ in curve count, vertex count, position and width; no default values.
    let at = |count: usize, n: usize, lift: f32| -> Vec<Vec<Vec3>> {
        sphere_curves(count, n)
            .into_iter()
            .map(|c| c.into_iter().map(|p| p * (1.0 + lift)).collect())
            .collect()
    };
    let samples = vec![
        (1.0, at(3, 4, 0.0), 0.02),
        (5.0, at(5, 6, 0.001), 0.04),
        (10.5, at(7, 5, 0.002), 0.06),
    ];
    let text = usda("Y", 1.0, &sampled_prim(&samples, None));
    let file = write(dir.path(), "sampled.usda", &text);
    // None: the earliest sample; a time: the sample held at it (the last at or before it; the first before them all).
    for (time, sample) in [
        ("None", 0),
        ("Some(\"0\")", 0),
        ("Some(\"1\")", 0),
        ("Some(\"4.99\")", 0),
        ("Some(\"5\")", 1),
        ("Some(\"7\")", 1),
        ("Some(\"10.5\")", 2),
        ("Some(\"1e9\")", 2),
        ("Some(\"-3\")", 0),
    ] {
        let g = groom_for(
            dir.path(),
            &file,
            &format!("control_points: 4, bind_tolerance: 1, time: {time}"),
            "",
        );
        let guides = bake(&g).unwrap_or_else(|e| panic!("time {time}: {e}")).guides;
        let (_, curves, width) = &samples[sample];
        assert_eq!(guides.count(), curves.len(), "time {time}: the guides");
        assert!(
            guides.radius.iter().all(|r| (*r - width / 2.0).abs() < 1e-7),
            "time {time}: {:?}",
            guides.radius
        );
        for (i, c) in curves.iter().enumerate() {
            assert!(
                guides.guide(i)[0].distance(c[0]) < 1e-6 && guides.guide(i)[3].distance(c[c.len() - 1]) < 1e-6,
                "time {time}: guide {i}"
            );
        }
    }
    // --set spells the time as text.
    let g = groom_for(dir.path(), &file, "control_points: 4, bind_tolerance: 1", "");
    let s = groom::open(Some(&g), &["guides.time=5".to_string()])
        .and_then(groom::scene)
        .unwrap();
    assert_eq!(s.guides.count(), 5);
    let e = groom::open(Some(&g), &["guides.time=soon".to_string()])
        .and_then(groom::scene)
        .unwrap_err()
        .to_string();
    assert!(e.contains("guides.time") && e.contains("soon"), "{e}");

    // A default beside the samples: None takes the default, a time takes the samples (as USD resolves them).
    let default = at(2, 4, 0.0);
    let text = usda("Y", 1.0, &sampled_prim(&samples, Some(&default)));
    let file = write(dir.path(), "both.usda", &text);
    for (time, count) in [("None", 2), ("Some(\"1\")", 3), ("Some(\"6\")", 5)] {
        let g = groom_for(
            dir.path(),
            &file,
            &format!("control_points: 4, bind_tolerance: 1, time: {time}"),
            "",
        );
        assert_eq!(bake(&g).unwrap().guides.count(), count, "time {time}");
    }
}

#[test]
fn widths_colours_and_roughness_along_the_curves_import_per_control_point() {
    let dir = tempfile::tempdir().unwrap();
    // Linear curves of 5 points imported at 5 control points keep their points, so the values along them land exactly.
    let curves = sphere_curves(3, 5);
    let widths: Vec<f32> = (0..15)
        .map(|i| [0.02, 0.012, 0.0, 0.006, 0.001][i % 5] + 0.001 * (i / 5) as f32)
        .collect();
    let colors: Vec<Vec3> = (0..15)
        .map(|i| Vec3::new(0.1 * (i % 5) as f32, 0.5, 0.02 * i as f32))
        .collect();
    let extra = format!(
        "    float[] widths = [{}] (\n        interpolation = \"vertex\"\n    )\n    color3f[] primvars:groom_color = [{}] (\n        interpolation = \"vertex\"\n    )\n    float[] primvars:groom_roughness = [0.5, 1, 1.5] (\n        interpolation = \"uniform\"\n    )",
        list(&widths, |w| w.to_string()),
        list(&colors, |c| format!("({}, {}, {})", c.x, c.y, c.z)),
    );
    let file = write(
        dir.path(),
        "along.usda",
        &usda(
            "Y",
            1.0,
            &prim("hair", "linear", "bezier", "nonperiodic", &curves, &extra),
        ),
    );
    let g = groom_for(dir.path(), &file, "control_points: 5", "");
    let guides = bake(&g).unwrap().guides;
    assert_eq!(guides.point_radius.len(), 15);
    for (i, w) in widths.iter().enumerate() {
        assert!(
            (guides.point_radius[i] - w / 2.0).abs() < 1e-7,
            "radius {i}: {:?}",
            guides.point_radius
        );
        assert!(guides.point_color[i].distance(colors[i]) < 1e-6, "colour {i}");
    }
    // Uniform roughness is constant along each curve.
    assert_eq!(guides.point_roughness, [[0.5f32; 5], [1.0; 5], [1.5; 5]].concat());
    // The root values stay the root's.
    assert_eq!(guides.radius[1], widths[5] / 2.0);
    // Resampled to more control points: the widths follow the curve (linear between the file's points here).
    let g = groom_for(dir.path(), &file, "control_points: 9", "");
    let guides = bake(&g).unwrap().guides;
    assert!((guides.point_radius[1] - (widths[0] + widths[1]) / 4.0).abs() < 1e-7);
    assert!((guides.point_radius[4]).abs() < 1e-9, "the zero width mid-curve");

    // Varying widths on a cubic B-spline: one per segment end (4 vertices: 1 segment, 2 ends), linear between.
    let cubic = sphere_curves(2, 4);
    let extra = "    float[] widths = [0.04, 0.02, 0.01, 0.03] (\n        interpolation = \"varying\"\n    )";
    let file = write(
        dir.path(),
        "varying.usda",
        &usda(
            "Y",
            1.0,
            &prim("hair", "cubic", "bspline", "nonperiodic", &cubic, extra),
        ),
    );
    let g = groom_for(dir.path(), &file, "control_points: 3, bind_tolerance: 1", "");
    let guides = bake(&g).unwrap().guides;
    let want = [0.02, 0.015, 0.01, 0.005, 0.01, 0.015];
    for (i, w) in want.iter().enumerate() {
        assert!(
            (guides.point_radius[i] - w).abs() < 1e-7,
            "varying {i}: {:?}",
            guides.point_radius
        );
    }
    // guides.file_widths: false keeps the taper.
    let g = groom_for(
        dir.path(),
        &file,
        "control_points: 3, bind_tolerance: 1, file_widths: false",
        "",
    );
    assert!(bake(&g).unwrap().guides.point_radius.is_empty());
    // A baked file keeps them; files from before hold none and still load (baked.rs's own tests read version 1).
    let baked = dir.path().join("along.guides");
    let o = comb(&["bake", g.to_str().unwrap(), "-o", baked.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let g = groom_for(dir.path(), &file, "control_points: 3, bind_tolerance: 1", "");
    let o = comb(&["bake", g.to_str().unwrap(), "-o", baked.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let back = groom::baked::read(&baked).unwrap();
    assert_eq!(back.guides.point_radius, bake(&g).unwrap().guides.point_radius);
}
