//! Render benchmark: the seed's scene and the guide-count experiments in one process, per-pass medians and multiples of the raster floor out (`cargo bench --bench render`).
//!
//! Environment: COMB_BENCH_WIDTH / COMB_BENCH_HEIGHT (default 1920x1080), COMB_BENCH_RUNS (default 5).

use comb::groom::{self, load};
use comb::render::{Gpu, Layer, Renderer, Request};

fn env(name: &str, default: u32) -> u32 {
    std::env::var(name).ok().and_then(|v| v.parse().ok()).unwrap_or(default)
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    v[v.len() / 2]
}

struct Run {
    label: String,
    frame: f64,
    floor: f64,
    interpolate: f64,
    passes: Vec<(String, f64)>,
}

fn run(r: &Renderer, label: &str, overrides: &[String], w: u32, h: u32, runs: usize) -> Run {
    let scene = groom::bake(load::load_default(overrides).unwrap()).unwrap();
    let req = Request { width: w, height: h, layers: vec![Layer::Beauty], floor: true };
    let (mut frames, mut floors, mut interps) = (Vec::new(), Vec::new(), Vec::new());
    let mut per_pass: Vec<(String, Vec<f64>)> = Vec::new();
    for i in 0..runs + 1 {
        let (prepared, interp) = r.prepare(&scene).unwrap();
        let f = r.render(&scene.loaded.groom, &prepared, &req).unwrap();
        if i == 0 {
            continue; // warm-up
        }
        let frame: f64 = interp.ms + f.passes.iter().filter(|p| p.name != "readback").map(|p| p.ms).sum::<f64>();
        frames.push(frame);
        floors.push(f.floor_ms.unwrap());
        interps.push(interp.ms);
        for p in f.passes.iter().filter(|p| p.name != "readback") {
            match per_pass.iter_mut().find(|(n, _)| *n == p.name) {
                Some((_, v)) => v.push(p.ms),
                None => per_pass.push((p.name.clone(), vec![p.ms])),
            }
        }
    }
    Run {
        label: label.to_string(),
        frame: median(frames),
        floor: median(floors),
        interpolate: median(interps),
        passes: per_pass.into_iter().map(|(n, v)| (n, median(v))).collect(),
    }
}

fn main() {
    let (w, h, runs) = (env("COMB_BENCH_WIDTH", 1920), env("COMB_BENCH_HEIGHT", 1080), env("COMB_BENCH_RUNS", 5) as usize);
    let r = Renderer::new(Gpu::new(None).unwrap()).unwrap();
    println!("comb render benchmark: {} at {w}x{h}, median of {runs} frames after one warm-up", r.gpu.describe());
    let set = |v: &[&str]| v.iter().map(|s| s.to_string()).collect::<Vec<_>>();
    let mut results = Vec::new();
    results.push(run(&r, "hairball.ron (400 x 64, depth_peel 3)", &[], w, h, runs));
    for (g, s) in [(400, 64), (3200, 8), (25600, 1)] {
        let label = format!("{g} guides x {s} strands, alpha_blend");
        results.push(run(&r, &label, &set(&[&format!("guides.count={g}"), &format!("strands.per_guide={s}"), "transparency.method=alpha_blend"]), w, h, runs));
    }
    for g in [400, 800] {
        let label = format!("{} strands (64 per guide), alpha_blend", g * 64);
        results.push(run(&r, &label, &set(&[&format!("guides.count={g}"), "transparency.method=alpha_blend"]), w, h, runs));
    }
    println!("\n| configuration | frame ms | x floor | floor ms | interpolate ms | passes (ms, x floor) |\n|---|---|---|---|---|---|");
    for x in &results {
        let passes: Vec<String> = x.passes.iter().map(|(n, ms)| format!("{n} {ms:.1} ({:.2}x)", ms / x.floor)).collect();
        println!("| {} | {:.1} | {:.2} | {:.1} | {:.1} | {} |", x.label, x.frame, x.frame / x.floor, x.floor, x.interpolate, passes.join(", "));
    }
    let guide = &results[1..4];
    let (lo, hi) = guide.iter().fold((f64::MAX, 0.0f64), |(lo, hi), x| (lo.min(x.frame / x.floor), hi.max(x.frame / x.floor)));
    let (lo_ms, hi_ms) = guide.iter().fold((f64::MAX, 0.0f64), |(lo, hi), x| (lo.min(x.frame), hi.max(x.frame)));
    println!("\nguide-count ratio (slowest / fastest of 400x64, 3200x8, 25600x1): {:.3} in ms, {:.3} in multiples of each run's floor", hi_ms / lo_ms, hi / lo);
    println!("51,200 / 25,600 strands: {:.3} (frame ms)", results[5].frame / results[4].frame);
}
