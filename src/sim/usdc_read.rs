//! Reading a simulation cache in USD's crate format: an open `.usdc` file in; its one BasisCurves prim's
//! `curveVertexCounts` and the file offset of every `points` time sample out (the structural sections and the sample
//! table only), then one sample's points read by seeking to it, never the other frames.
//!
//! Written from Pixar's crateFile.cpp (see usdc.rs) for what comb needs: crate versions 0.4.0 to 0.11.0 (compressed
//! structural sections), `point3f[]` samples stored uncompressed (as every crate writer stores float3 arrays),
//! `int[]` counts plain or integer-compressed, so a USDA cache converted by `usdcat` reads too. Hostile-safe: every
//! count is checked against the bytes that must hold it and every offset against the file's end before anything is
//! allocated or read; a truncated file, an offset past the end, a corrupt compressed block or a layout comb does not
//! read is an error naming what, never a panic.

use super::usdc::{self, spec, ty, IS_ARRAY, IS_COMPRESSED, IS_INLINED, PAYLOAD_MASK};
use glam::Vec3;
use std::fs::File;
use std::os::unix::fs::FileExt;

/// Most bytes of one structural section (tokens, fields, paths, ...) read into memory: 256 MiB.
const MAX_SECTION_BYTES: u64 = 256 << 20;

/// Most time samples one attribute may hold.
const MAX_SAMPLES: u64 = 10_000_000;

/// Most items (tokens, fields, paths, specs) one section may claim.
const MAX_ITEMS: u64 = 4 << 20;

/// Most sections a table of contents may list.
const MAX_SECTIONS: u64 = 64;

/// What the cache's structure says.
#[derive(Clone, Debug)]
pub struct Samples {
    /// Every `points` sample: its time and value rep, ascending in time.
    pub samples: Vec<(f64, u64)>,
    /// The prim's `curveVertexCounts`.
    pub curve_vertex_counts: Vec<i32>,
    /// The prim's path.
    pub prim: String,
    /// Arrays store a u64 count (0.7.0 and later), else a u32 one.
    wide_counts: bool,
    file_len: u64,
}

/// Bytes `at..at + len` of `file` (`file_len` long), or why not.
fn read_at(file: &File, file_len: u64, at: u64, len: u64, what: &str) -> Result<Vec<u8>, String> {
    let end = at.checked_add(len).filter(|&e| e <= file_len).ok_or_else(|| {
        format!("{what} at byte {at} ({len} bytes) runs past the file's end ({file_len} bytes): truncated or corrupt")
    })?;
    let mut buf = vec![0u8; (end - at) as usize];
    file.read_exact_at(&mut buf, at).map_err(|e| format!("{what}: {e}"))?;
    Ok(buf)
}

fn u64_at(file: &File, file_len: u64, at: u64, what: &str) -> Result<u64, String> {
    let b = read_at(file, file_len, at, 8, what)?;
    Ok(u64::from_le_bytes(b.try_into().unwrap_or_default()))
}

/// A bounded reader over one section's bytes.
struct Cursor<'a> {
    bytes: &'a [u8],
    what: &'static str,
}

impl<'a> Cursor<'a> {
    fn take(&mut self, n: u64) -> Result<&'a [u8], String> {
        let n = usize::try_from(n).map_err(|_| format!("{}: a size past memory", self.what))?;
        let (head, tail) = self
            .bytes
            .split_at_checked(n)
            .ok_or_else(|| format!("the {} section ends early (truncated or corrupt)", self.what))?;
        self.bytes = tail;
        Ok(head)
    }

    fn u64(&mut self) -> Result<u64, String> {
        Ok(u64::from_le_bytes(self.take(8)?.try_into().unwrap_or_default()))
    }

    /// A count of items the rest of the section must hold (compressed: at most LZ4's 255:1 of 2-bit codes).
    fn count(&mut self) -> Result<usize, String> {
        let n = self.u64()?;
        let bound = (self.bytes.len() as u64)
            .saturating_mul(1024)
            .saturating_add(64)
            .min(MAX_ITEMS);
        if n > bound {
            return Err(format!(
                "the {} section claims {n} items, more than its bytes hold",
                self.what
            ));
        }
        Ok(n as usize)
    }

    /// `count` compressed integers (u64 size, LZ4 of their coding).
    fn ints(&mut self, count: usize) -> Result<Vec<i32>, String> {
        let size = self.u64()?;
        let data = self.take(size)?;
        let coded = usdc::decompress(data, usdc::encoded_ints_bound(count))
            .map_err(|m| format!("the {} section: {m}", self.what))?;
        usdc::decode_ints(&coded, count).map_err(|m| format!("the {} section: {m}", self.what))
    }
}

/// Token `i`, or why not.
fn token_at(tokens: &[String], i: i64) -> Result<&str, String> {
    usize::try_from(i)
        .ok()
        .and_then(|i| tokens.get(i))
        .map(String::as_str)
        .ok_or_else(|| format!("token {i} of {}", tokens.len()))
}

/// One spec: its path, type and fields (name, rep).
struct Spec {
    path: String,
    kind: u32,
    fields: Vec<(String, u64)>,
}

impl Spec {
    fn field(&self, name: &str) -> Option<u64> {
        self.fields.iter().find(|f| f.0 == name).map(|f| f.1)
    }
}

/// Read the structure of the crate file `file` (`file_len` bytes): the points samples of its one BasisCurves prim.
pub fn open(file: &File, file_len: u64) -> Result<Samples, String> {
    let boot = read_at(file, file_len, 0, usdc::BOOTSTRAP_BYTES as u64, "the bootstrap header")?;
    if &boot[..8] != usdc::MAGIC {
        return Err("not a USD crate file (no PXR-USDC header)".into());
    }
    let (major, minor) = (boot[8], boot[9]);
    if major != 0 || !(4..=11).contains(&minor) {
        return Err(format!(
            "crate version {major}.{minor}.{}: comb reads 0.4.0 to 0.11.0",
            boot[10]
        ));
    }
    let toc_at = u64::from_le_bytes(boot[16..24].try_into().unwrap_or_default());
    let n = u64_at(file, file_len, toc_at, "the table of contents")?;
    if n > MAX_SECTIONS {
        return Err(format!("a table of contents of {n} sections"));
    }
    let toc = read_at(file, file_len, toc_at + 8, n * 32, "the table of contents")?;
    let section = |name: &'static str| -> Result<Vec<u8>, String> {
        let entry = toc
            .chunks_exact(32)
            .find(|e| e[..16].split(|&c| c == 0).next() == Some(name.as_bytes()))
            .ok_or_else(|| format!("no {name} section"))?;
        let start = u64::from_le_bytes(entry[16..24].try_into().unwrap_or_default());
        let size = u64::from_le_bytes(entry[24..32].try_into().unwrap_or_default());
        if size > MAX_SECTION_BYTES {
            return Err(format!("a {name} section of {size} bytes"));
        }
        read_at(file, file_len, start, size, name)
    };

    let bytes = section("TOKENS")?;
    let mut c = Cursor {
        bytes: &bytes,
        what: "TOKENS",
    };
    let count = c.count()?;
    let size = c.u64()?;
    let packed = c.u64()?;
    if size > packed.saturating_mul(255).saturating_add(16) {
        return Err(format!("tokens of {size} bytes packed in {packed}"));
    }
    let chars = usdc::decompress(c.take(packed)?, size as usize).map_err(|m| format!("the TOKENS section: {m}"))?;
    let tokens: Vec<String> = chars
        .split(|&b| b == 0)
        .take(count)
        .map(|t| String::from_utf8_lossy(t).into_owned())
        .collect();
    if tokens.len() != count || chars.last() != Some(&0) {
        return Err(format!("the TOKENS section holds fewer than its {count} tokens"));
    }
    let token = |i: i64| token_at(&tokens, i);

    let bytes = section("FIELDS")?;
    let mut c = Cursor {
        bytes: &bytes,
        what: "FIELDS",
    };
    let count = c.count()?;
    let names = c.ints(count)?;
    let size = c.u64()?;
    let reps = usdc::decompress(c.take(size)?, count * 8).map_err(|m| format!("the FIELDS section: {m}"))?;
    if reps.len() != count * 8 {
        return Err(format!("the FIELDS section holds fewer than its {count} values"));
    }
    let fields: Vec<(String, u64)> = names
        .iter()
        .zip(reps.chunks_exact(8))
        .map(|(&t, r)| {
            Ok((
                token(i64::from(t as u32))?.to_string(),
                u64::from_le_bytes(r.try_into().unwrap_or_default()),
            ))
        })
        .collect::<Result<_, String>>()?;

    let bytes = section("FIELDSETS")?;
    let mut c = Cursor {
        bytes: &bytes,
        what: "FIELDSETS",
    };
    let count = c.count()?;
    let fieldsets = c.ints(count)?;

    let bytes = section("PATHS")?;
    let mut c = Cursor {
        bytes: &bytes,
        what: "PATHS",
    };
    let path_count = c.count()?;
    let encoded = c.count()?;
    if encoded > path_count {
        return Err(format!("the PATHS section encodes {encoded} of {path_count} paths"));
    }
    let indexes = c.ints(encoded)?;
    let elements = c.ints(encoded)?;
    let jumps = c.ints(encoded)?;
    let mut paths: Vec<Option<String>> = vec![None; path_count];
    // Depth first as Pixar's _BuildDecompressedPathsImpl, with an explicit stack: (entry, parent path).
    let mut stack: Vec<(usize, Option<String>)> = if encoded > 0 { vec![(0, None)] } else { Vec::new() };
    let mut visited = 0usize;
    while let Some((mut i, mut parent)) = stack.pop() {
        loop {
            visited += 1;
            if i >= encoded || visited > encoded {
                return Err("a corrupt PATHS tree (an entry past its end or visited twice)".into());
            }
            let path = match &parent {
                None => "/".to_string(),
                Some(p) => {
                    let e = elements[i];
                    let name = token(i64::from(e).abs())?;
                    if e < 0 {
                        format!("{p}.{name}")
                    } else if p == "/" {
                        format!("/{name}")
                    } else {
                        format!("{p}/{name}")
                    }
                }
            };
            let slot = paths
                .get_mut(indexes[i] as u32 as usize)
                .ok_or_else(|| format!("path index {} of {path_count}", indexes[i] as u32))?;
            *slot = Some(path.clone());
            let jump = jumps[i];
            let (child, sibling) = (jump > 0 || jump == -1, jump >= 0);
            if child && sibling {
                stack.push((i + jump as usize, parent.clone()));
            }
            if child {
                parent = Some(path);
                i += 1;
            } else if sibling {
                i += 1;
            } else {
                break;
            }
        }
    }

    let bytes = section("SPECS")?;
    let mut c = Cursor {
        bytes: &bytes,
        what: "SPECS",
    };
    let count = c.count()?;
    let spec_paths = c.ints(count)?;
    let spec_sets = c.ints(count)?;
    let spec_kinds = c.ints(count)?;
    let mut specs = Vec::with_capacity(count);
    for k in 0..count {
        let path = paths
            .get(spec_paths[k] as u32 as usize)
            .and_then(|p| p.clone())
            .ok_or_else(|| format!("spec {k} names path {} of {path_count}", spec_paths[k] as u32))?;
        let mut list = Vec::new();
        let mut at = spec_sets[k] as u32 as usize;
        loop {
            let f = *fieldsets
                .get(at)
                .ok_or_else(|| format!("spec {path}: its field set runs past the FIELDSETS section"))?;
            if f == -1 {
                break;
            }
            list.push(
                fields
                    .get(f as u32 as usize)
                    .cloned()
                    .ok_or_else(|| format!("spec {path}: field {} of {}", f as u32, fields.len()))?,
            );
            at += 1;
        }
        specs.push(Spec {
            path,
            kind: spec_kinds[k] as u32,
            fields: list,
        });
    }

    // The one BasisCurves prim with time-sampled points.
    let token_value = |r: u64| (r >> 48) as u8 == ty::TOKEN && r & IS_INLINED != 0;
    let curves: Vec<&Spec> = specs
        .iter()
        .filter(|s| {
            s.kind == spec::PRIM
                && s.field("typeName")
                    .is_some_and(|r| token_value(r) && token(i64::from(r as u32)).ok() == Some("BasisCurves"))
        })
        .collect();
    let prim = match curves[..] {
        [one] => one.path.clone(),
        [] => return Err("no BasisCurves prim".into()),
        _ => {
            return Err(format!(
                "{} BasisCurves prims ({}...): a cache holds one",
                curves.len(),
                curves[0].path
            ))
        }
    };
    let attribute = |name: &str| {
        let path = format!("{prim}.{name}");
        specs
            .iter()
            .find(|s| s.kind == spec::ATTRIBUTE && s.path == path)
            .ok_or_else(|| format!("{prim} has no `{name}`"))
    };
    let wide_counts = minor >= 7;
    let points = attribute("points")?;
    let samples_rep = points
        .field("timeSamples")
        .ok_or_else(|| format!("{prim}.points has no time samples"))?;
    if (samples_rep >> 48) as u8 != ty::TIME_SAMPLES || samples_rep & (IS_INLINED | IS_ARRAY) != 0 {
        return Err(format!("{prim}.points: its timeSamples field holds no time samples"));
    }
    let at = samples_rep & PAYLOAD_MASK;
    let jump = u64_at(file, file_len, at, "the time samples")? as i64;
    let times_at = at
        .checked_add_signed(jump)
        .ok_or("a time-sample jump before the file's start")?;
    let times_rep = u64_at(file, file_len, times_at, "the sample times' rep")?;
    let jump = u64_at(file, file_len, times_at + 8, "the time samples")? as i64;
    let values_at = (times_at + 8)
        .checked_add_signed(jump)
        .ok_or("a time-sample jump before the file's start")?;
    let n = u64_at(file, file_len, values_at, "the sample count")?;
    if n == 0 || n > MAX_SAMPLES {
        return Err(format!("{prim}.points holds {n} time samples"));
    }
    let reps = read_at(file, file_len, values_at + 8, n * 8, "the sample values")?;
    if (times_rep >> 48) as u8 != ty::DOUBLE_VECTOR || times_rep & (IS_INLINED | IS_ARRAY) != 0 {
        return Err(format!("{prim}.points: its sample times are not a double vector"));
    }
    let t_at = times_rep & PAYLOAD_MASK;
    let tn = u64_at(file, file_len, t_at, "the sample times")?;
    if tn != n {
        return Err(format!("{prim}.points: {tn} sample times for {n} values"));
    }
    let times = read_at(file, file_len, t_at + 8, n * 8, "the sample times")?;
    let mut samples: Vec<(f64, u64)> = times
        .chunks_exact(8)
        .zip(reps.chunks_exact(8))
        .map(|(t, r)| {
            (
                f64::from_le_bytes(t.try_into().unwrap_or_default()),
                u64::from_le_bytes(r.try_into().unwrap_or_default()),
            )
        })
        .collect();
    samples.sort_by(|a, b| a.0.total_cmp(&b.0));

    let counts = attribute("curveVertexCounts")?
        .field("default")
        .ok_or_else(|| format!("{prim}.curveVertexCounts has no value"))?;
    let curve_vertex_counts =
        int_array(file, file_len, counts, wide_counts).map_err(|m| format!("{prim}.curveVertexCounts: {m}"))?;
    Ok(Samples {
        samples,
        curve_vertex_counts,
        prim,
        wide_counts,
        file_len,
    })
}

/// An `int[]` value, plain or integer-compressed.
fn int_array(file: &File, file_len: u64, r: u64, wide: bool) -> Result<Vec<i32>, String> {
    if (r >> 48) as u8 != ty::INT || r & IS_ARRAY == 0 || r & IS_INLINED != 0 {
        return Err("not an int array".into());
    }
    let at = r & PAYLOAD_MASK;
    if at == 0 {
        return Ok(Vec::new());
    }
    let (count, data_at) = array_count(file, file_len, at, wide)?;
    if r & IS_COMPRESSED == 0 {
        let bytes = read_at(file, file_len, data_at, count.saturating_mul(4), "the array")?;
        return Ok(bytes
            .chunks_exact(4)
            .map(|c| i32::from_le_bytes(c.try_into().unwrap_or_default()))
            .collect());
    }
    let size = u64_at(file, file_len, data_at, "the compressed array")?;
    if count > size.saturating_mul(1024).saturating_add(64).min(64 << 20) || size > MAX_SECTION_BYTES {
        return Err(format!("a compressed array of {count} integers in {size} bytes"));
    }
    let data = read_at(file, file_len, data_at + 8, size, "the compressed array")?;
    let coded = usdc::decompress(&data, usdc::encoded_ints_bound(count as usize))?;
    usdc::decode_ints(&coded, count as usize)
}

/// An array's element count at `at` and where its elements start.
fn array_count(file: &File, file_len: u64, at: u64, wide: bool) -> Result<(u64, u64), String> {
    if wide {
        Ok((u64_at(file, file_len, at, "an array's size")?, at + 8))
    } else {
        let b = read_at(file, file_len, at, 4, "an array's size")?;
        Ok((u64::from(u32::from_le_bytes(b.try_into().unwrap_or_default())), at + 4))
    }
}

impl Samples {
    /// The points of the sample whose rep is `r`: exactly `expect` finite points, or why not.
    pub fn points(&self, file: &File, r: u64, expect: usize) -> Result<Vec<Vec3>, String> {
        if (r >> 48) as u8 != ty::VEC3F || r & IS_ARRAY == 0 || r & (IS_INLINED | IS_COMPRESSED) != 0 {
            return Err(format!("the sample is not an uncompressed point3f[] (rep {r:#x})"));
        }
        let (count, data_at) = array_count(file, self.file_len, r & PAYLOAD_MASK, self.wide_counts)?;
        if count != expect as u64 {
            return Err(format!("{count} points where the cache's curves hold {expect}"));
        }
        let bytes = read_at(file, self.file_len, data_at, count * 12, "the sample's points")?;
        let mut out = Vec::with_capacity(expect);
        for c in bytes.chunks_exact(12) {
            let f = |k: usize| f32::from_le_bytes(c[k..k + 4].try_into().unwrap_or_default());
            let p = Vec3::new(f(0), f(4), f(8));
            if !p.is_finite() {
                return Err(format!("point {} is not finite", out.len()));
            }
            out.push(p);
        }
        Ok(out)
    }
}
