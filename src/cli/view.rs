//! `comb view`: a groom (a file to reload and save, or the embedded default) and the window's options in; the live viewer (feature `view`) run until closed, its frame-time summary out.

use super::ViewArgs;

/// `comb view`: the window (feature `view`).
#[cfg(feature = "view")]
pub fn run(args: ViewArgs) -> anyhow::Result<()> {
    use std::path::Path;
    let ViewArgs {
        groom,
        screenshot,
        frames,
        width,
        height,
        adapter,
        continuous,
        no_progressive,
    } = args;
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
        progressive: !no_progressive,
    };
    let summary = crate::view::run(opts)?;
    eprint!("{}", summary.report());
    Ok(())
}

/// `comb view` in a build without the viewer.
#[cfg(not(feature = "view"))]
pub fn run(_: ViewArgs) -> anyhow::Result<()> {
    anyhow::bail!("this comb was built without the viewer (cargo feature `view`, on by default; it was built with --no-default-features): rebuild with `cargo build --release` or `--features view`, or use `comb watch` / `comb render` headless")
}
