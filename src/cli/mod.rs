//! The command line: arguments in, a validated groom and one library call per subcommand, an exit code out.

use crate::export::curves::{guide_curves, strand_curves, strands_as_baked};
use crate::export::usd;
use crate::groom::{self, load, schema, GroomError, Input, Scene};
use crate::render::output::{
    gpu_memory_estimate, pass_report, render_request, render_to_files, write_file as write, write_files,
};
use clap::{Args, Parser, Subcommand};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

mod farm;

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
    Schema {
        /// Print JSON instead of a table.
        #[arg(long, conflicts_with = "markdown")]
        json: bool,
        /// Print a Markdown table (docs/schema.md is this output).
        #[arg(long)]
        markdown: bool,
    },
    /// Validate a groom or baked file and print its counts and estimated memory; exit 2 where `render` would refuse it.
    Check {
        /// The groom to read and its overrides.
        #[command(flatten)]
        groom: GroomArgs,
    },
    /// Place and grow guides from a groom's mesh and hair map, and write them as a baked guide file.
    Bake {
        /// The groom to read and its overrides.
        #[command(flatten)]
        groom: GroomArgs,
        /// The baked guide file to write (atomically).
        #[arg(short, long, value_name = "OUT.guides")]
        output: PathBuf,
        /// Also write every interpolated strand (CPU twin) to this file (a baked file of the strands as guides).
        #[arg(long, value_name = "OUT.guides")]
        strands: Option<PathBuf>,
    },
    /// Render one frame on the GPU to a multi-part EXR (and optionally an sRGB PNG preview).
    Render {
        /// The groom to read and its overrides.
        #[command(flatten)]
        groom: GroomArgs,
        /// The EXR to write (atomically): one named part per layer.
        #[arg(short, long, value_name = "OUT.exr")]
        output: PathBuf,
        /// Also write an sRGB PNG preview of the beauty layer.
        #[arg(long, value_name = "OUT.png")]
        png: Option<PathBuf>,
        /// Image width (overrides outputs.width; 1 ..= 16384).
        #[arg(long, value_parser = clap::value_parser!(u32).range(1..=16384))]
        width: Option<u32>,
        /// Image height (overrides outputs.height; 1 ..= 16384).
        #[arg(long, value_parser = clap::value_parser!(u32).range(1..=16384))]
        height: Option<u32>,
        /// EXR parts, comma separated: beauty, alpha, depth, peel.N, opacity.N, shadow, reference, crypto_guide, crypto_group, crypto_strand (Cryptomatte), deep (a deep EXR beside OUT.exr: OUT.deep.exr) (overrides outputs.layers).
        #[arg(long, value_delimiter = ',', value_name = "LIST")]
        layers: Option<Vec<String>>,
        /// Also write a deep EXR (OpenEXR 2 deep scanlines: every pixel's hair samples front to back, the scalp last) here; adds `deep` to the layers. outputs.deep_source picks exact (every fragment) or peel (the depth peel's layers); outputs.deep_compression its compression.
        #[arg(long, value_name = "OUT.deep.exr", conflicts_with = "frames")]
        deep: Option<PathBuf>,
        /// Print the time of every pass (GPU timestamps; wall clock where the adapter has none), also as a multiple of a bare flat-colour strip pass of the same strands timed alone (the raster floor).
        #[arg(long)]
        timings: bool,
        /// Print the frame plan (which passes run, on which rasterizer, and why), then every pass that ran with why and time.
        #[arg(long)]
        explain: bool,
        /// Use the first adapter whose name contains this (also env COMB_ADAPTER).
        #[arg(long)]
        adapter: Option<String>,
        /// Render a frame range of the groom's animation: 1-120, 1-120x5 (every 5th), 7, or 1,5,10-20; -o and --png then take a frame placeholder (out/t.####.exr or out/t.%04d.exr). Complete frames are skipped.
        #[arg(long, value_name = "RANGE", value_parser = farm::parse_frames, conflicts_with = "explain")]
        frames: Option<crate::farm::frames::Frames>,
        /// With --frames: re-render frames whose outputs are already complete.
        #[arg(long, requires = "frames")]
        force: bool,
    },
    /// Render frame ranges on a Slurm cluster: job arrays, their status, collecting and resubmitting missing frames, review movies.
    Farm {
        /// What to do.
        #[command(subcommand)]
        command: farm::FarmCommand,
    },
    /// Re-render a groom to an EXR (and PNG) every time it, its mesh or its hair map is saved; invalid saves are logged and the old files kept.
    Watch {
        /// The groom to watch (a file) and its overrides.
        #[command(flatten)]
        groom: GroomArgs,
        /// The EXR to rewrite (atomically) on every valid save.
        #[arg(short, long, value_name = "OUT.exr")]
        output: PathBuf,
        /// Also rewrite an sRGB PNG preview.
        #[arg(long, value_name = "OUT.png")]
        png: Option<PathBuf>,
        /// EXR parts, comma separated (overrides outputs.layers).
        #[arg(long, value_delimiter = ',', value_name = "LIST")]
        layers: Option<Vec<String>>,
        /// Use the first adapter whose name contains this.
        #[arg(long)]
        adapter: Option<String>,
    },
    /// Open the live viewer: the hair in a window with the seed's control panel; reloads the groom, its mesh and hair map on save; panel edits save back to the file.
    View {
        /// The groom to view (a file, to reload and save; the embedded default when omitted) and its overrides (they start as unsaved edits).
        #[command(flatten)]
        groom: GroomArgs,
        /// Save what the window shows (panel included) as a PNG after the last frame, then exit.
        #[arg(long, value_name = "OUT.png")]
        screenshot: Option<PathBuf>,
        /// Exit after this many frames (default with --screenshot: 3); prints frame-time and reload medians.
        #[arg(long, value_name = "N")]
        frames: Option<u64>,
        /// Viewport width in pixels (the panel is added beside it).
        #[arg(long, default_value_t = 960)]
        width: u32,
        /// Viewport height in pixels.
        #[arg(long, default_value_t = 540)]
        height: u32,
        /// Use the first adapter whose name contains this (also env COMB_ADAPTER).
        #[arg(long)]
        adapter: Option<String>,
        /// Render the hair every frame (the frame rate is then the renderer's); by default only after a change.
        #[arg(long)]
        continuous: bool,
        /// After a change, go straight to the groom's own settings (by default a slow groom shows the preview preset's frame first, then its own settings when idle).
        #[arg(long)]
        no_progressive: bool,
    },
    /// Compare two EXR files part by part: RMSE, PSNR (peak 1.0) and max absolute error per channel.
    Compare {
        /// The image to score.
        a: PathBuf,
        /// The reference.
        b: PathBuf,
        /// Only this part (e.g. beauty).
        #[arg(long)]
        layer: Option<String>,
    },
    /// Measure the speed/accuracy trade on this adapter: the seed's experiments, the accuracy ladder of every knob, scaling; CSV, Markdown and PNG plots out.
    Bench {
        /// The groom every case starts from and its overrides.
        #[command(flatten)]
        groom: GroomArgs,
        /// Tiny sizes (for CI): checks every number is finite and every file is written; timings are meaningless.
        #[arg(long)]
        quick: bool,
        /// Directory for timings.csv, errors.csv, bench.md and the PNG plots.
        #[arg(long, value_name = "DIR", default_value = "bench")]
        out: PathBuf,
        /// Also write the speed/accuracy guide (docs/TRADEOFFS.md), linking the plots in --out.
        #[arg(long, value_name = "FILE.md")]
        tradeoffs: Option<PathBuf>,
        /// Run only these suites (comma separated: seed, ladder, scaling, deep); the others' tables stay empty.
        #[arg(long, value_delimiter = ',', value_parser = ["seed", "ladder", "scaling", "deep"])]
        only: Vec<String>,
        /// Use the first adapter whose name contains this (also env COMB_ADAPTER).
        #[arg(long)]
        adapter: Option<String>,
    },
    /// Score comb against an external path tracer: Blender Cycles renders the same shot (Blender's Python, tools/blender/cycles_reference.py), or the ground-truth table of comb's configurations against it.
    Reference {
        /// Which reference.
        #[command(subcommand)]
        what: ReferenceCommand,
    },
    /// Write guides (or, with --strands, interpolated strands) as USD BasisCurves (.usda).
    ExportUsd {
        /// The groom to read and its overrides.
        #[command(flatten)]
        groom: GroomArgs,
        /// The .usda file to write (atomically).
        #[arg(short, long, value_name = "OUT.usda")]
        output: PathBuf,
        /// Export every interpolated strand instead of the guides.
        #[arg(long)]
        strands: bool,
        /// Also write the shot: the scalp mesh (UsdGeomMesh), the camera (UsdGeomCamera) and the light (UsdLuxSphereLight).
        #[arg(long)]
        scene: bool,
    },
}

/// `comb reference` subcommands.
#[derive(Subcommand, Debug)]
pub enum ReferenceCommand {
    /// Render the groom's shot with Blender Cycles on the CPU (the same strands, camera, light and fibre model: Principled Hair BSDF, Chiang) to an EXR (`beauty`, linear premultiplied RGBA float), twice with two seeds: the mean is written, half their RMSE is printed as its noise floor; with --compare, comb's frame is scored against it.
    Cycles {
        /// The groom to read and its overrides.
        #[command(flatten)]
        groom: GroomArgs,
        /// The EXR to write (atomically).
        #[arg(short, long, value_name = "OUT.exr")]
        output: PathBuf,
        /// Samples per pixel of each seed.
        #[arg(long, default_value_t = 64, value_parser = clap::value_parser!(u32).range(1..=65536))]
        samples: u32,
        /// Light transport: direct (no shadows), shadows (direct + ray-traced shadows), full (multiple scattering, --bounces).
        #[arg(long, value_enum, default_value = "full")]
        level: crate::reference::cycles::Level,
        /// Bounces of every kind at --level full.
        #[arg(long, default_value_t = 8, value_parser = clap::value_parser!(u32).range(1..=1024))]
        bounces: u32,
        /// Image width (overrides outputs.width).
        #[arg(long, value_parser = clap::value_parser!(u32).range(1..=16384))]
        width: Option<u32>,
        /// Image height (overrides outputs.height).
        #[arg(long, value_parser = clap::value_parser!(u32).range(1..=16384))]
        height: Option<u32>,
        /// Also render the groom with comb and print its RMSE, PSNR and mean luminance ratio against Cycles, beside the noise floor.
        #[arg(long)]
        compare: bool,
        /// Use the first adapter whose name contains this (with --compare).
        #[arg(long)]
        adapter: Option<String>,
    },
    /// The ground-truth table: grooms (the hairball, a blonde, a dark and a styled head groom) x light transport levels, comb's presets and main knobs against Cycles: comb's time, Cycles' time, RMSE, PSNR, mean luminance ratio, noise floor. Written as Markdown, and into the ground-truth section of --tradeoffs.
    Table {
        /// Small sizes and few samples (for CI: every number checked finite, the timings meaningless).
        #[arg(long)]
        quick: bool,
        /// The Markdown table to write.
        #[arg(short, long, value_name = "OUT.md", default_value = "bench/ground_truth.md")]
        output: PathBuf,
        /// Also replace the ground-truth section of this speed/accuracy guide (docs/TRADEOFFS.md).
        #[arg(long, value_name = "FILE.md")]
        tradeoffs: Option<PathBuf>,
        /// Use the first adapter whose name contains this.
        #[arg(long)]
        adapter: Option<String>,
    },
}

/// Parse arguments, run, map errors to exit codes (2: bad input, 1: other failure).
pub fn main() -> ExitCode {
    // Before any thread starts: SIGINT / SIGTERM remove temp files in flight, and the Vulkan driver gets a usable
    // runtime directory (it prints an error for a missing one).
    crate::export::atomic::on_termination();
    private_runtime_dir();
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            let _ = e.print();
            return ExitCode::from(if e.use_stderr() { 2 } else { 0 });
        }
    };
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            // A cause whose text the message already holds (a `#[source]` shown in its parent's text) is not repeated.
            let mut shown = e.to_string();
            for cause in e.chain().skip(1).map(|c| c.to_string()) {
                if !shown.contains(&cause) {
                    eprintln!("  caused by: {cause}");
                    shown.push_str(&cause);
                }
            }
            ExitCode::from(exit_code(&e))
        }
    }
}

/// Point `XDG_RUNTIME_DIR` at a private 0700 directory (in the temp dir, per user) when it is missing or unusable.
fn private_runtime_dir() {
    use std::os::unix::fs::{MetadataExt, PermissionsExt};
    // SAFETY: getuid has no preconditions.
    let uid = unsafe { libc::getuid() };
    let usable =
        |dir: &Path| std::fs::metadata(dir).is_ok_and(|m| m.is_dir() && m.uid() == uid && m.mode() & 0o077 == 0);
    if std::env::var_os("XDG_RUNTIME_DIR").is_some_and(|d| usable(Path::new(&d))) {
        return;
    }
    let dir = std::env::temp_dir().join(format!("comb-runtime-{uid}"));
    let _ = std::fs::create_dir(&dir);
    let _ = std::fs::set_permissions(&dir, std::fs::Permissions::from_mode(0o700));
    if usable(&dir) {
        // Single-threaded still (called first in main): nothing reads the environment concurrently.
        std::env::set_var("XDG_RUNTIME_DIR", &dir);
    }
}

/// 2 when the error is the user's input (a groom, an asset, a refused output path, a farm job directory that is not one), 1 otherwise.
pub fn exit_code(e: &anyhow::Error) -> u8 {
    let bad_job = |c: &(dyn std::error::Error + 'static)| {
        matches!(
            c.downcast_ref::<crate::farm::slurm::FarmError>(),
            Some(crate::farm::slurm::FarmError::BadJob(..))
        )
    };
    let input = |c: &(dyn std::error::Error + 'static)| {
        c.downcast_ref::<GroomError>().is_some()
            || c.downcast_ref::<crate::export::atomic::OutputError>().is_some()
            || bad_job(c)
    };
    if e.chain().any(input) {
        2
    } else {
        1
    }
}

/// Run a parsed command line.
pub fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Schema { json, markdown } => {
            print!(
                "{}",
                if json {
                    schema_json()
                } else if markdown {
                    schema_markdown()
                } else {
                    schema_table()
                }
            );
            Ok(())
        }
        Command::Check { groom } => {
            let input = open(&groom)?;
            let loaded = input.groom();
            groom::load_mesh(loaded)?;
            if let Input::Groom(_) = input {
                groom::load_hair_map(loaded)?;
            }
            // Imported guides are counted by reading (and binding) the file: a bad curves file fails `check` too.
            let guides = match &input {
                Input::Groom(g) if g.groom.guides.source.is_some() => {
                    bake_scene(Input::Groom(g.clone()))?.guides.count()
                }
                _ => input.guide_count(),
            };
            print!("{}", check_report(&input, guides));
            // What `render` would refuse, `check` refuses too.
            crate::render::output::preflight(&loaded.groom, guides, &loaded.origin.display_name(), None)?;
            if let Some(peak) = crate::render::output::peak_memory() {
                println!(
                    "peak memory of this check (read, bake, bind): {:.1} MiB",
                    peak as f64 / (1 << 20) as f64
                );
            }
            Ok(())
        }
        Command::Bake { groom, output, strands } => {
            let input = open(&groom)?;
            check_outputs(&[Some(&output), strands.as_ref()], &groom, input.groom())?;
            if strands.is_some() {
                crate::render::output::preflight_strands(
                    &input.groom().groom,
                    input.guide_count(),
                    &input.groom().origin.display_name(),
                )?;
            }
            let scene = bake_scene(input)?;
            let guides = groom::baked::encode(&groom::to_baked(&scene));
            let strand_bytes = strands
                .as_ref()
                .map(|_| groom::baked::encode(&strands_as_baked(&scene)));
            let mut files: Vec<(&Path, &[u8])> = vec![(&output, &guides)];
            if let (Some(path), Some(bytes)) = (&strands, &strand_bytes) {
                files.push((path, bytes));
            }
            write_files(&files)?;
            eprintln!(
                "baked {} guides x {} control points -> {}",
                scene.guides.count(),
                scene.guides.control_points,
                output.display()
            );
            Ok(())
        }
        Command::Farm { command } => farm::run(command),
        Command::Render {
            mut groom,
            output,
            png,
            width,
            height,
            layers,
            deep,
            timings,
            explain,
            adapter,
            frames,
            force,
        } => {
            if let Some(w) = width {
                groom.overrides.push(format!("outputs.width={w}"));
            }
            if let Some(h) = height {
                groom.overrides.push(format!("outputs.height={h}"));
            }
            if let Some(l) = layers {
                groom.overrides.push(format!("outputs.layers={}", l.join(",")));
            }
            let mut input = open(&groom)?;
            if deep.is_some() {
                let outputs = &mut input.groom_mut().groom.outputs;
                if !outputs.layers.iter().any(|l| l.trim() == "deep") {
                    outputs.layers.push("deep".into());
                }
            }
            if let Some(frames) = frames {
                return farm::render_frames(
                    input,
                    &groom,
                    &frames.0,
                    &output,
                    png.as_deref(),
                    force,
                    timings,
                    adapter.as_deref(),
                );
            }
            let deep_file = input
                .groom()
                .groom
                .outputs
                .layers
                .iter()
                .any(|l| l.trim() == "deep")
                .then(|| {
                    deep.clone()
                        .unwrap_or_else(|| crate::render::output::deep_path(&output))
                });
            check_outputs(
                &[Some(&output), png.as_ref(), deep_file.as_ref()],
                &groom,
                input.groom(),
            )?;
            let name = input.groom().origin.display_name();
            crate::render::output::preflight(&input.groom().groom, input.guide_count(), &name, None)?;
            let scene = bake_scene(input)?;
            let request = render_request(&scene.loaded.groom, timings)?;
            let gpu = crate::render::Gpu::new(adapter.as_deref())?;
            crate::render::output::preflight(&scene.loaded.groom, scene.guides.count(), &name, Some(&gpu))?;
            eprintln!("adapter: {}", gpu.describe());
            let renderer = crate::render::Renderer::new(gpu)?;
            let frame = render_to_files(
                &renderer,
                &scene,
                &request,
                &output,
                png.as_deref(),
                deep_file.as_deref(),
            )?;
            if timings || explain {
                eprint!("{}", pass_report(&frame, explain));
            }
            if let (true, Some(peak)) = (timings, crate::render::output::peak_memory()) {
                eprintln!("peak memory: {:.1} MiB", peak as f64 / (1 << 20) as f64);
            }
            eprintln!(
                "rendered {}x{} ({} layers) -> {}",
                frame.width,
                frame.height,
                frame.layers.len(),
                output.display()
            );
            if let (Some(path), Some(image)) = (&deep_file, frame.deep()) {
                eprintln!(
                    "deep: {} samples ({:.2} per pixel, at most {}) -> {}",
                    image.samples(),
                    image.samples() as f64 / (frame.width as f64 * frame.height as f64),
                    image.max_samples(),
                    path.display()
                );
            }
            Ok(())
        }
        Command::Watch {
            groom,
            output,
            png,
            layers,
            adapter,
        } => {
            let Some(path) = groom.input.clone() else {
                return Err(GroomError::Invalid {
                    file: "comb watch".into(),
                    path: "GROOM".into(),
                    message: "watch needs a groom file to watch".into(),
                }
                .into());
            };
            let mut overrides = groom.overrides.clone();
            if let Some(l) = layers {
                overrides.push(format!("outputs.layers={}", l.join(",")));
            }
            let outputs: Vec<&Path> = std::iter::once(output.as_path()).chain(png.as_deref()).collect();
            crate::export::atomic::check_outputs(&outputs, &[(path.as_path(), "watched groom")])?;
            if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty() && !d.is_dir()) {
                return Err(GroomError::Invalid {
                    file: path.display().to_string(),
                    path: "GROOM".into(),
                    message: format!(
                        "its directory {} does not exist, so there is nothing to watch",
                        dir.display()
                    ),
                }
                .into());
            }
            let gpu = crate::render::Gpu::new(adapter.as_deref())?;
            eprintln!("adapter: {}", gpu.describe());
            let renderer = crate::render::Renderer::new(gpu)?;
            let mut reloader = crate::reload::Reloader::open(&path, &overrides);
            let mut watcher = crate::reload::Watcher::new(&reloader.watched(), crate::reload::DEBOUNCE)
                .map_err(|e| anyhow::anyhow!(e))?;
            let render_current = |reloader: &crate::reload::Reloader, saved: std::time::Instant| {
                if let Some(e) = &reloader.error {
                    eprintln!("error: {e}\n  keeping {} as it was", output.display());
                    return;
                }
                let Some(scene) = &reloader.scene else { return };
                let result = render_request(&scene.loaded.groom, false)
                    .map_err(anyhow::Error::from)
                    .and_then(|req| render_to_files(&renderer, scene, &req, &output, png.as_deref(), None));
                match result {
                    Ok(_) => eprintln!(
                        "rendered generation {} -> {} ({:.0} ms after the change settled)",
                        reloader.generation,
                        output.display(),
                        saved.elapsed().as_secs_f64() * 1e3
                    ),
                    Err(e) => eprintln!("error: {e}\n  keeping {} as it was", output.display()),
                }
            };
            render_current(&reloader, std::time::Instant::now());
            eprintln!(
                "watching {} (Ctrl-C stops)",
                reloader
                    .watched()
                    .iter()
                    .map(|p| p.display().to_string())
                    .collect::<Vec<_>>()
                    .join(", ")
            );
            loop {
                if !watcher.wait(std::time::Duration::from_secs(3600)) {
                    continue;
                }
                let settled = std::time::Instant::now();
                let before = reloader.watched();
                reloader.reload();
                render_current(&reloader, settled);
                if reloader.watched() != before || watcher.incomplete() {
                    let was_incomplete = watcher.incomplete();
                    watcher = crate::reload::Watcher::new(&reloader.watched(), crate::reload::DEBOUNCE)
                        .map_err(|e| anyhow::anyhow!(e))?;
                    // A file may have appeared while its directories were being made, before this watcher saw them.
                    if was_incomplete && reloader.error.is_some() {
                        reloader.reload();
                        render_current(&reloader, std::time::Instant::now());
                    }
                }
            }
        }
        Command::View {
            groom,
            screenshot,
            frames,
            width,
            height,
            adapter,
            continuous,
            no_progressive,
        } => view(
            groom,
            screenshot,
            frames,
            (width, height),
            adapter,
            (continuous, !no_progressive),
        ),
        Command::Compare { a, b, layer } => {
            let read = |p: &Path| {
                crate::export::exr::read_parts(p).map_err(|e| GroomError::Invalid {
                    file: p.display().to_string(),
                    path: "exr".into(),
                    message: e.to_string(),
                })
            };
            let ((wa, ha, pa), (wb, hb, pb)) = (read(&a)?, read(&b)?);
            if (wa, ha) != (wb, hb) {
                return Err(GroomError::Invalid {
                    file: b.display().to_string(),
                    path: "exr".into(),
                    message: format!("size {wb}x{hb} differs from {wa}x{ha}"),
                }
                .into());
            }
            let rows =
                crate::export::exr::compare(&pa, &pb, layer.as_deref()).map_err(|message| GroomError::Invalid {
                    file: format!("{} vs {}", a.display(), b.display()),
                    path: if layer.is_some() {
                        "--layer".into()
                    } else {
                        "parts".into()
                    },
                    message,
                })?;
            println!(
                "{:<12} {:<8} {:>12} {:>10} {:>12}",
                "part", "channel", "rmse", "psnr dB", "max abs"
            );
            for r in rows {
                println!(
                    "{:<12} {:<8} {:>12.6e} {:>10.2} {:>12.6e}",
                    r.part, r.channel, r.rmse, r.psnr_db, r.max_abs
                );
            }
            Ok(())
        }
        Command::Bench {
            groom,
            quick,
            out,
            tradeoffs,
            only,
            adapter,
        } => {
            let input = open(&groom)?;
            if let Some(meta) = std::fs::metadata(&out).ok().filter(|m| !m.is_dir()) {
                let kind = crate::groom::read::not_regular(&meta).unwrap_or("a file");
                return Err(GroomError::Invalid {
                    file: out.display().to_string(),
                    path: "--out".into(),
                    message: format!("is {kind}; --out names a directory"),
                }
                .into());
            }
            check_outputs(&[tradeoffs.as_ref()], &groom, input.groom())?;
            let gpu = crate::render::Gpu::new(adapter.as_deref())?;
            eprintln!("adapter: {}", gpu.describe());
            let renderer = crate::render::Renderer::new(gpu)?;
            let config = crate::bench::Config {
                quick,
                input: groom.input,
                overrides: groom.overrides,
                only,
            };
            let bar = indicatif::ProgressBar::new(crate::bench::frame_count(&config));
            bar.set_style(
                indicatif::ProgressStyle::with_template("{elapsed_precise} [{bar:30}] {pos}/{len} frames  {wide_msg}")
                    .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
            );
            let report = crate::bench::run(&renderer, &config, &mut |msg: &str| {
                bar.inc(1);
                bar.set_message(msg.to_string());
                if bar.is_hidden() {
                    eprintln!("[{}/{}] {msg}", bar.position(), bar.length().unwrap_or(0));
                }
            });
            bar.finish_and_clear();
            let report = report?;
            let mut written = crate::bench::report::write_all(&report, &out)?;
            if let Some(path) = tradeoffs {
                written.push(crate::bench::write_tradeoffs(&report, &out, &path)?);
            }
            eprintln!(
                "bench: {:.0} s on {}; wrote {}",
                report.header.seconds,
                report.header.adapter,
                written
                    .iter()
                    .map(|p| p.display().to_string())
                    .collect::<Vec<_>>()
                    .join(", ")
            );
            Ok(())
        }
        Command::Reference {
            what:
                ReferenceCommand::Cycles {
                    mut groom,
                    output,
                    samples,
                    level,
                    bounces,
                    width,
                    height,
                    compare,
                    adapter,
                },
        } => {
            for (field, v) in [("width", width), ("height", height)] {
                if let Some(v) = v {
                    groom.overrides.push(format!("outputs.{field}={v}"));
                }
            }
            let input = open(&groom)?;
            check_outputs(&[Some(&output)], &groom, input.groom())?;
            let scene = bake_scene(input)?;
            let g = &scene.loaded.groom;
            let settings = crate::reference::cycles::Settings {
                samples,
                level,
                bounces,
                width: g.outputs.width,
                height: g.outputs.height,
            };
            let reference = crate::reference::cycles::render(&scene, &settings)?;
            let part =
                crate::export::exr::Part::rgba("beauty", reference.width, reference.height, &reference.rgba, false);
            let (bytes, _) = crate::export::exr::encode(&[part])?;
            write(&output, &bytes)?;
            let secs = reference
                .seconds
                .iter()
                .map(|s| format!("{s:.1}"))
                .collect::<Vec<_>>()
                .join(" + ");
            println!(
                "cycles ({}, Blender {}): {}x{}, {} samples x 2 seeds, {secs} s; noise floor RMSE {:.5}",
                level.name(),
                reference.blender,
                reference.width,
                reference.height,
                samples,
                reference.noise_rmse
            );
            if compare {
                let gpu = crate::render::Gpu::new(adapter.as_deref())?;
                let renderer = crate::render::Renderer::new(gpu)?;
                let (ms, beauty) = crate::reference::table::render(&renderer, &scene, 3)?;
                let s = crate::reference::score(&beauty, &reference.rgba);
                println!("comb: {ms:.1} ms (median of 3 after a warm-up); RMSE {:.5} (noise floor {:.5}), PSNR {:.2} dB, mean luminance ratio {:.4}", s.rmse, reference.noise_rmse, s.psnr_db, s.luminance_ratio);
            }
            eprintln!("wrote {}", output.display());
            Ok(())
        }
        Command::Reference {
            what:
                ReferenceCommand::Table {
                    quick,
                    output,
                    tradeoffs,
                    adapter,
                },
        } => {
            // Refused paths (a directory, a FIFO, the two the same) exit 2 now, not after the run.
            let outputs: Vec<&Path> = std::iter::once(output.as_path()).chain(tradeoffs.as_deref()).collect();
            crate::export::atomic::check_outputs(&outputs, &[])?;
            let gpu = crate::render::Gpu::new(adapter.as_deref())?;
            eprintln!("adapter: {}", gpu.describe());
            let renderer = crate::render::Renderer::new(gpu)?;
            let table = crate::reference::table::run(&renderer, quick, &mut |msg: &str| eprintln!("{msg}"))?;
            let text = table.markdown();
            write(&output, text.as_bytes())?;
            if let Some(path) = tradeoffs {
                crate::reference::table::splice_into(&path, &text)?;
            }
            eprintln!("wrote {}", output.display());
            Ok(())
        }
        Command::ExportUsd {
            groom,
            output,
            strands,
            scene: scene_too,
        } => {
            let input = open(&groom)?;
            check_outputs(&[Some(&output)], &groom, input.groom())?;
            if strands {
                crate::render::output::preflight_strands(
                    &input.groom().groom,
                    input.guide_count(),
                    &input.groom().origin.display_name(),
                )?;
            }
            let scene = bake_scene(input)?;
            let curves = if strands {
                strand_curves(&scene)
            } else {
                guide_curves(&scene)
            };
            let info = usd::StageInfo {
                prim_name: if strands { "strands".into() } else { "guides".into() },
                meters_per_unit: 1.0,
                doc: format!(
                    "comb {} export of {}",
                    env!("CARGO_PKG_VERSION"),
                    scene.loaded.origin.display_name()
                ),
            };
            let g = &scene.loaded.groom;
            let shot = usd::Shot {
                mesh: &scene.mesh,
                camera: &g.camera,
                light: &g.light,
                aspect: g.outputs.width as f32 / g.outputs.height as f32,
            };
            write(
                &output,
                usd::to_usda(&curves, &info, scene_too.then_some(&shot)).as_bytes(),
            )?;
            eprintln!("wrote {} curves -> {}", curves.vertex_counts.len(), output.display());
            Ok(())
        }
    }
}

/// `comb view`: the window (feature `view`).
#[cfg(feature = "view")]
fn view(
    groom: GroomArgs,
    screenshot: Option<PathBuf>,
    frames: Option<u64>,
    (width, height): (u32, u32),
    adapter: Option<String>,
    (continuous, progressive): (bool, bool),
) -> anyhow::Result<()> {
    if let Some(shot) = &screenshot {
        let inputs: Vec<(&Path, &str)> = groom.input.iter().map(|p| (p.as_path(), "viewed groom")).collect();
        crate::export::atomic::check_outputs(&[shot.as_path()], &inputs)?;
    }
    let frames = frames.or(screenshot.as_ref().map(|_| 3));
    let opts = crate::view::Options {
        path: groom.input,
        overrides: groom.overrides,
        screenshot,
        frames,
        width,
        height,
        adapter,
        continuous,
        progressive,
    };
    let summary = crate::view::run(opts)?;
    eprint!("{}", summary.report());
    Ok(())
}

/// `comb view` in a build without the viewer.
#[cfg(not(feature = "view"))]
fn view(
    _: GroomArgs,
    _: Option<PathBuf>,
    _: Option<u64>,
    _: (u32, u32),
    _: Option<String>,
    _: (bool, bool),
) -> anyhow::Result<()> {
    anyhow::bail!("this comb was built without the viewer (cargo feature `view`, on by default; it was built with --no-default-features): rebuild with `cargo build --release` or `--features view`, or use `comb watch` / `comb render` headless")
}

pub(crate) fn open(args: &GroomArgs) -> anyhow::Result<Input> {
    Ok(groom::open(args.input.as_deref(), &args.overrides)?)
}

/// Refuse outputs that are not regular files, or that are the groom, its mesh, hair map or curves file, or each other.
pub(crate) fn check_outputs(
    outputs: &[Option<&PathBuf>],
    args: &GroomArgs,
    loaded: &groom::LoadedGroom,
) -> anyhow::Result<()> {
    let outputs: Vec<&Path> = outputs.iter().flatten().map(|p| p.as_path()).collect();
    let mut inputs: Vec<(PathBuf, &str)> = args.input.iter().map(|p| (p.clone(), "input groom")).collect();
    inputs.extend(loaded.assets());
    let inputs: Vec<(&Path, &str)> = inputs.iter().map(|(p, w)| (p.as_path(), *w)).collect();
    Ok(crate::export::atomic::check_outputs(&outputs, &inputs)?)
}

pub(crate) fn bake_scene(input: Input) -> anyhow::Result<Scene> {
    let spinner = indicatif::ProgressBar::new_spinner();
    spinner.set_message("baking guides");
    if input.groom().groom.guides.count > 50_000 {
        spinner.enable_steady_tick(std::time::Duration::from_millis(100));
    }
    let scene = groom::scene(input);
    spinner.finish_and_clear();
    let scene = scene?;
    if let Some(style) = scene.style.as_ref().filter(|s| s.inside > 0) {
        eprintln!("warning: after styling ({}), {} of {} guide vertices are still inside the scalp (deepest {:.4} scene units)", style.stages.join(", "), style.inside, style.checked, style.worst_depth);
    }
    if let Some(report) = &scene.import {
        eprintln!("imported {}", report.summary());
        if let Some(w) = report.warning() {
            eprintln!("warning: {w}");
        }
    }
    Ok(scene)
}

/// `comb schema` as a table.
pub fn schema_table() -> String {
    let mut out = format!(
        "{:<32} {:<18} {:<22} {:<26} {}\n",
        "field", "type", "default", "range", "description"
    );
    for f in schema::fields() {
        let range = match f.range {
            Some((lo, hi)) => format!(
                "{lo} ..= {hi}{}",
                if f.unit.is_empty() {
                    String::new()
                } else {
                    format!(" {}", f.unit)
                }
            ),
            None if !f.choices.is_empty() => f.choices.join(" | "),
            None => String::new(),
        };
        out += &format!(
            "{:<32} {:<18} {:<22} {:<26} {}\n",
            f.path, f.ty, f.default, range, f.doc
        );
    }
    out
}

/// `comb schema --markdown`: the field reference in docs/schema.md.
pub fn schema_markdown() -> String {
    let mut out = String::from("# Groom schema\n\nGenerated by `comb schema --markdown`; a test keeps it in sync. Every numeric field is checked against its range when a groom is loaded (NaN and infinities are rejected); `--set PATH=VALUE` uses the same paths.\n\n| field | type | default | range | unit | description |\n|---|---|---|---|---|---|\n");
    for f in schema::fields() {
        let range = match f.range {
            Some((lo, hi)) => format!("{lo} ..= {hi}"),
            None => f
                .choices
                .iter()
                .map(|c| format!("`{c}`"))
                .collect::<Vec<_>>()
                .join(", "),
        };
        out += &format!(
            "| `{}` | {} | `{}` | {} | {} | {} |\n",
            f.path,
            f.ty.replace('<', "&lt;").replace('>', "&gt;"),
            f.default.replace('|', "\\|"),
            range,
            f.unit,
            f.doc.replace('|', "\\|")
        );
    }
    out
}

/// `comb schema --json`: an array of {path, type, default, min, max, unit, choices, description}.
pub fn schema_json() -> String {
    let rows: Vec<serde_json::Value> = schema::fields()
        .iter()
        .map(|f| {
            serde_json::json!({
                "path": f.path,
                "type": f.ty,
                "default": f.default,
                "min": f.range.map(|r| r.0),
                "max": f.range.map(|r| r.1),
                "unit": f.unit,
                "integer": f.integer,
                "choices": f.choices,
                "description": f.doc,
            })
        })
        .collect();
    serde_json::to_string_pretty(&rows).expect("schema is serialisable") + "\n"
}

/// `comb check`: counts and estimated memory.
pub fn check_report(input: &Input, guides: usize) -> String {
    let loaded = input.groom();
    let g = &loaded.groom;
    let kind = if matches!(input, Input::Baked(..)) {
        "baked guides"
    } else {
        "groom"
    };
    let strands = guides as u64 * g.strands.drawn_per_guide() as u64;
    let mut out = format!("ok: {} ({kind})\n", loaded.origin.display_name());
    out += &format!("guides:    {guides} x {} control points\n", g.guides.control_points);
    out += &format!("strands:   {strands} ({} per guide)\n", g.strands.per_guide);
    out += &format!(
        "vertices:  {} ({} per strand)\n",
        strands * g.strands.vertices as u64,
        g.strands.vertices
    );
    let memory = gpu_memory_estimate(g, guides, None);
    let total: u64 = memory.iter().map(|(_, b)| b).sum();
    out += &format!("estimated GPU memory: {:.1} MiB", total as f64 / (1 << 20) as f64);
    if let Some(available) = crate::render::output::available_memory() {
        out += &format!(
            " (this machine has {:.1} MiB available)",
            available as f64 / (1 << 20) as f64
        );
    }
    out += "\n";
    for (name, bytes) in memory {
        out += &format!("  {name:<58} {:>10.1} MiB\n", bytes as f64 / (1 << 20) as f64);
    }
    out
}

/// Re-export for tests: load and validate without a process.
pub use load::load_text;
