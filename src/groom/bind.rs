//! Binding roots to the scalp: a mesh and points in; for each point the closest point on the mesh (triangle, barycentrics, UV, normal, distance) out.
//!
//! A bounding-volume hierarchy over the triangles (median splits of the centroids
//! along the longest axis, four triangles a leaf) answers each query by visiting
//! nodes nearest first and pruning those farther than the best hit so far. The
//! closest point on a triangle is Ericson's (Real-Time Collision Detection, 5.1.5),
//! evaluated in f64.

use super::mesh::Mesh;
use glam::{DVec3, Vec2, Vec3};

/// Where a point lands on the mesh.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bound {
    /// The triangle (index into the mesh's triangles).
    pub triangle: u32,
    /// Barycentrics of the closest point (weights of the triangle's three vertices).
    pub bary: Vec3,
    /// The closest point on the mesh.
    pub position: Vec3,
    /// The interpolated vertex normal there (unit).
    pub normal: Vec3,
    /// The interpolated UV0 there.
    pub uv: Vec2,
    /// Distance from the query point to the closest point.
    pub distance: f32,
}

const LEAF: usize = 4;

struct Node {
    lo: DVec3,
    hi: DVec3,
    /// Leaf: first triangle in `order` and count; inner: children at `start` and `start + 1` when count is 0.
    start: u32,
    count: u32,
}

/// A BVH over a mesh's triangles, for closest-point queries.
pub struct Bvh<'a> {
    mesh: &'a Mesh,
    nodes: Vec<Node>,
    order: Vec<u32>,
}

impl<'a> Bvh<'a> {
    /// Build over every triangle of `mesh`.
    pub fn new(mesh: &'a Mesh) -> Self {
        let tris = mesh.triangle_count();
        let mut order: Vec<u32> = (0..tris as u32).collect();
        let centroids: Vec<DVec3> = (0..tris)
            .map(|t| {
                let [a, b, c] = corners(mesh, t);
                (a + b + c) / 3.0
            })
            .collect();
        let mut nodes = Vec::with_capacity(2 * tris / LEAF + 1);
        if tris > 0 {
            nodes.push(Node {
                lo: DVec3::ZERO,
                hi: DVec3::ZERO,
                start: 0,
                count: 0,
            });
            build(mesh, &centroids, &mut order, 0, tris, 0, &mut nodes);
        }
        Bvh { mesh, nodes, order }
    }

    /// The closest point on the mesh to `p` (None for a mesh without triangles).
    pub fn closest(&self, p: Vec3) -> Option<Bound> {
        if self.nodes.is_empty() {
            return None;
        }
        let q = p.as_dvec3();
        let mut best = (f64::INFINITY, 0u32, DVec3::ZERO, DVec3::ZERO);
        // The tree is balanced (median splits): its depth is about log2(triangles / LEAF), 23 for the 20,000,000 triangles
        // a glTF may hold, and a depth-first walk keeps at most two entries a level.
        let mut stack = [(0.0f64, 0u32); 64];
        stack[0] = (box_distance2(&self.nodes[0], q), 0);
        let mut top = 1usize;
        while top > 0 {
            top -= 1;
            let (d2, n) = stack[top];
            if d2 >= best.0 {
                continue;
            }
            let node = &self.nodes[n as usize];
            if node.count > 0 {
                for &t in &self.order[node.start as usize..(node.start + node.count) as usize] {
                    let [a, b, c] = corners(self.mesh, t as usize);
                    let (x, bary) = closest_on_triangle(q, a, b, c);
                    let d = (x - q).length_squared();
                    if d < best.0 {
                        best = (d, t, x, bary);
                    }
                }
            } else {
                let (l, r) = (node.start, node.start + 1);
                let (dl, dr) = (
                    box_distance2(&self.nodes[l as usize], q),
                    box_distance2(&self.nodes[r as usize], q),
                );
                // Push the farther child first so the nearer is visited next.
                let (near, far) = if dl <= dr {
                    ((dl, l), (dr, r))
                } else {
                    ((dr, r), (dl, l))
                };
                if top + 2 <= stack.len() {
                    stack[top] = far;
                    stack[top + 1] = near;
                    top += 2;
                }
            }
        }
        let (d2, t, x, bary) = best;
        let idx = triangle(self.mesh, t as usize);
        let (w, mesh) = (bary.as_vec3(), self.mesh);
        let normal = idx.iter().zip(w.to_array()).fold(Vec3::ZERO, |acc, (&i, w)| {
            acc + mesh.normals.get(i as usize).copied().unwrap_or(Vec3::ZERO) * w
        });
        let normal = if normal.length_squared() > 1e-20 {
            normal.normalize()
        } else {
            let [a, b, c] = corners(mesh, t as usize);
            (b - a).cross(c - a).normalize_or_zero().as_vec3()
        };
        let uv = idx.iter().zip(w.to_array()).fold(Vec2::ZERO, |acc, (&i, w)| {
            acc + mesh.uvs.get(i as usize).copied().unwrap_or(Vec2::ZERO) * w
        });
        Some(Bound {
            triangle: t,
            bary: w,
            position: x.as_vec3(),
            normal,
            uv,
            distance: d2.sqrt() as f32,
        })
    }
}

fn triangle(mesh: &Mesh, t: usize) -> [u32; 3] {
    [mesh.indices[3 * t], mesh.indices[3 * t + 1], mesh.indices[3 * t + 2]]
}

fn corners(mesh: &Mesh, t: usize) -> [DVec3; 3] {
    triangle(mesh, t).map(|i| mesh.positions[i as usize].as_dvec3())
}

fn build(
    mesh: &Mesh,
    centroids: &[DVec3],
    order: &mut [u32],
    start: usize,
    end: usize,
    node: usize,
    nodes: &mut Vec<Node>,
) {
    let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
    for &t in &order[start..end] {
        for c in corners(mesh, t as usize) {
            lo = lo.min(c);
            hi = hi.max(c);
        }
    }
    nodes[node].lo = lo;
    nodes[node].hi = hi;
    if end - start <= LEAF {
        nodes[node].start = start as u32;
        nodes[node].count = (end - start) as u32;
        return;
    }
    let (mut clo, mut chi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
    for &t in &order[start..end] {
        clo = clo.min(centroids[t as usize]);
        chi = chi.max(centroids[t as usize]);
    }
    let e = chi - clo;
    let axis = if e.x >= e.y && e.x >= e.z {
        0
    } else if e.y >= e.z {
        1
    } else {
        2
    };
    let mid = (start + end) / 2;
    order[start..end].select_nth_unstable_by(mid - start, |a, b| {
        centroids[*a as usize][axis].total_cmp(&centroids[*b as usize][axis])
    });
    let left = nodes.len();
    nodes.push(Node {
        lo: DVec3::ZERO,
        hi: DVec3::ZERO,
        start: 0,
        count: 0,
    });
    nodes.push(Node {
        lo: DVec3::ZERO,
        hi: DVec3::ZERO,
        start: 0,
        count: 0,
    });
    nodes[node].start = left as u32;
    nodes[node].count = 0;
    build(mesh, centroids, order, start, mid, left, nodes);
    build(mesh, centroids, order, mid, end, left + 1, nodes);
}

fn box_distance2(n: &Node, q: DVec3) -> f64 {
    let d = (n.lo - q).max(q - n.hi).max(DVec3::ZERO);
    d.length_squared()
}

/// The closest point to `p` on triangle `abc` and its barycentrics (Ericson 5.1.5).
pub fn closest_on_triangle(p: DVec3, a: DVec3, b: DVec3, c: DVec3) -> (DVec3, DVec3) {
    let (ab, ac, ap) = (b - a, c - a, p - a);
    let (d1, d2) = (ab.dot(ap), ac.dot(ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return (a, DVec3::X);
    }
    let bp = p - b;
    let (d3, d4) = (ab.dot(bp), ac.dot(bp));
    if d3 >= 0.0 && d4 <= d3 {
        return (b, DVec3::Y);
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let v = d1 / (d1 - d3);
        return (a + ab * v, DVec3::new(1.0 - v, v, 0.0));
    }
    let cp = p - c;
    let (d5, d6) = (ab.dot(cp), ac.dot(cp));
    if d6 >= 0.0 && d5 <= d6 {
        return (c, DVec3::Z);
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let w = d2 / (d2 - d6);
        return (a + ac * w, DVec3::new(1.0 - w, 0.0, w));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return (b + (c - b) * w, DVec3::new(0.0, 1.0 - w, w));
    }
    let denom = va + vb + vc;
    if denom == 0.0 || denom.is_nan() {
        // A degenerate (zero-area) triangle: its first corner stands in.
        return (a, DVec3::X);
    }
    let (v, w) = (vb / denom, vc / denom);
    (a + ab * v + ac * w, DVec3::new(1.0 - v - w, v, w))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn brute(mesh: &Mesh, p: Vec3) -> f64 {
        (0..mesh.triangle_count())
            .map(|t| {
                let [a, b, c] = corners(mesh, t);
                (closest_on_triangle(p.as_dvec3(), a, b, c).0 - p.as_dvec3()).length()
            })
            .fold(f64::INFINITY, f64::min)
    }

    fn grid(n: usize) -> Mesh {
        // A bumpy n x n grid in xz.
        let mut m = Mesh::default();
        for j in 0..=n {
            for i in 0..=n {
                let (x, z) = (i as f32 / n as f32, j as f32 / n as f32);
                m.positions
                    .push(Vec3::new(x, 0.1 * (7.0 * x).sin() * (5.0 * z).cos(), z));
                m.normals.push(Vec3::Y);
                m.uvs.push(Vec2::new(x, z));
            }
        }
        for j in 0..n {
            for i in 0..n {
                let v = (j * (n + 1) + i) as u32;
                let w = v + n as u32 + 1;
                m.indices.extend([v, w, v + 1, v + 1, w, w + 1]);
            }
        }
        m
    }

    #[test]
    fn bvh_agrees_with_brute_force() {
        let mesh = grid(20);
        let bvh = Bvh::new(&mesh);
        let mut rng = crate::groom::rng::Pcg32::new(7, 1);
        for _ in 0..500 {
            let p = Vec3::new(
                rng.next_f32() * 1.4 - 0.2,
                rng.next_f32() - 0.5,
                rng.next_f32() * 1.4 - 0.2,
            );
            let hit = bvh.closest(p).expect("hit");
            let want = brute(&mesh, p);
            assert!(
                (hit.distance as f64 - want).abs() < 1e-5,
                "{p:?}: bvh {} brute {want}",
                hit.distance
            );
            assert!((hit.bary.x + hit.bary.y + hit.bary.z - 1.0).abs() < 1e-5);
        }
    }

    #[test]
    fn a_point_on_the_surface_binds_to_itself_with_its_uv() {
        let mesh = grid(8);
        let bvh = Bvh::new(&mesh);
        let p = mesh.positions[10] * 0.5 + mesh.positions[11] * 0.5;
        let hit = bvh.closest(p).expect("hit");
        assert!(hit.distance < 1e-6);
        let uv = mesh.uvs[10] * 0.5 + mesh.uvs[11] * 0.5;
        assert!((hit.uv - uv).length() < 1e-5, "{:?} vs {uv:?}", hit.uv);
        assert!((hit.normal - Vec3::Y).length() < 1e-5);
    }

    #[test]
    fn an_empty_mesh_binds_nothing() {
        assert!(Bvh::new(&Mesh::default()).closest(Vec3::ONE).is_none());
    }
}
