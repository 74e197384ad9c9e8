//! Strand colour: groom colour (sRGB) + per-strand variation factor in, linear RGB out. Mirrored in the shaders.

use glam::Vec3;

pub use crate::groom::color::{linear_to_srgb, srgb_to_linear};

/// Brightness change per unit of `strands.color_variation` at variation factor +-1.
pub const VARIATION_SCALE: f32 = 0.1;

/// The linear colour of one strand: base colour scaled by `1 + 0.1 * color_variation * factor`, never negative.
pub fn strand_color(base_srgb: [f32; 3], color_variation: f32, factor: f32) -> Vec3 {
    let base = Vec3::from(base_srgb.map(srgb_to_linear));
    base * (1.0 + VARIATION_SCALE * color_variation * factor).max(0.0)
}
