//! comb: a data-driven groom asset pipeline and strand-based hair renderer. Groom files in; baked guides, USD curves (and, with the renderer, EXR images) out.
#![warn(missing_docs)]

pub mod cli;
pub mod export;
pub mod groom;
pub mod reference;
