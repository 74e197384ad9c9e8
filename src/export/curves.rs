//! Curves from a scene: its guides or its interpolated strands (CPU twin) in; USD curves (widths tapering to the tip or an imported file's along the curve, colours per curve or along it, roughness along it, root UVs) and a baked file of the strands as guides out.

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
        normals: (0..strands.count())
            .map(|s| scene.guides.normals[s / per.max(1)])
            .collect(),
        uvs: strands.root_uv.clone(),
        lengths: (0..strands.count())
            .map(|s| scene.guides.lengths[s / per.max(1)])
            .collect(),
        roots,
        radius: if scene.guides.radius.is_empty() {
            vec![]
        } else {
            strands.radius.clone()
        },
        color: if scene.guides.color.is_empty() {
            vec![]
        } else {
            (0..strands.count())
                .map(|s| scene.guides.color[s / per.max(1)])
                .collect()
        },
        group: if scene.guides.group.is_empty() {
            vec![]
        } else {
            (0..strands.count())
                .map(|s| scene.guides.group[s / per.max(1)])
                .collect()
        },
        // Each strand's radius at its vertices, when the guides had the file's along them.
        point_radius: strands.vertex_radius.clone(),
        // Each strand's colour and roughness along it, when the guides had the file's: the guides' at its vertices.
        point_color: along_strands(scene, &strands, &scene.guides.point_color),
        point_roughness: along_strands(scene, &strands, &scene.guides.point_roughness),
        points: strands.positions,
        blend: None,
    };
    let mut baked = crate::groom::to_baked(scene);
    baked.guides = guides;
    baked
}

fn taper(radius: f32, n: usize) -> impl Iterator<Item = f32> {
    (0..n).map(move |k| 2.0 * radius * (1.0 - k as f32 / (n - 1).max(1) as f32))
}

fn n_cp(set: &GuideSet) -> usize {
    set.control_points as usize
}

/// Values at a guide's control points at `v` vertices' spline parameters, linear between them (as
/// `interpolate::vertex_radius` takes radii).
fn along_guide<T: Copy + std::ops::Add<Output = T> + std::ops::Sub<Output = T> + std::ops::Mul<f32, Output = T>>(
    values: &[T],
    v: usize,
) -> Vec<T> {
    let (c, span) = (values.len(), (values.len() - 1) as f32);
    (0..v)
        .map(|k| {
            let sx = k as f32 / (v - 1).max(1) as f32 * span;
            let seg = (sx.floor().max(0.0) as usize).min(c - 2);
            values[seg] + (values[seg + 1] - values[seg]) * (sx - seg as f32)
        })
        .collect()
}

/// Per-control-point `values` of the guides (colour or roughness along them; empty: none) at every interpolated
/// strand's vertices, each strand taking its guide's (a blended strand its nearest guide's), as its radii.
fn along_strands<T: Copy + std::ops::Add<Output = T> + std::ops::Sub<Output = T> + std::ops::Mul<f32, Output = T>>(
    scene: &Scene,
    strands: &interpolate::Strands,
    values: &[T],
) -> Vec<T> {
    let set = &scene.guides;
    if values.is_empty() {
        return vec![];
    }
    let params = interpolate::InterpolateParams::from_groom(&scene.loaded.groom);
    let per = params.strands_per_guide.max(1) as usize;
    let blended = set
        .blend
        .as_deref()
        .filter(|_| params.mode == crate::groom::schema::StrandMode::Blend);
    (0..strands.count())
        .flat_map(|s| {
            let g = match blended {
                Some(b) => b.guides[s][0] as usize,
                None => s / per,
            };
            along_guide(&values[g * n_cp(set)..(g + 1) * n_cp(set)], strands.vertices as usize)
        })
        .collect()
}

/// The guides of a scene as USD curves.
pub fn guide_curves(scene: &Scene) -> Curves {
    let g = &scene.loaded.groom;
    let set = &scene.guides;
    let n = set.control_points as usize;
    let base = color::strand_color(g.strands.color, 0.0, 0.0);
    Curves {
        vertex_counts: vec![n as u32; set.count()],
        points: set.points.clone(),
        // The file's widths along the curves where it had them, else the root radius tapered.
        widths: if set.point_radius.is_empty() {
            (0..set.count())
                .flat_map(|i| taper(set.radius_of(i, g.strands.radius), n))
                .collect()
        } else {
            set.point_radius.iter().map(|r| 2.0 * r).collect()
        },
        vertex_colors: set.point_color.clone(),
        vertex_roughness: set.point_roughness.clone(),
        colors: (0..set.count())
            .map(|i| set.color.get(i).copied().unwrap_or(base))
            .collect(),
        root_uvs: set.uvs.clone(),
        guide: vec![true; set.count()],
        group: (0..set.count())
            .map(|i| set.group.get(i).copied().unwrap_or(0))
            .collect(),
        closest: vec![],
        weights: vec![],
    }
}

/// The interpolated strands of a scene as USD curves. Strand 0 of each guide follows it exactly and is flagged
/// `groom_guide`; with `strands.per_guide = 0` every strand is its guide.
pub fn strand_curves(scene: &Scene) -> Curves {
    let g = &scene.loaded.groom;
    let set = &scene.guides;
    let params = interpolate::InterpolateParams::from_groom(g);
    let strands = interpolate::interpolate(set, &params);
    let (v, per) = (strands.vertices as usize, params.strands_per_guide.max(1) as usize);
    // The guides' colours and roughness along the curves, at each strand's vertices (linear between control points, as
    // its radii).
    let vertex_colors = along_strands(scene, &strands, &set.point_color);
    let vertex_roughness = along_strands(scene, &strands, &set.point_roughness);
    let blended = set
        .blend
        .as_deref()
        .filter(|_| params.mode == crate::groom::schema::StrandMode::Blend);
    Curves {
        vertex_counts: vec![v as u32; strands.count()],
        widths: (0..strands.count())
            .flat_map(|s| (0..v).map(move |k| (s, k)))
            .map(|(s, k)| 2.0 * strands.radius_at(s, k))
            .collect(),
        vertex_colors,
        vertex_roughness,
        // Each strand's look at its root: its guide's or the groom's colour with the variation section's changes.
        colors: strands.look.iter().map(|l| l.color).collect(),
        root_uvs: strands.root_uv.clone(),
        guide: (0..strands.count()).map(|s| s % per == 0).collect(),
        group: (0..strands.count())
            .map(|s| set.group.get(s / per).copied().unwrap_or(0))
            .collect(),
        closest: blended.map_or_else(Vec::new, |b| b.guides.clone()),
        weights: blended.map_or_else(Vec::new, |b| b.weights.clone()),
        points: strands.positions,
    }
}
