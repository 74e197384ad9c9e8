//! `comb bench`: a groom and a size (full or quick) in; the seed's experiments, the accuracy ladder of every knob, the scaling sweeps, the deep image's cost and the level of detail and culling timed on the current adapter, and CSV, Markdown, PNG plots (and docs/TRADEOFFS.md) out.
//!
//! Everything runs in one process on one adapter: every case is rendered once to warm up
//! (the ladder's warm-up frame is also the one scored against the reference), then `runs`
//! times round robin within its suite, so the drift of a shared machine hits every case alike.
//! Times are wall clock per pass (encode + submit + wait, as `comb render --timings`), medians
//! with min and max; the frame is interpolation plus every pass but readback.

pub mod lod;
pub mod measure;
pub mod plot;
pub mod report;
pub mod stats;
pub mod suites;

use crate::groom::schema::DeepCompression;
use crate::groom::{GroomError, Set};
use crate::render::{GpuError, Layer, Renderer};
use measure::Case;
use std::path::PathBuf;
use suites::{Sizes, ThesisRow};

/// Errors of a bench run.
#[derive(Debug, thiserror::Error)]
pub enum BenchError {
    /// The groom or an override is invalid.
    #[error(transparent)]
    Groom(#[from] GroomError),
    /// The GPU failed.
    #[error(transparent)]
    Gpu(#[from] GpuError),
    /// Images could not be compared.
    #[error("cannot compare images: {0}")]
    Compare(String),
    /// A frame or a number was NaN or infinite.
    #[error("non-finite result: {0}")]
    NotFinite(String),
    /// A deep EXR could not be encoded.
    #[error(transparent)]
    Encode(#[from] crate::export::exr::ExrError),
    /// A plot could not be drawn.
    #[error("cannot draw {0}: {1}")]
    Plot(String, String),
    /// An output could not be written.
    #[error("cannot write {path}: {source}")]
    Write {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
}

/// What to run.
#[derive(Clone, Debug, Default)]
pub struct Config {
    /// Tiny sizes for CI instead of the thesis's.
    pub quick: bool,
    /// The groom every case starts from (the embedded default when `None`).
    pub input: Option<PathBuf>,
    /// `--set` overrides applied to it before each case's own.
    pub overrides: Vec<String>,
    /// Run only these suites (`seed`, `ladder`, `scaling`, `deep`, `lod`); all when empty. A partial run leaves the others' tables empty
    /// (and a `lod`-only run's --tradeoffs rewrites only the guide's level-of-detail section).
    pub only: Vec<String>,
}

impl Config {
    fn wants(&self, suite: &str) -> bool {
        self.only.is_empty() || self.only.iter().any(|s| s == suite)
    }
}

/// Where and when a run happened.
#[derive(Clone, Debug)]
pub struct Header {
    /// The adapter (`Gpu::describe`).
    pub adapter: String,
    /// `git rev-parse --short HEAD` of the working directory (with `-dirty` for local changes), or "unknown".
    pub commit: String,
    /// UTC start time, `YYYY-MM-DD HH:MM`.
    pub started: String,
    /// Wall time of the whole run (s).
    pub seconds: f64,
    /// CPU threads this process could use.
    pub cpus: usize,
    /// The 1-minute load average (/proc/loadavg) at the start and at the end of the run, where the system reports it.
    pub load: Option<(f32, f32)>,
    /// The groom cases start from.
    pub groom: String,
    /// The sizes used.
    pub sizes: Sizes,
    /// Full or quick.
    pub quick: bool,
}

/// A finished run.
pub struct Report {
    /// Where and when.
    pub header: Header,
    /// The seed's experiments, each with the thesis's number.
    pub seed: Vec<(Case, ThesisRow)>,
    /// The accuracy ladder (case 0 is the reference).
    pub ladder: Vec<Case>,
    /// Frame time against strand count.
    pub strands: Vec<Case>,
    /// Frame time against resolution.
    pub resolutions: Vec<Case>,
    /// The deep image's cost: the groom's frame without and with the `deep` layer (exact, peel), and the hardware peel
    /// whose one layer is the yardstick.
    pub deep: Vec<Case>,
    /// The deep file of the exact and the peel frame in every compression.
    pub deep_files: Vec<DeepFile>,
    /// Level of detail and culling: distances, culling, the ancestor's own shot.
    pub lod: lod::LodSuite,
}

impl Report {
    /// Only the `lod` suite ran.
    pub fn lod_only(&self) -> bool {
        !self.lod.cases.is_empty()
            && self.seed.is_empty()
            && self.ladder.is_empty()
            && self.strands.is_empty()
            && self.resolutions.is_empty()
            && self.deep.is_empty()
    }
}

/// One deep EXR the bench encoded.
#[derive(Clone, Debug)]
pub struct DeepFile {
    /// exact or peel.
    pub source: &'static str,
    /// none, rle, zips.
    pub compression: &'static str,
    /// Samples in the image.
    pub samples: usize,
    /// File size.
    pub bytes: usize,
    /// Image megapixels.
    pub megapixels: f64,
    /// Encode time, ms (every core).
    pub encode_ms: f64,
}

/// How many frames a run renders (for a progress bar): warm-ups plus timed runs.
pub fn frame_count(config: &Config) -> u64 {
    let sizes = if config.quick { Sizes::quick() } else { Sizes::full() };
    let on = |suite: &str| config.wants(suite) as usize;
    let ladder = suites::ladder_cases(&sizes, 0.001).len() * (1 + sizes.ladder_runs) * on("ladder");
    let scaling = (sizes.scaling_guides.len() + sizes.resolutions.len()) * (1 + sizes.scaling_runs) * on("scaling");
    let deep = suites::deep_cases().len() * (1 + sizes.runs) * on("deep");
    let lod = lod::frame_count(&sizes) * on("lod");
    (suites::THESIS.len() * (1 + sizes.runs) * on("seed") + ladder + scaling + deep + lod) as u64
}

/// Run every suite. `tick` is called after every frame with what it was.
pub fn run(renderer: &Renderer, config: &Config, tick: measure::Tick) -> Result<Report, BenchError> {
    let t = std::time::Instant::now();
    let load_start = crate::render::output::load_average();
    let (started, commit) = (utc_now(), commit());
    let sizes = if config.quick { Sizes::quick() } else { Sizes::full() };
    let input = config.input.as_deref();
    let size = (sizes.width, sizes.height);
    let base = &config.overrides;

    // (a) The seed's experiments, at the groom's own settings.
    let mut seed_cases = Vec::new();
    let mut rows = Vec::new();
    for (group, label, o, row) in suites::seed_cases(&sizes) {
        seed_cases.push(Case::new(&group, &label, input, base, &o, size)?);
        rows.push(row);
    }
    if !config.wants("seed") {
        seed_cases.clear();
        rows.clear();
    }
    measure::run(renderer, &mut seed_cases, sizes.runs, None, tick)?;

    // (b) The accuracy ladder, every point scored against the reference configuration.
    let reference: Vec<String> = base
        .iter()
        .cloned()
        .chain(Set::args(&suites::reference(&sizes)))
        .collect();
    let radius = crate::groom::open(input, &reference)?.groom().groom.strands.radius;
    let mut ladder = Vec::new();
    for (knob, label, o) in suites::ladder_cases(&sizes, radius)
        .into_iter()
        .filter(|_| config.wants("ladder"))
    {
        ladder.push(Case::new(&knob, &label, input, &reference, &o, sizes.ladder_size)?);
    }
    measure::run(renderer, &mut ladder, sizes.ladder_runs, Some(0), tick)?;

    // (c) Scaling: strand count at the bench size, resolution at the groom's strand count (400 x 64 in the full run).
    let scaling: Vec<String> = base
        .iter()
        .cloned()
        .chain(Set::args(&suites::scaling_base(&sizes)))
        .collect();
    let mut strands = Vec::new();
    for (label, o) in suites::strand_cases(&sizes)
        .into_iter()
        .filter(|_| config.wants("scaling"))
    {
        strands.push(Case::new("strands", &label, input, &scaling, &o, size)?);
    }
    measure::run(renderer, &mut strands, sizes.scaling_runs, None, tick)?;
    let mut resolutions = Vec::new();
    let seed_guides = [Set::new("guides.count", (400 / sizes.guide_divisor).max(1))];
    for &(w, h) in sizes.resolutions.iter().filter(|_| config.wants("scaling")) {
        resolutions.push(Case::new(
            "resolution",
            &format!("{w}x{h}"),
            input,
            &scaling,
            &seed_guides,
            (w, h),
        )?);
    }
    measure::run(renderer, &mut resolutions, sizes.scaling_runs, None, tick)?;

    // (d) The deep image: its passes against the frame without it and against one hardware peel layer; file sizes.
    let mut deep = Vec::new();
    for (label, o, layers) in suites::deep_cases().into_iter().filter(|_| config.wants("deep")) {
        let mut case = Case::new("deep", &label, input, base, &o, size)?;
        case.layers = layers;
        deep.push(case);
    }
    measure::run(renderer, &mut deep, sizes.runs, None, tick)?;
    let mut deep_files = Vec::new();
    for case in deep.iter_mut().filter(|c| c.layers.contains(&Layer::Deep)) {
        let layers = case.layers.clone();
        let frame = case.sample(renderer, layers, false)?;
        let (Some(image), source) = (frame.deep(), if frame.deep_peel.is_some() { "peel" } else { "exact" }) else {
            continue;
        };
        for (compression, name) in [
            (DeepCompression::None, "none"),
            (DeepCompression::Rle, "rle"),
            (DeepCompression::Zips, "zips"),
        ] {
            let t = std::time::Instant::now();
            let bytes = crate::export::deep::encode(image, compression, &Default::default())?;
            let encode_ms = t.elapsed().as_secs_f64() * 1e3;
            deep_files.push(DeepFile {
                source,
                compression: name,
                samples: image.samples(),
                bytes: bytes.len(),
                megapixels: frame.width as f64 * frame.height as f64 / 1e6,
                encode_ms,
            });
        }
    }

    // (e) Level of detail and culling.
    let lod = if config.wants("lod") {
        lod::run(renderer, &sizes, input, base, &mut *tick)?
    } else {
        lod::LodSuite::default()
    };

    let header = Header {
        adapter: renderer.gpu.describe(),
        commit,
        started,
        seconds: t.elapsed().as_secs_f64(),
        cpus: std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1),
        load: load_start.zip(crate::render::output::load_average()),
        groom: match input {
            Some(p) => p.display().to_string(),
            None => "<embedded grooms/hairball.ron>".into(),
        },
        sizes,
        quick: config.quick,
    };
    let report = Report {
        header,
        seed: seed_cases.into_iter().zip(rows).collect(),
        ladder,
        strands,
        resolutions,
        deep,
        deep_files,
        lod,
    };
    report::check_finite(&report)?;
    Ok(report)
}

/// Write the speed/accuracy guide to `path`, linking the plots `report::write_all` put in `plots_dir`; returns `path`.
/// A run of the `lod` suite alone rewrites only the guide's level-of-detail section when `path` exists.
pub fn write_tradeoffs(
    report: &Report,
    plots_dir: &std::path::Path,
    path: &std::path::Path,
) -> Result<PathBuf, BenchError> {
    let absolute = |p: &std::path::Path| std::fs::canonicalize(p).unwrap_or_else(|_| p.to_path_buf());
    let doc_dir = absolute(
        path.parent()
            .filter(|d| !d.as_os_str().is_empty())
            .unwrap_or(std::path::Path::new(".")),
    );
    let plots = absolute(plots_dir);
    let link = match plots.strip_prefix(&doc_dir) {
        Ok(rel) if rel.as_os_str().is_empty() => String::new(),
        Ok(rel) => format!("{}/", rel.display()),
        Err(_) => format!("{}/", plots.display()),
    };
    let old = std::fs::read_to_string(path).ok();
    let text = match old.as_deref() {
        // A lod-only run rewrites the level-of-detail section of the guide there and keeps the rest as it is.
        Some(old) if report.lod_only() => report::with_lod_section(old, &report::lod_section(report)),
        _ => {
            let mut text = report::tradeoffs(report, &link);
            let kept = |name: &str| old.as_deref().and_then(|old| crate::export::sections::find(old, name));
            // The ground-truth section `comb ground-truth table --tradeoffs` wrote is kept.
            if let Some(kept) = kept(crate::export::sections::GROUND_TRUTH) {
                text = crate::export::sections::splice(&text, crate::export::sections::GROUND_TRUTH, kept);
            }
            // So is the level-of-detail section of an earlier run, when this one did not run the suite.
            if let Some(kept) = kept(report::LOD_SECTION).filter(|_| report.lod.cases.is_empty()) {
                text = report::with_lod_section(&text, kept);
            }
            text
        }
    };
    crate::export::atomic::write_atomic(path, text.as_bytes()).map_err(|source| BenchError::Write {
        path: path.to_path_buf(),
        source,
    })?;
    Ok(path.to_path_buf())
}

/// The commit of the working directory, or "unknown" without git.
fn commit() -> String {
    let git = |args: &[&str]| {
        std::process::Command::new("git")
            .args(args)
            .output()
            .ok()
            .filter(|o| o.status.success())
    };
    match git(&["rev-parse", "--short", "HEAD"]) {
        Some(o) => {
            let hash = String::from_utf8_lossy(&o.stdout).trim().to_string();
            let dirty = git(&["status", "--porcelain", "--untracked-files=no"])
                .map(|o| !o.stdout.is_empty())
                .unwrap_or(false);
            if dirty {
                format!("{hash}-dirty")
            } else {
                hash
            }
        }
        None => "unknown".into(),
    }
}

/// The current UTC time as `YYYY-MM-DD HH:MM`.
fn utc_now() -> String {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_secs() as i64)
        .unwrap_or(0);
    let (days, rem) = (secs.div_euclid(86_400), secs.rem_euclid(86_400));
    // Civil date from days since 1970-01-01 (Howard Hinnant's algorithm).
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    format!("{year:04}-{month:02}-{day:02} {:02}:{:02}", rem / 3600, rem % 3600 / 60)
}

#[cfg(test)]
mod tests {
    #[test]
    fn utc_now_is_a_plausible_date() {
        let s = super::utc_now();
        assert_eq!(s.len(), 16, "{s}");
        let year: i32 = s[..4].parse().unwrap();
        assert!((2024..2200).contains(&year), "{s}");
    }
}
