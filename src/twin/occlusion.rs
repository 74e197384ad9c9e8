//! Occlusion culling's CPU twin: the scalp's depth over the frame's hair rectangle (and the camera's uniforms, a strand's placed bounding sphere) in, the farthest-depth pyramid and whether the strand lies wholly behind the scalp out. Mirror of shaders/occlusion.wgsl.
//!
//! Level 0 holds the farthest depth of each `TILE_PX` x `TILE_PX` tile of the image, every level above the farthest
//! of 2 x 2 below (a level's size is its lower level's halved, rounded up, down to 1 x 1). A strand's sphere is grown
//! by what its ribbons can reach past it (two pixels at its depth, as frustum culling grows it, and its level-of-detail
//! widening); its nearest depth is the depth of the view plane through the sphere's nearest point, its screen rectangle
//! the projection of the view-aligned box around it, grown by a pixel. The lowest level whose texels over that
//! rectangle are at most `MAX_TEXELS` per side gives the farthest scalp depth there; a strand whose nearest depth is
//! beyond it has no fragment in front of the scalp (every hair pass discards a fragment at or behind the scalp's
//! depth), so skipping it changes no pixel.

use crate::gpu::types::{FrameUniforms, PYRAMID_LEVELS};
use glam::{Mat4, Vec3, Vec4};

/// Pixels per side of a level-0 texel.
pub const TILE_PX: u32 = 4;

/// Most texels read per side of a strand's screen rectangle (the level is chosen so that the rectangle spans no more).
pub const MAX_TEXELS: u32 = 4;

/// Each level's (width, height) for an image of `w` x `h` pixels: level 0 is the tiles, the last 1 x 1 (at most
/// `PYRAMID_LEVELS` levels: a 16384-pixel side needs 13).
pub fn level_sizes(w: u32, h: u32) -> Vec<(u32, u32)> {
    let mut size = (w.max(1).div_ceil(TILE_PX), h.max(1).div_ceil(TILE_PX));
    let mut out = vec![size];
    while size != (1, 1) && out.len() < PYRAMID_LEVELS {
        size = (size.0.div_ceil(2), size.1.div_ceil(2));
        out.push(size);
    }
    out
}

/// The farthest-depth pyramid of one image, every level in one array (level 0 first, rows top to bottom).
#[derive(Clone, Debug, PartialEq)]
pub struct Pyramid {
    /// Image width and height, pixels.
    pub image: (u32, u32),
    /// The pixels it reads (x0, y0, x1, y1, the end exclusive): where the frame's hair can land (render/plan.rs
    /// `hair_rect`). Every other pixel counts as depth 0, the nearest: a strand can only be hidden by the scalp where it
    /// can draw, so its test needs no farther depth elsewhere, and the pass reads no more of the scalp than the hair
    /// covers.
    pub rect: [u32; 4],
    /// Each level's width and height.
    pub sizes: Vec<(u32, u32)>,
    /// Each level's first element in `depth`.
    pub offsets: Vec<u32>,
    /// Every level's texels.
    pub depth: Vec<f32>,
}

impl Pyramid {
    /// An empty pyramid's layout for a `w` x `h` image reading `rect` of it (the GPU's buffer has the same).
    pub fn layout(w: u32, h: u32, rect: [u32; 4]) -> Pyramid {
        let sizes = level_sizes(w, h);
        let mut offsets = Vec::with_capacity(sizes.len());
        let mut n = 0u32;
        for &(lw, lh) in &sizes {
            offsets.push(n);
            n += lw * lh;
        }
        let [x0, y0, x1, y1] = rect;
        Pyramid {
            image: (w, h),
            rect: [x0.min(w), y0.min(h), x1.min(w), y1.min(h)],
            sizes,
            offsets,
            depth: vec![0.0; n as usize],
        }
    }

    /// The texels of `level` that can hold a depth above 0 (x0, y0, x1, y1, the end exclusive): those over `rect`.
    /// Every other one stays 0, so the GPU builds only these (its buffer starts at 0).
    pub fn texels(&self, level: usize) -> [u32; 4] {
        let [x0, y0, x1, y1] = self.rect;
        let (lw, lh) = self.sizes[level];
        if x1 <= x0 || y1 <= y0 {
            return [0; 4];
        }
        let span = TILE_PX << level;
        [
            x0 / span,
            y0 / span,
            ((x1 - 1) / span + 1).min(lw),
            ((y1 - 1) / span + 1).min(lh),
        ]
    }

    /// Build the pyramid of a depth image (`w x h` values, rows from the top; 1 where nothing was drawn) over `rect`.
    pub fn build(depth: &[f32], w: u32, h: u32, rect: [u32; 4]) -> Pyramid {
        let mut p = Pyramid::layout(w, h, rect);
        let [x0, y0, x1, y1] = p.rect;
        let lw = p.sizes[0].0;
        let [tx0, ty0, tx1, ty1] = p.texels(0);
        for ty in ty0..ty1 {
            for tx in tx0..tx1 {
                let mut far = 0.0f32;
                for y in (ty * TILE_PX).max(y0)..((ty + 1) * TILE_PX).min(y1) {
                    for x in (tx * TILE_PX).max(x0)..((tx + 1) * TILE_PX).min(x1) {
                        far = far.max(depth[(y * w + x) as usize]);
                    }
                }
                p.depth[(ty * lw + tx) as usize] = far;
            }
        }
        for level in 1..p.sizes.len() {
            let (sw, sh) = p.sizes[level - 1];
            let (dw, dh) = p.sizes[level];
            let (so, d_o) = (p.offsets[level - 1], p.offsets[level]);
            let [tx0, ty0, tx1, ty1] = p.texels(level);
            for y in ty0..ty1.min(dh) {
                for x in tx0..tx1.min(dw) {
                    let mut far = 0.0f32;
                    for (dx, dy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                        let (sx, sy) = (2 * x + dx, 2 * y + dy);
                        if sx < sw && sy < sh {
                            far = far.max(p.depth[(so + sy * sw + sx) as usize]);
                        }
                    }
                    p.depth[(d_o + y * dw + x) as usize] = far;
                }
            }
        }
        p
    }

    /// The farthest depth over a rectangle of pixels (x0, y0, x1, y1, inclusive, inside the image), from the lowest
    /// level whose texels over it are at most `MAX_TEXELS` per side (the top level always qualifies).
    pub fn farthest(&self, [x0, y0, x1, y1]: [u32; 4]) -> f32 {
        let last = self.sizes.len() - 1;
        let mut level = 0;
        while level < last {
            let span = TILE_PX << level;
            if x1 / span - x0 / span < MAX_TEXELS && y1 / span - y0 / span < MAX_TEXELS {
                break;
            }
            level += 1;
        }
        let span = TILE_PX << level;
        let (lw, lh) = self.sizes[level];
        let mut far = 0.0f32;
        for ty in y0 / span..=(y1 / span).min(lh - 1) {
            for tx in x0 / span..=(x1 / span).min(lw - 1) {
                far = far.max(self.depth[(self.offsets[level] + ty * lw + tx) as usize]);
            }
        }
        far
    }
}

/// What the occlusion test found for one strand.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Verdict {
    /// The grown sphere's nearest depth (NDC).
    pub nearest: f32,
    /// The farthest scalp depth over its screen rectangle.
    pub farthest: f32,
    /// The rectangle (x0, y0, x1, y1), pixels, inclusive.
    pub rect: [u32; 4],
}

impl Verdict {
    /// Wholly behind the scalp: its nearest depth lies beyond every scalp depth over its rectangle.
    pub fn hidden(&self) -> bool {
        self.nearest > self.farthest
    }
}

/// The occlusion test of one strand's bounding sphere (world centre and radius, placed by its instance) whose ribbons are
/// widened `widening` times (its level-of-detail exponent; 1 when it is not widened), seen with the camera's uniforms
/// `u`. None: not testable (the grown sphere reaches the near plane, or its rectangle misses the image); such a strand
/// is drawn.
pub fn test_sphere(u: &FrameUniforms, pyramid: &Pyramid, sphere: Vec4, widening: f32) -> Option<Verdict> {
    let eye = Vec3::from(u.camera_position);
    let c = sphere.truncate();
    let r = sphere.w * widening.max(1.0);
    // Two pixels at the sphere's far side (the ribbons' least width), as lod.wgsl sphere_in_view grows it.
    let r = r + 2.0 * (c.distance(eye) + r) / u.focal_px.max(1e-30);
    let view = Mat4::from_cols_array_2d(&u.view);
    let view_proj = Mat4::from_cols_array_2d(&u.view_proj);
    let (right, up, back) = (view.row(0).truncate(), view.row(1).truncate(), view.row(2).truncate());
    let near = view_proj * (c + r * back).extend(1.0);
    if near.w.partial_cmp(&1e-6) != Some(std::cmp::Ordering::Greater) || near.z <= 0.0 {
        return None;
    }
    let nearest = near.z / near.w;
    let (w, h) = (u.viewport[0], u.viewport[1]);
    let (mut lo, mut hi) = (glam::Vec2::splat(f32::MAX), glam::Vec2::splat(f32::MIN));
    for corner in 0..8u32 {
        let s = |bit: u32| if corner & bit != 0 { 1.0 } else { -1.0 };
        let p = view_proj * (c + r * (s(1) * right + s(2) * up + s(4) * back)).extend(1.0);
        if p.w.partial_cmp(&1e-6) != Some(std::cmp::Ordering::Greater) {
            return None;
        }
        let px = glam::Vec2::new((p.x / p.w + 1.0) * 0.5 * w, (1.0 - p.y / p.w) * 0.5 * h);
        (lo, hi) = (lo.min(px), hi.max(px));
    }
    // A pixel more on every side (the compute rasterizer's partial pixels), clamped to the image.
    let (lo, hi) = (
        (lo - 1.0).clamp(glam::Vec2::splat(-1.0), glam::Vec2::new(w, h)).floor(),
        (hi + 1.0).clamp(glam::Vec2::splat(-1.0), glam::Vec2::new(w, h)).floor(),
    );
    if !(lo.is_finite() && hi.is_finite()) || hi.x < 0.0 || hi.y < 0.0 || lo.x >= w || lo.y >= h {
        return None;
    }
    let rect = [
        lo.x.max(0.0) as u32,
        lo.y.max(0.0) as u32,
        (hi.x.min(w - 1.0)) as u32,
        (hi.y.min(h - 1.0)) as u32,
    ];
    Some(Verdict {
        nearest,
        farthest: pyramid.farthest(rect),
        rect,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn levels_halve_down_to_one_texel_and_hold_the_farthest_depth() {
        assert_eq!(level_sizes(1920, 1080)[0], (480, 270));
        assert_eq!(*level_sizes(1920, 1080).last().unwrap(), (1, 1));
        assert_eq!(level_sizes(1, 1), vec![(1, 1)]);
        let (w, h) = (13, 7);
        let depth: Vec<f32> = (0..w * h).map(|i| ((i * 37) % 101) as f32 / 101.0).collect();
        let p = Pyramid::build(&depth, w, h, [0, 0, w, h]);
        let top = *p.depth.last().unwrap();
        assert_eq!(
            top,
            depth.iter().copied().fold(0.0, f32::max),
            "the top is the image's farthest"
        );
        // Any rectangle's farthest is at least every depth inside it (conservative) and at most the top.
        for [x0, y0, x1, y1] in [[0, 0, 0, 0], [3, 2, 9, 6], [12, 6, 12, 6], [0, 0, 12, 6]] {
            let far = p.farthest([x0, y0, x1, y1]);
            for y in y0..=y1 {
                for x in x0..=x1 {
                    assert!(far >= depth[(y * w + x) as usize]);
                }
            }
            assert!(far <= top);
        }
        // Over a part of the image: its own farthest inside, the nearest (0) wholly outside it.
        let part = Pyramid::build(&depth, w, h, [4, 1, 10, 5]);
        for [x0, y0, x1, y1] in [[4, 1, 9, 4], [5, 2, 7, 3], [0, 0, 12, 6]] {
            let far = part.farthest([x0, y0, x1, y1]);
            let mut inside = 0.0f32;
            for y in y0.max(1)..=y1.min(4) {
                for x in x0.max(4)..=x1.min(9) {
                    inside = inside.max(depth[(y * w + x) as usize]);
                }
            }
            assert!(far >= inside, "{far} < {inside}");
            assert!(far <= p.farthest([x0, y0, x1, y1]));
        }
        assert_eq!(
            part.farthest([0, 0, 3, 0]),
            0.0,
            "outside the rectangle: nothing to hide behind"
        );
        assert_eq!(
            Pyramid::build(&depth, w, h, [0, 0, 99, 99]).rect,
            [0, 0, w, h],
            "clamped to the image"
        );
    }
}
