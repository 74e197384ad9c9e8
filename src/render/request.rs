//! What a frame is asked for and which passes it can run: nothing in; `Request` (size, layers, floor), `Layer` (the groom's `outputs.layers` vocabulary) and `PassId` (every pass by what it does, and its printed name) out. Below the plan (plan.rs reads all three) and the frame's record (record.rs re-exports them).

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
    /// The scalp's depth pyramid and the strands wholly behind it (passes/occlusion.rs).
    Occlusion,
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
    /// The printed name (`peel.0`, `exact.lists`, ...).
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
            PassId::Occlusion => "occlusion".into(),
            PassId::HairOpaque => "hair.opaque".into(),
            PassId::HairBlend => "hair.blend".into(),
            PassId::HairWeighted => "hair.weighted".into(),
            PassId::HairDepth => "hair.depth".into(),
            PassId::PeelExpand => "peel.expand".into(),
            PassId::PeelSelect => "peel.select".into(),
            PassId::PeelResolve => "peel.resolve".into(),
            PassId::Peel(i) => format!("peel.{i}"),
            PassId::PeelEnd => "peel.end".into(),
            PassId::ListsDraw => "exact.lists".into(),
            PassId::ListsResolve => "exact.resolve".into(),
            PassId::ExactPeel(i) => format!("exact.{i}"),
            PassId::ExactPeelEnd => "exact.end".into(),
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
