//! Exports from CPU data: atomic file writes and USD curves (EXR arrives with the renderer).

pub mod atomic;
pub mod usd;
