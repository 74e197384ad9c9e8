//! The speed/accuracy ladders on the seed's scene: transparency methods and deep-opacity layer counts in, median time and error against the exact references out (`cargo bench --bench ladder`).
//!
//! Environment: COMB_BENCH_WIDTH / COMB_BENCH_HEIGHT (default 1920x1080), COMB_BENCH_RUNS (default 3).

use comb::groom::{self, load};
use comb::render::{Frame, Gpu, Layer, Renderer, Request};

fn env(name: &str, default: u32) -> u32 {
    std::env::var(name).ok().and_then(|v| v.parse().ok()).unwrap_or(default)
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    v[v.len() / 2]
}

fn rmse(a: &[f32], b: &[f32]) -> f64 {
    (a.iter().zip(b).map(|(x, y)| ((x - y) as f64).powi(2)).sum::<f64>() / a.len().max(1) as f64).sqrt()
}

/// Render `runs` frames (after a warm-up); median of the pass times whose names satisfy `counted`, and the last frame.
fn run(r: &Renderer, overrides: &[String], layers: Vec<Layer>, runs: usize, counted: &dyn Fn(&str) -> bool) -> (f64, f64, Frame) {
    let scene = groom::bake(load::load_default(overrides).unwrap()).unwrap();
    let g = &scene.loaded.groom;
    let req = Request { width: g.outputs.width, height: g.outputs.height, layers, floor: true };
    let (prepared, _) = r.prepare(&scene).unwrap();
    let (mut times, mut floors) = (Vec::new(), Vec::new());
    let mut last = None;
    for i in 0..runs + 1 {
        let f = r.render(g, &prepared, &req).unwrap();
        if i > 0 {
            times.push(f.passes.iter().filter(|p| counted(&p.name)).map(|p| p.ms).sum());
            floors.push(f.floor_ms.unwrap());
        }
        last = Some(f);
    }
    (median(times), median(floors), last.unwrap())
}

fn main() {
    let (w, h, runs) = (env("COMB_BENCH_WIDTH", 1920), env("COMB_BENCH_HEIGHT", 1080), env("COMB_BENCH_RUNS", 3) as usize);
    let r = Renderer::new(Gpu::new(None).unwrap()).unwrap();
    println!("comb ladder benchmark: {} at {w}x{h}, median of {runs} frames after a warm-up; ms; x floor = multiple of the bare flat strip pass in the same run", r.gpu.describe());
    let size = [format!("outputs.width={w}"), format!("outputs.height={h}")];
    let with = |extra: &[&str]| size.iter().cloned().chain(extra.iter().map(|s| s.to_string())).collect::<Vec<_>>();
    let hair = |n: &str| n.starts_with("peel") || n.starts_with("reference") || n.starts_with("hair") || n == "scalp";

    println!("\n## Transparency (shadows off), error of beauty (RGBA) against the exact reference (per-pixel fragment lists)\n");
    println!("| method | hair ms | x floor | RMSE | PSNR dB | peel layers |\n|---|---|---|---|---|---|");
    let (ref_ms, ref_floor, reference) = run(&r, &with(&["shadows.enabled=false", "transparency.method=reference"]), vec![Layer::Beauty], 1, &hair);
    let ref_img = reference.layer(&Layer::Beauty).unwrap().to_vec();
    println!("| reference | {ref_ms:.0} | {:.2} | 0 | inf | {} |", ref_ms / ref_floor, reference.peel_layers);
    let mut configs: Vec<(String, Vec<String>)> = vec![
        ("alpha_blend".into(), with(&["shadows.enabled=false", "transparency.method=alpha_blend"])),
        ("weighted_blended".into(), with(&["shadows.enabled=false", "transparency.method=weighted_blended"])),
    ];
    for k in [1, 2, 3, 4, 8] {
        configs.push((format!("depth_peel {k}"), with(&["shadows.enabled=false", "transparency.method=depth_peel", &format!("transparency.layers={k}")])));
    }
    for (label, o) in &configs {
        let (ms, floor, f) = run(&r, o, vec![Layer::Beauty], runs, &hair);
        let e = rmse(f.layer(&Layer::Beauty).unwrap(), &ref_img);
        let peel = f.passes.iter().filter(|p| p.name.starts_with("peel.") && p.name != "peel.end").map(|p| format!("{:.2}", p.ms / floor)).collect::<Vec<_>>().join(" / ");
        println!("| {label} | {ms:.0} | {:.2} | {e:.5} | {:.1} | {} |", ms / floor, -20.0 * e.log10(), if peel.is_empty() { "-".into() } else { format!("{} (x floor each)", peel) });
    }

    println!("\n## Deep opacity maps (1024^2), error of the shadow layer (transmittance) against the 64-layer reference\n");
    println!("| layers | shadow passes ms | x floor | RMSE | max abs |\n|---|---|---|---|---|");
    let shadow = |n: &str| n.starts_with("shadow.") && n != "shadow.view";
    let (ms, floor, reference) = run(&r, &with(&["transparency.method=opaque", "shadows.method=reference"]), vec![Layer::Shadow], 1, &shadow);
    let ref_t = reference.layer(&Layer::Shadow).unwrap().to_vec();
    println!("| reference (64 uniform) | {ms:.0} | {:.2} | 0 | 0 |", ms / floor);
    for layers in [1, 2, 4, 8] {
        let (ms, floor, f) = run(&r, &with(&["transparency.method=opaque", &format!("shadows.layers={layers}")]), vec![Layer::Shadow], runs, &shadow);
        let t = f.layer(&Layer::Shadow).unwrap();
        let max = t.iter().zip(&ref_t).map(|(a, b)| (a - b).abs()).fold(0.0f32, f32::max);
        println!("| {layers} | {ms:.0} | {:.2} | {:.5} | {max:.3} |", ms / floor, rmse(t, &ref_t));
    }

    println!("\n## The ancestor's scene: 25,600 strands, 20 vertices, radius 0.003, opacity 0.25, DOM 4096^2, depth_peel 2, seed Marschner\n");
    let o = with(&["strands.radius=0.003", "strands.opacity=0.25", "shadows.map_size=4096", "transparency.method=depth_peel", "transparency.layers=2"]);
    let (ms, floor, f) = run(&r, &o, vec![Layer::Beauty], runs, &|n| n != "readback");
    let per_pass: Vec<String> = f.passes.iter().filter(|p| p.name != "readback").map(|p| format!("{} {:.0} ({:.2}x)", p.name, p.ms, p.ms / floor)).collect();
    println!("frame {ms:.0} ms = {:.2} x floor ({floor:.0} ms); ancestor measured here 5,276 ms (19x its bare pass): speed-up {:.2}x by ms", ms / floor, 5276.0 / ms);
    println!("passes (last frame): {}", per_pass.join(", "));
    let o = with(&["strands.radius=0.003", "strands.opacity=0.25", "shadows.map_size=1024", "transparency.method=depth_peel", "transparency.layers=2"]);
    let (ms, floor, _) = run(&r, &o, vec![Layer::Beauty], runs, &|n| n != "readback");
    println!("same scene with comb's default 1024^2 shadow maps: frame {ms:.0} ms = {:.2} x floor; speed-up {:.2}x", ms / floor, 5276.0 / ms);
}
