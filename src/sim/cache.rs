//! The simulation cache: simulated guide points per frame in; a USD layer of one BasisCurves prim whose `points` are
//! time-sampled (one sample per frame, the frame number as the time code, `timeCodesPerSecond` = dynamics.fps) out,
//! and one frame read back from it without reading the others.
//!
//! Two formats, chosen by the extension written and by the file's first bytes when read. `.usdc`: USD's crate binary
//! format (usdc.rs writes it, usdc_read.rs reads its structure and seeks to the one frame's uncompressed `point3f[]`
//! sample; a `.usdc` that `usdcat` converted from a USDA cache reads too). `.usda`: plain text, whose second line is a
//! comment comb writes and reads: `# comb.sim.index FIRST COUNT POINTS OFFSET...`, the byte offset of every frame's
//! sample line in fixed-width digits, so reading frame f seeks to its line and parses only it. A USDA file without the
//! index (edited or converted elsewhere) is refused with the reason.

use glam::Vec3;
use std::fmt::Write as _;
use std::io::{BufRead, Read, Seek};
use std::path::{Path, PathBuf};

/// The index line's tag.
pub const INDEX_TAG: &str = "# comb.sim.index";

/// Digits of every number of the index (fixed, so the header's length is known before the frames are written).
const DIGITS: usize = 20;

/// Most bytes of text `comb simulate` writes (it holds the file in memory): 4 GiB.
pub const MAX_CACHE_BYTES: u64 = 4 << 30;

/// About the bytes one point takes in a USDA cache: `(x, y, z), ` with shortest round-trip floats.
pub const BYTES_PER_POINT: u64 = 40;

/// The bytes one point takes in a crate (`.usdc`) cache: three little-endian floats.
pub const USDC_BYTES_PER_POINT: u64 = 12;

/// A cache's file format.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// USDA text with comb's index line.
    Usda,
    /// USD's crate binary format.
    Usdc,
}

impl Format {
    /// The format an output path's extension names (`.usda`, `.usdc`), None for any other.
    pub fn from_path(path: &Path) -> Option<Format> {
        match path.extension().and_then(|e| e.to_str()) {
            Some("usda") => Some(Format::Usda),
            Some("usdc") => Some(Format::Usdc),
            _ => None,
        }
    }

    /// About the bytes one point takes in one frame of this format.
    pub fn bytes_per_point(self) -> u64 {
        match self {
            Format::Usda => BYTES_PER_POINT,
            Format::Usdc => USDC_BYTES_PER_POINT,
        }
    }
}

/// Most bytes one frame's sample line may hold when read back (a frame of 4M points).
pub const MAX_FRAME_BYTES: u64 = 1 << 30;

/// What can go wrong reading a cache.
#[derive(Debug, thiserror::Error)]
pub enum CacheError {
    /// The file cannot be read.
    #[error("{path}: {source}")]
    Io {
        /// The cache.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The file is not a comb simulation cache, or does not match the groom.
    #[error("{path}: {message}")]
    Invalid {
        /// The cache.
        path: PathBuf,
        /// Why.
        message: String,
    },
}

pub use super::usdc::Shape;

/// The USDA text of frames `first..first + frames.len()`: `frames[i]` the `guides x points_per_guide` points of frame
/// `first + i`; `widths` one radius per guide (written as every point's diameter, `vertex` widths).
pub fn to_usda(first: u32, frames: &[Vec<Vec3>], shape: Shape, widths: &[f32], fps: f32) -> String {
    let last = first + frames.len().saturating_sub(1) as u32;
    let index_len = INDEX_TAG.len() + (3 + frames.len()) * (DIGITS + 1) + 1;
    let mut head = String::from("#usda 1.0\n");
    let header_start = head.len();
    head.push_str(&" ".repeat(index_len - 1));
    head.push('\n');
    let _ = write!(
        head,
        "(\n    defaultPrim = \"Groom\"\n    metersPerUnit = 1\n    upAxis = \"Y\"\n    startTimeCode = {first}\n    endTimeCode = {last}\n    timeCodesPerSecond = {fps}\n    framesPerSecond = {fps}\n    doc = \"comb simulate: guides at every frame\"\n)\n\ndef Xform \"Groom\"\n{{\n    def BasisCurves \"Guides\"\n    {{\n        uniform token type = \"linear\"\n        uniform token wrap = \"nonperiodic\"\n        int[] curveVertexCounts = [{}]\n        float[] widths = [{}] (\n            interpolation = \"vertex\"\n        )\n        point3f[] points.timeSamples = {{\n",
        vec![shape.points_per_guide.to_string(); shape.guides].join(", "),
        super::usdc::vertex_widths(shape, widths).map(|w| w.to_string()).collect::<Vec<_>>().join(", ")
    );
    let mut text = head;
    let mut offsets = Vec::with_capacity(frames.len());
    for (i, points) in frames.iter().enumerate() {
        offsets.push(text.len());
        let _ = write!(text, "            {}: [", first + i as u32);
        for (k, p) in points.iter().enumerate() {
            if k > 0 {
                text.push_str(", ");
            }
            let _ = write!(text, "({}, {}, {})", p.x, p.y, p.z);
        }
        text.push_str("],\n");
    }
    text.push_str("        }\n    }\n}\n");
    let mut index = String::from(INDEX_TAG);
    for n in [first as usize, frames.len(), shape.guides * shape.points_per_guide]
        .into_iter()
        .chain(offsets)
    {
        let _ = write!(index, " {n:0DIGITS$}");
    }
    text.replace_range(header_start..header_start + index.len(), &index);
    text
}

/// Write a cache atomically (temp file + rename), in the format its extension names (USDA unless `.usdc`).
pub fn write(
    path: &Path,
    first: u32,
    frames: &[Vec<Vec3>],
    shape: Shape,
    widths: &[f32],
    fps: f32,
) -> std::io::Result<()> {
    let bytes = match Format::from_path(path) {
        Some(Format::Usdc) => super::usdc::encode(first, frames, shape, widths, fps),
        _ => to_usda(first, frames, shape, widths, fps).into_bytes(),
    };
    crate::export::atomic::write_atomic(path, &bytes)
}

/// An open cache: where its frames are.
#[derive(Clone, Debug)]
pub struct Cache {
    path: PathBuf,
    /// The first frame.
    pub first: u32,
    last: u32,
    /// Points per frame.
    pub points: usize,
    /// Curves and points per curve, where the file states them (a crate file's `curveVertexCounts`, all equal).
    pub shape: Option<Shape>,
    /// The file's format.
    pub format: Format,
    frames: Frames,
}

/// Where each frame's sample lies.
#[derive(Clone, Debug)]
enum Frames {
    /// USDA: the byte offset of frame `first + i`'s sample line.
    Usda(Vec<u64>),
    /// Crate: every frame's sample rep (by frame), and the file's structure.
    Usdc(Vec<(u32, u64)>, Box<super::usdc_read::Samples>),
}

impl Cache {
    /// Read a cache's index (USDA) or structure (crate file), not its frames.
    pub fn open(path: &Path) -> Result<Cache, CacheError> {
        let io = |source| CacheError::Io {
            path: path.to_path_buf(),
            source,
        };
        let invalid = |message: String| CacheError::Invalid {
            path: path.to_path_buf(),
            message,
        };
        let file = std::fs::File::open(path).map_err(io)?;
        let meta = file.metadata().map_err(io)?;
        if !meta.is_file() {
            return Err(invalid("not a regular file".into()));
        }
        let mut magic = [0u8; 8];
        let n = std::os::unix::fs::FileExt::read_at(&file, &mut magic, 0).map_err(io)?;
        if n == 8 && &magic == super::usdc::MAGIC {
            return Self::open_usdc(path, &file, meta.len()).map_err(invalid);
        }
        let mut reader = std::io::BufReader::new(file);
        let mut first_line = String::new();
        reader.by_ref().take(64).read_line(&mut first_line).map_err(io)?;
        let mut index = String::new();
        reader.take(1 << 28).read_line(&mut index).map_err(io)?;
        let Some(numbers) = index.trim_end().strip_prefix(INDEX_TAG) else {
            return Err(invalid(format!(
                "no `{INDEX_TAG}` line (not written by `comb simulate`, or rewritten since)"
            )));
        };
        let numbers: Vec<u64> = numbers
            .split_whitespace()
            .map(|n| n.parse::<u64>())
            .collect::<Result<_, _>>()
            .map_err(|e| invalid(format!("a bad index: {e}")))?;
        let [first, count, points, ..] = numbers[..] else {
            return Err(invalid("a short index".into()));
        };
        let offsets = numbers[3..].to_vec();
        if offsets.len() as u64 != count || count == 0 || first + count > u32::MAX as u64 || points == 0 {
            return Err(invalid(format!(
                "an index of {count} frames holds {} offsets",
                offsets.len()
            )));
        }
        Ok(Cache {
            path: path.to_path_buf(),
            first: first as u32,
            last: (first + count - 1) as u32,
            points: points as usize,
            shape: None,
            format: Format::Usda,
            frames: Frames::Usda(offsets),
        })
    }

    /// A crate file's structure: its curves' shape and every frame's sample.
    fn open_usdc(path: &Path, file: &std::fs::File, len: u64) -> Result<Cache, String> {
        let s = super::usdc_read::open(file, len)?;
        let counts = &s.curve_vertex_counts;
        let per = counts.first().copied().unwrap_or(0);
        if per < 1 || counts.iter().any(|&c| c != per) {
            return Err(format!(
                "{}.curveVertexCounts: {} curves of {} points, not all curves of one point count as comb's guides are",
                s.prim,
                counts.len(),
                match (counts.iter().min(), counts.iter().max()) {
                    (Some(a), Some(b)) if a != b => format!("{a} to {b}"),
                    (Some(a), _) => a.to_string(),
                    _ => "no".into(),
                }
            ));
        }
        let mut frames: Vec<(u32, u64)> = Vec::with_capacity(s.samples.len());
        for &(t, r) in &s.samples {
            if t.fract() != 0.0 || !(0.0..=f64::from(u32::MAX)).contains(&t) {
                return Err(format!("{}.points: a sample at time {t}, not a whole frame", s.prim));
            }
            if frames.last().is_some_and(|&(f, _)| f == t as u32) {
                return Err(format!("{}.points: two samples at time {t}", s.prim));
            }
            frames.push((t as u32, r));
        }
        let (first, last) = match (frames.first(), frames.last()) {
            (Some(a), Some(b)) => (a.0, b.0),
            _ => return Err(format!("{}.points holds no samples", s.prim)),
        };
        let shape = Shape {
            guides: counts.len(),
            points_per_guide: per as usize,
        };
        Ok(Cache {
            path: path.to_path_buf(),
            first,
            last,
            points: shape.guides * shape.points_per_guide,
            shape: Some(shape),
            format: Format::Usdc,
            frames: Frames::Usdc(frames, Box::new(s)),
        })
    }

    /// The last frame.
    pub fn last(&self) -> u32 {
        self.last
    }

    /// The file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The points of frame `f` (frames outside the cache hold its first or last frame).
    pub fn frame(&self, f: u32) -> Result<Vec<Vec3>, CacheError> {
        let f = f.clamp(self.first, self.last());
        let invalid = |message: String| CacheError::Invalid {
            path: self.path.clone(),
            message,
        };
        let io = |source| CacheError::Io {
            path: self.path.clone(),
            source,
        };
        let mut file = std::fs::File::open(&self.path).map_err(io)?;
        let offsets = match &self.frames {
            Frames::Usda(offsets) => offsets,
            Frames::Usdc(frames, structure) => {
                let Ok(k) = frames.binary_search_by_key(&f, |s| s.0) else {
                    return Err(invalid(format!(
                        "frame {f}: no sample (the cache holds frames {}-{} with gaps)",
                        self.first, self.last
                    )));
                };
                return structure
                    .points(&file, frames[k].1, self.points)
                    .map_err(|m| invalid(format!("frame {f}: {m}")));
            }
        };
        let offset = offsets[(f - self.first) as usize];
        file.seek(std::io::SeekFrom::Start(offset)).map_err(io)?;
        let mut line = Vec::with_capacity(self.points * 40);
        std::io::BufReader::with_capacity(1 << 20, file)
            .take(MAX_FRAME_BYTES)
            .read_until(b'\n', &mut line)
            .map_err(io)?;
        let text = std::str::from_utf8(&line).map_err(|_| invalid(format!("frame {f}: not UTF-8")))?;
        let Some((code, rest)) = text.trim_start().split_once(": [") else {
            return Err(invalid(format!("frame {f}: no time sample at its indexed offset")));
        };
        if code.trim().parse::<f64>().ok() != Some(f as f64) {
            return Err(invalid(format!("frame {f}: the indexed sample is time {code}")));
        }
        // Parsed in pieces on every core, each cut at a point's `(`.
        let bytes = rest.as_bytes();
        let threads = std::thread::available_parallelism().map_or(1, |n| n.get()).clamp(1, 16);
        let mut cuts = vec![0usize];
        for k in 1..threads {
            let from = (bytes.len() * k / threads).max(*cuts.last().unwrap_or(&0));
            let at = bytes[from..]
                .iter()
                .position(|&c| c == b'(')
                .map_or(bytes.len(), |p| from + p);
            cuts.push(at);
        }
        cuts.push(bytes.len());
        let pieces: Vec<Result<Vec<f32>, String>> = std::thread::scope(|s| {
            let handles: Vec<_> = cuts
                .windows(2)
                .map(|w| {
                    let piece = &rest[w[0]..w[1]];
                    s.spawn(move || parse_numbers(piece))
                })
                .collect();
            handles
                .into_iter()
                .map(|h| h.join().unwrap_or_else(|_| Err("a parser thread panicked".into())))
                .collect()
        });
        let mut values = Vec::with_capacity(self.points * 3);
        for piece in pieces {
            values.extend(piece.map_err(|m| invalid(format!("frame {f}: {m}")))?);
        }
        if values.len() != self.points * 3 {
            return Err(invalid(format!(
                "frame {f}: {} numbers, the index says {} points",
                values.len(),
                self.points
            )));
        }
        Ok(values.chunks_exact(3).map(|c| Vec3::new(c[0], c[1], c[2])).collect())
    }
}

/// The finite numbers of a piece of a sample line (`(x, y, z), (x, y, z)`).
fn parse_numbers(piece: &str) -> Result<Vec<f32>, String> {
    let mut values = Vec::with_capacity(piece.len() / 10);
    for token in piece.split(['(', ')', ',', ' ', ']', '\n']) {
        if token.is_empty() {
            continue;
        }
        let v: f32 = token.parse().map_err(|_| format!("`{token}` is not a number"))?;
        if !v.is_finite() {
            return Err("a point is not finite".into());
        }
        values.push(v);
    }
    Ok(values)
}
