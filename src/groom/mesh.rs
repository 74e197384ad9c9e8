//! Scalp meshes: glTF 2.0 (.gltf/.glb) bytes in, one world-space triangle mesh (positions, normals, UV0, indices) out.

use super::error::{GroomError, Result};
use glam::{Mat3, Mat4, Vec2, Vec3};
use std::path::Path;

/// A triangle mesh in world space, all primitives of all mesh nodes merged.
#[derive(Clone, Debug, Default)]
pub struct Mesh {
    /// Vertex positions.
    pub positions: Vec<Vec3>,
    /// Unit vertex normals.
    pub normals: Vec<Vec3>,
    /// UV0 coordinates (glTF convention: origin top-left).
    pub uvs: Vec<Vec2>,
    /// Triangle list indices.
    pub indices: Vec<u32>,
}

impl Mesh {
    /// Number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }

    /// Axis-aligned bounds (min, max); zero for an empty mesh.
    pub fn bounds(&self) -> (Vec3, Vec3) {
        if self.positions.is_empty() {
            return (Vec3::ZERO, Vec3::ZERO);
        }
        self.positions.iter().fold((Vec3::splat(f32::MAX), Vec3::splat(f32::MIN)), |(lo, hi), p| (lo.min(*p), hi.max(*p)))
    }
}

/// Load a glTF 2.0 mesh from bytes. `name` names it in errors; `base` resolves external buffers of .gltf files.
pub fn load_gltf(bytes: &[u8], name: &str, base: Option<&Path>) -> Result<Mesh> {
    let err = |message: String| GroomError::Mesh { path: name.to_string(), message };
    let gltf = gltf::Gltf::from_slice(bytes).map_err(|e| err(format!("not a valid glTF 2.0 file: {e}")))?;
    let buffers = gltf::import_buffers(&gltf.document, base, gltf.blob.clone())
        .map_err(|e| err(format!("cannot load glTF buffers: {e}")))?;
    let mut mesh = Mesh::default();
    let scenes: Vec<gltf::Scene> = match gltf.document.default_scene() {
        Some(scene) => vec![scene],
        None => gltf.document.scenes().collect(),
    };
    let mut stack: Vec<(gltf::Node, Mat4)> = Vec::new();
    for scene in &scenes {
        stack.extend(scene.nodes().map(|n| (n, Mat4::IDENTITY)));
    }
    let mut visited = 0usize;
    while let Some((node, parent)) = stack.pop() {
        visited += 1;
        if visited > 1_000_000 {
            return Err(err("node hierarchy too deep or cyclic".into()));
        }
        let world = parent * Mat4::from_cols_array_2d(&node.transform().matrix());
        if let Some(gmesh) = node.mesh() {
            for (pi, prim) in gmesh.primitives().enumerate() {
                append_primitive(&mut mesh, &prim, &buffers, world, &|m| {
                    err(format!("mesh `{}` primitive {pi}: {m}", gmesh.name().unwrap_or("?")))
                })?;
            }
        }
        stack.extend(node.children().map(|c| (c, world)));
    }
    if mesh.indices.is_empty() {
        return Err(err("contains no triangles (no mesh node with a triangle primitive)".into()));
    }
    Ok(mesh)
}

fn append_primitive(
    mesh: &mut Mesh,
    prim: &gltf::Primitive,
    buffers: &[gltf::buffer::Data],
    world: Mat4,
    err: &dyn Fn(String) -> GroomError,
) -> Result<()> {
    if prim.mode() != gltf::mesh::Mode::Triangles {
        return Err(err(format!("mode {:?} is not supported: comb needs a triangle list", prim.mode())));
    }
    let reader = prim.reader(|b| buffers.get(b.index()).map(|d| &d.0[..]));
    let positions: Vec<Vec3> = reader
        .read_positions()
        .ok_or_else(|| err("has no POSITION attribute".into()))?
        .map(|p| world.transform_point3(Vec3::from(p)))
        .collect();
    let uvs: Vec<Vec2> = reader
        .read_tex_coords(0)
        .ok_or_else(|| err("has no UV set (TEXCOORD_0): hair maps and guides need UVs".into()))?
        .into_f32()
        .map(Vec2::from)
        .collect();
    if uvs.len() != positions.len() {
        return Err(err("TEXCOORD_0 and POSITION counts differ".into()));
    }
    let indices: Vec<u32> = match reader.read_indices() {
        Some(i) => i.into_u32().collect(),
        None => (0..positions.len() as u32).collect(),
    };
    if indices.len() % 3 != 0 {
        return Err(err(format!("{} indices is not a whole number of triangles", indices.len())));
    }
    if let Some(bad) = indices.iter().find(|&&i| i as usize >= positions.len()) {
        return Err(err(format!("index {bad} is out of bounds ({} vertices)", positions.len())));
    }
    let normal_matrix = Mat3::from_mat4(world).inverse().transpose();
    let normals: Vec<Vec3> = match reader.read_normals() {
        Some(n) => n.map(|n| (normal_matrix * Vec3::from(n)).normalize_or_zero()).collect(),
        None => smooth_normals(&positions, &indices),
    };
    if normals.len() != positions.len() {
        return Err(err("NORMAL and POSITION counts differ".into()));
    }
    if positions.iter().chain(&normals).any(|v| !v.is_finite()) || uvs.iter().any(|v| !v.is_finite()) {
        return Err(err("contains NaN or infinite vertex data".into()));
    }
    let offset = mesh.positions.len() as u32;
    mesh.indices.extend(indices.iter().map(|i| i + offset));
    mesh.positions.extend(positions);
    mesh.normals.extend(normals);
    mesh.uvs.extend(uvs);
    Ok(())
}

/// Area-weighted vertex normals for meshes that carry none.
fn smooth_normals(positions: &[Vec3], indices: &[u32]) -> Vec<Vec3> {
    let mut normals = vec![Vec3::ZERO; positions.len()];
    for t in indices.chunks_exact(3) {
        let [a, b, c] = [t[0] as usize, t[1] as usize, t[2] as usize];
        let n = (positions[b] - positions[a]).cross(positions[c] - positions[a]);
        for i in [a, b, c] {
            normals[i] += n;
        }
    }
    normals.iter().map(|n| n.normalize_or_zero()).collect()
}
