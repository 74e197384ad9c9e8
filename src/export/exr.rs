//! EXR output: image layers (f32 pixels) in, one multi-part OpenEXR file (one named part per layer) out.
//!
//! Multi-part is what OpenImageIO 3.2 reads most cleanly: each layer is a named
//! subimage (`beauty`, `depth`, `peel.0`, ...) whose channels carry the layer's name the
//! OpenEXR way (`beauty.R`, `depth.Z`, `peel.0.A`), so a file merged into one part, or
//! opened in Nuke or Blender's compositor, keeps its layers apart. Colour parts are RGBA
//! half, premultiplied and linear; `alpha` is A half; `depth` is Z float. Every part's
//! header carries the frame's [`Metadata`] (camera matrices, provenance). Values beyond the
//! half range are clamped to +-65504 and reported, never turned into infinities.

use exr::prelude::*;

/// One part of the file.
#[derive(Clone, Debug)]
pub struct Part {
    /// Part (layer) name.
    pub name: String,
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Channel names and their row-major pixels (top row first).
    pub channels: Vec<(String, Vec<f32>)>,
    /// Store as half (true) or float (false).
    pub half: bool,
    /// Attributes of this part's header only (a Cryptomatte layer's manifest), after the file's common ones.
    pub metadata: Metadata,
}

impl Part {
    /// An RGBA part from interleaved RGBA pixels (channels `name.R`, `name.G`, `name.B`, `name.A`).
    pub fn rgba(name: &str, width: u32, height: u32, rgba: &[f32], half: bool) -> Part {
        let channel = |c: usize| rgba.chunks_exact(4).map(|p| p[c]).collect::<Vec<f32>>();
        let named = |c: &str| format!("{name}.{c}");
        Part {
            name: name.to_string(),
            width,
            height,
            channels: vec![
                (named("R"), channel(0)),
                (named("G"), channel(1)),
                (named("B"), channel(2)),
                (named("A"), channel(3)),
            ],
            half,
            metadata: Metadata::default(),
        }
    }

    /// A single-channel part (channel `name.channel`).
    pub fn single(name: &str, width: u32, height: u32, channel: &str, values: Vec<f32>, half: bool) -> Part {
        Part {
            name: name.to_string(),
            width,
            height,
            channels: vec![(format!("{name}.{channel}"), values)],
            half,
            metadata: Metadata::default(),
        }
    }
}

/// A header attribute's value.
#[derive(Clone, Debug, PartialEq)]
pub enum Attr {
    /// `string`.
    Text(String),
    /// `float`.
    F32(f32),
    /// `int`.
    I32(i32),
    /// `m44f`, row-major in Imath's row-vector convention (p' = p M: the translation is the last row).
    M44([f32; 16]),
}

/// Attributes every part's header carries (and the deep file's): name, value pairs.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Metadata(pub Vec<(String, Attr)>);

impl Metadata {
    /// Add a text attribute.
    pub fn text(mut self, name: &str, value: impl Into<String>) -> Metadata {
        self.0.push((name.to_string(), Attr::Text(value.into())));
        self
    }

    /// The attribute `name`, if present.
    pub fn get(&self, name: &str) -> Option<&Attr> {
        self.0.iter().find(|(n, _)| n == name).map(|(_, v)| v)
    }

    /// Into a part's header: OpenEXR's standard attributes (worldToCamera, worldToNDC, near, far, software) in their
    /// typed fields, the rest as custom attributes.
    fn apply(&self, header: &mut LayerAttributes) -> std::result::Result<(), ExrError> {
        let text = |s: &str| {
            Text::new_or_none(s).ok_or_else(|| {
                ExrError::Encode(format!(
                    "attribute text `{}` is not ASCII",
                    s.chars().take(40).collect::<String>()
                ))
            })
        };
        for (name, value) in &self.0 {
            match (name.as_str(), value) {
                ("worldToCamera", Attr::M44(m)) => header.world_to_camera = Some(*m),
                ("worldToNDC", Attr::M44(m)) => header.world_to_normalized_device = Some(*m),
                ("near", Attr::F32(v)) => header.near_clip_plane = Some(*v),
                ("far", Attr::F32(v)) => header.far_clip_plane = Some(*v),
                ("software", Attr::Text(t)) => header.software_name = Some(text(t)?),
                _ => {
                    let v = match value {
                        Attr::Text(t) => AttributeValue::Text(text(t)?),
                        Attr::F32(v) => AttributeValue::F32(*v),
                        Attr::I32(v) => AttributeValue::I32(*v),
                        Attr::M44(m) => AttributeValue::Matrix4x4(*m),
                    };
                    header.other.insert(text(name)?, v);
                }
            }
        }
        Ok(())
    }
}

/// Errors writing an EXR.
#[derive(Debug, thiserror::Error)]
pub enum ExrError {
    /// A part has the wrong number of pixels.
    #[error("EXR part `{0}` has {1} values per channel, expected {2}")]
    Size(String, usize, usize),
    /// An EXR that cannot be read or decoded.
    #[error("cannot read EXR {0}")]
    Read(String),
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

/// Encode parts as a multi-part EXR (each part its own size; the display window is the
/// first part's). Returns the bytes and warnings (clamped half overflow).
pub fn encode(parts: &[Part]) -> std::result::Result<(Vec<u8>, Vec<String>), ExrError> {
    encode_with(parts, &Metadata::default(), true)
}

/// [`encode`], with `metadata` in every part's header (a frame range adds its "finished" marker, farm::sequence, which a
/// reader checks without trusting the file's name). `parallel` compresses blocks on a thread pool (the bytes are the same
/// either way); a frame range encodes on one thread beside the next frame's render.
pub fn encode_with(
    parts: &[Part],
    metadata: &Metadata,
    parallel: bool,
) -> std::result::Result<(Vec<u8>, Vec<String>), ExrError> {
    let display = parts
        .first()
        .map(|p| Vec2(p.width as usize, p.height as usize))
        .unwrap_or(Vec2(1, 1));
    let mut warnings = Vec::new();
    let mut layers = Vec::new();
    for part in parts {
        let size = Vec2(part.width as usize, part.height as usize);
        let n = size.area();
        let mut channels = SmallVec::<[AnyChannel<FlatSamples>; 4]>::new();
        for (name, values) in &part.channels {
            if values.len() != n {
                return Err(ExrError::Size(part.name.clone(), values.len(), n));
            }
            let bad = values.iter().filter(|v| !v.is_finite()).count();
            if bad > 0 {
                return Err(ExrError::NotFinite {
                    part: part.name.clone(),
                    channel: name.clone(),
                    count: bad,
                });
            }
            let samples = if part.half {
                let max = f16::MAX.to_f32();
                let clamped = values.iter().filter(|v| v.abs() > max).count();
                if clamped > 0 {
                    warnings.push(format!(
                        "{}.{name}: {clamped} values beyond the half range were clamped to +-{max}",
                        part.name
                    ));
                }
                FlatSamples::F16(values.iter().map(|v| f16::from_f32(v.clamp(-max, max))).collect())
            } else {
                FlatSamples::F32(values.clone())
            };
            channels.push(AnyChannel::new(name.as_str(), samples));
        }
        let mut header = LayerAttributes::named(part.name.as_str());
        metadata.apply(&mut header)?;
        part.metadata.apply(&mut header)?;
        layers.push(Layer::new(
            size,
            header,
            Encoding::SMALL_LOSSLESS,
            AnyChannels::sort(channels),
        ));
    }
    let image = Image::from_layers(ImageAttributes::new(IntegerBounds::from_dimensions(display)), layers);
    let mut bytes = std::io::Cursor::new(Vec::new());
    let writer = image.write();
    let writer = if parallel { writer } else { writer.non_parallel() };
    writer
        .to_buffered(&mut bytes)
        .map_err(|e| ExrError::Encode(e.to_string()))?;
    let mut bytes = bytes.into_inner();
    sort_header_attributes(&mut bytes).map_err(ExrError::Encode)?;
    Ok((bytes, warnings))
}

/// Every header's attributes in name order, in place. The exr crate keeps custom attributes in a HashMap, whose order
/// changes from one process to the next; sorted, the same frame is the same bytes (farm::sequence compares them). The
/// headers keep their length, so the offset tables after them stay right.
fn sort_header_attributes(bytes: &mut [u8]) -> std::result::Result<(), String> {
    let multipart = bytes.len() >= 8 && u32::from_le_bytes([bytes[4], bytes[5], bytes[6], bytes[7]]) & 0x1000 != 0;
    let cstr = |b: &[u8], at: usize| {
        b[at..]
            .iter()
            .position(|&c| c == 0)
            .map(|n| at + n)
            .ok_or("unterminated header string")
    };
    let mut at = 8;
    loop {
        // One header: attributes until an empty name.
        let start = at;
        let mut attrs: Vec<(Vec<u8>, std::ops::Range<usize>)> = Vec::new();
        while at < bytes.len() && bytes[at] != 0 {
            let name_end = cstr(bytes, at)?;
            let type_end = cstr(bytes, name_end + 1)?;
            let size_at = type_end + 1;
            let size = i32::from_le_bytes(
                bytes
                    .get(size_at..size_at + 4)
                    .ok_or("truncated header")?
                    .try_into()
                    .expect("4 bytes"),
            );
            let end = size_at + 4 + usize::try_from(size).map_err(|_| "negative attribute size")?;
            if end > bytes.len() {
                return Err("truncated header".into());
            }
            attrs.push((bytes[at..name_end].to_vec(), at..end));
            at = end;
        }
        if attrs.is_empty() {
            break; // the empty header that ends a multi-part file's headers
        }
        let mut sorted = attrs.clone();
        sorted.sort_by(|a, b| a.0.cmp(&b.0));
        let rewritten: Vec<u8> = sorted.iter().flat_map(|(_, r)| bytes[r.clone()].to_vec()).collect();
        bytes[start..at].copy_from_slice(&rewritten);
        at += 1; // this header's terminating zero
        if !multipart {
            break;
        }
    }
    Ok(())
}

/// Linear grey the PNG preview composites the premultiplied beauty over (18 % grey).
pub const PREVIEW_BACKGROUND: f32 = 0.18;

/// An sRGB 8-bit RGB preview of premultiplied linear RGBA pixels over 18 % grey, PNG-encoded.
pub fn png_preview(width: u32, height: u32, rgba: &[f32]) -> std::result::Result<Vec<u8>, String> {
    use crate::twin::color::linear_to_srgb;
    let pixels: Vec<u8> = rgba
        .chunks_exact(4)
        .flat_map(|p| {
            let a = p[3].clamp(0.0, 1.0);
            let q = |c: f32| (linear_to_srgb(c + (1.0 - a) * PREVIEW_BACKGROUND) * 255.0 + 0.5) as u8;
            [q(p[0]), q(p[1]), q(p[2])]
        })
        .collect();
    // Fast deflate with adaptive filters: 2 ms instead of 12 ms at 960x540 for 15 % more bytes (a frame range writes one per frame).
    use image::codecs::png::{CompressionType, FilterType, PngEncoder};
    use image::ImageEncoder;
    if pixels.len() != width as usize * height as usize * 3 {
        return Err("preview size mismatch".into());
    }
    let mut out = Vec::new();
    PngEncoder::new_with_quality(&mut out, CompressionType::Fast, FilterType::Adaptive)
        .write_image(&pixels, width, height, image::ExtendedColorType::Rgb8)
        .map_err(|e| e.to_string())?;
    Ok(out)
}

/// Every part, every flat pixel and every attribute of an EXR in memory (a truncated or corrupt file fails).
fn decode(bytes: &[u8]) -> exr::error::Result<Image<Layers<AnyChannels<FlatSamples>>>> {
    read()
        .no_deep_data()
        .largest_resolution_level()
        .all_channels()
        .all_layers()
        .all_attributes()
        .from_buffered(std::io::Cursor::new(bytes))
}

/// Decode a whole EXR from memory (every part, every pixel: a truncated or corrupt file fails) and return the text
/// attribute `name` of its first part, if it has one.
pub fn decode_tag(bytes: &[u8], name: &str) -> std::result::Result<Option<String>, ExrError> {
    let image = decode(bytes).map_err(|e| ExrError::Read(e.to_string()))?;
    let first = image
        .layer_data
        .first()
        .ok_or_else(|| ExrError::Read("no parts".into()))?;
    Ok(first
        .attributes
        .other
        .iter()
        .find(|(k, _)| *k == name)
        .and_then(|(_, v)| match v {
            AttributeValue::Text(t) => Some(t.to_string()),
            _ => None,
        }))
}

/// Read every part of an EXR file (any channels, flat samples) as f32 parts.
pub fn read_parts(path: &std::path::Path) -> std::result::Result<(u32, u32, Vec<Part>), ExrError> {
    // A regular file, capped (never a FIFO or a device), then decoded from memory.
    let bytes = crate::groom::read::read_regular(path, crate::groom::read::MAX_EXR_BYTES)
        .map_err(|e| ExrError::Read(format!("{}: {e}", path.display())))?;
    let image = decode(&bytes).map_err(|e| ExrError::Read(format!("{}: {e}", path.display())))?;
    let mut size = (0u32, 0u32);
    let parts = image
        .layer_data
        .iter()
        .enumerate()
        .map(|(i, layer)| {
            if i == 0 {
                size = (layer.size.width() as u32, layer.size.height() as u32);
            }
            Part {
                name: layer
                    .attributes
                    .layer_name
                    .as_ref()
                    .map(|n| n.to_string())
                    .unwrap_or_else(|| format!("part{i}")),
                width: layer.size.width() as u32,
                height: layer.size.height() as u32,
                channels: layer
                    .channel_data
                    .list
                    .iter()
                    .map(|c| (c.name.to_string(), c.sample_data.values_as_f32().collect()))
                    .collect(),
                half: layer
                    .channel_data
                    .list
                    .iter()
                    .all(|c| matches!(c.sample_data, FlatSamples::F16(_))),
                metadata: Metadata::default(),
            }
        })
        .collect();
    Ok((size.0, size.1, parts))
}

/// Error metrics of one channel against a reference.
#[derive(Clone, Debug, PartialEq)]
pub struct ChannelError {
    /// Part name.
    pub part: String,
    /// Channel name.
    pub channel: String,
    /// Root mean square error.
    pub rmse: f64,
    /// Peak signal-to-noise ratio in dB for a peak of 1.0 (infinite when identical).
    pub psnr_db: f64,
    /// Largest absolute difference.
    pub max_abs: f64,
}

/// Compare every channel of every part present in both (optionally only `only` part).
pub fn compare(a: &[Part], b: &[Part], only: Option<&str>) -> std::result::Result<Vec<ChannelError>, String> {
    let mut out = Vec::new();
    for pa in a.iter().filter(|p| only.is_none_or(|o| o == p.name)) {
        let Some(pb) = b.iter().find(|p| p.name == pa.name) else {
            continue;
        };
        for (full, va) in &pa.channels {
            let Some((_, vb)) = pb.channels.iter().find(|(n, _)| n == full) else {
                continue;
            };
            // Channels are named `part.channel` (`opacity.0.A`): shown once, not as `opacity.0.opacity.0.A`.
            let name = full.strip_prefix(&format!("{}.", pa.name)).unwrap_or(full);
            if va.len() != vb.len() {
                return Err(format!(
                    "{}.{name}: {} vs {} pixels (sizes differ)",
                    pa.name,
                    va.len(),
                    vb.len()
                ));
            }
            for (side, v) in [("first", va), ("second", vb)] {
                let bad = v.iter().filter(|x| !x.is_finite()).count();
                if bad > 0 {
                    return Err(format!(
                        "{}.{name} in the {side} image holds {bad} NaN or infinite values: no error can be measured",
                        pa.name
                    ));
                }
            }
            let (mut sq, mut max) = (0.0f64, 0.0f64);
            for (x, y) in va.iter().zip(vb) {
                let d = (*x as f64 - *y as f64).abs();
                sq += d * d;
                max = max.max(d);
            }
            let mse = sq / va.len().max(1) as f64;
            out.push(ChannelError {
                part: pa.name.clone(),
                channel: name.to_string(),
                rmse: mse.sqrt(),
                psnr_db: if mse > 0.0 { -10.0 * mse.log10() } else { f64::INFINITY },
                max_abs: max,
            });
        }
    }
    if out.is_empty() {
        return Err(match only {
            Some(o) => format!("no part named `{o}` in both files"),
            None => "the files share no part and channel names".into(),
        });
    }
    Ok(out)
}
