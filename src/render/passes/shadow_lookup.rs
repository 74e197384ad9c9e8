//! `shadow.strands`: the light's maps and the strand chunks in, each drawn strand vertex's transmittance from the light (a chunk buffer every hair pass reads) out; shaders/shadow_strands.wgsl over shaders/shadow_lookup.wgsl.
//!
//! Only grid vertices (every `shadows.vertex_step`-th and the tip) are looked up, and of those only the ones the camera
//! draws where it draws a coarser multiple of the grid (the level of detail's vertex step); the hair passes interpolate
//! between them. CPU twin: src/twin/hair.rs `lookup_step`, `transmittance_span`.

use super::FrameCtx;
use crate::render::record::PassId;
use crate::render::ribbon::drawn_vertices;
use crate::render::shadow::{self, ShadowMaps};
use crate::twin::hair::lookup_step;

/// Look up every strand vertex the camera's passes read.
pub fn run(ctx: &FrameCtx, maps: &ShadowMaps) {
    let light = shadow::vertex_step(ctx.groom);
    let frame_step = ctx.view_uniforms.vertex_step;
    let drawn = |chunk: &crate::render::scene::StrandChunk| {
        let step = lookup_step(light, frame_step.max(chunk.vertex_step));
        drawn_vertices(ctx.strands.vertices_per_strand, step)
    };
    ctx.timed(
        PassId::ShadowStrands,
        "shadows.enabled: transmittance per strand vertex, once for every hair pass",
        |enc| {
            ctx.pipes
                .strand_shadow
                .encode(enc, &ctx.view, &maps.bind, &ctx.strands, drawn);
        },
    );
}
