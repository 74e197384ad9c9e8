//! `hair.weighted`: the scalp's layers and the strands in; weighted blended OIT accumulation (Σ w·c, Σ w·a) and revealage (Π (1 - a)) out, depth-tested against the scalp and not written; shaders/ribbon.wgsl `fs_weighted`. passes/composite.rs resolves them.

use super::{FrameCtx, HairLayers, Over, ScalpLayers};
use crate::render::pipeline;
use crate::render::record::PassId;
use crate::render::ribbon::RibbonKind;
use crate::render::shadow::ShadowMaps;
use crate::render::targets::COLOR_FORMAT;

/// One accumulation pass.
pub fn run(ctx: &FrameCtx, scalp: ScalpLayers, maps: &ShadowMaps) -> HairLayers {
    let accum = ctx.target("comb.weighted.accum", COLOR_FORMAT);
    let revealage = ctx.target("comb.weighted.revealage", COLOR_FORMAT);
    ctx.timed(
        PassId::HairWeighted,
        "transparency.method = weighted_blended (one accumulation pass)",
        |enc| {
            let colors = [
                pipeline::color(&accum.view, pipeline::CLEAR),
                pipeline::color(&revealage.view, wgpu::LoadOp::Clear(wgpu::Color::WHITE)),
            ];
            let mut pass = pipeline::render_pass(
                enc,
                "comb.weighted",
                &colors,
                Some((&scalp.depth.view, wgpu::LoadOp::Load)),
                None,
            );
            ctx.pipes.ribbon.draw(
                &mut pass,
                RibbonKind::Weighted,
                &ctx.view,
                &ctx.strands,
                &ctx.binds,
                &[(3, &maps.bind)],
            );
        },
    );
    HairLayers {
        base: scalp.color,
        over: Over::Weighted {
            accum: Box::new(accum),
            revealage: Box::new(revealage),
        },
        depth: scalp.depth,
        depth_has_hair: false,
    }
}
