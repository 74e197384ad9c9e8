//! comb: a data-driven groom asset pipeline and strand-based hair renderer. Groom files in; baked guides, USD curves and rendered EXR layers out.
#![warn(missing_docs)]

pub mod bench;
pub mod cli;
pub mod export;
pub mod farm;
pub mod gpu;
pub mod groom;
pub mod ground_truth;
pub mod reload;
pub mod render;
pub mod sim;
pub mod twin;
#[cfg(feature = "view")]
pub mod view;
