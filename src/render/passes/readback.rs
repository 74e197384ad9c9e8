//! `readback`: the passes' typed outputs (hair layers, the exact layer, the shadow view, the maps) in; the requested layers' pixels, composited on the CPU (passes/composite.rs), out.

use super::composite::{composite_under, composite_weighted};
use super::{deep, FrameCtx, HairLayers, Over};
use crate::render::context::GpuError;
use crate::render::record::{Layer, Pass, PassId};
use crate::render::shadow::ShadowMaps;
use crate::render::targets::{self, Target};
use std::time::Instant;

/// What the frame's passes produced, for read-back.
pub struct Outputs<'a> {
    /// The hair over the scalp.
    pub hair: HairLayers,
    /// The exact composite's pixels for the `exact` layer (when the method is not exact).
    pub exact: Option<Vec<f32>>,
    /// The `shadow` layer's target.
    pub shadow_view: Option<Target>,
    /// The light's maps (the `opacity.N` layers).
    pub maps: Option<&'a ShadowMaps>,
    /// The scalp's depth behind the peel's layers, when the deep image is made from them (plan.deep_peel); its colour
    /// is the hair's base.
    pub peel_scalp: Option<deep::ScalpDepth>,
}

/// The requested layers with their pixels, and the peel layers that held fragments.
pub struct Read {
    /// Each requested layer's pixels, in request order.
    pub layers: Vec<(Layer, Vec<f32>)>,
    /// Peel layers that held fragments.
    pub peel_layers: u32,
    /// The deep image from the peel's layers (plan.deep_peel).
    pub deep_peel: Option<crate::export::deep::DeepImage>,
}

/// Read back and composite; the `readback` pass is recorded on `ctx`.
pub fn run(ctx: &FrameCtx, out: Outputs) -> Result<Read, GpuError> {
    let gpu = ctx.gpu;
    gpu.wait();
    let t = Instant::now();
    let compiled_before = ctx.pipes.compiles.snapshot().1;
    let req = ctx.req;
    let needs_beauty = req.wants(|l| matches!(l, Layer::Beauty | Layer::Alpha))
        || (!ctx.plan.exact_layer && req.layers.contains(&Layer::Exact));
    let wants_peels = needs_beauty || out.peel_scalp.is_some() || req.wants(|l| matches!(l, Layer::Peel(_)));
    let (peels, peel_layers) = match &out.hair.over {
        Over::Peeled { colors, .. } => (
            if wants_peels {
                colors
                    .iter()
                    .map(|c| targets::read(gpu, c))
                    .collect::<Result<Vec<_>, _>>()?
            } else {
                Vec::new()
            },
            colors.len() as u32,
        ),
        Over::Nearest(n) => {
            let filled = n.filled(gpu)?;
            (
                if wants_peels {
                    (0..filled).map(|i| n.read(gpu, i)).collect::<Result<Vec<_>, _>>()?
                } else {
                    Vec::new()
                },
                filled,
            )
        }
        Over::Exact { peels, peeled, .. } => (peels.clone(), *peeled),
        _ => (Vec::new(), 0),
    };
    // The hair's base (the scalp's colour under a depth peel), read once for the beauty and the peel's deep image.
    let base = if (needs_beauty && !matches!(out.hair.over, Over::Exact { .. })) || out.peel_scalp.is_some() {
        Some(targets::read(gpu, &out.hair.base)?)
    } else {
        None
    };
    let (deep_peel, deep_ms) = match (&out.peel_scalp, &base) {
        (Some(scalp), Some(base)) => {
            let t = Instant::now();
            let image = peel_deep(ctx, &out.hair, &peels, base, &scalp.depth)?;
            let why = format!(
                "deep: {} samples from the depth peel's {} layers (outputs.deep_source = peel)",
                image.samples(),
                peels.len()
            );
            let ms = t.elapsed().as_secs_f64() * 1e3;
            ctx.push(Pass::wall(PassId::DeepGather, why, ms + scalp.ms));
            (Some(image), ms)
        }
        _ => (None, 0.0),
    };
    let beauty = if needs_beauty {
        Some(composite(ctx, &out.hair, &peels, base)?)
    } else {
        None
    };
    // Fragment lists or the exact peel composited the exact layer already; the exact method's beauty is that layer.
    let exact = out.exact.or_else(|| beauty.clone());
    let (w, h) = ctx.size;
    let mut layers = Vec::with_capacity(req.layers.len());
    for layer in &req.layers {
        let pixels = match layer {
            Layer::Beauty => beauty.clone().unwrap_or_default(),
            Layer::Alpha => beauty
                .as_ref()
                .map(|b| b.chunks_exact(4).map(|p| p[3]).collect())
                .unwrap_or_default(),
            Layer::Depth => {
                let depth = targets::read(gpu, &out.hair.depth)?;
                match &out.hair.over {
                    Over::Nearest(n) => n.read_depth(gpu, &depth)?,
                    _ => depth,
                }
                .into_iter()
                .map(|d| ctx.camera.linear_depth(d))
                .collect()
            }
            Layer::Peel(i) => match peels.get(*i as usize) {
                Some(p) => p.clone(),
                None => vec![0.0; (w * h * 4) as usize], // peeling stopped early: this layer is empty
            },
            Layer::Exact => exact.clone().unwrap_or_default(),
            Layer::Shadow => match &out.shadow_view {
                Some(view) => targets::read(gpu, view)?.chunks_exact(4).map(|p| p[0]).collect(),
                None => Vec::new(),
            },
            Layer::Opacity(i) => match out.maps {
                Some(maps) => targets::read_layer(gpu, &maps.opacity.texture, i / 4)?
                    .chunks_exact(4)
                    .map(|p| p[(i % 4) as usize])
                    .collect(),
                None => Vec::new(),
            },
            // Built from the deep samples (render/output.rs).
            Layer::Matte(_) | Layer::Deep => continue,
        };
        layers.push((layer.clone(), pixels));
    }
    let why = format!(
        "layers: {}",
        req.layers.iter().map(Layer::name).collect::<Vec<_>>().join(", ")
    );
    let compiled = ctx.pipes.compiles.snapshot().1 - compiled_before;
    ctx.push(Pass::wall(
        PassId::Readback,
        why,
        (t.elapsed().as_secs_f64() * 1e3 - compiled - deep_ms).max(0.0),
    ));
    Ok(Read {
        layers,
        peel_layers,
        deep_peel,
    })
}

/// The deep image from the peel's read-back layers: each layer's depth (raster: its depth target, layer 0's the hair's
/// nearest depth; compute: the kept keys), the scalp's colour (the base, read back) and depth.
fn peel_deep(
    ctx: &FrameCtx,
    hair: &HairLayers,
    peels: &[Vec<f32>],
    base: &[f32],
    scalp_depth: &[f32],
) -> Result<crate::export::deep::DeepImage, GpuError> {
    let gpu = ctx.gpu;
    let pixels = (ctx.size.0 * ctx.size.1) as usize;
    let depths: Vec<Vec<Option<f32>>> = match &hair.over {
        Over::Peeled { later_depths, .. } => std::iter::once(&hair.depth)
            .chain(later_depths)
            .take(peels.len())
            .map(|d| targets::read(gpu, d).map(|v| v.into_iter().map(Some).collect()))
            .collect::<Result<_, _>>()?,
        Over::Nearest(n) => {
            let kept = n.read_depths(gpu)?;
            let k = n.layers as usize;
            (0..peels.len())
                .map(|i| (0..pixels).map(|p| kept[p * k + i]).collect())
                .collect()
        }
        _ => Vec::new(),
    };
    Ok(deep::from_peel(
        &ctx.camera,
        ctx.size,
        peels,
        &depths,
        base,
        scalp_depth,
    ))
}

/// The scalp's colour (`base`, read back) with the path's layers composited over it.
fn composite(
    ctx: &FrameCtx,
    hair: &HairLayers,
    peels: &[Vec<f32>],
    base: Option<Vec<f32>>,
) -> Result<Vec<f32>, GpuError> {
    // The exact path composited over the scalp already: no base to read.
    if let Over::Exact { pixels, .. } = &hair.over {
        return Ok(pixels.clone());
    }
    let gpu = ctx.gpu;
    let mut base = match base {
        Some(b) => b,
        None => targets::read(gpu, &hair.base)?,
    };
    match &hair.over {
        // Exact returned above.
        Over::Nothing | Over::Exact { .. } => {}
        Over::Peeled { .. } | Over::Nearest(_) => composite_under(peels, &mut base),
        Over::Weighted { accum, revealage } => {
            composite_weighted(&targets::read(gpu, accum)?, &targets::read(gpu, revealage)?, &mut base)
        }
    }
    Ok(base)
}
