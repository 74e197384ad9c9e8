//! Scalp meshes: glTF 2.0 (.gltf/.glb) bytes in, one world-space triangle mesh (positions, normals, UV0, indices, each
//! vertex's material colour factor, its normal map's tangent and scale, and the mesh's base-colour and normal textures:
//! material.rs; the head's node animation, when the groom's `scalp.animation` picks one: node_animation.rs) out.

use super::error::{GroomError, Result};
use glam::{Mat3, Mat4, Vec2, Vec3, Vec4};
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
    /// Per vertex: its primitive's linear baseColor factor; alpha 0 where the primitive has no material (or materials
    /// were not read), which takes `scalp.color`.
    pub base_color: Vec<Vec4>,
    /// Per vertex: 1 where the mesh's texture multiplies the factor, else 0.
    pub textured: Vec<f32>,
    /// The mesh's base-colour texture (the first material's that has one).
    pub texture: Option<super::material::Texture>,
    /// Per vertex: the tangent for the normal map (xyz; w the bitangent's sign), zero where its primitive has none;
    /// empty: no vertex has one.
    pub tangents: Vec<Vec4>,
    /// Per vertex: the scale of the normal map that applies (glTF's `normalTexture.scale`), 0: none; empty: none.
    pub normal_scale: Vec<f32>,
    /// The mesh's normal texture (the first material's that has one; linear texels).
    pub normal_texture: Option<super::material::Texture>,
    /// The head's glTF node animation (`scalp.animation`), played by frame on top of the mesh as loaded.
    pub animation: Option<std::sync::Arc<super::node_animation::NodeAnimation>>,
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
        self.positions
            .iter()
            .fold((Vec3::splat(f32::MAX), Vec3::splat(f32::MIN)), |(lo, hi), p| {
                (lo.min(*p), hi.max(*p))
            })
    }
}

/// Most triangles a scene may expand to (every mesh instance counted), checked before any vertex is copied.
pub const MAX_TRIANGLES: u64 = 20_000_000;

/// Most node visits (the node tree's size; glTF allows each node one parent, so a node is visited once per scene).
pub const MAX_NODES: usize = 1_000_000;

/// Load a glTF 2.0 mesh from bytes. `name` names it in errors; `base` (the glTF's folder) resolves external buffers,
/// which must lie inside it.
///
/// Before anything is copied: every index the glTF crate follows without checking is checked, every buffer is read
/// (regular files inside `base`, capped) and long enough, every accessor comb reads has a supported type and lies
/// inside its view and buffer, and the node tree is walked once (a node with two parents or a cycle is refused) to
/// count the triangles it expands to against [`MAX_TRIANGLES`].
pub fn load_gltf(bytes: &[u8], name: &str, base: Option<&Path>) -> Result<Mesh> {
    load_gltf_with(bytes, name, base, true)
}

/// [`load_gltf`], reading the materials (baseColor factor and texture) only when `materials` is true.
pub fn load_gltf_with(bytes: &[u8], name: &str, base: Option<&Path>, materials: bool) -> Result<Mesh> {
    load_gltf_animated(bytes, name, base, materials, "first")
}

/// [`load_gltf_with`], with the node animation `animation` picks (`scalp.animation`: `first`, `none`, an index or a
/// name; [`super::node_animation`]), every channel of it checked.
pub fn load_gltf_animated(
    bytes: &[u8],
    name: &str,
    base: Option<&Path>,
    materials: bool,
    animation: &str,
) -> Result<Mesh> {
    let err = |message: String| GroomError::Mesh {
        path: name.to_string(),
        message,
    };
    let (gltf, buffers) = open_gltf(bytes, base, &err)?;
    let (instances, _) = survey(&gltf, &buffers, &err)?;
    let mut mesh = Mesh::default();
    let nodes: Vec<usize> = instances.iter().map(|(n, _)| n.index()).collect();
    mesh.animation = super::node_animation::read(&gltf.document, &buffers, &nodes, animation, &|a, what, allowed| {
        check_accessor(a, &buffers, what, allowed)
    })
    .map_err(err)?
    .map(std::sync::Arc::new);
    for (node, world) in instances {
        let Some(gmesh) = node.mesh() else { continue };
        for (pi, prim) in gmesh.primitives().enumerate() {
            let at = |m: String| err(format!("mesh `{}` primitive {pi}: {m}", gmesh.name().unwrap_or("?")));
            let surface = if materials {
                super::material::surface(&prim, &buffers, base, &mut mesh.texture, &mut mesh.normal_texture)
                    .map_err(at)?
            } else {
                super::material::Surface::NONE
            };
            append_primitive(&mut mesh, &prim, &buffers, world, surface, &at)?;
        }
    }
    if mesh.indices.is_empty() {
        return Err(err(
            "contains no triangles (no mesh node with a triangle primitive)".into()
        ));
    }
    Ok(mesh)
}

/// What a scalp mesh expands to once its instances are copied: the numbers its memory follows.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct MeshSize {
    /// Vertices (every instance's copy).
    pub vertices: u64,
    /// Triangles (every instance's copy).
    pub triangles: u64,
}

/// The vertices and triangles a glTF expands to, with every check [`load_gltf`] makes before it copies, and nothing
/// copied: what the memory estimate needs before the scalp is loaded.
pub fn measure_gltf(bytes: &[u8], name: &str, base: Option<&Path>) -> Result<MeshSize> {
    let err = |message: String| GroomError::Mesh {
        path: name.to_string(),
        message,
    };
    let (gltf, buffers) = open_gltf(bytes, base, &err)?;
    Ok(survey(&gltf, &buffers, &err)?.1)
}

/// Parse and check a glTF and read its buffers.
fn open_gltf(
    bytes: &[u8],
    base: Option<&Path>,
    err: &dyn Fn(String) -> GroomError,
) -> Result<(gltf::Gltf, Vec<Vec<u8>>)> {
    if let Some(pointer) = super::read::lfs_pointer(bytes) {
        return Err(err(pointer));
    }
    let gltf =
        gltf::Gltf::from_slice_without_validation(bytes).map_err(|e| err(format!("not a valid glTF 2.0 file: {e}")))?;
    check_attribute_indices(gltf.document.as_json()).map_err(err)?;
    validate(gltf.document.as_json()).map_err(|e| err(format!("not a valid glTF 2.0 file: {e}")))?;
    let buffers = load_buffers(&gltf.document, gltf.blob.as_deref(), base).map_err(err)?;
    Ok((gltf, buffers))
}

/// Walk the node tree once: refuse cycles and shared nodes, check every primitive, and count what it expands to
/// against [`MAX_TRIANGLES`]. The mesh nodes with their world transforms, and the size.
fn survey<'a>(
    gltf: &'a gltf::Gltf,
    buffers: &[Vec<u8>],
    err: &dyn Fn(String) -> GroomError,
) -> Result<(Vec<(gltf::Node<'a>, Mat4)>, MeshSize)> {
    let scenes: Vec<gltf::Scene> = match gltf.document.default_scene() {
        Some(scene) => vec![scene],
        None => gltf.document.scenes().collect(),
    };
    let mut instances: Vec<(gltf::Node, Mat4)> = Vec::new();
    let (mut triangles, mut vertices) = (0u64, 0u64);
    for scene in &scenes {
        let mut parents = vec![false; gltf.document.nodes().len()];
        let mut stack: Vec<(gltf::Node, Mat4)> = scene.nodes().map(|n| (n, Mat4::IDENTITY)).collect();
        for n in scene.nodes() {
            if std::mem::replace(&mut parents[n.index()], true) {
                return Err(err(format!("scene lists node {} twice", n.index())));
            }
        }
        while let Some((node, parent)) = stack.pop() {
            if instances.len() >= MAX_NODES {
                return Err(err(format!("more than {MAX_NODES} node instances")));
            }
            let world = parent * Mat4::from_cols_array_2d(&node.transform().matrix());
            for child in node.children() {
                // glTF nodes form disjoint strict trees: a second parent is a cycle, a repeated or a shared child.
                if std::mem::replace(&mut parents[child.index()], true) {
                    return Err(err(format!("node {} is a child of node {} but already has a parent (a cycle, a repeated or a shared child; glTF nodes form strict trees)", child.index(), node.index())));
                }
                stack.push((child, world));
            }
            if let Some(gmesh) = node.mesh() {
                for (pi, prim) in gmesh.primitives().enumerate() {
                    triangles += check_primitive(&prim, buffers)
                        .map_err(|m| err(format!("mesh `{}` primitive {pi}: {m}", gmesh.name().unwrap_or("?"))))?;
                    vertices += prim.get(&gltf::Semantic::Positions).map_or(0, |a| a.count() as u64);
                }
                if triangles > MAX_TRIANGLES {
                    return Err(err(format!("the scene expands to more than {MAX_TRIANGLES} triangles (mesh instances counted); comb refuses it before copying")));
                }
                instances.push((node, world));
            }
        }
    }
    Ok((instances, MeshSize { vertices, triangles }))
}

/// The glTF crate's validator reads every primitive's POSITION accessor by index without a bounds check: check them
/// (and every other attribute and index accessor) first.
fn check_attribute_indices(root: &gltf::json::Root) -> std::result::Result<(), String> {
    let accessors = root.accessors.len();
    for (mi, mesh) in root.meshes.iter().enumerate() {
        for (pi, prim) in mesh.primitives.iter().enumerate() {
            let used = prim
                .attributes
                .iter()
                .map(|(semantic, index)| (format!("{semantic:?}"), index.value()))
                .chain(prim.indices.iter().map(|i| ("indices".to_string(), i.value())));
            for (what, index) in used {
                if index >= accessors {
                    return Err(format!(
                        "meshes[{mi}].primitives[{pi}] {what} names accessor {index}, but the file has {accessors}"
                    ));
                }
            }
        }
    }
    Ok(())
}

/// The glTF crate's own validation (index ranges, required fields), run once the indices it dereferences are known good.
fn validate(root: &gltf::json::Root) -> std::result::Result<(), String> {
    use gltf::json::validation::Validate;
    let mut errors = Vec::new();
    root.validate(root, gltf::json::Path::new, &mut |path, error| {
        errors.push(format!("{}: {error}", path()))
    });
    match errors.first() {
        None => Ok(()),
        Some(first) => Err(format!(
            "{first}{}",
            if errors.len() > 1 {
                format!(" (and {} more)", errors.len() - 1)
            } else {
                String::new()
            }
        )),
    }
}

/// Every buffer's bytes: the GLB's BIN chunk, a `data:` URI, or a regular file inside the glTF's folder (capped).
fn load_buffers(
    doc: &gltf::Document,
    blob: Option<&[u8]>,
    base: Option<&Path>,
) -> std::result::Result<Vec<Vec<u8>>, String> {
    let mut out = Vec::new();
    for buffer in doc.buffers() {
        let i = buffer.index();
        let data = match buffer.source() {
            gltf::buffer::Source::Bin => blob
                .ok_or_else(|| format!("buffer {i} is the GLB's BIN chunk, but the file has none"))?
                .to_vec(),
            gltf::buffer::Source::Uri(uri) if uri.starts_with("data:") => {
                let (_, payload) = uri
                    .split_once(";base64,")
                    .ok_or_else(|| format!("buffer {i}: only base64 data URIs are supported"))?;
                base64::decode(payload).map_err(|e| format!("buffer {i}: the data URI is not valid base64: {e}"))?
            }
            gltf::buffer::Source::Uri(uri) => {
                super::read::read_uri(uri, base).map_err(|m| format!("buffer {i} (`{uri}`): {m}"))?
            }
        };
        if data.len() < buffer.length() {
            return Err(format!(
                "buffer {i} holds {} bytes, but its byteLength is {}",
                data.len(),
                buffer.length()
            ));
        }
        out.push(data);
    }
    Ok(out)
}

/// Check the accessors of a primitive comb reads (types and bounds) and return its triangle count.
fn check_primitive(prim: &gltf::Primitive, buffers: &[Vec<u8>]) -> std::result::Result<u64, String> {
    use gltf::accessor::{DataType, Dimensions};
    use gltf::Semantic;
    if prim.mode() != gltf::mesh::Mode::Triangles {
        return Err(format!(
            "mode {:?} is not supported: comb needs a triangle list",
            prim.mode()
        ));
    }
    let position = prim.get(&Semantic::Positions).ok_or("has no POSITION attribute")?;
    check_accessor(
        &position,
        buffers,
        "POSITION",
        &[(DataType::F32, Dimensions::Vec3, false)],
    )?;
    if let Some(normal) = prim.get(&Semantic::Normals) {
        check_accessor(&normal, buffers, "NORMAL", &[(DataType::F32, Dimensions::Vec3, false)])?;
    }
    if let Some(tangent) = prim.get(&Semantic::Tangents) {
        check_accessor(
            &tangent,
            buffers,
            "TANGENT",
            &[(DataType::F32, Dimensions::Vec4, false)],
        )?;
    }
    let uv = prim
        .get(&Semantic::TexCoords(0))
        .ok_or("has no UV set (TEXCOORD_0): hair maps and guides need UVs")?;
    check_accessor(
        &uv,
        buffers,
        "TEXCOORD_0",
        &[
            (DataType::F32, Dimensions::Vec2, false),
            (DataType::U8, Dimensions::Vec2, true),
            (DataType::U16, Dimensions::Vec2, true),
        ],
    )?;
    let count = match prim.indices() {
        Some(indices) => {
            check_accessor(
                &indices,
                buffers,
                "indices",
                &[
                    (DataType::U8, Dimensions::Scalar, false),
                    (DataType::U16, Dimensions::Scalar, false),
                    (DataType::U32, Dimensions::Scalar, false),
                ],
            )?;
            indices.count()
        }
        None => position.count(),
    };
    Ok(count as u64 / 3)
}

/// An accessor of one of the `allowed` (type, dimensions, normalized) that lies inside its view and buffer.
fn check_accessor(
    a: &gltf::Accessor,
    buffers: &[Vec<u8>],
    what: &str,
    allowed: &[(gltf::accessor::DataType, gltf::accessor::Dimensions, bool)],
) -> std::result::Result<(), String> {
    let kind = (a.data_type(), a.dimensions(), a.normalized());
    if !allowed.contains(&kind) {
        let list = allowed
            .iter()
            .map(|(t, d, n)| format!("{t:?} {d:?}{}", if *n { " normalized" } else { "" }))
            .collect::<Vec<_>>()
            .join(", ");
        return Err(format!(
            "{what} is {:?} {:?}{}; comb reads {list}",
            kind.0,
            kind.1,
            if kind.2 { " normalized" } else { "" }
        ));
    }
    if a.sparse().is_some() {
        return Err(format!("{what} is a sparse accessor, which comb does not read"));
    }
    let view = a.view().ok_or_else(|| format!("{what} has no bufferView"))?;
    let buffer = buffers
        .get(view.buffer().index())
        .ok_or_else(|| format!("{what}'s view names a missing buffer"))?;
    let element = a.size();
    let stride = view.stride().unwrap_or(element).max(element);
    let need = if a.count() == 0 {
        Some(0)
    } else {
        (a.count() as u64 - 1)
            .checked_mul(stride as u64)
            .and_then(|n| n.checked_add((a.offset() + element) as u64))
    };
    let view_end = (view.offset() as u64).checked_add(view.length() as u64);
    match (need, view_end) {
        (Some(need), Some(end)) if need <= view.length() as u64 && end <= buffer.len() as u64 => Ok(()),
        _ => Err(format!(
            "{what}'s {} elements of {element} bytes (stride {stride}, offset {}) do not fit its view of {} bytes at {} in a buffer of {} bytes",
            a.count(),
            a.offset(),
            view.length(),
            view.offset(),
            buffer.len()
        )),
    }
}

fn append_primitive(
    mesh: &mut Mesh,
    prim: &gltf::Primitive,
    buffers: &[Vec<u8>],
    world: Mat4,
    surface: super::material::Surface,
    err: &dyn Fn(String) -> GroomError,
) -> Result<()> {
    if prim.mode() != gltf::mesh::Mode::Triangles {
        return Err(err(format!(
            "mode {:?} is not supported: comb needs a triangle list",
            prim.mode()
        )));
    }
    let reader = prim.reader(|b| buffers.get(b.index()).map(|d| &d[..]));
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
        return Err(err(format!(
            "{} indices is not a whole number of triangles",
            indices.len()
        )));
    }
    if let Some(bad) = indices.iter().find(|&&i| i as usize >= positions.len()) {
        return Err(err(format!(
            "index {bad} is out of bounds ({} vertices)",
            positions.len()
        )));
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
    if surface.normal_scale > 0.0 {
        // The file's TANGENT where it has one (glTF: xyz in the node's frame, w the bitangent's sign), else from UVs.
        let tangents: Vec<Vec4> = match reader.read_tangents() {
            Some(t) => {
                let m = Mat3::from_mat4(world);
                let flip = if m.determinant() < 0.0 { -1.0 } else { 1.0 };
                t.map(|t| {
                    (m * Vec3::new(t[0], t[1], t[2]))
                        .normalize_or_zero()
                        .extend(t[3].signum() * flip)
                })
                .collect()
            }
            None => super::material::tangents(&positions, &normals, &uvs, &indices),
        };
        if tangents.len() != positions.len() || tangents.iter().any(|t| !t.is_finite()) {
            return Err(err(
                "TANGENT and POSITION counts differ, or a tangent is not finite".into()
            ));
        }
        mesh.tangents.resize(offset as usize, Vec4::ZERO);
        mesh.normal_scale.resize(offset as usize, 0.0);
        mesh.tangents.extend(tangents);
        mesh.normal_scale
            .extend(std::iter::repeat_n(surface.normal_scale, positions.len()));
    }
    mesh.indices.extend(indices.iter().map(|i| i + offset));
    mesh.positions.extend(positions);
    mesh.normals.extend(normals);
    mesh.base_color.extend(std::iter::repeat_n(surface.factor, uvs.len()));
    mesh.textured
        .extend(std::iter::repeat_n(f32::from(u8::from(surface.textured)), uvs.len()));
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
