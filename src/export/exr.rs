//! EXR output: image layers (f32 pixels) in, one multi-part OpenEXR file (one named part per layer) out.
//!
//! Multi-part is what OpenImageIO 3.2 reads most cleanly: each layer is a named
//! subimage (`beauty`, `depth`, `peel.0`, ...). Colour parts are RGBA half,
//! premultiplied and linear; `alpha` is A half; `depth` is Z float. Values beyond the
//! half range are clamped to +-65504 and reported, never turned into infinities.

use exr::prelude::*;

/// One part of the file.
#[derive(Clone, Debug)]
pub struct Part {
    /// Part (layer) name.
    pub name: String,
    /// Channel names and their row-major pixels (top row first).
    pub channels: Vec<(String, Vec<f32>)>,
    /// Store as half (true) or float (false).
    pub half: bool,
}

impl Part {
    /// An RGBA part from interleaved RGBA pixels.
    pub fn rgba(name: &str, rgba: &[f32], half: bool) -> Part {
        let channel = |c: usize| rgba.chunks_exact(4).map(|p| p[c]).collect::<Vec<f32>>();
        Part {
            name: name.to_string(),
            channels: vec![("R".into(), channel(0)), ("G".into(), channel(1)), ("B".into(), channel(2)), ("A".into(), channel(3))],
            half,
        }
    }

    /// A single-channel part.
    pub fn single(name: &str, channel: &str, values: Vec<f32>, half: bool) -> Part {
        Part { name: name.to_string(), channels: vec![(channel.to_string(), values)], half }
    }
}

/// Errors writing an EXR.
#[derive(Debug, thiserror::Error)]
pub enum ExrError {
    /// A part has the wrong number of pixels.
    #[error("EXR part `{0}` has {1} values per channel, expected {2}")]
    Size(String, usize, usize),
    /// A value is NaN or infinite (a renderer bug: refuse to write it).
    #[error("EXR part `{part}` channel {channel} has {count} non-finite values")]
    NotFinite {
        /// Part.
        part: String,
        /// Channel.
        channel: String,
        /// How many.
        count: usize,
    },
    /// The exr crate failed.
    #[error("cannot encode EXR: {0}")]
    Encode(String),
}

/// Encode parts as a multi-part EXR. Returns the bytes and warnings (clamped half overflow).
pub fn encode(width: u32, height: u32, parts: &[Part]) -> std::result::Result<(Vec<u8>, Vec<String>), ExrError> {
    let size = Vec2(width as usize, height as usize);
    let n = width as usize * height as usize;
    let mut warnings = Vec::new();
    let mut layers = Vec::new();
    for part in parts {
        let mut channels = SmallVec::<[AnyChannel<FlatSamples>; 4]>::new();
        for (name, values) in &part.channels {
            if values.len() != n {
                return Err(ExrError::Size(part.name.clone(), values.len(), n));
            }
            let bad = values.iter().filter(|v| !v.is_finite()).count();
            if bad > 0 {
                return Err(ExrError::NotFinite { part: part.name.clone(), channel: name.clone(), count: bad });
            }
            let samples = if part.half {
                let max = f16::MAX.to_f32();
                let clamped = values.iter().filter(|v| v.abs() > max).count();
                if clamped > 0 {
                    warnings.push(format!("{}.{name}: {clamped} values beyond the half range were clamped to +-{max}", part.name));
                }
                FlatSamples::F16(values.iter().map(|v| f16::from_f32(v.clamp(-max, max))).collect())
            } else {
                FlatSamples::F32(values.clone())
            };
            channels.push(AnyChannel::new(name.as_str(), samples));
        }
        layers.push(Layer::new(size, LayerAttributes::named(part.name.as_str()), Encoding::SMALL_LOSSLESS, AnyChannels::sort(channels)));
    }
    let image = Image::from_layers(ImageAttributes::new(IntegerBounds::from_dimensions(size)), layers);
    let mut bytes = std::io::Cursor::new(Vec::new());
    image.write().to_buffered(&mut bytes).map_err(|e| ExrError::Encode(e.to_string()))?;
    Ok((bytes.into_inner(), warnings))
}

/// Linear grey the PNG preview composites the premultiplied beauty over (18 % grey).
pub const PREVIEW_BACKGROUND: f32 = 0.18;

/// An sRGB 8-bit RGB preview of premultiplied linear RGBA pixels over 18 % grey, PNG-encoded.
pub fn png_preview(width: u32, height: u32, rgba: &[f32]) -> std::result::Result<Vec<u8>, String> {
    use crate::reference::color::linear_to_srgb;
    let pixels: Vec<u8> = rgba
        .chunks_exact(4)
        .flat_map(|p| {
            let a = p[3].clamp(0.0, 1.0);
            let q = |c: f32| (linear_to_srgb(c + (1.0 - a) * PREVIEW_BACKGROUND) * 255.0 + 0.5) as u8;
            [q(p[0]), q(p[1]), q(p[2])]
        })
        .collect();
    let mut out = std::io::Cursor::new(Vec::new());
    image::RgbImage::from_raw(width, height, pixels)
        .ok_or("preview size mismatch")?
        .write_to(&mut out, image::ImageFormat::Png)
        .map_err(|e| e.to_string())?;
    Ok(out.into_inner())
}
