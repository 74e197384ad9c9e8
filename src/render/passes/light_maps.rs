//! The light's deep opacity maps: the scene and the light plan in, `ShadowMaps` (scalp depth, hair Z0, cumulative opacity layers) out.
//!
//! `shadow.scalp` draws the scalp's depth (shaders/scalp.wgsl); Z0 and opacity are drawn either by raster passes
//! (shaders/ribbon.wgsl `fs_opacity`, `fs_opacity4`: 8 cumulative layers per pass, additive) or by the compute
//! rasterizer (shaders/compute_raster.wgsl: `shadow.expand`, Z0 by atomic min, every layer's opacity by fixed-point
//! atomic adds, each copied into the same map textures). Both light passes draw every `shadows.vertex_step`-th vertex.

use super::scalp::ScalpKind;
use super::FrameCtx;
use crate::gpu::types::FrameUniforms;
use crate::render::context::GpuError;
use crate::render::pipeline::{self, Shading};
use crate::render::plan::{LightPlan, Rasterizer};
use crate::render::record::PassId;
use crate::render::ribbon::RibbonKind;
use crate::render::shadow::{self, ShadowMaps, LAYERS_PER_PASS};
use crate::render::uniforms;

/// Draw the maps the plan asks for.
pub fn run(ctx: &FrameCtx, plan: &LightPlan) -> Result<ShadowMaps, GpuError> {
    let (g, scene, light) = (ctx.groom, ctx.scene, &ctx.light);
    let pipes = ctx.pipes;
    let maps = shadow::allocate(
        ctx.gpu,
        &pipes.targets,
        &pipes.shadow_layout,
        plan.map_size,
        plan.layers,
    );
    let mut base = uniforms::light_uniforms(g, light);
    uniforms::apply_lod(&mut base, ctx.plan.lod.cull);
    let light_bind = ctx.bind(&base, Shading::default());
    let why = plan.why;
    ctx.timed(
        PassId::ShadowScalp,
        format!("{why}: the scalp's depth from the light (it occludes hair behind it)"),
        |enc| {
            let mut pass = pipeline::render_pass(
                enc,
                "comb.shadow.scalp",
                &[],
                Some((&maps.scalp.view, pipeline::CLEAR_DEPTH)),
                None,
            );
            if g.scalp.visible {
                pipes.scalp.draw(
                    &mut pass,
                    ScalpKind::DepthOnly,
                    ctx.plan.scalp.light,
                    &light_bind.bind,
                    None,
                    None,
                    &scene.scalp,
                    &ctx.scalp_instances,
                );
            }
        },
    );
    if let (Rasterizer::Compute, Some(stage)) = (plan.raster.raster, &pipes.compute_raster) {
        let prepared = stage.prepare_light(ctx.gpu, &ctx.strands, &light_bind, plan.layers, plan.map_size);
        ctx.timed(
            PassId::ShadowExpand,
            format!(
                "{why}, compute raster: both ribbon corners of every vertex the light draws, in the map's window, once"
            ),
            |enc| {
                stage.encode_light_expand(enc, &light_bind, &ctx.binds, &prepared);
            },
        );
        ctx.timed(
            PassId::ShadowZ0,
            format!("{why}, compute raster: the nearest hair depth from the light (Z0), by atomic min"),
            |enc| {
                stage.encode_light_z0(enc, &light_bind, &ctx.binds, &prepared, &maps.z0);
            },
        );
        let views = [
            shadow::opacity_layer_view(&maps, 0),
            shadow::opacity_layer_view(&maps, 1),
        ];
        ctx.timed(
            PassId::ShadowOpacity(0),
            format!(
                "{why}, compute raster: opacity layers 0..{} of {}, by fixed-point atomic adds",
                plan.layers, plan.layers
            ),
            |enc| {
                stage.encode_light_opacity(enc, &light_bind, &ctx.binds, &prepared, [&views[0], &views[1]]);
            },
        );
        return Ok(maps);
    }
    let reason = plan.raster.reason();
    ctx.timed(
        PassId::ShadowZ0,
        format!("{why}: the nearest hair depth from the light (Z0) (shadows.raster: {reason})"),
        |enc| {
            let mut pass = pipeline::render_pass(
                enc,
                "comb.shadow.z0",
                &[],
                Some((&maps.z0.view, pipeline::CLEAR_DEPTH)),
                None,
            );
            pipes.ribbon.draw(
                &mut pass,
                RibbonKind::DepthOnly,
                &light_bind,
                &ctx.strands,
                &ctx.binds,
                &[],
            );
        },
    );
    let z0_bind = pipes.ribbon.bind_peel_depth(ctx.gpu, &maps.z0.view);
    for p in 0..plan.opacity_passes() {
        let first = p * LAYERS_PER_PASS;
        let bind = ctx.bind(
            &FrameUniforms {
                shadow_layer_base: first,
                ..base
            },
            Shading::default(),
        );
        let views = [
            shadow::opacity_layer_view(&maps, 2 * p),
            shadow::opacity_layer_view(&maps, 2 * p + 1),
        ];
        // A pass with at most 4 layers left draws into one target.
        let (kind, targets) = if plan.layers - first <= 4 {
            (RibbonKind::Opacity4, 1)
        } else {
            (RibbonKind::Opacity, 2)
        };
        let attachments = [
            pipeline::color(&views[0], pipeline::CLEAR),
            pipeline::color(&views[1], pipeline::CLEAR),
        ];
        let why = format!(
            "{why}: opacity layers {first}..{} of {}",
            (first + LAYERS_PER_PASS).min(plan.layers),
            plan.layers
        );
        ctx.timed(PassId::ShadowOpacity(p), why, |enc| {
            let mut pass = pipeline::render_pass(enc, "comb.shadow.opacity", &attachments[..targets], None, None);
            pipes
                .ribbon
                .draw(&mut pass, kind, &bind, &ctx.strands, &ctx.binds, &[(2, &z0_bind)]);
        });
    }
    Ok(maps)
}
