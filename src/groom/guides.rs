//! Guide curves: placed roots + groom in, a `GuideSet` of polylines (root to tip) out; and `BlendRoots`, the blend mode's
//! strand roots a `GuideSet` carries (the type only: blend.rs, above this file, places them).
//!
//! Guides grow straight along the root normal, as in the thesis. `shape_guide` is the
//! one place that decides a guide's shape, so curl or gravity can be added there.

use super::placement::Roots;
use glam::{Vec2, Vec3};

/// All guides of a groom, structure-of-arrays, ready to upload or write.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct GuideSet {
    /// Control points per guide (every guide has the same count).
    pub control_points: u32,
    /// Root positions.
    pub roots: Vec<Vec3>,
    /// Unit root normals.
    pub normals: Vec<Vec3>,
    /// Root UVs.
    pub uvs: Vec<Vec2>,
    /// Guide lengths.
    pub lengths: Vec<f32>,
    /// `count x control_points` points, guide-major, root first.
    pub points: Vec<Vec3>,
    /// Root radius of each guide's strands, from an imported file's widths; empty: `strands.radius` for all.
    pub radius: Vec<f32>,
    /// Linear RGB colour of each guide, from an imported file's `displayColor`; empty: `strands.color` for all.
    pub color: Vec<Vec3>,
    /// Group id of each guide, from an imported file's `groom_group_id`; empty: group 0 for all.
    pub group: Vec<u32>,
    /// Radius at each control point (`count x control_points`, guide-major), from an imported file's widths along the
    /// curve (resampled with the points); empty: the root radius, tapered linearly to 0 at the tip.
    pub point_radius: Vec<f32>,
    /// Linear RGB colour at each control point, from an imported file's colour along the curve; empty: the guide's.
    pub point_color: Vec<Vec3>,
    /// Roughness multiplier at each control point, from an imported file's `groom_roughness` (any interpolation);
    /// empty: 1 (the groom's roughness).
    pub point_roughness: Vec<f32>,
    /// Blend mode (`strands.mode = blend`): every strand's root and the guides it blends. Not stored in baked files: it
    /// is placed again, deterministically, from the scalp and hair map.
    pub blend: Option<Box<BlendRoots>>,
}

impl GuideSet {
    /// Whether the guides carry a colour or roughness along them (every strand vertex then gets its own look).
    pub fn looks_along(&self) -> bool {
        !self.point_color.is_empty() || !self.point_roughness.is_empty()
    }

    /// Number of guides.
    pub fn count(&self) -> usize {
        self.roots.len()
    }

    /// Control points of guide `i`.
    pub fn guide(&self, i: usize) -> &[Vec3] {
        let n = self.control_points as usize;
        &self.points[i * n..(i + 1) * n]
    }

    /// The root radius of guide `i`'s strands: the file's, or `fallback` (`strands.radius`).
    pub fn radius_of(&self, i: usize, fallback: f32) -> f32 {
        self.radius.get(i).copied().unwrap_or(fallback)
    }

    /// The roughness multiplier of guide `i`'s strands: the file's at its root, else 1.
    pub fn roughness_of(&self, i: usize) -> f32 {
        let c = self.control_points as usize;
        self.point_roughness.get(i * c).copied().unwrap_or(1.0)
    }

    /// True when the guides carry a look along them (radius, colour or roughness per control point).
    pub fn has_point_look(&self) -> bool {
        !(self.point_radius.is_empty() && self.point_color.is_empty() && self.point_roughness.is_empty())
    }

    /// Axis-aligned bounds of roots and control points.
    pub fn bounds(&self) -> (Vec3, Vec3) {
        let mut it = self.points.iter().chain(&self.roots);
        let Some(first) = it.next() else {
            return (Vec3::ZERO, Vec3::ZERO);
        };
        it.fold((*first, *first), |(lo, hi), p| (lo.min(*p), hi.max(*p)))
    }
}

/// Guides each strand blends (blend.rs finds them).
pub const NEIGHBOURS: usize = 3;

/// Every strand's root and the guides it blends (blend.rs places them, and re-exports this type).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BlendRoots {
    /// Root positions, one per strand.
    pub roots: Vec<Vec3>,
    /// Unit scalp normals at the roots.
    pub normals: Vec<Vec3>,
    /// Root UVs.
    pub uvs: Vec<Vec2>,
    /// The guides each strand blends (indices into the guide set).
    pub guides: Vec<[u32; NEIGHBOURS]>,
    /// Their weights (sum 1).
    pub weights: Vec<[f32; NEIGHBOURS]>,
}

impl BlendRoots {
    /// Number of strands.
    pub fn count(&self) -> usize {
        self.roots.len()
    }
}

/// The control points of one guide: `n` points from `root` along `normal`, evenly spaced over `length`.
pub fn shape_guide(root: Vec3, normal: Vec3, length: f32, n: u32, out: &mut Vec<Vec3>) {
    let last = (n.max(2) - 1) as f32;
    out.extend((0..n).map(|k| root + normal * (length * k as f32 / last)));
}

/// Grow guides from placed roots.
pub fn build(roots: Roots, control_points: u32) -> GuideSet {
    let mut points = Vec::with_capacity(roots.positions.len() * control_points as usize);
    for i in 0..roots.positions.len() {
        shape_guide(
            roots.positions[i],
            roots.normals[i],
            roots.lengths[i],
            control_points,
            &mut points,
        );
    }
    GuideSet {
        control_points,
        roots: roots.positions,
        normals: roots.normals,
        uvs: roots.uvs,
        lengths: roots.lengths,
        points,
        ..GuideSet::default()
    }
}
