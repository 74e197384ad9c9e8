//! The scalp's glTF material: a primitive's material (baseColor factor and texture, normal texture) and the file's
//! buffers in; the linear colour factor every vertex of that primitive takes, its normal map's scale, and the mesh's one
//! base-colour texture (sRGB RGBA8) and one normal texture (linear RGBA8: the tangent-space normal as `(n + 1) / 2`) out; the tangent frames and the mapped normal
//! the scalp shader applies (the CPU twin of shaders/scalp.wgsl's `scalp_normal`).
//!
//! comb shades the scalp as a diffuse surface of colour factor x texture(UV0) with the normal its normal texture gives
//! in the tangent frame (glTF 2.0: +X along +u, +Y up the image, i.e. along -v, bitangent = cross(normal, tangent) x w).
//! A mesh has one base-colour texture and one normal texture: the first material's that has one; a primitive whose
//! material names another image takes its factor only (and no normal map), and a primitive without a material takes
//! `scalp.color` (its factor's alpha is 0).

use glam::{Vec2, Vec3, Vec4};
use std::path::Path;

/// Largest texture side decoded (a 16k texture is 1 GiB as RGBA8).
pub const MAX_TEXTURE_SIDE: u32 = 16384;

/// A decoded texture: `width x height` RGBA8, row 0 at the top (glTF's UV origin), sRGB-encoded colour.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Texture {
    /// Width in texels.
    pub width: u32,
    /// Height in texels.
    pub height: u32,
    /// RGBA8, row-major.
    pub rgba: Vec<u8>,
    /// The glTF image it came from (for messages).
    pub image: usize,
}

impl Texture {
    /// The linear colour at `uv`, bilinear with repeat (the GPU's sampler; shaders/scalp.wgsl).
    pub fn sample(&self, uv: Vec2) -> Vec3 {
        self.sample_with(uv, |b| super::color::srgb_to_linear(b as f32 / 255.0))
    }

    /// The texel value at `uv` without sRGB decoding, bilinear with repeat (the normal texture's sampler).
    pub fn sample_linear(&self, uv: Vec2) -> Vec3 {
        self.sample_with(uv, |b| b as f32 / 255.0)
    }

    fn sample_with(&self, uv: Vec2, decode: impl Fn(u8) -> f32) -> Vec3 {
        if self.width == 0 || self.height == 0 {
            return Vec3::ONE;
        }
        let (w, h) = (self.width as i64, self.height as i64);
        let x = uv.x * self.width as f32 - 0.5;
        let y = uv.y * self.height as f32 - 0.5;
        let (x0, y0) = (x.floor(), y.floor());
        let (fx, fy) = (x - x0, y - y0);
        let texel = |i: i64, j: i64| {
            let (i, j) = (i.rem_euclid(w), j.rem_euclid(h));
            let o = 4 * (j * w + i) as usize;
            Vec3::new(decode(self.rgba[o]), decode(self.rgba[o + 1]), decode(self.rgba[o + 2]))
        };
        let (i, j) = (x0 as i64, y0 as i64);
        let top = texel(i, j).lerp(texel(i + 1, j), fx);
        let bottom = texel(i, j + 1).lerp(texel(i + 1, j + 1), fx);
        top.lerp(bottom, fy)
    }
}

/// The shading normal: the interpolated vertex normal `n`, its tangent `t` (xyz; w the bitangent's sign, 0 where the
/// primitive has no normal map), the normal texture's texel `texel` (linear, [0, 1]) and the map's `scale` (0: none).
/// glTF 2.0's rule: `normalize((texel x 2 - 1) x (scale, scale, 1))` in the frame (t, cross(n, t) x w, n), the tangent
/// first made orthogonal to `n`. Degenerate frames (a zero tangent, a tangent along the normal) keep `n`. Mirror of
/// shaders/scalp.wgsl's `scalp_normal`.
pub fn mapped_normal(n: Vec3, t: Vec4, texel: Vec3, scale: f32) -> Vec3 {
    let n = n.normalize_or(Vec3::Y);
    let tangent = t.truncate() - n * n.dot(t.truncate());
    if scale <= 0.0 || tangent.length_squared() < 1e-12 {
        return n;
    }
    let tangent = tangent.normalize();
    let bitangent = n.cross(tangent) * if t.w < 0.0 { -1.0 } else { 1.0 };
    let local = (texel * 2.0 - Vec3::ONE) * Vec3::new(scale, scale, 1.0);
    (tangent * local.x + bitangent * local.y + n * local.z).normalize_or(n)
}

/// Per-vertex tangents of a triangle list for its normal map, from the UVs (glTF convention, v down): each triangle's
/// `dP/du`, area-weighted per vertex, made orthogonal to the vertex normal; w is +1 where `cross(n, t)` points up the
/// image (along `-dP/dv`) and -1 where the UV layout is mirrored. Vertices whose UVs give no direction get a zero
/// tangent (the shader keeps their normal). glTF asks for MikkTSpace where a file has no TANGENT; on smooth meshes
/// this per-vertex average matches it closely (Blender's Cycles, the ground truth, computes MikkTSpace itself).
pub fn tangents(positions: &[Vec3], normals: &[Vec3], uvs: &[Vec2], indices: &[u32]) -> Vec<Vec4> {
    let mut tan = vec![Vec3::ZERO; positions.len()];
    let mut bit = vec![Vec3::ZERO; positions.len()];
    for t in indices.chunks_exact(3) {
        let [a, b, c] = [t[0] as usize, t[1] as usize, t[2] as usize];
        if [a, b, c].iter().any(|&i| i >= positions.len() || i >= uvs.len()) {
            continue;
        }
        let (e1, e2) = (positions[b] - positions[a], positions[c] - positions[a]);
        let (d1, d2) = (uvs[b] - uvs[a], uvs[c] - uvs[a]);
        let det = d1.x * d2.y - d2.x * d1.y;
        if det.abs() < 1e-20 || !det.is_finite() {
            continue;
        }
        // dP/du = (e1 d2.y - e2 d1.y) / det, here times |det| so that each triangle weighs as its UV area.
        let s = det.signum();
        let du = (e1 * d2.y - e2 * d1.y) * s;
        let dv = (e2 * d1.x - e1 * d2.x) * s;
        for i in [a, b, c] {
            tan[i] += du;
            bit[i] += dv;
        }
    }
    (0..positions.len())
        .map(|i| {
            let n = normals.get(i).copied().unwrap_or(Vec3::Y).normalize_or(Vec3::Y);
            let t = tan[i] - n * n.dot(tan[i]);
            if t.length_squared() < 1e-20 || !t.is_finite() {
                return Vec4::ZERO;
            }
            let t = t.normalize();
            // +Y of the map is up the image: -dP/dv in glTF's v-down UVs.
            let w = if n.cross(t).dot(-bit[i]) < 0.0 { -1.0 } else { 1.0 };
            t.extend(w)
        })
        .collect()
}

/// What a primitive's material gives its vertices: the linear colour factor (alpha 1: it has a material) and whether
/// the mesh's texture multiplies it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Surface {
    /// Linear baseColor factor; alpha 0 for a primitive without a material (it takes `scalp.color`).
    pub factor: Vec4,
    /// The mesh's texture applies (this primitive's material names it).
    pub textured: bool,
    /// The mesh's normal texture applies with this scale (this primitive's material names it); 0: no normal map.
    pub normal_scale: f32,
}

impl Surface {
    /// No material: `scalp.color`, no texture, no normal map.
    pub const NONE: Surface = Surface {
        factor: Vec4::ZERO,
        textured: false,
        normal_scale: 0.0,
    };
}

/// The surface of primitive `prim`; `texture` and `normal` are the mesh's textures so far (the first of each found is
/// decoded into it).
pub fn surface(
    prim: &gltf::Primitive,
    buffers: &[Vec<u8>],
    base: Option<&Path>,
    texture: &mut Option<Texture>,
    normal: &mut Option<Texture>,
) -> Result<Surface, String> {
    let material = prim.material();
    if material.index().is_none() {
        return Ok(Surface::NONE);
    }
    let normal_scale = normal_map(&material, buffers, base, normal)?;
    let pbr = material.pbr_metallic_roughness();
    let [r, g, b, _] = pbr.base_color_factor();
    let factor = Vec3::new(r, g, b);
    if !factor.is_finite() {
        return Err(format!(
            "material {} has a baseColorFactor that is not finite",
            material.index().unwrap_or(0)
        ));
    }
    let factor = factor.clamp(Vec3::ZERO, Vec3::ONE).extend(1.0);
    let Some(info) = pbr.base_color_texture() else {
        return Ok(Surface {
            factor,
            textured: false,
            normal_scale,
        });
    };
    if info.tex_coord() != 0 {
        return Err(format!(
            "material {}'s baseColorTexture reads TEXCOORD_{}; comb reads textures with TEXCOORD_0 (set scalp.use_material: false to shade the scalp in scalp.color)",
            material.index().unwrap_or(0),
            info.tex_coord()
        ));
    }
    let image = info.texture().source();
    let textured = match texture {
        Some(t) => t.image == image.index(),
        None => {
            *texture = Some(decode(&image, buffers, base)?);
            true
        }
    };
    Ok(Surface {
        factor,
        textured,
        normal_scale,
    })
}

/// The scale of `material`'s normal texture where the mesh's normal map is that texture (the first one found is
/// decoded into `normal`); 0 without one.
fn normal_map(
    material: &gltf::Material,
    buffers: &[Vec<u8>],
    base: Option<&Path>,
    normal: &mut Option<Texture>,
) -> Result<f32, String> {
    let Some(info) = material.normal_texture() else {
        return Ok(0.0);
    };
    let index = material.index().unwrap_or(0);
    if info.tex_coord() != 0 {
        return Err(format!(
            "material {index}'s normalTexture reads TEXCOORD_{}; comb reads textures with TEXCOORD_0 (set scalp.use_material: false to shade the scalp in scalp.color)",
            info.tex_coord()
        ));
    }
    let scale = info.scale();
    if !scale.is_finite() || !(0.0..=1e3).contains(&scale) {
        return Err(format!(
            "material {index}'s normalTexture.scale is {scale}; comb takes 0 to 1000"
        ));
    }
    let image = info.texture().source();
    match normal {
        Some(t) if t.image != image.index() => Ok(0.0),
        Some(_) => Ok(scale),
        None => {
            *normal = Some(decode(&image, buffers, base)?);
            Ok(scale)
        }
    }
}

/// Decode a glTF image (PNG or JPEG, in a buffer view, a data URI or a file beside the glTF) to RGBA8.
fn decode(image: &gltf::Image, buffers: &[Vec<u8>], base: Option<&Path>) -> Result<Texture, String> {
    let i = image.index();
    let owned;
    let bytes: &[u8] = match image.source() {
        gltf::image::Source::View { view, .. } => {
            let data = buffers
                .get(view.buffer().index())
                .ok_or_else(|| format!("image {i} names buffer {}, which is missing", view.buffer().index()))?;
            let (start, len) = (view.offset(), view.length());
            data.get(start..start.saturating_add(len)).ok_or_else(|| {
                format!(
                    "image {i}'s bufferView (offset {start}, length {len}) runs past its buffer's {} bytes",
                    data.len()
                )
            })?
        }
        gltf::image::Source::Uri { uri, .. } if uri.starts_with("data:") => {
            let (_, payload) = uri
                .split_once(";base64,")
                .ok_or_else(|| format!("image {i}: only base64 data URIs are supported"))?;
            owned = base64::decode(payload).map_err(|e| format!("image {i}: the data URI is not valid base64: {e}"))?;
            &owned
        }
        gltf::image::Source::Uri { uri, .. } => {
            owned = super::read::read_uri(uri, base).map_err(|m| format!("image {i} (`{uri}`): {m}"))?;
            &owned
        }
    };
    let mut reader = image::ImageReader::new(std::io::Cursor::new(bytes));
    let mut limits = image::Limits::default();
    limits.max_image_width = Some(MAX_TEXTURE_SIDE);
    limits.max_image_height = Some(MAX_TEXTURE_SIDE);
    limits.max_alloc = Some(4 * MAX_TEXTURE_SIDE as u64 * MAX_TEXTURE_SIDE as u64);
    reader.limits(limits);
    let decoded = reader
        .with_guessed_format()
        .map_err(|e| format!("image {i}: {e}"))?
        .decode()
        .map_err(|e| {
            format!("image {i} cannot be decoded as PNG or JPEG: {e} (set scalp.use_material: false to shade the scalp in scalp.color)")
        })?
        .to_rgba8();
    Ok(Texture {
        width: decoded.width(),
        height: decoded.height(),
        rgba: decoded.into_raw(),
        image: i,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A unit quad in the xy plane facing +z, `u` along `u_dir`, glTF's `v` down the image (along -y).
    fn quad(u_dir: f32) -> (Vec<Vec3>, Vec<Vec3>, Vec<Vec2>, Vec<u32>) {
        let p = vec![Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y];
        let uv = p
            .iter()
            .map(|q| Vec2::new(0.5 + u_dir * (q.x - 0.5), 1.0 - q.y))
            .collect();
        (p, vec![Vec3::Z; 4], uv, vec![0, 1, 2, 0, 2, 3])
    }

    #[test]
    fn tangents_follow_u_and_their_sign_says_which_way_the_image_is_up() {
        let (p, n, uv, i) = quad(1.0);
        for t in tangents(&p, &n, &uv, &i) {
            assert!((t - Vec4::new(1.0, 0.0, 0.0, 1.0)).abs().max_element() < 1e-6, "{t}");
        }
        // Mirrored: u runs along -x; the bitangent cross(n, t) w must still point up the image (+y).
        let (p, n, uv, i) = quad(-1.0);
        for t in tangents(&p, &n, &uv, &i) {
            assert!((t - Vec4::new(-1.0, 0.0, 0.0, -1.0)).abs().max_element() < 1e-6, "{t}");
            let b = Vec3::Z.cross(t.truncate()) * t.w;
            assert!((b - Vec3::Y).length() < 1e-6, "{b}");
        }
        // UVs that give no direction: zero tangents, and the mapped normal keeps the vertex normal.
        let (p, n, _, i) = quad(1.0);
        let flat = tangents(&p, &n, &[Vec2::ZERO; 4], &i);
        assert!(flat.iter().all(|t| *t == Vec4::ZERO));
        assert_eq!(mapped_normal(Vec3::Z, flat[0], Vec3::new(1.0, 0.5, 0.5), 1.0), Vec3::Z);
    }

    #[test]
    fn the_mapped_normal_tilts_along_the_tangent_frame_and_scale_zero_is_none() {
        let t = Vec4::new(1.0, 0.0, 0.0, 1.0);
        let flat = Vec3::new(0.5, 0.5, 1.0);
        assert!((mapped_normal(Vec3::Z, t, flat, 1.0) - Vec3::Z).length() < 1e-6);
        // +x in tangent space tilts toward the tangent, +y toward cross(n, t) = +y; mirrored (w < 0) flips y.
        let texel = (Vec3::new(0.5, 0.3, 0.812) + Vec3::ONE) * 0.5;
        let m = mapped_normal(Vec3::Z, t, texel, 1.0);
        assert!((m - Vec3::new(0.5, 0.3, 0.812).normalize()).length() < 1e-5, "{m}");
        let mirrored = mapped_normal(Vec3::Z, t.truncate().extend(-1.0), texel, 1.0);
        assert!(mirrored.y < 0.0 && mirrored.x > 0.0, "{mirrored}");
        // The scale multiplies x and y before normalizing (glTF 2.0); 0 is no map.
        let half = mapped_normal(Vec3::Z, t, texel, 0.5);
        assert!(
            (half - Vec3::new(0.25, 0.15, 0.812).normalize()).length() < 1e-5,
            "{half}"
        );
        assert_eq!(mapped_normal(Vec3::Z, t, texel, 0.0), Vec3::Z);
        // A tangent along the normal is no frame; the result is finite and unit everywhere in range.
        assert_eq!(
            mapped_normal(Vec3::Z, Vec4::new(0.0, 0.0, 2.0, 1.0), texel, 1.0),
            Vec3::Z
        );
        for k in 0..=10 {
            let texel = Vec3::splat(k as f32 / 10.0);
            for scale in [1e-6, 1.0, 1e3] {
                let m = mapped_normal(Vec3::new(0.3, -0.2, 0.9), t, texel, scale);
                assert!(m.is_finite() && (m.length() - 1.0).abs() < 1e-5, "{texel} {scale}: {m}");
            }
        }
    }
}
