//! `comb ground-truth cycles|table`: a groom (or the table's fixed grooms) in; Blender Cycles' frame of the same shot as an EXR, or the ground-truth Markdown table of comb against it, out.

use super::{bake_scene, check_outputs, open, CyclesArgs, GroundTruthCommand, TableArgs};
use crate::render::output::write_file as write;
use std::path::Path;

/// Run a `comb ground-truth` subcommand.
pub fn run(what: GroundTruthCommand) -> anyhow::Result<()> {
    match what {
        GroundTruthCommand::Cycles(args) => cycles(args),
        GroundTruthCommand::Table(args) => table(args),
    }
}

/// `comb ground-truth cycles`: render the shot with Cycles, write the mean, print the noise floor (and, with --compare, comb's score).
fn cycles(args: CyclesArgs) -> anyhow::Result<()> {
    let CyclesArgs {
        mut groom,
        output,
        samples,
        level,
        bounces,
        width,
        height,
        compare,
        adapter,
    } = args;
    // comb's frame computes what Cycles computes at this level (the file's and the user's settings come after).
    if compare {
        let level_sets = crate::ground_truth::table::level_overrides(level)
            .iter()
            .map(|s| s.to_string());
        groom.overrides.splice(0..0, level_sets);
    }
    for (field, v) in [("width", width), ("height", height)] {
        if let Some(v) = v {
            groom.overrides.push(format!("outputs.{field}={v}"));
        }
    }
    let input = open(&groom)?;
    check_outputs(&[Some(&output)], &groom, input.groom())?;
    let scene = bake_scene(input)?;
    let g = &scene.loaded.groom;
    let settings = crate::ground_truth::cycles::Settings {
        samples,
        level,
        bounces,
        width: g.outputs.width,
        height: g.outputs.height,
    };
    let reference = crate::ground_truth::cycles::render(&scene, &settings)?;
    let part = crate::export::exr::Part::rgba("beauty", reference.width, reference.height, &reference.rgba, false);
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
        let (ms, beauty) = crate::ground_truth::table::render(&renderer, &scene, 3)?;
        let s = crate::ground_truth::score(&beauty, &reference.rgba);
        println!("comb: {ms:.1} ms (median of 3 after a warm-up); RMSE {:.5} (noise floor {:.5}), PSNR {:.2} dB, mean luminance ratio {:.4}", s.rmse, reference.noise_rmse, s.psnr_db, s.luminance_ratio);
    }
    eprintln!("wrote {}", output.display());
    Ok(())
}

/// `comb ground-truth table`: the ground-truth table, written as Markdown (and spliced into --tradeoffs).
fn table(args: TableArgs) -> anyhow::Result<()> {
    let TableArgs {
        quick,
        output,
        tradeoffs,
        adapter,
    } = args;
    // Refused paths (a directory, a FIFO, the two the same) exit 2 now, not after the run.
    let outputs: Vec<&Path> = std::iter::once(output.as_path()).chain(tradeoffs.as_deref()).collect();
    crate::export::atomic::check_outputs(&outputs, &[])?;
    let gpu = crate::render::Gpu::new(adapter.as_deref())?;
    eprintln!("adapter: {}", gpu.describe());
    let renderer = crate::render::Renderer::new(gpu)?;
    let table = crate::ground_truth::table::run(&renderer, quick, &mut |msg: &str| eprintln!("{msg}"))?;
    let text = table.markdown();
    write(&output, text.as_bytes())?;
    if let Some(path) = tradeoffs {
        crate::ground_truth::table::splice_into(&path, &text)?;
    }
    eprintln!("wrote {}", output.display());
    Ok(())
}
