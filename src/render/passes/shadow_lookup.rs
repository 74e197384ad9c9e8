//! `shadow.strands`: the light's maps and the strand chunks in, each drawn strand vertex's transmittance from the light (a chunk buffer every hair pass reads) out; shaders/shadow_strands.wgsl over shaders/shadow_lookup.wgsl.
//!
//! Only the vertices the light's passes drew (`shadows.vertex_step`) are looked up; the hair passes interpolate between
//! them. CPU twin: src/twin/hair.rs `transmittance_span`.

use super::FrameCtx;
use crate::render::record::PassId;
use crate::render::ribbon::drawn_vertices;
use crate::render::shadow::{self, ShadowMaps};

/// Look up every drawn strand vertex.
pub fn run(ctx: &FrameCtx, maps: &ShadowMaps) {
    let drawn = drawn_vertices(ctx.strands.vertices_per_strand, shadow::vertex_step(ctx.groom));
    ctx.timed(
        PassId::ShadowStrands,
        "shadows.enabled: transmittance per strand vertex, once for every hair pass",
        |enc| {
            ctx.pipes
                .strand_shadow
                .encode(enc, &ctx.view, &maps.bind, &ctx.strands, |_| drawn);
        },
    );
}
