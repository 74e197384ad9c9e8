//! Root placement (thesis Algorithm 1, done right): mesh + hair map + count + seed in, guide roots (position, normal, UV, length) out.
//!
//! Triangles are chosen with probability proportional to their area (the thesis picks
//! them uniformly, which crowds hair onto small triangles), points uniformly inside
//! them, and the hair map rejects points whose alpha is below 0.05. Retries are
//! bounded, so a map with (almost) no hair is an error, never a hang.

use super::error::{GroomError, Result};
use super::hairmap::{HairMap, MIN_ALPHA};
use super::mesh::Mesh;
use super::rng::Pcg32;
use glam::{Vec2, Vec3};

/// Placed roots, one entry per guide.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Roots {
    /// Positions on the surface.
    pub positions: Vec<Vec3>,
    /// Unit surface normals (interpolated vertex normals).
    pub normals: Vec<Vec3>,
    /// UV0 at the root.
    pub uvs: Vec<Vec2>,
    /// Guide length: max_length x hair-map alpha.
    pub lengths: Vec<f32>,
}

/// Attempts allowed per requested guide before placement gives up.
pub const ATTEMPTS_PER_GUIDE: usize = 1000;

/// Attempts after which the acceptance rate seen so far decides whether the request can finish within its budget.
pub const PROBE_ATTEMPTS: usize = 200_000;

/// Place `count` roots on `mesh`. Without a hair map every point is accepted at full length. `file` names the groom in
/// errors.
///
/// The work is bounded by a budget proportional to the request (`ATTEMPTS_PER_GUIDE` per guide): after
/// [`PROBE_ATTEMPTS`] attempts, a rate of acceptance that cannot place `count` guides within the budget stops at once
/// with how many would fit, instead of running the whole budget out.
pub fn place(
    mesh: &Mesh,
    hair_map: Option<&HairMap>,
    count: usize,
    max_length: f32,
    seed: u32,
    file: &str,
) -> Result<Roots> {
    let fail = |message: String| GroomError::Placement {
        file: file.to_string(),
        message,
    };
    let cdf = area_cdf(mesh);
    let total = *cdf.last().unwrap_or(&0.0);
    if total.is_nan() || total <= 0.0 {
        return Err(fail("the scalp mesh has zero surface area".into()));
    }
    let mut rng = Pcg32::new(seed as u64, 0x636f_6d62); // stream "comb"
    let mut roots = Roots {
        positions: Vec::with_capacity(count),
        normals: Vec::with_capacity(count),
        uvs: Vec::with_capacity(count),
        lengths: Vec::with_capacity(count),
    };
    let max_attempts = count.saturating_mul(ATTEMPTS_PER_GUIDE).max(100_000);
    let mut attempts = 0usize;
    while roots.positions.len() < count {
        let placed = roots.positions.len();
        if attempts == PROBE_ATTEMPTS && placed < count {
            // The expected attempts at the rate seen so far (one more success, to not divide by zero).
            let rate = (placed + 1) as f64 / attempts as f64;
            let fit = (rate * max_attempts as f64) as usize;
            if fit < count {
                return Err(fail(format!(
                    "{count} guides will not fit: {placed} of {attempts} points landed on hair (alpha >= {MIN_ALPHA}), so the budget of {max_attempts} attempts places about {fit}; lower guides.count or paint more of the hair map"
                )));
            }
        }
        if attempts >= max_attempts {
            return Err(fail(format!("placed only {placed} of {count} guides after {attempts} attempts: the hair map has too little area with alpha >= {MIN_ALPHA}")));
        }
        attempts += 1;
        let pick = rng.next_f64() * total;
        let tri = cdf.partition_point(|&c| c <= pick).min(cdf.len() - 1);
        let (u1, u2) = (rng.next_f32(), rng.next_f32());
        let r = u1.sqrt();
        let bary = Vec3::new(1.0 - r, r * (1.0 - u2), r * u2);
        let idx = [
            mesh.indices[3 * tri],
            mesh.indices[3 * tri + 1],
            mesh.indices[3 * tri + 2],
        ]
        .map(|i| i as usize);
        let uv = mesh.uvs[idx[0]] * bary.x + mesh.uvs[idx[1]] * bary.y + mesh.uvs[idx[2]] * bary.z;
        let alpha = hair_map.map_or(1.0, |m| m.sample(uv));
        if alpha < MIN_ALPHA {
            continue;
        }
        let [a, b, c] = idx.map(|i| mesh.positions[i]);
        let position = a * bary.x + b * bary.y + c * bary.z;
        let normal = (mesh.normals[idx[0]] * bary.x + mesh.normals[idx[1]] * bary.y + mesh.normals[idx[2]] * bary.z)
            .try_normalize()
            .or_else(|| (b - a).cross(c - a).try_normalize())
            .unwrap_or(Vec3::Y);
        roots.positions.push(position);
        roots.normals.push(normal);
        roots.uvs.push(uv);
        roots.lengths.push(max_length * alpha.min(1.0));
    }
    Ok(roots)
}

/// Running sum of triangle areas (f64, so 10^6 triangles stay exact enough).
fn area_cdf(mesh: &Mesh) -> Vec<f64> {
    let mut sum = 0.0f64;
    mesh.indices
        .chunks_exact(3)
        .map(|t| {
            let [a, b, c] = [t[0], t[1], t[2]].map(|i| mesh.positions[i as usize].as_dvec3());
            sum += 0.5 * (b - a).cross(c - a).length();
            sum
        })
        .collect()
}
