//! CPU twin of strand interpolation: guides + strand parameters in, every strand's vertex positions, tangents and per-strand attributes out.
//!
//! The GPU compute shader `shaders/interpolate.wgsl` evaluates the same formulas
//! (its loops are arranged to hash each noise cell and load each spline segment once
//! per strand, with the same results up to float rounding); keep the two in sync.
//! Strand `j` of guide `i` is a pure function of (guide `i`, `j`, parameters):
//!
//! 1. **Root frame.** `n` is the guide's root normal; `(t, b)` complete it to an
//!    orthonormal basis with the branchless construction of Duff et al. 2017.
//! 2. **Offset.** Strand 0 is the guide itself. Strand `j > 0` is offset by a point
//!    uniform in the disc of radius `spread` in the `(t, b)` plane:
//!    `r = spread * sqrt(u1)`, `phi = 2 pi u2`, `offset = r (cos phi t + sin phi b)`,
//!    with `u1, u2` from `strand_hash(seed, i, j, salt)`.
//! 3. **Catmull-Rom resampling** (thesis eq. 3.1-3.2) of the guide's `C` control
//!    points to `V` vertices: vertex `k` sits at spline parameter
//!    `x = k / (V - 1) * (C - 1)`, segment `s = min(floor(x), C - 2)`, `f = x - s`,
//!    `f(f) = (2f^3 - 3f^2 + 1) P_s + (f^3 - 2f^2 + f) T_s + (-2f^3 + 3f^2) P_{s+1} + (f^3 - f^2) T_{s+1}`
//!    with tangents `T_i = a (P_{i+1} - P_{i-1})`, tension `a = 0.5`. The curve is
//!    clamped to its end points by phantom points extended linearly,
//!    `P_{-1} = 2 P_0 - P_1` and `P_C = 2 P_{C-1} - P_{C-2}`: the thesis clamps the
//!    index instead (`P_{-1} = P_0`), which halves the end tangents and bunches
//!    vertices at root and tip; with phantom points a straight, evenly spaced guide
//!    resamples to evenly spaced vertices.
//! 4. **Noise** (curl), growing linearly from root to tip: at `u = k / (V - 1)`,
//!    `d(u) = amplitude * length * u * (noise_t(u * frequency) t + noise_b(u * frequency) b)`,
//!    where `noise_*` is 1D value noise: hashed lattice values in [-1, 1) at the
//!    integers, blended with smoothstep. Every strand (strand 0 too) gets its own noise.
//! 5. **Tangents** are the normalised central differences of the final positions
//!    (one-sided at the ends); a zero-length strand uses the root normal.
//! 6. **Per-strand attributes**: radius (the guide's own from an imported file's widths, else
//!    `strands.radius`; the shader tapers it to the tip) and a colour variation factor uniform in [-1, 1).
//!    Guides with a radius per control point (an imported file's widths along the curve) give every vertex its own,
//!    linear between the control points' ([`vertex_radius`]), drawn instead of the taper; guides with a colour or a
//!    roughness per control point give every vertex its own look ([`vertex_looks`]), the strand's draws composed with it.

use crate::groom::guides::GuideSet;
use crate::groom::rng::{strand_hash, unit_f32};
use crate::groom::schema::StrandMode;
use crate::groom::Groom;
use glam::Vec3;

/// Hash salts, one per random quantity. Mirrored in shaders/interpolate.wgsl.
pub mod salt {
    /// Disc radius sample.
    pub const OFFSET_R: u32 = 1;
    /// Disc angle sample.
    pub const OFFSET_PHI: u32 = 2;
    /// Noise lattice along t (lattice index added).
    pub const NOISE_T: u32 = 0x100;
    /// Noise lattice along b (lattice index added).
    pub const NOISE_B: u32 = 0x10000;
    /// Colour variation.
    pub const VARIATION: u32 = 3;
    /// Curl phase of a guide (strand 0 of the hash stream).
    pub const CURL_GUIDE: u32 = 4;
    /// Curl phase of a strand.
    pub const CURL_STRAND: u32 = 5;
    /// Frizz lattice along the frame's t (lattice index added).
    pub const FRIZZ_T: u32 = 0x0100_0000;
    /// Frizz lattice along the frame's b (lattice index added).
    pub const FRIZZ_B: u32 = 0x0200_0000;
}

/// The strand styling stages of interpolation (the groom's `clump`, `curl`, `frizz` sections).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StrandStyle {
    /// Pull onto the guide at the tip (0: off).
    pub clump_strength: f32,
    /// Exponent of the pull's profile along the strand.
    pub clump_shape: f32,
    /// Helix radius (0: off).
    pub curl_radius: f32,
    /// Helix turns root to tip.
    pub curl_frequency: f32,
    /// Fraction of the length over which the radius grows.
    pub curl_start: f32,
    /// Per-strand share of the phase (0: all strands of a guide in phase).
    pub curl_phase_variation: f32,
    /// Frizz at the tip, fraction of the guide length (0: off).
    pub frizz_amplitude: f32,
    /// Frizz noise cycles per strand.
    pub frizz_frequency: f32,
}

/// The parameters of interpolation (from the groom's `strands` and `guides` sections).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InterpolateParams {
    /// Strands per guide.
    pub strands_per_guide: u32,
    /// Vertices per strand.
    pub vertices: u32,
    /// Disc radius of the strand offsets.
    pub spread: f32,
    /// Tip noise as a fraction of strand length.
    pub noise_amplitude: f32,
    /// Noise cycles per strand.
    pub noise_frequency: f32,
    /// Strand root radius.
    pub radius: f32,
    /// Seed of the per-strand hashes.
    pub seed: u32,
    /// Clump, curl and frizz.
    pub style: StrandStyle,
    /// Clump (around one guide) or blend (the guide set's blend roots).
    pub mode: StrandMode,
    /// What each strand's look is drawn from.
    pub look: crate::twin::color::LookParams,
}

impl InterpolateParams {
    /// The parameters a groom asks for. `strands.per_guide = 0` (the curves are the strands) is one strand per guide
    /// that follows it exactly: no spread, no noise, the same code path as every other count.
    pub fn from_groom(groom: &Groom) -> Self {
        let as_is = groom.strands.per_guide == 0;
        InterpolateParams {
            strands_per_guide: groom.strands.drawn_per_guide(),
            vertices: groom.strands.vertices,
            spread: if as_is { 0.0 } else { groom.strands.spread },
            noise_amplitude: if as_is { 0.0 } else { groom.strands.noise_amplitude },
            noise_frequency: groom.strands.noise_frequency,
            radius: groom.strands.radius,
            seed: groom.guides.seed,
            mode: if as_is { StrandMode::Clump } else { groom.strands.mode },
            look: crate::twin::color::LookParams::from_groom(groom),
            style: if as_is {
                StrandStyle::default()
            } else {
                StrandStyle {
                    clump_strength: groom.clump.strength,
                    clump_shape: groom.clump.shape,
                    curl_radius: groom.curl.radius,
                    curl_frequency: groom.curl.frequency,
                    curl_start: groom.curl.start,
                    curl_phase_variation: groom.curl.phase_variation,
                    frizz_amplitude: groom.frizz.amplitude,
                    frizz_frequency: groom.frizz.frequency,
                }
            },
        }
    }
}

/// Interpolated strands, strand-major (`strand * vertices + k`), strand `i * per_guide + j`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Strands {
    /// Vertices per strand.
    pub vertices: u32,
    /// Vertex positions.
    pub positions: Vec<Vec3>,
    /// Unit vertex tangents, root to tip.
    pub tangents: Vec<Vec3>,
    /// Per-strand root radius.
    pub radius: Vec<f32>,
    /// The radius at every vertex (strand-major, as the positions), when the guides carry radii per control point (an
    /// imported file's widths along the curve); empty: the root radius tapers linearly to 0 at the tip.
    pub vertex_radius: Vec<f32>,
    /// Per-strand look at the root: colour, absorption, roughness multiplier (twin/color.rs `strand_look`).
    pub look: Vec<crate::twin::color::Look>,
    /// The look at every vertex (strand-major, as the positions), when the guides carry colour or roughness per control
    /// point (an imported file's along the curve; twin/color.rs `vertex_look`); empty: the per-strand look is drawn.
    pub vertex_look: Vec<crate::twin::color::Look>,
    /// Per-strand root UV (from the guide).
    pub root_uv: Vec<glam::Vec2>,
}

impl Strands {
    /// Number of strands.
    pub fn count(&self) -> usize {
        self.radius.len()
    }

    /// The radius the ribbon draws at vertex `k` of strand `s`: the file's there, else the root radius tapered.
    pub fn radius_at(&self, s: usize, k: usize) -> f32 {
        let v = self.vertices as usize;
        match self.vertex_radius.get(s * v + k) {
            Some(r) => *r,
            None => self.radius[s] * (1.0 - k as f32 / (v - 1).max(1) as f32),
        }
    }

    /// The look at vertex `k` of strand `s` before the root-to-tip change: its own there, else its strand's.
    pub fn look_at(&self, s: usize, k: usize) -> crate::twin::color::Look {
        let v = self.vertices as usize;
        match self.vertex_look.get(s * v + k) {
            Some(look) => *look,
            None => self.look[s],
        }
    }

    /// Positions of strand `s`.
    pub fn strand(&self, s: usize) -> &[Vec3] {
        let v = self.vertices as usize;
        &self.positions[s * v..(s + 1) * v]
    }
}

/// Orthonormal basis `(t, b)` completing unit `n` (Duff et al. 2017, branchless).
pub fn root_frame(n: Vec3) -> (Vec3, Vec3) {
    let sign = if n.z >= 0.0 { 1.0 } else { -1.0 };
    let a = -1.0 / (sign + n.z);
    let b = n.x * n.y * a;
    (
        Vec3::new(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x),
        Vec3::new(b, sign + n.y * n.y * a, -n.y),
    )
}

/// The Hermite segment of the clamped Catmull-Rom spline through `points` holding parameter `x`: its end points, their
/// tangents and the fraction `f` within it.
fn hermite_segment(points: &[Vec3], x: f32) -> (Vec3, Vec3, Vec3, Vec3, f32) {
    let last = points.len() - 1;
    let seg = (x.floor().max(0.0) as usize).min(last - 1);
    let at = |i: isize| {
        if i < 0 {
            2.0 * points[0] - points[1]
        } else if i > last as isize {
            2.0 * points[last] - points[last - 1]
        } else {
            points[i as usize]
        }
    };
    let i = seg as isize;
    (
        at(i),
        0.5 * (at(i + 1) - at(i - 1)),
        at(i + 1),
        0.5 * (at(i + 2) - at(i)),
        x - seg as f32,
    )
}

/// Evaluate the clamped Catmull-Rom spline through `points` at parameter `x` in [0, len - 1].
pub fn catmull_rom(points: &[Vec3], x: f32) -> Vec3 {
    let (p0, t0, p1, t1, f) = hermite_segment(points, x);
    let (f2, f3) = (f * f, f * f * f);
    p0 * (2.0 * f3 - 3.0 * f2 + 1.0) + t0 * (f3 - 2.0 * f2 + f) + p1 * (-2.0 * f3 + 3.0 * f2) + t1 * (f3 - f2)
}

/// The derivative (with respect to `x`) of [`catmull_rom`] at `x`.
pub fn catmull_rom_tangent(points: &[Vec3], x: f32) -> Vec3 {
    let (p0, t0, p1, t1, f) = hermite_segment(points, x);
    let f2 = f * f;
    p0 * (6.0 * f2 - 6.0 * f) + t0 * (3.0 * f2 - 4.0 * f + 1.0) + p1 * (-6.0 * f2 + 6.0 * f) + t1 * (3.0 * f2 - 2.0 * f)
}

/// Smoothstep of `x` clamped to [0, 1].
pub fn smoothstep(x: f32) -> f32 {
    let x = x.clamp(0.0, 1.0);
    x * x * (3.0 - 2.0 * x)
}

/// 1D value noise in [-1, 1): hashed lattice values blended with smoothstep.
pub fn value_noise(x: f32, seed: u32, guide: u32, strand: u32, salt: u32) -> f32 {
    let cell = x.floor();
    let f = x - cell;
    let c = cell as i32 as u32;
    let lattice = |k: u32| 2.0 * unit_f32(strand_hash(seed, guide, strand, salt.wrapping_add(k))) - 1.0;
    let (a, b) = (lattice(c), lattice(c.wrapping_add(1)));
    let w = f * f * (3.0 - 2.0 * f);
    a + (b - a) * w
}

/// Interpolate strand `strand` of guide `guide` into `positions` and `tangents` (each `vertices` long).
/// Returns the strand's colour variation factor.
pub fn interpolate_strand(
    guides: &GuideSet,
    guide: u32,
    strand: u32,
    p: &InterpolateParams,
    positions: &mut [Vec3],
    tangents: &mut [Vec3],
) -> f32 {
    let gi = guide as usize;
    let control = guides.guide(gi);
    let n = guides.normals[gi];
    let (t, b) = root_frame(n);
    let offset = if strand == 0 {
        Vec3::ZERO
    } else {
        let r = p.spread * unit_f32(strand_hash(p.seed, guide, strand, salt::OFFSET_R)).sqrt();
        let phi = std::f32::consts::TAU * unit_f32(strand_hash(p.seed, guide, strand, salt::OFFSET_PHI));
        t * (r * phi.cos()) + b * (r * phi.sin())
    };
    let v = p.vertices as usize;
    let span = (control.len() - 1) as f32;
    let amplitude = p.noise_amplitude * guides.lengths[gi];
    let st = &p.style;
    let phase = std::f32::consts::TAU
        * (unit_f32(strand_hash(p.seed, guide, 0, salt::CURL_GUIDE))
            + st.curl_phase_variation * unit_f32(strand_hash(p.seed, guide, strand, salt::CURL_STRAND)));
    let frizz = st.frizz_amplitude * guides.lengths[gi];
    // The frame the curl and frizz displace in: the root's (t, b), carried along the guide by projection onto the plane
    // normal to its tangent at each vertex (a discrete parallel transport).
    let mut frame_t = t;
    for (k, position) in positions.iter_mut().enumerate().take(v) {
        let u = k as f32 / (v - 1) as f32;
        let x = u * p.noise_frequency;
        let nt = value_noise(x, p.seed, guide, strand, salt::NOISE_T);
        let nb = value_noise(x, p.seed, guide, strand, salt::NOISE_B);
        let clump = 1.0 - st.clump_strength * u.powf(st.clump_shape);
        let pos = catmull_rom(control, u * span) + offset * clump;
        let along = catmull_rom_tangent(control, u * span);
        *position = displace(pos, along, n, u, phase, frizz, st, p.seed, guide, strand, &mut frame_t)
            + (t * nt + b * nb) * (amplitude * u);
    }
    finish_tangents(positions, tangents, n);
    2.0 * unit_f32(strand_hash(p.seed, guide, strand, salt::VARIATION)) - 1.0
}

/// Blend mode: strand `s` (for the hashes, as in clump mode: guide `s / per_guide`, index `s % per_guide` among its
/// strands) takes the shape of its blended guides, `root_s + sum_i w_i (G_i(u) - G_i(0))`, then noise, curl and frizz
/// in the frame of its own root normal. Returns the colour variation factor.
pub fn blend_strand(
    guides: &GuideSet,
    blend: &crate::groom::blend::BlendRoots,
    s: usize,
    p: &InterpolateParams,
    positions: &mut [Vec3],
    tangents: &mut [Vec3],
) -> f32 {
    let per_guide = (p.strands_per_guide as usize).max(1);
    let (guide, strand) = ((s / per_guide) as u32, (s % per_guide) as u32);
    let n = blend.normals[s];
    let (t, b) = root_frame(n);
    let v = p.vertices as usize;
    let span = (guides.control_points - 1) as f32;
    let (ids, weights) = (blend.guides[s], blend.weights[s]);
    let length: f32 = ids
        .iter()
        .zip(weights)
        .map(|(i, w)| guides.lengths[*i as usize] * w)
        .sum();
    let amplitude = p.noise_amplitude * length;
    let st = &p.style;
    let phase = std::f32::consts::TAU
        * (unit_f32(strand_hash(p.seed, guide, 0, salt::CURL_GUIDE))
            + st.curl_phase_variation * unit_f32(strand_hash(p.seed, guide, strand, salt::CURL_STRAND)));
    let frizz = st.frizz_amplitude * length;
    let mut frame_t = t;
    for (k, position) in positions.iter_mut().enumerate().take(v) {
        let u = k as f32 / (v - 1) as f32;
        let (mut shape, mut along) = (blend.roots[s], Vec3::ZERO);
        for (i, w) in ids.iter().zip(weights) {
            let control = guides.guide(*i as usize);
            shape += (catmull_rom(control, u * span) - control[0]) * w;
            along += catmull_rom_tangent(control, u * span) * w;
        }
        let x = u * p.noise_frequency;
        let noise = (t * value_noise(x, p.seed, guide, strand, salt::NOISE_T)
            + b * value_noise(x, p.seed, guide, strand, salt::NOISE_B))
            * (amplitude * u);
        *position = displace(
            shape,
            along,
            n,
            u,
            phase,
            frizz,
            st,
            p.seed,
            guide,
            strand,
            &mut frame_t,
        ) + noise;
    }
    finish_tangents(positions, tangents, n);
    2.0 * unit_f32(strand_hash(p.seed, guide, strand, salt::VARIATION)) - 1.0
}

/// Curl and frizz at parameter `u` of a strand whose path is at `pos` heading along `along` (unnormalised), in the frame
/// `frame_t` carried along it (updated here).
#[allow(clippy::too_many_arguments)] // one argument per input of its WGSL twin, `styled` in interpolate.wgsl
fn displace(
    pos: Vec3,
    along: Vec3,
    n: Vec3,
    u: f32,
    phase: f32,
    frizz: f32,
    st: &StrandStyle,
    seed: u32,
    guide: u32,
    strand: u32,
    frame_t: &mut Vec3,
) -> Vec3 {
    if st.curl_radius <= 0.0 && frizz <= 0.0 {
        return pos;
    }
    let along = if along.length_squared() > 1e-20 {
        along.normalize()
    } else {
        n
    };
    let projected = *frame_t - along * frame_t.dot(along);
    if projected.length_squared() > 1e-12 {
        *frame_t = projected.normalize();
    }
    let frame_b = along.cross(*frame_t);
    let mut pos = pos;
    if st.curl_radius > 0.0 {
        let ramp = if st.curl_start > 0.0 {
            smoothstep(u / st.curl_start)
        } else {
            1.0
        };
        let angle = std::f32::consts::TAU * st.curl_frequency * u + phase;
        pos += (*frame_t * angle.cos() + frame_b * angle.sin()) * (st.curl_radius * ramp);
    }
    if frizz > 0.0 {
        let y = u * st.frizz_frequency;
        pos += (*frame_t * value_noise(y, seed, guide, strand, salt::FRIZZ_T)
            + frame_b * value_noise(y, seed, guide, strand, salt::FRIZZ_B))
            * (frizz * u * u);
    }
    pos
}

/// Unit central differences of the final positions (one-sided at the ends); the root normal for a zero difference.
fn finish_tangents(positions: &[Vec3], tangents: &mut [Vec3], n: Vec3) {
    let v = positions.len();
    for (k, tangent) in tangents.iter_mut().enumerate().take(v) {
        let (lo, hi) = (k.saturating_sub(1), (k + 1).min(v - 1));
        let d = positions[hi] - positions[lo];
        *tangent = if d.length_squared() > 0.0 { d.normalize() } else { n };
    }
}

/// Guide `g`'s radius at each of `out.len()` vertices: linear between its control points' radii (`point_radius`), at the
/// vertices' spline parameters. Mirror of write_radii in shaders/interpolate.wgsl.
pub fn vertex_radius(guides: &GuideSet, g: usize, out: &mut [f32]) {
    let c = guides.control_points as usize;
    let radii = &guides.point_radius[g * c..(g + 1) * c];
    let (v, span) = (out.len(), (c - 1) as f32);
    for (k, r) in out.iter_mut().enumerate() {
        let sx = k as f32 / (v - 1) as f32 * span;
        let seg = (sx.floor().max(0.0) as usize).min(c - 2);
        let f = sx - seg as f32;
        *r = (radii[seg] + (radii[seg + 1] - radii[seg]) * f).max(0.0);
    }
}

/// Values at guide `g`'s control points (`values`, guide-major) at `out.len()` vertices' spline parameters, linear between
/// them (as [`vertex_radius`] takes radii).
fn along_guide<T: Copy>(values: &[T], c: usize, g: usize, v: usize, lerp: impl Fn(T, T, f32) -> T) -> Vec<T> {
    let (values, span) = (&values[g * c..(g + 1) * c], (c - 1) as f32);
    (0..v)
        .map(|k| {
            let sx = k as f32 / (v - 1) as f32 * span;
            let seg = (sx.floor().max(0.0) as usize).min(c - 2);
            lerp(values[seg], values[seg + 1], sx - seg as f32)
        })
        .collect()
}

/// Guide `g`'s look at each of `v` vertices of one strand of draws `d`: the colour and roughness per control point (each
/// linear between the control points, like the radii), the guide's own colour or the groom's where the file has none.
/// Mirror of write_looks in shaders/interpolate.wgsl.
pub fn vertex_looks(
    guides: &GuideSet,
    g: usize,
    v: usize,
    look: &crate::twin::color::LookParams,
    d: &crate::twin::color::LookDraws,
) -> Vec<crate::twin::color::Look> {
    let c = guides.control_points as usize;
    let colors = (!guides.point_color.is_empty()).then(|| along_guide(&guides.point_color, c, g, v, Vec3::lerp));
    let roughness = (!guides.point_roughness.is_empty())
        .then(|| along_guide(&guides.point_roughness, c, g, v, |a, b, t| a + (b - a) * t));
    (0..v)
        .map(|k| {
            crate::twin::color::vertex_look(
                look,
                d,
                colors.as_ref().map(|c| c[k]),
                guides.color.get(g).copied(),
                roughness.as_ref().map_or(1.0, |r| r[k]),
            )
        })
        .collect()
}

/// Interpolate every strand of every guide.
pub fn interpolate(guides: &GuideSet, p: &InterpolateParams) -> Strands {
    let v = p.vertices as usize;
    let count = guides.count() * p.strands_per_guide as usize;
    let per_vertex_look = !(guides.point_color.is_empty() && guides.point_roughness.is_empty());
    let mut out = Strands {
        vertices: p.vertices,
        positions: vec![Vec3::ZERO; count * v],
        tangents: vec![Vec3::ZERO; count * v],
        radius: (0..count)
            .map(|s| match (&guides.blend, p.mode) {
                // A blended strand takes its nearest guide's radius.
                (Some(blend), StrandMode::Blend) => guides.radius_of(blend.guides[s][0] as usize, p.radius),
                _ => guides.radius_of(s / (p.strands_per_guide as usize).max(1), p.radius),
            })
            .collect(),
        vertex_radius: if guides.point_radius.is_empty() {
            vec![]
        } else {
            vec![0.0; count * v]
        },
        look: Vec::with_capacity(count),
        vertex_look: Vec::with_capacity(if per_vertex_look { count * v } else { 0 }),
        root_uv: Vec::with_capacity(count),
    };
    for g in 0..guides.count() {
        for j in 0..p.strands_per_guide {
            let s = g * p.strands_per_guide as usize + j as usize;
            let range = s * v..(s + 1) * v;
            let (positions, tangents) = (&mut out.positions[range.clone()], &mut out.tangents[range]);
            // A blended strand takes its nearest guide's colour, roughness and radii.
            let (variation, own) = match (&guides.blend, p.mode) {
                (Some(blend), StrandMode::Blend) => (
                    blend_strand(guides, blend, s, p, positions, tangents),
                    blend.guides[s][0] as usize,
                ),
                _ => (interpolate_strand(guides, g as u32, j, p, positions, tangents), g),
            };
            let draws = crate::twin::color::look_draws(&p.look, p.seed, g as u32, j, variation);
            let mut strand_look = crate::twin::color::drawn_look(&p.look, &draws, guides.color.get(own).copied());
            // The guide's own roughness multiplier (an imported file's groom_roughness), after the look's variation.
            strand_look.roughness *= guides.roughness_of(own);
            out.look.push(strand_look);
            if per_vertex_look {
                out.vertex_look.extend(vertex_looks(guides, own, v, &p.look, &draws));
            }
            out.root_uv.push(match (&guides.blend, p.mode) {
                (Some(blend), StrandMode::Blend) => blend.uvs[s],
                _ => guides.uvs[g],
            });
            if !out.vertex_radius.is_empty() {
                vertex_radius(guides, own, &mut out.vertex_radius[s * v..(s + 1) * v]);
            }
        }
    }
    out
}
