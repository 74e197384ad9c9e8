//! Frame records: a frame's layers, plan and passes in; what a frame gives back (`Frame`: its layers' pixels, the plan it ran, every `Pass` by `PassId` with why and time) out. What a caller asks for (`Request`, `Layer`) and the pass names (`PassId`) are request.rs's, below the plan, re-exported here.

use super::plan::FramePlan;

pub use super::request::{Layer, PassId, Request};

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
    /// Strands each placement's camera passes skipped as wholly behind the scalp (plan.occlusion; None without it).
    pub occluded: Option<Vec<u64>>,
}

impl Frame {
    /// Strands the camera's passes skipped as wholly behind the scalp, over every placement (0 without occlusion).
    pub fn occluded_strands(&self) -> u64 {
        self.occluded.as_ref().map_or(0, |v| v.iter().sum())
    }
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

    /// The frame with `Renderer::prepare`'s pass first (the upload of the scene it rendered): one `interpolate` row,
    /// the upload's time added to the frame's own interpolation where the frame filled strands.
    pub fn with_prepare(mut self, prepare: Pass) -> Frame {
        match self.passes.iter().position(|p| p.id == PassId::Interpolate) {
            Some(i) => {
                let mut own = self.passes.remove(i);
                own.ms += prepare.ms;
                own.why = format!("{}; {}", prepare.why, own.why);
                self.passes.insert(0, own);
            }
            None => self.passes.insert(0, prepare),
        }
        self
    }

    /// The ids of the passes that ran, in order.
    pub fn pass_ids(&self) -> Vec<PassId> {
        self.passes.iter().map(|p| p.id).collect()
    }
}
