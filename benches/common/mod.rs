//! Timing shared by the benches: samples in milliseconds in; (median, min, max) out.
#![allow(dead_code)] // each bench uses what it needs

use std::time::Instant;

/// (median, min, max) of the samples.
pub fn median(mut samples: Vec<f64>) -> (f64, f64, f64) {
    samples.sort_by(|a, b| a.total_cmp(b));
    (samples[samples.len() / 2], samples[0], samples[samples.len() - 1])
}

/// Run `f` once to warm up, then `runs` times; (median, min, max) wall time in milliseconds.
pub fn time<T>(runs: usize, mut f: impl FnMut() -> T) -> (f64, f64, f64) {
    std::hint::black_box(f());
    median(
        (0..runs)
            .map(|_| {
                let t = Instant::now();
                std::hint::black_box(f());
                t.elapsed().as_secs_f64() * 1e3
            })
            .collect(),
    )
}
