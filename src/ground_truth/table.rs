//! The ground-truth table: a renderer and a size (full or quick) in; comb's presets and main knobs on five grooms (the hairball, a blonde, a dark and two styled head grooms) at three light-transport levels, each scored against Blender Cycles (time, RMSE, PSNR, mean luminance ratio, Cycles' noise floor), as Markdown out.
//!
//! Every row is one comb configuration on one groom and level, rendered in this process (the median
//! of three frames' GPU passes and interpolation, as `comb bench` times them) and compared with one
//! Cycles render of the same shot (two seeds, `cycles.rs`). The physical model is on in every row
//! (Cycles has no other; it has no ambient term, and neither has comb's physical model). "The groom as its file is
//! written" is the row a user of the groom sees at full light transport.

use super::cycles::{self, CyclesError, CyclesFrame, Level};
use super::Score;
use crate::groom::{self, GroomError};
use crate::render::{GpuError, Layer, Renderer, Request};
use std::path::Path;

/// The name of the section `splice_into` replaces (export/sections.rs markers).
pub const SECTION: &str = crate::export::sections::GROUND_TRUTH;
const BEGIN: &str =
    "<!-- ground-truth:begin (written by comb ground-truth table --tradeoffs; comb bench --tradeoffs keeps it) -->";

/// Errors of a table run.
#[derive(Debug, thiserror::Error)]
pub enum TableError {
    /// A groom or an override is invalid.
    #[error(transparent)]
    Groom(#[from] GroomError),
    /// The GPU failed.
    #[error(transparent)]
    Gpu(#[from] GpuError),
    /// Cycles failed.
    #[error(transparent)]
    Cycles(#[from] CyclesError),
    /// A number is not finite.
    #[error("non-finite result: {0}")]
    NotFinite(String),
    /// A file could not be read or written.
    #[error("cannot update {0}: {1}")]
    Io(String, std::io::Error),
}

/// A groom of the table.
struct Subject {
    name: &'static str,
    file: &'static str,
    overrides: &'static [&'static str],
}

const SUBJECTS: [Subject; 5] = [
    Subject {
        name: "hairball",
        file: "grooms/hairball.ron",
        overrides: &[],
    },
    Subject {
        name: "blonde hairball",
        file: "grooms/hairball.ron",
        overrides: &[
            "shading.absorption=melanin",
            "shading.eumelanin=0.3",
            "shading.pheomelanin=0.1",
        ],
    },
    Subject {
        name: "dark hairball",
        file: "grooms/hairball.ron",
        overrides: &["shading.absorption=melanin", "shading.eumelanin=8"],
    },
    Subject {
        name: "suzanne_long (styled)",
        file: "grooms/suzanne_long.ron",
        overrides: &[],
    },
    Subject {
        name: "suzanne_parting (styled)",
        file: "grooms/suzanne_parting.ron",
        overrides: &[],
    },
];

/// One comb configuration: a label and its overrides (on top of the physical model and the level's light transport).
struct Config {
    label: &'static str,
    overrides: &'static [&'static str],
}

fn configs(level: Level) -> Vec<Config> {
    let c = |label, overrides| Config { label, overrides };
    let mut rows = match level {
        Level::Direct => vec![
            c("the groom's own settings", &[][..]),
            c("fragment-rate shading", &["shading.rate=fragment"][..]),
            c(
                "depth peel, 8 layers",
                &["transparency.method=depth_peel", "transparency.layers=8"][..],
            ),
            c(
                "weighted blended transparency",
                &["transparency.method=weighted_blended"][..],
            ),
            c("exact transparency", &["transparency.method=exact"][..]),
        ],
        Level::Shadows => vec![
            c("the groom's own settings (transmittance from strand opacity)", &[][..]),
            c(
                "the seed's shadows.intensity = 10",
                &["shadows.transmittance=intensity", "shadows.intensity=10"][..],
            ),
            c(
                "weighted blended transparency",
                &["transparency.method=weighted_blended"][..],
            ),
            c("exact transparency", &["transparency.method=exact"][..]),
        ],
        Level::Full => vec![
            c("the groom as its file is written", &[][..]),
            c("no multiple scattering", &["shading.multiple_scattering=off"][..]),
            c("dual scattering", &["shading.multiple_scattering=dual"][..]),
            c(
                "dual scattering, weighted blended transparency",
                &[
                    "shading.multiple_scattering=dual",
                    "transparency.method=weighted_blended",
                ][..],
            ),
            c(
                "dual scattering, exact transparency",
                &["shading.multiple_scattering=dual", "transparency.method=exact"][..],
            ),
        ],
    };
    let presets: &[(&'static str, &'static [&'static str])] = match level {
        Level::Full => &[
            (
                "preset preview, dual scattering",
                &["preset=preview", "shading.multiple_scattering=dual"],
            ),
            (
                "preset lookdev, dual scattering",
                &["preset=lookdev", "shading.multiple_scattering=dual"],
            ),
            (
                "preset final, dual scattering",
                &["preset=final", "shading.multiple_scattering=dual"],
            ),
        ],
        _ => &[
            ("preset preview", &["preset=preview"]),
            ("preset lookdev", &["preset=lookdev"]),
            ("preset final", &["preset=final"]),
        ],
    };
    rows.extend(presets.iter().map(|&(label, overrides)| c(label, overrides)));
    rows
}

/// Sizes of a run.
struct Sizes {
    width: u32,
    height: u32,
    samples: u32,
    bounces: u32,
    /// Extra overrides (the quick run's fewer strands).
    overrides: &'static [&'static str],
    frames: usize,
}

impl Sizes {
    fn new(quick: bool) -> Sizes {
        if quick {
            Sizes {
                width: 64,
                height: 36,
                samples: 4,
                bounces: 4,
                overrides: &["guides.count=60", "strands.per_guide=4"],
                frames: 1,
            }
        } else {
            Sizes {
                width: 320,
                height: 180,
                samples: 64,
                bounces: 8,
                overrides: &[],
                frames: 3,
            }
        }
    }
}

/// One row.
pub struct Row {
    /// The groom.
    pub groom: String,
    /// Light transport.
    pub level: Level,
    /// comb's configuration.
    pub config: String,
    /// comb's frame time (ms, median).
    pub comb_ms: f64,
    /// The score against Cycles.
    pub score: Score,
}

/// One Cycles shot.
pub struct Shot {
    /// The groom.
    pub groom: String,
    /// Light transport.
    pub level: Level,
    /// The reference.
    pub reference: CyclesFrame,
}

/// A finished table.
pub struct Table {
    /// The adapter comb ran on.
    pub adapter: String,
    /// Image size.
    pub size: (u32, u32),
    /// Bounces at the full level.
    pub bounces: u32,
    /// Every Cycles render.
    pub shots: Vec<Shot>,
    /// Every comb row.
    pub rows: Vec<Row>,
    /// Wall time of the run (s).
    pub seconds: f64,
    /// The 1-minute load average at the start and the end (the machine's other work slows both renderers).
    pub load: (f32, f32),
}

/// The settings that make comb compute what Cycles computes at `level` (no shadows, no multiple scattering, ...).
pub fn level_overrides(level: Level) -> &'static [&'static str] {
    match level {
        Level::Direct => &["shadows.enabled=false", "shading.multiple_scattering=off"],
        Level::Shadows => &["shadows.enabled=true", "shading.multiple_scattering=off"],
        Level::Full => &["shadows.enabled=true"],
    }
}

fn open(subject: &Subject, sizes: &Sizes, extra: &[&str]) -> Result<groom::Scene, GroomError> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(subject.file);
    let size = [
        format!("outputs.width={}", sizes.width),
        format!("outputs.height={}", sizes.height),
    ];
    let all: Vec<String> = ["shading.model=physical"]
        .iter()
        .chain(subject.overrides)
        .chain(sizes.overrides)
        .chain(extra)
        .map(|s| s.to_string())
        .chain(size)
        .collect();
    groom::scene(groom::open(Some(&path), &all)?)
}

/// Median frame time of `frames` frames after a warm-up frame (ms; the warm-up's own passes when it took over 5 s or `frames = 0`), and the last frame's beauty.
pub fn render(r: &Renderer, scene: &groom::Scene, frames: usize) -> Result<(f64, Vec<f32>), TableError> {
    let g = &scene.loaded.groom;
    let req = Request {
        width: g.outputs.width,
        height: g.outputs.height,
        layers: vec![Layer::Beauty],
        floor: false,
    };
    let mut times = vec![];
    let mut beauty = vec![];
    // One warm-up frame (pipelines compile; the frame's own passes leave the compile out), then the timed ones. A
    // warm-up of over 5 s (exact transparency on lavapipe) is the one timed frame.
    let mut want = frames;
    let mut i = 0;
    while i <= want {
        let t = std::time::Instant::now();
        let (prepared, interpolate) = r.prepare(scene)?;
        let frame = r.render(g, &prepared, &req)?;
        if i == 0 && t.elapsed().as_secs_f64() > 5.0 {
            want = 0;
        }
        if i > 0 || want == 0 {
            times.push(interpolate.ms + frame.counted_ms());
        }
        beauty = frame.layer(&Layer::Beauty).unwrap_or(&[]).to_vec();
        i += 1;
    }
    times.sort_by(f64::total_cmp);
    Ok((times[times.len() / 2], beauty))
}

/// Run the table. `tick` is told what was just done.
pub fn run(r: &Renderer, quick: bool, tick: &mut dyn FnMut(&str)) -> Result<Table, TableError> {
    let t = std::time::Instant::now();
    let sizes = Sizes::new(quick);
    let mut table = Table {
        adapter: r.gpu.describe(),
        size: (sizes.width, sizes.height),
        bounces: sizes.bounces,
        shots: vec![],
        rows: vec![],
        seconds: 0.0,
        load: (crate::render::output::load_average().unwrap_or(f32::NAN), 0.0),
    };
    for subject in &SUBJECTS {
        for level in [Level::Direct, Level::Shadows, Level::Full] {
            let scene = open(subject, &sizes, level_overrides(level))?;
            let settings = cycles::Settings {
                samples: sizes.samples,
                level,
                bounces: sizes.bounces,
                width: sizes.width,
                height: sizes.height,
            };
            let reference = cycles::render(&scene, &settings)?;
            tick(&format!(
                "cycles: {} / {}: {:.1} s per seed, noise floor {:.5}",
                subject.name,
                level.name(),
                reference.seconds.first().copied().unwrap_or(f64::NAN),
                reference.noise_rmse
            ));
            for config in configs(level) {
                let extra: Vec<&str> = level_overrides(level).iter().chain(config.overrides).copied().collect();
                let scene = open(subject, &sizes, &extra)?;
                let (comb_ms, beauty) = render(r, &scene, sizes.frames)?;
                let score = super::score(&beauty, &reference.rgba);
                if !(score.rmse.is_finite() && score.luminance_ratio.is_finite() && comb_ms.is_finite()) {
                    return Err(TableError::NotFinite(format!(
                        "{} / {} / {}: {score:?}, {comb_ms} ms",
                        subject.name,
                        level.name(),
                        config.label
                    )));
                }
                tick(&format!(
                    "  {}: {comb_ms:.1} ms, RMSE {:.5}, ratio {:.3}",
                    config.label, score.rmse, score.luminance_ratio
                ));
                table.rows.push(Row {
                    groom: subject.name.into(),
                    level,
                    config: config.label.into(),
                    comb_ms,
                    score,
                });
            }
            table.shots.push(Shot {
                groom: subject.name.into(),
                level,
                reference,
            });
        }
    }
    table.seconds = t.elapsed().as_secs_f64();
    table.load.1 = crate::render::output::load_average().unwrap_or(f32::NAN);
    Ok(table)
}

impl Table {
    /// The table as Markdown, between the splice markers.
    pub fn markdown(&self) -> String {
        let mut s = String::new();
        s.push_str(&format!(
            "{BEGIN}\n## Against a path tracer: Blender Cycles as ground truth\n\n"
        ));
        let blender = self
            .shots
            .first()
            .map(|s| s.reference.blender.clone())
            .unwrap_or_default();
        let samples = self.shots.first().map(|s| s.reference.samples).unwrap_or(0);
        s.push_str(&format!(
            "Made by `comb ground-truth table --tradeoffs docs/TRADEOFFS.md` ({:.0} s, load average {:.1} at the start and {:.1} at the end) on {}, against Blender {blender} Cycles on the CPU: \
             {}x{}, {samples} samples per pixel x 2 seeds per shot, {} bounces at the multiple-scattering level. \
             Cycles renders the same strands (comb's CPU twin), camera, point light (no falloff) and fibre (Principled Hair BSDF, model Chiang: \
             Roughness = beta_m, Radial Roughness = beta_n, IOR = eta, Offset = -alpha, comb's absorption coefficient, Coat = 0), \
             each strand o x hair + (1 - o) x transparent; the scalp a diffuse surface with comb's smooth normals, UVs and material (albedo its colour under the physical model); its reference is the mean of the two seeds and its **noise floor** is half their RMSE: \
             an RMSE near the floor is no measured difference. comb's physical model has no ambient term, and dual scattering is its default; \
             \"the groom's own settings\" and \"the groom as its file is written\" are grooms/hairball.ron's (depth peeling, 3 layers, strand opacity 0.7; the physical model) for the hairballs and \
             the head grooms' files (depth peeling, 4 layers, opaque strands, dual scattering). \
             comb's time is the median frame (interpolation + every pass, GPU timestamps) on this adapter; Cycles' is one seed's render. \
             The ratio is comb's mean luminance over Cycles'.\n\n",
            self.seconds, self.load.0, self.load.1, self.adapter, self.size.0, self.size.1, self.bounces
        ));
        s.push_str(&self.summary());
        for shot in &self.shots {
            let cycles_s = shot.reference.seconds.first().copied().unwrap_or(f64::NAN);
            s.push_str(&format!(
                "### {}, {}\n\nCycles: {:.2} s per seed, noise floor RMSE {:.5}.\n\n| comb configuration | comb ms | Cycles / comb time | RMSE | PSNR dB | luminance ratio |\n|---|---:|---:|---:|---:|---:|\n",
                shot.groom,
                shot.level.name(),
                cycles_s,
                shot.reference.noise_rmse
            ));
            let rows: Vec<&Row> = self
                .rows
                .iter()
                .filter(|r| r.groom == shot.groom && r.level == shot.level)
                .collect();
            let best = rows.iter().map(|r| r.score.rmse).fold(f64::INFINITY, f64::min);
            for r in rows {
                let mark = if r.score.rmse == best { "**" } else { "" };
                s.push_str(&format!(
                    "| {} | {:.1} | {} | {mark}{:.5}{mark} | {:.2} | {:.3} |\n",
                    r.config,
                    r.comb_ms,
                    speed(cycles_s * 1e3 / r.comb_ms),
                    r.score.rmse,
                    r.score.psnr_db,
                    r.score.luminance_ratio
                ));
            }
            s.push('\n');
        }
        s.push_str(&crate::export::sections::end(SECTION));
        s.push('\n');
        s
    }
}

/// A time ratio: whole numbers from 10, two decimals below.
fn speed(x: f64) -> String {
    if x >= 10.0 {
        format!("{x:.0}x")
    } else {
        format!("{x:.2}x")
    }
}

impl Table {
    fn row(&self, groom: &str, level: Level, config: &str) -> Option<&Row> {
        self.rows
            .iter()
            .find(|r| r.groom == groom && r.level == level && r.config == config)
    }

    fn cycles_seconds(&self, groom: &str, level: Level) -> f64 {
        self.shots
            .iter()
            .find(|s| s.groom == groom && s.level == level)
            .and_then(|s| s.reference.seconds.first().copied())
            .unwrap_or(f64::NAN)
    }

    /// What the rows say, per groom: the gaps this table was built to measure, with this run's numbers.
    fn summary(&self) -> String {
        let mut s = String::from("What this run measured (luminance ratio comb / Cycles; RMSE):\n\n");
        let fmt = |r: Option<&Row>| {
            r.map(|r| format!("{:.3} ({:.5})", r.score.luminance_ratio, r.score.rmse))
                .unwrap_or_else(|| "-".into())
        };
        for subject in &SUBJECTS {
            let g = subject.name;
            let best = self
                .rows
                .iter()
                .filter(|r| r.groom == g && r.level == Level::Full)
                .min_by(|a, b| a.score.rmse.total_cmp(&b.score.rmse));
            let final_dual = self.row(g, Level::Full, "preset final, dual scattering");
            s.push_str(&format!(
                concat!(
                    "- **{}**: shadowed direct light with transmittance from strand opacity {}, with the seed's k = 10 {}; ",
                    "against full multiple scattering, the groom as its file is written {}, no multiple scattering {}, dual scattering {}, ",
                    "dual with weighted blended transparency {}, preset final with dual scattering {} at {:.0} ms against Cycles' {:.1} s ",
                    "per seed (Cycles / comb time {:.3}); lowest RMSE: {}.\n"
                ),
                g,
                fmt(self.row(g, Level::Shadows, "the groom's own settings (transmittance from strand opacity)")),
                fmt(self.row(g, Level::Shadows, "the seed's shadows.intensity = 10")),
                fmt(self.row(g, Level::Full, "the groom as its file is written")),
                fmt(self.row(g, Level::Full, "no multiple scattering")),
                fmt(self.row(g, Level::Full, "dual scattering")),
                fmt(self.row(g, Level::Full, "dual scattering, weighted blended transparency")),
                fmt(final_dual),
                final_dual.map(|r| r.comb_ms).unwrap_or(f64::NAN),
                self.cycles_seconds(g, Level::Full),
                self.cycles_seconds(g, Level::Full) * 1e3 / final_dual.map(|r| r.comb_ms).unwrap_or(f64::NAN),
                best.map(|r| r.config.as_str()).unwrap_or("-"),
            ));
        }
        s.push('\n');
        s
    }
}

/// Replace the ground-truth section of `path` with `section` (appended when the file has none; a missing file is made).
pub fn splice_into(path: &Path, section: &str) -> Result<(), TableError> {
    let old = match std::fs::read_to_string(path) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => String::new(),
        read => read.map_err(|e| TableError::Io(path.display().to_string(), e))?,
    };
    let text = crate::export::sections::splice(&old, SECTION, section);
    crate::export::atomic::write_atomic(path, text.as_bytes())
        .map_err(|e| TableError::Io(path.display().to_string(), e))
}
