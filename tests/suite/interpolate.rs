//! The CPU twin of interpolation: Catmull-Rom through the control points, offsets in the spread disc, noise growing to the tip.

use comb::groom::{self, load};
use comb::twin::interpolate::{self, catmull_rom, root_frame, InterpolateParams};
use glam::Vec3;

fn scene(overrides: &[&str]) -> groom::Scene {
    let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    groom::bake(load::load_default(&o).unwrap()).unwrap()
}

#[test]
fn catmull_rom_passes_through_control_points() {
    let pts = [
        Vec3::ZERO,
        Vec3::new(1.0, 2.0, 0.0),
        Vec3::new(3.0, 1.0, 1.0),
        Vec3::new(4.0, 4.0, 2.0),
    ];
    for (i, p) in pts.iter().enumerate() {
        assert!((catmull_rom(&pts, i as f32) - *p).length() < 1e-6, "{i}");
    }
    // Straight, evenly spaced points resample linearly.
    let line: Vec<Vec3> = (0..5).map(|i| Vec3::new(0.0, i as f32, 0.0)).collect();
    for k in 0..=40 {
        let x = k as f32 / 10.0;
        assert!((catmull_rom(&line, x).y - x).abs() < 1e-5, "{x}");
    }
}

#[test]
fn root_frames_are_orthonormal_everywhere() {
    let mut s = 1u32;
    let mut next = || {
        s = comb::groom::rng::pcg_hash(s);
        comb::groom::rng::unit_f32(s) * 2.0 - 1.0
    };
    let mut normals = vec![
        Vec3::X,
        Vec3::Y,
        Vec3::Z,
        -Vec3::X,
        -Vec3::Y,
        -Vec3::Z,
        Vec3::new(0.0, 0.0, -0.999_999),
    ];
    normals.extend((0..1000).map(|_| Vec3::new(next(), next(), next()).normalize()));
    for n in normals {
        let (t, b) = root_frame(n);
        assert!(
            (t.length() - 1.0).abs() < 1e-4 && (b.length() - 1.0).abs() < 1e-4,
            "{n}"
        );
        assert!(
            t.dot(n).abs() < 1e-4 && b.dot(n).abs() < 1e-4 && t.dot(b).abs() < 1e-4,
            "{n}"
        );
    }
}

#[test]
fn strand_zero_without_noise_is_its_guide() {
    let s = scene(&[
        "strands.noise_amplitude=0",
        "strands.vertices=15",
        "guides.control_points=8",
    ]);
    let p = InterpolateParams::from_groom(&s.loaded.groom);
    let strands = interpolate::interpolate(&s.guides, &p);
    assert_eq!(strands.count(), s.guides.count() * 64);
    for g in 0..s.guides.count() {
        let strand = strands.strand(g * 64);
        let guide = s.guides.guide(g);
        assert!((strand[0] - guide[0]).length() < 1e-6);
        assert!((strand[14] - guide[7]).length() < 1e-5);
        // Straight guides: every vertex on the guide's line, evenly spaced.
        for (k, v) in strand.iter().enumerate() {
            let expect = guide[0] + s.guides.normals[g] * (s.guides.lengths[g] * k as f32 / 14.0);
            assert!((*v - expect).length() < 1e-5, "guide {g} vertex {k}");
        }
    }
}

#[test]
fn offsets_stay_in_the_spread_disc_and_noise_grows_to_the_tip() {
    let s = scene(&["strands.noise_amplitude=0.5", "strands.spread=0.2"]);
    let p = InterpolateParams::from_groom(&s.loaded.groom);
    let strands = interpolate::interpolate(&s.guides, &p);
    for i in 0..strands.count() {
        let g = i / 64;
        let strand = strands.strand(i);
        let root_offset = strand[0] - s.guides.roots[g];
        assert!(
            root_offset.length() <= 0.2 + 1e-5,
            "strand {i} root offset {root_offset}"
        );
        assert!(
            root_offset.dot(s.guides.normals[g]).abs() < 1e-5,
            "offset leaves the root plane"
        );
        // Noise displacement at the tip is bounded by amplitude x length x sqrt(2).
        let guide_tip = *s.guides.guide(g).last().unwrap() + root_offset;
        assert!((strand[strand.len() - 1] - guide_tip).length() <= 0.5 * s.guides.lengths[g] * 2f32.sqrt() + 1e-5);
        for t in &strands.tangents[i * strands.vertices as usize..(i + 1) * strands.vertices as usize] {
            assert!((t.length() - 1.0).abs() < 1e-4);
        }
        let look = &strands.look[i];
        assert!(look.color.is_finite() && look.sigma_a.is_finite() && look.roughness.is_finite());
    }
}

#[test]
fn interpolation_is_a_pure_function_of_guide_and_strand() {
    let s = scene(&["strands.noise_amplitude=0.4"]);
    let p = InterpolateParams::from_groom(&s.loaded.groom);
    let all = interpolate::interpolate(&s.guides, &p);
    let v = p.vertices as usize;
    let (mut pos, mut tan) = (vec![Vec3::ZERO; v], vec![Vec3::ZERO; v]);
    for (g, j) in [(0u32, 0u32), (17, 5), (399, 63)] {
        let var = interpolate::interpolate_strand(&s.guides, g, j, &p, &mut pos, &mut tan);
        let sidx = g as usize * 64 + j as usize;
        assert_eq!(&pos[..], all.strand(sidx));
        assert!((-1.0..1.0).contains(&var));
        assert_eq!(
            comb::twin::color::strand_look(&p.look, p.seed, g, j, None, var),
            all.look[sidx]
        );
    }
}

#[test]
fn zero_strands_and_zero_length_guides_are_fine() {
    // per_guide 0: the curves are the strands, one per guide, following it exactly (no spread, no noise).
    let s = scene(&["strands.per_guide=0", "strands.vertices=8"]);
    let strands = interpolate::interpolate(&s.guides, &InterpolateParams::from_groom(&s.loaded.groom));
    assert_eq!(strands.count(), s.guides.count());
    assert!(strands
        .positions
        .iter()
        .zip(&s.guides.points)
        .all(|(a, b)| (*a - *b).length() < 1e-5));
    let mut s = scene(&["guides.count=3"]);
    for l in s.guides.lengths.iter_mut() {
        *l = 0.0;
    }
    let roots = s.guides.roots.clone();
    for (g, chunk) in s.guides.points.chunks_mut(8).enumerate() {
        chunk.fill(roots[g]);
    }
    let strands = interpolate::interpolate(&s.guides, &InterpolateParams::from_groom(&s.loaded.groom));
    assert!(strands.positions.iter().chain(&strands.tangents).all(|v| v.is_finite()));
}
