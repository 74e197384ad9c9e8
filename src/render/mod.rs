//! The GPU renderer (no window, no command line): a baked scene in, interpolated strands, shaded ribbons, composited image layers and pass timings out.

pub mod camera;
pub mod context;
pub mod frame;
pub mod interpolate;
pub mod compute_raster;
pub mod reference;
pub mod ribbon;
pub mod scalp;
pub mod shaders;
pub mod shadow;
pub mod targets;
pub mod timeline;
pub mod vertex_stage;

pub use context::{Gpu, GpuError};
pub use frame::{Frame, Layer, Renderer, Request};
