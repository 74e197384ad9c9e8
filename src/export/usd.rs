//! USD export: guides or interpolated strands in, a `.usda` stage with one UsdGeomBasisCurves prim (Catmull-Rom, pinned) out.
//!
//! The curves are `type = "cubic"`, `basis = "catmullRom"`, `wrap = "pinned"` so every
//! curve passes through its root and its tip, like comb's own Catmull-Rom. Widths are
//! per vertex (2 x radius, tapering to the tip as comb draws them), `displayColor` is
//! per curve (linear, with the strand's colour variation), and the root UV is the
//! `primvars:st` primvar (uniform: one per curve).

use std::fmt::Write;

/// Curves to export, vertex counts per curve and flat point list.
#[derive(Clone, Debug, Default)]
pub struct Curves {
    /// Vertices of each curve.
    pub vertex_counts: Vec<u32>,
    /// All points, curve-major.
    pub points: Vec<glam::Vec3>,
    /// Width at each point.
    pub widths: Vec<f32>,
    /// Linear RGB colour of each curve.
    pub colors: Vec<glam::Vec3>,
    /// Root UV of each curve.
    pub root_uvs: Vec<glam::Vec2>,
}

/// Stage metadata.
#[derive(Clone, Debug)]
pub struct StageInfo {
    /// Name of the curves prim under `/Groom`.
    pub prim_name: String,
    /// `metersPerUnit` of the stage.
    pub meters_per_unit: f64,
    /// Free text written as the stage's `doc`.
    pub doc: String,
}

fn f(x: f32) -> String {
    // Shortest round-trip representation; USD parses it back exactly.
    let s = format!("{x}");
    if s.contains('.') || s.contains('e') || s.contains("inf") || s.contains("NaN") { s } else { format!("{s}.0") }
}

/// Render a `.usda` stage as text.
pub fn to_usda(curves: &Curves, info: &StageInfo) -> String {
    let mut s = String::with_capacity(64 + curves.points.len() * 40);
    let _ = writeln!(s, "#usda 1.0");
    let _ = writeln!(s, "(");
    let _ = writeln!(s, "    defaultPrim = \"Groom\"");
    let _ = writeln!(s, "    doc = \"{}\"", info.doc.replace('\\', "\\\\").replace('"', "\\\""));
    let _ = writeln!(s, "    metersPerUnit = {}", info.meters_per_unit);
    let _ = writeln!(s, "    upAxis = \"Y\"");
    let _ = writeln!(s, ")");
    let _ = writeln!(s);
    let _ = writeln!(s, "def Xform \"Groom\" (\n    kind = \"component\"\n)\n{{");
    let _ = writeln!(s, "    def BasisCurves \"{}\"\n    {{", info.prim_name);
    let _ = writeln!(s, "        uniform token type = \"cubic\"");
    let _ = writeln!(s, "        uniform token basis = \"catmullRom\"");
    let _ = writeln!(s, "        uniform token wrap = \"pinned\"");
    let join = |items: Vec<String>| items.join(", ");
    let _ = writeln!(s, "        int[] curveVertexCounts = [{}]", join(curves.vertex_counts.iter().map(|c| c.to_string()).collect()));
    let _ = writeln!(s, "        point3f[] points = [{}]", join(curves.points.iter().map(|p| format!("({}, {}, {})", f(p.x), f(p.y), f(p.z))).collect()));
    // Extent as UsdGeom.BasisCurves.ComputeExtent has it: points padded by half the widest width.
    let pad = curves.widths.iter().fold(0.0f32, |m, w| m.max(*w)) * 0.5;
    let (lo, hi) = bounds(&curves.points);
    let (lo, hi) = (lo - pad, hi + pad);
    let _ = writeln!(s, "        float3[] extent = [({}, {}, {}), ({}, {}, {})]", f(lo.x), f(lo.y), f(lo.z), f(hi.x), f(hi.y), f(hi.z));
    let _ = writeln!(s, "        float[] widths = [{}] (\n            interpolation = \"vertex\"\n        )", join(curves.widths.iter().map(|w| f(*w)).collect()));
    let _ = writeln!(
        s,
        "        color3f[] primvars:displayColor = [{}] (\n            interpolation = \"uniform\"\n        )",
        join(curves.colors.iter().map(|c| format!("({}, {}, {})", f(c.x), f(c.y), f(c.z))).collect())
    );
    let _ = writeln!(
        s,
        "        texCoord2f[] primvars:st = [{}] (\n            interpolation = \"uniform\"\n        )",
        join(curves.root_uvs.iter().map(|uv| format!("({}, {})", f(uv.x), f(uv.y))).collect())
    );
    let _ = writeln!(s, "    }}\n}}");
    s
}

fn bounds(points: &[glam::Vec3]) -> (glam::Vec3, glam::Vec3) {
    let mut it = points.iter();
    let Some(first) = it.next() else { return (glam::Vec3::ZERO, glam::Vec3::ZERO) };
    it.fold((*first, *first), |(lo, hi), p| (lo.min(*p), hi.max(*p)))
}
