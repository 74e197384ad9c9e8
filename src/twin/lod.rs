//! Strand level of detail: the strand count and layout, the hair's size on screen and the `lod` settings in, each strand's rank, how many strands and vertices a frame draws, and what the survivors carry for the dropped ones out.
//!
//! Stochastic simplification (Cook, Halstead, Planck and Ryu 2007): the strands are laid out in a fixed rank order,
//! so any prefix is a uniform sample and a larger fraction only adds strands. Slot s holds strand k = s / G of guide
//! `order[s % G]` (G guides, `order` a fixed shuffle of them): every guide keeps the same number of strands, and the
//! last partly kept round is a random subset of guides. A frame keeps the fraction f of the ranks; strands of rank in
//! (f, f + fade) fade out linearly, so a dolly changes the drawn set continuously; and every drawn strand's alpha a
//! becomes 1 - (1 - a)^e with e = weight x scale, scale = 1 / (the mean weight): the expected transmittance through
//! the hair, hence coverage, brightness and the light maps' optical depth, stays where it was. The GPU mirror is
//! shaders/ribbon_geometry.wgsl `strand_lod` and shaders/interpolate.wgsl (the order).

use crate::groom::rng::Pcg32;

/// The guides in rank order: a fixed shuffle of 0..count (Fisher-Yates on PCG32 from the guides' seed).
pub fn guide_order(count: u32, seed: u32) -> Vec<u32> {
    let mut order: Vec<u32> = (0..count).collect();
    let mut rng = Pcg32::new(seed as u64, 0x10d);
    for i in (1..order.len()).rev() {
        let j = (rng.next_f64() * (i + 1) as f64) as usize;
        order.swap(i, j.min(i));
    }
    order
}

/// The strand (its index `guide x per_guide + k` in the groom's own order) at rank slot `slot`.
pub fn strand_at(slot: u32, per_guide: u32, order: &[u32]) -> u32 {
    let guides = order.len().max(1) as u32;
    let (k, j) = (slot / guides, slot % guides);
    order.get(j as usize).copied().unwrap_or(j) * per_guide + k
}

/// Every slot's strand: `strand_at` for slots 0..guides x per_guide.
pub fn strands_in_rank_order(per_guide: u32, order: &[u32]) -> Vec<u32> {
    (0..order.len() as u32 * per_guide)
        .map(|s| strand_at(s, per_guide, order))
        .collect()
}

/// A strand's normalized rank, (slot + 0.5) / strands: what the fade and the cut compare.
pub fn rank(slot: u32, strands: u32) -> f32 {
    (slot as f32 + 0.5) / strands.max(1) as f32
}

/// How a frame thins the strands.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Thinning {
    /// Ranks below this are kept whole.
    pub fraction: f32,
    /// Width of the fade above `fraction`, in rank.
    pub fade: f32,
    /// Every drawn strand's optical depth is multiplied by its weight and this (1 / the mean weight).
    pub scale: f32,
}

impl Thinning {
    /// Nothing dropped.
    pub const FULL: Thinning = Thinning {
        fraction: 1.0,
        fade: 0.0,
        scale: 1.0,
    };

    /// Keep `fraction` (clamped to (0, 1]) and fade `fade` x fraction above it.
    pub fn new(fraction: f32, fade: f32) -> Thinning {
        let f = if fraction.is_finite() {
            fraction.clamp(1e-6, 1.0)
        } else {
            1.0
        };
        if f >= 1.0 {
            return Thinning::FULL;
        }
        let d = (fade.clamp(0.0, 1.0) * f).max(0.0);
        let mut t = Thinning {
            fraction: f,
            fade: d,
            scale: 1.0,
        };
        t.scale = 1.0 / t.mean_weight().max(1e-9);
        t
    }

    /// The weight of a strand of normalized rank `u`: 1 below the fraction, falling linearly to 0 over the fade.
    pub fn weight(&self, u: f32) -> f32 {
        if u < self.fraction {
            1.0
        } else if self.fade <= 0.0 {
            0.0
        } else {
            ((self.fraction + self.fade - u) / self.fade).clamp(0.0, 1.0)
        }
    }

    /// The integral of the weight over ranks 0..1.
    pub fn mean_weight(&self) -> f32 {
        let (f, d) = (self.fraction, self.fade);
        if d <= 0.0 {
            return f.min(1.0);
        }
        let over = (f + d - 1.0).max(0.0);
        (f + 0.5 * d - 0.5 * over * over / d).min(1.0)
    }

    /// Strands of `total` drawn: every rank with a weight above 0.
    pub fn drawn(&self, total: u32) -> u32 {
        if self.fraction >= 1.0 {
            return total;
        }
        let end = (self.fraction + self.fade).min(1.0) as f64 * total as f64;
        (end.ceil() as u32).clamp(1.min(total), total)
    }

    /// The exponent a strand of rank `u` applies to its transmittance (1 - alpha): 0 when it is not drawn.
    pub fn exponent(&self, u: f32) -> f32 {
        self.weight(u) * self.scale
    }
}

/// The alpha a sub-pixel strand of alpha `alpha` draws with under factor `e`: alpha x e, at most 1 (the ribbons widen
/// by e, shaders/ribbon_geometry.wgsl; past a pixel they cover e times the pixels instead). Each strand is kept with
/// probability about f and carries 1 / f of its alpha, so a pixel's expected transmittance, prod(1 - f a / f), is every
/// strand's exactly (Cook et al. 2007 scale area by 1 / f); scaling optical depth instead, 1 - (1 - a)^e, lost 2-3 %
/// of coverage and let 35 % too much light through a thinned light map (Jensen: E[exp(-D)] > exp(-E[D])).
pub fn carried_alpha(alpha: f32, e: f32) -> f32 {
    (alpha.clamp(0.0, 1.0) * e.max(0.0)).min(1.0)
}

/// What the frame decides from: the hair and how the camera sees it.
#[derive(Clone, Copy, Debug)]
pub struct View {
    /// Strands in the groom.
    pub strands: u32,
    /// Vertices per strand.
    pub vertices: u32,
    /// Mean strand length, scene units.
    pub mean_length: f32,
    /// Radius of the hair's bounds, scene units.
    pub hair_radius: f32,
    /// Distance from the eye to the hair's centre along the view, scene units.
    pub depth: f32,
    /// The camera's focal length in pixels.
    pub focal_px: f32,
    /// The image height in pixels.
    pub height_px: f32,
    /// The guides' largest turn between two consecutive strand segments, radians.
    pub turn: f32,
    /// Curl's and frizz's largest turn between two consecutive segments, radians (0 without them).
    pub wave_turn: f32,
    /// How far curl and frizz move a strand off its guide's path, scene units: a wave narrower than `chord_px` on
    /// screen is not kept by vertices.
    pub wave_amplitude: f32,
}

/// The `lod` settings, as numbers.
#[derive(Clone, Copy, Debug)]
pub struct Settings {
    /// Thin the strands.
    pub auto: bool,
    /// log2 of the density multiplier.
    pub bias: f32,
    /// Strands kept per pixel of the hair's footprint.
    pub strands_per_pixel: f32,
    /// Hair spanning at least this fraction of the image height is drawn whole.
    pub screen_size: f32,
    /// Fade width, fraction of the kept fraction.
    pub fade: f32,
    /// Smallest kept fraction.
    pub min_fraction: f32,
    /// Longest drawn segment, pixels.
    pub segment_px: f32,
    /// Largest distance of a drawn chord from the strand it skips, pixels.
    pub chord_px: f32,
}

/// What a frame draws, and why.
#[derive(Clone, Copy, Debug)]
pub struct Decision {
    /// The strands' thinning.
    pub thinning: Thinning,
    /// Strands drawn (a prefix of the rank order).
    pub drawn: u32,
    /// Strand vertices between two drawn ribbon vertices.
    pub vertex_step: u32,
    /// Strands over a pixel of the hair's footprint at full detail.
    pub density: f32,
    /// The hair's bounds on screen, as a fraction of the image height.
    pub screen_size: f32,
    /// Pixels per strand segment at the hair's nearest depth.
    pub segment_px: f32,
}

/// Decide a frame's strand count and vertex step from how big the hair is on screen.
///
/// Two rules, the larger fraction wins (both times 2^bias, never below `min_fraction`):
/// - screen size: hair whose bounds (diameter 2R at depth d: 2 R f / d pixels, f the focal length in pixels) span at
///   least `screen_size` of the image height is drawn whole; smaller, the fraction falls as the square of the ratio, so
///   a close-up keeps every strand and a shot a quarter of that size keeps a sixteenth;
/// - density: N strands of mean length L over a footprint of radius R at depth d put n = N L d / (pi R^2 f) strands
///   over each pixel; n grows linearly with distance, and at least `strands_per_pixel` of them stay.
///
/// Vertices: a drawn segment spans at most `segment_px` pixels at the hair's nearest depth, and skips no more than the
/// strand's turn allows: a chord over k segments of s pixels turning by theta each strays about k^2 s theta / 8
/// pixels, kept under `chord_px`.
pub fn decide(s: &Settings, v: &View) -> Decision {
    let finite = |x: f32, or: f32| if x.is_finite() { x } else { or };
    let focal = finite(v.focal_px, 1.0).max(1e-9);
    let depth = finite(v.depth, 1.0).max(1e-9);
    let radius = finite(v.hair_radius, 1.0).max(1e-9);
    let length = finite(v.mean_length, 0.0).max(0.0);
    let density = v.strands as f32 * length * depth / (std::f32::consts::PI * radius * radius * focal);
    let density = finite(density, 0.0);
    let screen = finite(2.0 * radius * focal / depth / v.height_px.max(1.0), f32::MAX);
    let near = (depth - radius).max(depth * 1e-3);
    let segments = v.vertices.saturating_sub(1).max(1) as f32;
    let segment_px = finite(length * focal / near / segments, f32::MAX);
    if !s.auto {
        return Decision {
            thinning: Thinning::FULL,
            drawn: v.strands,
            vertex_step: 1,
            density,
            screen_size: screen,
            segment_px,
        };
    }
    let boost = 2f32.powf(s.bias.clamp(-16.0, 16.0));
    let by_density = s.strands_per_pixel * boost / density.max(1e-30);
    let by_screen = (screen / s.screen_size.max(1e-9)).powi(2) * boost;
    let fraction = by_density.max(by_screen).max(s.min_fraction).min(1.0);
    let fraction = if fraction.is_finite() { fraction } else { 1.0 };
    let thinning = Thinning::new(fraction, s.fade);
    let by_length = (s.segment_px / segment_px.max(1e-9)).floor();
    let wave_px = 2.0 * finite(v.wave_amplitude, 0.0).max(0.0) * focal / near;
    let wave = if wave_px > s.chord_px {
        finite(v.wave_turn, std::f32::consts::PI)
    } else {
        0.0
    };
    let theta = finite(v.turn, std::f32::consts::PI).max(wave).max(0.0);
    let by_turn = if theta > 0.0 {
        (8.0 * s.chord_px / (segment_px.max(1e-9) * theta)).sqrt().floor()
    } else {
        f32::MAX
    };
    let step = by_length.min(by_turn).clamp(1.0, segments.clamp(1.0, 8.0)) as u32;
    Decision {
        thinning,
        drawn: thinning.drawn(v.strands),
        vertex_step: step.max(1),
        density,
        screen_size: screen,
        segment_px,
    }
}

/// The guides' turn between two consecutive strand segments, radians: each guide's largest turn between control
/// segments, spread over the strand segments between two control points, at the 90th percentile of the guides (a kink
/// in a few guides does not hold every strand to every vertex).
pub fn guide_turn(points: &[glam::Vec3], control_points: u32, vertices: u32) -> f32 {
    let c = control_points.max(2) as usize;
    let mut turns: Vec<f32> = points
        .chunks_exact(c)
        .map(|g| {
            g.windows(3)
                .filter_map(|w| {
                    let (a, b) = ((w[1] - w[0]).normalize_or_zero(), (w[2] - w[1]).normalize_or_zero());
                    (a != glam::Vec3::ZERO && b != glam::Vec3::ZERO).then(|| a.dot(b).clamp(-1.0, 1.0).acos())
                })
                .fold(0.0f32, f32::max)
        })
        .collect();
    turns.sort_unstable_by(f32::total_cmp);
    let guide = turns.get(turns.len() * 9 / 10).copied().unwrap_or(0.0);
    let per_control = vertices.saturating_sub(1).max(1) as f32 / (c - 1) as f32;
    let t = guide / per_control.max(1.0);
    if t.is_finite() {
        t
    } else {
        std::f32::consts::PI
    }
}

/// A full turn of curl or frizz over its period, spread over the strand's segments: the turn between two consecutive
/// segments, radians (`frequency` in turns per strand; 0 when off).
pub fn wave_turn(frequency: f32, vertices: u32) -> f32 {
    let t = std::f32::consts::TAU * frequency.max(0.0) / vertices.saturating_sub(1).max(1) as f32;
    if t.is_finite() {
        t
    } else {
        std::f32::consts::PI
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_rank_order_holds_every_strand_once_and_guides_evenly() {
        for (guides, per_guide) in [(1u32, 1u32), (7, 1), (5, 9), (400, 64)] {
            let order = guide_order(guides, 3);
            let mut all = strands_in_rank_order(per_guide, &order);
            // Any prefix of whole rounds holds the same number of strands of every guide.
            let round = &all[..guides as usize];
            let mut g: Vec<u32> = round.iter().map(|s| s / per_guide).collect();
            g.sort_unstable();
            assert_eq!(g, (0..guides).collect::<Vec<_>>());
            all.sort_unstable();
            assert_eq!(all, (0..guides * per_guide).collect::<Vec<_>>());
        }
        assert_eq!(guide_order(100, 1), guide_order(100, 1), "deterministic");
        assert_ne!(guide_order(100, 1), guide_order(100, 2));
    }

    #[test]
    fn thinning_keeps_the_mean_weight_and_is_nested_and_continuous() {
        let n = 100_000u32;
        let mut last = Thinning::new(0.01, 0.25);
        for i in 1..=1000 {
            // Geometric steps of 0.46 %: a dolly's fraction changes by a ratio per frame.
            let f = 0.01 * 100f32.powf(i as f32 / 1000.0);
            let t = Thinning::new(f, 0.25);
            // The drawn strands carry the dropped ones: the mean exponent is 1.
            let sum: f64 = (0..t.drawn(n)).map(|s| t.exponent(rank(s, n)) as f64).sum();
            assert!(
                (sum / n as f64 - 1.0).abs() < 2e-3,
                "f {f}: mean exponent {}",
                sum / n as f64
            );
            // Nested: a larger fraction draws every strand a smaller one does, and weighs each no less.
            assert!(t.drawn(n) >= last.drawn(n));
            for s in (0..n).step_by(97) {
                let u = rank(s, n);
                assert!(t.weight(u) >= last.weight(u) - 1e-6);
                // Continuous: a small change of fraction changes every weight a little.
                let step = (t.exponent(u) - last.exponent(u)).abs();
                assert!(step < 0.05 * t.scale.max(last.scale), "f {f} rank {u}: {step}");
            }
            last = t;
        }
        assert_eq!(Thinning::new(1.0, 0.25), Thinning::FULL);
        assert_eq!(Thinning::new(f32::NAN, 0.25), Thinning::FULL);
        assert_eq!(Thinning::FULL.drawn(n), n);
    }

    #[test]
    fn carried_alpha_keeps_the_expected_transmittance() {
        for a in [0.0f32, 0.01, 0.3, 0.7, 0.999, 1.0] {
            for e in [0.0f32, 0.5, 1.0, 3.0, 40.0] {
                let c = carried_alpha(a, e);
                assert!((0.0..=1.0).contains(&c), "{a} {e} {c}");
            }
        }
        // Kept with probability f, carrying 1 / f: the mean transmittance over many draws is every strand's.
        let mut rng = Pcg32::new(7, 1);
        for (a, f) in [(0.02f32, 0.25f32), (0.05, 0.1), (0.1, 0.5)] {
            let n = 40;
            let every = (1.0 - a as f64).powi(n);
            let trials = 20_000;
            let mean: f64 = (0..trials)
                .map(|_| {
                    (0..n)
                        .filter(|_| rng.next_f32() < f)
                        .fold(1.0f64, |t, _| t * (1.0 - carried_alpha(a, 1.0 / f) as f64))
                })
                .sum::<f64>()
                / trials as f64;
            assert!((mean / every - 1.0).abs() < 0.02, "a {a} f {f}: {mean} against {every}");
        }
    }

    fn settings() -> Settings {
        Settings {
            auto: true,
            bias: 0.0,
            strands_per_pixel: 4.0,
            screen_size: 0.5,
            fade: 0.25,
            min_fraction: 0.001,
            segment_px: 2.0,
            chord_px: 0.25,
        }
    }

    #[test]
    fn far_hair_draws_fewer_strands_and_vertices_close_hair_all() {
        let view = |depth: f32| View {
            strands: 25_600,
            vertices: 20,
            mean_length: 0.45,
            hair_radius: 1.8,
            depth,
            focal_px: 1303.0,
            height_px: 1080.0,
            turn: 0.02,
            wave_turn: 0.0,
            wave_amplitude: 0.0,
        };
        let near = decide(&settings(), &view(4.2));
        assert_eq!(near.drawn, 25_600);
        assert_eq!(near.vertex_step, 1);
        let far = decide(&settings(), &view(33.6));
        assert!(far.drawn < 25_600 / 2, "{far:?}");
        let farther = decide(&settings(), &view(67.2));
        assert!(farther.drawn < far.drawn && farther.vertex_step >= far.vertex_step);
        let off = decide(
            &Settings {
                auto: false,
                ..settings()
            },
            &view(67.2),
        );
        assert_eq!((off.drawn, off.vertex_step), (25_600, 1));
        // Finite at the extremes of every input.
        for x in [0.0f32, 1e-30, 1e30, f32::NAN, f32::INFINITY] {
            for v in [
                View { depth: x, ..view(4.2) },
                View {
                    focal_px: x,
                    ..view(4.2)
                },
                View {
                    hair_radius: x,
                    ..view(4.2)
                },
                View {
                    mean_length: x,
                    ..view(4.2)
                },
                View { turn: x, ..view(4.2) },
                View {
                    wave_turn: x,
                    wave_amplitude: 1.0,
                    ..view(4.2)
                },
                View {
                    wave_amplitude: x,
                    wave_turn: 1.0,
                    ..view(4.2)
                },
            ] {
                let d = decide(&settings(), &v);
                assert!(
                    d.drawn >= 1 && d.drawn <= v.strands && d.vertex_step >= 1,
                    "{v:?} {d:?}"
                );
                assert!(d.thinning.scale.is_finite() && d.thinning.fraction > 0.0, "{v:?} {d:?}");
            }
        }
    }
}
