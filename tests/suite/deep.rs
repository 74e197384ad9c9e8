//! Compositing output read back by the reference implementations: deep EXR through OpenImageIO and the OpenEXR Python bindings (flatten, holdout and merge against a deep plane, every compression), Cryptomatte mattes (IDs re-hashed in Python, coverage against alpha), the camera metadata, and the layer names Blender's compositor sees.

use super::{comb, groom_path, repo, stderr};
use serde_json::Value;
use std::path::Path;

/// A small exact frame: 192x108, 40 guides (no pixel holds more fragments than the GPU resolve sorts, so the
/// reference beauty is the fragment lists' composite).
// The light's whole cone (shadows.fit=false): a fitted light follows the camera, its far plane included, and these
// tests compare renders whose cameras differ.
const SMALL: [&str; 10] = [
    "--width",
    "192",
    "--height",
    "108",
    "--set",
    "guides.count=40",
    "--set",
    "transparency.method=exact",
    "--set",
    "shadows.fit=false",
];

fn render(args: &[&str]) -> String {
    let o = comb(&[&["render"], args].concat());
    assert!(o.status.success(), "comb render {args:?}: {}", stderr(&o));
    stderr(&o)
}

fn python(script: &str, args: &[&str]) -> Value {
    let o = std::process::Command::new(repo().join(".venv/bin/python"))
        .arg(repo().join(script))
        .args(args)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "{script} {args:?}: {}{}",
        String::from_utf8_lossy(&o.stdout),
        stderr(&o)
    );
    serde_json::from_slice(&o.stdout)
        .unwrap_or_else(|e| panic!("{script}: no JSON ({e}): {}", String::from_utf8_lossy(&o.stdout)))
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn deep_exr_reads_back_flattens_to_the_exact_beauty_and_holds_out_against_a_deep_plane() {
    let dir = tempfile::tempdir().unwrap();
    let (flat, deep, far) = (
        dir.path().join("h.exr"),
        dir.path().join("h.deep.exr"),
        dir.path().join("far.exr"),
    );
    let err = render(
        &[
            &SMALL[..],
            &[
                "--layers",
                "beauty,alpha",
                "--deep",
                s(&deep),
                "-o",
                s(&flat),
                "--explain",
            ],
        ]
        .concat(),
    );
    assert!(err.contains("deep.lists") && err.contains("deep.gather"), "{err}");
    // The plane at the orbit distance: through the sphere's centre, hair in front of it and behind it.
    let plane_z = "4.2";
    render(
        &[
            &SMALL[..],
            &[
                "--layers",
                "beauty",
                "--set",
                &format!("camera.far={plane_z}"),
                "-o",
                s(&far),
            ],
        ]
        .concat(),
    );
    let r = python(
        "tools/check_deep.py",
        &[
            s(&deep),
            "--flat",
            s(&flat),
            "beauty",
            "--plane",
            plane_z,
            "0.2",
            "0.1",
            "0.05",
            "1.0",
            "--holdout",
            s(&far),
            "beauty",
            "--merge",
            s(&far),
            "beauty",
        ],
    );
    let oiio = &r["oiio"];
    assert_eq!(oiio["deep"], true);
    let mut channels: Vec<&str> = oiio["channels"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c.as_str().unwrap())
        .collect();
    channels.sort();
    assert_eq!(channels, ["A", "B", "G", "R", "Z", "ZBack"]);
    let formats: Vec<&str> = oiio["formats"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c.as_str().unwrap())
        .collect();
    assert_eq!(formats.iter().filter(|f| **f == "half").count(), 4, "{formats:?}");
    assert_eq!(formats.iter().filter(|f| **f == "float").count(), 2, "{formats:?}");
    assert_eq!(oiio["sorted"], true, "samples front to back");
    assert_eq!(oiio["compression"], "zips");
    let samples = oiio["samples"].as_u64().unwrap();
    assert!(samples > 192 * 108 / 2, "{samples} samples");
    assert!(
        err.contains(&format!("deep: {samples} samples")),
        "comb's count is OpenImageIO's: {err}"
    );
    assert!(oiio["max_samples"].as_u64().unwrap() > 4, "{oiio}");
    assert_eq!(r["openexr"]["type"], "Storage.deepscanline", "{}", r["openexr"]);
    assert_eq!(r["openexr"]["samples"].as_u64(), Some(samples));
    assert_eq!(r["same_samples"], true, "OpenImageIO and OpenEXR read the same samples");
    for key in [
        "worldToCamera",
        "worldToNDC",
        "near",
        "far",
        "comb/commit",
        "comb/settings",
        "comb/adapter",
    ] {
        assert!(
            r["openexr"]["header_keys"].as_array().unwrap().iter().any(|k| k == key),
            "deep header lacks {key}: {}",
            r["openexr"]
        );
    }
    let e = |k: &str| r[k].as_f64().unwrap_or_else(|| panic!("{k}: {r}"));
    assert!(
        e("flatten_error") < 1e-3,
        "flatten(deep) vs comb's beauty and alpha: {r}"
    );
    assert!(r["boundary_pixels"].as_u64().unwrap() < 192 * 108 / 100, "{r}");
    assert!(
        e("holdout_error") < 2e-3,
        "deep_holdout against the plane vs comb with camera.far at the plane: {r}"
    );
    assert!(
        e("merge_error") < 2e-3,
        "deep_merge with the plane vs comb's front part over the plane: {r}"
    );
}

#[test]
fn deep_from_the_peel_flattens_to_the_depth_peel_beauty_on_both_rasterizers() {
    let dir = tempfile::tempdir().unwrap();
    let mut exact_samples = 0;
    for (source, raster) in [("exact", "auto"), ("peel", "compute"), ("peel", "hardware")] {
        let (flat, deep) = (
            dir.path().join(format!("{raster}.exr")),
            dir.path().join(format!("{raster}.deep.exr")),
        );
        let args = [
            "--width",
            "160",
            "--height",
            "90",
            "--set",
            "guides.count=60",
            "--set",
            "transparency.layers=3",
            "--set",
            &format!("transparency.raster={raster}"),
        ];
        let err = render(
            &[
                &args[..],
                &[
                    "--set",
                    &format!("outputs.deep_source={source}"),
                    "--layers",
                    "beauty",
                    "--deep",
                    s(&deep),
                    "-o",
                    s(&flat),
                    "--explain",
                ],
            ]
            .concat(),
        );
        let r = python("tools/check_deep.py", &[s(&deep), "--flat", s(&flat), "beauty"]);
        let samples = r["oiio"]["samples"].as_u64().unwrap();
        if source == "exact" {
            exact_samples = samples;
            assert!(!err.contains("peel.1") || err.contains("deep.lists"), "{err}");
            continue;
        }
        assert!(
            !err.contains("deep.lists"),
            "the peel's deep image draws no extra hair pass: {err}"
        );
        assert!(
            r["flatten_error"].as_f64().unwrap() < 1e-3,
            "{raster}: flatten(deep from the peel) vs the depth_peel beauty: {r}"
        );
        assert!(
            r["oiio"]["max_samples"].as_u64().unwrap() <= 4,
            "3 layers and the scalp: {r}"
        );
        assert_eq!(r["same_samples"], true);
        assert!(
            samples < exact_samples,
            "{raster}: the peel keeps fewer samples ({samples}) than every fragment ({exact_samples})"
        );
    }
}

#[test]
fn every_deep_compression_reads_back_the_same_samples() {
    let dir = tempfile::tempdir().unwrap();
    let flat = dir.path().join("f.exr");
    let mut sizes = Vec::new();
    let mut first: Option<Value> = None;
    for c in ["none", "rle", "zips"] {
        let deep = dir.path().join(format!("{c}.deep.exr"));
        render(&[
            "--width",
            "120",
            "--height",
            "109",
            "--set",
            "guides.count=40",
            "--set",
            "transparency.method=exact",
            "--set",
            &format!("outputs.deep_compression={c}"),
            "--layers",
            "beauty",
            "--deep",
            s(&deep),
            "-o",
            s(&flat),
        ]);
        let r = python("tools/check_deep.py", &[s(&deep), "--flat", s(&flat), "beauty"]);
        assert_eq!(r["same_samples"], true, "{c}");
        assert!(r["flatten_error"].as_f64().unwrap() < 1e-3, "{c}: {r}");
        assert_eq!(r["oiio"]["compression"].as_str().unwrap(), c, "{c}");
        match &first {
            None => first = Some(r.clone()),
            Some(f) => assert_eq!(f["oiio"]["samples"], r["oiio"]["samples"], "{c}"),
        }
        sizes.push((c, std::fs::metadata(&deep).unwrap().len()));
    }
    eprintln!("deep file sizes: {sizes:?}");
    let size = |c: &str| sizes.iter().find(|(n, _)| *n == c).unwrap().1;
    assert!(size("zips") < size("rle") && size("rle") <= size("none"), "{sizes:?}");
    // 16-line ZIP is not a deep compression OpenEXR reads: the groom refuses it, naming the choices.
    let o = comb(&[
        "render",
        "--set",
        "outputs.deep_compression=zip",
        "--deep",
        s(&dir.path().join("z.deep.exr")),
        "-o",
        s(&flat),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("deep_compression") && stderr(&o).contains("zips"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn cryptomatte_mattes_name_their_ids_and_sum_to_alpha() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("m.exr");
    // The parting groom: two groups, strands in blend mode.
    let g = groom_path("suzanne_parting.ron");
    let err = render(&[
        s(&g),
        "--width",
        "160",
        "--height",
        "120",
        "--set",
        "guides.count=300",
        "--set",
        "strands.per_guide=4",
        "--set",
        "transparency.method=exact",
        "--layers",
        "beauty,alpha,crypto_guide,crypto_group,crypto_strand",
        "-o",
        s(&out),
    ]);
    assert!(!err.contains("matte_ranks"), "every ID fits the ranks: {err}");
    let r = python("tools/check_cryptomatte.py", &[s(&out), "alpha"]);
    let layers = r["layers"].as_object().unwrap();
    for name in ["crypto_guide", "crypto_group", "crypto_strand"] {
        let l = &layers[name];
        assert_eq!(l["hash"], "MurmurHash3_32", "{name}: {l}");
        assert_eq!(l["conversion"], "uint32_to_float32");
        assert_eq!(
            l["manifest_hashes_ok"], true,
            "{name}: the manifest's hex is MurmurHash3 of each name: {l}"
        );
        assert_eq!(
            l["ids_in_manifest"], true,
            "{name}: every ID in the pixels is named: {l}"
        );
        assert_eq!(l["ranked"], true, "{name}: coverage descends by rank");
        assert!(
            l["sum_error"].as_f64().unwrap() < 1e-3,
            "{name}: the mattes sum to alpha: {l}"
        );
        assert!(l["manifest"].as_array().unwrap().iter().any(|n| n == "scalp"), "{name}");
    }
    let groups: Vec<&str> = layers["crypto_group"]["manifest"]
        .as_array()
        .unwrap()
        .iter()
        .map(|n| n.as_str().unwrap())
        .filter(|n| n.starts_with("group_"))
        .collect();
    assert_eq!(groups.len(), 2, "a parting has two sides: {groups:?}");
    assert!(
        layers["crypto_strand"]["manifest"].as_array().unwrap().len()
            > layers["crypto_guide"]["manifest"].as_array().unwrap().len()
    );
}

#[test]
fn exr_headers_carry_the_camera_and_how_the_frame_was_made() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("c.exr");
    let groom = super::write(dir.path(), "g.ron", &super::groom_text("    guides: (count: 30),\n    camera: (yaw: 30.0, pitch: 20.0, distance: 5.0, target: (0.1, 0.2, 0.0), near: 0.5, far: 50.0),"));
    render(&[
        s(&groom),
        "--width",
        "128",
        "--height",
        "72",
        "--layers",
        "beauty,depth",
        "-o",
        s(&out),
    ]);
    let report = python("tools/check_exr.py", &[s(&out)]);
    let camera = comb::render::camera::Camera::orbit(
        &comb::groom::load::load_file(&groom, &[]).unwrap().groom.camera,
        128,
        72,
    );
    for p in report["parts"].as_array().unwrap() {
        let a = &p["attributes"];
        let m: Vec<f64> = a["worldToNDC"]
            .as_array()
            .unwrap_or_else(|| panic!("{a}"))
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        let c: Vec<f64> = a["worldToCamera"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        // Row vectors (Imath): p' = p M.
        let mul = |m: &[f64], p: [f64; 3]| -> [f64; 4] {
            std::array::from_fn(|j| p[0] * m[j] + p[1] * m[4 + j] + p[2] * m[8 + j] + m[12 + j])
        };
        let ndc = |p: [f64; 3]| {
            let q = mul(&m, p);
            (q[0] / q[3], q[1] / q[3])
        };
        let (x, y) = ndc([0.1, 0.2, 0.0]);
        assert!(
            (x - 0.5).abs() < 1e-5 && (y - 0.5).abs() < 1e-5,
            "the target is the image centre: {x} {y}"
        );
        let (_, y_up) = ndc([0.1, 0.7, 0.0]);
        assert!(y_up < 0.5, "NDC y runs down the image: {y_up}");
        // A world point against comb's own projection to pixels.
        let w = glam::Vec3::new(0.4, -0.3, 0.2);
        let clip = camera.proj * camera.view * w.extend(1.0);
        let (px, py) = (
            (clip.x / clip.w * 0.5 + 0.5) as f64,
            (0.5 - clip.y / clip.w * 0.5) as f64,
        );
        let (nx, ny) = ndc([0.4, -0.3, 0.2]);
        assert!(
            (nx - px).abs() < 1e-5 && (ny - py).abs() < 1e-5,
            "{nx},{ny} vs {px},{py}"
        );
        // Camera space: left-handed, +z along the view, the target at the orbit distance.
        let t = mul(&c, [0.1, 0.2, 0.0]);
        assert!(
            t[0].abs() < 1e-5 && t[1].abs() < 1e-5 && (t[2] - 5.0).abs() < 1e-4,
            "{t:?}"
        );
        assert!(
            (a["near"].as_f64().unwrap() - 0.5).abs() < 1e-6 && (a["far"].as_f64().unwrap() - 50.0).abs() < 1e-4,
            "{a}"
        );
        assert_eq!(
            a["comb/groom"].as_str().unwrap(),
            std::fs::canonicalize(&groom).unwrap().to_str().unwrap()
        );
        assert_eq!(a["comb/version"].as_str().unwrap(), env!("CARGO_PKG_VERSION"));
        assert!(
            a["comb/adapter"].as_str().unwrap().contains("llvmpipe") || !a["comb/adapter"].as_str().unwrap().is_empty()
        );
        let settings = a["comb/settings"].as_str().unwrap();
        let back = comb::groom::load::load_text(settings, comb::groom::load::Origin::File(groom.clone()), &[])
            .unwrap_or_else(|e| panic!("comb/settings does not load back: {e}"));
        assert_eq!(back.groom.camera.yaw, 30.0);
        assert_eq!(back.groom.guides.count, 30);
        if let Some(head) = std::process::Command::new("git")
            .args(["rev-parse", "--short=12", "HEAD"])
            .current_dir(repo())
            .output()
            .ok()
            .filter(|o| o.status.success())
        {
            assert_eq!(
                a["comb/commit"].as_str().unwrap(),
                String::from_utf8_lossy(&head.stdout).trim(),
                "the commit comb was built from"
            );
        }
    }
}

#[test]
fn an_exact_frame_with_a_deep_image_draws_its_lists_once_and_keeps_its_beauty() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b, deep) = (
        dir.path().join("a.exr"),
        dir.path().join("b.exr"),
        dir.path().join("b.deep.exr"),
    );
    let without = render(&[&SMALL[..], &["--layers", "beauty,alpha", "-o", s(&a), "--explain"]].concat());
    let with = render(
        &[
            &SMALL[..],
            &["--layers", "beauty,alpha", "--deep", s(&deep), "-o", s(&b), "--explain"],
        ]
        .concat(),
    );
    assert!(without.contains("exact.lists"), "{without}");
    assert!(
        !with.contains("exact.lists")
            && with.contains("deep.lists")
            && with.contains("deep image's samples composited"),
        "{with}"
    );
    let read = |p: &Path| comb::export::exr::read_parts(p).unwrap().2;
    let (pa, pb) = (read(&a), read(&b));
    for (x, y) in pa.iter().zip(&pb) {
        for ((n, va), (_, vb)) in x.channels.iter().zip(&y.channels) {
            let worst = va.iter().zip(vb).map(|(p, q)| (p - q).abs()).fold(0.0f32, f32::max);
            assert!(
                worst < 1e-3,
                "{n}: the GPU resolve and the deep image's composite differ by {worst}"
            );
        }
    }
    // The reference layer of a depth-peel frame comes from the same samples.
    let c = dir.path().join("c.exr");
    let err = render(&[
        "--width",
        "192",
        "--height",
        "108",
        "--set",
        "guides.count=40",
        "--set",
        "shadows.fit=false",
        "--layers",
        "beauty,exact,crypto_guide",
        "-o",
        s(&c),
        "--explain",
    ]);
    assert!(!err.contains("exact.lists") && err.contains("deep.lists"), "{err}");
    let pc = read(&c);
    let reference = pc.iter().find(|p| p.name == "exact").unwrap();
    let exact = pa.iter().find(|p| p.name == "beauty").unwrap();
    for ((n, va), (_, vb)) in reference.channels.iter().zip(&exact.channels) {
        let worst = va.iter().zip(vb).map(|(p, q)| (p - q).abs()).fold(0.0f32, f32::max);
        assert!(worst < 1e-3, "{n}: {worst}");
    }
}
