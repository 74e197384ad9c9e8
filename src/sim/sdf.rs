//! The scalp's signed distance field, built from its mesh at the simulation's bake: triangles (head frame) in, a voxel
//! grid of distances (negative inside) out, the sign from the generalized winding number (the solid angle the mesh
//! subtends, over 4π), which is right for concave heads (Suzanne's creases) and forgiving of small holes.

use crate::groom::mesh::Mesh;
use crate::twin::simulate::Sdf;
use glam::Vec3;

/// Voxels along the longest axis of the padded bounds.
pub const RESOLUTION: u32 = 48;

/// Most triangles a field is built from (a scalp is far smaller; a larger mesh simulates without collision).
pub const MAX_TRIANGLES: usize = 200_000;

/// The closest point of triangle (a, b, c) to p (Ericson, Real-Time Collision Detection 5.1.5).
pub fn closest_on_triangle(p: Vec3, a: Vec3, b: Vec3, c: Vec3) -> Vec3 {
    let (ab, ac, ap) = (b - a, c - a, p - a);
    let (d1, d2) = (ab.dot(ap), ac.dot(ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return a;
    }
    let bp = p - b;
    let (d3, d4) = (ab.dot(bp), ac.dot(bp));
    if d3 >= 0.0 && d4 <= d3 {
        return b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return a + ab * (d1 / (d1 - d3));
    }
    let cp = p - c;
    let (d5, d6) = (ab.dot(cp), ac.dot(cp));
    if d6 >= 0.0 && d5 <= d6 {
        return c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return a + ac * (d2 / (d2 - d6));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
    }
    let denom = va + vb + vc;
    if denom.abs() < f32::MIN_POSITIVE {
        return a;
    }
    let (v, w) = (vb / denom, vc / denom);
    a + ab * v + ac * w
}

/// The signed solid angle triangle (a, b, c) subtends at p (Van Oosterom and Strackee), positive for a triangle
/// wound counter-clockwise seen from p's side it faces away from (p inside a closed, outward-wound mesh sums to 4π).
fn solid_angle(p: Vec3, a: Vec3, b: Vec3, c: Vec3) -> f64 {
    let (a, b, c) = ((a - p).as_dvec3(), (b - p).as_dvec3(), (c - p).as_dvec3());
    let (la, lb, lc) = (a.length(), b.length(), c.length());
    let num = a.dot(b.cross(c));
    let den = la * lb * lc + a.dot(b) * lc + b.dot(c) * la + c.dot(a) * lb;
    2.0 * num.atan2(den)
}

/// The field of `mesh` (its positions are the head's frame). An empty field when the mesh has no triangles or more
/// than [`MAX_TRIANGLES`]. `margin` pads the grid beyond the mesh's bounds (at least two voxels).
pub fn build(mesh: &Mesh, margin: f32) -> Sdf {
    let tris: Vec<[Vec3; 3]> = mesh
        .indices
        .chunks_exact(3)
        .filter_map(|t| {
            let at = |i: u32| mesh.positions.get(i as usize).copied();
            Some([at(t[0])?, at(t[1])?, at(t[2])?])
        })
        .filter(|t| t.iter().all(|p| p.is_finite()))
        .collect();
    if tris.is_empty() || tris.len() > MAX_TRIANGLES {
        return Sdf::default();
    }
    let (lo, hi) = tris
        .iter()
        .flatten()
        .fold((Vec3::splat(f32::MAX), Vec3::splat(f32::MIN)), |(lo, hi), p| {
            (lo.min(*p), hi.max(*p))
        });
    let extent = (hi - lo).max_element().max(1e-6);
    let voxel = extent / (RESOLUTION as f32 - 5.0);
    let pad = margin.max(0.0).min(extent) + 2.0 * voxel;
    let (lo, hi) = (lo - pad, hi + pad);
    let dims = ((hi - lo) / voxel)
        .ceil()
        .as_uvec3()
        .max(glam::UVec3::splat(2))
        .to_array();
    let count = dims.iter().map(|&d| d as usize).product::<usize>();
    let mut distances = vec![0.0f32; count];
    let slice = dims[0] as usize * dims[1] as usize;
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get()).min(16);
    let per = (dims[2] as usize).div_ceil(threads).max(1);
    std::thread::scope(|s| {
        for (chunk_index, chunk) in distances.chunks_mut(slice * per).enumerate() {
            let tris = &tris;
            s.spawn(move || {
                for (k, d) in chunk.iter_mut().enumerate() {
                    let index = chunk_index * slice * per + k;
                    let x = index % dims[0] as usize;
                    let y = (index / dims[0] as usize) % dims[1] as usize;
                    let z = index / slice;
                    let p = lo + Vec3::new(x as f32, y as f32, z as f32) * voxel;
                    let (mut nearest, mut winding) = (f32::MAX, 0.0f64);
                    for [a, b, c] in tris {
                        nearest = nearest.min((closest_on_triangle(p, *a, *b, *c) - p).length_squared());
                        winding += solid_angle(p, *a, *b, *c);
                    }
                    let inside = (winding / (4.0 * std::f64::consts::PI)).abs() > 0.5;
                    *d = if inside { -nearest.sqrt() } else { nearest.sqrt() };
                }
            });
        }
    });
    Sdf {
        origin: lo,
        voxel,
        dims,
        distances,
    }
}
