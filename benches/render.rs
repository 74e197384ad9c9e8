//! Render benchmark: the seed's scene and the guide-count experiments in one process, per-pass medians and multiples of the raster floor out (`cargo bench --bench render`).
//!
//! Environment: COMB_BENCH_WIDTH / COMB_BENCH_HEIGHT (default 1920x1080), COMB_BENCH_RUNS (default 7).
//! Configurations run round robin so the drift of a shared machine hits all of them alike.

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

/// One configuration: its scene, uploaded once, and its samples.
struct Config {
    label: String,
    scene: groom::Scene,
    prepared: comb::render::frame::SceneGpu,
    frames: Vec<f64>,
    floors: Vec<f64>,
    interps: Vec<f64>,
    per_pass: Vec<(String, Vec<f64>)>,
}

impl Config {
    fn new(r: &Renderer, label: &str, overrides: &[String]) -> Config {
        let scene = groom::bake(load::load_default(overrides).unwrap()).unwrap();
        let (prepared, _) = r.prepare(&scene).unwrap();
        Config { label: label.to_string(), scene, prepared, frames: vec![], floors: vec![], interps: vec![], per_pass: vec![] }
    }

    /// One frame: interpolation again (it is part of every frame), then the passes.
    fn sample(&mut self, r: &Renderer, w: u32, h: u32, keep: bool) {
        let (prepared, interp) = r.prepare(&self.scene).unwrap();
        self.prepared = prepared;
        let req = Request { width: w, height: h, layers: vec![Layer::Beauty], floor: true };
        let f = r.render(&self.scene.loaded.groom, &self.prepared, &req).unwrap();
        if !keep {
            return;
        }
        self.frames.push(interp.ms + f.passes.iter().filter(|p| p.name != "readback").map(|p| p.ms).sum::<f64>());
        self.floors.push(f.floor_ms.unwrap());
        self.interps.push(interp.ms);
        for p in f.passes.iter().filter(|p| p.name != "readback") {
            match self.per_pass.iter_mut().find(|(n, _)| *n == p.name) {
                Some((_, v)) => v.push(p.ms),
                None => self.per_pass.push((p.name.clone(), vec![p.ms])),
            }
        }
    }
}

fn main() {
    let (w, h, runs) = (env("COMB_BENCH_WIDTH", 1920), env("COMB_BENCH_HEIGHT", 1080), env("COMB_BENCH_RUNS", 7) as usize);
    let r = Renderer::new(Gpu::new(None).unwrap()).unwrap();
    println!("comb render benchmark: {} at {w}x{h}, median of {runs} round-robin frames after one warm-up", r.gpu.describe());
    let set = |v: &[&str]| v.iter().map(|s| s.to_string()).collect::<Vec<_>>();
    let mut configs = vec![Config::new(&r, "hairball.ron (400 x 64, depth_peel 3, shadows)", &[])];
    for (g, s) in [(400, 64), (3200, 8), (25600, 1)] {
        configs.push(Config::new(&r, &format!("{g} guides x {s} strands, alpha_blend"), &set(&[&format!("guides.count={g}"), &format!("strands.per_guide={s}"), "transparency.method=alpha_blend"])));
    }
    configs.push(Config::new(&r, "51200 strands (800 x 64), alpha_blend", &set(&["guides.count=800", "transparency.method=alpha_blend"])));
    // Round robin, so drift of this shared machine hits every configuration alike.
    for round in 0..runs + 1 {
        for c in configs.iter_mut() {
            c.sample(&r, w, h, round > 0);
        }
    }
    let results: Vec<Run> = configs
        .into_iter()
        .map(|c| Run {
            label: c.label,
            frame: median(c.frames),
            floor: median(c.floors),
            interpolate: median(c.interps),
            passes: c.per_pass.into_iter().map(|(n, v)| (n, median(v))).collect(),
        })
        .collect();
    println!("\n| configuration | frame ms | x floor | floor ms | interpolate ms | passes (ms, x floor) |\n|---|---|---|---|---|---|");
    for x in &results {
        let passes: Vec<String> = x.passes.iter().map(|(n, ms)| format!("{n} {ms:.1} ({:.2}x)", ms / x.floor)).collect();
        println!("| {} | {:.1} | {:.2} | {:.1} | {:.1} | {} |", x.label, x.frame, x.frame / x.floor, x.floor, x.interpolate, passes.join(", "));
    }
    let guide = &results[1..4];
    let (lo, hi) = guide.iter().fold((f64::MAX, 0.0f64), |(lo, hi), x| (lo.min(x.frame / x.floor), hi.max(x.frame / x.floor)));
    let (lo_ms, hi_ms) = guide.iter().fold((f64::MAX, 0.0f64), |(lo, hi), x| (lo.min(x.frame), hi.max(x.frame)));
    println!("\nguide-count ratio (slowest / fastest of 400x64, 3200x8, 25600x1): {:.3} in ms, {:.3} in multiples of each run's floor", hi_ms / lo_ms, hi / lo);
    println!("51,200 / 25,600 strands: {:.3} (frame ms)", results[4].frame / results[1].frame);
}
