//! The clap definitions: `comb`'s arguments in (their doc comments are `--help`), parsed subcommands out.

use crate::farm::frames::Frames;
use clap::{Args, Parser, Subcommand};
use std::path::PathBuf;

/// comb: groom files to baked guides, USD curves and (soon) rendered hair.
#[derive(Parser, Debug)]
#[command(name = "comb", version, about, long_about = None, propagate_version = true)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The groom-reading arguments every subcommand shares.
#[derive(Args, Debug, Clone, Default)]
pub struct GroomArgs {
    /// A groom (.ron) or baked guide file (.guides); the embedded default groom (grooms/hairball.ron) when omitted.
    pub input: Option<PathBuf>,
    /// Override a field, with the paths `comb schema` lists: --set strands.radius=0.002 --set light.position=(0,5,5). Repeatable; validated like the file.
    #[arg(long = "set", value_name = "PATH=VALUE")]
    pub overrides: Vec<String>,
}

/// Subcommands.
#[derive(Subcommand, Debug)]
pub enum Command {
    /// List every groom field: path, type, default, range, unit and description.
    Schema(SchemaArgs),
    /// Validate a groom or baked file and print its counts and estimated memory; exit 2 where `render` would refuse it.
    Check {
        /// The groom to read and its overrides.
        #[command(flatten)]
        groom: GroomArgs,
    },
    /// Place and grow guides from a groom's mesh and hair map, and write them as a baked guide file.
    Bake(BakeArgs),
    /// Render one frame on the GPU to a multi-part EXR (and optionally an sRGB PNG preview).
    Render(RenderArgs),
    /// Render frame ranges on a Slurm cluster: job arrays, their status, collecting and resubmitting missing frames, review movies.
    Farm {
        /// What to do.
        #[command(subcommand)]
        command: FarmCommand,
    },
    /// Re-render a groom to an EXR (and PNG) every time it, its mesh or its hair map is saved; invalid saves are logged and the old files kept.
    Watch(WatchArgs),
    /// Open the live viewer: the hair in a window with the seed's control panel; reloads the groom, its mesh and hair map on save; panel edits save back to the file; simulates the guides live with dynamics.enabled.
    #[command(
        after_help = "Controls: left-drag orbits the camera, the wheel zooms, right- or middle-drag pans, R resets the camera, Ctrl+S saves.\n\nWith dynamics.enabled the guides are simulated live, at the groom's fixed step (dynamics.substeps sub-steps of 1 / (dynamics.fps x substeps) a frame) in real time, starting paused at rest at animation.start_frame; the head follows the groom's animation (keyed scalp.translate / scalp.rotate, the scalp's glTF node animation) and the user's turn:\n  Space        play / pause\n  .            one frame (pauses)\n  Home         reset: the rest pose at the start frame, the head straight\n  arrow keys   turn the head 10 degrees (Left/Right: yaw, Up/Down: pitch)\n  Shift+drag   turn the head with the mouse (a plain drag orbits the camera)\n  0            the head straight again\nThe panel's Simulation section has the same buttons. A valid save restarts the simulation from rest; an invalid one keeps the last good groom and its simulation.\n\nCOMB_VIEW_TRACE=FILE appends one line per frame drawn with a simulation (frame, playing, head turn, camera yaw, a digest of the guides read back, their distance from the rest pose, a digest of the picture): the tests' hook."
    )]
    View(ViewArgs),
    /// Compare two EXR files part by part: RMSE, PSNR (peak 1.0) and max absolute error per channel.
    Compare(CompareArgs),
    /// Measure the speed/accuracy trade on this adapter: the seed's experiments, the accuracy ladder of every knob, scaling; CSV, Markdown and PNG plots out.
    Bench(BenchArgs),
    /// Score comb against an external path tracer: Blender Cycles renders the same shot (Blender's Python, tools/blender/cycles_ground_truth.py), or the ground-truth table of comb's configurations against it.
    GroundTruth {
        /// A Cycles frame of one shot, or the table.
        #[command(subcommand)]
        what: GroundTruthCommand,
    },
    /// The old name of `ground-truth` (still read, with a warning).
    #[command(hide = true)]
    Reference {
        /// As `ground-truth`.
        #[command(subcommand)]
        what: GroundTruthCommand,
    },
    /// Write guides (or, with --strands, interpolated strands) as USD BasisCurves (.usda).
    ExportUsd(ExportUsdArgs),
    /// Write guides (or, with --strands, interpolated strands) as an Alembic ICurves object (.abc).
    ExportAbc(ExportAbcArgs),
    /// Simulate the guides (dynamics section, the head's keyed motion) over a frame range and write them as time-sampled USD BasisCurves: a cache that `dynamics.cache` names for `render --frames` and `farm`.
    Simulate(SimulateArgs),
}

/// `comb simulate`'s arguments.
#[derive(Args, Debug)]
pub struct SimulateArgs {
    /// The groom to read and its overrides.
    #[command(flatten)]
    pub groom: GroomArgs,
    /// The frames: A-B (every frame from A to B is written; a list or step writes its whole span).
    #[arg(long, value_name = "A-B", value_parser = parse_frames, allow_hyphen_values = true)]
    pub frames: Frames,
    /// The cache to write (atomically), by its extension: USD's crate binary format (.usdc, a frame read by seeking to it) or USDA text with timeSamples (.usda).
    #[arg(short, long, value_name = "OUT.usdc")]
    pub output: PathBuf,
    /// Simulate on the CPU twin instead of the GPU.
    #[arg(long)]
    pub cpu: bool,
    /// Use the first adapter whose name contains this (also env COMB_ADAPTER).
    #[arg(long)]
    pub adapter: Option<String>,
}

/// `comb schema`'s arguments.
#[derive(Args, Debug)]
pub struct SchemaArgs {
    /// Print JSON instead of a table.
    #[arg(long, conflicts_with = "markdown")]
    pub json: bool,
    /// Print a Markdown table (docs/schema.md is this output).
    #[arg(long)]
    pub markdown: bool,
}

/// `comb bake`'s arguments.
#[derive(Args, Debug)]
pub struct BakeArgs {
    /// The groom to read and its overrides.
    #[command(flatten)]
    pub groom: GroomArgs,
    /// The baked guide file to write (atomically).
    #[arg(short, long, value_name = "OUT.guides")]
    pub output: PathBuf,
    /// Also write every interpolated strand (CPU twin) to this file (a baked file of the strands as guides).
    #[arg(long, value_name = "OUT.guides")]
    pub strands: Option<PathBuf>,
}

/// `comb render`'s arguments.
#[derive(Args, Debug)]
pub struct RenderArgs {
    /// The groom to read and its overrides.
    #[command(flatten)]
    pub groom: GroomArgs,
    /// The EXR to write (atomically): one named part per layer.
    #[arg(short, long, value_name = "OUT.exr")]
    pub output: PathBuf,
    /// Also write an sRGB PNG preview of the beauty layer.
    #[arg(long, value_name = "OUT.png")]
    pub png: Option<PathBuf>,
    /// Image width (overrides outputs.width; 1 ..= 16384).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=16384))]
    pub width: Option<u32>,
    /// Image height (overrides outputs.height; 1 ..= 16384).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=16384))]
    pub height: Option<u32>,
    /// EXR parts, comma separated: beauty, alpha, depth, peel.N, opacity.N, shadow, exact, crypto_guide, crypto_group, crypto_strand (Cryptomatte), deep (a deep EXR beside OUT.exr: OUT.deep.exr) (overrides outputs.layers).
    #[arg(long, value_delimiter = ',', value_name = "LIST")]
    pub layers: Option<Vec<String>>,
    /// Also write a deep EXR (OpenEXR 2 deep scanlines: every pixel's hair samples front to back, the scalp last) here; adds `deep` to the layers. outputs.deep_source picks exact (every fragment) or peel (the depth peel's layers); outputs.deep_compression its compression.
    #[arg(long, value_name = "OUT.deep.exr", conflicts_with = "frames")]
    pub deep: Option<PathBuf>,
    /// Print the time of every pass (GPU timestamps; wall clock where the adapter has none), also as a multiple of a bare flat-colour strip pass of the same strands timed alone (the raster floor).
    #[arg(long)]
    pub timings: bool,
    /// Print the frame plan (which passes run, on which rasterizer, and why), then every pass that ran with why and time.
    #[arg(long)]
    pub explain: bool,
    /// Use the first adapter whose name contains this (also env COMB_ADAPTER).
    #[arg(long)]
    pub adapter: Option<String>,
    /// Render a frame range of the groom's animation: 1-120, 1-120x5 (every 5th), 7, or 1,5,10-20; -o and --png then take a frame placeholder (out/t.####.exr or out/t.%04d.exr). Complete frames are skipped.
    // allow_hyphen_values: a range written `-5-3` is the value, and its error says why it is bad.
    #[arg(long, value_name = "RANGE", value_parser = parse_frames, conflicts_with = "explain", allow_hyphen_values = true)]
    pub frames: Option<Frames>,
    /// With --frames: re-render frames whose outputs are already complete.
    #[arg(long, requires = "frames")]
    pub force: bool,
}

/// `comb farm` subcommands.
#[derive(Subcommand, Debug)]
pub enum FarmCommand {
    /// Bake the groom once, write a Slurm job-array script (one array task per chunk of frames, each running `comb render` on its frames) into a job directory and submit it with sbatch.
    Slurm(SlurmArgs),
    /// Report a job's finished, failed, queued and missing frames.
    Status {
        /// The job directory (`comb farm slurm --dir`).
        dir: PathBuf,
        /// Wait up to this many seconds for queued and running tasks to end first.
        #[arg(long, value_name = "SECONDS")]
        wait: Option<u64>,
    },
    /// Report a job's frames, resubmit the failed and missing ones, and (once every frame is finished) make a review movie.
    Collect {
        /// The job directory.
        dir: PathBuf,
        /// Write the resubmission's script but do not submit it.
        #[arg(long)]
        dry_run: bool,
        /// When every frame is finished: an H.264 movie of the PNG previews (through ffmpeg), and a contact sheet beside it (MOVIE with .sheet.png); exit 1 while frames are not.
        #[arg(long, value_name = "OUT.mp4")]
        movie: Option<PathBuf>,
    },
}

/// `comb farm slurm`'s arguments.
#[derive(Args, Debug)]
pub struct SlurmArgs {
    /// The groom to read and its overrides (baked, with them, into the job's groom.guides).
    #[command(flatten)]
    pub groom: GroomArgs,
    /// The frames: 1-120, 1-120x5, 7, 1,5,10-20.
    #[arg(long, value_name = "RANGE", value_parser = parse_frames, allow_hyphen_values = true)]
    pub frames: Frames,
    /// The EXR pattern of the frames (out/t.####.exr or out/t.%04d.exr).
    #[arg(short, long, value_name = "OUT.####.exr")]
    pub output: PathBuf,
    /// The PNG preview pattern (default: DIR/preview/frame.####.png); the review movie is made from these.
    #[arg(long, value_name = "OUT.####.png")]
    pub png: Option<PathBuf>,
    /// Frames per array task (each task opens the device once and keeps the bake and interpolation across its frames).
    #[arg(long, default_value_t = 10, value_parser = clap::value_parser!(u32).range(1..=1_000_000))]
    pub chunk: u32,
    /// Slurm partition (default: the cluster's default).
    #[arg(long)]
    pub partition: Option<String>,
    /// CPUs each task asks for.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=4096))]
    pub cpus_per_task: u32,
    /// The job directory: manifest, baked groom, scripts, logs (default: the EXRs' directory + /farm).
    #[arg(long, value_name = "DIR")]
    pub dir: Option<PathBuf>,
    /// Image width (overrides outputs.width).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=16384))]
    pub width: Option<u32>,
    /// Image height (overrides outputs.height).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=16384))]
    pub height: Option<u32>,
    /// Write everything but do not run sbatch.
    #[arg(long)]
    pub dry_run: bool,
}

/// `comb watch`'s arguments.
#[derive(Args, Debug)]
pub struct WatchArgs {
    /// The groom to watch (a file) and its overrides.
    #[command(flatten)]
    pub groom: GroomArgs,
    /// The EXR to rewrite (atomically) on every valid save.
    #[arg(short, long, value_name = "OUT.exr")]
    pub output: PathBuf,
    /// Also rewrite an sRGB PNG preview.
    #[arg(long, value_name = "OUT.png")]
    pub png: Option<PathBuf>,
    /// EXR parts, comma separated (overrides outputs.layers).
    #[arg(long, value_delimiter = ',', value_name = "LIST")]
    pub layers: Option<Vec<String>>,
    /// Use the first adapter whose name contains this.
    #[arg(long)]
    pub adapter: Option<String>,
}

/// `comb view`'s arguments.
#[derive(Args, Debug)]
pub struct ViewArgs {
    /// The groom to view (a file, to reload and save; the embedded default when omitted) and its overrides (they start as unsaved edits).
    #[command(flatten)]
    pub groom: GroomArgs,
    /// Save what the window shows (panel included) as a PNG after the last frame, then exit.
    #[arg(long, value_name = "OUT.png")]
    pub screenshot: Option<PathBuf>,
    /// Exit after this many frames (default with --screenshot: 3); prints frame-time and reload medians.
    #[arg(long, value_name = "N")]
    pub frames: Option<u64>,
    /// Viewport width in pixels (the panel is added beside it).
    #[arg(long, default_value_t = 960)]
    pub width: u32,
    /// Viewport height in pixels.
    #[arg(long, default_value_t = 540)]
    pub height: u32,
    /// Use the first adapter whose name contains this (also env COMB_ADAPTER).
    #[arg(long)]
    pub adapter: Option<String>,
    /// Render the hair every frame (the frame rate is then the renderer's); by default only after a change.
    #[arg(long)]
    pub continuous: bool,
    /// After a change, go straight to the groom's own settings (by default a slow groom shows the preview preset's frame first, then its own settings when idle).
    #[arg(long)]
    pub no_progressive: bool,
}

/// `comb compare`'s arguments.
#[derive(Args, Debug)]
pub struct CompareArgs {
    /// The image to score.
    pub a: PathBuf,
    /// The image it is scored against.
    pub b: PathBuf,
    /// Only this part (e.g. beauty).
    #[arg(long)]
    pub layer: Option<String>,
}

/// `comb bench`'s arguments.
#[derive(Args, Debug)]
pub struct BenchArgs {
    /// The groom every case starts from and its overrides.
    #[command(flatten)]
    pub groom: GroomArgs,
    /// Tiny sizes (for CI): checks every number is finite and every file is written; timings are meaningless.
    #[arg(long)]
    pub quick: bool,
    /// Directory for timings.csv, errors.csv, bench.md and the PNG plots.
    #[arg(long, value_name = "DIR", default_value = "bench")]
    pub out: PathBuf,
    /// Also write the speed/accuracy guide (docs/TRADEOFFS.md), linking the plots in --out.
    #[arg(long, value_name = "FILE.md")]
    pub tradeoffs: Option<PathBuf>,
    /// Run only these suites (comma separated: seed, ladder, scaling, deep, lod); the others' tables stay empty.
    #[arg(long, value_delimiter = ',', value_parser = ["seed", "ladder", "scaling", "deep", "lod"])]
    pub only: Vec<String>,
    /// Use the first adapter whose name contains this (also env COMB_ADAPTER).
    #[arg(long)]
    pub adapter: Option<String>,
}

/// `comb ground-truth` subcommands.
#[derive(Subcommand, Debug)]
pub enum GroundTruthCommand {
    /// Render the groom's shot with Blender Cycles on the CPU (the same strands, camera, light and fibre model: Principled Hair BSDF, Chiang) to an EXR (`beauty`, linear premultiplied RGBA float), twice with two seeds: the mean is written, half their RMSE is printed as its noise floor; with --compare, comb's frame is scored against it.
    Cycles(CyclesArgs),
    /// The ground-truth table: grooms (the hairball, a blonde, a dark, and the two styled head grooms suzanne_long and suzanne_parting) x light transport levels, comb's presets and main knobs against Cycles: comb's time, Cycles' time, RMSE, PSNR, mean luminance ratio, noise floor. Written as Markdown, and into the ground-truth section of --tradeoffs.
    Table(TableArgs),
}

/// `comb ground-truth cycles`'s arguments.
#[derive(Args, Debug)]
pub struct CyclesArgs {
    /// The groom to read and its overrides.
    #[command(flatten)]
    pub groom: GroomArgs,
    /// The EXR to write (atomically).
    #[arg(short, long, value_name = "OUT.exr")]
    pub output: PathBuf,
    /// Samples per pixel of each seed.
    #[arg(long, default_value_t = 64, value_parser = clap::value_parser!(u32).range(1..=65536))]
    pub samples: u32,
    /// Light transport: direct (no shadows), shadows (direct + ray-traced shadows), full (multiple scattering, --bounces).
    #[arg(long, value_enum, default_value = "full")]
    pub level: crate::ground_truth::cycles::Level,
    /// Bounces of every kind at --level full.
    #[arg(long, default_value_t = 8, value_parser = clap::value_parser!(u32).range(1..=1024))]
    pub bounces: u32,
    /// Image width (overrides outputs.width).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=16384))]
    pub width: Option<u32>,
    /// Image height (overrides outputs.height).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=16384))]
    pub height: Option<u32>,
    /// Also render the groom with comb and print its RMSE, PSNR and mean luminance ratio against Cycles, beside the noise floor.
    #[arg(long)]
    pub compare: bool,
    /// Use the first adapter whose name contains this (with --compare).
    #[arg(long)]
    pub adapter: Option<String>,
}

/// `comb ground-truth table`'s arguments.
#[derive(Args, Debug)]
pub struct TableArgs {
    /// Small sizes and few samples (for CI: every number checked finite, the timings meaningless).
    #[arg(long)]
    pub quick: bool,
    /// The Markdown table to write.
    #[arg(short, long, value_name = "OUT.md", default_value = "bench/ground_truth.md")]
    pub output: PathBuf,
    /// Also replace the ground-truth section of this speed/accuracy guide (docs/TRADEOFFS.md).
    #[arg(long, value_name = "FILE.md")]
    pub tradeoffs: Option<PathBuf>,
    /// Use the first adapter whose name contains this.
    #[arg(long)]
    pub adapter: Option<String>,
}

/// `comb export-usd`'s arguments.
#[derive(Args, Debug)]
pub struct ExportUsdArgs {
    /// The groom to read and its overrides.
    #[command(flatten)]
    pub groom: GroomArgs,
    /// The .usda file to write (atomically).
    #[arg(short, long, value_name = "OUT.usda")]
    pub output: PathBuf,
    /// Export every interpolated strand instead of the guides.
    #[arg(long)]
    pub strands: bool,
    /// Also write the shot: the scalp mesh (UsdGeomMesh), the camera (UsdGeomCamera) and the light (UsdLuxSphereLight).
    #[arg(long)]
    pub scene: bool,
}

/// `comb export-abc`'s arguments.
#[derive(Args, Debug)]
pub struct ExportAbcArgs {
    /// The groom to read and its overrides.
    #[command(flatten)]
    pub groom: GroomArgs,
    /// The .abc file to write (atomically).
    #[arg(short, long, value_name = "OUT.abc")]
    pub output: PathBuf,
    /// Export every interpolated strand (linear curves) instead of the guides (Catmull-Rom).
    #[arg(long)]
    pub strands: bool,
}

/// clap's parser of `--frames`.
pub fn parse_frames(text: &str) -> Result<Frames, String> {
    Frames::parse(text)
}
