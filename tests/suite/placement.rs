//! Placement invariants: roots on the surface, lengths in range, density following the hair map, determinism.

use comb::groom::{self, hairmap::HairMap, load, mesh::Mesh, placement};
use glam::Vec3;
use proptest::prelude::*;

fn sphere() -> Mesh {
    let loaded = load::load_default(&[]).unwrap();
    groom::load_mesh(&loaded).unwrap()
}

fn hair_map() -> HairMap {
    groom::load_hair_map(&load::load_default(&[]).unwrap())
        .unwrap()
        .unwrap()
}

/// Distance from `p` to the nearest triangle plane whose triangle contains p's projection.
fn distance_to_surface(mesh: &Mesh, p: Vec3) -> f32 {
    let mut best = f32::MAX;
    for t in mesh.indices.chunks_exact(3) {
        let [a, b, c] = [t[0], t[1], t[2]].map(|i| mesh.positions[i as usize]);
        let n = (b - a).cross(c - a);
        if n.length_squared() == 0.0 {
            continue;
        }
        let n = n.normalize();
        let d = (p - a).dot(n);
        let q = p - n * d;
        let inside = [(a, b), (b, c), (c, a)]
            .iter()
            .all(|(u, v)| (*v - *u).cross(q - *u).dot(n) >= -1e-6);
        if inside {
            best = best.min(d.abs());
        }
    }
    best
}

#[test]
fn roots_lie_on_the_surface_and_lengths_are_in_range() {
    let mesh = sphere();
    let map = hair_map();
    let roots = placement::place(&mesh, Some(&map), 400, 0.5, 7, "test.ron").unwrap();
    let (lo, hi) = mesh.bounds();
    let scene_size = (hi - lo).length();
    for (i, p) in roots.positions.iter().enumerate() {
        assert!(
            distance_to_surface(&mesh, *p) <= 1e-5 * scene_size,
            "root {i} {p} off the surface"
        );
        assert!((roots.normals[i].length() - 1.0).abs() < 1e-5);
        assert!(
            roots.lengths[i] >= 0.0 && roots.lengths[i] <= 0.5,
            "{}",
            roots.lengths[i]
        );
        assert!(roots.lengths[i] >= 0.5 * 0.05 - 1e-6);
    }
}

#[test]
fn density_follows_the_hair_map() {
    // assets/hairmap.png (tools/make_assets.py): alpha 0 in the oval
    // ((u - 0.25) / 0.06)^2 + ((v - 0.45) / 0.10)^2 <= 1 and for v >= 0.85.
    let roots = placement::place(&sphere(), Some(&hair_map()), 20_000, 1.0, 3, "test.ron").unwrap();
    for uv in &roots.uvs {
        let r = (((uv.x - 0.25) / 0.06).powi(2) + ((uv.y - 0.45) / 0.10).powi(2)).sqrt();
        assert!(r > 0.9, "a root landed in the bald patch at {uv}");
        assert!(uv.y < 0.86, "a root landed under the ball at {uv}");
    }
    // Lengths follow alpha: they equal max_length x the sampled alpha.
    let map = hair_map();
    for (uv, len) in roots.uvs.iter().zip(&roots.lengths).take(500) {
        assert!((map.sample(*uv) - len).abs() < 1e-6);
    }
}

#[test]
fn triangles_are_chosen_by_area() {
    // Without a map, density is uniform per area: each octant of the sphere gets 1/8.
    let n = 40_000;
    let roots = placement::place(&sphere(), None, n, 1.0, 11, "test.ron").unwrap();
    let mut octants = [0usize; 8];
    for p in &roots.positions {
        octants[(p.x > 0.0) as usize | ((p.y > 0.0) as usize) << 1 | ((p.z > 0.0) as usize) << 2] += 1;
    }
    for (i, c) in octants.iter().enumerate() {
        let share = *c as f64 / n as f64;
        assert!((share - 0.125).abs() < 0.01, "octant {i} has {share}");
    }
    // Polar caps (|y| > 0.9) hold their area share 0.1 of the sphere (2 pi r h / 4 pi r^2), not the share of triangles.
    let caps = roots.positions.iter().filter(|p| p.y.abs() > 0.9).count() as f64 / n as f64;
    assert!((caps - 0.1).abs() < 0.01, "caps got {caps}");
}

#[test]
fn placement_is_deterministic_and_seeded() {
    let (mesh, map) = (sphere(), hair_map());
    let a = placement::place(&mesh, Some(&map), 1000, 0.5, 42, "test.ron").unwrap();
    let b = placement::place(&mesh, Some(&map), 1000, 0.5, 42, "test.ron").unwrap();
    let c = placement::place(&mesh, Some(&map), 1000, 0.5, 43, "test.ron").unwrap();
    assert_eq!(a, b);
    assert_ne!(a.positions, c.positions);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]
    #[test]
    fn any_seed_and_count_gives_valid_roots(seed in any::<u32>(), count in 1usize..300, max_length in 0.01f32..2.0) {
        let roots = placement::place(&sphere(), Some(&hair_map()), count, max_length, seed, "test.ron").unwrap();
        prop_assert_eq!(roots.positions.len(), count);
        for i in 0..count {
            prop_assert!(roots.positions[i].is_finite());
            prop_assert!((roots.positions[i].length() - 1.0).abs() < 0.01);
            prop_assert!((roots.normals[i].length() - 1.0).abs() < 1e-5);
            prop_assert!(roots.lengths[i] > 0.0 && roots.lengths[i] <= max_length);
            prop_assert!(roots.uvs[i].x >= 0.0 && roots.uvs[i].x <= 1.0 && roots.uvs[i].y >= 0.0 && roots.uvs[i].y <= 1.0);
        }
    }
}
