//! The GPU renderer (no window, no command line): a baked scene in, interpolated strands, shaded ribbons, composited image layers and pass timings out.
//!
//! Layers, top to bottom (each imports only from those below it): `frame` (the frame function) and `output` (requests
//! from grooms, EXR parts, reports) -> `passes/` (one file per pass) -> `plan`, `record` (the frame's record holds its
//! plan) and the rasterizers (`ribbon`, `compute_raster`, `vertex_stage`) -> `scene`, `request`, `timeline`, `pipeline`,
//! `uniforms`, `shadow`, `targets`, `shaders`, `camera`, `context`.

pub mod camera;
pub mod compute_raster;
pub mod context;
pub mod frame;
pub mod output;
pub mod passes;
pub mod pipeline;
pub mod plan;
pub mod record;
pub mod request;
pub mod ribbon;
pub mod scene;
pub mod shaders;
pub mod shadow;
pub mod targets;
pub mod timeline;
pub mod uniforms;
pub mod vertex_stage;

pub use context::{Gpu, GpuError};
pub use frame::Renderer;
pub use plan::FramePlan;
pub use record::{Frame, Layer, Pass, PassId, Request};
pub use scene::SceneGpu;
