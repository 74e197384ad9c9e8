//! Exports from CPU data: atomic file writes, multi-part EXR (+ PNG preview), USD curves and marked sections of generated Markdown.

pub mod atomic;
pub mod curves;
pub mod exr;
pub mod sections;
pub mod usd;
