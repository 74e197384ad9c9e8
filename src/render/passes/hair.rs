//! `hair.opaque` / `hair.blend`, and `hair.depth`: the scalp's layers and the strands in; the hair drawn into the scalp's colour and depth (nearest wins, or unsorted "over"), or the nearest hair depth for a path that writes none, out. shaders/ribbon.wgsl.

use super::{FrameCtx, HairLayers, Over, ScalpLayers};
use crate::render::pipeline;
use crate::render::record::PassId;
use crate::render::ribbon::RibbonKind;
use crate::render::shadow::ShadowMaps;
use crate::render::targets::{Target, DEPTH_FORMAT};

/// Draw every ribbon into the scalp's targets: `opaque` (no blending) or unsorted alpha blending.
pub fn run(ctx: &FrameCtx, opaque: bool, scalp: ScalpLayers, maps: &ShadowMaps) -> HairLayers {
    let (kind, id, why) = if opaque {
        (RibbonKind::Opaque, PassId::HairOpaque, "transparency.method = opaque")
    } else {
        (
            RibbonKind::Blend,
            PassId::HairBlend,
            "transparency.method = alpha_blend (unsorted, depth-tested and written)",
        )
    };
    let label = id.name();
    ctx.timed(id, why, |enc| {
        let mut pass = pipeline::render_pass(
            enc,
            &label,
            &[pipeline::color(&scalp.color.view, wgpu::LoadOp::Load)],
            Some((&scalp.depth.view, wgpu::LoadOp::Load)),
            None,
        );
        ctx.pipes
            .ribbon
            .draw(&mut pass, kind, &ctx.view, &ctx.strands, &ctx.binds, &[(3, &maps.bind)]);
    });
    // The hair is in the scalp's targets now.
    HairLayers {
        base: scalp.color,
        over: Over::Nothing,
        depth: scalp.depth,
        depth_has_hair: true,
    }
}

/// The nearest hair depth by a depth-only hair pass over the scalp's depth, when the plan asks for it and the path wrote none.
pub fn depth(ctx: &FrameCtx, mut hair: HairLayers) -> HairLayers {
    if !ctx.plan.hair_depth || hair.depth_has_hair {
        return hair;
    }
    let why = match ctx.plan.hair {
        crate::render::plan::HairPath::Weighted => "the depth layer is requested and weighted blending writes no depth",
        _ => "the depth layer is requested and the fragment lists write no depth",
    };
    let depth = ctx.target("comb.hair.depth", DEPTH_FORMAT);
    ctx.timed(PassId::HairDepth, why, |enc| {
        copy_whole(enc, &hair.depth, &depth);
        let mut pass = pipeline::render_pass(
            enc,
            "comb.hair.depth",
            &[],
            Some((&depth.view, wgpu::LoadOp::Load)),
            None,
        );
        ctx.pipes.ribbon.draw(
            &mut pass,
            RibbonKind::DepthOnly,
            &ctx.view,
            &ctx.strands,
            &ctx.binds,
            &[],
        );
    });
    hair.depth = depth;
    hair.depth_has_hair = true;
    hair
}

/// Copy a whole texture into another of the same size and format.
pub fn copy_whole(enc: &mut wgpu::CommandEncoder, from: &Target, to: &Target) {
    enc.copy_texture_to_texture(
        from.texture.as_image_copy(),
        to.texture.as_image_copy(),
        from.texture.size(),
    );
}
