//! Compositing on the CPU after read-back: peel layers (or weighted accumulation) and the scalp's colour in, one premultiplied RGBA image out. Tests check the GPU's exact composite against `composite_under`.

/// Composite peeled layers front to back with under-blending, then over `base` (the scalp):
/// `C += (1 - A) c_i`, `A += (1 - A) a_i`, finally `C += (1 - A) C_base`.
pub fn composite_under(layers: &[Vec<f32>], base: &mut [f32]) {
    let mut acc = vec![0.0f32; base.len()];
    for layer in layers {
        under(&mut acc, layer);
    }
    over_base(&acc, base);
}

/// One layer under what is in front of it: `acc += (1 - acc.a) layer` (the exact peel composites layer by layer).
pub fn under(acc: &mut [f32], layer: &[f32]) {
    for (a, src) in acc.chunks_exact_mut(4).zip(layer.chunks_exact(4)) {
        let t = 1.0 - a[3];
        for c in 0..4 {
            a[c] += t * src[c];
        }
    }
}

/// The accumulated layers over the base: `base = acc + (1 - acc.a) base`.
pub fn over_base(acc: &[f32], base: &mut [f32]) {
    for (out, a) in base.chunks_exact_mut(4).zip(acc.chunks_exact(4)) {
        let t = 1.0 - a[3];
        for c in 0..4 {
            out[c] = a[c] + t * out[c];
        }
    }
}

/// Resolve weighted blended OIT over `base`: colour = accum.rgb / accum.a, coverage = 1 - revealage.
pub fn composite_weighted(accum: &[f32], revealage: &[f32], base: &mut [f32]) {
    for (px, out) in base.chunks_exact_mut(4).enumerate() {
        let a = &accum[px * 4..px * 4 + 4];
        let coverage = (1.0 - revealage[px * 4]).clamp(0.0, 1.0);
        let norm = a[3].max(1e-5);
        for c in 0..3 {
            out[c] = a[c] / norm * coverage + (1.0 - coverage) * out[c];
        }
        out[3] = coverage + (1.0 - coverage) * out[3];
    }
}
