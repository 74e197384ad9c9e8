//! USD export read back by Pixar's usd-core (tools/check_usd.py in the tools/ venv): validators, counts and points.

use super::{comb, stderr};
use comb::groom::import::{usd, RawCurves};
use glam::{Vec2, Vec3};
use std::path::{Path, PathBuf};

fn python() -> PathBuf {
    let p = super::repo().join(".venv/bin/python");
    assert!(
        p.exists(),
        "{} is missing: run tools/setup.sh (README's test command does)",
        p.display()
    );
    p
}

fn check(usda: &std::path::Path, curves: usize, points_json: &std::path::Path) -> serde_json::Value {
    let o = std::process::Command::new(python())
        .arg(super::repo().join("tools/check_usd.py"))
        .arg(usda)
        .args(["--expect-curves", &curves.to_string(), "--expect-points-json"])
        .arg(points_json)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "usd-core rejected {}: {}{}",
        usda.display(),
        String::from_utf8_lossy(&o.stdout),
        stderr(&o)
    );
    serde_json::from_slice(o.stdout.split(|b| *b == b'\n').find(|l| l.starts_with(b"{")).unwrap()).unwrap()
}

#[test]
fn guides_and_strands_read_back_through_usd_core() {
    let dir = tempfile::tempdir().unwrap();
    let overrides = [
        "--set",
        "guides.count=50",
        "--set",
        "strands.per_guide=4",
        "--set",
        "strands.vertices=6",
    ];
    let scene = comb::groom::bake(
        comb::groom::load::load_default(
            &overrides
                .iter()
                .skip(1)
                .step_by(2)
                .map(|s| s.to_string())
                .collect::<Vec<_>>(),
        )
        .unwrap(),
    )
    .unwrap();
    for (flag, name, curves, points) in [
        (
            None,
            "guides.usda",
            50,
            comb::export::curves::guide_curves(&scene).points,
        ),
        (
            Some("--strands"),
            "strands.usda",
            200,
            comb::export::curves::strand_curves(&scene).points,
        ),
    ] {
        let out = dir.path().join(name);
        let mut args = vec!["export-usd", "-o", out.to_str().unwrap()];
        args.extend(overrides);
        args.extend(flag);
        let o = comb(&args);
        assert!(o.status.success(), "{}", stderr(&o));
        let json = dir.path().join(format!("{name}.json"));
        let pts: Vec<[f32; 3]> = points.iter().map(|p| p.to_array()).collect();
        std::fs::write(&json, serde_json::to_string(&pts).unwrap()).unwrap();
        let report = check(&out, curves, &json);
        assert_eq!(report["ok"], true);
        assert_eq!(report["validation_errors"], 0);
        assert_eq!(report["points"].as_u64().unwrap() as usize, points.len());
    }
}

#[test]
fn blend_mode_strands_export_their_guides_and_weights_and_validate() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("blend.usda");
    let sets = [
        "--set",
        "guides.count=20",
        "--set",
        "strands.per_guide=3",
        "--set",
        "strands.vertices=5",
        "--set",
        "strands.mode=blend",
    ];
    let mut args = vec!["export-usd", "-o", out.to_str().unwrap(), "--strands"];
    args.extend(sets);
    let o = comb(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&out).unwrap();
    for name in ["primvars:groom_closest_guides", "primvars:groom_guide_weights"] {
        assert!(text.contains(name), "{name} is missing");
    }
    // usd-core reads it with zero validation errors; three weights per curve.
    let o = std::process::Command::new(python())
        .arg("-c")
        .arg("import sys; from pxr import Usd, UsdGeom; s = Usd.Stage.Open(sys.argv[1]); p = UsdGeom.PrimvarsAPI(s.GetPrimAtPath('/Groom/strands')).GetPrimvar('groom_guide_weights'); v = p.Get(); assert p.GetElementSize() == 3 and len(v) == 3 * 60, (p.GetElementSize(), len(v)); assert all(abs(sum(v[i:i+3]) - 1) < 1e-5 for i in range(0, len(v), 3)); print('ok')")
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "usd-core: {}{}",
        String::from_utf8_lossy(&o.stdout),
        stderr(&o)
    );
    let o = std::process::Command::new(python())
        .arg(super::repo().join("tools/check_usd.py"))
        .arg(&out)
        .arg("--expect-curves")
        .arg("60")
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "usd-core validation: {}{}",
        String::from_utf8_lossy(&o.stdout),
        stderr(&o)
    );
}

// USDA text read the way Pixar's parser reads it (issue 30 item 1; vendor/README.md): numbers, legacy type names,
// comments, located syntax errors. Each layer goes through comb's own import and through usd-core, and the two
// must agree.

/// comb's import of every BasisCurves prim of `layer` (counts, points in metres and Y-up, per-curve values), by prim path.
fn comb_curves(layer: &Path) -> comb::groom::Result<std::collections::BTreeMap<String, RawCurves>> {
    let opts = usd::Options {
        prim: None,
        scale: 1.0,
        strict: true,
        time: None,
    };
    Ok(usd::read(layer, "layer", &opts)?
        .into_iter()
        .map(|c| (c.name.strip_prefix("layer:").unwrap().to_string(), c))
        .collect())
}

/// usd-core's reading of the same prims: curve vertex counts and world points (the prim's transform, the stage's
/// metersPerUnit and upAxis applied as comb applies them), by prim path.
fn usd_core_curves(layer: &Path) -> serde_json::Value {
    let script = r#"
import json, sys
from pxr import Gf, Usd, UsdGeom
stage = Usd.Stage.Open(sys.argv[1])
meters = UsdGeom.GetStageMetersPerUnit(stage)
z_up = UsdGeom.GetStageUpAxis(stage) == "Z"
out = {}
for prim in stage.Traverse():
    if not prim.IsA(UsdGeom.BasisCurves):
        continue
    curves = UsdGeom.BasisCurves(prim)
    m = UsdGeom.Xformable(prim).ComputeLocalToWorldTransform(Usd.TimeCode.Default())
    points = []
    for p in curves.GetPointsAttr().Get():
        w = m.Transform(Gf.Vec3d(p))
        w = (w[0], w[2], -w[1]) if z_up else (w[0], w[1], w[2])
        points.append([c * meters for c in w])
    out[str(prim.GetPath())] = {"counts": list(curves.GetCurveVertexCountsAttr().Get()), "points": points}
print(json.dumps(out))
"#;
    let o = std::process::Command::new(python())
        .args(["-c", script])
        .arg(layer)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "usd-core cannot read {}: {}",
        layer.display(),
        stderr(&o)
    );
    serde_json::from_slice(&o.stdout).unwrap()
}

/// comb and usd-core read the same prims with the same counts and points (within float precision); returns comb's.
fn same_as_usd_core(layer: &Path) -> std::collections::BTreeMap<String, RawCurves> {
    let ours = comb_curves(layer).unwrap_or_else(|e| panic!("comb cannot read {}: {e}", layer.display()));
    let theirs = usd_core_curves(layer);
    let theirs = theirs.as_object().unwrap();
    assert_eq!(
        ours.keys().collect::<Vec<_>>(),
        theirs.keys().collect::<Vec<_>>(),
        "the BasisCurves prims"
    );
    for (path, c) in &ours {
        let t = &theirs[path];
        let counts: Vec<u32> = serde_json::from_value(t["counts"].clone()).unwrap();
        assert_eq!(c.counts, counts, "{path}: curveVertexCounts");
        let points: Vec<[f64; 3]> = serde_json::from_value(t["points"].clone()).unwrap();
        assert_eq!(c.points.len(), points.len(), "{path}: points");
        for (i, (a, b)) in c.points.iter().zip(&points).enumerate() {
            for k in 0..3 {
                let (a, b) = (a[k] as f64, b[k]);
                assert!(
                    (a - b).abs() <= 1e-6 * b.abs().max(1.0),
                    "{path}: points[{i}][{k}]: comb {a}, usd-core {b}"
                );
            }
        }
    }
    ours
}

/// The 1-based line and column (in characters) where `needle` first starts in `text`.
fn line_col(text: &str, needle: &str) -> (usize, usize) {
    let before = &text[..text
        .find(needle)
        .unwrap_or_else(|| panic!("{needle} is not in the text"))];
    let line = before.matches('\n').count() + 1;
    (line, before.rsplit('\n').next().unwrap().chars().count() + 1)
}

/// `text` without its comments (`/* */`, `//`, `#` after the header line); no string in the layers here holds one.
fn strip_comments(text: &str) -> String {
    let (header, mut rest) = text.split_once('\n').unwrap();
    let mut out = String::new();
    while let Some(c) = rest.chars().next() {
        if let Some(r) = rest.strip_prefix("/*") {
            rest = &r[r.find("*/").unwrap() + 2..];
            out.push(' ');
        } else if rest.starts_with("//") || rest.starts_with('#') {
            rest = &rest[rest.find('\n').unwrap_or(rest.len())..];
        } else {
            out.push(c);
            rest = &rest[c.len_utf8()..];
        }
    }
    format!("{header}\n{out}")
}

fn near(a: Vec3, b: [f32; 3]) -> bool {
    (a - Vec3::from(b)).abs().max_element() <= 1e-6 * Vec3::from(b).abs().max_element().max(1.0)
}

#[test]
fn usda_numbers_read_as_pixar_reads_them() {
    let dir = tempfile::tempdir().unwrap();
    // Every number form of Pixar's lexer (textFileFormat.ll): an empty fraction (`7.`), no integer part (`.5`),
    // exponents on either, `-0`, leading zeros; in metadata, xformOps, points, widths and colours.
    let text = r#"#usda 1.0
(
    metersPerUnit = 1.
    upAxis = "Y"
)
def Xform "Groom"
{
    double3 xformOp:translate = (.5, -.25, 1e-1)
    float3 xformOp:scale = (2., 2., 2.)
    uniform token[] xformOpOrder = ["xformOp:translate", "xformOp:scale"]
    def BasisCurves "hair"
    {
        uniform token type = "linear"
        int[] curveVertexCounts = [2, 3.]
        point3f[] points = [(.5, 7., -.5), (1e3, 1.e-1, 5e-3), (-0, 1E+1, 00.5), (-7., .5e1, 2.5E-1), (0, 1, 2)]
        float[] widths = [.5] (interpolation = "constant")
        color3f[] primvars:displayColor = [(.5, .25, 1.)] (interpolation = "constant")
        texCoord2f[] primvars:st = [(.25, .75), (1., 0.)] (interpolation = "uniform")
    }
}
"#;
    let layer = super::write(dir.path(), "numbers.usda", text);
    let curves = same_as_usd_core(&layer);
    let hair = &curves["/Groom/hair"];
    assert_eq!(hair.counts, [2, 3], "int[] takes 3. as 3, as usd-core does");
    let world = |p: [f32; 3]| (Vec3::from(p) * 2.0 + Vec3::new(0.5, -0.25, 0.1)).to_array();
    for (i, p) in [
        [0.5, 7.0, -0.5],
        [1000.0, 0.1, 0.005],
        [0.0, 10.0, 0.5],
        [-7.0, 5.0, 0.25],
        [0.0, 1.0, 2.0],
    ]
    .into_iter()
    .enumerate()
    {
        assert!(near(hair.points[i], world(p)), "points[{i}] = {}", hair.points[i]);
    }
    assert_eq!(hair.radius, [0.5, 0.5], "widths [.5] scaled by 2, halved");
    assert!(
        hair.color.iter().all(|c| near(*c, [0.5, 0.25, 1.0])),
        "{:?}",
        hair.color
    );
    assert_eq!(hair.uv, [Vec2::new(0.25, 0.25), Vec2::new(1.0, 1.0)], "v flipped");

    // A leading `+` (`+.5e-1`, `+1`) is read too, as openusd always read it; usd-core refuses it.
    let plus = text.replace("(.5, 7., -.5)", "(+.5e-1, +1, -.5)");
    let layer = super::write(dir.path(), "plus.usda", &plus);
    let p = comb_curves(&layer).unwrap()["/Groom/hair"].points[0];
    assert!(near(p, world([0.05, 1.0, -0.5])), "{p}");

    // inf, -inf and nan are numbers where Pixar reads them (floating point values): usd-core reads these widths,
    // comb reads them and refuses them as widths, naming the value. In an int[] they are a syntax error in both.
    for (word, shown) in [("inf", "= inf"), ("-inf", "= -inf"), ("nan", "= NaN")] {
        let bad = text.replace("widths = [.5]", &format!("widths = [{word}]"));
        let layer = super::write(dir.path(), &format!("w{word}.usda"), &bad);
        let e = comb_curves(&layer).unwrap_err().to_string();
        assert!(
            e.contains(&format!("widths at the root of curve 0 {shown}: widths must be finite")),
            "{e}"
        );
        let o = std::process::Command::new(python())
            .args([
                "-c",
                "import sys; from pxr import Usd, UsdGeom; s = Usd.Stage.Open(sys.argv[1]); print(UsdGeom.BasisCurves(s.GetPrimAtPath('/Groom/hair')).GetWidthsAttr().Get()[0])",
            ])
            .arg(&layer)
            .output()
            .unwrap();
        assert_eq!(
            String::from_utf8_lossy(&o.stdout).trim(),
            word,
            "usd-core: {}",
            stderr(&o)
        );
    }
    let bad = text.replace("[2, 3.]", "[2, inf]");
    let layer = super::write(dir.path(), "counts.usda", &bad);
    let e = comb_curves(&layer).unwrap_err().to_string();
    let (line, column) = line_col(&bad, "inf]");
    assert_eq!((line, column), (14, 39));
    assert!(
        e.starts_with(&format!(
            "layer:{line}:{column}: USDA syntax error: Expected a number (int), got `inf`"
        )),
        "{e}"
    );
}

#[test]
fn usda_legacy_type_names_read_as_pixar_reads_them() {
    // The legacy names of Pixar's value type registry (_AddLegacyTypesToRegistry, pxr/usd/sdf/schema.cpp): Vec*,
    // Point (double) / PointFloat, Normal / NormalFloat, Vector / VectorFloat, Color / ColorFloat, Quat*, Matrix*d,
    // Frame, Transform, PointIndex / EdgeIndex / FaceIndex.
    let dir = tempfile::tempdir().unwrap();
    let text = r#"#usda 1.0
(
    metersPerUnit = 1
    upAxis = "Z"
)
def Xform "Groom"
{
    Vec3d xformOp:translate = (1, 2, 3)
    Vec3f xformOp:scale = (2, 2, 2)
    uniform token[] xformOpOrder = ["xformOp:translate", "xformOp:scale"]
    def BasisCurves "vec"
    {
        uniform token type = "linear"
        PointIndex[] curveVertexCounts = [2]
        Vec3f[] points = [(0, 0, 0), (0, 0, 1)]
        Vec3f[] normals = [(1, 0, 0), (1, 0, 0)]
        ColorFloat[] primvars:displayColor = [(1, .5, .25)]
        Vec2f[] primvars:st = [(.25, .5)] (interpolation = "uniform")
        FaceIndex[] primvars:groom_group_id = [3] (interpolation = "uniform")
        Vec4f extra4 = (1, 2, 3, 4)
        Vec2i extra2i = (1, 2)
        Vec3h extra3h = (1, 2, 3)
        Quatf orient = (1, 0, 0, 0)
        Matrix4d extraMatrix = ((1, 0, 0, 0), (0, 1, 0, 0), (0, 0, 1, 0), (0, 0, 0, 1))
        Frame extraFrame = ((1, 0, 0, 0), (0, 1, 0, 0), (0, 0, 1, 0), (0, 0, 0, 1))
        EdgeIndex[] extraEdges = [0, 1]
    }
    def BasisCurves "point_float"
    {
        uniform token type = "linear"
        int[] curveVertexCounts = [2]
        PointFloat[] points = [(1, 0, 0), (1, 0, 1)]
        NormalFloat[] normals = [(0, 1, 0), (0, 1, 0)]
        VectorFloat[] primvars:groom_direction = [(0, 0, 1)] (interpolation = "uniform")
        Color[] primvars:displayColor = [(.5, .5, .5)]
        Vec2d[] primvars:st = [(.75, .5)] (interpolation = "uniform")
    }
    def BasisCurves "point_double"
    {
        uniform token type = "linear"
        int[] curveVertexCounts = [2]
        Point[] points = [(2, 0, 0), (2, 0, 1)]
        Normal[] normals = [(0, 1, 0), (0, 1, 0)]
        Vector[] primvars:groom_direction = [(0, 0, 1)] (interpolation = "uniform")
        Transform extraTransform = ((1, 0, 0, 0), (0, 1, 0, 0), (0, 0, 1, 0), (0, 0, 0, 1))
        Quatd extraQuat = (1, 0, 0, 0)
        Matrix3d extraMatrix3 = ((1, 0, 0), (0, 1, 0), (0, 0, 1))
    }
}
"#;
    let layer = super::write(dir.path(), "legacy.usda", text);
    let curves = same_as_usd_core(&layer);
    assert_eq!(curves.len(), 3);
    // Z-up: (x, y, z) -> (x, z, -y); translate (1, 2, 3), scale 2.
    let vec = &curves["/Groom/vec"];
    assert!(near(vec.points[1], [1.0, 5.0, -2.0]), "{}", vec.points[1]);
    assert!(near(vec.color[0], [1.0, 0.5, 0.25]));
    assert_eq!(vec.uv, [Vec2::new(0.25, 0.5)]);
    assert_eq!(vec.group, [3]);
    assert!(
        near(curves["/Groom/point_float"].color[0], [0.5, 0.5, 0.5]),
        "Color (double) reads as a colour"
    );
    assert_eq!(curves["/Groom/point_float"].uv, [Vec2::new(0.75, 0.5)]);
    assert!(near(curves["/Groom/point_double"].points[0], [5.0, 3.0, -2.0]));
    // A name neither registry knows is refused (usd-core keeps its value as unparsed text, which comb has no use
    // for), naming it and where its value starts.
    let bad = text.replace("Vec3f[] points", "Vec3g[] points");
    let layer = super::write(dir.path(), "unknown.usda", &bad);
    let e = comb_curves(&layer).unwrap_err().to_string();
    let (line, column) = line_col(&bad, "[(0, 0, 0), (0, 0, 1)]");
    assert!(
        e.starts_with(&format!(
            "layer:{line}:{column}: USDA syntax error: Cannot parse value for unrecognized type: Vec3g"
        )),
        "{e}"
    );
}

#[test]
fn usda_comments_and_line_breaks_between_tokens_read_as_pixar_reads_them() {
    // `#`, `//` and `/* */` comments between tokens, inside metadata, arrays and tuples, and line breaks inside
    // them, everywhere usd-core reads them.
    let dir = tempfile::tempdir().unwrap();
    let text = r#"#usda 1.0
# a comment line after the header
(   // the layer's metadata
    upAxis = /* inline */ "Y" # trailing
    metersPerUnit = 1 // trailing
    /* a block
       comment over lines */
)
// between prims
def /* c */ Xform /* c */ "Groom" /* c */ ( /* c */ ) /* c */ {
    double3 /* c */ xformOp:translate /* c */ = /* c */ ( /* c */ 1 /* c */ , /* c */ 2 , 3 /* c */ ) # c
    uniform token[] xformOpOrder = [ # c
        "xformOp:translate" /* c */ , // c
    ] // c
    def BasisCurves "hair" # c
    { # c
        uniform token type = "linear" # c
        int[] curveVertexCounts = [ # c
            2, // c
            /* c */ 3 /* c */
        ]
        point3f[] points = [
            ( .5 , 7. , -.5 ) , # c
            ( # c
              0, // c
              1e-1 /* c */ , 2.5E1 ) ,
            (0, 0, 0), (0, 1, 0), /* c */ (0, 2., 0) , // a trailing comma
        ]
        float[] widths = [.5] ( # c
            interpolation = "constant" // c
        ) # c
    } # c
} // end
"#;
    let layer = super::write(dir.path(), "comments.usda", text);
    let curves = same_as_usd_core(&layer);
    let hair = &curves["/Groom/hair"];
    assert_eq!(hair.counts, [2, 3]);
    assert!(near(hair.points[0], [1.5, 9.0, 2.5]), "{}", hair.points[0]);
    assert!(near(hair.points[1], [1.0, 2.1, 28.0]), "{}", hair.points[1]);
    assert!(near(hair.points[4], [1.0, 4.0, 3.0]), "{}", hair.points[4]);
    assert_eq!(hair.radius, [0.25, 0.25]);
    // Without the comments the layer reads the same: they were skipped, not read as values.
    let bare = strip_comments(text);
    assert!(!bare[10..].contains(['#', '/']), "{bare}");
    let bare = super::write(dir.path(), "bare.usda", &bare);
    assert_eq!(comb_curves(&bare).unwrap()["/Groom/hair"].points, hair.points);
    assert_eq!(same_as_usd_core(&bare).len(), 1);
}

/// A layer shaped like Pixar's `extras/usd/examples/usdGeomExamples/basisCurves.usda` (which comb reads): a
/// triple-quoted doc, `{` on the prim's line, empty metadata `()`, Xforms and Scopes, `.5` widths with their
/// metadata after the value, trailing blanks, no metersPerUnit (USD's fallback: centimetres).
const PIXAR_SHAPED: &str = r#"#usda 1.0

(
    upAxis = "Y"
    doc = """Curves of each type and basis, in the shape of Pixar's basisCurves.usda
             example: tubes and ribbons, constant and varying widths."""
)


def Xform "Linear" {
    uniform token[] xformOpOrder = ["xformOp:translate"]
    float3 xformOp:translate = (0, 9, 0)
    def Scope "Tubes"{
        def BasisCurves "ConstantWidth" (){
            uniform token[] xformOpOrder = ["xformOp:translate"]
            float3 xformOp:translate = (3, 0, 0)

            uniform token type = "linear"
            int[] curveVertexCounts = [7]
            point3f[] points = [(0, 0, 0), (.5, 1, 0), (1, 2, .25), (0, 3., 0), (-1, 4, 0), (-1.5, 5, 0), (0, 6, 0)]
            float[] widths = [.5] (interpolation = "constant") 
            color3f[] primvars:displayColor = [(1, 0, 0)]
        }
        def BasisCurves "VaryingWidth" (){
            uniform token[] xformOpOrder = ["xformOp:translate"]
            float3 xformOp:translate = (6, 0, 0)

            uniform token type = "linear"
            int[] curveVertexCounts = [7]
            point3f[] points = [(0, 0, 0), (1, 1, 0), (1, 2, 0), (0, 3, 0), (-1, 4, 0), (-1, 5, 0), (0, 6, 0)]
            float[] widths = [.25, .5, .5, .8, .5, .5, 0] (interpolation = "varying")
            color3f[] primvars:displayColor = [(0, 0, 1)]
        }
    }
    def Scope "Ribbons"{
        def BasisCurves "VaryingWidth" (){
            uniform token[] xformOpOrder = ["xformOp:translate"]
            float3 xformOp:translate = (12, 0, 0)

            uniform token type = "linear"
            int[] curveVertexCounts = [7]
            point3f[] points = [(0, 0, 0), (1, 1, 0), (1, 2, 0), (0, 3, 0), (-1, 4, 0), (-1, 5, 0), (0, 6, 0)]
            float[] widths = [.1, .5, .5, .8, .5, .5, 0] (interpolation = "varying") 
            normal3f[] normals = [(1, 0, 0), (.98, 0, .44), (.98, 0, .44), (.707, 0, .707), (.98, 0, .44), (.98, 0, .44), (1, 0, 0)] (interpolation = "varying")
            color3f[] primvars:displayColor = [(0, 1, 0)]
        }
    }
}



def Scope "Cubic"{
    def Scope "Tubes" {
        def BasisCurves "Bezier" (){
            uniform token[] xformOpOrder = ["xformOp:translate"]
            float3 xformOp:translate = (3, 0, 0)

            uniform token type = "cubic"
            uniform token basis = "bezier"
            int[] curveVertexCounts = [7]
            point3f[] points = [(0, 0, 0), (1, 1, 0), (1, 2, 0), (0, 3, 0), (-1, 4, 0), (-1, 5, 0), (0, 6, 0)]
            float[] widths = [.5] (interpolation = "constant")
            color3f[] primvars:displayColor = [(1, 0, 0)]
        }
        def BasisCurves "Bspline" (){
            uniform token[] xformOpOrder = ["xformOp:translate"]
            float3 xformOp:translate = (6, 0, 0)

            uniform token type = "cubic"
            uniform token basis = "bspline"
            int[] curveVertexCounts = [7]
            point3f[] points = [(0, 0, 0), (1, 1, 0), (1, 2, 0), (0, 3, 0), (-1, 4, 0), (-1, 5, 0), (0, 6, 0)]
            float[] widths = [.5] (interpolation = "constant")
        }
        def BasisCurves "CatmullRom" (){
            uniform token[] xformOpOrder = ["xformOp:translate"]
            float3 xformOp:translate = (9, 0, 0)

            uniform token type = "cubic"
            uniform token basis = "catmullRom"
            uniform token wrap = "pinned"
            int[] curveVertexCounts = [4, 3]
            point3f[] points = [(0, 0, 0), (1, 1, 0), (1, 2, 0), (0, 3, 0), (-1, 4, 0), (-1, 5, 0), (0, 6, 0)]
            float[] widths = [.5] (interpolation = "constant")
        }
    }
}
"#;

#[test]
fn a_layer_shaped_like_pixars_basis_curves_example_reads_as_usd_core_reads_it() {
    let dir = tempfile::tempdir().unwrap();
    let layer = super::write(dir.path(), "basisCurves.usda", PIXAR_SHAPED);
    let curves = same_as_usd_core(&layer);
    assert_eq!(curves.len(), 6);
    // Centimetres: (0.5, 1, 0) + (3, 0, 0) + (0, 9, 0) = (3.5, 10, 0) cm; widths [.5] cm, radius 0.0025 m.
    let tube = &curves["/Linear/Tubes/ConstantWidth"];
    assert!(near(tube.points[1], [0.035, 0.1, 0.0]), "{}", tube.points[1]);
    assert!(near(tube.points[2], [0.04, 0.11, 0.0025]), "{}", tube.points[2]);
    assert_eq!(tube.radius, [0.0025]);
    assert_eq!(
        curves["/Linear/Tubes/VaryingWidth"].radius,
        [0.00125],
        "the root's varying width"
    );
    assert_eq!(curves["/Cubic/Tubes/CatmullRom"].counts, [4, 3]);

    // And through `comb check`, as a groom's guides.source.
    let groom = super::write(
        dir.path(),
        "g.ron",
        &format!(
            "(\n    version: 1,\n    scalp: (mesh: \"{}\", hair_map: None),\n    guides: (source: Some(\"basisCurves.usda\"), control_points: 6),\n    outputs: (width: 96, height: 64),\n)\n",
            super::repo().join("assets/sphere.glb").display()
        ),
    );
    let o = comb(&["check", groom.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("basisCurves.usda: 7 curves, 42 points"),
        "{}",
        stderr(&o)
    );
}

/// Where usd-core's text parser stops in `layer`: (line, column), or None when it reads it.
fn usd_core_error_at(layer: &Path) -> Option<(usize, usize)> {
    let o = std::process::Command::new(python())
        .args([
            "-c",
            "import re, sys\nfrom pxr import Sdf\ntry:\n    Sdf.Layer.FindOrOpen(sys.argv[1]); print('ok')\nexcept Exception as e:\n    m = re.search(r'\\.usda:(\\d+):(\\d+):', str(e)); print(m.group(1), m.group(2))",
        ])
        .arg(layer)
        .output()
        .unwrap();
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{out}{}", stderr(&o));
    let mut words = out.split_whitespace();
    match words.next() {
        Some("ok") => None,
        Some(line) => Some((line.parse().unwrap(), words.next().unwrap().parse().unwrap())),
        None => panic!("usd-core said nothing: {}", stderr(&o)),
    }
}

#[test]
fn usda_syntax_errors_name_file_line_and_column_where_usd_core_does() {
    let dir = tempfile::tempdir().unwrap();
    let points = "[(0, 0, 0), (1, 1, 0), (1, 2, 0)";
    // (what, the text it replaces, the broken text, where the error is: the first text of the broken one there)
    let cases = [
        ("a missing comma", "(1, 1, 0)", "(1 1, 0)", "1, 0), (1, 2, 0)"),
        ("two commas", "(1, 1, 0)", "(1,, 1, 0)", ", 1, 0), (1, 2, 0)"),
        ("`1..5`: 1. then .5", "(1, 1, 0)", "(1..5, 1, 0)", ".5, 1, 0)"),
        ("a semicolon", "(1, 1, 0)", "(1; 1, 0)", "; 1, 0)"),
        (
            "a second brace",
            "def Scope \"Ribbons\"{",
            "def Scope \"Ribbons\"{{",
            "{\n        def BasisCurves",
        ),
    ];
    for (what, from, to, at) in cases {
        // Break the first occurrence after the "VaryingWidth" tube's points begin.
        let start = PIXAR_SHAPED.find("(6, 0, 0)").unwrap();
        let start = start
            + PIXAR_SHAPED[start..]
                .find(if from.starts_with('(') { points } else { from })
                .unwrap();
        let i = start + PIXAR_SHAPED[start..].find(from).unwrap();
        let bad = format!("{}{}{}", &PIXAR_SHAPED[..i], to, &PIXAR_SHAPED[i + from.len()..]);
        let (line, column) = line_col(&bad[i..], at);
        let (line, column) = {
            let (l0, c0) = line_col(&bad, &bad[i..]);
            (l0 + line - 1, if line == 1 { c0 + column - 1 } else { column })
        };
        let layer = super::write(dir.path(), "broken.usda", &bad);
        assert_eq!(usd_core_error_at(&layer), Some((line, column)), "{what}: usd-core");
        let e = comb_curves(&layer).unwrap_err().to_string();
        assert!(
            e.starts_with(&format!("layer:{line}:{column}: USDA syntax error: ")),
            "{what}: want layer:{line}:{column}, got {e}"
        );
    }

    // Through the CLI the file is named as the groom names it: `file:line:column: message`, exit 2.
    let bad = PIXAR_SHAPED.replace("widths = [.25, .5,", "widths = [.25 .5,");
    let (line, column) = line_col(&bad, ".5, .5, .8, .5, .5, 0] (interpolation = \"varying\")\n");
    super::write(dir.path(), "broken.usda", &bad);
    assert_eq!(usd_core_error_at(&dir.path().join("broken.usda")), Some((line, column)));
    let groom = super::write(
        dir.path(),
        "g.ron",
        &format!(
            "(\n    version: 1,\n    scalp: (mesh: \"{}\", hair_map: None),\n    guides: (source: Some(\"broken.usda\")),\n)\n",
            super::repo().join("assets/sphere.glb").display()
        ),
    );
    let o = comb(&["check", groom.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains(&format!(
            "broken.usda:{line}:{column}: USDA syntax error: Expected ',' or ']' after an element, got the number .5"
        )),
        "{}",
        stderr(&o)
    );

    // A broken sublayer is left out of the stage, as usd-core leaves it out, with a warning naming its line:column.
    let sub = super::write(
        dir.path(),
        "sub.usda",
        "#usda 1.0\nover \"Linear\"\n{\n    double3 x = (1 1, 0)\n}\n",
    );
    assert_eq!(usd_core_error_at(&sub), Some((4, 20)));
    let root = PIXAR_SHAPED.replacen("(\n", "(\n    subLayers = [@sub.usda@]\n", 1);
    let root = super::write(dir.path(), "root.usda", &root);
    let opts = usd::Options {
        prim: None,
        scale: 1.0,
        strict: true,
        time: None,
    };
    assert_eq!(usd::read(&root, "root.usda", &opts).unwrap().len(), 6);
    let groom = std::fs::read_to_string(&groom)
        .unwrap()
        .replace("broken.usda", "root.usda");
    let groom = super::write(dir.path(), "g.ron", &groom);
    let o = comb(&["check", groom.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("sub.usda:4:20: Expected ',' or ')'"),
        "{}",
        stderr(&o)
    );

    // Text that is not UTF-8 is located at its first bad byte.
    let mut bytes = PIXAR_SHAPED.as_bytes().to_vec();
    let i = PIXAR_SHAPED.find("\"Tubes\"").unwrap() + 2;
    bytes[i] = 0xff;
    let (line, column) = line_col(PIXAR_SHAPED, "ubes\"{");
    let layer = dir.path().join("latin.usda");
    std::fs::write(&layer, bytes).unwrap();
    let e = comb_curves(&layer).unwrap_err().to_string();
    assert!(
        e.starts_with(&format!(
            "layer:{line}:{column}: USDA syntax error: layer is not valid UTF-8"
        )),
        "{e}"
    );
}

// The scalp from USD (issue 30 item 4): `scalp.mesh` names a stage, `scalp.prim` its Mesh.

/// The groom file text of the default groom with its scalp from `mesh` (`prim` when given) and `extra` fields.
fn usd_scalp_groom(dir: &Path, mesh: &Path, prim: Option<&str>, extra: &str) -> PathBuf {
    let prim = prim.map_or("None".to_string(), |p| format!("Some(\"{p}\")"));
    super::write(
        dir,
        "usd_scalp.ron",
        &format!(
            "(\n    version: 1,\n    scalp: (mesh: \"{}\", prim: {prim}, hair_map: None),\n    guides: (count: 30),\n    strands: (per_guide: 2, vertices: 6),\n    outputs: (width: 64, height: 48),\n{extra}\n)\n",
            mesh.display()
        ),
    )
}

fn load_scalp(groom: &Path) -> comb::groom::Result<comb::groom::mesh::Mesh> {
    load_scalp_with(groom, &[])
}

fn load_scalp_with(groom: &Path, overrides: &[&str]) -> comb::groom::Result<comb::groom::mesh::Mesh> {
    let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    let input = comb::groom::open(Some(groom), &overrides)?;
    comb::groom::load_mesh(input.groom())
}

fn assert_same_mesh(a: &comb::groom::mesh::Mesh, b: &comb::groom::mesh::Mesh, what: &str) {
    assert_eq!(a.indices, b.indices, "{what}: indices");
    assert_eq!(a.positions.len(), b.positions.len(), "{what}: vertices");
    let close = |x: &[f32], y: &[f32]| x.iter().zip(y).all(|(x, y)| (x - y).abs() <= 1e-5);
    for i in 0..a.positions.len() {
        assert!(
            close(&a.positions[i].to_array(), &b.positions[i].to_array()),
            "{what}: position {i}"
        );
        assert!(
            close(&a.normals[i].to_array(), &b.normals[i].to_array()),
            "{what}: normal {i}"
        );
        assert!(close(&a.uvs[i].to_array(), &b.uvs[i].to_array()), "{what}: uv {i}");
        assert!(
            close(&a.base_color[i].to_array(), &b.base_color[i].to_array()),
            "{what}: colour {i}"
        );
    }
}

/// usd-core's word on the stage's Mesh at `prim`: its topology valid, and its point count.
fn usd_core_mesh(layer: &Path, prim: &str) -> serde_json::Value {
    let script = r#"
import json, sys
from pxr import Usd, UsdGeom
stage = Usd.Stage.Open(sys.argv[1])
mesh = UsdGeom.Mesh(stage.GetPrimAtPath(sys.argv[2]))
counts = mesh.GetFaceVertexCountsAttr().Get()
indices = mesh.GetFaceVertexIndicesAttr().Get()
points = mesh.GetPointsAttr().Get()
ok, why = UsdGeom.Mesh.ValidateTopology(indices, counts, len(points))
st = UsdGeom.PrimvarsAPI(mesh).GetPrimvar("st")
print(json.dumps({"valid": bool(mesh) and ok, "why": why, "points": len(points), "faces": len(counts),
                  "st": st.GetInterpolation() if st else None}))
"#;
    let o = std::process::Command::new(python())
        .args(["-c", script])
        .arg(layer)
        .arg(prim)
        .output()
        .unwrap();
    assert!(o.status.success(), "usd-core: {}", stderr(&o));
    serde_json::from_slice(&o.stdout).unwrap()
}

#[test]
fn the_scene_export_reads_back_as_its_own_scalp() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("scene.usda");
    let o = comb(&[
        "export-usd",
        "-o",
        out.to_str().unwrap(),
        "--scene",
        "--set",
        "guides.count=30",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let original = comb::groom::load_mesh(&comb::groom::load::load_default(&[]).unwrap()).unwrap();
    let groom = usd_scalp_groom(dir.path(), &out, Some("/Groom/scalp"), "");
    let read = load_scalp(&groom).unwrap();
    assert_same_mesh(&original, &read, "the exported scalp");
    // The stage's only Mesh is found without scalp.prim.
    let found = load_scalp(&usd_scalp_groom(dir.path(), &out, None, "")).unwrap();
    assert_same_mesh(&original, &found, "the only Mesh");
    let core = usd_core_mesh(&out, "/Groom/scalp");
    assert_eq!(core["valid"], true, "{core}");
    assert_eq!(core["points"].as_u64().unwrap() as usize, original.positions.len());
    // And it renders as the scalp (guides grown on it).
    let groom = usd_scalp_groom(dir.path(), &out, Some("/Groom/scalp"), "");
    let exr = dir.path().join("usd_scalp.exr");
    let o = comb(&["render", groom.to_str().unwrap(), "-o", exr.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(exr.exists());
}

#[test]
fn the_scene_export_writes_the_material_colour_and_reads_it_back() {
    // A quad with a colour factor on every vertex: displayColor at vertex interpolation, read back as the factor.
    let mesh = comb::groom::mesh::Mesh {
        positions: vec![
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
        ],
        normals: vec![Vec3::Z; 4],
        uvs: vec![
            Vec2::new(0.0, 1.0),
            Vec2::new(1.0, 1.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(0.0, 0.0),
        ],
        indices: vec![0, 1, 2, 0, 2, 3],
        base_color: vec![glam::Vec4::new(0.25, 0.5, 0.125, 1.0); 4],
        textured: vec![0.0; 4],
        texture: None,
        animation: None,
    };
    let (camera, light) = (
        comb::groom::schema::Camera::default(),
        comb::groom::schema::Light::default(),
    );
    let shot = comb::export::usd::Shot {
        mesh: &mesh,
        camera: &camera,
        light: &light,
        aspect: 1.5,
    };
    let info = comb::export::usd::StageInfo {
        prim_name: "guides".into(),
        meters_per_unit: 1.0,
        doc: String::new(),
    };
    let text = comb::export::usd::to_usda(&comb::export::usd::Curves::default(), &info, Some(&shot));
    let dir = tempfile::tempdir().unwrap();
    let file = super::write(dir.path(), "quad.usda", &text);
    let read = load_scalp(&usd_scalp_groom(dir.path(), &file, Some("/Groom/scalp"), "")).unwrap();
    assert_same_mesh(&mesh, &read, "the quad");
    // scalp.use_material: false reads no colour.
    let groom = usd_scalp_groom(dir.path(), &file, Some("/Groom/scalp"), "");
    let plain = load_scalp_with(&groom, &["scalp.use_material=false"]).unwrap();
    assert!(plain.base_color.iter().all(|c| c.w == 0.0));
    let text = text.replace("displayColor", "otherColor");
    let file = super::write(dir.path(), "plain.usda", &text);
    let read = load_scalp(&usd_scalp_groom(dir.path(), &file, Some("/Groom/scalp"), "")).unwrap();
    assert!(
        read.base_color.iter().all(|c| c.w == 0.0),
        "no displayColor: no material"
    );
}

/// A Mesh prim under an Xform, with `body` lines inside it.
fn mesh_layer(up: &str, meters: f64, xform: &str, body: &str) -> String {
    format!(
        "#usda 1.0\n(\n    upAxis = \"{up}\"\n    metersPerUnit = {meters}\n)\n\ndef Xform \"Head\"\n{{\n{xform}\n    def Mesh \"skin\"\n    {{\n{body}\n    }}\n}}\n"
    )
}

#[test]
fn a_usd_scalp_honours_transforms_units_up_axis_polygons_and_face_varying_st() {
    let dir = tempfile::tempdir().unwrap();
    // One quad and one triangle, centimetres, Z-up, translated by (0, 0, 100) cm; st per face corner.
    let body = r#"        int[] faceVertexCounts = [4, 3]
        int[] faceVertexIndices = [0, 1, 2, 3, 1, 4, 2]
        point3f[] points = [(0, 0, 0), (100, 0, 0), (100, 100, 0), (0, 100, 0), (200, 50, 0)]
        texCoord2f[] primvars:st = [(0, 0), (1, 0), (1, 1), (0, 1), (0.5, 0.5), (0.25, 0.25), (0.75, 0.75)] (
            interpolation = "faceVarying"
        )"#;
    let xform =
        "    double3 xformOp:translate = (0, 0, 100)\n    uniform token[] xformOpOrder = [\"xformOp:translate\"]";
    let file = super::write(dir.path(), "head.usda", &mesh_layer("Z", 0.01, xform, body));
    let m = load_scalp(&usd_scalp_groom(dir.path(), &file, None, "")).unwrap();
    // 3 triangles, fanned; point 1 and 2 split (their st differs between the two faces): 7 vertices.
    assert_eq!(m.triangle_count(), 3);
    assert_eq!(m.positions.len(), 7);
    // Z-up (x, y, z) -> (x, z, -y), centimetres -> metres: point 2 (100, 100, 0) + (0, 0, 100) is (1, 1, -1).
    assert!(
        m.positions.iter().any(|p| p.distance(Vec3::new(1.0, 1.0, -1.0)) < 1e-6),
        "{:?}",
        m.positions
    );
    // Smooth normals of a flat mesh lying in USD's XY plane point up (+Y in comb's frame).
    assert!(m.normals.iter().all(|n| n.distance(Vec3::Y) < 1e-5), "{:?}", m.normals);
    // Triangles keep USD's counter-clockwise winding about their normal.
    for t in m.indices.chunks(3) {
        let [a, b, c] = [t[0], t[1], t[2]].map(|i| m.positions[i as usize]);
        assert!((b - a).cross(c - a).dot(Vec3::Y) > 0.0, "winding");
    }
    // The quad's third corner has st (1, 1): v flipped to comb's top-left origin.
    assert!(
        m.uvs.contains(&Vec2::new(1.0, 0.0)) && m.uvs.contains(&Vec2::new(0.75, 0.25)),
        "{:?}",
        m.uvs
    );

    // leftHanded orientation flips the winding (and the smooth normals).
    let left = mesh_layer(
        "Z",
        0.01,
        xform,
        &format!("        uniform token orientation = \"leftHanded\"\n{body}"),
    );
    let file = super::write(dir.path(), "left.usda", &left);
    let l = load_scalp(&usd_scalp_groom(dir.path(), &file, None, "")).unwrap();
    assert!(l.normals.iter().all(|n| n.distance(-Vec3::Y) < 1e-5));
    for t in l.indices.chunks(3) {
        let [a, b, c] = [t[0], t[1], t[2]].map(|i| l.positions[i as usize]);
        assert!((b - a).cross(c - a).dot(-Vec3::Y) > 0.0, "left-handed winding");
    }
}

#[test]
fn bad_usd_scalps_are_errors_that_name_the_prim_and_the_index() {
    let dir = tempfile::tempdir().unwrap();
    let good = "        int[] faceVertexCounts = [3]\n        int[] faceVertexIndices = [0, 1, 2]\n        point3f[] points = [(0, 0, 0), (1, 0, 0), (0, 1, 0)]";
    let cases = [
        ("index", good.replace("[0, 1, 2]", "[0, 1, 7]"), "faceVertexIndices[2] = 7 is outside the 3 points"),
        ("count", good.replace("Counts = [3]", "Counts = [2]"), "faceVertexCounts[0] = 2"),
        ("sum", good.replace("Counts = [3]", "Counts = [3, 3]"), "sum to 6 corners"),
        (
            "st",
            format!("{good}\n        texCoord2f[] primvars:st = [(0, 0), (1, 0)] (\n            interpolation = \"vertex\"\n        )"),
            "primvars:st: 2 values at Vertex interpolation; the mesh needs 3",
        ),
        (
            "st_index",
            format!("{good}\n        texCoord2f[] primvars:st = [(0, 0)] (\n            interpolation = \"vertex\"\n        )\n        int[] primvars:st:indices = [0, 0, 5]"),
            "primvars:st:indices[2] = 5 is outside its 1 values",
        ),
    ];
    for (what, body, says) in cases {
        let file = super::write(dir.path(), &format!("{what}.usda"), &mesh_layer("Y", 1.0, "", &body));
        let groom = usd_scalp_groom(dir.path(), &file, None, "");
        let e = load_scalp(&groom).unwrap_err().to_string();
        assert!(e.contains("/Head/skin") && e.contains(says), "{what}: {e}");
        let o = comb(&["check", groom.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(2), "{what}: {}", stderr(&o));
    }
    // Two meshes and no scalp.prim: both listed. scalp.prim naming a non-Mesh or nothing: said.
    let two = mesh_layer(
        "Y",
        1.0,
        &format!("    def Mesh \"other\"\n    {{\n{good}\n    }}"),
        good,
    );
    let file = super::write(dir.path(), "two.usda", &two);
    let e = load_scalp(&usd_scalp_groom(dir.path(), &file, None, ""))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("2 Mesh prims") && e.contains("/Head/other") && e.contains("/Head/skin"),
        "{e}"
    );
    assert!(load_scalp(&usd_scalp_groom(dir.path(), &file, Some("/Head/other"), "")).is_ok());
    let e = load_scalp(&usd_scalp_groom(dir.path(), &file, Some("/Head"), ""))
        .unwrap_err()
        .to_string();
    assert!(e.contains("is a Xform, not a Mesh"), "{e}");
    let e = load_scalp(&usd_scalp_groom(dir.path(), &file, Some("/Nowhere"), ""))
        .unwrap_err()
        .to_string();
    assert!(e.contains("no such prim"), "{e}");
    let none = "#usda 1.0\ndef Xform \"Empty\"\n{\n}\n";
    let file = super::write(dir.path(), "none.usda", none);
    let e = load_scalp(&usd_scalp_groom(dir.path(), &file, None, ""))
        .unwrap_err()
        .to_string();
    assert!(e.contains("no UsdGeomMesh"), "{e}");
}

#[test]
fn widths_and_colours_along_the_curves_survive_export_usd_and_export_abc() {
    let dir = tempfile::tempdir().unwrap();
    let s = super::gpu::per_vertex_look_scene(dir.path(), "");
    let groom = dir.path().join("trunks.ron");
    assert!(!s.guides.point_radius.is_empty() && !s.guides.point_color.is_empty());
    for (cmd, name) in [("export-usd", "back.usda"), ("export-abc", "back.abc")] {
        let out = dir.path().join(name);
        let o = comb(&[cmd, groom.to_str().unwrap(), "-o", out.to_str().unwrap()]);
        assert!(o.status.success(), "{cmd}: {}", stderr(&o));
        // The written guides (Catmull-Rom through their control points) read back at the same control points.
        let text = std::fs::read_to_string(&groom).unwrap().replace("trunks.usda", name);
        let again = super::write(dir.path(), &format!("{name}.ron"), &text);
        let back = comb::groom::open(Some(&again), &[])
            .and_then(comb::groom::scene)
            .unwrap();
        assert_eq!(back.guides.count(), s.guides.count(), "{cmd}");
        for (i, (a, b)) in s.guides.point_radius.iter().zip(&back.guides.point_radius).enumerate() {
            assert!((a - b).abs() <= 1e-6, "{cmd}: radius {i}: {a} vs {b}");
        }
        for (i, (a, b)) in s.guides.point_color.iter().zip(&back.guides.point_color).enumerate() {
            assert!(a.distance(*b) <= 1e-6, "{cmd}: colour {i}: {a} vs {b}");
        }
    }
    // The strands export their radius at every vertex (the file's, not the taper).
    let out = dir.path().join("strands.usda");
    let o = comb(&[
        "export-usd",
        groom.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--strands",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let curves = comb::export::curves::strand_curves(&s);
    let strands = comb::twin::interpolate::interpolate(
        &s.guides,
        &comb::twin::interpolate::InterpolateParams::from_groom(&s.loaded.groom),
    );
    assert_eq!(curves.widths.len(), strands.vertex_radius.len());
    assert!(curves
        .widths
        .iter()
        .zip(&strands.vertex_radius)
        .all(|(w, r)| *w == 2.0 * r));
    assert_eq!(curves.vertex_colors.len(), curves.points.len());
}
