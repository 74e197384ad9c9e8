//! `comb watch`: a groom file in; its frame re-rendered to an EXR (and PNG) on every valid save of it, its mesh or its hair map; invalid saves logged, the old files kept.

use super::WatchArgs;
use crate::groom::GroomError;
use crate::render::output::{render_request, render_to_files};
use std::path::Path;

/// `comb watch`: render once, then again after every settled change, until interrupted.
pub fn run(args: WatchArgs) -> anyhow::Result<()> {
    let WatchArgs {
        groom,
        output,
        png,
        layers,
        adapter,
    } = args;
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
    let mut watcher =
        crate::reload::Watcher::new(&reloader.watched(), crate::reload::DEBOUNCE).map_err(|e| anyhow::anyhow!(e))?;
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
