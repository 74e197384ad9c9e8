//! Dynamics benchmark on the GPU: suzanne_long (1,500 guides x 16 points) and 10,000 guides x 16 in; the median of one
//! simulation sub-step (a frame of `dynamics.substeps = 1`, dispatch + wait, no read-back) and of one default frame (8
//! sub-steps) as multiples of the groom's bare strip pass (the raster floor, timed in the same run), and the median
//! time to read one frame of a 10,000-guide cache, from USDA (the baseline) and from the crate file (`.usdc`), out.
//!
//! Run with `cargo bench --bench dynamics` (release). Targets: a sub-step at most 0.1x the strip pass at 1,500 guides,
//! 0.5x at 10,000; one cache frame read in at most 20 ms.

mod common;

use comb::groom::{self, load};
use comb::render::output::render_request;
use comb::render::{Renderer, Request};
use comb::sim::{cache, run::Simulation, Rigid};
use comb::twin::simulate::SimParams;

fn main() {
    let r = Renderer::new(comb::render::Gpu::new(None).unwrap()).unwrap();
    println!("comb dynamics benchmark on {}", r.gpu.describe());
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("grooms/suzanne_long.ron");
    for guides in [1500u32, 10_000] {
        let overrides = vec![
            format!("guides.count={guides}"),
            "dynamics.enabled=true".to_string(),
            "outputs.width=1280".into(),
            "outputs.height=720".into(),
        ];
        let loaded = load::load_file(&path, &overrides).unwrap();
        let scene = groom::bake(loaded).unwrap();
        let g = scene.loaded.groom.clone();
        let (prepared, _) = r.prepare(&scene).unwrap();
        let request = Request {
            floor: true,
            ..render_request(&g, false).unwrap()
        };
        let floors: Vec<f64> = (0..5)
            .filter_map(|_| r.render(&g, &prepared, &request).unwrap().floor_ms)
            .collect();
        let (floor, _, _) = common::median(floors);
        let mut sim = Simulation::new(&scene, &g, Some(&r.gpu)).unwrap();
        let mut params = SimParams::from_groom(&g);
        let mut angle = 0.0f32;
        let mut frame = |params: &SimParams, sim: &mut Simulation| {
            angle += 2.0;
            sim.step(Some(&r.gpu), Rigid::from_euler_deg([0.0; 3], [0.0, angle, 0.0]), params)
                .unwrap();
            r.gpu.wait();
        };
        let (frame8, _, _) = common::time(15, || frame(&params, &mut sim));
        params.substeps = 1;
        let (step1, _, _) = common::time(15, || frame(&params, &mut sim));
        println!(
            "{} guides x {} points: bare strip pass {floor:.2} ms; one sub-step {step1:.2} ms ({:.3}x); one frame of 8 sub-steps {frame8:.2} ms ({:.3}x)",
            scene.guides.count(),
            scene.guides.control_points,
            step1 / floor,
            frame8 / floor
        );
        if guides == 10_000 {
            let dir = std::env::temp_dir().join(format!("comb-bench-dynamics-{}", std::process::id()));
            std::fs::create_dir_all(&dir).unwrap();
            let mut sim_scene = scene.clone();
            sim_scene.loaded.groom.dynamics.substeps = 1;
            // The same 24 frames in both formats, timed in turn: USDA (the baseline), then the crate file.
            let mut reads = Vec::new();
            for name in ["sim.usda", "sim.usdc"] {
                let file = dir.join(name);
                comb::sim::simulate_to_cache(&sim_scene, 1, 24, Some(&r.gpu), &file).unwrap();
                reads.push((name, file.clone(), cache::Cache::open(&file).unwrap()));
            }
            assert_eq!(reads[0].2.frame(7).unwrap(), reads[1].2.frame(7).unwrap());
            let mut medians = Vec::new();
            for (name, file, c) in &reads {
                let mut f = 0;
                let (read, lo, hi) = common::time(15, || {
                    f = f % 24 + 1;
                    c.frame(f).unwrap()
                });
                println!(
                    "reading one cache frame of {} guides x 16 from {name}: median {read:.2} ms (min {lo:.2}, max {hi:.2}); file {:.1} MiB for 24 frames",
                    scene.guides.count(),
                    std::fs::metadata(file).unwrap().len() as f64 / (1 << 20) as f64
                );
                medians.push(read);
            }
            println!(
                "usdc / usda read time: {:.3} (target: usdc at most 20 ms)",
                medians[1] / medians[0]
            );
            let _ = std::fs::remove_dir_all(&dir);
        }
    }
}
