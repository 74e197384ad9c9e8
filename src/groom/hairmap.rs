//! Hair maps: PNG/JPEG bytes in, a bilinearly sampled alpha field over UV0 out (alpha < 0.05 grows no hair, else it scales length).

use super::error::{GroomError, Result};
use glam::Vec2;

/// Below this alpha no hair grows (thesis Algorithm 1).
pub const MIN_ALPHA: f32 = 0.05;

/// Largest hair map side, pixels (a 16K map; the decoder refuses larger ones before decoding anything).
pub const MAX_SIDE: u32 = 16_384;

/// Most hair map pixels (an 8K x 8K map): the decoded image and its alpha field stay under about 1.3 GB.
pub const MAX_PIXELS: u64 = 8192 * 8192;

/// The alpha channel of a hair map, in [0, 1].
#[derive(Clone, Debug)]
pub struct HairMap {
    width: usize,
    height: usize,
    alpha: Vec<f32>,
}

impl HairMap {
    /// Decode a PNG or JPEG. Images without alpha use their luminance.
    /// Its size is read from the header and checked against [`MAX_SIDE`] and [`MAX_PIXELS`] before any pixel is
    /// decoded, and the decoder's allocations are capped, so a small file that claims a huge image is refused.
    pub fn decode(bytes: &[u8], name: &str) -> Result<HairMap> {
        let err = |message: String| GroomError::HairMap {
            path: name.to_string(),
            message,
        };
        let reader = || {
            image::ImageReader::new(std::io::Cursor::new(bytes))
                .with_guessed_format()
                .map_err(|e| err(format!("cannot read image: {e}")))
        };
        // The header alone, without the decoder's memory limit (which refuses a huge claimed size as "Memory limit
        // exceeded" before it is read): the size rule below is the one the user is told.
        let mut header = reader()?;
        header.no_limits();
        let (w, h) = header
            .into_dimensions()
            .map_err(|e| err(format!("cannot decode image: {e}")))?;
        if w > MAX_SIDE || h > MAX_SIDE || w as u64 * h as u64 > MAX_PIXELS {
            return Err(err(format!("image is {w} x {h} pixels; hair maps may be at most {MAX_SIDE} pixels a side and {MAX_PIXELS} pixels (8192 x 8192) in all")));
        }
        let mut limits = image::Limits::default();
        limits.max_image_width = Some(MAX_SIDE);
        limits.max_image_height = Some(MAX_SIDE);
        // The decoded image at up to 16 bits x 4 channels.
        limits.max_alloc = Some(MAX_PIXELS * 8 + (64 << 20));
        let mut reader = reader()?;
        reader.limits(limits);
        let image = reader.decode().map_err(|e| err(format!("cannot decode image: {e}")))?;
        let (width, height) = (image.width() as usize, image.height() as usize);
        if width == 0 || height == 0 {
            return Err(err("image is empty".into()));
        }
        // Only what is used: alpha, or luminance where there is none (8-bit images read in place).
        let luminance = |r: u8, g: u8, b: u8| (0.2126 * r as f32 + 0.7152 * g as f32 + 0.0722 * b as f32) / 255.0;
        let alpha: Vec<f32> = match &image {
            image::DynamicImage::ImageRgba8(px) => px.pixels().map(|p| p[3] as f32 / 255.0).collect(),
            image::DynamicImage::ImageLumaA8(px) => px.pixels().map(|p| p[1] as f32 / 255.0).collect(),
            image::DynamicImage::ImageRgb8(px) => px.pixels().map(|p| luminance(p[0], p[1], p[2])).collect(),
            image::DynamicImage::ImageLuma8(px) => px.pixels().map(|p| luminance(p[0], p[0], p[0])).collect(),
            other if other.color().has_alpha() => other.to_rgba8().pixels().map(|p| p[3] as f32 / 255.0).collect(),
            other => other.to_rgb8().pixels().map(|p| luminance(p[0], p[1], p[2])).collect(),
        };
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
        HairMap {
            width: 1,
            height: 1,
            alpha: vec![alpha],
        }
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
