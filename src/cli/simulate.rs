//! `comb simulate`: a groom and a frame range in; a simulation cache (time-sampled BasisCurves: USD's crate binary
//! format for `.usdc`, USDA text for `.usda`) out.

use super::{bake_scene, check_outputs, open, SimulateArgs};

/// `comb simulate`: validate, bake, simulate frames A..=B (from animation.start_frame), write the cache.
pub fn run(args: SimulateArgs) -> anyhow::Result<()> {
    let Some(format) = crate::sim::cache::Format::from_path(&args.output) else {
        let ext = args.output.extension().and_then(|e| e.to_str()).unwrap_or("");
        return Err(crate::groom::GroomError::Invalid {
            file: args.output.display().to_string(),
            path: "-o".into(),
            message: format!(
                "comb simulate writes USD's crate binary format (.usdc) or USDA text (.usda), not `.{ext}`"
            ),
        }
        .into());
    };
    let input = open(&args.groom)?;
    check_outputs(&[Some(&args.output)], &args.groom, input.groom())?;
    let (first, last) = match (args.frames.0.iter().min(), args.frames.0.iter().max()) {
        (Some(&a), Some(&b)) => (a, b),
        _ => anyhow::bail!("no frames"),
    };
    let points = input.guide_count() as u64 * input.groom().groom.guides.control_points as u64;
    let bytes = (last - first + 1) as u64 * points * format.bytes_per_point();
    if bytes > crate::sim::cache::MAX_CACHE_BYTES {
        return Err(crate::groom::GroomError::Invalid {
            file: input.groom().origin.display_name(),
            path: "--frames".into(),
            message: format!(
                "frames {first}-{last} of {points} guide points make a cache of about {} MiB, past its {} MiB; simulate a shorter range",
                bytes >> 20,
                crate::sim::cache::MAX_CACHE_BYTES >> 20
            ),
        }
        .into());
    }
    let scene = bake_scene(input)?;
    let gpu = if args.cpu {
        None
    } else {
        let gpu = crate::render::Gpu::new(args.adapter.as_deref())?;
        eprintln!("adapter: {}", gpu.describe());
        Some(gpu)
    };
    let report = crate::sim::simulate_to_cache(&scene, first, last, gpu.as_ref(), &args.output)?;
    eprintln!(
        "simulated {} guides, frames {first}-{last} ({} frames, {} before them from the start frame) in {:.0} ms, wrote {} in {:.0} ms",
        scene.guides.count(),
        report.frames,
        report.warm_up,
        report.simulate_ms,
        args.output.display(),
        report.write_ms
    );
    Ok(())
}
