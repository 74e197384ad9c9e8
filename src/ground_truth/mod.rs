//! `comb ground-truth`: comb's frames scored against an external path tracer. A groom in; Blender Cycles' render of the same shot (cycles.rs) and the ground-truth table of comb's configurations against it (table.rs) out.

pub mod cycles;
pub mod table;

/// How far a comb frame is from a reference frame (both interleaved linear premultiplied RGBA).
#[derive(Clone, Copy, Debug)]
pub struct Score {
    /// RMSE over R, G and B.
    pub rmse: f64,
    /// PSNR for a peak of 1.0 (dB).
    pub psnr_db: f64,
    /// Mean luminance of comb's frame over the reference's (Rec. 709 weights, every pixel).
    pub luminance_ratio: f64,
}

/// Rec. 709 luminance.
fn luminance(p: &[f32]) -> f64 {
    0.2126 * p[0] as f64 + 0.7152 * p[1] as f64 + 0.0722 * p[2] as f64
}

/// Score `mine` against `reference`.
pub fn score(mine: &[f32], reference: &[f32]) -> Score {
    let rmse = cycles::rgb_rmse(mine, reference);
    let mean = |img: &[f32]| img.chunks_exact(4).map(luminance).sum::<f64>() / (img.len() / 4).max(1) as f64;
    let (a, b) = (mean(mine), mean(reference));
    Score {
        rmse,
        psnr_db: if rmse > 0.0 {
            -20.0 * rmse.log10()
        } else {
            f64::INFINITY
        },
        luminance_ratio: if b > 0.0 { a / b } else { f64::NAN },
    }
}
