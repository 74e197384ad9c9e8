//! Styling benchmark on the GPU: the default hairball's strand and vertex counts in; the interpolation pass of clump and blend mode, and the frame of straight and styled hair with their screen coverage, out (medians, same process, same run).
//!
//! Run with `cargo bench --bench styling` (release).

mod common;
use common::median;

use comb::groom::{self, load};
use comb::render::{Layer, Renderer, Request};
use std::time::Instant;

fn scene(overrides: &[&str]) -> groom::Scene {
    groom::bake(load::load_default(&overrides.iter().map(|s| s.to_string()).collect::<Vec<_>>()).unwrap()).unwrap()
}

/// Median interpolation pass (upload + dispatch, wall clock) over `runs`, after one warm-up.
fn interpolation(r: &Renderer, s: &groom::Scene, runs: usize) -> (f64, f64, f64) {
    r.prepare(s).unwrap();
    median((0..runs).map(|_| r.prepare(s).unwrap().1.ms).collect())
}

/// Median frame (beauty at 1920x1080, wall clock, scene prepared once) and the mean alpha of the frame.
fn frame(r: &Renderer, s: &groom::Scene, runs: usize) -> ((f64, f64, f64), f64) {
    let (prepared, _) = r.prepare(s).unwrap();
    let g = &s.loaded.groom;
    let request = Request {
        width: 1920,
        height: 1080,
        layers: vec![Layer::Beauty, Layer::Alpha],
        floor: false,
    };
    let first = r.render(g, &prepared, &request).unwrap();
    let alpha = first.layer(&Layer::Alpha).unwrap();
    let coverage = alpha.iter().map(|a| *a as f64).sum::<f64>() / alpha.len() as f64;
    let beauty = Request {
        layers: vec![Layer::Beauty],
        ..request
    };
    let times = (0..runs)
        .map(|_| {
            let t = Instant::now();
            r.render(g, &prepared, &beauty).unwrap();
            t.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    (median(times), coverage)
}

fn main() {
    let runs = 7;
    let r = Renderer::new(comb::render::Gpu::new(None).unwrap()).unwrap();
    println!(
        "comb styling benchmark on {}: {runs} runs after a warm-up, ms (median, min .. max)",
        r.gpu.describe()
    );
    let clump = scene(&[]);
    let blend = scene(&["strands.mode=blend"]);
    let (c, clo, chi) = interpolation(&r, &clump, runs);
    let (b, blo, bhi) = interpolation(&r, &blend, runs);
    println!("interpolation, clump mode, 25,600 strands x 20:  {c:8.2}  ({clo:.2} .. {chi:.2})");
    println!(
        "interpolation, blend mode, 25,600 strands x 20:  {b:8.2}  ({blo:.2} .. {bhi:.2})  = {:.2}x clump",
        b / c
    );
    let straight = scene(&[]);
    let styled = scene(&[
        "gravity.strength=8",
        "comb.strength=0.5",
        "collision.enabled=true",
        "clump.strength=0.3",
        "curl.radius=0.03",
        "curl.frequency=4",
        "frizz.amplitude=0.01",
    ]);
    let ((fs, slo, shi), cs) = frame(&r, &straight, runs);
    let ((ft, tlo, thi), ct) = frame(&r, &styled, runs);
    println!("frame 1920x1080, straight hairball:               {fs:8.1}  ({slo:.1} .. {shi:.1}), coverage (mean alpha) {cs:.4}");
    println!("frame 1920x1080, styled (gravity, comb, collision, clump, curl, frizz): {ft:8.1}  ({tlo:.1} .. {thi:.1}), coverage {ct:.4}");
    println!("styled / straight: frame {:.2}x, coverage {:.2}x", ft / fs, ct / cs);
}
