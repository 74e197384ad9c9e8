//! Strand colour: the groom's colour, shading and variation sections (and a guide's own colour) in; each strand's look
//! (linear colour, the physical model's absorption, a roughness multiplier) and its change from root to tip out.
//! Mirrored in shaders/interpolate.wgsl (`strand_attr`) and shaders/shading/hair.wgsl (`look_at`).

use crate::groom::rng::{strand_hash, unit_f32};
use crate::groom::schema::{Absorption, Groom};
use crate::twin::shading::physical;
use glam::Vec3;

pub use crate::groom::color::{linear_to_srgb, srgb_to_linear};

/// Brightness change per unit of `strands.color_variation` at variation factor +-1.
pub const VARIATION_SCALE: f32 = 0.1;

/// Hash salts of the look (shaders/interpolate.wgsl; the brightness variation keeps interpolation's `salt::VARIATION`).
pub mod salt {
    /// Random melanin.
    pub const MELANIN: u32 = 6;
    /// Random roughness.
    pub const ROUGHNESS: u32 = 7;
    /// Grey strands.
    pub const GREY: u32 = 8;
}

/// The linear colour of one strand: base colour scaled by `1 + 0.1 * color_variation * factor`, never negative.
pub fn strand_color(base_srgb: [f32; 3], color_variation: f32, factor: f32) -> Vec3 {
    let base = Vec3::from(base_srgb.map(srgb_to_linear));
    base * (1.0 + VARIATION_SCALE * color_variation * factor).max(0.0)
}

/// The physical model's absorption of the groom's hair colour, from its absorption source.
pub fn groom_sigma_a(g: &Groom) -> Vec3 {
    match g.shading.absorption {
        Absorption::Color => physical::sigma_a_from_color(strand_color(g.strands.color, 0.0, 0.0), g.shading.beta_n),
        Absorption::Melanin => physical::sigma_a_from_melanin(g.shading.eumelanin, g.shading.pheomelanin),
    }
}

/// What every strand's look is drawn from (`InterpolateUniforms`' look fields).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LookParams {
    /// The hair's linear colour.
    pub base_color: Vec3,
    /// `strands.color_variation`.
    pub color_variation: f32,
    /// Absorption of the hair colour.
    pub sigma_a: Vec3,
    /// `variation.melanin`.
    pub melanin: f32,
    /// Linear colour of grey strands.
    pub grey_color: Vec3,
    /// `variation.grey_fraction`.
    pub grey_fraction: f32,
    /// Absorption of grey strands.
    pub grey_sigma_a: Vec3,
    /// `variation.roughness`.
    pub roughness: f32,
    /// `shading.beta_n`: a guide's own colour becomes absorption with it.
    pub beta_n: f32,
}

impl LookParams {
    /// The look a groom asks for.
    pub fn from_groom(g: &Groom) -> Self {
        let grey = strand_color(g.variation.grey_color, 0.0, 0.0);
        LookParams {
            base_color: strand_color(g.strands.color, 0.0, 0.0),
            color_variation: g.strands.color_variation,
            sigma_a: groom_sigma_a(g),
            melanin: g.variation.melanin,
            grey_color: grey,
            grey_fraction: g.variation.grey_fraction,
            grey_sigma_a: physical::sigma_a_from_color(grey, g.shading.beta_n),
            roughness: g.variation.roughness,
            beta_n: g.shading.beta_n,
        }
    }
}

/// One strand's look at its root.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Look {
    /// Linear colour (Kajiya-Kay, seed Marschner; the physical model's ambient-free shading ignores it).
    pub color: Vec3,
    /// The physical model's absorption.
    pub sigma_a: Vec3,
    /// Multiplier of the model's roughness.
    pub roughness: f32,
}

/// The random draws of one strand's look (hashes of its indices, salts [`salt`]): its brightness variation factor, its
/// melanin factor m, whether it is grey and its roughness factor. Every vertex of a strand with a look along it shares
/// them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LookDraws {
    /// Interpolation's colour variation factor in [-1, 1).
    pub variation: f32,
    /// m = 1 + 2 (u - 0.5) x melanin, floored at 0.
    pub melanin: f32,
    /// The strand is one of the grey ones.
    pub grey: bool,
    /// 1 + 2 (u - 0.5) x roughness, floored at 0.
    pub roughness: f32,
}

/// Strand `strand` of guide `guide`'s draws; `variation` is interpolation's factor.
pub fn look_draws(p: &LookParams, seed: u32, guide: u32, strand: u32, variation: f32) -> LookDraws {
    let u = |salt: u32| unit_f32(strand_hash(seed, guide, strand, salt));
    LookDraws {
        variation,
        melanin: (1.0 + 2.0 * (u(salt::MELANIN) - 0.5) * p.melanin).max(0.0),
        grey: u(salt::GREY) < p.grey_fraction,
        roughness: (1.0 + 2.0 * (u(salt::ROUGHNESS) - 0.5) * p.roughness).max(0.0),
    }
}

/// The look drawn `d` gives a base colour (`own`: a guide's or a point's own linear colour; None: the groom's): the
/// colour with its brightness variation, then random melanin (absorption x m, colour^sqrt(m)), grey strands and random
/// roughness.
pub fn drawn_look(p: &LookParams, d: &LookDraws, own: Option<Vec3>) -> Look {
    let (base, mut sigma_a) = match own {
        Some(c) => (c.max(Vec3::ZERO), physical::sigma_a_from_color(c, p.beta_n)),
        None => (p.base_color, p.sigma_a),
    };
    let mut color = base * (1.0 + VARIATION_SCALE * p.color_variation * d.variation).max(0.0);
    sigma_a *= d.melanin;
    // Floored so that a black strand at m = 0 is pow(tiny, 0) = 1 in WGSL too (pow(0, 0) is undefined there).
    color = color.max(Vec3::splat(1e-8)).powf(d.melanin.sqrt());
    if d.grey {
        color = p.grey_color;
        sigma_a = p.grey_sigma_a;
    }
    Look {
        color,
        sigma_a,
        roughness: d.roughness,
    }
}

/// Strand `strand` of guide `guide` (the hash stream's indices), `guide_color` the guide's own linear colour if it has
/// one: [`drawn_look`] of its [`look_draws`].
pub fn strand_look(
    p: &LookParams,
    seed: u32,
    guide: u32,
    strand: u32,
    guide_color: Option<Vec3>,
    variation: f32,
) -> Look {
    drawn_look(p, &look_draws(p, seed, guide, strand, variation), guide_color)
}

/// A strand's look at one vertex where its guide carries a look along it: `point_color` the guide's colour there (None:
/// the guide's own or the groom's, `fallback`), `point_roughness` its roughness multiplier there. The strand's draws
/// compose with it as with a guide's own colour.
pub fn vertex_look(
    p: &LookParams,
    d: &LookDraws,
    point_color: Option<Vec3>,
    fallback: Option<Vec3>,
    point_roughness: f32,
) -> Look {
    let mut look = drawn_look(p, d, point_color.or(fallback));
    look.roughness *= point_roughness;
    look
}

/// The root-to-tip colour change (`FrameUniforms`' tip fields).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Tip {
    /// How far the look moves to the tip's at the tip (0: off).
    pub blend: f32,
    /// Where the change begins, fraction of the length.
    pub start: f32,
    /// Linear colour at the tip.
    pub color: Vec3,
    /// Absorption at the tip.
    pub sigma_a: Vec3,
}

impl Tip {
    /// The change a groom asks for.
    pub fn from_groom(g: &Groom) -> Self {
        let color = strand_color(g.variation.tip_color, 0.0, 0.0);
        Tip {
            blend: g.variation.tip_blend,
            start: g.variation.tip_start,
            color,
            sigma_a: physical::sigma_a_from_color(color, g.shading.beta_n),
        }
    }

    /// The weight of the tip's look at `u` along the strand (0 root, 1 tip): blend x smoothstep(start, 1, u).
    pub fn weight(&self, u: f32) -> f32 {
        let span = (1.0 - self.start).max(1e-6);
        let x = ((u - self.start) / span).clamp(0.0, 1.0);
        self.blend * x * x * (3.0 - 2.0 * x)
    }

    /// A strand's look at `u` along it: colour and absorption blended toward the tip's.
    pub fn look_at(&self, look: &Look, u: f32) -> Look {
        let w = self.weight(u);
        Look {
            color: look.color.lerp(self.color, w),
            sigma_a: look.sigma_a.lerp(self.sigma_a, w),
            roughness: look.roughness,
        }
    }
}
