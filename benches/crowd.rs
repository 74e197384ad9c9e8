//! Crowd benchmark on the GPU: grooms/suzanne_long.ron close up (its own camera) and docs/crowd/suzanne_crowd.ron (the same
//! groom placed 100 times over the frame) in, at 1920x1080; the median frame time of each (the passes counted in a
//! frame: first-use compile and read-back excluded, as `--timings` prints them), their ratio, the strands each drew,
//! and the process's resident memory after each, out.
//!
//! Run with `cargo bench --bench crowd` (release). Target (issue 29): the 100-head crowd in at most 3x the time of one
//! close-up, with at most 1 GiB more memory.

mod common;

use comb::groom::{self, load};
use comb::render::output::render_request;
use comb::render::Renderer;

/// Resident memory of this process, MiB (Linux /proc/self/statm; 0 elsewhere).
fn resident_mib() -> f64 {
    let pages = std::fs::read_to_string("/proc/self/statm")
        .ok()
        .and_then(|s| s.split_whitespace().nth(1).and_then(|p| p.parse::<f64>().ok()))
        .unwrap_or(0.0);
    pages * 4096.0 / (1024.0 * 1024.0)
}

fn main() {
    let r = Renderer::new(comb::render::Gpu::new(None).unwrap()).unwrap();
    println!("comb crowd benchmark on {}", r.gpu.describe());
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    // COMB_BENCH_SET: extra `--set` overrides for both cases, space-separated (to measure a setting's trade).
    let mut size = vec!["outputs.width=1920".to_string(), "outputs.height=1080".to_string()];
    if let Ok(extra) = std::env::var("COMB_BENCH_SET") {
        size.extend(extra.split_whitespace().map(str::to_string));
        println!("overrides: {extra}");
    }
    let mut rows = Vec::new();
    for (name, file) in [
        ("one close-up", "grooms/suzanne_long.ron"),
        ("100-head crowd", "docs/crowd/suzanne_crowd.ron"),
    ] {
        let loaded = load::load_file(&root.join(file), &size).unwrap();
        let scene = groom::bake(loaded).unwrap();
        let g = scene.loaded.groom.clone();
        let (prepared, _) = r.prepare(&scene).unwrap();
        let request = render_request(&g, false).unwrap();
        // A warm-up frame builds the pipelines; then the median of three.
        let first = r.render(&g, &prepared, &request).unwrap();
        let drawn = first.plan.as_ref().map_or(0, |p| p.lod.drawn());
        let frames: Vec<f64> = (0..3)
            .map(|_| r.render(&g, &prepared, &request).unwrap().counted_ms())
            .collect();
        let (ms, lo, hi) = common::median(frames);
        let mib = resident_mib();
        println!("{name}: {ms:.0} ms (range {lo:.0}..{hi:.0}), {drawn} strands drawn, {mib:.0} MiB resident after it");
        rows.push((ms, mib));
    }
    println!(
        "crowd / close-up: {:.2}x the time (target at most 3x), {:+.0} MiB resident (target at most +1024)",
        rows[1].0 / rows[0].0,
        rows[1].1 - rows[0].1
    );
}
