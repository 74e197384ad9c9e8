//! The frame-range and farm commands: `comb render --frames`, `comb farm slurm|status|collect` arguments in; validated patterns and job directories, one library call each (farm::sequence, farm::slurm, farm::movie), reports out.

use super::{bake_scene, check_outputs, FarmCommand, GroomArgs, SlurmArgs};
use crate::farm::frames::{Frames, Pattern};
use crate::farm::sequence::{self, Done, Outputs};
use crate::farm::{movie, slurm};
use crate::groom::{self, GroomError, Input};
use std::path::{Path, PathBuf};

fn bad(file: &Path, path: &str, message: String) -> anyhow::Error {
    GroomError::Invalid {
        file: file.display().to_string(),
        path: path.into(),
        message,
    }
    .into()
}

/// A frame pattern for `frames`, or exit 2 naming the option.
fn pattern(path: &Path, option: &str, frames: &[u32]) -> anyhow::Result<Pattern> {
    let p = Pattern::parse(path).map_err(|m| bad(path, option, m))?;
    p.check_for(path, frames).map_err(|m| bad(path, option, m))?;
    Ok(p)
}

/// `comb render --frames`: every frame of the range in this process, complete ones skipped unless `force`.
#[allow(clippy::too_many_arguments)] // the `render --frames` arguments as clap parsed them, one each
pub fn render_frames(
    input: Input,
    args: &GroomArgs,
    frames: &[u32],
    output: &Path,
    png: Option<&Path>,
    force: bool,
    timings: bool,
    adapter: Option<&str>,
) -> anyhow::Result<()> {
    let exr = pattern(output, "-o", frames)?;
    let png = png.map(|p| pattern(p, "--png", frames)).transpose()?;
    if let Some(&f) = frames.first() {
        // Every frame's outputs are refused the same way a still's are (a directory, an input, each other).
        let (e, p) = (exr.path(f), png.as_ref().map(|p| p.path(f)));
        let deep =
            crate::groom::outputs::wants_deep(&input.groom().groom).then(|| crate::render::output::deep_path(&e));
        check_outputs(&[Some(&e), p.as_ref(), deep.as_ref()], args, input.groom())?;
    }
    let name = input.groom().origin.display_name();
    // Every frame's groom is valid before anything renders (an orbit can carry the light out of range).
    for &f in frames {
        sequence::frame_groom(input.groom(), f)?;
    }
    let scalp = crate::groom::scalp_size(input.groom())?;
    crate::render::output::preflight(&input.groom().groom, input.guide_count(), false, scalp, &name, None)?;
    let gpu = crate::render::Gpu::new(adapter)?;
    crate::render::output::preflight(
        &input.groom().groom,
        input.guide_count(),
        false,
        scalp,
        &name,
        Some(&gpu),
    )?;
    eprintln!("adapter: {}", gpu.describe());
    let renderer = crate::render::Renderer::new(gpu)?;
    let outputs = Outputs { exr, png };
    let total = frames.len();
    let report = sequence::render_sequence(&renderer, input, frames, &outputs, force, &|d: &Done| match d {
        Done::Rendered {
            frame,
            render_ms,
            write_ms,
        } => {
            eprintln!(
                "frame {frame}: rendered in {render_ms:.0} ms, written in {write_ms:.0} ms -> {}",
                outputs.exr.path(*frame).display()
            )
        }
        Done::Skipped { frame } => eprintln!(
            "frame {frame}: complete, skipped ({} exists; --force re-renders)",
            outputs.exr.path(*frame).display()
        ),
    })?;
    let median = |v: &[f64]| {
        let mut v = v.to_vec();
        v.sort_by(f64::total_cmp);
        v.get(v.len() / 2).copied().unwrap_or(0.0)
    };
    eprintln!(
        "{} of {total} frames rendered, {} complete and skipped, in {:.1} s: baked {}x ({:.0} ms), interpolated {}x ({:.0} ms), guides simulated for {} frames and read from the cache for {}, median frame {:.0} ms render + {:.0} ms encode and write (overlapped)",
        report.rendered.len(),
        report.skipped.len(),
        report.total_ms / 1e3,
        report.bakes,
        report.bake_ms,
        report.prepares,
        report.prepare_ms,
        report.simulated_frames,
        report.cache_reads,
        median(&report.render_ms),
        median(&report.write_ms)
    );
    if timings {
        eprintln!(
            "per-frame render ms: {}",
            report
                .render_ms
                .iter()
                .map(|m| format!("{m:.1}"))
                .collect::<Vec<_>>()
                .join(" ")
        );
    }
    Ok(())
}

/// Run a `comb farm` subcommand.
pub fn run(command: FarmCommand) -> anyhow::Result<()> {
    match command {
        FarmCommand::Slurm(args) => submit(args),
        FarmCommand::Status { dir, wait } => {
            let st = match wait {
                Some(s) => slurm::wait(&dir, std::time::Duration::from_secs(s))?,
                None => slurm::status(&dir)?,
            };
            print!("{}", st.report(&dir, &slurm::Job::read(&dir)?));
            Ok(())
        }
        FarmCommand::Collect { dir, dry_run, movie } => collect(&dir, dry_run, movie.as_deref()),
    }
}

fn absolute(p: &Path) -> std::io::Result<PathBuf> {
    std::path::absolute(p)
}

fn submit(mut args: SlurmArgs) -> anyhow::Result<()> {
    if let Some(w) = args.width {
        args.groom.overrides.push(format!("outputs.width={w}"));
    }
    if let Some(h) = args.height {
        args.groom.overrides.push(format!("outputs.height={h}"));
    }
    let input = super::open(&args.groom)?;
    let frames = &args.frames.0;
    let exr_abs = absolute(&args.output)?;
    pattern(&exr_abs, "-o", frames)?;
    let dir = absolute(
        &args
            .dir
            .clone()
            .unwrap_or_else(|| exr_abs.parent().unwrap_or(Path::new("/")).join("farm")),
    )?;
    if !slurm::plain_path(&dir.display().to_string()) {
        return Err(bad(
            &dir,
            "--dir",
            "a job directory must be a path of letters, digits and -_./,=:@+ (it stands in #SBATCH lines unquoted)"
                .into(),
        ));
    }
    if let Some(p) = &args.partition {
        if !slurm::plain_path(p) {
            return Err(bad(
                Path::new(p),
                "--partition",
                "a partition name is letters, digits and -_.".into(),
            ));
        }
    }
    let png_abs = absolute(
        &args
            .png
            .clone()
            .unwrap_or_else(|| dir.join("preview").join("frame.####.png")),
    )?;
    let png = pattern(&png_abs, "--png", frames)?;
    if frames.len() > 1 && !png.has_placeholder() {
        return Err(bad(&png_abs, "--png", "needs a frame placeholder".into()));
    }
    // A job directory that cannot be one (a file, /dev/null, below a file) is bad input, like any output path.
    if let Some(existing) = dir.ancestors().find(|d| d.exists()) {
        if !existing.is_dir() {
            let what = if existing == dir {
                "is not a directory"
            } else {
                "lies below a path that is not a directory"
            };
            return Err(bad(
                &dir,
                "--dir",
                format!(
                    "{what} ({}): a job directory is a folder comb creates or fills",
                    existing.display()
                ),
            ));
        }
    }
    let limit = slurm::array_limit();
    slurm::check_array(frames.len(), args.chunk, &limit).map_err(|m| bad(&dir, "--chunk", m))?;
    for &f in frames {
        sequence::frame_groom(input.groom(), f)?;
    }
    if dir.join(slurm::MANIFEST).exists() {
        return Err(bad(&dir, "--dir", format!("already holds a farm job ({}); `comb farm collect {}` resubmits its missing frames, or pick another --dir", slurm::MANIFEST, dir.display())));
    }
    let baked_path = dir.join(slurm::BAKED);
    check_outputs(&[Some(&baked_path)], &args.groom, input.groom())?;
    let mut scene = bake_scene(input)?;
    // The tasks read the job's baked copy of the groom, not the groom's folder: a cache named relative to the groom
    // travels as an absolute path, checked against the guides (bad input, exit 2) before anything is submitted.
    if let Some(cache) = crate::sim::cache_path(&scene.loaded) {
        crate::sim::open_cache(&scene)?;
        scene.loaded.groom.dynamics.cache = Some(absolute(&cache)?.display().to_string());
    }
    // A submission that fails leaves no job directory it made behind.
    let made_dir = !dir.exists();
    let result = write_job(&args, &dir, &baked_path, &scene, (exr_abs, png_abs), &limit);
    if result.is_err() && made_dir {
        let _ = std::fs::remove_dir_all(&dir);
    }
    result
}

fn write_job(
    args: &SlurmArgs,
    dir: &Path,
    baked_path: &Path,
    scene: &groom::Scene,
    (exr_abs, png_abs): (PathBuf, PathBuf),
    limit: &slurm::ArrayLimit,
) -> anyhow::Result<()> {
    let frames = &args.frames.0;
    crate::render::output::write_file(baked_path, &groom::baked::encode(&groom::to_baked(scene)))?;
    let name = format!(
        "comb-{}",
        args.output
            .file_stem()
            .and_then(|s| s.to_str())
            .map(|s| s.replace(['#', '%', '.'], ""))
            .filter(|s| slurm::plain_path(s))
            .unwrap_or_else(|| "frames".into())
    );
    let mut job = slurm::Job {
        name,
        comb: std::env::current_exe()?,
        frames: frames.clone(),
        chunk: args.chunk,
        exr: exr_abs,
        png: png_abs,
        partition: args.partition.clone(),
        cpus_per_task: args.cpus_per_task,
        submissions: Vec::new(),
    };
    let s = slurm::submit(
        &mut job,
        dir,
        slurm::Job::chunks(frames, args.chunk),
        args.dry_run,
        limit,
    )?;
    let script = slurm::Job::script_path(dir, s.index);
    match &s.job_id {
        Some(id) => eprintln!(
            "submitted job {id}: {} frames in {} array tasks ({} per task), {}; `comb farm status {}` reports",
            frames.len(),
            s.chunks.len(),
            args.chunk,
            script.display(),
            dir.display()
        ),
        None => eprintln!(
            "wrote {} ({} frames in {} array tasks), not submitted (--dry-run): sbatch {} submits it",
            script.display(),
            frames.len(),
            s.chunks.len(),
            script.display()
        ),
    }
    Ok(())
}

fn collect(dir: &Path, dry_run: bool, movie: Option<&Path>) -> anyhow::Result<()> {
    let mut job = slurm::Job::read(dir)?;
    let st = slurm::status(dir)?;
    print!("{}", st.report(dir, &job));
    let again = st.to_resubmit(&job);
    if !again.is_empty() {
        let chunks = slurm::Job::chunks(&again, job.chunk);
        let s = slurm::submit(&mut job, dir, chunks, dry_run, &slurm::array_limit())?;
        let what = s
            .job_id
            .as_ref()
            .map(|id| format!("as job {id}"))
            .unwrap_or_else(|| "(--dry-run: not submitted)".into());
        println!(
            "resubmitted {} frame(s) {what}: {} ({})",
            again.len(),
            Frames::to_arg(&again),
            slurm::Job::script_path(dir, s.index).display()
        );
    }
    if let Some(movie_path) = movie {
        if st.finished.len() != job.frames.len() {
            anyhow::bail!(
                "no movie yet: {} of {} frames are finished (run `comb farm collect {}` again once the rest are)",
                st.finished.len(),
                job.frames.len(),
                dir.display()
            );
        }
        let png = Pattern::parse(&job.png).map_err(|m| bad(dir, "png", m))?;
        let pngs: Vec<PathBuf> = job.frames.iter().map(|&f| png.path(f)).collect();
        let sheet = sheet_path(movie_path);
        crate::export::atomic::check_outputs(&[movie_path, &sheet], &[])?;
        movie::make(&pngs, movie_path, &sheet)?;
        println!(
            "movie {} ({} frames at {} fps) and contact sheet {}",
            movie_path.display(),
            pngs.len(),
            movie::FPS,
            sheet.display()
        );
    }
    Ok(())
}

/// The contact sheet beside a movie: `t.mp4` -> `t.sheet.png`.
pub fn sheet_path(movie: &Path) -> PathBuf {
    movie.with_extension("sheet.png")
}
