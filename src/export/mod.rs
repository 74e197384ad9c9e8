//! Exports from CPU data: atomic file writes, multi-part EXR (+ PNG preview) and USD curves.

pub mod atomic;
pub mod curves;
pub mod exr;
pub mod usd;
