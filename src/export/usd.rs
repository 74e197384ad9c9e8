//! USD export: guides or interpolated strands (and with `--scene` the scalp mesh, camera and light) in, a `.usda` stage with one UsdGeomBasisCurves prim (Catmull-Rom, pinned) out.
//!
//! The curves are `type = "cubic"`, `basis = "catmullRom"`, `wrap = "pinned"` so every
//! curve passes through its root and its tip, like comb's own Catmull-Rom. Widths are
//! per vertex (2 x radius, tapering to the tip as comb draws them, or an imported file's along the curve), `displayColor` is
//! per curve (linear, with the strand's colour variation; per vertex when the file had colour along its curves), and the root UV is both
//! `primvars:st` and `primvars:groom_root_uv` (uniform: one per curve; v flipped to USD's
//! bottom-left origin from comb's, glTF's, top-left one). The groom
//! primvars production tools read are uniform too: `groom_guide` (1 for a guide, and for
//! the strand that follows it exactly) and `groom_group_id`. Nothing is written at
//! constant interpolation and no width at uniform: Blender's importer drops the first and
//! misreads the second.
//!
//! The scene (`--scene`) adds `/Groom/scalp` (UsdGeomMesh: points, triangles, vertex
//! normals, `st`, and `displayColor` from the material's colour factor; it reads back as its own scalp through
//! `scalp.mesh` and `scalp.prim = "/Groom/scalp"`), `/Groom/camera` (UsdGeomCamera: the orbit camera's transform, a
//! focal length and apertures that give the groom's vertical field of view at the
//! output's aspect, clipping range) and `/Groom/light` (UsdLuxSphereLight at the light's
//! position, its colour and intensity).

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
    /// Linear RGB colour at each point (an imported file's colour along its curves); when given, written as
    /// `displayColor` at vertex interpolation instead of `colors`.
    pub vertex_colors: Vec<glam::Vec3>,
    /// Roughness multiplier at each point (an imported file's `groom_roughness`), written as
    /// `primvars:groom_roughness` at vertex interpolation; empty: not written (1 on import).
    pub vertex_roughness: Vec<f32>,
    /// Root UV of each curve.
    pub root_uvs: Vec<glam::Vec2>,
    /// Guide flag of each curve.
    pub guide: Vec<bool>,
    /// Group id of each curve.
    pub group: Vec<u32>,
    /// Blend mode: the three guides each curve blends (empty otherwise).
    pub closest: Vec<[u32; 3]>,
    /// Blend mode: their weights.
    pub weights: Vec<[f32; 3]>,
}

/// The shot around the curves (`export-usd --scene`).
#[derive(Clone, Debug)]
pub struct Shot<'a> {
    /// The scalp mesh, world space.
    pub mesh: &'a crate::groom::mesh::Mesh,
    /// The groom's camera.
    pub camera: &'a crate::groom::schema::Camera,
    /// The groom's light.
    pub light: &'a crate::groom::schema::Light,
    /// Output width over height.
    pub aspect: f32,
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
    if s.contains('.') || s.contains('e') || s.contains("inf") || s.contains("NaN") {
        s
    } else {
        format!("{s}.0")
    }
}

/// Render a `.usda` stage as text: the curves, and the shot around them when given.
pub fn to_usda(curves: &Curves, info: &StageInfo, shot: Option<&Shot>) -> String {
    let mut s = String::with_capacity(64 + curves.points.len() * 40);
    let _ = writeln!(s, "#usda 1.0");
    let _ = writeln!(s, "(");
    let _ = writeln!(s, "    defaultPrim = \"Groom\"");
    let _ = writeln!(
        s,
        "    doc = \"{}\"",
        info.doc.replace('\\', "\\\\").replace('"', "\\\"")
    );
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
    let _ = writeln!(
        s,
        "        int[] curveVertexCounts = [{}]",
        join(curves.vertex_counts.iter().map(|c| c.to_string()).collect())
    );
    let _ = writeln!(
        s,
        "        point3f[] points = [{}]",
        join(
            curves
                .points
                .iter()
                .map(|p| format!("({}, {}, {})", f(p.x), f(p.y), f(p.z)))
                .collect()
        )
    );
    // Extent as UsdGeom.BasisCurves.ComputeExtent has it: points padded by half the widest width.
    let pad = curves.widths.iter().fold(0.0f32, |m, w| m.max(*w)) * 0.5;
    let (lo, hi) = bounds(&curves.points);
    let (lo, hi) = (lo - pad, hi + pad);
    let _ = writeln!(
        s,
        "        float3[] extent = [({}, {}, {}), ({}, {}, {})]",
        f(lo.x),
        f(lo.y),
        f(lo.z),
        f(hi.x),
        f(hi.y),
        f(hi.z)
    );
    let _ = writeln!(
        s,
        "        float[] widths = [{}] (\n            interpolation = \"vertex\"\n        )",
        join(curves.widths.iter().map(|w| f(*w)).collect())
    );
    let (colors, rate) = if curves.vertex_colors.is_empty() {
        (&curves.colors, "uniform")
    } else {
        (&curves.vertex_colors, "vertex")
    };
    let _ = writeln!(
        s,
        "        color3f[] primvars:displayColor = [{}] (\n            interpolation = \"{rate}\"\n        )",
        join(colors.iter().map(|c| vec3(*c)).collect())
    );
    if !curves.vertex_roughness.is_empty() {
        let _ = writeln!(
            s,
            "        float[] primvars:groom_roughness = [{}] (\n            interpolation = \"vertex\"\n        )",
            join(curves.vertex_roughness.iter().map(|r| f(*r)).collect())
        );
    }
    let uvs = join(curves.root_uvs.iter().map(|uv| usd_uv(*uv)).collect());
    for name in ["st", "groom_root_uv"] {
        let _ = writeln!(
            s,
            "        texCoord2f[] primvars:{name} = [{uvs}] (\n            interpolation = \"uniform\"\n        )"
        );
    }
    let ints = |v: Vec<String>| join(v);
    let _ = writeln!(
        s,
        "        int[] primvars:groom_guide = [{}] (\n            interpolation = \"uniform\"\n        )",
        ints(curves.guide.iter().map(|g| u8::from(*g).to_string()).collect())
    );
    let _ = writeln!(
        s,
        "        int[] primvars:groom_group_id = [{}] (\n            interpolation = \"uniform\"\n        )",
        ints(curves.group.iter().map(|g| g.to_string()).collect())
    );
    if !curves.closest.is_empty() {
        let _ = writeln!(s, "        int[] primvars:groom_closest_guides = [{}] (\n            elementSize = 3\n            interpolation = \"uniform\"\n        )", join(curves.closest.iter().flatten().map(|g| g.to_string()).collect()));
        let _ = writeln!(s, "        float[] primvars:groom_guide_weights = [{}] (\n            elementSize = 3\n            interpolation = \"uniform\"\n        )", join(curves.weights.iter().flatten().map(|w| f(*w)).collect()));
    }
    let _ = writeln!(s, "    }}");
    if let Some(shot) = shot {
        write_shot(&mut s, shot);
    }
    let _ = writeln!(s, "}}");
    s
}

/// A UV in USD's convention (origin bottom left) from comb's (glTF's, origin top left).
fn usd_uv(uv: glam::Vec2) -> String {
    format!("({}, {})", f(uv.x), f(1.0 - uv.y))
}

fn vec3(p: glam::Vec3) -> String {
    format!("({}, {}, {})", f(p.x), f(p.y), f(p.z))
}

/// The scalp mesh, the camera and the light, as prims under `/Groom`.
fn write_shot(s: &mut String, shot: &Shot) {
    let m = shot.mesh;
    let join = |items: Vec<String>| items.join(", ");
    let _ = writeln!(s, "\n    def Mesh \"scalp\"\n    {{");
    let _ = writeln!(s, "        uniform token subdivisionScheme = \"none\"");
    let (lo, hi) = bounds(&m.positions);
    let _ = writeln!(s, "        float3[] extent = [{}, {}]", vec3(lo), vec3(hi));
    let _ = writeln!(
        s,
        "        int[] faceVertexCounts = [{}]",
        join(vec!["3".to_string(); m.triangle_count()])
    );
    let _ = writeln!(
        s,
        "        int[] faceVertexIndices = [{}]",
        join(m.indices.iter().map(|i| i.to_string()).collect())
    );
    let _ = writeln!(
        s,
        "        point3f[] points = [{}]",
        join(m.positions.iter().map(|p| vec3(*p)).collect())
    );
    if m.normals.len() == m.positions.len() {
        let _ = writeln!(
            s,
            "        normal3f[] normals = [{}] (\n            interpolation = \"vertex\"\n        )",
            join(m.normals.iter().map(|n| vec3(*n)).collect())
        );
    }
    if m.uvs.len() == m.positions.len() {
        let _ = writeln!(
            s,
            "        texCoord2f[] primvars:st = [{}] (\n            interpolation = \"vertex\"\n        )",
            join(m.uvs.iter().map(|uv| usd_uv(*uv)).collect())
        );
    }
    // The material's colour factor (linear, per vertex) where every vertex has one: comb reads it back as its factor.
    if m.base_color.len() == m.positions.len() && !m.base_color.is_empty() && m.base_color.iter().all(|c| c.w == 1.0) {
        let _ = writeln!(
            s,
            "        color3f[] primvars:displayColor = [{}] (\n            interpolation = \"vertex\"\n        )",
            join(m.base_color.iter().map(|c| vec3(c.truncate())).collect())
        );
    }
    let _ = writeln!(s, "    }}");

    // The orbit camera: USD cameras look down -Z with +Y up, as the view space of a right-handed look-at does.
    let c = shot.camera;
    let eye = c.eye();
    let to_world = glam::Mat4::look_at_rh(eye, glam::Vec3::from(c.target), glam::Vec3::Y).inverse();
    // USD matrices are row-major and act on row vectors: glam's columns are its rows.
    let rows = join(
        to_world
            .to_cols_array_2d()
            .iter()
            .map(|r| format!("({})", join(r.iter().map(|x| f(*x)).collect())))
            .collect(),
    );
    let vertical = 24.0f32;
    let focal = vertical * 0.5 / (c.fov.to_radians() * 0.5).tan();
    let _ = writeln!(s, "\n    def Camera \"camera\"\n    {{");
    let _ = writeln!(s, "        matrix4d xformOp:transform = ({rows})");
    let _ = writeln!(s, "        uniform token[] xformOpOrder = [\"xformOp:transform\"]");
    let _ = writeln!(s, "        float focalLength = {}", f(focal));
    let _ = writeln!(s, "        float verticalAperture = {}", f(vertical));
    let _ = writeln!(s, "        float horizontalAperture = {}", f(vertical * shot.aspect));
    let _ = writeln!(s, "        float2 clippingRange = ({}, {})", f(c.near), f(c.far));
    let _ = writeln!(s, "        token projection = \"perspective\"");
    let _ = writeln!(s, "    }}");

    let l = shot.light;
    let _ = writeln!(
        s,
        "\n    def SphereLight \"light\" (\n        prepend apiSchemas = [\"ShapingAPI\"]\n    )\n    {{"
    );
    let _ = writeln!(
        s,
        "        double3 xformOp:translate = ({}, {}, {})",
        l.position[0], l.position[1], l.position[2]
    );
    let _ = writeln!(s, "        uniform token[] xformOpOrder = [\"xformOp:translate\"]");
    let _ = writeln!(s, "        color3f inputs:color = {}", vec3(glam::Vec3::from(l.color)));
    let _ = writeln!(s, "        float inputs:intensity = {}", f(l.intensity));
    let _ = writeln!(s, "        float inputs:radius = 0.01");
    let _ = writeln!(s, "        bool inputs:normalize = true");
    let _ = writeln!(s, "    }}");
}

fn bounds(points: &[glam::Vec3]) -> (glam::Vec3, glam::Vec3) {
    let mut it = points.iter();
    let Some(first) = it.next() else {
        return (glam::Vec3::ZERO, glam::Vec3::ZERO);
    };
    it.fold((*first, *first), |(lo, hi), p| (lo.min(*p), hi.max(*p)))
}
