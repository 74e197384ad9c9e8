//! Exports from CPU data: atomic file writes, multi-part EXR (+ PNG preview), deep EXR, Cryptomatte, USD and Alembic curves and marked sections of generated Markdown.

pub mod abc;
pub mod atomic;
pub mod cryptomatte;
pub mod curves;
pub mod deep;
pub mod exr;
pub mod sections;
pub mod usd;
