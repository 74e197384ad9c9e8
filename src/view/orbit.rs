//! Camera controls: mouse drags and wheel steps (in points) plus the groom's camera section in, the new camera section out, clamped to the schema's ranges.
//!
//! Left-drag orbits (yaw, pitch), the wheel zooms (distance, scaled by `camera.zoom_sensitivity`),
//! right- or middle-drag pans the target in the view plane.

use crate::groom::schema::{self, Camera};
use glam::Vec3;

/// Degrees of orbit per point of drag.
pub const ORBIT_DEG_PER_POINT: f32 = 0.4;
/// Fraction of the distance zoomed per point of wheel scroll, before the sensitivity.
pub const ZOOM_PER_POINT: f32 = 0.002;

fn clamp_to(path: &str, v: f32) -> f32 {
    match schema::field(path).and_then(|f| f.range) {
        Some((lo, hi)) => v.clamp(lo as f32, hi as f32),
        None => v,
    }
}

/// Orbit by a drag of (`dx`, `dy`) points: right turns the camera around the target to the right, down lifts it.
pub fn orbit(c: &Camera, dx: f32, dy: f32) -> Camera {
    let mut yaw = c.yaw - dx * ORBIT_DEG_PER_POINT;
    yaw = (yaw + 180.0).rem_euclid(360.0) - 180.0;
    Camera {
        yaw: clamp_to("camera.yaw", yaw),
        pitch: clamp_to("camera.pitch", c.pitch + dy * ORBIT_DEG_PER_POINT),
        ..c.clone()
    }
}

/// Zoom by `scroll` points of wheel (positive: closer), times `camera.zoom_sensitivity`.
pub fn zoom(c: &Camera, scroll: f32) -> Camera {
    let factor = (-scroll * ZOOM_PER_POINT * c.zoom_sensitivity).exp();
    let distance = clamp_to("camera.distance", c.distance * factor);
    Camera { distance, ..c.clone() }
}

/// Pan by a drag of (`dx`, `dy`) points in a viewport `height` points tall: the scene follows the pointer.
pub fn pan(c: &Camera, dx: f32, dy: f32, height: f32) -> Camera {
    let (yaw, pitch) = (c.yaw.to_radians(), c.pitch.to_radians());
    let forward = -Vec3::new(pitch.cos() * yaw.sin(), pitch.sin(), pitch.cos() * yaw.cos());
    let right = forward.cross(Vec3::Y).normalize_or_zero();
    let up = right.cross(forward).normalize_or_zero();
    let per_point = 2.0 * c.distance * (c.fov.to_radians() * 0.5).tan() / height.max(1.0);
    let target = Vec3::from(c.target) - right * dx * per_point + up * dy * per_point;
    let target = target.to_array().map(|t| clamp_to("camera.target", t));
    Camera { target, ..c.clone() }
}
