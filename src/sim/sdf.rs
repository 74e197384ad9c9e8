//! The scalp's signed distance field, built from its mesh at the simulation's bake: triangles (head frame) in, a voxel
//! grid of distances (negative inside) out. Each voxel's distance is to the closest point of the mesh (groom::bind's
//! BVH), its sign from the mesh's interpolated vertex normal there (behind it: inside), which follows a concave head's
//! creases (Suzanne's) as well as its convex parts.

use crate::groom::mesh::Mesh;
use crate::twin::simulate::Sdf;
use glam::Vec3;

/// Voxels along the longest axis of the padded bounds.
pub const RESOLUTION: u32 = 64;

/// Most triangles a field is built from (a scalp is far smaller; a larger mesh simulates without collision).
pub const MAX_TRIANGLES: usize = 4_000_000;

/// The field of `mesh` (its positions are the head's frame). An empty field when the mesh has no triangles or more
/// than [`MAX_TRIANGLES`]. `margin` pads the grid beyond the mesh's bounds (at least two voxels).
pub fn build(mesh: &Mesh, margin: f32) -> Sdf {
    let tris = mesh.triangle_count();
    let valid = mesh.indices.iter().all(|&i| (i as usize) < mesh.positions.len())
        && mesh.positions.iter().all(|p| p.is_finite());
    if tris == 0 || tris > MAX_TRIANGLES || !valid {
        return Sdf::default();
    }
    let bvh = crate::groom::bind::Bvh::new(mesh);
    let (lo, hi) = mesh
        .positions
        .iter()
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
            let bvh = &bvh;
            s.spawn(move || {
                for (k, d) in chunk.iter_mut().enumerate() {
                    let index = chunk_index * slice * per + k;
                    let x = index % dims[0] as usize;
                    let y = (index / dims[0] as usize) % dims[1] as usize;
                    let z = index / slice;
                    let p = lo + Vec3::new(x as f32, y as f32, z as f32) * voxel;
                    *d = match bvh.closest(p) {
                        Some(b) if (p - b.position).dot(b.normal) < 0.0 => -b.distance,
                        Some(b) => b.distance,
                        None => f32::MAX,
                    };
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
