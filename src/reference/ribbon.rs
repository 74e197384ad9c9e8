//! CPU twin of the ribbon geometry and the expansion stage (shaders/shared/ribbon_geometry.wgsl, shaders/expand_strands.wgsl): frame uniforms and interpolated strand vertices, attributes and radiance in; both ribbon corners of every vertex (clip position; radiance and coverage) out.

use crate::gpu::types::{FrameUniforms, StrandAttr, StrandVertex};
use glam::{Mat4, Vec3, Vec4};

/// One ribbon corner.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Corner {
    /// World position.
    pub world: Vec3,
    /// Clip position.
    pub clip: Vec4,
    /// Fraction of the drawn width the strand covers (1 unless widened to `min_width_px`).
    pub coverage: f32,
}

/// `shading_perpendicular` (shaders/shading/common.wgsl): a unit vector perpendicular to unit `n`.
fn perpendicular(n: Vec3) -> Vec3 {
    let sign = if n.z >= 0.0 { 1.0 } else { -1.0 };
    let a = -1.0 / (sign + n.z);
    Vec3::new(1.0 + sign * n.x * n.x * a, sign * n.x * n.y * a, -sign * n.x)
}

/// `ribbon_corner`: `u` in [0, 1] from root to tip, `side` -1 or 1.
pub fn corner(f: &FrameUniforms, position: Vec3, tangent: Vec3, root_radius: f32, u: f32, side: f32) -> Corner {
    let view = Mat4::from_cols_array_2d(&f.view);
    let view_proj = Mat4::from_cols_array_2d(&f.view_proj);
    let radius = root_radius * (1.0 - u);
    let to_camera = Vec3::from(f.camera_position) - position;
    let view_dir = to_camera / to_camera.dot(to_camera).max(1e-30).sqrt();
    let across = tangent.cross(view_dir);
    let len2 = across.dot(across);
    let across = if len2 > 1e-12 { across / len2.max(1e-30).sqrt() } else { perpendicular(view_dir) };
    let depth = (-(view * position.extend(1.0)).z).max(1e-7);
    let width_px = 2.0 * radius * f.focal_px / depth;
    let drawn_px = width_px.max(f.min_width_px);
    let world = position + across * (side * 0.5 * drawn_px * depth / f.focal_px);
    Corner { world, clip: view_proj * world.extend(1.0), coverage: (width_px / drawn_px.max(1e-30)).clamp(0.0, 1.0) }
}

/// `expand_strands`: corners `2i` (side -1) and `2i + 1` (side 1) of strand vertex `i`, with vertex `i`'s radiance.
/// Returns (clip positions, [r, g, b, coverage]).
pub fn expand(f: &FrameUniforms, vertices: &[StrandVertex], attrs: &[StrandAttr], colors: &[[f32; 4]]) -> (Vec<Vec4>, Vec<[f32; 4]>) {
    let per = f.vertices.max(1) as usize;
    let (mut clip, mut payload) = (Vec::with_capacity(2 * vertices.len()), Vec::with_capacity(2 * vertices.len()));
    for (i, v) in vertices.iter().enumerate() {
        let u = (i % per) as f32 / (per.max(2) - 1) as f32;
        for side in [-1.0, 1.0] {
            let c = corner(f, Vec3::from(v.position), Vec3::from(v.tangent), attrs[i / per].radius, u, side);
            clip.push(c.clip);
            payload.push([colors[i][0], colors[i][1], colors[i][2], c.coverage]);
        }
    }
    (clip, payload)
}
