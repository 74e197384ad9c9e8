//! The look along the strands from a real file: usd-core writes curves with a colour and a roughness per point (red at
//! the root to blue at the tip, smooth to rough) in; comb's renders of them, compared with renders of the same curves
//! in the root's and the tip's look alone, in every shading model, at both shading rates and through every
//! transparency method, out.

use super::gpu::renderer;
use comb::groom;
use comb::render::{Layer, Request};
use glam::{Vec3, Vec4};
use std::path::{Path, PathBuf};

/// Writes `/hair`: 8 horizontal curves of 7 points from x = -1 (root) to x = 1 (tip) in the plane z = 1.5 (in front of
/// the unit-sphere scalp), with a colour and a roughness per point by `look`: `ramp` is the root's look on the first
/// three points, the tip's on the last three (a mix between), `root` and `tip` one look throughout, `tip_smooth` the
/// tip's colour with the root's roughness.
const WRITE_CURVES: &str = r#"
import sys
from pxr import Gf, Sdf, Usd, UsdGeom, Vt
out, look = sys.argv[1], sys.argv[2]
stage = Usd.Stage.CreateNew(out)
UsdGeom.SetStageUpAxis(stage, UsdGeom.Tokens.y)
UsdGeom.SetStageMetersPerUnit(stage, 1.0)
curves = UsdGeom.BasisCurves.Define(stage, "/hair")
curves.CreateTypeAttr(UsdGeom.Tokens.linear)
n, count = 7, 8
red, blue, mid = (0.8, 0.1, 0.05), (0.05, 0.15, 0.8), (0.4, 0.1, 0.4)
ramp_color = [red, red, red, mid, blue, blue, blue]
ramp_rough = [0.6, 0.6, 0.6, 1.0, 1.6, 1.6, 1.6]
colors = {"ramp": ramp_color, "root": [red] * n, "tip": [blue] * n, "tip_smooth": [blue] * n}[look]
rough = {"ramp": ramp_rough, "root": [0.6] * n, "tip": [1.6] * n, "tip_smooth": [0.6] * n}[look]
points = [Gf.Vec3f(-1 + 2 * k / (n - 1), -0.6 + 1.2 * i / (count - 1), 1.5) for i in range(count) for k in range(n)]
curves.CreateCurveVertexCountsAttr(Vt.IntArray([n] * count))
curves.CreatePointsAttr(Vt.Vec3fArray(points))
curves.CreateWidthsAttr(Vt.FloatArray([0.06] * (n * count)))
curves.SetWidthsInterpolation(UsdGeom.Tokens.vertex)
pv = UsdGeom.PrimvarsAPI(curves)
color = pv.CreatePrimvar("displayColor", Sdf.ValueTypeNames.Color3fArray, UsdGeom.Tokens.vertex)
color.Set(Vt.Vec3fArray([Gf.Vec3f(*c) for _ in range(count) for c in colors]))
r = pv.CreatePrimvar("groom_roughness", Sdf.ValueTypeNames.FloatArray, UsdGeom.Tokens.vertex)
r.Set(Vt.FloatArray([x for _ in range(count) for x in rough]))
stage.GetRootLayer().Save()
"#;

fn python() -> PathBuf {
    let p = super::repo().join(".venv/bin/python");
    assert!(p.exists(), "{} is missing: run tools/setup.sh", p.display());
    p
}

/// The curves file of `look`, written by usd-core, and a groom that draws them as they are (one strand per curve,
/// 19 vertices), seen straight on.
pub fn groom_of(dir: &Path, look: &str) -> PathBuf {
    let usda = dir.join(format!("{look}.usda"));
    let o = std::process::Command::new(python())
        .args(["-c", WRITE_CURVES])
        .arg(&usda)
        .arg(look)
        .output()
        .unwrap();
    assert!(o.status.success(), "usd-core: {}", String::from_utf8_lossy(&o.stderr));
    let text = format!(
        "(\n    version: 1,\n    scalp: (mesh: \"{}\", hair_map: None),\n    guides: (source: Some(\"{look}.usda\"), control_points: 7),\n    strands: (per_guide: 0, vertices: 19),\n    camera: (pitch: 0.0),\n    lod: (mode: off),\n    outputs: (width: 160, height: 120),\n)\n",
        super::repo().join("assets/sphere.glb").display()
    );
    super::write(dir, &format!("{look}.ron"), &text)
}

/// The beauty (linear premultiplied RGBA) of `groom` with `sets`.
fn beauty(groom: &Path, sets: &[&str]) -> Vec<f32> {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    let s = groom::open(Some(groom), &sets).and_then(groom::scene).unwrap();
    let r = renderer();
    let (prepared, _) = r.prepare(&s).unwrap();
    let g = &s.loaded.groom;
    let f = r
        .render(
            g,
            &prepared,
            &Request {
                width: g.outputs.width,
                height: g.outputs.height,
                layers: vec![Layer::Beauty],
                floor: false,
            },
        )
        .unwrap();
    f.layer(&Layer::Beauty).unwrap().to_vec()
}

/// The image column of world x on the curves' plane.
pub fn column(groom: &Path, x: f32) -> usize {
    let g = groom::open(Some(groom), &[]).unwrap();
    let g = match &g {
        groom::Input::Groom(l) => &l.groom,
        groom::Input::Baked(l, _) => &l.groom,
    };
    let cam = comb::render::camera::Camera::orbit(&g.camera, g.outputs.width, g.outputs.height);
    let clip = cam.proj * cam.view * Vec4::new(x, 0.0, 1.5, 1.0);
    ((clip.x / clip.w * 0.5 + 0.5) * g.outputs.width as f32) as usize
}

/// Pixels of `img` (RGBA, `width` wide) in columns `cols` as RGB.
fn pixels(img: &[f32], width: usize, cols: std::ops::Range<usize>) -> Vec<Vec3> {
    img.chunks_exact(4)
        .enumerate()
        .filter(|(i, _)| cols.contains(&(i % width)))
        .map(|(_, p)| Vec3::new(p[0], p[1], p[2]))
        .collect()
}

fn rms(a: &[Vec3], b: &[Vec3]) -> f32 {
    (a.iter().zip(b).map(|(x, y)| (*x - *y).length_squared()).sum::<f32>() / a.len().max(1) as f32).sqrt()
}

#[test]
fn colour_and_roughness_along_a_usd_file_are_drawn_in_every_model_rate_and_method() {
    let dir = tempfile::tempdir().unwrap();
    let files: Vec<PathBuf> = ["ramp", "root", "tip", "tip_smooth"]
        .iter()
        .map(|look| groom_of(dir.path(), look))
        .collect();
    let ramp = &files[0];
    let s = groom::open(Some(ramp), &[]).and_then(groom::scene).unwrap();
    assert_eq!(s.guides.point_color.len(), 8 * 7, "a colour per point");
    assert_eq!(s.guides.point_roughness.len(), 8 * 7, "a roughness per point");
    // Vertices with u <= 1/3 carry the root's look exactly, u >= 2/3 the tip's; a ribbon segment spans 2/18 in x, so
    // 0.15 of margin keeps every pixel's segment on one side.
    let width = 160usize;
    let roots = column(ramp, -1.0)..column(ramp, -1.0 / 3.0 - 0.15);
    let tips = column(ramp, 1.0 / 3.0 + 0.15)..column(ramp, 1.0) + 1;
    assert!(roots.len() >= 10 && tips.len() >= 10, "{roots:?} {tips:?}");
    let mut cases: Vec<Vec<&str>> = Vec::new();
    for model in ["kajiya_kay", "seed_marschner", "physical"] {
        for rate in ["vertex", "fragment"] {
            cases.push(vec![model, rate, "depth_peel", "auto"]);
        }
    }
    for method in ["opaque", "alpha_blend", "weighted_blended", "exact"] {
        cases.push(vec!["physical", "fragment", method, "auto"]);
    }
    for rate in ["vertex", "fragment"] {
        cases.push(vec!["physical", rate, "depth_peel", "hardware"]);
        cases.push(vec!["kajiya_kay", rate, "depth_peel", "compute"]);
    }
    for case in cases {
        let sets = [
            format!("shading.model={}", case[0]),
            format!("shading.rate={}", case[1]),
            format!("transparency.method={}", case[2]),
            format!("transparency.raster={}", case[3]),
        ];
        let sets: Vec<&str> = sets.iter().map(|s| s.as_str()).collect();
        let [a, root, tip, tip_smooth] = [0, 1, 2, 3].map(|i| beauty(&files[i], &sets));
        let (a_root, a_tip) = (pixels(&a, width, roots.clone()), pixels(&a, width, tips.clone()));
        let root_px = pixels(&root, width, roots.clone());
        let (tip_px, smooth_px) = (
            pixels(&tip, width, tips.clone()),
            pixels(&tip_smooth, width, tips.clone()),
        );
        // Near the roots the file's root look, near the tips its tip look: the same pixels as the curves drawn in that
        // look alone, to float rounding (1e-4 RMS of linear radiance).
        let (e_root, e_tip) = (rms(&a_root, &root_px), rms(&a_tip, &tip_px));
        // The roughness along the file is visible: the tip's colour with the root's roughness differs there.
        let e_rough = rms(&smooth_px, &tip_px);
        eprintln!("{case:?}: root RMS {e_root:e}, tip RMS {e_tip:e}, roughness changes the tips by RMS {e_rough:e}");
        assert!(e_root <= 1e-4 && e_tip <= 1e-4, "{case:?}: root {e_root}, tip {e_tip}");
        assert!(
            e_rough >= 20.0 * e_tip.max(1e-4),
            "{case:?}: roughness changes the tips by only {e_rough}"
        );
        // And the hue is the file's. Where hair is (the root and tip looks differ): near the roots the file's red shifts
        // the pixels toward red (more red or less blue, red gaining on blue) from what the tip's blue gives them, near
        // the tips toward blue, in every model
        // (the physical model's white R lobe dominates its single scattering, so its pixels stay near white: measured
        // blue / red 0.91 at the roots and 1.0 at the tips per fragment); Kajiya-Kay and the seed's Marschner, whose
        // colour multiplies the diffuse term, show the file's hue outright.
        let hair = |img: &[Vec3], other: &[Vec3]| -> (usize, Vec3, Vec3) {
            let px: Vec<(Vec3, Vec3)> = img
                .iter()
                .zip(other)
                .filter(|(x, y)| (**x - **y).length() > 0.02)
                .map(|(x, y)| (*x, *x - *y))
                .collect();
            (px.len(), px.iter().map(|p| p.0).sum(), px.iter().map(|p| p.1).sum())
        };
        let (n_red, red, redder) = hair(&a_root, &pixels(&tip, width, roots.clone()));
        let (n_blue, blue, bluer) = hair(&a_tip, &pixels(&root, width, tips.clone()));
        assert!(
            n_red >= 20 && n_blue >= 20,
            "{case:?}: {n_red} hair pixels near the roots, {n_blue} near the tips"
        );
        assert!(
            redder.x > redder.z && bluer.z > bluer.x,
            "{case:?}: the roots' change {redder}, the tips' {bluer}"
        );
        if case[0] != "physical" {
            assert!(
                red.x > 1.5 * red.z && blue.z > 1.5 * blue.x,
                "{case:?}: roots {red}, tips {blue}"
            );
        }
    }
}

#[test]
fn colour_and_roughness_along_a_usd_file_survive_export_and_reimport() {
    let dir = tempfile::tempdir().unwrap();
    let ramp = groom_of(dir.path(), "ramp");
    let s = groom::open(Some(&ramp), &[]).and_then(groom::scene).unwrap();
    for (cmd, name) in [("export-usd", "back.usda"), ("export-abc", "back.abc")] {
        let out = dir.path().join(name);
        let o = super::comb(&[cmd, ramp.to_str().unwrap(), "-o", out.to_str().unwrap()]);
        assert!(o.status.success(), "{cmd}: {}", super::stderr(&o));
        let text = std::fs::read_to_string(&ramp).unwrap().replace("ramp.usda", name);
        let again = super::write(dir.path(), &format!("{name}.ron"), &text);
        let back = groom::open(Some(&again), &[]).and_then(groom::scene).unwrap();
        assert_eq!(
            back.guides.point_color.len(),
            s.guides.point_color.len(),
            "{cmd}: colours"
        );
        assert_eq!(
            back.guides.point_roughness.len(),
            s.guides.point_roughness.len(),
            "{cmd}: roughness"
        );
        for (i, (a, b)) in s.guides.point_color.iter().zip(&back.guides.point_color).enumerate() {
            assert!(a.distance(*b) <= 1e-5, "{cmd}: colour {i}: {a} vs {b}");
        }
        for (i, (a, b)) in s
            .guides
            .point_roughness
            .iter()
            .zip(&back.guides.point_roughness)
            .enumerate()
        {
            assert!((a - b).abs() <= 1e-5, "{cmd}: roughness {i}: {a} vs {b}");
        }
    }
}
