//! `comb render`: a groom and the frame's options in; one GPU frame out as a multi-part EXR (with a PNG preview and a deep EXR when asked), or, with --frames, a frame range (farm.rs).

use super::{bake_scene, check_outputs, farm, open, RenderArgs};
use crate::render::output::{pass_report, render_request, render_to_files};

/// `comb render`: validate, bake, render one frame and write its files; with --frames, hand the range to farm.rs.
pub fn run(args: RenderArgs) -> anyhow::Result<()> {
    let RenderArgs {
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
    } = args;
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
    let deep_file = crate::groom::outputs::wants_deep(&input.groom().groom).then(|| {
        deep.clone()
            .unwrap_or_else(|| crate::render::output::deep_path(&output))
    });
    check_outputs(
        &[Some(&output), png.as_ref(), deep_file.as_ref()],
        &groom,
        input.groom(),
    )?;
    let name = input.groom().origin.display_name();
    let scalp = crate::groom::scalp_size(input.groom())?;
    crate::render::output::preflight(&input.groom().groom, input.guide_count(), false, scalp, &name, None)?;
    let scene = bake_scene(input)?;
    // The head where scalp.translate / scalp.rotate put it, the styled guides riding on it.
    let head = crate::sim::head(&scene.loaded.groom);
    let scene = match head.is_identity() {
        true => scene,
        false => crate::sim::pose(&scene, &scene.loaded.groom, &head, None),
    };
    let request = render_request(&scene.loaded.groom, timings)?;
    let gpu = crate::render::Gpu::new(adapter.as_deref())?;
    crate::render::output::preflight(
        &scene.loaded.groom,
        scene.guides.count(),
        scene.guides.looks_along(),
        scalp,
        &name,
        Some(&gpu),
    )?;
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
