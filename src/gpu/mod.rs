//! GPU-facing data layouts (no device code): `#[repr(C)] Pod` structs mirrored in shaders/shared/types.wgsl.

pub mod types;
