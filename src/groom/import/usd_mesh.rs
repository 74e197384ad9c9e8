//! USD scalp meshes: a `.usda`, `.usdc` or `.usdz` stage and `scalp.prim` in; one UsdGeomMesh as comb's world-space
//! triangle [`Mesh`] (positions, normals, UV0, indices, the displayColor as material colour factor) out.
//!
//! The Mesh is `scalp.prim`, or the stage's only Mesh (several without `scalp.prim` are an error that lists them). Its
//! world transform (every ancestor's xformOps), the stage's `upAxis` and `metersPerUnit` apply as the curves reader
//! applies them (usd.rs), so hair imported from the same stage lands on it. Polygons (`faceVertexCounts`) are fanned
//! into triangles, wound as `orientation` and a mirroring transform say; `normals` (or `primvars:normals`) and
//! `primvars:st` at vertex, varying or faceVarying interpolation (indexed or not) and `primvars:displayColor` at any
//! interpolation are read per face corner, and a vertex is split only where a corner's values differ from its point's;
//! without normals the mesh gets smooth (area-weighted) ones. Every count is bounded ([`MAX_TRIANGLES`]) and every
//! index checked before anything is built from it: a bad file is a [`GroomError::Mesh`] naming the prim and the index.

use super::usd::{chain, kind, open_stage, stage_units, typed_prims, value_at, vec2s, vec3s, world};
use crate::groom::error::{GroomError, Result};
use crate::groom::mesh::{Mesh, MeshSize, MAX_TRIANGLES};
use glam::{DMat3, DVec3, Vec2, Vec3, Vec4};
use openusd::sdf;
use openusd::usd::{Prim, Stage};
use std::collections::HashMap;
use std::path::Path;

/// The extensions read as USD stages.
pub const EXTENSIONS: &[&str] = &["usda", "usdc", "usdz", "usd"];

/// True when `path` names a USD stage (by extension).
pub fn is_usd(path: &str) -> bool {
    Path::new(path)
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| EXTENSIONS.contains(&e.to_ascii_lowercase().as_str()))
}

/// Read the scalp Mesh of the USD stage at `path` (`name` names it in errors): `prim`, or the stage's only Mesh. With
/// `materials` false the displayColor is not read (every vertex takes `scalp.color`).
pub fn load(path: &Path, name: &str, prim: Option<&str>, materials: bool) -> Result<Mesh> {
    let stage = open_stage(path, name).map_err(|(path, message)| GroomError::Mesh { path, message })?;
    let read = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        read_mesh(&stage, name, prim, materials)
    }));
    let mesh = read.unwrap_or_else(|_| {
        Err(GroomError::Mesh {
            path: name.to_string(),
            message: "the USD parser failed while reading this file's mesh".into(),
        })
    })?;
    super::usd::warn_composition_errors(&stage, name);
    Ok(mesh)
}

/// The vertices and triangles [`load`] gives (the memory estimate's numbers), read and checked as it reads them.
pub fn measure(path: &Path, name: &str, prim: Option<&str>) -> Result<MeshSize> {
    let m = load(path, name, prim, false)?;
    Ok(MeshSize {
        vertices: m.positions.len() as u64,
        triangles: m.triangle_count() as u64,
    })
}

/// Where a primvar's values sit on the mesh.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Rate {
    Constant,
    Uniform,
    Vertex,
    FaceVarying,
}

/// A primvar's values, its indices when indexed, and its rate.
struct Primvar<T> {
    attr: String,
    values: Vec<T>,
    indices: Option<Vec<i32>>,
    rate: Rate,
}

impl<T: Copy> Primvar<T> {
    /// The element (before indexing) that face `face`'s corner `corner` (flat, over faceVertexIndices) of point
    /// `point` takes.
    fn element(&self, face: usize, corner: usize, point: usize) -> usize {
        match self.rate {
            Rate::Constant => 0,
            Rate::Uniform => face,
            Rate::Vertex => point,
            Rate::FaceVarying => corner,
        }
    }

    /// The value of element `e`, through the indices when indexed.
    fn get(&self, e: usize) -> std::result::Result<T, String> {
        let i = match &self.indices {
            None => e,
            Some(ix) => usize::try_from(ix[e])
                .ok()
                .filter(|&j| j < self.values.len())
                .ok_or_else(|| {
                    format!(
                        "{}:indices[{e}] = {} is outside its {} values",
                        self.attr,
                        ix[e],
                        self.values.len()
                    )
                })?,
        };
        Ok(self.values[i])
    }

    /// True when every corner takes its point's value (one vertex per point needs no split for this primvar).
    fn by_point(&self) -> bool {
        matches!(self.rate, Rate::Constant | Rate::Vertex)
    }
}

/// Read primvar `attr` of `prim` (None when not authored), checking its length against the mesh's counts.
fn primvar<T>(
    prim: &Prim,
    attr: &str,
    fallback: Rate,
    counts: (usize, usize, usize),
    conv: fn(&sdf::Value) -> Option<Vec<T>>,
) -> std::result::Result<Option<Primvar<T>>, String> {
    let Some(raw) = value_at(prim, attr, None).map_err(|e| format!("{attr}: {}", chain(&e)))? else {
        return Ok(None);
    };
    let values = conv(&raw).ok_or_else(|| format!("{attr} has an unsupported type ({})", kind(&raw)))?;
    let indices = match value_at(prim, &format!("{attr}:indices"), None).map_err(|e| chain(&e))? {
        None => None,
        Some(sdf::Value::IntVec(ix)) => Some(ix),
        Some(other) => return Err(format!("{attr}:indices has type {}, not int[]", kind(&other))),
    };
    let len = indices.as_ref().map_or(values.len(), Vec::len);
    let authored = prim
        .attribute(attr)
        .get_metadata::<sdf::Value>("interpolation")
        .map_err(|e| chain(&e))?
        .and_then(|v| v.try_as_token().map(|t| t.as_str().to_string()));
    let rate = match authored.as_deref() {
        None if len == 1 => Rate::Constant,
        None => fallback,
        Some("constant") => Rate::Constant,
        Some("uniform") => Rate::Uniform,
        Some("vertex" | "varying") => Rate::Vertex,
        Some("faceVarying") => Rate::FaceVarying,
        Some(other) => {
            return Err(format!(
                "{attr}: interpolation \"{other}\" is not one of constant, uniform, vertex, varying, faceVarying"
            ))
        }
    };
    let (faces, points, corners) = counts;
    let want = match rate {
        Rate::Constant => 1,
        Rate::Uniform => faces,
        Rate::Vertex => points,
        Rate::FaceVarying => corners,
    };
    if len != want {
        return Err(format!(
            "{attr}: {len} values at {rate:?} interpolation; the mesh needs {want}"
        ));
    }
    Ok(Some(Primvar {
        attr: attr.to_string(),
        values,
        indices,
        rate,
    }))
}

fn int_array(prim: &Prim, attr: &str) -> std::result::Result<Vec<i32>, String> {
    match value_at(prim, attr, None).map_err(|e| format!("{attr}: {}", chain(&e)))? {
        Some(sdf::Value::IntVec(v)) => Ok(v),
        Some(other) => Err(format!("{attr} has type {}, not int[]", kind(&other))),
        None => Err(format!("{attr} is not authored")),
    }
}

/// Pick the Mesh prim: `prim`, or the stage's only one.
fn pick(stage: &Stage, name: &str, prim: Option<&str>) -> Result<Prim> {
    let err = |message: String| GroomError::Mesh {
        path: name.to_string(),
        message,
    };
    if let Some(p) = prim {
        let path = sdf::Path::new(p).map_err(|e| err(format!("scalp.prim = \"{p}\" is not a prim path: {e}")))?;
        let found = stage.prim(path);
        let ty = found
            .type_name()
            .map_err(|e| err(format!("scalp.prim = \"{p}\": {}", chain(&e))))?;
        return match ty.as_ref().map(|t| t.as_str()) {
            Some("Mesh") => Ok(found),
            Some(other) => Err(err(format!(
                "scalp.prim = \"{p}\" is a {}, not a Mesh",
                if other.is_empty() { "untyped prim" } else { other }
            ))),
            None => Err(err(format!("scalp.prim = \"{p}\": no such prim on the stage"))),
        };
    }
    let meshes: Vec<sdf::Path> = typed_prims(stage)
        .map_err(|e| err(format!("traversing the stage: {}", chain(&e))))?
        .into_iter()
        .filter(|(_, t)| t == "Mesh")
        .map(|(p, _)| p)
        .collect();
    match meshes.as_slice() {
        [] => Err(err("the stage has no UsdGeomMesh prim to use as the scalp".into())),
        [one] => Ok(stage.prim(one.clone())),
        many => Err(err(format!(
            "the stage holds {} Mesh prims: name one with scalp.prim ({})",
            many.len(),
            many.iter()
                .map(|p| p.as_str().to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ))),
    }
}

fn read_mesh(stage: &Stage, name: &str, prim: Option<&str>, materials: bool) -> Result<Mesh> {
    let (z_up, meters) = stage_units(stage).map_err(|message| GroomError::Mesh {
        path: name.to_string(),
        message,
    })?;
    let p = pick(stage, name, prim)?;
    let label = format!("{name}:{}", p.path());
    let err = |message: String| GroomError::Mesh {
        path: label.clone(),
        message,
    };
    let m = world(&p, stage, None).map_err(|e| err(format!("transform: {}", chain(&e))))?;
    let counts = int_array(&p, "faceVertexCounts").map_err(err)?;
    let indices = int_array(&p, "faceVertexIndices").map_err(err)?;
    let points = match value_at(&p, "points", None).map_err(|e| err(format!("points: {}", chain(&e))))? {
        Some(v) => vec3s(&v).ok_or_else(|| err(format!("points has type {}, not point3f[]", kind(&v))))?,
        None => return Err(err("points is not authored".into())),
    };
    if let Some(i) = points.iter().position(|q| !q.is_finite()) {
        return Err(err(format!("points[{i}] is not finite")));
    }
    // Counts first: every face has 3 or more corners, they sum to the indices, the triangles stay bounded.
    let mut triangles = 0u64;
    let mut corners = 0usize;
    for (f, &n) in counts.iter().enumerate() {
        if n < 3 {
            return Err(err(format!(
                "faceVertexCounts[{f}] = {n}: a face needs at least 3 vertices"
            )));
        }
        corners += n as usize;
        triangles += n as u64 - 2;
        if triangles > MAX_TRIANGLES {
            return Err(err(format!("more than {MAX_TRIANGLES} triangles")));
        }
    }
    if corners != indices.len() {
        return Err(err(format!(
            "faceVertexCounts sum to {corners} corners but faceVertexIndices holds {}",
            indices.len()
        )));
    }
    if let Some((c, &i)) = indices
        .iter()
        .enumerate()
        .find(|(_, &i)| usize::try_from(i).map_or(true, |i| i >= points.len()))
    {
        return Err(err(format!(
            "faceVertexIndices[{c}] = {i} is outside the {} points",
            points.len()
        )));
    }
    if triangles == 0 {
        return Err(err("the mesh has no faces".into()));
    }
    let shape = (counts.len(), points.len(), corners);
    let normals = match primvar(&p, "primvars:normals", Rate::Vertex, shape, vec3s).map_err(err)? {
        Some(n) => Some(n),
        None => primvar(&p, "normals", Rate::Vertex, shape, vec3s).map_err(err)?,
    };
    let st = primvar(&p, "primvars:st", Rate::FaceVarying, shape, vec2s).map_err(err)?;
    let color = if materials {
        primvar(&p, "primvars:displayColor", Rate::Constant, shape, vec3s).map_err(err)?
    } else {
        None
    };
    let left_handed = match value_at(&p, "orientation", None).map_err(|e| err(chain(&e)))? {
        Some(v) => v.try_as_token().is_some_and(|t| t.as_str() == "leftHanded"),
        None => false,
    };

    // World space: the transform, then upAxis and metersPerUnit (as the curves reader does).
    let lin = DMat3::from_mat4(m);
    let axis = |v: DVec3| if z_up { DVec3::new(v.x, v.z, -v.y) } else { v };
    let to_world = |q: Vec3| (axis(m.transform_point3(q.as_dvec3())) * meters).as_vec3();
    let normal_matrix = lin.inverse().transpose();
    let to_world_normal = |n: Vec3| axis(normal_matrix * n.as_dvec3()).normalize_or_zero().as_vec3();
    let flip = left_handed != (lin.determinant() < 0.0);

    let by_point = [
        normals.as_ref().is_none_or(|n| n.by_point()),
        st.as_ref().is_none_or(|s| s.by_point()),
        color.as_ref().is_none_or(|c| c.by_point()),
    ]
    .iter()
    .all(|b| *b);
    let mut mesh = Mesh::default();
    // Each corner's vertex: its point's, unless a primvar varies per face or corner (then one per distinct key).
    let mut weld: HashMap<(usize, usize, usize, usize), u32> = HashMap::new();
    let mut corner_vertex = Vec::with_capacity(corners);
    let mut vertex_point = Vec::new();
    let mut corner = 0usize;
    for (f, &n) in counts.iter().enumerate() {
        for _ in 0..n {
            let point = indices[corner] as usize;
            let key = |pv: Option<(usize, bool)>| pv.map_or(0, |(e, by)| if by { 0 } else { e + 1 });
            let v = if by_point {
                point as u32
            } else {
                let k = (
                    point,
                    key(normals.as_ref().map(|x| (x.element(f, corner, point), x.by_point()))),
                    key(st.as_ref().map(|x| (x.element(f, corner, point), x.by_point()))),
                    key(color.as_ref().map(|x| (x.element(f, corner, point), x.by_point()))),
                );
                let next = vertex_point.len() as u32;
                *weld.entry(k).or_insert_with(|| {
                    vertex_point.push((point, f, corner));
                    next
                })
            };
            corner_vertex.push(v);
            corner += 1;
        }
    }
    let vertex_of: Vec<(usize, usize, usize)> = if by_point {
        // A point's own values (its rate is per point): the face and corner are never read.
        (0..points.len()).map(|q| (q, 0, 0)).collect()
    } else {
        vertex_point
    };
    let point_normals = smooth_normals(&points, &counts, &indices, left_handed);
    for &(q, f, c) in &vertex_of {
        mesh.positions.push(to_world(points[q]));
        let n = match &normals {
            Some(pv) => pv.get(pv.element(f, c, q)).map_err(err)?,
            None => point_normals[q],
        };
        mesh.normals.push(to_world_normal(n));
        mesh.uvs.push(match &st {
            Some(pv) => {
                let uv = pv.get(pv.element(f, c, q)).map_err(err)?;
                // USD texture coordinates start at the bottom left, comb's (glTF's) at the top left.
                if uv.is_finite() {
                    Vec2::new(uv.x, 1.0 - uv.y)
                } else {
                    Vec2::ZERO
                }
            }
            None => Vec2::ZERO,
        });
        mesh.base_color.push(match &color {
            Some(pv) => {
                let c = pv.get(pv.element(f, c, q)).map_err(err)?;
                if !c.is_finite() {
                    return Err(err(format!("primvars:displayColor of vertex {q} is not finite")));
                }
                c.extend(1.0)
            }
            None => Vec4::ZERO,
        });
        mesh.textured.push(0.0);
    }
    if let Some(i) = mesh.positions.iter().position(|q| !q.is_finite()) {
        return Err(err(format!(
            "points[{}] is not finite after the prim's transform and metersPerUnit",
            vertex_of[i].0
        )));
    }
    // Fan every face into triangles.
    mesh.indices.reserve(triangles as usize * 3);
    let mut first = 0usize;
    for &n in &counts {
        let face = &corner_vertex[first..first + n as usize];
        for k in 1..face.len() - 1 {
            let (a, b, c) = (face[0], face[k], face[k + 1]);
            mesh.indices.extend(if flip { [a, c, b] } else { [a, b, c] });
        }
        first += n as usize;
    }
    Ok(mesh)
}

/// Area-weighted vertex normals of the mesh's points (in its own space, before any transform), outward for its
/// `orientation`.
fn smooth_normals(points: &[Vec3], counts: &[i32], indices: &[i32], left_handed: bool) -> Vec<Vec3> {
    let mut sum = vec![Vec3::ZERO; points.len()];
    let mut first = 0usize;
    for &n in counts {
        let face = &indices[first..first + n as usize];
        for k in 1..face.len() - 1 {
            let [a, b, c] = [face[0], face[k], face[k + 1]].map(|i| i as usize);
            let area = (points[b] - points[a]).cross(points[c] - points[a]);
            for v in [a, b, c] {
                sum[v] += area;
            }
        }
        first += n as usize;
    }
    let sign = if left_handed { -1.0 } else { 1.0 };
    sum.into_iter().map(|n| (n * sign).normalize_or(Vec3::Y)).collect()
}
