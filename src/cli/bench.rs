//! `comb bench`: a groom, the suites and an output directory in; one library call (crate::bench) on this adapter, its CSV, Markdown and PNG plots (and the speed/accuracy guide) out.

use super::{check_outputs, open, BenchArgs};
use crate::groom::GroomError;

/// `comb bench`: refuse a bad --out before the run, run the suites with a progress bar, write the reports.
pub fn run(args: BenchArgs) -> anyhow::Result<()> {
    let BenchArgs {
        groom,
        quick,
        out,
        tradeoffs,
        only,
        adapter,
    } = args;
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
