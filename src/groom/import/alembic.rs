//! Alembic curves reader: a `.abc` (Ogawa) file's bytes in; one [`RawCurves`] per ICurves object out, the sample nearest `guides.time` (seconds; the first sample without it) of every property, in the file's Y-up, its xform hierarchy applied.
//!
//! What is read, per ICurves object (`schema=AbcGeom_Curve_v2`), from its `.geom` compound:
//! `P` (float or double points), `nVertices`, `curveBasisAndType` (type, wrap, basis),
//! `width` (the schema's widths; Unreal's `groom_width` when it has none) and the root UV
//! (`groom_root_uv`, else the schema's `uv`; v flipped: Alembic's origin is the bottom left,
//! comb's, glTF's, the top left). From `.arbGeomParams`, Unreal's groom attributes:
//! `groom_color`, `groom_guide`, `groom_group_id` and `groom_roughness` become the curve's colour,
//! guide flag, group and roughness multiplier; `groom_closest_guides` and `groom_guide_weights`
//! are checked (counts, ranges) but not used (comb finds a strand's guides itself).
//! Any of these may be indexed (`.vals` + `.indices`) and at constant, uniform (per curve),
//! or vertex / varying (per point) scope; the value at each curve's root is taken, and widths,
//! colour and roughness at vertex or varying scope are kept along the curve too ([`super::Along`]).
//!
//! The transform is every ancestor IXform's ops (scale, translate, rotate, rotate X/Y/Z,
//! matrix; first op outermost, as Alembic composes them) down to the curves, stopping at an
//! xform whose `.inherits` is false. Alembic has no unit and no up axis field: files are
//! Y-up by convention (Blender's exporter turns its Z-up to Y-up, as Maya and Houdini
//! are), so points are taken as they are, in scene units, times `guides.scale`.
//!
//! Basis and type: linear is linear whatever the basis; cubic Bézier and B-spline are read
//! as USD reads them (nonperiodic or periodic); cubic Catmull-Rom nonperiodic passes through
//! its first and last vertex (Alembic has no pinned wrap: Blender writes and reads its
//! Catmull-Rom curves so, and comb writes its guides so); variable order takes order 2 as
//! linear and 4 as cubic (Blender writes no orders: the basis decides). Hermite and power
//! bases, NURBS of other orders, and instanced objects are refused or skipped, by name.

use super::ogawa::{meta_get, Archive, Kind, Object, Pod, Property, Sample};
use super::{Along, Basis, RawCurves, Wrap};
use crate::groom::error::{GroomError, Result};
use glam::{DMat4, DVec3, Vec2, Vec3};

/// Options of the reader (from the groom's `guides` section).
#[derive(Clone, Debug, PartialEq)]
pub struct Options {
    /// Read only the ICurves object at this path (`/Hair/hair`); None reads every one.
    pub object: Option<String>,
    /// Multiplies every point and width.
    pub scale: f32,
    /// Refuse a curve its basis cannot use instead of skipping it with a warning (`guides.strict`).
    pub strict: bool,
    /// Read every property at its sample nearest this time, seconds (`guides.time`): the property's time sampling
    /// gives sample i the time start + i x step (uniform; cyclic and acyclic samplings list their times). None: the
    /// first sample.
    pub time: Option<f64>,
}

const CURVES: &str = "AbcGeom_Curve_v2";
const XFORM: &str = "AbcGeom_Xform_v3";

/// Read every ICurves object of an Alembic archive. `name` is the file as the user wrote it, for messages.
pub fn read(bytes: &[u8], name: &str, opts: &Options) -> Result<Vec<RawCurves>> {
    let err = |message: String| GroomError::Curves {
        path: name.to_string(),
        message,
    };
    if !(opts.scale.is_finite() && opts.scale > 0.0) {
        return Err(err(format!("import scale {} must be a finite number > 0", opts.scale)));
    }
    let mut archive = Archive::parse(bytes).map_err(err)?;
    archive.time = opts.time;
    let mut found = Vec::new();
    let mut held = std::collections::BTreeMap::<String, usize>::new();
    walk(&archive, &archive.top, DMat4::IDENTITY, &mut found, &mut held, name)?;
    if let Some(want) = &opts.object {
        found.retain(|(o, _)| o.path == *want);
        if found.is_empty() {
            return Err(err(format!(
                "guides.prim = {want:?}: the archive has no ICurves object at that path"
            )));
        }
    }
    if found.is_empty() {
        let holds = if held.is_empty() {
            "no objects".to_string()
        } else {
            held.iter()
                .map(|(t, n)| format!("{n} {t}"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        return Err(err(format!("the archive has no ICurves object; it holds {holds}")));
    }
    found
        .into_iter()
        .map(|(o, m)| read_curves(&archive, o, m, &format!("{name}:{}", o.path), opts))
        .collect()
}

/// Visit objects depth first, composing xforms; collect every ICurves object with its world matrix.
fn walk<'o>(
    archive: &Archive,
    object: &'o Object,
    parent: DMat4,
    found: &mut Vec<(&'o Object, DMat4)>,
    held: &mut std::collections::BTreeMap<String, usize>,
    name: &str,
) -> Result<()> {
    let schema = meta_get(&object.meta, "schema").unwrap_or("");
    let mut world = parent;
    if meta_get(&object.meta, "isInstance") == Some("1") {
        *held.entry("instances (not read)".into()).or_default() += 1;
        return Ok(());
    }
    if schema == XFORM {
        let (local, inherits) = xform(archive, object).map_err(|message| GroomError::Curves {
            path: format!("{name}:{}", object.path),
            message,
        })?;
        world = if inherits { parent * local } else { local };
    }
    if object.path != "/" {
        let short = schema.trim_start_matches("AbcGeom_");
        let short = short.rsplit_once("_v").map_or(short, |(s, _)| s);
        *held
            .entry(if short.is_empty() {
                "untyped".into()
            } else {
                short.to_string()
            })
            .or_default() += 1;
    }
    if schema == CURVES {
        found.push((object, world));
    }
    for child in &object.children {
        walk(archive, child, world, found, held, name)?;
    }
    Ok(())
}

/// An xform's local matrix (column vectors) and whether it inherits its parent's.
fn xform(archive: &Archive, object: &Object) -> std::result::Result<(DMat4, bool), String> {
    let Some(x) = object.property(".xform") else {
        return Ok((DMat4::IDENTITY, true));
    };
    let sample = |p: &Property, path: &str| archive.sample(p, path);
    let inherits = match x.child(".inherits") {
        Some(p) => sample(p, ".xform/.inherits")?.is_none_or(|s| s.count == 0 || s.get(0, 0) != 0.0),
        None => true,
    };
    let Some(ops) = x.child(".ops") else {
        return Ok((DMat4::IDENTITY, inherits));
    };
    let ops = sample(ops, ".xform/.ops")?;
    let vals = match x.child(".vals") {
        Some(v) => sample(v, ".xform/.vals")?,
        None => None,
    };
    let op_codes: Vec<u8> = match ops {
        Some(s) if s.pod == Pod::U8 => (0..s.count * s.extent).map(|i| s.get(0, i) as u8).collect(),
        Some(s) => return Err(format!(".xform/.ops: {} ops, not uint8_t", s.pod.name())),
        None => vec![],
    };
    let channels: Vec<f64> = match vals {
        Some(s) => (0..s.count * s.extent).map(|i| s.get(0, i)).collect(),
        None => vec![],
    };
    let mut m = DMat4::IDENTITY;
    let mut at = 0usize;
    for (i, &code) in op_codes.iter().enumerate() {
        let n = match code >> 4 {
            0 | 1 => 3,
            2 => 4,
            3 => 16,
            4..=6 => 1,
            t => {
                return Err(format!(
                    ".xform/.ops[{i}] = {code:#04x}: operation type {t} is not one Alembic has (0 ..= 6)"
                ))
            }
        };
        let c = channels.get(at..at + n).ok_or_else(|| {
            format!(
                ".xform/.vals: {} channels, but the ops need at least {} by op {i}",
                channels.len(),
                at + n
            )
        })?;
        at += n;
        let v = || DVec3::new(c[0], c[1], c[2]);
        let op = match code >> 4 {
            0 => DMat4::from_scale(v()),
            1 => DMat4::from_translation(v()),
            2 => DMat4::from_axis_angle(v().normalize_or_zero(), c[3].to_radians()),
            3 => DMat4::from_cols_array(&c.try_into().unwrap_or([0.0; 16])),
            4 => DMat4::from_rotation_x(c[0].to_radians()),
            5 => DMat4::from_rotation_y(c[0].to_radians()),
            _ => DMat4::from_rotation_z(c[0].to_radians()),
        };
        // Alembic composes on row vectors, the first op outermost: on column vectors that is op0 * op1 * ...
        m *= op;
    }
    if !m.is_finite() {
        return Err(".xform: the ops make a matrix that is not finite".into());
    }
    Ok((m, inherits))
}

/// A geometry parameter's values (through `.indices` when indexed) and the value index of each curve's root.
struct Param<'a> {
    values: Sample<'a>,
    /// The value index at each curve's root.
    roots: Vec<usize>,
    /// The value index at every point, when the parameter is per point (vertex or varying scope); else empty.
    points: Vec<usize>,
    /// PODs per curve (extent x arrayExtent).
    width: usize,
}

impl Param<'_> {
    fn at(&self, curve: usize, k: usize) -> f64 {
        self.values.get(0, self.roots[curve] * self.width + k)
    }

    /// Component `k` at every point, when the parameter is per point (else empty).
    fn along(&self, k: usize) -> Vec<f64> {
        self.points
            .iter()
            .map(|&i| self.values.get(0, i * self.width + k))
            .collect()
    }
}

/// Where each curve starts, for mapping parameters to roots.
struct Layout {
    first_vertex: Vec<usize>,
    points: usize,
}

/// Read a GeomParam (an array property, or a compound of `.vals` and `.indices`) at each curve's root; None when absent.
fn param<'a>(
    archive: &Archive<'a>,
    parent: &Property,
    name: &str,
    layout: &Layout,
    path: &str,
) -> std::result::Result<Option<Param<'a>>, String> {
    let Some(p) = parent.child(name) else {
        return Ok(None);
    };
    let here = format!("{path}/{name}");
    let (vals, indices) = match &p.kind {
        Kind::Array => (p, None),
        Kind::Compound(_) => {
            let vals = p
                .child(".vals")
                .ok_or_else(|| format!("{here}: an indexed parameter without .vals"))?;
            (vals, p.child(".indices"))
        }
        Kind::Scalar => (p, None),
    };
    let Some(values) = archive.sample(vals, &here)? else {
        return Ok(None);
    };
    if matches!(values.pod, Pod::String | Pod::Wstring) {
        return Err(format!("{here}: {} values are not read", values.pod.name()));
    }
    let array_extent: usize = meta_get(&p.meta, "arrayExtent")
        .and_then(|a| a.parse().ok())
        .unwrap_or(1)
        .max(1);
    let index = match indices {
        Some(ix) => Some(
            archive
                .sample(ix, &format!("{here}/.indices"))?
                .ok_or_else(|| format!("{here}/.indices: has no sample"))?,
        ),
        None => None,
    };
    let elements = index.map_or(values.count / array_extent, |ix| ix.count);
    if index.is_none() && values.count % array_extent != 0 {
        return Err(format!(
            "{here}: {} values is not a whole number of arrayExtent {array_extent} elements",
            values.count
        ));
    }
    let curves = layout.first_vertex.len();
    let scope = meta_get(&p.meta, "geoScope").unwrap_or("");
    let want = |s: &str| match s {
        "con" => Some(1),
        "uni" => Some(curves),
        "vtx" | "var" | "fvr" => Some(layout.points),
        _ => None,
    };
    // An unknown or missing scope is told by the count.
    let scope = match want(scope) {
        Some(_) => scope,
        None => match elements {
            1 => "con",
            n if n == curves => "uni",
            n if n == layout.points => "vtx",
            _ => scope,
        },
    };
    let need = want(scope).unwrap_or(0);
    if elements != need {
        return Err(format!(
            "{here}: {elements} values at geoScope {scope:?}; the {curves} curves of {} points need {need}",
            layout.points
        ));
    }
    let element = |c: usize| match scope {
        "con" => 0,
        "uni" => c,
        _ => layout.first_vertex[c],
    };
    let value_of = |e: usize| -> std::result::Result<usize, String> {
        match index {
            None => Ok(e),
            Some(ix) => {
                let v = ix.get(e, 0);
                let vals = values.count / array_extent;
                if !(v >= 0.0 && (v as usize) < vals) {
                    return Err(format!("{here}/.indices[{e}] = {v} is outside the {vals} values"));
                }
                Ok(v as usize)
            }
        }
    };
    let roots = (0..curves)
        .map(|c| value_of(element(c)))
        .collect::<std::result::Result<Vec<_>, _>>()?;
    let points = if matches!(scope, "con" | "uni") {
        vec![]
    } else {
        (0..layout.points)
            .map(value_of)
            .collect::<std::result::Result<Vec<_>, _>>()?
    };
    Ok(Some(Param {
        width: values.extent * array_extent,
        values,
        roots,
        points,
    }))
}

fn read_curves(archive: &Archive, object: &Object, world: DMat4, label: &str, opts: &Options) -> Result<RawCurves> {
    let err = |message: String| GroomError::Curves {
        path: label.to_string(),
        message,
    };
    let geom = object
        .property(".geom")
        .ok_or_else(|| err("an ICurves object without its .geom compound".into()))?;
    let get = |name: &str| -> Result<Sample> {
        let p = geom
            .child(name)
            .ok_or_else(|| err(format!(".geom/{name} is missing")))?;
        if matches!(p.kind, Kind::Compound(_)) {
            return Err(err(format!(".geom/{name} is a compound, not values")));
        }
        archive
            .sample(p, &format!(".geom/{name}"))
            .map_err(err)?
            .ok_or_else(|| err(format!(".geom/{name} has no sample")))
    };
    let bt = get("curveBasisAndType")?;
    if bt.pod != Pod::U8 || bt.extent != 4 || bt.count != 1 {
        return Err(err(format!(
            ".geom/curveBasisAndType is {} value(s) of {} x {}, not one of 4 x uint8_t",
            bt.count,
            bt.extent,
            bt.pod.name()
        )));
    }
    let (ty, periodic, basis_code) = (bt.get(0, 0) as u8, bt.get(0, 1) as u8, bt.get(0, 2) as u8);
    let counts_s = get("nVertices")?;
    if !matches!(counts_s.pod, Pod::I32 | Pod::U32) || counts_s.extent != 1 {
        return Err(err(format!(".geom/nVertices is {}, not int32_t", counts_s.pod.name())));
    }
    if counts_s.count == 0 {
        return Err(err(".geom/nVertices is empty: the object has zero curves".into()));
    }
    let p = get("P")?;
    if !matches!(p.pod, Pod::F32 | Pod::F64) || p.extent != 3 {
        return Err(err(format!(
            ".geom/P is {} x {}, not 3 x float32_t points",
            p.extent,
            p.pod.name()
        )));
    }
    let wrap_periodic = match periodic {
        0 => false,
        1 => true,
        w => {
            return Err(err(format!(
                ".geom/curveBasisAndType: wrap {w} is not 0 (nonperiodic) or 1 (periodic)"
            )))
        }
    };
    let cubic = |code: u8| -> Result<(Basis, Wrap)> {
        let wrap = if wrap_periodic {
            Wrap::Periodic
        } else {
            Wrap::Nonperiodic
        };
        Ok(match code {
            0 => (Basis::Linear, wrap),
            1 => (Basis::Bezier, wrap),
            2 => (Basis::Bspline, wrap),
            // Alembic has no pinned wrap: a nonperiodic Catmull-Rom reaches its ends, as Blender writes and reads it.
            3 => (Basis::CatmullRom, if wrap_periodic { Wrap::Periodic } else { Wrap::Pinned }),
            4 | 5 => {
                return Err(err(format!(
                    ".geom/curveBasisAndType: the {} basis is not supported: allowed none (linear), bezier, bspline, catmullrom",
                    if code == 4 { "hermite" } else { "power" }
                )))
            }
            b => return Err(err(format!(".geom/curveBasisAndType: basis {b} is not one Alembic has (0 ..= 5)"))),
        })
    };
    let (basis, wrap) = match ty {
        0 => cubic(basis_code)?,
        1 => (
            Basis::Linear,
            if wrap_periodic {
                Wrap::Periodic
            } else {
                Wrap::Nonperiodic
            },
        ),
        2 => {
            let orders = match geom.child(".orders") {
                Some(o) => archive.sample(o, ".geom/.orders").map_err(err)?,
                None => None,
            };
            let orders: Vec<u8> = orders.map_or(vec![], |s| (0..s.count).map(|i| s.get(i, 0) as u8).collect());
            match orders.first() {
                None => cubic(basis_code)?,
                Some(&o) => {
                    if let Some(i) = orders.iter().position(|x| *x != o || !(o == 2 || o == 4)) {
                        return Err(err(format!(
                            ".geom/.orders[{i}] = {}: comb reads curves of one order, 2 (linear) or 4 (cubic)",
                            orders[i]
                        )));
                    }
                    if o == 2 {
                        (
                            Basis::Linear,
                            if wrap_periodic {
                                Wrap::Periodic
                            } else {
                                Wrap::Nonperiodic
                            },
                        )
                    } else {
                        cubic(basis_code)?
                    }
                }
            }
        }
        t => {
            return Err(err(format!(
                ".geom/curveBasisAndType: type {t} is not 0 (cubic), 1 (linear) or 2 (variable order)"
            )))
        }
    };
    let mut raw = RawCurves::new(label, basis, wrap);
    let min = super::min_vertices(basis, wrap);
    let mut total = 0usize;
    let mut unusable: Vec<(usize, String)> = Vec::new();
    raw.counts.reserve(counts_s.count.min(p.count));
    for i in 0..counts_s.count {
        let c = counts_s.get(i, 0);
        if !(0.0..=u32::MAX as f64).contains(&c) {
            return Err(err(format!(".geom/nVertices[{i}] = {c} is negative")));
        }
        let c = c as u32;
        let why = if c < min {
            Some(format!(
                "{c} vertices: a {} curve needs at least {min}",
                super::describe(basis, wrap)
            ))
        } else if basis == Basis::Bezier && !super::bezier_count_ok(c, wrap) {
            Some(format!(
                "{c} vertices: a Bézier curve's count must be 3k + 1 (3k when periodic)"
            ))
        } else {
            None
        };
        if let Some(why) = why {
            if opts.strict {
                return Err(err(format!(".geom/nVertices[{i}] = {why} (guides.strict)")));
            }
            unusable.push((i, why));
        }
        total += c as usize;
        if total > p.count {
            return Err(err(format!(
                ".geom/nVertices: the first {} curves already need {total} points but P holds {}",
                i + 1,
                p.count
            )));
        }
        raw.counts.push(c);
    }
    if total != p.count {
        return Err(err(format!(
            ".geom/nVertices sum to {total} points but P holds {}",
            p.count
        )));
    }
    let scale = opts.scale as f64;
    let identity = world == DMat4::IDENTITY && opts.scale == 1.0;
    raw.points.reserve(p.count);
    // Float points (every writer's) are decoded in one pass; doubles through the generic accessor.
    let f32_at = |c: &[u8]| f32::from_le_bytes([c[0], c[1], c[2], c[3]]);
    let decoded: Vec<Vec3> = if p.pod == Pod::F32 {
        p.bytes
            .chunks_exact(12)
            .map(|c| Vec3::new(f32_at(&c[0..4]), f32_at(&c[4..8]), f32_at(&c[8..12])))
            .collect()
    } else {
        (0..p.count)
            .map(|i| Vec3::new(p.get(i, 0) as f32, p.get(i, 1) as f32, p.get(i, 2) as f32))
            .collect()
    };
    for (i, local) in decoded.into_iter().enumerate() {
        if !local.is_finite() {
            let (curve, _) = super::curve_of(&raw.counts, i);
            return Err(err(format!(
                ".geom/P[{i}] (curve {curve}) = {:?} is not finite: NaN and infinities are rejected",
                local.to_array()
            )));
        }
        let w = if identity {
            local
        } else {
            (world.transform_point3(local.as_dvec3()) * scale).as_vec3()
        };
        if !w.is_finite() {
            return Err(err(format!(
                ".geom/P[{i}] is not finite after the xforms and guides.scale"
            )));
        }
        raw.points.push(w);
    }
    let mut first_vertex = Vec::with_capacity(raw.counts.len());
    let mut v = 0usize;
    for &c in &raw.counts {
        first_vertex.push(v);
        v += c as usize;
    }
    let layout = Layout {
        first_vertex,
        points: p.count,
    };
    let curves = raw.counts.len();
    let arb = geom.child(".arbGeomParams");
    let from_geom = |name: &str| param(archive, geom, name, &layout, ".geom").map_err(err);
    let from_arb = |name: &str| match arb {
        Some(arb) => param(archive, arb, name, &layout, ".geom/.arbGeomParams").map_err(err),
        None => Ok(None),
    };
    let finite = |param: &Param, what: &str, ok: &dyn Fn(f64) -> bool, rule: &str| -> Result<()> {
        for c in 0..curves {
            for k in 0..param.width {
                let x = param.at(c, k);
                if !ok(x) {
                    return Err(err(format!("{what} of curve {c} = {x}: {rule}")));
                }
            }
        }
        Ok(())
    };
    let nonneg = |x: f64| x.is_finite() && x >= 0.0;
    let width = match from_geom("width")? {
        Some(w) => Some((w, ".geom/width")),
        None => from_arb("groom_width")?.map(|w| (w, ".geom/.arbGeomParams/groom_width")),
    };
    if let Some((w, what)) = width {
        finite(&w, what, &nonneg, "widths must be finite and >= 0")?;
        let unit = glam::DMat3::from_mat4(world).determinant().abs().cbrt() * scale;
        raw.radius = (0..curves).map(|c| (w.at(c, 0) * 0.5 * unit) as f32).collect();
        let along = w.along(0);
        if let Some((i, x)) = along.iter().enumerate().find(|(_, x)| !nonneg(**x)) {
            return Err(err(format!(
                "{what} at point {i} = {x}: widths must be finite and >= 0"
            )));
        }
        raw.radius_along = Along::new(along.iter().map(|w| (w * 0.5 * unit) as f32).collect(), false);
    }
    if let Some(c) = from_arb("groom_color")? {
        finite(
            &c,
            ".geom/.arbGeomParams/groom_color",
            &|x| x.is_finite(),
            "colours must be finite",
        )?;
        if c.width < 3 {
            return Err(err(format!(
                ".geom/.arbGeomParams/groom_color has {} components, not 3",
                c.width
            )));
        }
        raw.color = (0..curves)
            .map(|i| Vec3::new(c.at(i, 0) as f32, c.at(i, 1) as f32, c.at(i, 2) as f32))
            .collect();
        let (r, g, b) = (c.along(0), c.along(1), c.along(2));
        if r.iter().chain(&g).chain(&b).any(|x| !x.is_finite()) {
            return Err(err(".geom/.arbGeomParams/groom_color: colours must be finite".into()));
        }
        raw.color_along = Along::new(
            (0..r.len())
                .map(|i| Vec3::new(r[i] as f32, g[i] as f32, b[i] as f32))
                .collect(),
            false,
        );
    }
    let uv = match from_arb("groom_root_uv")? {
        Some(u) => Some(u),
        None => from_geom("uv")?,
    };
    if let Some(u) = uv {
        if u.width < 2 {
            return Err(err(format!("the root UV has {} components, not 2", u.width)));
        }
        raw.uv = (0..curves)
            .map(|c| {
                let uv = Vec2::new(u.at(c, 0) as f32, 1.0 - u.at(c, 1) as f32);
                if uv.is_finite() {
                    uv
                } else {
                    Vec2::ZERO
                }
            })
            .collect();
    }
    if let Some(g) = from_arb("groom_guide")? {
        raw.guide = (0..curves).map(|c| g.at(c, 0) != 0.0).collect();
    }
    if let Some(g) = from_arb("groom_group_id")? {
        let id = |x: f64| x.fract() == 0.0 && (0.0..=u32::MAX as f64).contains(&x);
        finite(
            &g,
            ".geom/.arbGeomParams/groom_group_id",
            &id,
            &format!("allowed 0 ..= {}", u32::MAX),
        )?;
        raw.group = (0..curves).map(|c| g.at(c, 0) as u32).collect();
    }
    if let Some(r) = from_arb("groom_roughness")? {
        finite(
            &r,
            ".geom/.arbGeomParams/groom_roughness",
            &nonneg,
            "roughness must be finite and >= 0",
        )?;
        if r.points.is_empty() {
            raw.roughness = (0..curves).map(|c| r.at(c, 0) as f32).collect();
        }
        let along = r.along(0);
        if along.iter().any(|x| !nonneg(*x)) {
            return Err(err(
                ".geom/.arbGeomParams/groom_roughness: roughness must be finite and >= 0".into(),
            ));
        }
        raw.roughness_along = Along::new(along.iter().map(|x| *x as f32).collect(), false);
    }
    // Read and checked, not used: comb finds a strand's guides itself.
    if let Some(g) = from_arb("groom_closest_guides")? {
        let id = |x: f64| x.fract() == 0.0 && x >= -1.0 && x <= u32::MAX as f64;
        finite(
            &g,
            ".geom/.arbGeomParams/groom_closest_guides",
            &id,
            "guide indices must be whole numbers >= -1",
        )?;
    }
    if let Some(w) = from_arb("groom_guide_weights")? {
        finite(
            &w,
            ".geom/.arbGeomParams/groom_guide_weights",
            &nonneg,
            "weights must be finite and >= 0",
        )?;
    }
    if unusable.is_empty() {
        return Ok(raw);
    }
    if unusable.len() == curves {
        let (i, why) = &unusable[0];
        return Err(err(format!(
            "every one of its {curves} curves is unusable (curve {i}: {why}): nothing to import"
        )));
    }
    let named: Vec<String> = unusable
        .iter()
        .take(5)
        .map(|(i, why)| format!("curve {i} ({why})"))
        .collect();
    eprintln!(
        "warning: {label}: skipped {} of {curves} curves its basis cannot use: {}{} (guides.strict: true refuses instead)",
        unusable.len(),
        named.join(", "),
        if unusable.len() > 5 { format!(" and {} more", unusable.len() - 5) } else { String::new() }
    );
    let mut keep = vec![true; curves];
    for (i, _) in &unusable {
        keep[*i] = false;
    }
    Ok(super::filter(raw, &keep))
}
