//! Depth peeling: the scalp's layers and the strands in; the k nearest hair layers (premultiplied RGBA, nearest first) and the nearest depth out.
//!
//! Raster (`peel.N`, shaders/ribbon.wgsl `fs_peel_first` / `fs_peel`): one pass per layer, each discarding at or in
//! front of the previous layer's depth, the nearest survivor winning; an occlusion query stops at the first empty layer.
//! The exact method's fallback (`exact.N`) peels the same way until empty. Compute (shaders/compute_raster.wgsl):
//! `peel.expand` (ribbon corners in window space), `peel.select` (each pixel keeps its k nearest fragments with a 64-bit
//! atomic cascade), `peel.resolve` (only the kept fragments shaded, on the 8x8 tiles that hold hair): the same layers.

use super::composite::{over_base, under};
use super::hair::copy_whole;
use super::{FrameCtx, HairLayers, Over, ScalpLayers};
use crate::render::compute_raster::{ComputeRaster, PeelImage};
use crate::render::context::GpuError;
use crate::render::pipeline;
use crate::render::record::PassId;
use crate::render::ribbon::RibbonKind;
use crate::render::shadow::ShadowMaps;
use crate::render::targets::{self, Target, COLOR_FORMAT, DEPTH_FORMAT};

/// Most layers the exact peel draws before giving up (it stops at the first empty layer).
pub const MAX_EXACT_LAYERS: u32 = 1024;

/// Which raster peel loop: depth peeling's k layers (why hardware: the plan's reason), or the exact method's peel until empty.
#[derive(Clone, Copy, Debug)]
pub enum Loop<'a> {
    /// `transparency.method = depth_peel` on the raster path.
    DepthPeel {
        /// k.
        layers: u32,
        /// Why the raster passes (appended to the first layer's reason).
        why_raster: &'a str,
    },
    /// Peel until a layer is empty (at most [`MAX_EXACT_LAYERS`]).
    Exact,
}

impl Loop<'_> {
    fn max_layers(self) -> u32 {
        match self {
            Loop::DepthPeel { layers, .. } => layers,
            Loop::Exact => MAX_EXACT_LAYERS,
        }
    }

    fn layer(self, i: u32) -> PassId {
        match self {
            Loop::DepthPeel { .. } => PassId::Peel(i),
            Loop::Exact => PassId::ExactPeel(i),
        }
    }

    fn end(self) -> PassId {
        match self {
            Loop::DepthPeel { .. } => PassId::PeelEnd,
            Loop::Exact => PassId::ExactPeelEnd,
        }
    }
}

/// Raster peeling, front to back, until the loop's last layer or the first empty one.
pub fn raster(ctx: &FrameCtx, peel: Loop, scalp: ScalpLayers, maps: &ShadowMaps) -> Result<HairLayers, GpuError> {
    let gpu = ctx.gpu;
    let max_layers = peel.max_layers();
    // One occlusion query per layer, each resolved to its own aligned slot; the CPU reads each layer's count before drawing
    // the next, so peeling stops at the first empty layer.
    const SLOT: u64 = wgpu::QUERY_RESOLVE_BUFFER_ALIGNMENT;
    let query = gpu.device.create_query_set(&wgpu::QuerySetDescriptor {
        label: Some("comb.peel.samples"),
        ty: wgpu::QueryType::Occlusion,
        count: max_layers.max(1),
    });
    let resolve = gpu.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("comb.peel.samples"),
        size: SLOT * max_layers.max(1) as u64,
        usage: wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
        mapped_at_creation: false,
    });
    let samples = |i: u32| -> Result<u64, GpuError> {
        let bytes = gpu.read_buffer_at(&resolve, SLOT * i as u64, 8)?;
        Ok(u64::from_le_bytes(bytes[..8].try_into().expect("8 bytes")))
    };
    let mut layers: Vec<(Target, Target)> = Vec::new();
    // The exact peel may run hundreds of layers: each is read back and composited as it finishes (the same sums in the
    // same order as `composite_under`), and only the first, the previous depth and the requested peel.N layers are kept.
    let exact = matches!(peel, Loop::Exact);
    let keep_peels = ctx
        .req
        .layers
        .iter()
        .filter_map(|l| {
            if let crate::render::record::Layer::Peel(i) = l {
                Some(*i as usize + 1)
            } else {
                None
            }
        })
        .max()
        .unwrap_or(0);
    let mut accumulated: Option<Vec<f32>> = None;
    let mut kept_peels: Vec<Vec<f32>> = Vec::new();
    let mut first_depth: Option<Target> = None;
    let mut last_depth: Option<Target> = None;
    let mut peeled = 0u32;
    for i in 0..max_layers {
        let color = ctx.target("comb.peel.color", COLOR_FORMAT);
        let depth = ctx.target("comb.peel.depth", DEPTH_FORMAT);
        // Layer 0 has nothing in front of it (RibbonKind::PeelFirst); later layers peel behind the previous one.
        let previous_depth = if exact {
            last_depth.as_ref().or(first_depth.as_ref())
        } else {
            layers.last().map(|(_, d)| d)
        };
        let previous = previous_depth.map(|d| ctx.pipes.ribbon.bind_peel_depth(gpu, &d.view));
        let why = match peel {
            Loop::Exact => "exact: peel until a layer is empty".to_string(),
            Loop::DepthPeel { why_raster, .. } if i == 0 => {
                format!("depth_peel: layer 1 of at most {max_layers} (transparency.raster: {why_raster})")
            }
            Loop::DepthPeel { .. } => format!("depth_peel: layer {} of at most {max_layers}", i + 1),
        };
        ctx.timed(peel.layer(i), why, |enc| {
            copy_whole(enc, &scalp.depth, &depth);
            {
                let mut pass = pipeline::render_pass(
                    enc,
                    "comb.peel",
                    &[pipeline::color(&color.view, pipeline::CLEAR)],
                    Some((&depth.view, wgpu::LoadOp::Load)),
                    Some(&query),
                );
                pass.begin_occlusion_query(i);
                let ribbon = &ctx.pipes.ribbon;
                match &previous {
                    None => ribbon.draw(
                        &mut pass,
                        RibbonKind::PeelFirst,
                        &ctx.view,
                        &ctx.strands,
                        &ctx.binds,
                        &[(3, &maps.bind)],
                    ),
                    Some(previous) => ribbon.draw(
                        &mut pass,
                        RibbonKind::Peel,
                        &ctx.view,
                        &ctx.strands,
                        &ctx.binds,
                        &[(2, previous), (3, &maps.bind)],
                    ),
                }
                pass.end_occlusion_query();
            }
            enc.resolve_query_set(&query, i..i + 1, &resolve, SLOT * i as u64);
        });
        if samples(i)? == 0 {
            // The pass found no fragment behind the previous layer: peeling stops.
            let why = match peel {
                Loop::DepthPeel { why_raster, .. } if i == 0 => {
                    format!("layer 1 is empty: peeling stops (transparency.raster: {why_raster})")
                }
                _ => format!("layer {} is empty: peeling stops", i + 1),
            };
            ctx.rename_last(peel.end(), why);
            break;
        }
        peeled += 1;
        if exact {
            let pixels = targets::read(gpu, &color)?;
            let acc = accumulated.get_or_insert_with(|| vec![0.0; pixels.len()]);
            under(acc, &pixels);
            if kept_peels.len() < keep_peels {
                kept_peels.push(pixels);
            }
            // The previous layer's depth is all the next one needs; the first is the nearest hair's.
            match first_depth {
                None => first_depth = Some(depth),
                Some(_) => last_depth = Some(depth),
            }
        } else {
            layers.push((color, depth));
        }
        if exact && i + 1 == max_layers {
            return Err(GpuError::Stage {
                stage: "exact",
                message: format!("more than {MAX_EXACT_LAYERS} layers of fragments; the exact method did not finish"),
            });
        }
    }
    if exact {
        let mut pixels = targets::read(gpu, &scalp.color)?;
        if let Some(acc) = &accumulated {
            over_base(acc, &mut pixels);
        }
        let depth_has_hair = first_depth.is_some();
        return Ok(HairLayers {
            base: scalp.color,
            over: Over::Exact {
                pixels,
                peels: kept_peels,
                peeled,
            },
            depth: first_depth.unwrap_or(scalp.depth),
            depth_has_hair,
        });
    }
    let (colors, mut later_depths): (Vec<Target>, Vec<Target>) = layers.into_iter().unzip();
    let nearest = (!later_depths.is_empty()).then(|| later_depths.remove(0));
    let depth_has_hair = nearest.is_some();
    Ok(HairLayers {
        base: scalp.color,
        over: Over::Peeled { colors, later_depths },
        depth: nearest.unwrap_or(scalp.depth),
        depth_has_hair,
    })
}

/// Compute peeling: k layers in three passes.
pub fn compute(ctx: &FrameCtx, stage: &ComputeRaster, k: u32, scalp: ScalpLayers) -> HairLayers {
    let (view, binds) = (&ctx.view, &ctx.binds);
    let image = PeelImage {
        layers: k,
        size: ctx.size,
        hair_rect: ctx.plan.lod.hair_rect,
    };
    let prepared = stage.prepare(ctx.gpu, &ctx.strands, view, &scalp.depth, image);
    ctx.timed(
        PassId::PeelExpand,
        "depth_peel, compute raster: both ribbon corners of every strand vertex in window space, once",
        |enc| stage.encode_expand(enc, view, binds, &prepared),
    );
    let why = format!("depth_peel, compute raster: every ribbon rasterized in compute, each pixel's {k} nearest fragments in front of the scalp kept (64-bit atomics)");
    ctx.timed(PassId::PeelSelect, why, |enc| {
        stage.encode_select(enc, view, binds, &prepared)
    });
    ctx.timed(
        PassId::PeelResolve,
        format!("depth_peel, compute raster: the kept fragments shaded into {k} layers"),
        |enc| stage.encode_resolve(enc, view, binds, &prepared),
    );
    // The hair's nearest depth stays in the layers (read back under the scalp's: NearestLayers::read_depth).
    HairLayers {
        base: scalp.color,
        over: Over::Nearest(Box::new(prepared.into_output())),
        depth: scalp.depth,
        depth_has_hair: false,
    }
}
