//! The raster floor: the strands in, the wall time of drawing them as bare flat-colour strips (no blending, no shading) out; timed alone after the frame's work, the measuring stick `--timings` and the bench divide by. shaders/ribbon.wgsl `fs_flat`.

use super::FrameCtx;
use crate::render::pipeline;
use crate::render::ribbon::RibbonKind;
use crate::render::targets::{COLOR_FORMAT, DEPTH_FORMAT};
use std::time::Instant;

/// Wait for the frame, then draw and wait for the floor; its milliseconds (pipeline builds taken out).
pub fn run(ctx: &FrameCtx) -> f64 {
    let color = ctx.target("comb.floor.color", COLOR_FORMAT);
    let depth = ctx.target("comb.floor.depth", DEPTH_FORMAT);
    let gpu = ctx.gpu;
    // The strands the level of detail and the frustum keep, occluded or not: the same floor with occlusion on or off.
    let uniforms = crate::gpu::types::FrameUniforms {
        occlusion: 0,
        ..ctx.view_uniforms
    };
    let view = ctx.bind(&uniforms, ctx.view.shading);
    gpu.wait();
    let t = Instant::now();
    let compiled_before = ctx.pipes.compiles.snapshot().1;
    let mut enc = gpu.device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
        label: Some("comb.floor"),
    });
    {
        let mut pass = pipeline::render_pass(
            &mut enc,
            "comb.floor",
            &[pipeline::color(&color.view, pipeline::CLEAR)],
            Some((&depth.view, pipeline::CLEAR_DEPTH)),
            None,
        );
        ctx.pipes
            .ribbon
            .draw(&mut pass, RibbonKind::Flat, &view, &ctx.strands, &ctx.binds, &[]);
    }
    gpu.queue.submit([enc.finish()]);
    gpu.wait();
    t.elapsed().as_secs_f64() * 1e3 - (ctx.pipes.compiles.snapshot().1 - compiled_before)
}
