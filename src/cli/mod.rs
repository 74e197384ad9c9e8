//! The command line: arguments in, a validated groom and one library call per subcommand, an exit code out.
//!
//! args.rs holds the clap definitions (their doc comments are `--help`); each subcommand's body is one file beside it.

use crate::groom::{self, load, GroomError, Input, Scene};
use clap::Parser;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

mod args;
mod bake;
mod bench;
mod check;
mod compare;
mod export_abc;
mod export_usd;
mod farm;
mod ground_truth;
mod render;
mod schema;
mod simulate;
mod view;
mod watch;

pub use args::*;
pub use check::check_report;
pub use schema::{schema_json, schema_markdown, schema_table};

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
        Command::Schema(args) => schema::run(args),
        Command::Check { groom } => check::run(groom),
        Command::Bake(args) => bake::run(args),
        Command::Farm { command } => farm::run(command),
        Command::Render(args) => render::run(args),
        Command::Watch(args) => watch::run(args),
        Command::View(args) => view::run(args),
        Command::Compare(args) => compare::run(args),
        Command::Bench(args) => bench::run(args),
        Command::GroundTruth { what } => ground_truth::run(what),
        Command::Reference { what } => {
            eprintln!("warning: `comb reference` is now called `comb ground-truth` (the old name still works)");
            ground_truth::run(what)
        }
        Command::ExportUsd(args) => export_usd::run(args),
        Command::ExportAbc(args) => export_abc::run(args),
        Command::Simulate(args) => simulate::run(args),
    }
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

/// Re-export for tests: load and validate without a process.
pub use load::load_text;
