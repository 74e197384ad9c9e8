//! Quadrature tables the CPU twins share: nothing in; nodes and weights out (`GAUSS_LEGENDRE_8`: hair.rs's average of the physical model over the fibre's width, dual.rs's per-fibre averages over h).

/// 8-point Gauss-Legendre on [-1, 1], the positive nodes and their weights (the vertex stage's average over the fibre;
/// WGSL: the `x` and `w` arrays of shaders/shade_strands.wgsl).
pub const GAUSS_LEGENDRE_8: [(f32, f32); 4] = [
    (0.183_434_64, 0.362_683_8),
    (0.525_532_4, 0.313_706_65),
    (0.796_666_5, 0.222_381_03),
    (0.960_289_9, 0.101_228_54),
];
