//! The simulation cache as a USD crate file (`.usdc`, crate version 0.8.0): simulated guide points per frame, the
//! curve shape, widths and frame rate in; the bytes of a layer Pixar's usd-core opens out (one Xform `/Groom` holding
//! the BasisCurves `/Groom/Guides`: uniform `type` and `wrap`, `curveVertexCounts`, vertex `widths`, and `points`
//! time-sampled, one sample per frame with the frame number as its time code). Beside the writer: the format's
//! integer coding and LZ4 chunking, which the reader (usdc_read.rs) shares.
//!
//! Written from the format as Pixar's pxr/usd/usd/crateFile.cpp, integerCoding.cpp and pxr/base/tf/fastCompression.cpp
//! (v24.08) define it: an 88-byte bootstrap (`PXR-USDC`, version, table-of-contents offset), the values (every frame's
//! `point3f[]` array 8-byte aligned and uncompressed, so a reader seeks to one frame and copies it), then the six
//! structural sections (TOKENS, STRINGS, FIELDS, FIELDSETS, PATHS, SPECS; compressed as 0.4.0 and later compress them)
//! and the table of contents.

use glam::Vec3;

/// One guide set's shape in a cache.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Shape {
    /// Guides.
    pub guides: usize,
    /// Points per guide.
    pub points_per_guide: usize,
}

/// The crate file's magic.
pub const MAGIC: &[u8; 8] = b"PXR-USDC";

/// The crate version written (Pixar's default for new files).
pub const VERSION: [u8; 3] = [0, 8, 0];

/// Bytes of the bootstrap header.
pub const BOOTSTRAP_BYTES: usize = 88;

/// ValueRep flags and payload (crateFile.h `ValueRep`).
pub const IS_ARRAY: u64 = 1 << 63;
/// The value lives in the payload.
pub const IS_INLINED: u64 = 1 << 62;
/// The array is compressed.
pub const IS_COMPRESSED: u64 = 1 << 61;
/// The payload's bits.
pub const PAYLOAD_MASK: u64 = (1 << 48) - 1;

/// Value types (crateDataTypes.h) comb writes or reads.
pub mod ty {
    /// `int`.
    pub const INT: u8 = 3;
    /// `float`.
    pub const FLOAT: u8 = 8;
    /// `double`.
    pub const DOUBLE: u8 = 9;
    /// `string` (inlined as a STRINGS index).
    pub const STRING: u8 = 10;
    /// `token` (inlined as a TOKENS index).
    pub const TOKEN: u8 = 11;
    /// `float3` and its roles (`point3f`).
    pub const VEC3F: u8 = 24;
    /// `vector<TfToken>` (primChildren, properties).
    pub const TOKEN_VECTOR: u8 = 41;
    /// SdfSpecifier.
    pub const SPECIFIER: u8 = 42;
    /// SdfVariability.
    pub const VARIABILITY: u8 = 44;
    /// Time samples.
    pub const TIME_SAMPLES: u8 = 46;
    /// `vector<double>` (the sample times).
    pub const DOUBLE_VECTOR: u8 = 48;
}

/// Spec types (SdfSpecType).
pub mod spec {
    /// An attribute.
    pub const ATTRIBUTE: u32 = 1;
    /// A prim.
    pub const PRIM: u32 = 6;
    /// The layer's pseudo-root.
    pub const PSEUDO_ROOT: u32 = 7;
}

/// A value rep: flags, type and payload.
pub fn rep(ty: u8, flags: u64, payload: u64) -> u64 {
    flags | (u64::from(ty) << 48) | (payload & PAYLOAD_MASK)
}

/// LZ4's largest input per chunk (LZ4_MAX_INPUT_SIZE).
pub const LZ4_MAX_INPUT: usize = 0x7E00_0000;

/// TfFastCompression: a chunk-count byte (0: one chunk) then LZ4 blocks (each but a lone one after its i32 size).
pub fn compress(input: &[u8]) -> Vec<u8> {
    if input.len() <= LZ4_MAX_INPUT {
        let mut out = vec![0u8];
        out.extend(lz4_flex::block::compress(input));
        return out;
    }
    let chunks: Vec<&[u8]> = input.chunks(LZ4_MAX_INPUT).collect();
    let mut out = vec![chunks.len() as u8];
    for c in chunks {
        let block = lz4_flex::block::compress(c);
        out.extend((block.len() as i32).to_le_bytes());
        out.extend(block);
    }
    out
}

/// TfFastCompression's inverse: at most `max` bytes out, or why not.
pub fn decompress(input: &[u8], max: usize) -> Result<Vec<u8>, String> {
    let (&chunks, mut rest) = input.split_first().ok_or("an empty compressed block")?;
    let mut out = vec![0u8; max];
    let bad = |e: lz4_flex::block::DecompressError| format!("corrupt LZ4 data ({e})");
    if chunks == 0 {
        let n = lz4_flex::block::decompress_into(rest, &mut out).map_err(bad)?;
        out.truncate(n);
        return Ok(out);
    }
    let mut at = 0;
    for _ in 0..chunks {
        let (len, tail) = rest.split_at_checked(4).ok_or("a truncated LZ4 chunk")?;
        let len = i32::from_le_bytes(len.try_into().unwrap_or_default());
        let len = usize::try_from(len).map_err(|_| "a negative LZ4 chunk size")?;
        let (block, tail) = tail.split_at_checked(len).ok_or("an LZ4 chunk past its section")?;
        let end = (at + LZ4_MAX_INPUT).min(max);
        at += lz4_flex::block::decompress_into(block, &mut out[at..end]).map_err(bad)?;
        rest = tail;
    }
    out.truncate(at);
    Ok(out)
}

/// The most bytes [`encode_ints`] makes of `count` integers (Pixar's working space for them).
pub fn encoded_ints_bound(count: usize) -> usize {
    if count == 0 {
        0
    } else {
        4 + (count * 2).div_ceil(8) + 4 * count
    }
}

/// Usd_IntegerCompression's encoding (before LZ4): the most common difference, 2-bit codes (common, i8, i16, i32)
/// and the differences that are not the common one.
pub fn encode_ints(values: &[i32]) -> Vec<u8> {
    if values.is_empty() {
        return Vec::new();
    }
    let diffs: Vec<i32> = values
        .iter()
        .scan(0i32, |prev, &v| {
            let d = v.wrapping_sub(*prev);
            *prev = v;
            Some(d)
        })
        .collect();
    let mut counts = std::collections::HashMap::<i32, usize>::new();
    let (mut common, mut best) = (0i32, 0usize);
    for &d in &diffs {
        let c = counts.entry(d).or_default();
        *c += 1;
        if *c > best || (*c == best && d > common) {
            (common, best) = (d, *c);
        }
    }
    let codes_len = (values.len() * 2).div_ceil(8);
    let mut codes = vec![0u8; codes_len];
    let mut ints = Vec::new();
    for (i, &d) in diffs.iter().enumerate() {
        let code: u8 = if d == common {
            0
        } else if let Ok(s) = i8::try_from(d) {
            ints.extend(s.to_le_bytes());
            1
        } else if let Ok(m) = i16::try_from(d) {
            ints.extend(m.to_le_bytes());
            2
        } else {
            ints.extend(d.to_le_bytes());
            3
        };
        codes[i / 4] |= code << (2 * (i % 4));
    }
    let mut out = common.to_le_bytes().to_vec();
    out.extend(codes);
    out.extend(ints);
    out
}

/// The inverse of [`encode_ints`]: `count` integers, or why not.
pub fn decode_ints(data: &[u8], count: usize) -> Result<Vec<i32>, String> {
    if count == 0 {
        return Ok(Vec::new());
    }
    let short = || "compressed integers past their data".to_string();
    let common = i32::from_le_bytes(data.get(..4).ok_or_else(short)?.try_into().unwrap_or_default());
    let codes_len = (count * 2).div_ceil(8);
    let codes = data.get(4..4 + codes_len).ok_or_else(short)?;
    let mut ints = &data[4 + codes_len..];
    let mut take = |n: usize| -> Result<&[u8], String> {
        let (head, tail) = ints.split_at_checked(n).ok_or_else(short)?;
        ints = tail;
        Ok(head)
    };
    let mut prev = 0i32;
    let mut out = Vec::with_capacity(count);
    for i in 0..count {
        let d = match (codes[i / 4] >> (2 * (i % 4))) & 3 {
            0 => common,
            1 => i32::from(take(1)?[0] as i8),
            2 => i32::from(i16::from_le_bytes(take(2)?.try_into().unwrap_or_default())),
            _ => i32::from_le_bytes(take(4)?.try_into().unwrap_or_default()),
        };
        prev = prev.wrapping_add(d);
        out.push(prev);
    }
    Ok(out)
}

/// Integers as a crate section holds them: u64 compressed size, then LZ4 of their encoding.
fn write_ints(out: &mut Vec<u8>, values: &[i32]) {
    let c = compress(&encode_ints(values));
    out.extend((c.len() as u64).to_le_bytes());
    out.extend(c);
}

/// The tokens of a layer, each once, in first-use order.
#[derive(Default)]
struct Tokens {
    list: Vec<String>,
}

impl Tokens {
    fn index(&mut self, t: &str) -> u32 {
        match self.list.iter().position(|s| s == t) {
            Some(i) => i as u32,
            None => {
                self.list.push(t.to_string());
                (self.list.len() - 1) as u32
            }
        }
    }
}

/// A spec's fields: (name, value rep).
type Fields<'a> = Vec<(&'a str, u64)>;

/// The value bytes written so far (after the bootstrap) and the helpers that append them.
struct Values {
    bytes: Vec<u8>,
}

impl Values {
    fn align8(&mut self) {
        self.bytes.resize(self.bytes.len().next_multiple_of(8), 0);
    }

    fn pos(&self) -> u64 {
        self.bytes.len() as u64
    }

    fn u64(&mut self, v: u64) {
        self.bytes.extend(v.to_le_bytes());
    }

    /// An uncompressed array: aligned, u64 count, elements.
    fn array(&mut self, ty: u8, count: usize, elements: impl IntoIterator<Item = [u8; 4]>) -> u64 {
        self.align8();
        let at = self.pos();
        self.u64(count as u64);
        for e in elements {
            self.bytes.extend(e);
        }
        rep(ty, IS_ARRAY, at)
    }

    fn token_vector(&mut self, tokens: &[u32]) -> u64 {
        let at = self.pos();
        self.u64(tokens.len() as u64);
        tokens.iter().for_each(|t| self.bytes.extend(t.to_le_bytes()));
        rep(ty::TOKEN_VECTOR, 0, at)
    }

    /// A double: inlined as a float when one holds it exactly, else out of line.
    fn double(&mut self, v: f64) -> u64 {
        if f64::from(v as f32) == v {
            return rep(ty::DOUBLE, IS_INLINED, u64::from((v as f32).to_bits()));
        }
        let at = self.pos();
        self.bytes.extend(v.to_le_bytes());
        rep(ty::DOUBLE, 0, at)
    }
}

/// Every point's width (its guide's diameter): `vertex` widths, which Blender 5.0.1's importer reads right, where it
/// reads `uniform` ones (one per curve) as one per point past the array's end (garbage radii, NaN at times).
pub fn vertex_widths(shape: Shape, radii: &[f32]) -> impl Iterator<Item = f32> + '_ {
    (0..shape.guides)
        .flat_map(move |g| std::iter::repeat_n(radii.get(g).copied().unwrap_or(0.001) * 2.0, shape.points_per_guide))
}

/// The crate bytes of frames `first..first + frames.len()` (`frames[i]`: the `guides x points_per_guide` points of
/// frame `first + i`), `widths` one radius per guide (written as diameters), `fps` the time codes per second.
pub fn encode(first: u32, frames: &[Vec<Vec3>], shape: Shape, widths: &[f32], fps: f32) -> Vec<u8> {
    let mut tokens = Tokens::default();
    // Token 0 names no property (a property path's element token is stored negated).
    tokens.index("");
    let mut strings: Vec<u32> = Vec::new();
    let mut v = Values {
        bytes: vec![0u8; BOOTSTRAP_BYTES],
    };
    // Values: each frame's points first (sample by sample, as Pixar lays time samples out), then the rest.
    let frame_reps: Vec<u64> = frames
        .iter()
        .map(|points| {
            v.array(
                ty::VEC3F,
                points.len(),
                points.iter().flat_map(|p| p.to_array().map(f32::to_le_bytes)),
            )
        })
        .collect();
    let counts = v.array(
        ty::INT,
        shape.guides,
        (0..shape.guides).map(|_| (shape.points_per_guide as i32).to_le_bytes()),
    );
    let widths = v.array(
        ty::FLOAT,
        shape.guides * shape.points_per_guide,
        vertex_widths(shape, widths).map(f32::to_le_bytes),
    );
    let times_at = v.pos();
    v.u64(frames.len() as u64);
    for i in 0..frames.len() {
        v.bytes.extend(f64::from(first + i as u32).to_le_bytes());
    }
    let times = rep(ty::DOUBLE_VECTOR, 0, times_at);
    // TimeSamples: a jump to the times' rep, the rep, a jump to the values, their count and reps.
    let samples_at = v.pos();
    v.u64(8);
    v.u64(times);
    v.u64(8);
    v.u64(frame_reps.len() as u64);
    frame_reps.iter().for_each(|&r| v.u64(r));
    let samples = rep(ty::TIME_SAMPLES, 0, samples_at);

    let last = first + frames.len().saturating_sub(1) as u32;
    let token = |tokens: &mut Tokens, t: &str| rep(ty::TOKEN, IS_INLINED, u64::from(tokens.index(t)));
    let uniform = rep(ty::VARIABILITY, IS_INLINED, 1);
    let def = rep(ty::SPECIFIER, IS_INLINED, 0);
    let groom = tokens.index("Groom");
    let guides = tokens.index("Guides");
    let props = ["curveVertexCounts", "points", "type", "widths", "wrap"].map(|p| tokens.index(p));
    let root_children = v.token_vector(&[groom]);
    let groom_children = v.token_vector(&[guides]);
    let guide_props = v.token_vector(&props);
    let doc = tokens.index("comb simulate: guides at every frame");
    strings.push(doc);
    let root_fields = vec![
        ("defaultPrim", token(&mut tokens, "Groom")),
        ("documentation", rep(ty::STRING, IS_INLINED, 0)),
        ("endTimeCode", v.double(f64::from(last))),
        ("framesPerSecond", v.double(f64::from(fps))),
        ("metersPerUnit", v.double(1.0)),
        ("startTimeCode", v.double(f64::from(first))),
        ("timeCodesPerSecond", v.double(f64::from(fps))),
        ("upAxis", token(&mut tokens, "Y")),
        ("primChildren", root_children),
    ];
    // Each spec (path index = its place here; the paths are listed with PATHS below): its type and fields.
    let specs_fields: Vec<(&str, u32, Fields)> = vec![
        ("/", spec::PSEUDO_ROOT, root_fields),
        (
            "/Groom",
            spec::PRIM,
            vec![
                ("specifier", def),
                ("typeName", token(&mut tokens, "Xform")),
                ("primChildren", groom_children),
            ],
        ),
        (
            "/Groom/Guides",
            spec::PRIM,
            vec![
                ("specifier", def),
                ("typeName", token(&mut tokens, "BasisCurves")),
                ("properties", guide_props),
            ],
        ),
        (
            "/Groom/Guides.curveVertexCounts",
            spec::ATTRIBUTE,
            vec![("typeName", token(&mut tokens, "int[]")), ("default", counts)],
        ),
        (
            "/Groom/Guides.points",
            spec::ATTRIBUTE,
            vec![("typeName", token(&mut tokens, "point3f[]")), ("timeSamples", samples)],
        ),
        (
            "/Groom/Guides.type",
            spec::ATTRIBUTE,
            vec![
                ("typeName", token(&mut tokens, "token")),
                ("variability", uniform),
                ("default", token(&mut tokens, "linear")),
            ],
        ),
        (
            "/Groom/Guides.widths",
            spec::ATTRIBUTE,
            vec![
                ("typeName", token(&mut tokens, "float[]")),
                ("interpolation", token(&mut tokens, "vertex")),
                ("default", widths),
            ],
        ),
        (
            "/Groom/Guides.wrap",
            spec::ATTRIBUTE,
            vec![
                ("typeName", token(&mut tokens, "token")),
                ("variability", uniform),
                ("default", token(&mut tokens, "nonperiodic")),
            ],
        ),
    ];
    let mut all_fields: Vec<(u32, u64)> = Vec::new();
    let mut fieldsets: Vec<i32> = Vec::new();
    let mut specs: Vec<(i32, i32, i32)> = Vec::new();
    for (i, (_, kind, list)) in specs_fields.into_iter().enumerate() {
        let set = fieldsets.len() as i32;
        for (name, r) in list {
            fieldsets.push(all_fields.len() as i32);
            all_fields.push((tokens.index(name), r));
        }
        fieldsets.push(-1); // ~0: the set's end
        specs.push((i as i32, set, kind as i32));
    }
    // PATHS: the tree depth first; "/", /Groom, /Groom/Guides, then its properties as siblings.
    let path_indexes: Vec<i32> = (0..8).collect();
    let element_tokens: Vec<i32> = [
        0,
        groom as i32,
        guides as i32,
        -(props[0] as i32),
        -(props[1] as i32),
        -(props[2] as i32),
        -(props[3] as i32),
        -(props[4] as i32),
    ]
    .to_vec();
    // -1: a child only; 0: a sibling only; -2: a leaf.
    let jumps = vec![-1, -1, -1, 0, 0, 0, 0, -2];

    let mut out = v.bytes;
    let mut toc: Vec<(&str, u64, u64)> = Vec::new();
    let mut section = |out: &mut Vec<u8>, name: &'static str, body: &dyn Fn(&mut Vec<u8>)| {
        let start = out.len() as u64;
        body(out);
        toc.push((name, start, out.len() as u64 - start));
    };
    section(&mut out, "TOKENS", &|o| {
        let mut chars = Vec::new();
        for t in &tokens.list {
            chars.extend(t.as_bytes());
            chars.push(0);
        }
        let c = compress(&chars);
        o.extend((tokens.list.len() as u64).to_le_bytes());
        o.extend((chars.len() as u64).to_le_bytes());
        o.extend((c.len() as u64).to_le_bytes());
        o.extend(c);
    });
    section(&mut out, "STRINGS", &|o| {
        o.extend((strings.len() as u64).to_le_bytes());
        strings.iter().for_each(|s| o.extend(s.to_le_bytes()));
    });
    section(&mut out, "FIELDS", &|o| {
        o.extend((all_fields.len() as u64).to_le_bytes());
        write_ints(o, &all_fields.iter().map(|f| f.0 as i32).collect::<Vec<_>>());
        let reps: Vec<u8> = all_fields.iter().flat_map(|f| f.1.to_le_bytes()).collect();
        let c = compress(&reps);
        o.extend((c.len() as u64).to_le_bytes());
        o.extend(c);
    });
    section(&mut out, "FIELDSETS", &|o| {
        o.extend((fieldsets.len() as u64).to_le_bytes());
        write_ints(o, &fieldsets);
    });
    section(&mut out, "PATHS", &|o| {
        o.extend((path_indexes.len() as u64).to_le_bytes());
        o.extend((path_indexes.len() as u64).to_le_bytes());
        write_ints(o, &path_indexes);
        write_ints(o, &element_tokens);
        write_ints(o, &jumps);
    });
    section(&mut out, "SPECS", &|o| {
        o.extend((specs.len() as u64).to_le_bytes());
        write_ints(o, &specs.iter().map(|s| s.0).collect::<Vec<_>>());
        write_ints(o, &specs.iter().map(|s| s.1).collect::<Vec<_>>());
        write_ints(o, &specs.iter().map(|s| s.2).collect::<Vec<_>>());
    });
    let toc_at = out.len() as u64;
    out.extend((toc.len() as u64).to_le_bytes());
    for (name, start, size) in &toc {
        let mut n = [0u8; 16];
        n[..name.len()].copy_from_slice(name.as_bytes());
        out.extend(n);
        out.extend(start.to_le_bytes());
        out.extend(size.to_le_bytes());
    }
    out[..8].copy_from_slice(MAGIC);
    out[8..11].copy_from_slice(&VERSION);
    out[16..24].copy_from_slice(&toc_at.to_le_bytes());
    out
}
