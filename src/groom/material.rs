//! The scalp's glTF material: a primitive's material (baseColor factor and texture) and the file's buffers in; the
//! linear colour factor every vertex of that primitive takes and the mesh's one base-colour texture (sRGB RGBA8) out.
//!
//! comb shades the scalp as a diffuse surface of colour factor x texture(UV0). A mesh has one texture: the first
//! material's baseColor texture; a primitive whose material names another image takes its factor only, and a
//! primitive without a material takes `scalp.color` (its factor's alpha is 0). Normal textures are not read.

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
            Vec3::new(
                super::color::srgb_to_linear(self.rgba[o] as f32 / 255.0),
                super::color::srgb_to_linear(self.rgba[o + 1] as f32 / 255.0),
                super::color::srgb_to_linear(self.rgba[o + 2] as f32 / 255.0),
            )
        };
        let (i, j) = (x0 as i64, y0 as i64);
        let top = texel(i, j).lerp(texel(i + 1, j), fx);
        let bottom = texel(i, j + 1).lerp(texel(i + 1, j + 1), fx);
        top.lerp(bottom, fy)
    }
}

/// What a primitive's material gives its vertices: the linear colour factor (alpha 1: it has a material) and whether
/// the mesh's texture multiplies it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Surface {
    /// Linear baseColor factor; alpha 0 for a primitive without a material (it takes `scalp.color`).
    pub factor: Vec4,
    /// The mesh's texture applies (this primitive's material names it).
    pub textured: bool,
}

/// The surface of primitive `prim`; `texture` is the mesh's texture so far (the first one found is decoded into it).
pub fn surface(
    prim: &gltf::Primitive,
    buffers: &[Vec<u8>],
    base: Option<&Path>,
    texture: &mut Option<Texture>,
) -> Result<Surface, String> {
    let material = prim.material();
    if material.index().is_none() {
        return Ok(Surface {
            factor: Vec4::ZERO,
            textured: false,
        });
    }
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
    match texture {
        Some(t) if t.image != image.index() => Ok(Surface {
            factor,
            textured: false,
        }),
        Some(_) => Ok(Surface { factor, textured: true }),
        None => {
            *texture = Some(decode(&image, buffers, base)?);
            Ok(Surface { factor, textured: true })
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
