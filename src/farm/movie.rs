//! Review movies: a job's finished PNG previews (sRGB over 18 % grey, the same tone handling as `comb render --png`) in; an H.264 mp4 and a contact-sheet PNG made by ffmpeg, written atomically together, out.
//!
//! The frames are linked as a gapless numbered sequence in a temp directory (a range with a step, or with holes
//! resubmitted later, is not one), so ffmpeg's image2 reader takes them in frame order. The movie is yuv420p,
//! BT.709 matrix, tagged sRGB transfer (what the PNGs are), even-sized (padded); the sheet tiles up to 16 frames
//! spread evenly over the range, 4 across.

use crate::export::atomic;
use std::path::{Path, PathBuf};
use std::process::Command;

/// Frames per second of the review movie.
pub const FPS: u32 = 24;
/// At most this many frames on the contact sheet.
pub const SHEET_FRAMES: usize = 16;
/// Thumbnails across the contact sheet.
pub const SHEET_COLUMNS: usize = 4;

/// Why a movie was not made.
#[derive(Debug, thiserror::Error)]
pub enum MovieError {
    /// ffmpeg is not installed or cannot run.
    #[error("cannot run ffmpeg ({0}); install it (Debian: apt-get install ffmpeg; tools/setup.sh does)")]
    NoFfmpeg(String),
    /// ffmpeg ran and failed.
    #[error("ffmpeg failed making {0}: {1}")]
    Failed(PathBuf, String),
    /// No frames to make a movie of.
    #[error("no finished frames to make a movie of")]
    NoFrames,
    /// Files could not be linked or written.
    #[error("{0}")]
    Io(#[from] std::io::Error),
}

/// The frames the contact sheet shows: at most [`SHEET_FRAMES`], evenly spread, first and last included.
pub fn sheet_picks(count: usize) -> Vec<usize> {
    if count <= SHEET_FRAMES {
        return (0..count).collect();
    }
    let mut picks: Vec<usize> = (0..SHEET_FRAMES)
        .map(|i| i * (count - 1) / (SHEET_FRAMES - 1))
        .collect();
    picks.dedup();
    picks
}

fn ffmpeg(args: &[&str], making: &Path) -> Result<(), MovieError> {
    let out = Command::new("ffmpeg")
        .args(["-hide_banner", "-loglevel", "error", "-nostdin", "-y"])
        .args(args)
        .output()
        .map_err(|e| MovieError::NoFfmpeg(e.to_string()))?;
    if !out.status.success() {
        return Err(MovieError::Failed(
            making.to_path_buf(),
            String::from_utf8_lossy(&out.stderr).trim().to_string(),
        ));
    }
    Ok(())
}

/// Make `movie` (H.264 mp4) and `sheet` (PNG) from `pngs`, in order; both are written, atomically, or neither.
pub fn make(pngs: &[PathBuf], movie: &Path, sheet: &Path) -> Result<(), MovieError> {
    if pngs.is_empty() {
        return Err(MovieError::NoFrames);
    }
    let tmp = tempdir_beside(movie)?;
    let result = (|| {
        for (i, png) in pngs.iter().enumerate() {
            std::os::unix::fs::symlink(std::fs::canonicalize(png)?, tmp.join(format!("f{i:06}.png")))?;
        }
        let input = tmp.join("f%06d.png");
        let input = input
            .to_str()
            .ok_or_else(|| std::io::Error::other("temp path is not UTF-8"))?;
        let mp4 = tmp.join("movie.mp4");
        let fps = FPS.to_string();
        ffmpeg(
            &[
                "-framerate",
                &fps,
                "-i",
                input,
                "-vf",
                "pad=ceil(iw/2)*2:ceil(ih/2)*2,scale=out_color_matrix=bt709:out_range=tv,format=yuv420p",
                "-c:v",
                "libx264",
                "-preset",
                "medium",
                "-crf",
                "18",
                "-colorspace",
                "bt709",
                "-color_primaries",
                "bt709",
                "-color_trc",
                "iec61966-2-1",
                "-color_range",
                "tv",
                "-movflags",
                "+faststart",
                mp4.to_str().unwrap_or_default(),
            ],
            movie,
        )?;
        let picks = sheet_picks(pngs.len());
        let select = picks
            .iter()
            .map(|i| format!("eq(n\\,{i})"))
            .collect::<Vec<_>>()
            .join("+");
        let rows = picks.len().div_ceil(SHEET_COLUMNS);
        let columns = picks.len().min(SHEET_COLUMNS);
        let sheet_tmp = tmp.join("sheet.png");
        ffmpeg(
            &[
                "-i",
                input,
                "-vf",
                &format!("select='{select}',tile={columns}x{rows}:padding=4:color=black"),
                "-frames:v",
                "1",
                "-update",
                "1",
                sheet_tmp.to_str().unwrap_or_default(),
            ],
            sheet,
        )?;
        let (mp4_bytes, sheet_bytes) = (std::fs::read(&mp4)?, std::fs::read(&sheet_tmp)?);
        atomic::write_all(&[(movie, &mp4_bytes), (sheet, &sheet_bytes)])?;
        Ok(())
    })();
    let _ = std::fs::remove_dir_all(&tmp);
    result
}

/// A fresh private directory next to `path` (same filesystem), removed by the caller.
fn tempdir_beside(path: &Path) -> std::io::Result<PathBuf> {
    let parent = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    std::fs::create_dir_all(parent)?;
    for n in 0..1000 {
        let dir = parent.join(format!(".comb-movie.{}.{n}", std::process::id()));
        match std::fs::create_dir(&dir) {
            Ok(()) => return Ok(dir),
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => continue,
            Err(e) => return Err(e),
        }
    }
    Err(std::io::Error::other("cannot make a temp directory for the movie"))
}
