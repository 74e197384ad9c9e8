//! The orbit camera: groom camera section + image size in, view and projection matrices, eye position and focal length in pixels out; a projection x view's six planes (what culling tests against).

use crate::groom::schema::Camera as CameraSettings;
use glam::{Mat4, Vec3};

/// A resolved camera.
#[derive(Clone, Copy, Debug)]
pub struct Camera {
    /// World to view.
    pub view: Mat4,
    /// View to clip (wgpu depth 0..1).
    pub proj: Mat4,
    /// Eye position.
    pub eye: Vec3,
    /// Focal length in pixels.
    pub focal_px: f32,
    /// Near plane.
    pub near: f32,
    /// Far plane.
    pub far: f32,
}

impl Camera {
    /// Orbit around `target`: yaw about +Y (0 looks down -Z), pitch up from the horizon.
    pub fn orbit(s: &CameraSettings, width: u32, height: u32) -> Camera {
        let target = Vec3::from(s.target);
        let eye = s.eye();
        let view = Mat4::look_at_rh(eye, target, Vec3::Y);
        let aspect = width.max(1) as f32 / height.max(1) as f32;
        let fov = s.fov.to_radians();
        let proj = Mat4::perspective_rh(fov, aspect, s.near, s.far);
        Camera {
            view,
            proj,
            eye,
            focal_px: height as f32 / (2.0 * (fov * 0.5).tan()),
            near: s.near,
            far: s.far,
        }
    }

    /// Linear view depth from a depth-buffer value (1.0, the background, maps to `far`).
    pub fn linear_depth(&self, d: f32) -> f32 {
        let (n, f) = (self.near as f64, self.far as f64);
        (n * f / (f - d.clamp(0.0, 1.0) as f64 * (f - n))) as f32
    }
}

/// The six planes of a projection x view's volume (wgpu's depth 0..1): left, right, bottom, top, near, far, each
/// (n, d) with |n| = 1 and n . p + d >= 0 inside; a degenerate plane is (0, 0, 0, 1), which keeps everything.
pub fn view_planes(m: Mat4) -> [[f32; 4]; 6] {
    let row = |i: usize| m.row(i);
    let planes = [
        row(3) + row(0),
        row(3) - row(0),
        row(3) + row(1),
        row(3) - row(1),
        row(2),
        row(3) - row(2),
    ];
    planes.map(|p| {
        let len = p.truncate().length();
        if len > 0.0 && (p / len).is_finite() {
            (p / len).to_array()
        } else {
            [0.0, 0.0, 0.0, 1.0]
        }
    })
}
