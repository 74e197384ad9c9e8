//! The viewport image: the renderer's beauty layer (premultiplied linear RGBA f32) in, 8-bit sRGB RGBA composited over the viewport background out (what egui draws).

use std::sync::OnceLock;

/// The viewport background behind the hair and scalp, linear RGB (a dark blue-grey, as in the seed's GUI).
pub const BACKGROUND: [f32; 3] = [0.010, 0.012, 0.018];

const LUT_SIZE: usize = 4096;

fn srgb_lut() -> &'static [u8; LUT_SIZE + 1] {
    static LUT: OnceLock<[u8; LUT_SIZE + 1]> = OnceLock::new();
    LUT.get_or_init(|| {
        let mut lut = [0u8; LUT_SIZE + 1];
        for (i, v) in lut.iter_mut().enumerate() {
            let l = i as f32 / LUT_SIZE as f32;
            let s = if l <= 0.003_130_8 {
                12.92 * l
            } else {
                1.055 * l.powf(1.0 / 2.4) - 0.055
            };
            *v = (s * 255.0 + 0.5).clamp(0.0, 255.0) as u8;
        }
        lut
    })
}

/// Encode one linear value to 8-bit sRGB (clamped; NaN is black).
pub fn encode_srgb(linear: f32) -> u8 {
    let l = if linear.is_nan() { 0.0 } else { linear.clamp(0.0, 1.0) };
    srgb_lut()[(l * LUT_SIZE as f32 + 0.5) as usize]
}

/// Composite premultiplied linear RGBA over `background` and encode as opaque 8-bit sRGB RGBA.
pub fn beauty_to_srgb8(beauty: &[f32], background: [f32; 3]) -> Vec<u8> {
    let mut out = Vec::with_capacity(beauty.len());
    for px in beauty.chunks_exact(4) {
        let a = if px[3].is_finite() { px[3].clamp(0.0, 1.0) } else { 0.0 };
        for c in 0..3 {
            out.push(encode_srgb(px[c] + background[c] * (1.0 - a)));
        }
        out.push(255);
    }
    out
}
