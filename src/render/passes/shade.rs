//! `shade.strands`: the strand chunks, the frame uniforms and the transmittance in, each strand vertex's radiance (a chunk buffer the hair passes interpolate) out; shaders/shade_strands.wgsl over shaders/shading/.
//!
//! Runs for `shading.rate = vertex`: the shading model once per vertex instead of once per fragment of every hair
//! pass. CPU twin: src/twin/hair.rs.

use super::FrameCtx;
use crate::render::record::PassId;
use crate::render::ribbon::drawn_vertices;
use crate::render::shadow::ShadowMaps;

/// Shade every strand vertex the ribbons draw.
pub fn run(ctx: &FrameCtx, maps: &ShadowMaps) {
    ctx.timed(
        PassId::ShadeStrands,
        "shading.rate = vertex: the shading model once per strand vertex, for every hair pass",
        |enc| {
            // The vertices the placement's ribbons draw (every vertex_step-th and the tip), one invocation each.
            let frame_step = ctx.view_uniforms.vertex_step;
            ctx.pipes
                .strand_shade
                .encode(enc, &ctx.view, &maps.bind, &ctx.strands, |chunk| {
                    drawn_vertices(ctx.strands.vertices_per_strand, chunk.vertex_step.max(frame_step))
                });
        },
    );
}
