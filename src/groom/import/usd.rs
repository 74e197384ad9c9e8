//! USD curves reader: a `.usda`, `.usdc` or `.usdz` stage in (read by the pure-Rust `openusd` crate); one [`RawCurves`] per UsdGeomBasisCurves prim out, in scene units (metres) and Y-up.
//!
//! What is honoured, per prim: `type` (linear, cubic), `basis` (bezier, bspline,
//! catmullRom), `wrap` (nonperiodic, pinned, periodic), `curveVertexCounts`, `points`
//! (authored default, or the earliest time sample; `guides.time` picks the sample held at a time code), `widths` at any interpolation
//! (constant, uniform, varying, vertex), the prim's world transform (every ancestor's
//! xformOps, stopping at `!resetXformStack!`), and the stage's `upAxis` (Z is turned to
//! comb's Y-up with (x, y, z) -> (x, z, -y)) and `metersPerUnit` (points are scaled to
//! metres; USD's fallback is 0.01, centimetres). Primvars, indexed or not, taken at each
//! curve's root: `displayColor`, the root UV (`st`, `groom_root_uv` or Blender's
//! `surface_uv_coordinate`; v is flipped, USD's origin being the bottom left and comb's,
//! glTF's, the top left), `groom_guide` and `groom_group_id`.
//!
//! Every count is checked against the arrays it indexes before anything is built from
//! it: a bad file is a located [`GroomError::Curves`], never a panic (the parser runs
//! under `catch_unwind`, so even a defect in it reaches the user as an error). A USDA
//! syntax error names `file:line:column` (the crate is vendored with its text reader
//! mended to read what Pixar's does: vendor/README.md).

use super::{Basis, RawCurves, Wrap};
use crate::groom::error::{GroomError, Result};
use glam::{DMat4, Vec2, Vec3};
use openusd::schemas::geom::{Imageable, Xformable};
use openusd::usd::{Prim, SchemaBase, SchemaKind, Stage, TimeCode};
use openusd::{sdf, usd};
use std::path::Path;

/// Options of the reader (from the groom's `guides` section).
#[derive(Clone, Debug, PartialEq)]
pub struct Options {
    /// Read only this prim (`/Groom/hair`); None reads every BasisCurves prim on the stage.
    pub prim: Option<String>,
    /// Multiplies every point and width after `metersPerUnit`.
    pub scale: f32,
    /// Refuse a curve its basis cannot use instead of skipping it with a warning (`guides.strict`).
    pub strict: bool,
    /// The time code to read time-sampled attributes at (`guides.time`): None takes the default value, else the
    /// earliest sample; a time takes the sample held at it (the last at or before it, else the first).
    pub time: Option<f64>,
}

/// Any prim seen through its xformOps (ancestors may be Xforms, Scopes or untyped `def`s).
struct Xformed(Prim);

impl SchemaBase for Xformed {
    const KIND: SchemaKind = SchemaKind::AbstractTyped;
    fn prim(&self) -> &Prim {
        &self.0
    }
}
impl Imageable for Xformed {}
impl Xformable for Xformed {}

/// Open a USD stage (the parser under `catch_unwind`): the stage, or the place to name and what is wrong (a USDA syntax
/// error at `file:line:column`).
pub fn open_stage(path: &Path, name: &str) -> std::result::Result<Stage, (String, String)> {
    let path_text = path
        .to_str()
        .ok_or_else(|| (name.to_string(), "the path is not valid UTF-8".to_string()))?
        .to_string();
    match std::panic::catch_unwind(|| Stage::open(&path_text)) {
        Ok(Ok(stage)) => Ok(stage),
        Ok(Err(e)) => Err(syntax_error(&e, path, name)
            .unwrap_or_else(|| (name.to_string(), format!("not a readable USD stage: {}", chain(&e))))),
        Err(_) => Err((
            name.to_string(),
            "not a readable USD stage: the USD parser failed on this file".into(),
        )),
    }
}

/// Read the curves of a USD stage. `name` is the file as the user wrote it, for messages.
pub fn read(path: &Path, name: &str, opts: &Options) -> Result<Vec<RawCurves>> {
    let err = |message: String| GroomError::Curves {
        path: name.to_string(),
        message,
    };
    let stage = open_stage(path, name).map_err(|(path, message)| GroomError::Curves { path, message })?;
    let read = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| read_stage(&stage, name, opts)));
    let curves = read.unwrap_or_else(|_| Err(err("the USD parser failed while reading this file's curves".into())))?;
    warn_composition_errors(&stage, name);
    Ok(curves)
}

/// A sublayer or reference that cannot be read is left out of the stage, as usd-core leaves it out: say so (a syntax
/// error in it names its file:line:column).
pub fn warn_composition_errors(stage: &Stage, name: &str) {
    let errors = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| stage.composition_errors()));
    for e in errors.unwrap_or_default() {
        eprintln!("warning: {name}: {e}");
    }
}

/// A USDA syntax error as `file:line:column: message`; the file as the user wrote it when it is the stage's own.
fn syntax_error(e: &anyhow::Error, path: &Path, name: &str) -> Option<(String, String)> {
    let p = e.downcast_ref::<openusd::usda::ParseError>()?;
    let same = |f: &str| {
        let canonical = |p: &Path| std::fs::canonicalize(p).ok();
        canonical(Path::new(f)).is_some_and(|f| Some(f) == canonical(path))
    };
    let file = match &p.file {
        Some(f) if !same(f) => f.clone(),
        _ => name.to_string(),
    };
    Some((
        format!("{file}:{}:{}", p.line, p.column),
        format!("USDA syntax error: {}", p.message),
    ))
}

pub(super) fn chain(e: &anyhow::Error) -> String {
    e.chain().map(|c| c.to_string()).collect::<Vec<_>>().join(": ")
}

fn read_stage(stage: &Stage, name: &str, opts: &Options) -> Result<Vec<RawCurves>> {
    let err = |message: String| GroomError::Curves {
        path: name.to_string(),
        message,
    };
    let usd_err = |what: &str, e: anyhow::Error| err(format!("{what}: {}", chain(&e)));
    let (z_up, meters) = stage_units(stage).map_err(err)?;
    let scale = meters * opts.scale as f64;

    let mut paths = Vec::new();
    let mut others = Vec::new();
    // What the stage holds by prim type, for the message when it holds no curves.
    let mut held: std::collections::BTreeMap<String, usize> = std::collections::BTreeMap::new();
    match &opts.prim {
        Some(p) => {
            let path = sdf::Path::new(p).map_err(|e| err(format!("guides.prim = \"{p}\" is not a prim path: {e}")))?;
            paths.push(path);
        }
        None => {
            for (p, ty) in typed_prims(stage).map_err(|e| usd_err("traversing the stage", e))? {
                *held
                    .entry(if ty.is_empty() { "untyped".into() } else { ty.clone() })
                    .or_default() += 1;
                match ty.as_str() {
                    "BasisCurves" => paths.push(p),
                    t @ ("NurbsCurves" | "HermiteCurves") => others.push(format!("{p} ({t})")),
                    _ => {}
                }
            }
        }
    }
    if paths.is_empty() {
        let also = if others.is_empty() {
            String::new()
        } else {
            format!("; comb reads BasisCurves only, not {}", others.join(", "))
        };
        let holds = if held.is_empty() {
            "no prims".to_string()
        } else {
            let mut by_count: Vec<(String, usize)> = held.into_iter().collect();
            by_count.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(&b.0)));
            by_count
                .iter()
                .map(|(t, n)| format!("{n} {t}"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        return Err(err(format!(
            "the stage has no UsdGeomBasisCurves prim; it holds {holds}{also}"
        )));
    }
    let mut out = Vec::with_capacity(paths.len());
    for path in paths {
        let prim = stage.prim(path.clone());
        let label = format!("{name}:{path}");
        let t = prim.type_name().map_err(|e| usd_err(path.as_str(), e))?;
        match t.as_ref().map(|t| t.as_str()) {
            Some("BasisCurves") => {}
            Some(other) => {
                return Err(GroomError::Curves {
                    path: label,
                    message: format!("guides.prim is a {other}, not a BasisCurves prim"),
                })
            }
            None => {
                return Err(GroomError::Curves {
                    path: label,
                    message: "guides.prim: no such prim on the stage".into(),
                })
            }
        }
        let m = world(&prim, stage, opts.time).map_err(|e| GroomError::Curves {
            path: label.clone(),
            message: format!("transform: {}", chain(&e)),
        })?;
        let at = At {
            prim: &prim,
            time: opts.time,
        };
        out.push(read_prim(at, &label, m, z_up, scale, opts.strict)?);
    }
    Ok(out)
}

/// The stage's `upAxis` (true: Z, turned to comb's Y-up) and `metersPerUnit` (USD's fallback: 0.01), checked.
pub fn stage_units(stage: &Stage) -> std::result::Result<(bool, f64), String> {
    let up = match stage
        .stage_metadata("upAxis")
        .map_err(|e| format!("upAxis: {}", chain(&e)))?
    {
        None => "Y".to_string(),
        Some(v) => v
            .try_as_token_ref()
            .map(|t| t.as_str().to_string())
            .ok_or_else(|| format!("upAxis = {v:?} is not a token: allowed \"Y\" or \"Z\""))?,
    };
    let z_up = match up.as_str() {
        "Y" => false,
        "Z" => true,
        other => return Err(format!("upAxis = \"{other}\" is not supported: allowed \"Y\" or \"Z\"")),
    };
    let meters = match stage
        .stage_metadata("metersPerUnit")
        .map_err(|e| format!("metersPerUnit: {}", chain(&e)))?
    {
        None => 0.01,
        Some(v) => number(&v).ok_or_else(|| format!("metersPerUnit = {v:?} is not a number"))?,
    };
    if !(meters.is_finite() && meters > 0.0) {
        return Err(format!("metersPerUnit = {meters} must be a positive finite number"));
    }
    Ok((z_up, meters))
}

/// Every prim on the stage (the default predicate) with its type name ("" when untyped).
pub fn typed_prims(stage: &Stage) -> anyhow::Result<Vec<(sdf::Path, String)>> {
    let mut all = Vec::new();
    stage.traverse(usd::PrimPredicate::DEFAULT, |p| all.push(p.clone()))?;
    all.into_iter()
        .map(|p| {
            let ty = stage.prim(p.clone()).type_name()?;
            Ok((p, ty.map(|t| t.as_str().to_string()).unwrap_or_default()))
        })
        .collect()
}

/// The prim's local-to-world matrix (glam, column vectors), from its own and its ancestors' xformOps at `time` (None:
/// the stage's start time code).
pub fn world(prim: &Prim, stage: &Stage, time: Option<f64>) -> anyhow::Result<DMat4> {
    let time = TimeCode::new(time.unwrap_or_else(|| stage.start_time_code()));
    let mut m = DMat4::IDENTITY;
    let mut at = Some(prim.path().clone());
    while let Some(p) = at {
        if p == sdf::Path::abs_root() {
            break;
        }
        let x = Xformed(stage.prim(p.clone()));
        // USD matrices act on row vectors (p' = p M); glam's columns from USD's rows are M's transpose, acting on columns.
        let local = DMat4::from_cols_array(&x.local_to_parent_transform(time)?.0);
        m = local * m;
        if x.resets_xform_stack()? {
            break;
        }
        at = p.parent();
    }
    Ok(m)
}

fn number(v: &sdf::Value) -> Option<f64> {
    match v {
        sdf::Value::Double(x) => Some(*x),
        sdf::Value::Float(x) => Some(*x as f64),
        sdf::Value::Int(x) => Some(*x as f64),
        sdf::Value::Int64(x) => Some(*x as f64),
        _ => None,
    }
}

/// An attribute's value at `time` (see [`Options::time`]): None takes its default, or else its earliest sample; a time
/// takes the sample held at it (the last at or before it, the first when it is before them all), or the default when
/// the attribute has no samples, as USD resolves a numeric time code with held interpolation.
pub fn value_at(prim: &Prim, attr: &str, time: Option<f64>) -> anyhow::Result<Option<sdf::Value>> {
    let a = prim.attribute(attr);
    let times = a.time_sample_times()?;
    match time {
        None => {
            if let Some(v) = a.get::<sdf::Value>()? {
                return Ok(Some(v));
            }
            match times.first() {
                Some(&t) => a.get_at::<sdf::Value>(TimeCode::new(t)),
                None => Ok(None),
            }
        }
        Some(t) => match held(&times, t) {
            Some(at) => a.get_at::<sdf::Value>(TimeCode::new(at)),
            None => a.get::<sdf::Value>(),
        },
    }
}

/// The sample time held at `t` among ascending `times`: the last at or before `t`, else the first; None when empty.
pub fn held(times: &[f64], t: f64) -> Option<f64> {
    let after = times.partition_point(|&s| s <= t);
    times.get(after.saturating_sub(1)).copied()
}

/// One prim read at one time (guides.time).
#[derive(Clone, Copy)]
struct At<'a> {
    prim: &'a Prim,
    time: Option<f64>,
}

fn value(at: At, attr: &str) -> anyhow::Result<Option<sdf::Value>> {
    value_at(at.prim, attr, at.time)
}

fn token(prim: At, attr: &str) -> anyhow::Result<Option<String>> {
    Ok(value(prim, attr)?
        .and_then(|v| v.try_as_token())
        .map(|t| t.as_str().to_string()))
}

/// How a primvar's values map onto the curves.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Interp {
    Constant,
    Uniform,
    Varying,
    Vertex,
}

/// Counts of one prim, for mapping primvars to each curve's root.
struct Layout<'a> {
    counts: &'a [u32],
    /// First vertex of each curve.
    first_vertex: Vec<usize>,
    /// First varying value of each curve (varying = one per segment end).
    first_varying: Vec<usize>,
    varying_total: usize,
}

impl Layout<'_> {
    /// Index into a primvar of `interp` holding `len` values for curve `c`'s root, or a message why the length is wrong.
    fn root_index(&self, interp: Interp, len: usize) -> std::result::Result<Box<dyn Fn(usize) -> usize + '_>, String> {
        let (want, f): (usize, Box<dyn Fn(usize) -> usize>) = match interp {
            Interp::Constant => (1, Box::new(|_| 0)),
            Interp::Uniform => (self.counts.len(), Box::new(|c| c)),
            Interp::Vertex => (
                self.first_vertex
                    .last()
                    .map_or(0, |f| f + *self.counts.last().unwrap_or(&0) as usize),
                Box::new(|c| self.first_vertex[c]),
            ),
            Interp::Varying => (self.varying_total, Box::new(|c| self.first_varying[c])),
        };
        if len != want {
            return Err(format!(
                "{len} values at {interp:?} interpolation; the curves need {want}"
            ));
        }
        Ok(f)
    }
}

/// A primvar's interpolation: as authored, else `fallback`, except that one value with none authored is constant (as
/// USD reads `widths = [0.2]`: one width for every curve).
fn interpolation(prim: &Prim, attr: &str, fallback: Interp, len: usize) -> std::result::Result<Interp, String> {
    let got = prim
        .attribute(attr)
        .get_metadata::<sdf::Value>("interpolation")
        .map_err(|e| chain(&e))?;
    let Some(v) = got else {
        return Ok(if len == 1 { Interp::Constant } else { fallback });
    };
    let t = v.try_as_token().map(|t| t.as_str().to_string()).unwrap_or_default();
    match t.as_str() {
        "constant" => Ok(Interp::Constant),
        "uniform" => Ok(Interp::Uniform),
        "varying" | "faceVarying" => Ok(Interp::Varying),
        "vertex" => Ok(Interp::Vertex),
        other => Err(format!(
            "interpolation \"{other}\" is not one of constant, uniform, varying, vertex"
        )),
    }
}

/// A primvar's values (resolved through `:indices` when indexed), converted by `conv`: its interpolation and every
/// element (one per curve root when taken by [`taken`]), the length checked against the curves.
fn resolved<T>(
    prim: At,
    attr: &str,
    fallback: Interp,
    layout: &Layout,
    conv: impl Fn(&sdf::Value) -> Option<Vec<T>>,
) -> std::result::Result<Option<(Interp, Vec<T>)>, String>
where
    T: Copy,
{
    let Some(raw) = value(prim, attr).map_err(|e| chain(&e))? else {
        return Ok(None);
    };
    let values = conv(&raw).ok_or_else(|| format!("{attr} has an unsupported type ({})", kind(&raw)))?;
    let indices = match value(prim, &format!("{attr}:indices")).map_err(|e| chain(&e))? {
        None => None,
        Some(sdf::Value::IntVec(ix)) => Some(ix),
        Some(other) => return Err(format!("{attr}:indices has type {}, not int[]", kind(&other))),
    };
    let len = indices.as_ref().map_or(values.len(), Vec::len);
    let interp = interpolation(prim.prim, attr, fallback, len).map_err(|m| format!("{attr}: {m}"))?;
    let _checked = layout.root_index(interp, len).map_err(|m| format!("{attr}: {m}"))?;
    let Some(ix) = indices else {
        return Ok(Some((interp, values)));
    };
    let mut out = Vec::with_capacity(ix.len());
    for (i, &j) in ix.iter().enumerate() {
        let j = usize::try_from(j)
            .ok()
            .filter(|&j| j < values.len())
            .ok_or_else(|| format!("{attr}:indices[{i}] = {j} is outside the {} values", values.len()))?;
        out.push(values[j]);
    }
    Ok(Some((interp, out)))
}

/// A primvar taken at each curve's root, and (when per vertex or varying) along every curve.
struct Taken<T> {
    roots: Vec<T>,
    along: super::Along<T>,
}

/// A primvar's values at each curve's root (see [`taken`]).
fn roots<T>(t: std::result::Result<Option<Taken<T>>, String>) -> std::result::Result<Option<Vec<T>>, String> {
    Ok(t?.map(|t| t.roots))
}

fn taken<T>(
    prim: At,
    attr: &str,
    fallback: Interp,
    layout: &Layout,
    conv: impl Fn(&sdf::Value) -> Option<Vec<T>>,
) -> std::result::Result<Option<Taken<T>>, String>
where
    T: Copy,
{
    let Some((interp, values)) = resolved(prim, attr, fallback, layout, conv)? else {
        return Ok(None);
    };
    let at = layout.root_index(interp, values.len())?;
    let roots = (0..layout.counts.len()).map(|c| values[at(c)]).collect();
    let along = match interp {
        Interp::Vertex => super::Along::new(values, false),
        Interp::Varying => super::Along::new(values, true),
        Interp::Constant | Interp::Uniform => super::Along::default(),
    };
    Ok(Some(Taken { roots, along }))
}

pub(super) fn kind(v: &sdf::Value) -> String {
    let s = format!("{v:?}");
    s.split(['(', ' ', '{']).next().unwrap_or("?").to_string()
}

pub(super) fn vec3s(v: &sdf::Value) -> Option<Vec<Vec3>> {
    match v {
        sdf::Value::Vec3fVec(p) => Some(p.iter().map(|p| Vec3::new(p.x, p.y, p.z)).collect()),
        sdf::Value::Vec3dVec(p) => Some(
            p.iter()
                .map(|p| Vec3::new(p.x as f32, p.y as f32, p.z as f32))
                .collect(),
        ),
        sdf::Value::Vec3hVec(p) => Some(
            p.iter()
                .map(|p| Vec3::new(p.x.to_f32(), p.y.to_f32(), p.z.to_f32()))
                .collect(),
        ),
        sdf::Value::Vec3f(p) => Some(vec![Vec3::new(p.x, p.y, p.z)]),
        _ => None,
    }
}

pub(super) fn vec2s(v: &sdf::Value) -> Option<Vec<Vec2>> {
    match v {
        sdf::Value::Vec2fVec(p) => Some(p.iter().map(|p| Vec2::new(p.x, p.y)).collect()),
        sdf::Value::Vec2dVec(p) => Some(p.iter().map(|p| Vec2::new(p.x as f32, p.y as f32)).collect()),
        sdf::Value::Vec2hVec(p) => Some(p.iter().map(|p| Vec2::new(p.x.to_f32(), p.y.to_f32())).collect()),
        sdf::Value::Vec2f(p) => Some(vec![Vec2::new(p.x, p.y)]),
        _ => None,
    }
}

fn floats(v: &sdf::Value) -> Option<Vec<f32>> {
    match v {
        sdf::Value::FloatVec(x) => Some(x.clone()),
        sdf::Value::DoubleVec(x) => Some(x.iter().map(|&x| x as f32).collect()),
        sdf::Value::HalfVec(x) => Some(x.iter().map(|x| x.to_f32()).collect()),
        sdf::Value::Float(x) => Some(vec![*x]),
        sdf::Value::Double(x) => Some(vec![*x as f32]),
        _ => None,
    }
}

pub(super) fn ints(v: &sdf::Value) -> Option<Vec<i64>> {
    match v {
        sdf::Value::IntVec(x) => Some(x.iter().map(|&x| x as i64).collect()),
        sdf::Value::Int64Vec(x) => Some(x.clone()),
        sdf::Value::UintVec(x) => Some(x.iter().map(|&x| x as i64).collect()),
        sdf::Value::UcharVec(x) => Some(x.iter().map(|&x| x as i64).collect()),
        sdf::Value::BoolVec(x) => Some(x.iter().map(|&x| x as i64).collect()),
        sdf::Value::FloatVec(x) => Some(
            x.iter()
                .map(|&x| if x.is_finite() { x.round() as i64 } else { -1 })
                .collect(),
        ),
        sdf::Value::Int(x) => Some(vec![*x as i64]),
        sdf::Value::Bool(x) => Some(vec![*x as i64]),
        _ => None,
    }
}

fn read_prim(prim: At, label: &str, m: DMat4, z_up: bool, scale: f64, strict: bool) -> Result<RawCurves> {
    let err = |message: String| GroomError::Curves {
        path: label.to_string(),
        message,
    };
    let usd_err = |what: &str, e: anyhow::Error| err(format!("{what}: {}", chain(&e)));
    let ty = token(prim, "type")
        .map_err(|e| usd_err("type", e))?
        .unwrap_or_else(|| "cubic".into());
    let basis = match ty.as_str() {
        "linear" => Basis::Linear,
        "cubic" => match token(prim, "basis")
            .map_err(|e| usd_err("basis", e))?
            .as_deref()
            .unwrap_or("bezier")
        {
            "bezier" => Basis::Bezier,
            "bspline" => Basis::Bspline,
            "catmullRom" => Basis::CatmullRom,
            other => {
                return Err(err(format!(
                    "basis = \"{other}\" is not supported: allowed bezier, bspline, catmullRom"
                )))
            }
        },
        other => {
            return Err(err(format!(
                "type = \"{other}\" is not supported: allowed linear, cubic"
            )))
        }
    };
    let wrap = match token(prim, "wrap")
        .map_err(|e| usd_err("wrap", e))?
        .as_deref()
        .unwrap_or("nonperiodic")
    {
        "nonperiodic" => Wrap::Nonperiodic,
        "pinned" => Wrap::Pinned,
        "periodic" => Wrap::Periodic,
        other => {
            return Err(err(format!(
                "wrap = \"{other}\" is not supported: allowed nonperiodic, pinned, periodic"
            )))
        }
    };
    let mut raw = RawCurves::new(label, basis, wrap);

    let counts = match value(prim, "curveVertexCounts").map_err(|e| usd_err("curveVertexCounts", e))? {
        Some(sdf::Value::IntVec(c)) => c,
        Some(other) => return Err(err(format!("curveVertexCounts has type {}, not int[]", kind(&other)))),
        None => return Err(err("curveVertexCounts is not authored".into())),
    };
    if counts.is_empty() {
        return Err(err("curveVertexCounts is empty: the prim has zero curves".into()));
    }
    let points = match value(prim, "points").map_err(|e| usd_err("points", e))? {
        Some(v) => vec3s(&v).ok_or_else(|| err(format!("points has type {}, not point3f[]", kind(&v))))?,
        None => return Err(err("points is not authored".into())),
    };
    let min = super::min_vertices(basis, wrap);
    let mut total = 0usize;
    raw.counts.reserve(counts.len());
    // Curves the basis cannot use: (index, why). Skipped after every array is read (they keep their place in the
    // layout of vertex and uniform primvars), or refused under guides.strict.
    let mut unusable: Vec<(usize, String)> = Vec::new();
    for (i, &c) in counts.iter().enumerate() {
        if c < 0 {
            return Err(err(format!("curveVertexCounts[{i}] = {c} is negative")));
        }
        let why = if c < min as i32 {
            Some(format!(
                "{c} vertices: a {} curve needs at least {min}",
                super::describe(basis, wrap)
            ))
        } else if basis == Basis::Bezier && !super::bezier_count_ok(c as u32, wrap) {
            let rule = if wrap == Wrap::Periodic {
                "a multiple of 3"
            } else {
                "3k + 1"
            };
            Some(format!(
                "{c} vertices: a {} curve's vertex count must be {rule}",
                super::describe(basis, wrap)
            ))
        } else {
            None
        };
        if let Some(why) = why {
            if strict {
                return Err(err(format!("curveVertexCounts[{i}] = {why} (guides.strict)")));
            }
            unusable.push((i, why));
        }
        total = total
            .checked_add(c as usize)
            .ok_or_else(|| err("curveVertexCounts overflow".into()))?;
        raw.counts.push(c as u32);
    }
    if total != points.len() {
        return Err(err(format!(
            "curveVertexCounts sum to {total} vertices but points holds {}",
            points.len()
        )));
    }
    if let Some(i) = points.iter().position(|p| !p.is_finite()) {
        let (curve, _) = super::curve_of(&raw.counts, i);
        return Err(err(format!(
            "points[{i}] (curve {curve}) = {:?} is not finite: NaN and infinities are rejected",
            points[i].to_array()
        )));
    }
    let (uniform_scale, to_world) = {
        let lin = glam::DMat3::from_mat4(m);
        (lin.determinant().abs().cbrt() * scale, |p: Vec3| -> Vec3 {
            let w = m.transform_point3(p.as_dvec3());
            let w = if z_up { glam::DVec3::new(w.x, w.z, -w.y) } else { w };
            (w * scale).as_vec3()
        })
    };
    raw.points = points.into_iter().map(to_world).collect();
    if let Some(i) = raw.points.iter().position(|p| !p.is_finite()) {
        return Err(err(format!(
            "points[{i}] is not finite after the prim's transform and metersPerUnit"
        )));
    }

    let mut first_vertex = Vec::with_capacity(raw.counts.len());
    let mut first_varying = Vec::with_capacity(raw.counts.len());
    let (mut v, mut vy) = (0usize, 0usize);
    for &c in &raw.counts {
        first_vertex.push(v);
        first_varying.push(vy);
        v += c as usize;
        vy += super::segments(c, basis, wrap) + usize::from(wrap != Wrap::Periodic);
    }
    let layout = Layout {
        counts: &raw.counts,
        first_vertex,
        first_varying,
        varying_total: vy,
    };
    if let Some(w) = taken(prim, "widths", Interp::Vertex, &layout, floats).map_err(err)? {
        let bad = |x: &&f32| !(x.is_finite() && **x >= 0.0);
        if let Some((i, x)) = w.roots.iter().enumerate().find(|(_, x)| bad(x)) {
            return Err(err(format!(
                "widths at the root of curve {i} = {x}: widths must be finite and >= 0"
            )));
        }
        if let Some((i, x)) = w.along.values.iter().enumerate().find(|(_, x)| bad(x)) {
            return Err(err(format!("widths[{i}] = {x}: widths must be finite and >= 0")));
        }
        let radius = |w: &f32| (*w as f64 * 0.5 * uniform_scale) as f32;
        raw.radius = w.roots.iter().map(radius).collect();
        raw.radius_along = super::Along::new(w.along.values.iter().map(radius).collect(), w.along.varying);
    }
    // Colour: displayColor, else Unreal's groom_color.
    for attr in ["primvars:displayColor", "primvars:groom_color"] {
        if let Some(c) = taken(prim, attr, Interp::Constant, &layout, vec3s).map_err(err)? {
            if let Some(i) = c.along.values.iter().chain(&c.roots).position(|c| !c.is_finite()) {
                return Err(err(format!("{attr}[{i}] is not finite")));
            }
            raw.color = c.roots;
            raw.color_along = c.along;
            break;
        }
    }
    if let Some(r) = taken(prim, "primvars:groom_roughness", Interp::Uniform, &layout, floats).map_err(err)? {
        if let Some((i, x)) = r
            .along
            .values
            .iter()
            .chain(&r.roots)
            .enumerate()
            .find(|(_, x)| !(x.is_finite() && **x >= 0.0))
        {
            return Err(err(format!(
                "primvars:groom_roughness[{i}] = {x}: a roughness must be finite and >= 0"
            )));
        }
        if r.along.is_empty() {
            raw.roughness = r.roots;
        }
        raw.roughness_along = r.along;
    }
    for uv in [
        "primvars:groom_root_uv",
        "primvars:surface_uv_coordinate",
        "primvars:st",
    ] {
        if let Some(u) = roots(taken(prim, uv, Interp::Uniform, &layout, vec2s)).map_err(err)? {
            // USD texture coordinates start at the bottom left, comb's (glTF's) at the top left.
            raw.uv = u
                .into_iter()
                .map(|u| {
                    if u.is_finite() {
                        Vec2::new(u.x, 1.0 - u.y)
                    } else {
                        Vec2::ZERO
                    }
                })
                .collect();
            break;
        }
    }
    if let Some(g) = roots(taken(prim, "primvars:groom_guide", Interp::Uniform, &layout, ints)).map_err(err)? {
        raw.guide = g.into_iter().map(|g| g != 0).collect();
    }
    if let Some(g) = roots(taken(prim, "primvars:groom_group_id", Interp::Uniform, &layout, ints)).map_err(err)? {
        if let Some((i, x)) = g.iter().enumerate().find(|(_, x)| !(0..=u32::MAX as i64).contains(*x)) {
            return Err(err(format!(
                "primvars:groom_group_id of curve {i} = {x}: allowed 0 ..= {}",
                u32::MAX
            )));
        }
        raw.group = g.into_iter().map(|g| g as u32).collect();
    }
    if unusable.is_empty() {
        return Ok(raw);
    }
    if unusable.len() == raw.counts.len() {
        let (i, why) = &unusable[0];
        return Err(err(format!(
            "every one of its {} curves is unusable (curve {i}: {why}): nothing to import",
            raw.counts.len()
        )));
    }
    let listed: Vec<String> = unusable
        .iter()
        .take(5)
        .map(|(i, why)| format!("curve {i} ({why})"))
        .collect();
    let more = unusable.len().saturating_sub(listed.len());
    eprintln!(
        "warning: {label}: skipped {} of {} curves its basis cannot use: {}{} (guides.strict: true refuses instead)",
        unusable.len(),
        raw.counts.len(),
        listed.join(", "),
        if more > 0 {
            format!(" and {more} more")
        } else {
            String::new()
        }
    );
    Ok(without_curves(
        raw,
        &unusable.iter().map(|(i, _)| *i).collect::<Vec<_>>(),
    ))
}

/// `raw` without the curves at `skip` (ascending): their vertices and their per-curve values.
fn without_curves(raw: RawCurves, skip: &[usize]) -> RawCurves {
    let mut out = RawCurves::new(raw.name.clone(), raw.basis, raw.wrap);
    let keep = |c: usize| skip.binary_search(&c).is_err();
    let mut first = 0usize;
    for (c, &n) in raw.counts.iter().enumerate() {
        if keep(c) {
            out.counts.push(n);
            out.points.extend_from_slice(&raw.points[first..first + n as usize]);
        }
        first += n as usize;
    }
    fn kept<T: Copy>(v: &[T], keep: &dyn Fn(usize) -> bool) -> Vec<T> {
        v.iter()
            .enumerate()
            .filter(|(c, _)| keep(*c))
            .map(|(_, x)| *x)
            .collect()
    }
    out.radius = kept(&raw.radius, &keep);
    out.color = kept(&raw.color, &keep);
    out.uv = kept(&raw.uv, &keep);
    out.guide = kept(&raw.guide, &keep);
    out.group = kept(&raw.group, &keep);
    out.roughness = kept(&raw.roughness, &keep);
    out.radius_along = raw.radius_along.kept(&raw.counts, raw.basis, raw.wrap, &keep);
    out.color_along = raw.color_along.kept(&raw.counts, raw.basis, raw.wrap, &keep);
    out.roughness_along = raw.roughness_along.kept(&raw.counts, raw.basis, raw.wrap, &keep);
    out
}
