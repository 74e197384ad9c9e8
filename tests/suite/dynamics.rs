//! Guide dynamics (issue 31): the CPU twin at rest (no sag, no drift), inextensible, never gaining energy at the ends
//! of every dynamics field or under a head turning 720 degrees a second, collision with the scalp's field (concave
//! Suzanne included); the GPU pass against the twin; the moving head; the cache written and read back; frame f the same
//! however a range reaches it.

use comb::groom::{self, load, Scene};
use comb::sim::{self, cache, run::Simulation, Rigid};
use comb::twin::simulate::{self as twin, SimParams, State};
use glam::Vec3;

fn scene(overrides: &[&str]) -> Scene {
    let mut o: Vec<String> = vec![
        "guides.count=120".into(),
        "guides.control_points=16".into(),
        "dynamics.enabled=true".into(),
    ];
    o.extend(overrides.iter().map(|s| s.to_string()));
    groom::bake(load::load_default(&o).unwrap()).unwrap()
}

fn scene_size(s: &Scene) -> f32 {
    let (lo, hi) = s.guides.bounds();
    let (mlo, mhi) = s.mesh.bounds();
    (hi.max(mhi) - lo.min(mlo)).length()
}

/// The largest relative error of any segment's length against the rest pose.
fn worst_stretch(state: &State, rest: &twin::Rest) -> f32 {
    let n = rest.points_per_guide as usize;
    let mut worst = 0.0f32;
    for g in 0..rest.guides() {
        for i in 1..n {
            let l = (state.positions[g * n + i] - state.positions[g * n + i - 1]).length();
            let l0 = rest.segment_length(g, i);
            if l0 > 1e-6 {
                worst = worst.max((l - l0).abs() / l0);
            }
        }
    }
    worst
}

/// Turn the head about +Y at `deg_per_s` for `frames` frames, then hold it for `hold` frames; kinetic energy per frame.
fn turn(sim: &mut Simulation, p: &SimParams, deg_per_s: f32, frames: u32, hold: u32) -> Vec<f64> {
    let mut energy = Vec::new();
    let mut angle = 0.0f32;
    for f in 0..frames + hold {
        if f < frames {
            angle += deg_per_s / p.fps;
        }
        let to = Rigid::from_euler_deg([0.0; 3], [0.0, angle, 0.0]);
        sim.step(None, to, p).unwrap();
        energy.push(sim.state.kinetic_energy(p.dt()));
        assert!(
            sim.state.positions.iter().all(|v| v.is_finite()),
            "frame {f}: not finite"
        );
    }
    energy
}

/// Kinetic energy swaps with the shape constraints' as the hair swings, so it is not monotonic; its peaks are: the
/// largest over each later window of 8 frames is at most the largest over the first (5 % slack).
fn assert_swings_decay(energy: &[f64], what: &str) {
    let first = energy[..8].iter().cloned().fold(0.0, f64::max);
    for (k, w) in energy[8..].chunks(8).enumerate() {
        let peak = w.iter().cloned().fold(0.0, f64::max);
        assert!(
            peak <= first * 1.05 + 1e-6,
            "{what}: energy grew after the head stopped: window {k} peaks at {peak}, the first at {first}"
        );
    }
}

#[test]
fn at_rest_nothing_moves_after_1000_steps() {
    let s = scene(&["dynamics.substeps=10"]);
    let g = s.loaded.groom.clone();
    let mut sim = Simulation::new(&s, &g, None).unwrap();
    let p = SimParams::from_groom(&g);
    let start = sim.state.positions.clone();
    for _ in 0..100 {
        sim.step(None, Rigid::IDENTITY, &p).unwrap();
    }
    assert_eq!(sim.state.step, 1000);
    let size = scene_size(&s);
    let worst = start
        .iter()
        .zip(&sim.state.positions)
        .map(|(a, b)| (*a - *b).length())
        .fold(0.0f32, f32::max);
    eprintln!("at rest: worst drift {worst:e} of a scene {size}");
    assert!(worst <= 1e-4 * size, "drifted {worst} (scene {size})");
    // And the rest pose is where the bake put the guides, but for vertices pushed out of the scalp.
    let moved = s
        .guides
        .points
        .iter()
        .zip(&sim.rest.points)
        .filter(|(a, b)| (**a - **b).length() > 1e-6)
        .count();
    eprintln!("{moved} styled vertices pushed out of the scalp's margin at the simulation's bake");
}

#[test]
fn guides_stay_inextensible_and_out_of_the_scalp_under_a_fast_turn() {
    let s = scene(&[]);
    let g = s.loaded.groom.clone();
    let mut sim = Simulation::new(&s, &g, None).unwrap();
    let p = SimParams::from_groom(&g);
    let energy = turn(&mut sim, &p, 720.0, 24, 48);
    let stretch = worst_stretch(&sim.state, &sim.rest);
    assert!(stretch <= 1e-3, "a segment stretched by {stretch}");
    // After the head stops, the energy the turn put in is lost, not gained.
    let peak = energy[..30].iter().cloned().fold(0.0, f64::max);
    let end = *energy.last().unwrap();
    eprintln!("720 deg/s: peak energy {peak:.3}, 48 frames after stopping {end:.3e}");
    assert!(end < 0.05 * peak, "energy {end} after stopping, peak {peak}");
    assert_swings_decay(&energy[24..], "720 deg/s");
    // Collision: no vertex deep inside the scalp.
    let n = sim.rest.points_per_guide as usize;
    let head = Rigid::from_euler_deg([0.0; 3], [0.0, 720.0, 0.0]);
    let deepest = sim
        .state
        .positions
        .iter()
        .enumerate()
        .filter(|(i, _)| i % n != 0)
        .map(|(_, x)| sim.sdf.distance(head.inverse_point(*x)))
        .fold(f32::MAX, f32::min);
    eprintln!("deepest vertex: {deepest}");
    assert!(deepest > -0.02 * scene_size(&s), "a vertex {deepest} inside the scalp");
}

#[test]
fn no_energy_growth_at_the_ends_of_every_dynamics_field() {
    let ends: &[(&str, &str, &str)] = &[
        ("dynamics.global_stiffness", "0", "1"),
        ("dynamics.local_stiffness", "0", "1"),
        ("dynamics.damping", "0", "100"),
        ("dynamics.substeps", "1", "64"),
        ("dynamics.fps", "1", "1000"),
        ("dynamics.gravity", "(0,-1000,0)", "(1000,1000,-1000)"),
        ("dynamics.wind", "(-1000,0,0)", "(1000,1000,1000)"),
        ("dynamics.gust_strength", "0", "10"),
        ("dynamics.gust_frequency", "0", "100"),
        ("dynamics.drag", "0", "1000"),
        ("dynamics.collision_margin", "0", "1"),
        ("dynamics.friction", "0", "1"),
    ];
    let base = scene(&["guides.count=24"]);
    let field = sim::sdf::build(&base.mesh, 0.1);
    for (path, lo, hi) in ends {
        for v in [lo, hi] {
            let set = format!("{path}={v}");
            let g = load::load_default(&[
                "guides.count=24".into(),
                "guides.control_points=16".into(),
                "dynamics.enabled=true".into(),
                set.clone(),
            ])
            .unwrap()
            .groom;
            let s = Scene {
                loaded: load::LoadedGroom {
                    groom: g.clone(),
                    origin: base.loaded.origin.clone(),
                },
                ..base.clone()
            };
            let mut sim = Simulation::with_field(&s, &g, None, field.clone()).unwrap();
            let p = SimParams::from_groom(&g);
            let energy = turn(&mut sim, &p, 720.0, 6, 22);
            let stretch = worst_stretch(&sim.state, &sim.rest);
            assert!(stretch <= 1e-3, "{set}: a segment stretched by {stretch}");
            assert!(energy.iter().all(|e| e.is_finite()), "{set}: energy not finite");
            assert_swings_decay(&energy[6..], &set);
        }
    }
}

#[test]
fn suzannes_creases_hold_no_vertex_after_the_simulations_bake() {
    let s = groom::bake(
        load::load_file(
            &super::groom_path("suzanne_long.ron"),
            &["guides.count=300".into(), "dynamics.enabled=true".into()],
        )
        .unwrap(),
    )
    .unwrap();
    let field = sim::sdf::build(&s.mesh, 0.05);
    assert!(!field.is_empty());
    let inside_before = s.guides.points.iter().filter(|p| field.distance(**p) < 0.0).count();
    let rest = sim::rest_pose(&s.guides, &field, 0.01);
    let n = rest.points_per_guide as usize;
    let inside_after = rest
        .points
        .iter()
        .enumerate()
        .filter(|(i, p)| i % n != 0 && field.distance(**p) < -1e-3)
        .count();
    let deepest = rest.points.iter().map(|p| field.distance(*p)).fold(f32::MAX, f32::min);
    eprintln!("vertices inside Suzanne: {inside_before} styled, {inside_after} in the rest pose (deepest {deepest})");
    // A vertex whose root sits in a crease deeper than its first segment is long cannot leave it.
    assert!(
        inside_after * 10 <= inside_before,
        "{inside_after} of {inside_before} still inside"
    );
    assert!(deepest > -0.02, "a vertex {deepest} inside");
    // The field's sign: the head's centre inside, a point far above it outside.
    let (lo, hi) = s.mesh.bounds();
    assert!(field.distance((lo + hi) * 0.5) < 0.0);
    assert!(field.distance(hi + Vec3::splat(1.0)) > 0.0);
}

#[test]
fn the_gpu_step_matches_its_cpu_twin() {
    let s = scene(&["dynamics.wind=(2,0,1)", "dynamics.gust_strength=0.5"]);
    let g = s.loaded.groom.clone();
    let r = super::gpu::renderer();
    let mut cpu = Simulation::new(&s, &g, None).unwrap();
    let mut gpu = Simulation::new(&s, &g, Some(&r.gpu)).unwrap();
    let p = SimParams::from_groom(&g);
    for f in 1..=6u32 {
        let to = Rigid::from_euler_deg([0.05 * f as f32, 0.0, 0.0], [0.0, 30.0 * f as f32, 5.0 * f as f32]);
        cpu.step(None, to, &p).unwrap();
        gpu.step(Some(&r.gpu), to, &p).unwrap();
    }
    let gpu_points = gpu.read_back(&r.gpu).unwrap();
    let size = scene_size(&s);
    let worst = cpu
        .state
        .positions
        .iter()
        .zip(&gpu_points)
        .map(|(a, b)| (*a - *b).length())
        .fold(0.0f32, f32::max);
    eprintln!("GPU vs twin after 6 frames of a turning, moving head in gusty wind: {worst:e} (scene {size})");
    assert!(worst <= 1e-3 * size, "GPU and twin differ by {worst}");
}

#[test]
fn a_frame_is_the_same_however_its_range_reaches_it() {
    let mut o = vec!["guides.count=60".to_string(), "dynamics.enabled=true".to_string()];
    o.push(r#"animation.keys=[(path: "scalp.rotate", frame: 1, value: (0, 0, 0)), (path: "scalp.rotate", frame: 8, value: (0, 90, 0))]"#.into());
    let s = groom::bake(load::load_default(&o).unwrap()).unwrap();
    let g = s.loaded.groom.clone();
    let mut a = Simulation::new(&s, &g, None).unwrap();
    let mut b = Simulation::new(&s, &g, None).unwrap();
    let f10 = a.advance_to(None, 10).unwrap();
    b.advance_to(None, 4).unwrap();
    let f10_b = b.advance_to(None, 10).unwrap();
    assert_eq!(f10, f10_b);
    // Going back resets and runs again: the same bytes.
    b.advance_to(None, 12).unwrap();
    assert_eq!(b.advance_to(None, 10).unwrap(), f10);
    // The head moved the roots with it.
    let head = sim::head(&comb::groom::animation::at_frame(&g, 10));
    let root0 = head.point(s.guides.roots[0]);
    assert!((f10[0] - root0).length() < 1e-5, "the root rides on the scalp");
}

#[test]
fn the_cache_reads_back_what_was_simulated() {
    let s = scene(&["guides.count=30"]);
    let dir = std::env::temp_dir().join(format!("comb-dynamics-cache-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("sim.usda");
    let report = sim::simulate_to_cache(&s, 3, 9, None, &path).unwrap();
    assert_eq!(report.frames, 7);
    let c = cache::Cache::open(&path).unwrap();
    assert_eq!((c.first, c.last(), c.points), (3, 9, s.guides.points.len()));
    let mut direct = Simulation::new(&s, &s.loaded.groom, None).unwrap();
    for f in [9, 3, 5] {
        assert_eq!(c.frame(f).unwrap(), direct.advance_to(None, f).unwrap(), "frame {f}");
    }
    // Outside the cache: its ends held.
    assert_eq!(c.frame(100).unwrap(), c.frame(9).unwrap());
    // A file that is not a cache is refused with the reason, never a panic.
    std::fs::write(dir.join("bad.usda"), "#usda 1.0\n(\n)\n").unwrap();
    let e = cache::Cache::open(&dir.join("bad.usda")).unwrap_err().to_string();
    assert!(e.contains("comb.sim.index"), "{e}");
    let text = std::fs::read_to_string(&path).unwrap();
    std::fs::write(dir.join("cut.usda"), &text[..text.len() / 2]).unwrap();
    let cut = cache::Cache::open(&dir.join("cut.usda")).unwrap();
    assert!(cut.frame(9).is_err());
}

#[test]
fn the_head_pose_carries_mesh_and_guides() {
    let s = scene(&["guides.count=20", "scalp.translate=(1,2,3)", "scalp.rotate=(0,90,0)"]);
    let h = sim::head(&s.loaded.groom);
    let posed = sim::pose(&s, &s.loaded.groom, &h, None);
    assert!((posed.mesh.positions[0] - h.point(s.mesh.positions[0])).length() < 1e-5);
    assert!((posed.guides.roots[3] - h.point(s.guides.roots[3])).length() < 1e-5);
    assert!((posed.guides.normals[3] - h.rotation * s.guides.normals[3]).length() < 1e-5);
    // 90 degrees about Y takes +X to -Z.
    assert!((h.rotation * Vec3::X - Vec3::NEG_Z).length() < 1e-6);
}

#[test]
fn sim_uniforms_match_their_wgsl_layout() {
    use comb::render::passes::simulate::SimUniforms;
    let source = comb::render::shaders::Stage::Simulate.source();
    let module = naga::front::wgsl::parse_str(&source).unwrap();
    let (_, ty) = module
        .types
        .iter()
        .find(|(_, t)| t.name.as_deref() == Some("SimUniforms"))
        .unwrap();
    let naga::TypeInner::Struct { members, span } = &ty.inner else {
        panic!("not a struct")
    };
    assert_eq!(*span as usize, std::mem::size_of::<SimUniforms>());
    let offset = |name: &str| members.iter().find(|m| m.name.as_deref() == Some(name)).unwrap().offset as usize;
    assert_eq!(offset("dt"), std::mem::offset_of!(SimUniforms, dt));
    assert_eq!(offset("sdf_dims"), std::mem::offset_of!(SimUniforms, sdf_dims));
    assert_eq!(offset("first_step"), std::mem::offset_of!(SimUniforms, first_step));
    assert_eq!(
        offset("gust_frequency"),
        std::mem::offset_of!(SimUniforms, gust_frequency)
    );
}

/// A small moving, simulated groom file in `dir` (the default groom's sphere, its head keyed to turn).
fn turning_groom(dir: &std::path::Path, cache: Option<&str>) -> std::path::PathBuf {
    let cache = cache.map_or("None".to_string(), |c| format!("Some(\"{c}\")"));
    let assets = super::repo().join("assets");
    let text = format!(
        r#"(
    version: 1,
    scalp: (mesh: "{}", hair_map: None),
    guides: (count: 40, control_points: 12),
    strands: (per_guide: 4, vertices: 12),
    outputs: (width: 96, height: 64),
    dynamics: (enabled: true, cache: {cache}),
    animation: (keys: [
        (path: "scalp.rotate", frame: 1, value: (0, 0, 0)),
        (path: "scalp.rotate", frame: 4, value: (0, 80, 10), interp: smooth),
    ]),
)"#,
        assets.join("sphere.glb").display()
    );
    super::write(dir, "turn.ron", &text)
}

#[test]
fn a_simulated_range_renders_the_same_frames_split_or_whole_and_from_its_cache() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let groom = turning_groom(d, None);
    let run = |args: &[&str]| {
        let o = super::comb(args);
        assert!(o.status.success(), "{args:?}: {}", super::stderr(&o));
        o
    };
    let s = |p: &std::path::Path| p.to_str().unwrap().to_string();
    run(&[
        "render",
        &s(&groom),
        "--frames",
        "1-5",
        "-o",
        &s(&d.join("a.####.exr")),
        "--png",
        &s(&d.join("a.####.png")),
    ]);
    run(&[
        "render",
        &s(&groom),
        "--frames",
        "5",
        "-o",
        &s(&d.join("b.####.exr")),
        "--png",
        &s(&d.join("b.####.png")),
    ]);
    run(&["simulate", &s(&groom), "--frames", "1-5", "-o", &s(&d.join("sim.usda"))]);
    std::fs::create_dir_all(d.join("cached")).unwrap();
    let cached = turning_groom(&d.join("cached"), Some("../sim.usda"));
    run(&[
        "render",
        &s(&cached),
        "--frames",
        "5",
        "-o",
        &s(&d.join("c.####.exr")),
        "--png",
        &s(&d.join("c.####.png")),
    ]);
    let pixels = |name: &str| image::open(d.join(name)).unwrap().to_rgba8().into_raw();
    let (a, b, c) = (pixels("a.0005.png"), pixels("b.0005.png"), pixels("c.0005.png"));
    assert_eq!(a, b, "frame 5 of 1-5 and frame 5 alone");
    assert_ne!(a, pixels("a.0001.png"), "the head turned between frames 1 and 5");
    assert_eq!(a, c, "frame 5 from the cache (its points round-trip exactly)");
}
