//! Blend-mode strand roots: the scalp, its hair map and the baked guides in; for every strand a root placed over the scalp (the guide placer's area-weighted sampler) and the guides it blends, with their weights, out.
//!
//! Each strand blends the guides nearest its root, all of the group of the nearest one (so a
//! parting between groups stays sharp): [`NEIGHBOURS`] guides with Shepard weights made to
//! vanish at the next guide out, `w_i = (1/d_i - 1/d_{k+1})^2`, normalised. A strand's weights
//! therefore change continuously as its root moves, even where the set of nearest guides
//! changes (plain inverse-distance weights of the k nearest jump there). Nearest guides are
//! found in a uniform grid over the guide roots.

use super::error::Result;
use super::guides::GuideSet;
pub use super::guides::{BlendRoots, NEIGHBOURS};
use super::hairmap::HairMap;
use super::mesh::Mesh;
use super::placement;
use glam::{IVec3, Vec3};
use std::collections::HashMap;

/// Stream of the strand-root placer (the guides' own placement uses another).
const SEED_SALT: u32 = 0x424c_4e44; // "BLND"

/// Place `count` strand roots over the scalp and bind each to its guides. `file` names the groom in errors.
pub fn roots(
    set: &GuideSet,
    mesh: &Mesh,
    hair_map: Option<&HairMap>,
    count: usize,
    seed: u32,
    file: &str,
) -> Result<BlendRoots> {
    let placed = placement::place(mesh, hair_map, count, 1.0, seed ^ SEED_SALT, file)?;
    let grid = Grid::new(&set.roots);
    let mut out = BlendRoots {
        guides: Vec::with_capacity(count),
        weights: Vec::with_capacity(count),
        ..BlendRoots::default()
    };
    for &root in &placed.positions {
        let (guides, weights) = grid.blend(root, &set.roots, &set.group);
        out.guides.push(guides);
        out.weights.push(weights);
    }
    out.roots = placed.positions;
    out.normals = placed.normals;
    out.uvs = placed.uvs;
    Ok(out)
}

/// Guide roots bucketed in a uniform grid of cubes.
struct Grid {
    cell: f32,
    lo: Vec3,
    cells: HashMap<IVec3, Vec<u32>>,
    /// The occupied cells' bounds.
    first: IVec3,
    last: IVec3,
}

impl Grid {
    fn new(points: &[Vec3]) -> Grid {
        let (lo, hi) = points.iter().fold(
            (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
            |(lo, hi), p| (lo.min(*p), hi.max(*p)),
        );
        let extent = (hi - lo).max(Vec3::splat(1e-6));
        // About two guides per occupied cell on a surface: cells of side sqrt(2 area / n), the area taken from the box;
        // never more than sqrt(n) cells along the longest side (guides along a line, or on a flat patch).
        let n = points.len().max(1) as f32;
        let area = 2.0 * (extent.x * extent.y + extent.y * extent.z + extent.z * extent.x);
        let cell = (2.0 * area / n).sqrt().max(extent.max_element() / n.sqrt()).max(1e-6);
        let mut cells: HashMap<IVec3, Vec<u32>> = HashMap::new();
        let (mut first, mut last) = (IVec3::MAX, IVec3::MIN);
        for (i, p) in points.iter().enumerate() {
            let c = ((*p - lo) / cell).floor().as_ivec3();
            first = first.min(c);
            last = last.max(c);
            cells.entry(c).or_default().push(i as u32);
        }
        Grid {
            cell,
            lo,
            cells,
            first,
            last,
        }
    }

    /// The `k` nearest points to `q` that pass `keep`, nearest first, as (squared distance, index).
    fn nearest(&self, q: Vec3, points: &[Vec3], k: usize, keep: impl Fn(u32) -> bool) -> Vec<(f32, u32)> {
        let centre = ((q - self.lo) / self.cell).floor().as_ivec3();
        let mut best: Vec<(f32, u32)> = Vec::with_capacity(k + 1);
        let reach = if self.cells.is_empty() {
            0
        } else {
            (centre - self.first)
                .abs()
                .max((self.last - centre).abs())
                .max_element()
        };
        for ring in 0..=reach {
            // Every point in this ring is at least (ring - 1) cells away: stop once k are nearer than that.
            if best.len() == k && ring > 0 {
                let bound = (ring - 1) as f32 * self.cell;
                if best[k - 1].0 <= bound * bound {
                    break;
                }
            }
            for x in -ring..=ring {
                for y in -ring..=ring {
                    for z in -ring..=ring {
                        if x.abs().max(y.abs()).max(z.abs()) != ring {
                            continue;
                        }
                        let Some(bucket) = self.cells.get(&(centre + IVec3::new(x, y, z))) else {
                            continue;
                        };
                        for &i in bucket {
                            if !keep(i) {
                                continue;
                            }
                            let d = points[i as usize].distance_squared(q);
                            if best.len() < k || d < best[k - 1].0 || (d == best[k - 1].0 && i < best[k - 1].1) {
                                let at = best.partition_point(|&(bd, bi)| (bd, bi) < (d, i));
                                best.insert(at, (d, i));
                                best.truncate(k);
                            }
                        }
                    }
                }
            }
        }
        best
    }

    /// The guides a strand at `q` blends, and their weights.
    fn blend(&self, q: Vec3, points: &[Vec3], groups: &[u32]) -> ([u32; NEIGHBOURS], [f32; NEIGHBOURS]) {
        let group_of = |i: u32| groups.get(i as usize).copied().unwrap_or(0);
        // Without groups every guide is in group 0: no need to look up the nearest one first.
        let group = if groups.is_empty() {
            0
        } else {
            self.nearest(q, points, 1, |_| true)
                .first()
                .map_or(0, |&(_, i)| group_of(i))
        };
        let near = self.nearest(q, points, NEIGHBOURS + 1, |i| group_of(i) == group);
        let mut guides = [near.first().map_or(0, |n| n.1); NEIGHBOURS];
        let mut weights = [0.0f32; NEIGHBOURS];
        // The next guide out (or, with too few guides in the group, twice the farthest) is where weights reach zero.
        let outer = near
            .get(NEIGHBOURS)
            .map_or_else(|| near.last().map_or(1.0, |n| 4.0 * n.0.max(1e-12)), |n| n.0)
            .sqrt()
            .max(1e-9);
        let mut total = 0.0f32;
        for (k, &(d2, i)) in near.iter().take(NEIGHBOURS).enumerate() {
            let d = d2.sqrt().max(1e-7);
            let w = (1.0 / d - 1.0 / outer).max(0.0);
            guides[k] = i;
            weights[k] = w * w;
            total += weights[k];
        }
        if total > 0.0 && total.is_finite() {
            weights.iter_mut().for_each(|w| *w /= total);
        } else {
            weights = [0.0; NEIGHBOURS];
            weights[0] = 1.0;
        }
        (guides, weights)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn brute(q: Vec3, points: &[Vec3], k: usize) -> Vec<u32> {
        let mut all: Vec<(f32, u32)> = points
            .iter()
            .enumerate()
            .map(|(i, p)| (p.distance_squared(q), i as u32))
            .collect();
        all.sort_by(|a, b| a.partial_cmp(b).unwrap());
        all.into_iter().take(k).map(|(_, i)| i).collect()
    }

    #[test]
    fn the_grid_finds_the_nearest_guides_and_weights_sum_to_one() {
        let mut rng = crate::groom::rng::Pcg32::new(3, 9);
        let points: Vec<Vec3> = (0..400)
            .map(|_| Vec3::new(rng.next_f32(), rng.next_f32() * 0.1, rng.next_f32()) * 2.0)
            .collect();
        let grid = Grid::new(&points);
        for _ in 0..300 {
            let q = Vec3::new(
                rng.next_f32() * 2.2 - 0.1,
                rng.next_f32() * 0.2,
                rng.next_f32() * 2.2 - 0.1,
            );
            let got: Vec<u32> = grid
                .nearest(q, &points, 4, |_| true)
                .into_iter()
                .map(|(_, i)| i)
                .collect();
            assert_eq!(got, brute(q, &points, 4), "{q}");
            let (_, w) = grid.blend(q, &points, &[]);
            assert!((w.iter().sum::<f32>() - 1.0).abs() < 1e-5 && w.iter().all(|w| (0.0..=1.0).contains(w)));
        }
    }

    #[test]
    fn weights_change_continuously_where_the_nearest_set_changes() {
        // Along a line past four guides, the blended position of the guides' x never jumps.
        let points: Vec<Vec3> = [0.0f32, 1.0, 2.0, 3.0, 4.0, 5.0]
            .iter()
            .map(|&x| Vec3::new(x, 0.0, (x * 1.7).sin() * 0.5))
            .collect();
        let grid = Grid::new(&points);
        let blended = |x: f32| {
            let (g, w) = grid.blend(Vec3::new(x, 0.3, 0.0), &points, &[]);
            g.iter().zip(w).map(|(i, w)| points[*i as usize].z * w).sum::<f32>()
        };
        let mut last = blended(0.0);
        for k in 1..=5000 {
            let now = blended(k as f32 * 0.001);
            assert!(
                (now - last).abs() < 0.01,
                "a jump at x = {}: {last} -> {now}",
                k as f32 * 0.001
            );
            last = now;
        }
    }

    #[test]
    fn strands_blend_only_their_own_group() {
        let points: Vec<Vec3> = (0..20).map(|i| Vec3::new(i as f32 * 0.1, 0.0, 0.0)).collect();
        let groups: Vec<u32> = (0..20).map(|i| u32::from(i >= 10)).collect();
        let grid = Grid::new(&points);
        // Just left of the parting (between guides 9 and 10, nearer 9): only group 0.
        let (g, _) = grid.blend(Vec3::new(0.94, 0.0, 0.0), &points, &groups);
        assert!(g.iter().all(|i| *i < 10), "{g:?}");
        let (g, _) = grid.blend(Vec3::new(0.96, 0.0, 0.0), &points, &groups);
        assert!(g.iter().all(|i| *i >= 10), "{g:?}");
    }
}
