//! cyHair reader: a `.hair` file's bytes in, [`RawCurves`] (linear, Y-up, scene units) out; and the writer tests generate files with.
//!
//! The format is Cem Yuksel's (<http://www.cemyuksel.com/research/hairmodels/>): a
//! 128-byte little-endian header followed by up to five arrays, in this fixed order,
//! each present when its flag bit is set:
//!
//! | bytes  | header field                                        |
//! |--------|-----------------------------------------------------|
//! | 0-3    | `"HAIR"`                                            |
//! | 4-7    | u32 number of strands                               |
//! | 8-11   | u32 total number of points                          |
//! | 12-15  | u32 flags                                           |
//! | 16-19  | u32 default segments per strand                     |
//! | 20-23  | f32 default thickness (a diameter)                  |
//! | 24-27  | f32 default transparency                            |
//! | 28-39  | 3 × f32 default colour                              |
//! | 40-127 | file information (ASCII, ignored)                   |
//!
//! | flag | array (in file order)        | element           |
//! |------|------------------------------|-------------------|
//! | 1    | segments                     | u16 per strand    |
//! | 2    | points (required)            | 3 × f32 per point |
//! | 4    | thickness                    | f32 per point     |
//! | 8    | transparency                 | f32 per point     |
//! | 16   | colour                       | 3 × f32 per point |
//!
//! A strand of `s` segments has `s + 1` points; without the segments array every strand
//! has the header's default count. Other flag bits (some writers, e.g. vkhr's, set more)
//! are ignored. Bytes after the last array are ignored too.
//!
//! The reader treats its input as hostile: every count is checked against the file's
//! length (in u64, with checked arithmetic) before anything is allocated, so nothing
//! larger than the file implies is ever allocated, and no input panics. Every problem is a
//! [`GroomError::Curves`] naming the numbers that disagree.

use glam::Vec3;

use super::{Basis, RawCurves, Wrap};
use crate::groom::GroomError;

/// Size of the header.
const HEADER: usize = 128;
/// Flag: the segments array is present.
const HAS_SEGMENTS: u32 = 1;
/// Flag: the points array is present (required).
const HAS_POINTS: u32 = 2;
/// Flag: the thickness array is present.
const HAS_THICKNESS: u32 = 4;
/// Flag: the transparency array is present.
const HAS_TRANSPARENCY: u32 = 8;
/// Flag: the colour array is present.
const HAS_COLOR: u32 = 16;
/// Every flag bit this reader knows.
const KNOWN_FLAGS: u32 = HAS_SEGMENTS | HAS_POINTS | HAS_THICKNESS | HAS_TRANSPARENCY | HAS_COLOR;

/// Options of the reader.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Options {
    /// The file's up axis is +Z (cyHair models are Z-up): rotate to comb's Y-up with
    /// (x, y, z) -> (x, z, -y).
    pub z_up: bool,
    /// Multiply every point (and thickness) by this; must be finite and positive.
    pub scale: f32,
}

impl Default for Options {
    /// Z-up (as the public cyHair models are), scale 1.
    fn default() -> Self {
        Options { z_up: true, scale: 1.0 }
    }
}

/// Reads a cyHair file's bytes into linear, non-periodic curves in Y-up scene units.
///
/// `name` is the file's name for messages (and [`RawCurves::name`]). Per strand, the
/// result holds its point count, its points (rotated by [`Options::z_up`], scaled by
/// [`Options::scale`]), its root radius (half the root point's thickness, or of the
/// default thickness, times the scale: cyHair thickness is a diameter) and its root
/// point's colour (or the default colour). UVs, guide flags and groups stay empty.
/// Transparency is validated (finite) but not stored: comb has no per-strand opacity.
///
/// # Errors
///
/// [`GroomError::Curves`] when the file is not a cyHair file (short, wrong magic), has
/// no points array, holds no strands, has a strand of 0 segments (one point has no
/// direction), a point count that disagrees with the segments, arrays that run past its
/// end, a NaN or infinite point, thickness, transparency or colour, a negative
/// thickness, or when `opts.scale` is not finite and positive.
pub fn read(bytes: &[u8], name: &str, opts: &Options) -> crate::groom::Result<RawCurves> {
    let fail = |message: String| GroomError::Curves {
        path: name.to_string(),
        message,
    };

    if !(opts.scale.is_finite() && opts.scale > 0.0) {
        return Err(fail(format!("import scale {} must be a finite number > 0", opts.scale)));
    }
    let Some((header, _)) = bytes.split_first_chunk::<HEADER>() else {
        return Err(fail(format!(
            "not a cyHair file: the header needs {HEADER} bytes but the file is {} bytes",
            bytes.len()
        )));
    };
    if &header[0..4] != b"HAIR" {
        return Err(fail(format!(
            "not a cyHair file: it starts with {:?}, not \"HAIR\"",
            String::from_utf8_lossy(&header[0..4])
        )));
    }
    let u32_at = |o: usize| u32::from_le_bytes([header[o], header[o + 1], header[o + 2], header[o + 3]]);
    let f32_at = |o: usize| f32::from_bits(u32_at(o));
    let hairs = u32_at(4);
    let point_count = u32_at(8);
    let flags = u32_at(12);
    let default_segments = u32_at(16);
    let default_thickness = f32_at(20);
    let default_transparency = f32_at(24);
    let default_color = Vec3::new(f32_at(28), f32_at(32), f32_at(36));

    if flags & HAS_POINTS == 0 {
        return Err(fail(format!(
            "the flags ({flags:#x}) have no points array (bit 1): a cyHair file without points holds no hair"
        )));
    }
    if hairs == 0 {
        return Err(fail(format!(
            "header says 0 strands (and {point_count} points): the file holds no hair"
        )));
    }

    let len = bytes.len() as u64;
    let says = format!("header says {hairs} strands and {point_count} points");
    // Lays the arrays out one after another, each checked against the file's end.
    let mut offset = HEADER as u64;
    let mut array = |what: &str, present: bool, count: u32, size: u64| -> crate::groom::Result<&[u8]> {
        if !present {
            return Ok(&[]);
        }
        let need = u64::from(count) * size; // u32 × ≤ 12: cannot overflow u64.
        let end = offset.checked_add(need).filter(|&end| end <= len).ok_or_else(|| {
            fail(format!(
                "{says}: the {what} array needs {need} bytes at offset {offset} but the file is {len} bytes"
            ))
        })?;
        // Both ends are ≤ the slice's length, so they fit usize.
        let slice = &bytes[offset as usize..end as usize];
        offset = end;
        Ok(slice)
    };
    let segments = array("segments", flags & HAS_SEGMENTS != 0, hairs, 2)?;
    let points_bytes = array("points", true, point_count, 12)?;
    let thickness = array("thickness", flags & HAS_THICKNESS != 0, point_count, 4)?;
    let transparency = array("transparency", flags & HAS_TRANSPARENCY != 0, point_count, 4)?;
    let colors = array("colour", flags & HAS_COLOR != 0, point_count, 12)?;
    // Bytes past `offset` are trailing data: ignored.

    // Strand point counts. Every strand needs ≥ 2 points, and the points array fits the
    // file, so `hairs` ≤ len / 24 from here on: `counts` is no larger than the file implies.
    let counts: Vec<u32> = if flags & HAS_SEGMENTS != 0 {
        let segs = || segments.chunks_exact(2).map(|s| u16::from_le_bytes([s[0], s[1]]));
        let mut sum = 0u64;
        for (i, s) in segs().enumerate() {
            if s == 0 {
                return Err(fail(format!("strand {i} has 0 segments (1 point): a hair needs at least 1 segment (2 points) to have a direction")));
            }
            sum += u64::from(s) + 1;
        }
        if sum != u64::from(point_count) {
            return Err(fail(format!(
                "the segments array adds up to {sum} points ({hairs} strands, segments + 1 points each) but the header says {point_count} points"
            )));
        }
        segs().map(|s| u32::from(s) + 1).collect()
    } else {
        if default_segments == 0 {
            return Err(fail(format!(
                "no segments array and the default segment count is 0: every strand would have 1 point, and a hair needs at least 2 to have a direction ({says})"
            )));
        }
        let per = u64::from(default_segments) + 1;
        let sum = u64::from(hairs) * per;
        if sum != u64::from(point_count) {
            return Err(fail(format!(
                "no segments array: {hairs} strands of the default {default_segments} segments ({per} points each) make {sum} points but the header says {point_count} points"
            )));
        }
        // sum == point_count ≤ u32::MAX, so `per` fits u32.
        vec![per as u32; hairs as usize]
    };

    // Points.
    let scale = opts.scale;
    let mut finite = true;
    let points: Vec<Vec3> = points_bytes
        .chunks_exact(12)
        .map(|c| {
            let p = vec3_le(c);
            let p = if opts.z_up { Vec3::new(p.x, p.z, -p.y) } else { p } * scale;
            // A NaN or infinite input stays so when scaled; a finite one may overflow.
            finite &= p.is_finite();
            p
        })
        .collect();
    if !finite {
        let i = points.iter().position(|p| !p.is_finite()).unwrap_or(0);
        let strand = strand_of(&counts, i);
        let p = points_bytes.chunks_exact(12).nth(i).map_or(Vec3::ZERO, vec3_le);
        return Err(fail(if p.is_finite() {
            format!("point {i} (strand {strand}) overflows to infinity when scaled by {scale}: the import scale is too large for this file")
        } else {
            format!(
                "point {i} (strand {strand}) is ({}, {}, {}): points must be finite numbers",
                p.x, p.y, p.z
            )
        }));
    }

    // Thickness: per point, or the default; the root's, halved, is the strand's radius.
    let radius: Vec<f32> = if flags & HAS_THICKNESS != 0 {
        if let Some((i, v)) = f32s(thickness).enumerate().find(|(_, v)| !(v.is_finite() && *v >= 0.0)) {
            return Err(fail(format!(
                "thickness of point {i} (strand {}) is {v}: thickness must be a finite number >= 0",
                strand_of(&counts, i)
            )));
        }
        roots(&counts)
            .map(|r| f32_le(&thickness[r * 4..r * 4 + 4]) * 0.5 * scale)
            .collect()
    } else {
        if !(default_thickness.is_finite() && default_thickness >= 0.0) {
            return Err(fail(format!(
                "the default thickness is {default_thickness} and there is no thickness array: thickness must be a finite number >= 0"
            )));
        }
        vec![default_thickness * 0.5 * scale; counts.len()]
    };

    // Transparency: validated, not stored.
    if flags & HAS_TRANSPARENCY != 0 {
        if let Some((i, v)) = f32s(transparency).enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(fail(format!(
                "transparency of point {i} (strand {}) is {v}: transparency must be a finite number",
                strand_of(&counts, i)
            )));
        }
    } else if !default_transparency.is_finite() {
        return Err(fail(format!(
            "the default transparency is {default_transparency} and there is no transparency array: transparency must be a finite number"
        )));
    }

    // Colour: the root point's, or the default.
    let color: Vec<Vec3> = if flags & HAS_COLOR != 0 {
        if let Some((i, v)) = colors
            .chunks_exact(12)
            .map(vec3_le)
            .enumerate()
            .find(|(_, v)| !v.is_finite())
        {
            return Err(fail(format!(
                "colour of point {i} (strand {}) is ({}, {}, {}): colours must be finite numbers",
                strand_of(&counts, i),
                v.x,
                v.y,
                v.z
            )));
        }
        roots(&counts).map(|r| vec3_le(&colors[r * 12..r * 12 + 12])).collect()
    } else {
        if !default_color.is_finite() {
            return Err(fail(format!(
                "the default colour is ({}, {}, {}) and there is no colour array: colours must be finite numbers",
                default_color.x, default_color.y, default_color.z
            )));
        }
        vec![default_color; counts.len()]
    };

    let mut curves = RawCurves::new(name, Basis::Linear, Wrap::Nonperiodic);
    curves.counts = counts;
    curves.points = points;
    curves.radius = radius;
    curves.color = color;
    Ok(curves)
}

/// A little-endian f32 from the first 4 bytes of `b` (callers pass exactly 4).
fn f32_le(b: &[u8]) -> f32 {
    f32::from_le_bytes([b[0], b[1], b[2], b[3]])
}

/// The little-endian f32s of an array.
fn f32s(b: &[u8]) -> impl Iterator<Item = f32> + '_ {
    b.chunks_exact(4).map(f32_le)
}

/// Three little-endian f32s from the first 12 bytes of `c` (callers pass exactly 12,
/// from `chunks_exact`, so the bounds checks fold away).
fn vec3_le(c: &[u8]) -> Vec3 {
    Vec3::new(f32_le(&c[0..4]), f32_le(&c[4..8]), f32_le(&c[8..12]))
}

/// The index of each strand's root point.
fn roots(counts: &[u32]) -> impl Iterator<Item = usize> + '_ {
    counts.iter().scan(0usize, |next, &n| {
        let root = *next;
        *next += n as usize;
        Some(root)
    })
}

/// The strand holding point `point` (for messages only: a linear scan).
fn strand_of(counts: &[u32], point: usize) -> usize {
    let mut end = 0usize;
    for (s, &n) in counts.iter().enumerate() {
        end += n as usize;
        if point < end {
            return s;
        }
    }
    counts.len().saturating_sub(1)
}

/// A cyHair file's contents, for writing (tests, benchmarks: the public models may not
/// be redistributed, so tests generate their own).
///
/// [`encode`] writes it as given, consistent or not, so tests can also build broken files.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct HairFile {
    /// Segments of each strand (points = segments + 1); `None`: every strand has
    /// `default_segments`, and the array (flag bit 0) is not written.
    pub segments: Option<Vec<u16>>,
    /// Segments of every strand when `segments` is `None`.
    pub default_segments: u32,
    /// Every point, strand-major, root first, in the file's own axes and units.
    pub points: Vec<[f32; 3]>,
    /// Thickness (a diameter) of each point; `None`: `default_thickness`, no array.
    pub thickness: Option<Vec<f32>>,
    /// Thickness of every point when `thickness` is `None`.
    pub default_thickness: f32,
    /// Transparency of each point; `None`: `default_transparency`, no array.
    pub transparency: Option<Vec<f32>>,
    /// Transparency of every point when `transparency` is `None`.
    pub default_transparency: f32,
    /// Colour of each point; `None`: `default_color`, no array.
    pub color: Option<Vec<[f32; 3]>>,
    /// Colour of every point when `color` is `None`.
    pub default_color: [f32; 3],
    /// Flag bits beyond the five known ones, written as they are (known bits in it are
    /// replaced by what the arrays say).
    pub extra_flags: u32,
    /// The file information field: its first 88 bytes are written, the rest zero-padded.
    pub info: String,
}

/// Writes `file` as a cyHair file.
///
/// The strand count is `segments.len()`, or `points.len() / (default_segments + 1)`
/// without a segments array; the point count is `points.len()`. Nothing is checked: the
/// arrays are written as given, so inconsistent contents make an inconsistent file.
///
/// # Panics
///
/// When the strand or point count exceeds `u32::MAX` (the format's limit).
pub fn encode(file: &HairFile) -> Vec<u8> {
    let hairs = match &file.segments {
        Some(s) => s.len() as u64,
        None => file.points.len() as u64 / (u64::from(file.default_segments) + 1),
    };
    let hairs = u32::try_from(hairs).expect("cyHair: more than u32::MAX strands");
    let point_count = u32::try_from(file.points.len()).expect("cyHair: more than u32::MAX points");
    let mut flags = (file.extra_flags & !KNOWN_FLAGS) | HAS_POINTS;
    let mut size = HEADER + file.points.len() * 12;
    if let Some(s) = &file.segments {
        flags |= HAS_SEGMENTS;
        size += s.len() * 2;
    }
    if let Some(t) = &file.thickness {
        flags |= HAS_THICKNESS;
        size += t.len() * 4;
    }
    if let Some(t) = &file.transparency {
        flags |= HAS_TRANSPARENCY;
        size += t.len() * 4;
    }
    if let Some(c) = &file.color {
        flags |= HAS_COLOR;
        size += c.len() * 12;
    }

    let mut out = Vec::with_capacity(size);
    out.extend_from_slice(b"HAIR");
    for v in [hairs, point_count, flags, file.default_segments] {
        out.extend_from_slice(&v.to_le_bytes());
    }
    let [r, g, b] = file.default_color;
    for v in [file.default_thickness, file.default_transparency, r, g, b] {
        out.extend_from_slice(&v.to_le_bytes());
    }
    let info = file.info.as_bytes();
    let info = &info[..info.len().min(HEADER - 40)];
    out.extend_from_slice(info);
    out.resize(HEADER, 0);

    if let Some(s) = &file.segments {
        s.iter().for_each(|v| out.extend_from_slice(&v.to_le_bytes()));
    }
    file.points
        .iter()
        .flatten()
        .for_each(|v| out.extend_from_slice(&v.to_le_bytes()));
    if let Some(t) = &file.thickness {
        t.iter().for_each(|v| out.extend_from_slice(&v.to_le_bytes()));
    }
    if let Some(t) = &file.transparency {
        t.iter().for_each(|v| out.extend_from_slice(&v.to_le_bytes()));
    }
    if let Some(c) = &file.color {
        c.iter().flatten().for_each(|v| out.extend_from_slice(&v.to_le_bytes()));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    const PLAIN: Options = Options {
        z_up: false,
        scale: 1.0,
    };

    /// `strands` strands of 2 + (i % 4) segments each (or `uniform` segments each when
    /// `variable` is off), with every optional array.
    fn sample(strands: usize, variable: bool, uniform: u16) -> HairFile {
        let segs: Vec<u16> = (0..strands)
            .map(|i| if variable { 2 + (i % 4) as u16 } else { uniform })
            .collect();
        let mut points = vec![];
        let mut thickness = vec![];
        let mut transparency = vec![];
        let mut color = vec![];
        for (i, &s) in segs.iter().enumerate() {
            for j in 0..=s {
                let (i, j) = (i as f32, f32::from(j));
                points.push([i, j * 0.5, -i - j]);
                thickness.push(0.1 + 0.01 * i + 0.001 * j);
                transparency.push(0.5 * j / f32::from(s));
                color.push([i / 10.0, j / 10.0, 0.25]);
            }
        }
        HairFile {
            segments: variable.then_some(segs),
            default_segments: u32::from(uniform),
            points,
            thickness: Some(thickness),
            default_thickness: 0.2,
            transparency: Some(transparency),
            default_transparency: 0.0,
            color: Some(color),
            default_color: [0.3, 0.2, 0.1],
            extra_flags: 0,
            info: "comb test".into(),
        }
    }

    fn message(r: crate::groom::Result<RawCurves>) -> String {
        match r {
            Err(GroomError::Curves { path, message }) => {
                assert_eq!(path, "t.hair");
                message
            }
            Err(e) => panic!("wrong error: {e}"),
            Ok(c) => panic!("read {} strands, expected an error", c.count()),
        }
    }

    /// Checks `c` against `f`, read with `PLAIN` options (or `scale`).
    fn check(f: &HairFile, c: &RawCurves, scale: f32) {
        assert_eq!(c.basis, Basis::Linear);
        assert_eq!(c.wrap, Wrap::Nonperiodic);
        let counts: Vec<u32> = match &f.segments {
            Some(s) => s.iter().map(|&s| u32::from(s) + 1).collect(),
            None => vec![f.default_segments + 1; f.points.len() / (f.default_segments as usize + 1)],
        };
        assert_eq!(c.counts, counts);
        let points: Vec<Vec3> = f.points.iter().map(|&p| Vec3::from(p) * scale).collect();
        assert_eq!(c.points, points);
        let roots: Vec<usize> = roots(&counts).collect();
        let radius: Vec<f32> = match &f.thickness {
            Some(t) => roots.iter().map(|&r| t[r] * 0.5 * scale).collect(),
            None => vec![f.default_thickness * 0.5 * scale; counts.len()],
        };
        assert_eq!(c.radius, radius);
        let color: Vec<Vec3> = match &f.color {
            Some(col) => roots.iter().map(|&r| Vec3::from(col[r])).collect(),
            None => vec![Vec3::from(f.default_color); counts.len()],
        };
        assert_eq!(c.color, color);
        assert!(c.uv.is_empty() && c.guide.is_empty() && c.group.is_empty());
        assert_eq!(c.name, "t.hair");
    }

    #[test]
    fn round_trip_with_and_without_each_optional_array() {
        for mask in 0..16u32 {
            let mut f = sample(7, mask & 1 != 0, 3);
            if mask & 2 == 0 {
                f.thickness = None;
            }
            if mask & 4 == 0 {
                f.transparency = None;
            }
            if mask & 8 == 0 {
                f.color = None;
            }
            let bytes = encode(&f);
            let flags = u32::from_le_bytes(bytes[12..16].try_into().unwrap());
            assert_eq!(flags, HAS_POINTS | (mask & 1) | ((mask & 14) << 1), "mask {mask}");
            let c = read(&bytes, "t.hair", &PLAIN).unwrap_or_else(|e| panic!("mask {mask}: {e}"));
            check(&f, &c, 1.0);
            let c = read(
                &bytes,
                "t.hair",
                &Options {
                    z_up: false,
                    scale: 2.5,
                },
            )
            .unwrap();
            check(&f, &c, 2.5);
        }
    }

    #[test]
    fn default_segments_path() {
        let f = sample(5, false, 4);
        assert!(f.segments.is_none());
        let c = read(&encode(&f), "t.hair", &PLAIN).unwrap();
        assert_eq!(c.counts, vec![5; 5]);
        check(&f, &c, 1.0);
    }

    #[test]
    fn default_segments_zero_is_an_error() {
        let mut f = sample(3, false, 1);
        f.default_segments = 0;
        f.points.truncate(3);
        let m = message(read(&encode(&f), "t.hair", &PLAIN));
        assert!(m.contains("default segment count is 0"), "{m}");
    }

    #[test]
    fn default_segments_disagreeing_with_points_is_an_error() {
        let mut f = sample(3, false, 2);
        f.points.push([0.0; 3]); // 10 points: 3 strands of 3 and one spare.
        (f.thickness, f.transparency, f.color) = (None, None, None);
        let bytes = encode(&f);
        let m = message(read(&bytes, "t.hair", &PLAIN));
        assert!(
            m.contains("make 9 points") && m.contains("header says 10 points"),
            "{m}"
        );
    }

    #[test]
    fn z_up_rotates_to_y_up() {
        let f = HairFile {
            default_segments: 1,
            points: vec![[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]],
            default_thickness: 0.5,
            ..Default::default()
        };
        let c = read(&encode(&f), "t.hair", &Options { z_up: true, scale: 2.0 }).unwrap();
        assert_eq!(c.points, vec![Vec3::new(2.0, 6.0, -4.0), Vec3::new(8.0, 12.0, -10.0)]);
        assert_eq!(c.radius, vec![0.5]);
        // +Z up in the file is +Y up in comb.
        let f = HairFile {
            default_segments: 1,
            points: vec![[0.0; 3], [0.0, 0.0, 1.0]],
            ..Default::default()
        };
        let c = read(&encode(&f), "t.hair", &Options::default()).unwrap();
        assert_eq!(c.points[1], Vec3::Y);
    }

    #[test]
    fn unknown_flag_bits_are_ignored() {
        let f = sample(6, true, 0);
        let plain = read(&encode(&f), "t.hair", &PLAIN).unwrap();
        let extra = HairFile {
            extra_flags: 0xFFFF_FFE0 | 0b1_0101,
            ..f.clone()
        };
        let bytes = encode(&extra);
        assert_eq!(
            u32::from_le_bytes(bytes[12..16].try_into().unwrap()) & !KNOWN_FLAGS,
            0xFFFF_FFE0
        );
        assert_eq!(read(&bytes, "t.hair", &PLAIN).unwrap(), plain);
    }

    #[test]
    fn trailing_bytes_are_ignored() {
        let f = sample(4, true, 0);
        let mut bytes = encode(&f);
        let plain = read(&bytes, "t.hair", &PLAIN).unwrap();
        bytes.extend_from_slice(&[0xAB; 37]);
        assert_eq!(read(&bytes, "t.hair", &PLAIN).unwrap(), plain);
    }

    #[test]
    fn truncation_at_every_cut_is_an_error() {
        for variable in [true, false] {
            let bytes = encode(&sample(5, variable, 3));
            assert!(read(&bytes, "t.hair", &PLAIN).is_ok());
            for cut in 0..bytes.len() {
                let m = message(read(&bytes[..cut], "t.hair", &PLAIN));
                assert!(m.contains(&format!("{cut} bytes")), "cut {cut}: {m}");
            }
        }
        let bytes = encode(&sample(100, true, 0));
        let m = message(read(&bytes[..400], "t.hair", &PLAIN));
        assert_eq!(m, "header says 100 strands and 450 points: the points array needs 5400 bytes at offset 328 but the file is 400 bytes");
    }

    #[test]
    fn huge_counts_in_a_tiny_file_fail_fast() {
        let start = std::time::Instant::now();
        for flags in [0x1F, 0x1E, 0x03, 0x02, 0xFFFF_FFFF] {
            for default_segments in [0, 1, 65535, u32::MAX] {
                let mut bytes = encode(&HairFile {
                    default_segments: 1,
                    points: vec![[0.0; 3]; 2],
                    ..Default::default()
                });
                bytes[4..8].copy_from_slice(&u32::MAX.to_le_bytes());
                bytes[8..12].copy_from_slice(&u32::MAX.to_le_bytes());
                bytes[12..16].copy_from_slice(&u32::to_le_bytes(flags));
                bytes[16..20].copy_from_slice(&default_segments.to_le_bytes());
                let m = message(read(&bytes, "t.hair", &PLAIN));
                assert!(
                    m.contains("4294967295 strands and 4294967295 points") && m.contains("but the file is 152 bytes"),
                    "{m}"
                );
            }
        }
        // Segments that add up past u32 but fit the file: an error naming both counts.
        let f = HairFile {
            segments: Some(vec![65535; 70_000]),
            points: vec![[0.0; 3]; 4],
            ..Default::default()
        };
        let m = message(read(&encode(&f), "t.hair", &PLAIN));
        assert!(
            m.contains("adds up to 4587520000 points") && m.contains("header says 4 points"),
            "{m}"
        );
        assert!(start.elapsed().as_secs_f32() < 1.0);
    }

    #[test]
    fn point_count_disagreeing_with_segments_names_both() {
        let mut f = sample(3, true, 0); // 3 + 4 + 5 = 12 points.
        f.points.push([0.0; 3]);
        f.thickness = None;
        f.transparency = None;
        f.color = None;
        let m = message(read(&encode(&f), "t.hair", &PLAIN));
        assert!(
            m.contains("adds up to 12 points") && m.contains("header says 13 points"),
            "{m}"
        );
    }

    #[test]
    fn nan_point_names_point_and_strand() {
        let mut f = sample(3, true, 0); // strands of 3, 4, 5 points.
        f.points[8][1] = f32::NAN;
        let m = message(read(&encode(&f), "t.hair", &PLAIN));
        assert!(m.contains("point 8 (strand 2)") && m.contains("NaN"), "{m}");
        let mut f = sample(3, true, 0);
        f.points[0][2] = f32::INFINITY;
        let m = message(read(&encode(&f), "t.hair", &PLAIN));
        assert!(m.contains("point 0 (strand 0)") && m.contains("inf"), "{m}");
    }

    #[test]
    fn scale_overflow_is_an_error() {
        let f = HairFile {
            default_segments: 1,
            points: vec![[0.0; 3], [3e38, 0.0, 0.0]],
            ..Default::default()
        };
        let m = message(read(
            &encode(&f),
            "t.hair",
            &Options {
                z_up: false,
                scale: 10.0,
            },
        ));
        assert!(m.contains("point 1 (strand 0)"), "{m}");
        for scale in [0.0, -1.0, f32::NAN, f32::INFINITY] {
            let m = message(read(&encode(&f), "t.hair", &Options { z_up: false, scale }));
            assert!(m.contains("scale"), "{m}");
        }
    }

    #[test]
    fn bad_attributes_are_errors() {
        let mut f = sample(3, true, 0);
        f.thickness.as_mut().unwrap()[4] = -0.1;
        let m = message(read(&encode(&f), "t.hair", &PLAIN));
        assert!(m.contains("thickness of point 4 (strand 1) is -0.1"), "{m}");
        let mut f = sample(3, true, 0);
        f.thickness.as_mut().unwrap()[11] = f32::NAN;
        let m = message(read(&encode(&f), "t.hair", &PLAIN));
        assert!(m.contains("thickness of point 11 (strand 2)"), "{m}");
        let mut f = sample(3, true, 0);
        f.transparency.as_mut().unwrap()[2] = f32::NEG_INFINITY;
        let m = message(read(&encode(&f), "t.hair", &PLAIN));
        assert!(m.contains("transparency of point 2 (strand 0)"), "{m}");
        let mut f = sample(3, true, 0);
        f.color.as_mut().unwrap()[3][0] = f32::NAN;
        let m = message(read(&encode(&f), "t.hair", &PLAIN));
        assert!(m.contains("colour of point 3 (strand 1)"), "{m}");

        let mut f = sample(3, true, 0);
        f.thickness = None;
        f.default_thickness = -1.0;
        assert!(message(read(&encode(&f), "t.hair", &PLAIN)).contains("default thickness is -1"));
        f.default_thickness = 1.0;
        f.transparency = None;
        f.default_transparency = f32::NAN;
        assert!(message(read(&encode(&f), "t.hair", &PLAIN)).contains("default transparency"));
        f.default_transparency = 0.0;
        f.color = None;
        f.default_color = [0.0, f32::INFINITY, 0.0];
        assert!(message(read(&encode(&f), "t.hair", &PLAIN)).contains("default colour"));
        // Unused defaults are not checked.
        let mut f = sample(3, true, 0);
        f.default_thickness = f32::NAN;
        f.default_transparency = f32::NAN;
        f.default_color = [f32::NAN; 3];
        assert!(read(&encode(&f), "t.hair", &PLAIN).is_ok());
    }

    #[test]
    fn zero_strands_is_an_error() {
        let f = HairFile {
            segments: Some(vec![]),
            ..Default::default()
        };
        let m = message(read(&encode(&f), "t.hair", &PLAIN));
        assert!(m.contains("0 strands"), "{m}");
        let f = HairFile {
            default_segments: 3,
            ..Default::default()
        };
        assert!(message(read(&encode(&f), "t.hair", &PLAIN)).contains("0 strands"));
    }

    #[test]
    fn zero_segment_strand_names_it() {
        let mut f = sample(4, true, 0);
        f.segments.as_mut().unwrap()[2] = 0;
        let m = message(read(&encode(&f), "t.hair", &PLAIN));
        assert!(m.contains("strand 2 has 0 segments"), "{m}");
    }

    #[test]
    fn missing_points_flag_is_an_error() {
        let mut bytes = encode(&sample(3, true, 0));
        let flags = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) & !HAS_POINTS;
        bytes[12..16].copy_from_slice(&flags.to_le_bytes());
        let m = message(read(&bytes, "t.hair", &PLAIN));
        assert!(m.contains("no points array"), "{m}");
    }

    #[test]
    fn wrong_magic_is_an_error() {
        let mut bytes = encode(&sample(3, true, 0));
        bytes[0] = b'X';
        assert!(message(read(&bytes, "t.hair", &PLAIN)).contains("not a cyHair file"));
    }

    #[test]
    fn info_is_truncated_to_its_field() {
        let f = HairFile {
            info: "x".repeat(500),
            ..sample(2, true, 0)
        };
        let bytes = encode(&f);
        assert_eq!(&bytes[40..128], "x".repeat(88).as_bytes());
        assert_eq!(&bytes[128..132], &[2, 0, 3, 0]);
        assert!(read(&bytes, "t.hair", &PLAIN).is_ok());
    }

    #[test]
    fn mutated_files_never_panic() {
        let good = encode(&sample(6, true, 0));
        let mut state = 0x2545_F491_4F6C_DD1Du64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        for _ in 0..3000 {
            let mut bytes = good.clone();
            for _ in 0..1 + next() % 4 {
                let i = (next() % bytes.len() as u64) as usize;
                bytes[i] = next() as u8;
            }
            if next() % 4 == 0 {
                bytes.truncate((next() % bytes.len() as u64) as usize);
            }
            let _ = read(&bytes, "t.hair", &Options::default());
        }
    }

    /// `cargo test --release --lib cyhair_speed -- --ignored --nocapture`
    #[test]
    #[ignore = "timing: run in release"]
    fn cyhair_speed() {
        let strands = 100_000;
        let segs = 19u16;
        let n = strands * (usize::from(segs) + 1);
        let f = HairFile {
            segments: Some(vec![segs; strands]),
            points: (0..n).map(|i| [i as f32, 1.0, 2.0]).collect(),
            thickness: Some(vec![0.1; n]),
            transparency: Some(vec![0.0; n]),
            color: Some(vec![[0.5; 3]; n]),
            ..Default::default()
        };
        let t = std::time::Instant::now();
        let bytes = encode(&f);
        let encode_s = t.elapsed().as_secs_f64();
        let t = std::time::Instant::now();
        let c = read(&bytes, "t.hair", &Options::default()).unwrap();
        let read_s = t.elapsed().as_secs_f64();
        assert_eq!(c.points.len(), n);
        println!(
            "{} MB: encode {encode_s:.3} s, read {read_s:.3} s",
            bytes.len() / 1_000_000
        );
        assert!(read_s < 0.3);
    }
}
