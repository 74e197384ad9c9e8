//! Curves from a scene: its guides or its interpolated strands (CPU twin) in; USD curves (widths tapering to the tip, colours, root UVs) and a baked file of the strands as guides out.

use super::usd::Curves;
use crate::groom::{baked, GuideSet, Scene};
use crate::twin::{color, interpolate};

/// The interpolated strands of a scene (CPU twin), as a baked file whose guides are the strands.
pub fn strands_as_baked(scene: &Scene) -> baked::Baked {
    let g = &scene.loaded.groom;
    let params = interpolate::InterpolateParams::from_groom(g);
    let strands = interpolate::interpolate(&scene.guides, &params);
    let per = params.strands_per_guide as usize;
    let roots: Vec<glam::Vec3> = (0..strands.count()).map(|s| strands.strand(s)[0]).collect();
    let guides = GuideSet {
        control_points: strands.vertices,
        normals: (0..strands.count()).map(|s| scene.guides.normals[s / per.max(1)]).collect(),
        uvs: strands.root_uv.clone(),
        lengths: (0..strands.count()).map(|s| scene.guides.lengths[s / per.max(1)]).collect(),
        roots,
        points: strands.positions,
    };
    let mut baked = crate::groom::to_baked(scene);
    baked.guides = guides;
    baked
}

fn taper(radius: f32, n: usize) -> impl Iterator<Item = f32> {
    (0..n).map(move |k| 2.0 * radius * (1.0 - k as f32 / (n - 1).max(1) as f32))
}

/// The guides of a scene as USD curves.
pub fn guide_curves(scene: &Scene) -> Curves {
    let g = &scene.loaded.groom;
    let n = scene.guides.control_points as usize;
    let base = color::strand_color(g.strands.color, 0.0, 0.0);
    Curves {
        vertex_counts: vec![n as u32; scene.guides.count()],
        points: scene.guides.points.clone(),
        widths: (0..scene.guides.count()).flat_map(|_| taper(g.strands.radius, n)).collect(),
        colors: vec![base; scene.guides.count()],
        root_uvs: scene.guides.uvs.clone(),
    }
}

/// The interpolated strands of a scene as USD curves.
pub fn strand_curves(scene: &Scene) -> Curves {
    let g = &scene.loaded.groom;
    let strands = interpolate::interpolate(&scene.guides, &interpolate::InterpolateParams::from_groom(g));
    let v = strands.vertices as usize;
    Curves {
        vertex_counts: vec![v as u32; strands.count()],
        widths: strands.radius.iter().flat_map(|&r| taper(r, v)).collect(),
        colors: strands.variation.iter().map(|&f| color::strand_color(g.strands.color, g.strands.color_variation, f)).collect(),
        root_uvs: strands.root_uv.clone(),
        points: strands.positions,
    }
}

