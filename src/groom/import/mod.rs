//! Curves from files: a USD or cyHair path and the groom's `guides` section in; curves resampled to comb's control points, in scene units and Y-up, out.
//!
//! Each reader (`usd.rs`, `cyhair.rs`) turns its file into [`RawCurves`]: the curves as
//! the file has them (its basis, its vertex counts), already transformed to scene units
//! and Y-up. [`resample`] then evaluates every curve exactly under its basis and wrap and
//! samples it at `control_points` evenly spaced parameters, root first, so every guide
//! comb bakes has the same count whatever the file held. A curve whose vertex count
//! equals `control_points` under an interpolating basis (linear, Catmull-Rom pinned)
//! comes back with its own points unchanged.

pub mod alembic;
pub mod cyhair;
pub mod ogawa;
pub mod usd;
pub mod usd_mesh;

use super::bind::Bvh;
use super::error::{GroomError, Result};
use super::guides::GuideSet;
use super::hairmap::{HairMap, MIN_ALPHA};
use super::load::Origin;
use super::mesh::Mesh;
use super::schema::{Groom, Take};
use glam::{Vec2, Vec3};
use std::path::Path;

/// Largest curves file read (a 100,000-strand, 2-million-point groom is about 30 MB).
pub const MAX_CURVES_BYTES: u64 = 4 << 30;

/// What an import found, for the user: counts and how well the roots sit on the scalp.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Report {
    /// The file as the user named it.
    pub file: String,
    /// Curves in the file.
    pub curves: usize,
    /// Vertices in the file.
    pub points: usize,
    /// Curves that became guides.
    pub taken: usize,
    /// Curves left out because `guides.take = flagged` and their flag is 0.
    pub unflagged: usize,
    /// Curves left out because the hair map's alpha at their root is below 0.05.
    pub masked: usize,
    /// Roots farther than `guides.bind_tolerance` from the scalp mesh.
    pub far: usize,
    /// The largest root-to-mesh distance.
    pub worst: f32,
    /// The tolerance they were measured against.
    pub tolerance: f32,
}

impl Report {
    /// The warning to show when roots sit off the scalp, None when every root is within tolerance.
    pub fn warning(&self) -> Option<String> {
        (self.far > 0).then(|| {
            format!(
                "{}: {} of {} roots are farther than guides.bind_tolerance = {} from the scalp mesh (worst {:.4} scene units); they are bound to the closest point but not moved",
                self.file, self.far, self.taken, self.tolerance, self.worst
            )
        })
    }

    /// One line saying what was imported.
    pub fn summary(&self) -> String {
        let mut s = format!(
            "{}: {} curves, {} points; {} guides",
            self.file, self.curves, self.points, self.taken
        );
        if self.unflagged > 0 {
            s += &format!(" ({} curves without primvars:groom_guide left out)", self.unflagged);
        }
        if self.masked > 0 {
            s += &format!(" ({} roots masked by the hair map)", self.masked);
        }
        s
    }
}

/// The file formats comb imports, by extension.
pub const EXTENSIONS: &[&str] = &["usda", "usdc", "usdz", "usd", "hair", "abc"];

/// Read the curves of `path` (by extension). `name` is the file as shown to the user.
pub fn read(path: &Path, name: &str, groom: &Groom) -> Result<Vec<RawCurves>> {
    let err = |message: String| GroomError::Curves {
        path: name.to_string(),
        message,
    };
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .unwrap_or_default();
    // A Git LFS pointer in place of the file is said as such, whatever the extension (the readers would call it corrupt).
    if let Some(pointer) = super::read::head(path, 1025)
        .ok()
        .and_then(|h| super::read::lfs_pointer(&h))
    {
        return Err(err(format!("guides.source: {pointer}")));
    }
    match ext.as_str() {
        "hair" => {
            let bytes = super::read::read_regular(path, MAX_CURVES_BYTES)
                .map_err(|e| err(format!("cannot read guides.source: {e}")))?;
            let opts = cyhair::Options {
                z_up: groom.guides.z_up,
                scale: groom.guides.scale,
            };
            Ok(vec![cyhair::read(&bytes, name, &opts)?])
        }
        "abc" => {
            let bytes = super::read::read_regular(path, MAX_CURVES_BYTES)
                .map_err(|e| err(format!("cannot read guides.source: {e}")))?;
            let opts = alembic::Options {
                object: groom.guides.prim.clone(),
                scale: groom.guides.scale,
                strict: groom.guides.strict,
                time: sample_time(groom, name)?,
            };
            alembic::read(&bytes, name, &opts)
        }
        "usda" | "usdc" | "usdz" | "usd" => {
            // The USD reader opens the file itself: check first that it is a regular file within the cap.
            let meta = std::fs::metadata(path).map_err(|e| err(format!("cannot read guides.source: {e}")))?;
            if let Some(kind) = super::read::not_regular(&meta) {
                return Err(err(format!(
                    "cannot read guides.source: it is {kind}, not a regular file"
                )));
            }
            if meta.len() > MAX_CURVES_BYTES {
                return Err(err(format!(
                    "cannot read guides.source: {} bytes is past the {MAX_CURVES_BYTES}-byte limit",
                    meta.len()
                )));
            }
            usd::read(
                path,
                name,
                &usd::Options {
                    prim: groom.guides.prim.clone(),
                    scale: groom.guides.scale,
                    strict: groom.guides.strict,
                    time: sample_time(groom, name)?,
                },
            )
        }
        _ => Err(err(format!(
            "guides.source: \".{ext}\" is not a curves format comb reads: allowed {}",
            EXTENSIONS
                .iter()
                .map(|e| format!(".{e}"))
                .collect::<Vec<_>>()
                .join(", ")
        ))),
    }
}

/// `guides.time` as a time code: None, or the finite number its text holds (an error naming the field otherwise).
pub fn sample_time(groom: &Groom, file: &str) -> Result<Option<f64>> {
    let Some(text) = &groom.guides.time else {
        return Ok(None);
    };
    match text.trim().parse::<f64>() {
        Ok(t) if t.is_finite() => Ok(Some(t)),
        _ => Err(GroomError::Invalid {
            file: file.to_string(),
            path: "guides.time".into(),
            message: format!("\"{text}\" is not a time code: write a finite number, e.g. \"12\" or \"-0.5\""),
        }),
    }
}

/// Import the guides a groom's `guides.source` names: read, select, resample, bind to the scalp and mask by the hair map.
pub fn guides(groom: &Groom, origin: &Origin, mesh: &Mesh, hair_map: Option<&HairMap>) -> Result<(GuideSet, Report)> {
    let source = groom.guides.source.as_deref().unwrap_or_default();
    let name = origin.asset_name(source);
    let Some(path) = origin.resolve(source) else {
        return Err(GroomError::Curves {
            path: name,
            message: "the embedded groom cannot import curves: save the groom to a file first".into(),
        });
    };
    let batches = read(&path, &name, groom)?;
    assemble(groom, &name, batches, mesh, hair_map)
}

/// Turn read curves into guides (see [`guides`]).
pub fn assemble(
    groom: &Groom,
    name: &str,
    batches: Vec<RawCurves>,
    mesh: &Mesh,
    hair_map: Option<&HairMap>,
) -> Result<(GuideSet, Report)> {
    let err = |message: String| GroomError::Curves {
        path: name.to_string(),
        message,
    };
    let c = groom.guides.control_points;
    let mut report = Report {
        file: name.to_string(),
        tolerance: groom.guides.bind_tolerance,
        ..Report::default()
    };
    let flagged = groom.guides.take == Take::Flagged;
    if flagged && batches.iter().all(|b| b.guide.is_empty()) {
        return Err(err(
            "guides.take = flagged, but the file has no primvars:groom_guide: use take: all".into(),
        ));
    }
    let default_color = Vec3::from(groom.strands.color.map(super::color::srgb_to_linear));
    let mut set = GuideSet {
        control_points: c,
        ..GuideSet::default()
    };
    let (mut radius, mut color, mut group, mut uv) = (vec![], vec![], vec![], vec![]);
    let any_radius = groom.guides.file_widths && batches.iter().any(|b| !b.radius.is_empty());
    let any_color = batches.iter().any(|b| !b.color.is_empty());
    let any_group = batches.iter().any(|b| !b.group.is_empty());
    // Values along the curves: per control point for every guide once any curve has them (the others constant).
    let any_radius_along = groom.guides.file_widths && batches.iter().any(|b| !b.radius_along.is_empty());
    let any_color_along = batches.iter().any(|b| !b.color_along.is_empty());
    let any_roughness = batches
        .iter()
        .any(|b| !b.roughness.is_empty() || !b.roughness_along.is_empty());
    let (mut radius_along, mut color_along, mut roughness_along) = (vec![], vec![], vec![]);
    let mut resampled = Vec::new();
    for mut b in batches {
        report.curves += b.count();
        report.points += b.points.len();
        if flagged {
            let keep: Vec<bool> = if b.guide.is_empty() {
                vec![false; b.count()]
            } else {
                b.guide.clone()
            };
            report.unflagged += keep.iter().filter(|k| !**k).count();
            b = filter(b, &keep);
        }
        let n = b.count();
        resample(&b, c, &mut resampled);
        radius.extend((0..n).map(|i| b.radius.get(i).copied().unwrap_or(groom.strands.radius)));
        color.extend((0..n).map(|i| b.color.get(i).copied().unwrap_or(default_color)));
        group.extend((0..n).map(|i| b.group.get(i).copied().unwrap_or(0)));
        uv.extend((0..n).map(|i| b.uv.get(i).copied()));
        let cp = c as usize;
        let each = |v: &dyn Fn(usize) -> f32| (0..n).flat_map(|i| std::iter::repeat_n(v(i), cp)).collect::<Vec<_>>();
        if any_radius_along {
            if b.radius_along.is_empty() {
                radius_along.extend(each(&|i| radius[radius.len() - n + i]));
            } else {
                resample_along(&b, &b.radius_along, c, Vec3::splat, |v| v.x.max(0.0), &mut radius_along);
            }
        }
        if any_color_along {
            if b.color_along.is_empty() {
                color_along.extend((0..n).flat_map(|i| std::iter::repeat_n(color[color.len() - n + i], cp)));
            } else {
                resample_along(&b, &b.color_along, c, |v| v, |v| v.max(Vec3::ZERO), &mut color_along);
            }
        }
        if any_roughness {
            if b.roughness_along.is_empty() {
                roughness_along.extend(each(&|i| b.roughness.get(i).copied().unwrap_or(1.0)));
            } else {
                resample_along(
                    &b,
                    &b.roughness_along,
                    c,
                    Vec3::splat,
                    |v| v.x.max(0.0),
                    &mut roughness_along,
                );
            }
        }
    }
    if uv.is_empty() {
        return Err(err(if flagged {
            "no curve has primvars:groom_guide = 1".into()
        } else {
            "the file has zero curves".into()
        }));
    }
    if let Some(i) = resampled.iter().position(|p| !p.is_finite()) {
        return Err(err(format!("curve {} is not finite once resampled", i / c as usize)));
    }
    let bvh = Bvh::new(mesh);
    let cp = c as usize;
    for (i, file_uv) in uv.into_iter().enumerate() {
        let points = &resampled[i * cp..(i + 1) * cp];
        let root = points[0];
        let bound = bvh.closest(root).ok_or_else(|| GroomError::Mesh {
            path: groom.scalp.mesh.clone(),
            message: "the scalp mesh has no triangles to bind imported roots to".into(),
        })?;
        if bound.distance > groom.guides.bind_tolerance {
            report.far += 1;
        }
        report.worst = report.worst.max(bound.distance);
        let root_uv = file_uv.unwrap_or(bound.uv);
        if hair_map.is_some_and(|m| m.sample(root_uv) < MIN_ALPHA) {
            report.masked += 1;
            continue;
        }
        set.roots.push(root);
        set.normals.push(bound.normal);
        set.uvs.push(root_uv);
        set.lengths.push(points.windows(2).map(|w| w[0].distance(w[1])).sum());
        set.points.extend_from_slice(points);
        if any_radius {
            set.radius.push(radius[i]);
        }
        if any_color {
            set.color.push(color[i]);
        }
        if any_group {
            set.group.push(group[i]);
        }
        let span = i * cp..(i + 1) * cp;
        if any_radius_along {
            set.point_radius.extend_from_slice(&radius_along[span.clone()]);
        }
        if any_color_along {
            set.point_color.extend_from_slice(&color_along[span.clone()]);
        }
        if any_roughness {
            set.point_roughness.extend_from_slice(&roughness_along[span]);
        }
    }
    report.taken = set.count();
    if set.count() == 0 {
        return Err(err(format!(
            "the hair map masks every one of the {} curves' roots",
            report.masked
        )));
    }
    Ok((set, report))
}

/// Keep the curves whose `keep` is true.
fn filter(b: RawCurves, keep: &[bool]) -> RawCurves {
    let mut out = RawCurves::new(b.name.clone(), b.basis, b.wrap);
    let mut first = 0usize;
    let pick = |v: &[Vec3], i: usize| v.get(i).copied();
    for (i, &n) in b.counts.iter().enumerate() {
        if keep[i] {
            out.counts.push(n);
            out.points.extend_from_slice(&b.points[first..first + n as usize]);
            out.radius.extend(b.radius.get(i));
            out.color.extend(pick(&b.color, i));
            out.uv.extend(b.uv.get(i));
            out.guide.extend(b.guide.get(i));
            out.group.extend(b.group.get(i));
            out.roughness.extend(b.roughness.get(i));
        }
        first += n as usize;
    }
    let k = |c: usize| keep[c];
    out.radius_along = b.radius_along.kept(&b.counts, b.basis, b.wrap, &k);
    out.color_along = b.color_along.kept(&b.counts, b.basis, b.wrap, &k);
    out.roughness_along = b.roughness_along.kept(&b.counts, b.basis, b.wrap, &k);
    out
}

/// How a curve's vertices define it (UsdGeomBasisCurves `type` + `basis`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Basis {
    /// Straight segments through the vertices (`type = "linear"`; every cyHair file).
    Linear,
    /// Cubic Bézier: segments of 4 vertices sharing their end points (vstep 3).
    Bezier,
    /// Uniform cubic B-spline (vstep 1; approximates its vertices).
    Bspline,
    /// Catmull-Rom (vstep 1; passes through its interior vertices).
    CatmullRom,
}

/// What happens at a curve's ends (UsdGeomBasisCurves `wrap`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Wrap {
    /// The curve spans the segments its vertices make, no more.
    Nonperiodic,
    /// Phantom end points make B-spline and Catmull-Rom curves reach their first and last vertex.
    Pinned,
    /// The curve closes on itself (a loop: unusual for hair, evaluated from its first vertex round to it again).
    Periodic,
}

/// Curves as a file has them, in scene units and Y-up, before resampling.
#[derive(Clone, Debug, PartialEq)]
pub struct RawCurves {
    /// Where they came from, for messages: `file.usdc:/Groom/hair` or `file.hair`.
    pub name: String,
    /// The basis of every curve in this batch.
    pub basis: Basis,
    /// The wrap of every curve in this batch.
    pub wrap: Wrap,
    /// Vertices of each curve.
    pub counts: Vec<u32>,
    /// Every vertex, curve-major, root first.
    pub points: Vec<Vec3>,
    /// Root radius (half the width at the root) of each curve; empty when the file has no widths.
    pub radius: Vec<f32>,
    /// Linear RGB colour of each curve; empty when the file has none.
    pub color: Vec<Vec3>,
    /// Root UV of each curve; empty when the file has none.
    pub uv: Vec<Vec2>,
    /// Guide flag of each curve (`primvars:groom_guide`); empty when the file has none.
    pub guide: Vec<bool>,
    /// Group id of each curve (`primvars:groom_group_id`); empty when the file has none.
    pub group: Vec<u32>,
    /// Roughness multiplier of each curve (`primvars:groom_roughness` at constant or uniform interpolation); empty when
    /// the file has none.
    pub roughness: Vec<f32>,
    /// Radius (width / 2) along each curve, when the file's widths are per vertex or varying; empty otherwise.
    pub radius_along: Along<f32>,
    /// Linear RGB colour along each curve, when the file's colour is per vertex or varying; empty otherwise.
    pub color_along: Along<Vec3>,
    /// Roughness multiplier along each curve, when the file's roughness is per vertex or varying; empty otherwise.
    pub roughness_along: Along<f32>,
}

/// Values along the curves of a batch, curve-major: one per vertex (interpolated under the curves' basis and wrap, as the
/// points are: USD's vertex interpolation) or one per segment end (USD's varying: linear between them).
#[derive(Clone, Debug, PartialEq)]
pub struct Along<T> {
    /// The values.
    pub values: Vec<T>,
    /// True: one per segment end; false: one per vertex.
    pub varying: bool,
}

impl<T> Default for Along<T> {
    fn default() -> Self {
        Along {
            values: vec![],
            varying: false,
        }
    }
}

impl<T: Copy> Along<T> {
    /// Values along the curves, per segment end when `varying`, else per vertex.
    pub fn new(values: Vec<T>, varying: bool) -> Self {
        Along { values, varying }
    }

    /// True when the file gave none.
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }

    /// How many values a curve of `n` vertices holds.
    pub fn len_of(&self, n: u32, basis: Basis, wrap: Wrap) -> usize {
        if self.varying {
            segments(n, basis, wrap) + usize::from(wrap != Wrap::Periodic)
        } else {
            n as usize
        }
    }

    /// The values of the curves `keep` says yes to.
    pub fn kept(&self, counts: &[u32], basis: Basis, wrap: Wrap, keep: &dyn Fn(usize) -> bool) -> Self {
        if self.is_empty() {
            return Along::new(vec![], self.varying);
        }
        let mut out = Vec::new();
        let mut first = 0usize;
        for (c, &n) in counts.iter().enumerate() {
            let len = self.len_of(n, basis, wrap);
            if keep(c) {
                out.extend_from_slice(&self.values[first..first + len]);
            }
            first += len;
        }
        Along::new(out, self.varying)
    }
}

impl RawCurves {
    /// An empty batch of `basis` and `wrap`.
    pub fn new(name: impl Into<String>, basis: Basis, wrap: Wrap) -> Self {
        RawCurves {
            name: name.into(),
            basis,
            wrap,
            counts: vec![],
            points: vec![],
            radius: vec![],
            color: vec![],
            uv: vec![],
            guide: vec![],
            group: vec![],
            roughness: vec![],
            radius_along: Along::default(),
            color_along: Along::default(),
            roughness_along: Along::default(),
        }
    }

    /// Number of curves.
    pub fn count(&self) -> usize {
        self.counts.len()
    }
}

/// Fewest vertices a curve of `basis` and `wrap` can have.
pub fn min_vertices(basis: Basis, wrap: Wrap) -> u32 {
    match (basis, wrap) {
        (Basis::Linear, _) => 2,
        (Basis::Bezier, Wrap::Periodic) => 3,
        (Basis::Bezier, _) => 4,
        (_, Wrap::Nonperiodic) => 4,
        (_, Wrap::Pinned) => 2,
        (_, Wrap::Periodic) => 3,
    }
}

/// True when a Bézier curve of `count` vertices is well formed (3k + 1, or 3k when periodic).
pub fn bezier_count_ok(count: u32, wrap: Wrap) -> bool {
    if wrap == Wrap::Periodic {
        count % 3 == 0
    } else {
        count % 3 == 1
    }
}

/// Cubic segments (linear: straight segments) of a curve of `count` vertices.
pub fn segments(count: u32, basis: Basis, wrap: Wrap) -> usize {
    let c = count as usize;
    match (basis, wrap) {
        (_, Wrap::Periodic) if basis != Basis::Bezier => c,
        (Basis::Linear, _) => c.saturating_sub(1),
        (Basis::Bezier, Wrap::Periodic) => c / 3,
        (Basis::Bezier, _) => c.saturating_sub(1) / 3,
        (_, Wrap::Nonperiodic) => c.saturating_sub(3),
        (_, _) => c.saturating_sub(1),
    }
}

/// "cubic catmullRom pinned", for messages.
pub fn describe(basis: Basis, wrap: Wrap) -> String {
    let b = match basis {
        Basis::Linear => "linear",
        Basis::Bezier => "cubic bezier",
        Basis::Bspline => "cubic bspline",
        Basis::CatmullRom => "cubic catmullRom",
    };
    let w = match wrap {
        Wrap::Nonperiodic => "nonperiodic",
        Wrap::Pinned => "pinned",
        Wrap::Periodic => "periodic",
    };
    format!("{b} {w}")
}

/// The curve holding vertex `vertex`, and the vertex's index within it.
pub fn curve_of(counts: &[u32], vertex: usize) -> (usize, usize) {
    let mut first = 0usize;
    for (c, &n) in counts.iter().enumerate() {
        if vertex < first + n as usize {
            return (c, vertex - first);
        }
        first += n as usize;
    }
    (counts.len(), 0)
}

/// Cubic basis weights at `t` in [0, 1] for the segment's four vertices.
fn weights(basis: Basis, t: f32) -> [f32; 4] {
    let (t2, t3) = (t * t, t * t * t);
    let s = 1.0 - t;
    match basis {
        Basis::Linear => [s, t, 0.0, 0.0],
        Basis::Bezier => [s * s * s, 3.0 * s * s * t, 3.0 * s * t2, t3],
        Basis::Bspline => [
            s * s * s / 6.0,
            (3.0 * t3 - 6.0 * t2 + 4.0) / 6.0,
            (-3.0 * t3 + 3.0 * t2 + 3.0 * t + 1.0) / 6.0,
            t3 / 6.0,
        ],
        Basis::CatmullRom => [
            0.5 * (-t3 + 2.0 * t2 - t),
            0.5 * (3.0 * t3 - 5.0 * t2 + 2.0),
            0.5 * (-3.0 * t3 + 4.0 * t2 + t),
            0.5 * (t3 - t2),
        ],
    }
}

/// The point at parameter `x` in [0, segments] of one curve (its vertices `p`), exactly as USD defines the basis and wrap.
pub fn evaluate(p: &[Vec3], basis: Basis, wrap: Wrap, x: f32) -> Vec3 {
    let n = p.len();
    let segs = segments(n as u32, basis, wrap).max(1);
    let s = (x.floor().max(0.0) as usize).min(segs - 1);
    let t = (x - s as f32).clamp(0.0, 1.0);
    let w = weights(basis, t);
    // Vertex `i` of the curve extended by wrap: periodic wraps round, pinned adds the phantom end points.
    let at = |i: isize| -> Vec3 {
        if wrap == Wrap::Periodic {
            return p[i.rem_euclid(n as isize) as usize];
        }
        if i < 0 {
            2.0 * p[0] - p[1]
        } else if i as usize >= n {
            2.0 * p[n - 1] - p[n - 2]
        } else {
            p[i as usize]
        }
    };
    let first = match (basis, wrap) {
        (Basis::Linear, _) => s as isize,
        (Basis::Bezier, _) => 3 * s as isize,
        (_, Wrap::Pinned) => s as isize - 1,
        (_, _) => s as isize,
    };
    let count = if basis == Basis::Linear { 2 } else { 4 };
    (0..count).fold(Vec3::ZERO, |acc, k| acc + at(first + k as isize) * w[k])
}

/// Resample values along every curve of `raw` (see [`Along`]) at the parameters [`resample`] samples the points at,
/// appending `control_points` values per curve to `out`. `lift` and `drop` carry a value to and from a `Vec3`.
pub fn resample_along<T: Copy>(
    raw: &RawCurves,
    along: &Along<T>,
    control_points: u32,
    lift: impl Fn(T) -> Vec3,
    drop: impl Fn(Vec3) -> T,
    out: &mut Vec<T>,
) {
    let c = control_points.max(2) as usize;
    let mut first = 0usize;
    let mut curve = Vec::new();
    for &n in &raw.counts {
        let len = along.len_of(n, raw.basis, raw.wrap);
        curve.clear();
        curve.extend(along.values[first..first + len].iter().map(|v| lift(*v)));
        first += len;
        let segs = segments(n, raw.basis, raw.wrap) as f32;
        out.extend((0..c).map(|k| {
            let x = segs * k as f32 / (c - 1) as f32;
            let v = if along.varying {
                // Linear between segment ends (periodic: the last segment ends at the first value).
                let s = (x.floor().max(0.0) as usize).min(len.saturating_sub(1));
                let t = x - s as f32;
                let next = if s + 1 < len {
                    s + 1
                } else if raw.wrap == Wrap::Periodic {
                    0
                } else {
                    s
                };
                curve[s].lerp(curve[next], t.clamp(0.0, 1.0))
            } else {
                evaluate(&curve, raw.basis, raw.wrap, x)
            };
            drop(v)
        }));
    }
}

/// Resample every curve of `raw` to `control_points` points at evenly spaced curve parameters, root first, appending to `out`.
///
/// The samples sit at `x_k = k / (control_points - 1) x segments`: a curve whose vertex count equals `control_points`
/// under a basis that passes through its vertices (linear; Catmull-Rom pinned) keeps its own vertices, bit for bit.
pub fn resample(raw: &RawCurves, control_points: u32, out: &mut Vec<Vec3>) {
    let c = control_points.max(2) as usize;
    out.reserve(raw.count() * c);
    let mut first = 0usize;
    for &n in &raw.counts {
        let p = &raw.points[first..first + n as usize];
        first += n as usize;
        let segs = segments(n, raw.basis, raw.wrap) as f32;
        out.extend((0..c).map(|k| evaluate(p, raw.basis, raw.wrap, segs * k as f32 / (c - 1) as f32)));
    }
}
