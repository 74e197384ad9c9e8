//! Frame records: what a caller asks for (`Request`; `Layer` is the groom's `outputs.layers` vocabulary) in; what a frame gives back (`Frame`: its layers' pixels, the plan it ran, every pass by `PassId` with why and time) out.

use super::plan::FramePlan;

pub use crate::groom::outputs::Layer;

/// What to render.
#[derive(Clone, Debug)]
pub struct Request {
    /// Image width.
    pub width: u32,
    /// Image height.
    pub height: u32,
    /// Layers to produce.
    pub layers: Vec<Layer>,
    /// Also time the raster floor: the same strands as flat strips, no blending, no shading.
    pub floor: bool,
}

impl Request {
    /// Whether any of the layers is asked for.
    pub fn wants(&self, pick: impl Fn(&Layer) -> bool) -> bool {
        self.layers.iter().any(pick)
    }
}

/// Every pass a frame can run, by what it does; [`PassId::name`] is what `--explain`, the bench and the viewer print.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum PassId {
    /// Strands from guides (passes/interpolate.rs).
    Interpolate,
    /// The scalp's depth from the light (passes/light_maps.rs).
    ShadowScalp,
    /// Compute light raster: ribbon corners in the map's window.
    ShadowExpand,
    /// The nearest hair depth from the light.
    ShadowZ0,
    /// Deep opacity layers, one pass of up to 8 layers each (compute: all layers in pass 0).
    ShadowOpacity(u32),
    /// Transmittance per strand vertex (passes/shadow_lookup.rs).
    ShadowStrands,
    /// The shading model per strand vertex (passes/shade.rs).
    ShadeStrands,
    /// Lit scalp colour and depth (passes/scalp.rs).
    Scalp,
    /// Opaque hair (passes/hair.rs).
    HairOpaque,
    /// Unsorted alpha-blended hair (passes/hair.rs).
    HairBlend,
    /// Weighted blended OIT accumulation (passes/weighted.rs).
    HairWeighted,
    /// Depth-only hair, for the depth layer of a path that writes none (passes/hair.rs).
    HairDepth,
    /// Compute peel: ribbon corners in window space (passes/peel.rs).
    PeelExpand,
    /// Compute peel: each pixel's k nearest fragments.
    PeelSelect,
    /// Compute peel: the kept fragments shaded.
    PeelResolve,
    /// One raster depth-peeling layer.
    Peel(u32),
    /// The raster peel that found its layer empty.
    PeelEnd,
    /// Every fragment into per-pixel lists (passes/fragment_lists.rs).
    ListsDraw,
    /// The lists sorted and composited.
    ListsResolve,
    /// One layer of the exact peel (the lists overflowed, or the exact layer's fallback).
    ExactPeel(u32),
    /// The exact peel's empty layer.
    ExactPeelEnd,
    /// Transmittance at the nearest surface (passes/shadow_view.rs).
    ShadowView,
    /// Every fragment and its strand into per-pixel lists, for the deep image (passes/deep.rs).
    DeepLists,
    /// The deep image's samples read back and sorted per pixel (from the lists, or the peel's layers).
    DeepGather,
    /// Layers read back and composited (passes/readback.rs).
    Readback,
    /// Pipelines built on first use during the frame.
    Compile,
}

impl PassId {
    /// The printed name (`peel.0`, `reference.lists`, ...).
    pub fn name(self) -> String {
        match self {
            PassId::Interpolate => "interpolate".into(),
            PassId::ShadowScalp => "shadow.scalp".into(),
            PassId::ShadowExpand => "shadow.expand".into(),
            PassId::ShadowZ0 => "shadow.z0".into(),
            PassId::ShadowOpacity(i) => format!("shadow.opacity.{i}"),
            PassId::ShadowStrands => "shadow.strands".into(),
            PassId::ShadeStrands => "shade.strands".into(),
            PassId::Scalp => "scalp".into(),
            PassId::HairOpaque => "hair.opaque".into(),
            PassId::HairBlend => "hair.blend".into(),
            PassId::HairWeighted => "hair.weighted".into(),
            PassId::HairDepth => "hair.depth".into(),
            PassId::PeelExpand => "peel.expand".into(),
            PassId::PeelSelect => "peel.select".into(),
            PassId::PeelResolve => "peel.resolve".into(),
            PassId::Peel(i) => format!("peel.{i}"),
            PassId::PeelEnd => "peel.end".into(),
            PassId::ListsDraw => "reference.lists".into(),
            PassId::ListsResolve => "reference.resolve".into(),
            PassId::ExactPeel(i) => format!("reference.{i}"),
            PassId::ExactPeelEnd => "reference.end".into(),
            PassId::ShadowView => "shadow.view".into(),
            PassId::DeepLists => "deep.lists".into(),
            PassId::DeepGather => "deep.gather".into(),
            PassId::Readback => "readback".into(),
            PassId::Compile => "compile".into(),
        }
    }

    /// The frame's work, as the bench and `--timings` add it up: every pass but readback.
    pub fn counts_in_frame(self) -> bool {
        self != PassId::Readback
    }

    /// A raster peel loop's layers (`Peel(i)`, `PeelEnd`) as its first, the same for the exact peel: how a plan lists a loop
    /// whose length the GPU decides (it stops at the first empty layer).
    pub fn loop_head(self) -> PassId {
        match self {
            PassId::Peel(_) | PassId::PeelEnd => PassId::Peel(0),
            PassId::ExactPeel(_) | PassId::ExactPeelEnd => PassId::ExactPeel(0),
            other => other,
        }
    }
}

/// One pass that ran.
#[derive(Clone, Debug)]
pub struct Pass {
    /// Which pass.
    pub id: PassId,
    /// Why it ran.
    pub why: String,
    /// Milliseconds: GPU time from the previous pass's end to this pass's end (see render/timeline.rs),
    /// or wall time (encode + submit + wait) where the device has no timestamp queries.
    pub ms: f64,
    /// Where `ms` comes from until the frame's timestamps are read.
    pub(crate) clock: Option<usize>,
}

impl Pass {
    /// A pass timed by the wall clock.
    pub fn wall(id: PassId, why: impl Into<String>, ms: f64) -> Pass {
        Pass {
            id,
            why: why.into(),
            ms,
            clock: None,
        }
    }

    /// The printed name.
    pub fn name(&self) -> String {
        self.id.name()
    }
}

/// A rendered frame.
#[derive(Clone, Debug, Default)]
pub struct Frame {
    /// Width.
    pub width: u32,
    /// Height.
    pub height: u32,
    /// Requested layers with their pixels (`Layer::channels` per pixel, row-major from the top).
    pub layers: Vec<(Layer, Vec<f32>)>,
    /// Shadow map size (the size of `opacity.N` layers), 0 when no maps were made.
    pub shadow_map_size: u32,
    /// The plan the frame ran (None only for a default frame).
    pub plan: Option<FramePlan>,
    /// The passes that ran, in order.
    pub passes: Vec<Pass>,
    /// Wall time of the raster floor pass, when requested (not part of the frame).
    pub floor_ms: Option<f64>,
    /// Peel layers that held fragments.
    pub peel_layers: u32,
    /// Every fragment of every pixel with its strand, the scalp last (plan.deep_exact: the deep layer's exact source and
    /// the crypto mattes).
    pub deep_exact: Option<crate::export::deep::DeepImage>,
    /// The deep image from the depth peel's layers (plan.deep_peel).
    pub deep_peel: Option<crate::export::deep::DeepImage>,
}

impl Frame {
    /// Pixels of a layer.
    pub fn layer(&self, layer: &Layer) -> Option<&[f32]> {
        self.layers.iter().find(|(l, _)| l == layer).map(|(_, d)| &d[..])
    }

    /// Width and height of a layer's image.
    pub fn size_of(&self, layer: &Layer) -> (u32, u32) {
        match layer {
            Layer::Opacity(_) => (self.shadow_map_size, self.shadow_map_size),
            _ => (self.width, self.height),
        }
    }

    /// The frame's time: every pass that counts in a frame (all but readback and compile), ms.
    pub fn counted_ms(&self) -> f64 {
        self.passes
            .iter()
            .filter(|p| p.id.counts_in_frame())
            .map(|p| p.ms)
            .sum()
    }

    /// The deep layer's image: from the peel when it was asked that way, else the exact one.
    pub fn deep(&self) -> Option<&crate::export::deep::DeepImage> {
        self.deep_peel.as_ref().or(self.deep_exact.as_ref())
    }

    /// The ids of the passes that ran, in order.
    pub fn pass_ids(&self) -> Vec<PassId> {
        self.passes.iter().map(|p| p.id).collect()
    }
}
