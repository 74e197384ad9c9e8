//! Deep EXR: per-pixel hair samples (front to back: premultiplied RGBA, linear view depth, strand) in; tidy samples, their flattened composite, and an OpenEXR 2 deep scanline file (A, B, G, R half; Z, ZBack float) out.
//!
//! The exr crate reads and writes flat images only, so comb writes deep scanlines itself, following
//! "OpenEXR File Layout" (deep scan line chunks: y, the packed sizes, the cumulative sample-count
//! table, then per scanline per channel every pixel's samples) and "Interpreting OpenEXR Deep
//! Pixels" (samples sorted by Z; point samples, Z = ZBack, since a camera-facing ribbon has no
//! depth extent; coincident point samples merged by the document's rule; the opaque scalp as the
//! last sample with A = 1). OpenImageIO and the OpenEXR Python bindings read the files back in the
//! tests. ZIPS uses OpenEXR's byte split and delta predictor before zlib (level 4, OpenEXR's
//! default), RLE the same predictor before OpenEXR's run-length code; OpenEXR refuses 16-line ZIP for deep data.

use super::exr::{Attr, ExrError, Metadata};
use crate::groom::schema::DeepCompression;

/// The strand id of the scalp's sample.
pub const SCALP: u32 = u32::MAX;

/// A deep image: every pixel's samples, nearest first.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DeepImage {
    /// Width.
    pub width: u32,
    /// Height.
    pub height: u32,
    /// Pixel p (row-major from the top) holds samples `offsets[p]..offsets[p + 1]`.
    pub offsets: Vec<u32>,
    /// Linear view depth of each sample (Z = ZBack: point samples).
    pub z: Vec<f32>,
    /// Premultiplied linear RGBA of each sample.
    pub rgba: Vec<[f32; 4]>,
    /// The strand each sample belongs to ([`SCALP`] for the scalp; empty when the source keeps no ids).
    pub strand: Vec<u32>,
}

/// One sample while a pixel is gathered.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    /// Linear view depth.
    pub z: f32,
    /// Premultiplied RGBA.
    pub rgba: [f32; 4],
    /// Strand id ([`SCALP`] for the scalp).
    pub strand: u32,
}

impl DeepImage {
    /// An empty image of `width x height` pixels, ready for [`DeepImage::push_pixel`] in row-major order.
    pub fn with_capacity(width: u32, height: u32, samples: usize) -> DeepImage {
        let mut offsets = Vec::with_capacity(width as usize * height as usize + 1);
        offsets.push(0);
        DeepImage {
            width,
            height,
            offsets,
            z: Vec::with_capacity(samples),
            rgba: Vec::with_capacity(samples),
            strand: Vec::with_capacity(samples),
        }
    }

    /// Append the next pixel's samples, already sorted nearest first (a stable sort: equal depths keep their order).
    /// Coincident samples (equal depth) are merged into one, as a tidy deep image requires; the merged sample keeps the
    /// strand of its largest alpha.
    pub fn push_pixel(&mut self, samples: &[Sample]) {
        let mut i = 0;
        while i < samples.len() {
            let mut j = i + 1;
            while j < samples.len() && samples[j].z == samples[i].z {
                j += 1;
            }
            let s = if j - i == 1 {
                samples[i]
            } else {
                merge_coincident(&samples[i..j])
            };
            self.z.push(s.z);
            self.rgba.push(s.rgba);
            self.strand.push(s.strand);
            i = j;
        }
        self.offsets.push(self.z.len() as u32);
    }

    /// Samples in pixel `p`.
    pub fn pixel(&self, p: usize) -> std::ops::Range<usize> {
        self.offsets[p] as usize..self.offsets[p + 1] as usize
    }

    /// Total samples.
    pub fn samples(&self) -> usize {
        self.z.len()
    }

    /// The most samples any pixel holds.
    pub fn max_samples(&self) -> u32 {
        self.offsets.windows(2).map(|w| w[1] - w[0]).max().unwrap_or(0)
    }

    /// Every pixel's samples composited front to back ("over"): premultiplied RGBA, what a compositor's flatten gives
    /// (the CPU twin of the exact resolve, shaders/fragment_lists.wgsl).
    pub fn flatten(&self) -> Vec<f32> {
        let mut out = Vec::with_capacity(self.offsets.len().saturating_sub(1) * 4);
        for p in 0..self.offsets.len().saturating_sub(1) {
            let mut acc = [0.0f32; 4];
            for c in &self.rgba[self.pixel(p)] {
                let t = 1.0 - acc[3];
                for k in 0..4 {
                    acc[k] += t * c[k];
                }
            }
            out.extend_from_slice(&acc);
        }
        out
    }
}

/// Coincident point samples merged into one ("Interpreting OpenEXR Deep Pixels", merging coincident samples): alpha
/// 1 - prod(1 - a_i); colour the optical-depth-weighted sum, or the mean of the opaque ones when any is opaque.
fn merge_coincident(samples: &[Sample]) -> Sample {
    let keep = samples
        .iter()
        .copied()
        .fold(samples[0], |best, s| if s.rgba[3] > best.rgba[3] { s } else { best });
    let opaque: Vec<&Sample> = samples.iter().filter(|s| s.rgba[3] >= 1.0).collect();
    let mut rgba = [0.0f32; 4];
    if !opaque.is_empty() {
        for s in &opaque {
            for (sum, c) in rgba.iter_mut().zip(&s.rgba[..3]) {
                *sum += c / opaque.len() as f32;
            }
        }
        rgba[3] = 1.0;
    } else {
        // u_i = -ln(1 - a_i); a = 1 - exp(-sum u); c = (a / u) sum (c_i u_i / a_i) (u_i / a_i -> 1 as a_i -> 0).
        let mut u = 0.0f64;
        let mut sums = [0.0f64; 3];
        for s in samples {
            let a = s.rgba[3].clamp(0.0, 1.0) as f64;
            let ui = -(-a).ln_1p();
            let w = if a > 1e-9 { ui / a } else { 1.0 };
            u += ui;
            for (sum, &c) in sums.iter_mut().zip(&s.rgba[..3]) {
                *sum += c as f64 * w;
            }
        }
        let a = -(-u).exp_m1();
        let scale = if u > 1e-12 { a / u } else { 1.0 };
        for k in 0..3 {
            rgba[k] = (sums[k] * scale) as f32;
        }
        rgba[3] = a as f32;
    }
    Sample {
        z: samples[0].z,
        rgba,
        strand: keep.strand,
    }
}

/// The compression attribute's code.
fn compression_code(c: DeepCompression) -> u8 {
    match c {
        DeepCompression::None => 0,
        DeepCompression::Rle => 1,
        DeepCompression::Zips => 2,
    }
}

/// OpenEXR's preprocessing for ZIP(S) and RLE: the bytes split into even and odd halves, then delta-coded.
fn predict(raw: &[u8]) -> Vec<u8> {
    let mut t = Vec::with_capacity(raw.len());
    t.extend(raw.iter().step_by(2));
    t.extend(raw.iter().skip(1).step_by(2));
    let mut p = t.first().copied().unwrap_or(0);
    for v in t.iter_mut().skip(1) {
        let d = (*v as i32 - p as i32 + 128 + 256) as u8;
        p = *v;
        *v = d;
    }
    t
}

/// OpenEXR's run-length code: a count byte c, then one byte repeated c + 1 times (c >= 0) or -c literal bytes.
fn rle(data: &[u8]) -> Vec<u8> {
    let mut out = Vec::with_capacity(data.len() / 2);
    let mut i = 0;
    while i < data.len() {
        let mut run = 1;
        while i + run < data.len() && data[i + run] == data[i] && run < 128 {
            run += 1;
        }
        if run >= 3 {
            out.push((run - 1) as u8);
            out.push(data[i]);
            i += run;
            continue;
        }
        // Literals up to the next run of three (or 127 bytes).
        let start = i;
        while i < data.len()
            && i - start < 127
            && !(i + 2 < data.len() && data[i] == data[i + 1] && data[i + 1] == data[i + 2])
        {
            i += 1;
        }
        out.push((-((i - start) as i32)) as i8 as u8);
        out.extend_from_slice(&data[start..i]);
    }
    out
}

/// One table or data block compressed; the raw bytes when compressing does not make them smaller (readers tell the two
/// apart by the packed size).
fn pack(raw: &[u8], c: DeepCompression) -> Vec<u8> {
    let packed = match c {
        DeepCompression::None => return raw.to_vec(),
        DeepCompression::Rle => rle(&predict(raw)),
        DeepCompression::Zips => miniz_oxide::deflate::compress_to_vec_zlib(&predict(raw), 4),
    };
    if packed.len() < raw.len() {
        packed
    } else {
        raw.to_vec()
    }
}

/// Channels of the deep file in OpenEXR's (alphabetical) order: name, pixel type (1 half, 2 float).
const CHANNELS: [(&str, i32); 6] = [("A", 1), ("B", 1), ("G", 1), ("R", 1), ("Z", 2), ("ZBack", 2)];

fn attribute(out: &mut Vec<u8>, name: &str, ty: &str, value: &[u8]) {
    out.extend_from_slice(name.as_bytes());
    out.push(0);
    out.extend_from_slice(ty.as_bytes());
    out.push(0);
    out.extend_from_slice(&(value.len() as i32).to_le_bytes());
    out.extend_from_slice(value);
}

fn ints(values: &[i32]) -> Vec<u8> {
    values.iter().flat_map(|v| v.to_le_bytes()).collect()
}

/// Encode a deep scanline OpenEXR file (single part) with `metadata` in its header; returns the bytes. Non-finite
/// values are refused (a renderer bug), never written.
pub fn encode(img: &DeepImage, compression: DeepCompression, metadata: &Metadata) -> Result<Vec<u8>, ExrError> {
    let (w, h) = (img.width as usize, img.height as usize);
    if img.offsets.len() != w * h + 1 || img.rgba.len() != img.z.len() {
        return Err(ExrError::Size(
            "deep".into(),
            img.offsets.len().saturating_sub(1),
            w * h,
        ));
    }
    let bad =
        img.z.iter().filter(|v| !v.is_finite()).count() + img.rgba.iter().flatten().filter(|v| !v.is_finite()).count();
    if bad > 0 {
        return Err(ExrError::NotFinite {
            part: "deep".into(),
            channel: "Z/RGBA".into(),
            count: bad,
        });
    }
    // One scanline per chunk: what all three deep compressions use.
    let lines = 1;
    let chunks = h.div_ceil(lines).max(1);
    let mut header = Vec::new();
    header.extend_from_slice(&[0x76, 0x2f, 0x31, 0x01]);
    let long_names = metadata.0.iter().any(|(n, _)| n.len() > 31);
    let version: u32 = 2 | 0x800 | if long_names { 0x400 } else { 0 };
    header.extend_from_slice(&version.to_le_bytes());
    let mut chlist = Vec::new();
    for (name, ty) in CHANNELS {
        chlist.extend_from_slice(name.as_bytes());
        chlist.push(0);
        chlist.extend_from_slice(&ty.to_le_bytes());
        chlist.extend_from_slice(&[0, 0, 0, 0]);
        chlist.extend_from_slice(&ints(&[1, 1]));
    }
    chlist.push(0);
    attribute(&mut header, "channels", "chlist", &chlist);
    attribute(
        &mut header,
        "compression",
        "compression",
        &[compression_code(compression)],
    );
    let window = ints(&[0, 0, w as i32 - 1, h as i32 - 1]);
    attribute(&mut header, "dataWindow", "box2i", &window);
    attribute(&mut header, "displayWindow", "box2i", &window);
    attribute(&mut header, "lineOrder", "lineOrder", &[0]);
    attribute(&mut header, "pixelAspectRatio", "float", &1.0f32.to_le_bytes());
    attribute(
        &mut header,
        "screenWindowCenter",
        "v2f",
        &[0.0f32.to_le_bytes(), 0.0f32.to_le_bytes()].concat(),
    );
    attribute(&mut header, "screenWindowWidth", "float", &1.0f32.to_le_bytes());
    attribute(&mut header, "type", "string", b"deepscanline");
    attribute(&mut header, "version", "int", &ints(&[1]));
    attribute(&mut header, "chunkCount", "int", &ints(&[chunks as i32]));
    attribute(
        &mut header,
        "maxSamplesPerPixel",
        "int",
        &ints(&[img.max_samples() as i32]),
    );
    for (name, value) in &metadata.0 {
        match value {
            Attr::Text(t) => attribute(&mut header, name, "string", t.as_bytes()),
            Attr::F32(v) => attribute(&mut header, name, "float", &v.to_le_bytes()),
            Attr::I32(v) => attribute(&mut header, name, "int", &v.to_le_bytes()),
            Attr::M44(m) => attribute(
                &mut header,
                name,
                "m44f",
                &m.iter().flat_map(|v| v.to_le_bytes()).collect::<Vec<u8>>(),
            ),
        }
    }
    header.push(0);

    // Chunks, compressed on every core (the bytes do not depend on how many).
    let encode_chunk = |c: usize| -> Vec<u8> {
        let (y0, y1) = (c * lines, ((c + 1) * lines).min(h));
        let (first, last) = (img.offsets[y0 * w], img.offsets[y1 * w]);
        let table: Vec<u8> = (y0 * w..y1 * w)
            .flat_map(|p| ((img.offsets[p + 1] - first) as i32).to_le_bytes())
            .collect();
        let n = (last - first) as usize;
        let mut data = Vec::with_capacity(n * 16);
        for y in y0..y1 {
            let (a, b) = (img.offsets[y * w] as usize, img.offsets[(y + 1) * w] as usize);
            for (name, _) in CHANNELS {
                match name {
                    "Z" | "ZBack" => data.extend(img.z[a..b].iter().flat_map(|v| v.to_le_bytes())),
                    _ => {
                        let k = match name {
                            "A" => 3,
                            "B" => 2,
                            "G" => 1,
                            _ => 0,
                        };
                        data.extend(
                            img.rgba[a..b]
                                .iter()
                                .flat_map(|p| half::f16::from_f32(p[k]).to_le_bytes()),
                        );
                    }
                }
            }
        }
        let (table_packed, data_packed) = (pack(&table, compression), pack(&data, compression));
        let mut out = Vec::with_capacity(28 + table_packed.len() + data_packed.len());
        out.extend_from_slice(&(y0 as i32).to_le_bytes());
        out.extend_from_slice(&(table_packed.len() as u64).to_le_bytes());
        out.extend_from_slice(&(data_packed.len() as u64).to_le_bytes());
        out.extend_from_slice(&(data.len() as u64).to_le_bytes());
        out.extend_from_slice(&table_packed);
        out.extend_from_slice(&data_packed);
        out
    };
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get()).min(chunks);
    let mut blocks: Vec<Vec<u8>> = vec![Vec::new(); chunks];
    std::thread::scope(|scope| {
        for (t, slice) in blocks.chunks_mut(chunks.div_ceil(threads)).enumerate() {
            let encode_chunk = &encode_chunk;
            let base = t * chunks.div_ceil(threads);
            scope.spawn(move || {
                for (i, b) in slice.iter_mut().enumerate() {
                    *b = encode_chunk(base + i);
                }
            });
        }
    });
    let mut out = header;
    let mut at = (out.len() + 8 * chunks) as u64;
    for b in &blocks {
        out.extend_from_slice(&at.to_le_bytes());
        at += b.len() as u64;
    }
    for b in blocks {
        out.extend_from_slice(&b);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn s(z: f32, rgba: [f32; 4], strand: u32) -> Sample {
        Sample { z, rgba, strand }
    }

    #[test]
    fn flatten_composites_front_to_back_and_coincident_samples_merge_to_the_same_alpha() {
        let mut img = DeepImage::with_capacity(2, 1, 4);
        img.push_pixel(&[
            s(1.0, [0.25, 0.0, 0.0, 0.5], 0),
            s(2.0, [0.0, 0.5, 0.0, 0.5], 1),
            s(3.0, [0.1, 0.1, 0.1, 1.0], SCALP),
        ]);
        img.push_pixel(&[s(1.0, [0.2, 0.0, 0.0, 0.4], 3), s(1.0, [0.0, 0.3, 0.0, 0.6], 4)]);
        let flat = img.flatten();
        assert_eq!(
            &flat[..4],
            &[0.25 + 0.5 * 0.0 + 0.25 * 0.1, 0.25 + 0.25 * 0.1, 0.025, 1.0]
        );
        assert_eq!(img.pixel(1).len(), 1, "coincident samples merged");
        let merged = img.rgba[img.pixel(1).start];
        assert!((merged[3] - (1.0 - 0.6 * 0.4)).abs() < 1e-6, "{merged:?}");
        assert_eq!(img.strand[img.pixel(1).start], 4, "the larger alpha's strand");
        // The merge sits between the two orders of "over".
        let (ab, ba): (f32, f32) = (0.2 + 0.6 * 0.0, 0.0 + 0.4 * 0.2);
        assert!(
            merged[0] <= ab.max(ba) + 1e-6 && merged[0] >= ab.min(ba) - 1e-6,
            "{merged:?}"
        );
    }

    #[test]
    fn rle_and_predictor_round_trip() {
        let unrle = |data: &[u8]| {
            let mut out = Vec::new();
            let mut i = 0;
            while i < data.len() {
                let c = data[i] as i8;
                if c < 0 {
                    out.extend_from_slice(&data[i + 1..i + 1 + (-c) as usize]);
                    i += 1 + (-c) as usize;
                } else {
                    out.extend(std::iter::repeat_n(data[i + 1], c as usize + 1));
                    i += 2;
                }
            }
            out
        };
        let raw: Vec<u8> = (0..1000u32)
            .map(|i| if i % 300 < 200 { 7 } else { (i * 31 % 251) as u8 })
            .collect();
        assert_eq!(unrle(&rle(&raw)), raw);
        let t = predict(&raw);
        // Undo: prefix sums, then interleave the halves.
        let mut u = t.clone();
        for i in 1..u.len() {
            u[i] = (u[i - 1] as i32 + u[i] as i32 - 128) as u8;
        }
        let half = raw.len().div_ceil(2);
        let back: Vec<u8> = (0..raw.len())
            .map(|i| if i % 2 == 0 { u[i / 2] } else { u[half + i / 2] })
            .collect();
        assert_eq!(back, raw);
    }

    #[test]
    fn non_finite_samples_are_refused() {
        let mut img = DeepImage::with_capacity(1, 1, 1);
        img.push_pixel(&[s(f32::NAN, [0.0; 4], 0)]);
        assert!(matches!(
            encode(&img, DeepCompression::Zips, &Metadata::default()),
            Err(ExrError::NotFinite { .. })
        ));
    }
}
