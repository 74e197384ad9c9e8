//! `shadow.view`: the light's maps, the scalp and the strands in; the transmittance from the light at the nearest surface seen from the camera (1 where nothing is) out, for the `shadow` layer. shaders/ribbon.wgsl `fs_shadow_out`, shaders/scalp.wgsl `fs_scalp_shadow`.

use super::scalp::ScalpKind;
use super::FrameCtx;
use crate::render::pipeline;
use crate::render::record::PassId;
use crate::render::ribbon::RibbonKind;
use crate::render::shadow::ShadowMaps;
use crate::render::targets::{Target, COLOR_FORMAT, DEPTH_FORMAT};

/// Draw the transmittance at the nearest surface (R of the returned target).
pub fn run(ctx: &FrameCtx, maps: &ShadowMaps) -> Target {
    let color = ctx.target("comb.shadow.view", COLOR_FORMAT);
    let depth = ctx.target("comb.shadow.view_depth", DEPTH_FORMAT);
    ctx.timed(
        PassId::ShadowView,
        "the shadow layer is requested: transmittance at the nearest surface",
        |enc| {
            let white = wgpu::LoadOp::Clear(wgpu::Color::WHITE);
            let mut pass = pipeline::render_pass(
                enc,
                "comb.shadow.view",
                &[pipeline::color(&color.view, white)],
                Some((&depth.view, pipeline::CLEAR_DEPTH)),
                None,
            );
            if ctx.groom.scalp.visible {
                ctx.pipes.scalp.draw(
                    &mut pass,
                    ScalpKind::ShadowOut,
                    ctx.plan.scalp.camera,
                    &ctx.view.bind,
                    Some(&maps.bind),
                    None,
                    &ctx.scene.scalp,
                    &ctx.scalp_instances,
                );
            }
            ctx.pipes.ribbon.draw(
                &mut pass,
                RibbonKind::ShadowOut,
                &ctx.view,
                &ctx.strands,
                &ctx.binds,
                &[(3, &maps.bind)],
            );
        },
    );
    color
}
