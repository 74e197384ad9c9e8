//! Strand colour: groom colour (sRGB) + per-strand variation factor in, linear RGB out. Mirrored in the shaders.

use glam::Vec3;

/// sRGB-encoded [0, 1] to linear (IEC 61966-2-1).
pub fn srgb_to_linear(c: f32) -> f32 {
    if c <= 0.04045 { c / 12.92 } else { ((c + 0.055) / 1.055).powf(2.4) }
}

/// Linear [0, 1] to sRGB-encoded.
pub fn linear_to_srgb(c: f32) -> f32 {
    let c = c.clamp(0.0, 1.0);
    if c <= 0.003_130_8 { c * 12.92 } else { 1.055 * c.powf(1.0 / 2.4) - 0.055 }
}

/// Brightness change per unit of `strands.color_variation` at variation factor +-1.
pub const VARIATION_SCALE: f32 = 0.1;

/// The linear colour of one strand: base colour scaled by `1 + 0.1 * color_variation * factor`, never negative.
pub fn strand_color(base_srgb: [f32; 3], color_variation: f32, factor: f32) -> Vec3 {
    let base = Vec3::from(base_srgb.map(srgb_to_linear));
    base * (1.0 + VARIATION_SCALE * color_variation * factor).max(0.0)
}
