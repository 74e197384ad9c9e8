//! CPU twins of the GPU stages and shading models: pure math, no wgpu, used by tests to check the GPU and by exports.

pub mod color;
pub mod hair;
pub mod interpolate;
pub mod lod;
pub mod occlusion;
pub mod shading;
pub mod simulate;
