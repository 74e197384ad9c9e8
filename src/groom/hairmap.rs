//! Hair maps: PNG/JPEG bytes in, a bilinearly sampled alpha field over UV0 out (alpha < 0.05 grows no hair, else it scales length).

use super::error::{GroomError, Result};
use glam::Vec2;

/// Below this alpha no hair grows (thesis Algorithm 1).
pub const MIN_ALPHA: f32 = 0.05;

/// The alpha channel of a hair map, in [0, 1].
#[derive(Clone, Debug)]
pub struct HairMap {
    width: usize,
    height: usize,
    alpha: Vec<f32>,
}

impl HairMap {
    /// Decode a PNG or JPEG. Images without alpha use their luminance.
    pub fn decode(bytes: &[u8], name: &str) -> Result<HairMap> {
        let image = image::load_from_memory(bytes)
            .map_err(|e| GroomError::HairMap { path: name.to_string(), message: format!("cannot decode image: {e}") })?;
        let has_alpha = image.color().has_alpha();
        let rgba = image.to_rgba8();
        let (width, height) = (rgba.width() as usize, rgba.height() as usize);
        if width == 0 || height == 0 {
            return Err(GroomError::HairMap { path: name.to_string(), message: "image is empty".into() });
        }
        let alpha = rgba
            .pixels()
            .map(|p| {
                if has_alpha {
                    p[3] as f32 / 255.0
                } else {
                    (0.2126 * p[0] as f32 + 0.7152 * p[1] as f32 + 0.0722 * p[2] as f32) / 255.0
                }
            })
            .collect::<Vec<_>>();
        if alpha.iter().all(|&a| a < MIN_ALPHA) {
            return Err(GroomError::HairMap {
                path: name.to_string(),
                message: format!("every pixel has alpha below {MIN_ALPHA}: this hair map grows no hair"),
            });
        }
        Ok(HairMap { width, height, alpha })
    }

    /// A map of constant alpha (for tests and for grooms without a map).
    pub fn constant(alpha: f32) -> HairMap {
        HairMap { width: 1, height: 1, alpha: vec![alpha] }
    }

    /// (width, height) in pixels.
    pub fn size(&self) -> (usize, usize) {
        (self.width, self.height)
    }

    /// Bilinear alpha at `uv` (pixel centres at (i + 0.5) / size; u wraps, v clamps).
    pub fn sample(&self, uv: Vec2) -> f32 {
        let x = uv.x * self.width as f32 - 0.5;
        let y = (uv.y * self.height as f32 - 0.5).clamp(0.0, (self.height - 1) as f32);
        let (x0, y0) = (x.floor(), y.floor());
        let (fx, fy) = (x - x0, y - y0);
        let w = self.width as i64;
        let xi = |i: i64| (i.rem_euclid(w)) as usize;
        let (xa, xb) = (xi(x0 as i64), xi(x0 as i64 + 1));
        let ya = y0 as usize;
        let yb = (ya + 1).min(self.height - 1);
        let at = |x: usize, y: usize| self.alpha[y * self.width + x];
        let top = at(xa, ya) * (1.0 - fx) + at(xb, ya) * fx;
        let bottom = at(xa, yb) * (1.0 - fx) + at(xb, yb) * fx;
        top * (1.0 - fy) + bottom * fy
    }

    /// Fraction of pixels that grow hair.
    pub fn coverage(&self) -> f32 {
        self.alpha.iter().filter(|&&a| a >= MIN_ALPHA).count() as f32 / self.alpha.len() as f32
    }
}
