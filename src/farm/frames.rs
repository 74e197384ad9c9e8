//! Frame ranges and output patterns: `1-120x5`, `7`, `1,5,10-20` and `out/t.####.exr` / `out/t.%04d.exr` in; frame lists and each frame's path out.

use std::path::{Path, PathBuf};

/// The largest frame number comb takes (the schema's `animation.start_frame` range).
pub const MAX_FRAME: u32 = 1_000_000;

/// A list of frames, in the order given, each once: `1-120`, `1-120x5` (every 5th), `7`, or comma-separated pieces.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Frames(pub Vec<u32>);

impl Frames {
    /// Parse `--frames`: pieces `A`, `A-B` or `A-BxSTEP` (A <= B, STEP >= 1, frames 0 ..= 1,000,000), joined by commas.
    pub fn parse(text: &str) -> Result<Frames, String> {
        let mut frames = Vec::new();
        let mut seen = std::collections::HashSet::new();
        if text.trim().is_empty() {
            return Err("empty frame range: expected e.g. 1-120, 1-120x5, 7 or 1,5,10-20".into());
        }
        for piece in text.split(',') {
            let piece = piece.trim();
            if let Some(rest) = piece.strip_prefix('-') {
                let (first, _) = rest.split_once('-').unwrap_or((rest, ""));
                return Err(format!(
                    "`{piece}`: frame -{first} is negative: frames are 0 ..= {MAX_FRAME} (a range is A-B, A <= B)"
                ));
            }
            let number = |s: &str, what: &str| -> Result<u32, String> {
                let s = s.trim();
                if s.is_empty() {
                    return Err(format!(
                        "`{piece}`: the {what} is missing (expected e.g. 1-120, 1-120x5, 7)"
                    ));
                }
                let v: u32 = s.parse().map_err(|_| {
                    if s.strip_prefix('-')
                        .is_some_and(|d| !d.is_empty() && d.bytes().all(|b| b.is_ascii_digit()))
                    {
                        let allowed = if what == "step" {
                            format!("a step is 1 ..= {MAX_FRAME}")
                        } else {
                            format!("frames are 0 ..= {MAX_FRAME}")
                        };
                        format!("`{piece}`: {what} {s} is negative: {allowed}")
                    } else if s.bytes().all(|b| b.is_ascii_digit()) {
                        format!("`{piece}`: {what} {s} is out of range: allowed 0 ..= {MAX_FRAME}")
                    } else {
                        format!("`{piece}`: {what} `{s}` is not a whole number (expected e.g. 1-120, 1-120x5, 7)")
                    }
                })?;
                if v > MAX_FRAME {
                    return Err(format!(
                        "`{piece}`: {what} {v} is out of range: allowed 0 ..= {MAX_FRAME}"
                    ));
                }
                Ok(v)
            };
            let (range, step) = match piece.split_once('x') {
                Some((r, s)) => {
                    let step = number(s, "step")?;
                    if step == 0 {
                        return Err(format!("`{piece}`: the step must be at least 1"));
                    }
                    (r, step)
                }
                None => (piece, 1),
            };
            let (first, last) = match range.split_once('-') {
                Some((a, b)) => (number(a, "first frame")?, number(b, "last frame")?),
                None if step != 1 => return Err(format!("`{piece}`: a step needs a range (A-BxSTEP)")),
                None => {
                    let f = number(range, "frame")?;
                    (f, f)
                }
            };
            if first > last {
                return Err(format!("`{piece}`: the first frame {first} is after the last {last}"));
            }
            for f in (first..=last).step_by(step as usize) {
                if seen.insert(f) {
                    frames.push(f);
                }
            }
        }
        Ok(Frames(frames))
    }

    /// As `--frames` text, runs of consecutive frames joined (`1-4,7,9-10`).
    pub fn to_arg(frames: &[u32]) -> String {
        let mut out: Vec<String> = Vec::new();
        let mut i = 0;
        while i < frames.len() {
            let mut j = i;
            while j + 1 < frames.len() && frames[j + 1] == frames[j] + 1 {
                j += 1;
            }
            out.push(if j == i {
                frames[i].to_string()
            } else {
                format!("{}-{}", frames[i], frames[j])
            });
            i = j + 1;
        }
        out.join(",")
    }
}

/// An output path with a frame-number placeholder in its file name: `####` (as many digits as hashes, zero padded),
/// `%04d` / `%d` (printf). At most one placeholder; none is a single fixed path.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Pattern {
    dir: PathBuf,
    prefix: String,
    suffix: String,
    /// Digits to pad to (0: a fixed path, no placeholder).
    width: usize,
    has_placeholder: bool,
}

impl Pattern {
    /// Parse a path; errors name what is wrong with its placeholder.
    pub fn parse(path: &Path) -> Result<Pattern, String> {
        let name = path
            .file_name()
            .and_then(|n| n.to_str())
            .ok_or_else(|| format!("{}: needs a UTF-8 file name", path.display()))?;
        let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
        let hashes = name.find('#');
        let printf = name.find('%');
        let (start, end, width) = match (hashes, printf) {
            (Some(_), Some(_)) => {
                return Err(format!(
                    "{}: use one frame placeholder, #### or %04d, not both",
                    path.display()
                ))
            }
            (Some(i), None) => {
                let n = name[i..].chars().take_while(|c| *c == '#').count();
                (i, i + n, n)
            }
            (None, Some(i)) => {
                let rest = &name[i + 1..];
                let digits: String = rest.chars().take_while(|c| c.is_ascii_digit()).collect();
                if !rest[digits.len()..].starts_with('d') {
                    return Err(format!(
                        "{}: `%` starts a frame placeholder: write %04d or %d",
                        path.display()
                    ));
                }
                let width = if digits.is_empty() {
                    0
                } else {
                    digits.parse::<usize>().map_err(|e| e.to_string())?
                };
                if width > 10 {
                    return Err(format!("{}: %{digits}d pads to more than 10 digits", path.display()));
                }
                (i, i + 1 + digits.len() + 1, width)
            }
            (None, None) => {
                return Ok(Pattern {
                    dir,
                    prefix: name.to_string(),
                    suffix: String::new(),
                    width: 0,
                    has_placeholder: false,
                })
            }
        };
        let (prefix, suffix) = (name[..start].to_string(), name[end..].to_string());
        if suffix.contains('#') || suffix.contains('%') {
            return Err(format!("{}: only one frame placeholder is allowed", path.display()));
        }
        Ok(Pattern {
            dir,
            prefix,
            suffix,
            width,
            has_placeholder: true,
        })
    }

    /// True when the path has a frame placeholder.
    pub fn has_placeholder(&self) -> bool {
        self.has_placeholder
    }

    /// The path of frame `f`.
    pub fn path(&self, f: u32) -> PathBuf {
        if !self.has_placeholder {
            return self.dir.join(&self.prefix);
        }
        self.dir.join(format!(
            "{}{:0width$}{}",
            self.prefix,
            f,
            self.suffix,
            width = self.width
        ))
    }

    /// The directory the frames go to.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// As ffmpeg's image2 input pattern (`t.%04d.png`), in the frames' directory.
    pub fn printf(&self) -> PathBuf {
        let spec = if self.width == 0 {
            "%d".to_string()
        } else {
            format!("%0{}d", self.width)
        };
        self.dir.join(format!("{}{spec}{}", self.prefix, self.suffix))
    }

    /// Check a pattern against the frames it will write: several frames need a placeholder.
    pub fn check_for(&self, path: &Path, frames: &[u32]) -> Result<(), String> {
        if frames.len() > 1 && !self.has_placeholder {
            return Err(format!("{}: {} frames need a frame placeholder in the file name, e.g. out/turntable.####.exr or out/turntable.%04d.exr", path.display(), frames.len()));
        }
        Ok(())
    }
}
