//! Hair shading models, CPU twins of `shaders/shading/*.wgsl`: in, a strand tangent, unit directions to the light and to the viewer, the offset `h` across the fibre, a base colour, the light's colour times intensity and a model's parameters; out, linear RGB radiance.
//!
//! Three models, a ladder from cheap to physical:
//!
//! | module | model | source |
//! |---|---|---|
//! | [`kajiya_kay`] | Kajiya-Kay diffuse + specular cone | thesis eq. 2.3-2.4 |
//! | [`seed_marschner`] | the seed's simplified Marschner (R, TRT, TT as `cos^beta` lobes) | thesis eq. 3.3-3.9, Algorithm 4 |
//! | [`physical`] | d'Eon et al. 2011 `M_p`, Chiang et al. 2016 `N_p`, Fresnel `A_p` | pbrt-v4 `HairBxDF` |
//!
//! Every function here has a WGSL twin with the same math in the same order. The WGSL
//! name is the Rust path below `reference::shading` with `::` written `_`
//! (`physical::eval_bsdf` is `physical_eval_bsdf`); the helpers in this file carry the
//! prefix `shading_` (`safe_pow` is `shading_safe_pow`). The WGSL files concatenate as
//! `common.wgsl` first, then any of `kajiya_kay.wgsl`, `seed_marschner.wgsl`,
//! `physical.wgsl`.
//!
//! All models are finite and non-negative for any finite input: dot products are
//! clamped to `[-1, 1]` before `asin`/`sqrt`, `pow` bases are clamped to `>= 0`, and
//! exponents of 0 give 1 (including `0^0`). Directions are expected to be unit length;
//! non-unit input stays finite but is not meaningful.

pub mod dual;
pub mod kajiya_kay;
pub mod physical;
pub mod quadrature;
pub mod seed_marschner;

use glam::Vec3;

pub use kajiya_kay::KajiyaKayParams;
pub use physical::PhysicalParams;
pub use seed_marschner::SeedMarschnerParams;

/// `pi` as an `f32` (WGSL: `SHADING_PI`).
pub const PI: f32 = std::f32::consts::PI;
/// `2 pi` as an `f32` (WGSL: `SHADING_TWO_PI`).
pub const TWO_PI: f32 = std::f32::consts::TAU;
/// Degrees to radians, `pi / 180` rounded once to `f32` (WGSL: `SHADING_DEG_TO_RAD`).
pub const DEG_TO_RAD: f32 = 0.017_453_292;

/// What one shading evaluation sees of the scene at a strand sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShadingInputs {
    /// Unit strand tangent, root to tip.
    pub tangent: Vec3,
    /// Unit direction from the shaded point to the light.
    pub to_light: Vec3,
    /// Unit direction from the shaded point to the viewer.
    pub to_viewer: Vec3,
    /// Offset across the fibre width in `[-1, 1]` (0 = fibre axis); only the
    /// [`physical`] model uses it.
    pub h: f32,
    /// Base colour of the strand, linear RGB in `[0, 1]`.
    pub color: Vec3,
    /// Light colour times intensity (linear RGB) arriving at the point.
    pub light: Vec3,
}

/// A shading model together with its parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ShadingModel {
    /// Kajiya-Kay (thesis eq. 2.3-2.4).
    KajiyaKay(KajiyaKayParams),
    /// The seed's simplified Marschner (thesis eq. 3.3-3.9, Algorithm 4).
    SeedMarschner(SeedMarschnerParams),
    /// pbrt-v4's physically based hair fibre model.
    Physical(PhysicalParams),
}

impl ShadingModel {
    /// Radiance (linear RGB) leaving the strand towards the viewer.
    pub fn shade(&self, i: &ShadingInputs) -> Vec3 {
        match self {
            ShadingModel::KajiyaKay(p) => kajiya_kay::shade(i.tangent, i.to_light, i.to_viewer, i.color, i.light, p),
            ShadingModel::SeedMarschner(p) => {
                seed_marschner::shade(i.tangent, i.to_light, i.to_viewer, i.color, i.light, p)
            }
            ShadingModel::Physical(p) => physical::shade(i.tangent, i.to_light, i.to_viewer, i.h, i.light, p),
        }
    }
}

/// `sqrt(max(x, 0))` (WGSL: `shading_safe_sqrt`).
pub fn safe_sqrt(x: f32) -> f32 {
    x.max(0.0).sqrt()
}

/// `asin(clamp(x, -1, 1))` (WGSL: `shading_safe_asin`).
pub fn safe_asin(x: f32) -> f32 {
    x.clamp(-1.0, 1.0).asin()
}

/// A cosine clamped to `[-1, 1]` (WGSL: `shading_clamp_cos`).
pub fn clamp_cos(x: f32) -> f32 {
    x.clamp(-1.0, 1.0)
}

/// `x^e` for a base clamped to `>= 0`: an exponent `<= 0` gives 1 (so `0^0 = 1`, as
/// Rust's `powf`; WGSL's `pow` is undefined there), a base `<= 0` gives 0 (GLSL/WGSL
/// `pow` is undefined for negative bases) (WGSL: `shading_safe_pow`).
pub fn safe_pow(x: f32, e: f32) -> f32 {
    if e <= 0.0 {
        return 1.0;
    }
    if x <= 0.0 {
        return 0.0;
    }
    x.powf(e)
}

/// A unit vector perpendicular to the unit vector `n`, continuous except where
/// `n.z` changes sign (Duff et al. 2017, "Building an Orthonormal Basis, Revisited")
/// (WGSL: `shading_perpendicular`).
pub fn perpendicular(n: Vec3) -> Vec3 {
    let sign = if n.z >= 0.0 { 1.0 } else { -1.0 };
    let a = -1.0 / (sign + n.z);
    let b = n.x * n.y * a;
    Vec3::new(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x)
}

#[cfg(test)]
pub(crate) mod test_support {
    //! Deterministic random numbers and direction sets shared by the shading tests.
    use glam::Vec3;

    /// The baker's PCG32 (`groom::rng`, O'Neill 2014, the generator pbrt uses), with the draws the tests need.
    pub struct Pcg32(crate::groom::rng::Pcg32);

    impl Pcg32 {
        /// A generator on stream `seq` starting from `seed`.
        pub fn new(seed: u64, seq: u64) -> Self {
            Pcg32(crate::groom::rng::Pcg32::new(seed, seq))
        }

        /// Uniform in `[0, 1)`.
        pub fn uniform(&mut self) -> f32 {
            self.0.next_f32()
        }

        /// Uniform in `[lo, hi]`.
        pub fn range(&mut self, lo: f32, hi: f32) -> f32 {
            lo + (hi - lo) * self.uniform()
        }

        /// A uniformly distributed unit vector.
        pub fn unit(&mut self) -> Vec3 {
            uniform_sphere(self.uniform(), self.uniform())
        }
    }

    /// A uniformly distributed unit vector, as a proptest strategy.
    pub fn unit() -> impl proptest::strategy::Strategy<Value = Vec3> {
        use proptest::strategy::Strategy;
        (0f32..1.0, 0f32..1.0).prop_map(|(a, b)| uniform_sphere(a, b))
    }

    /// pbrt's `SampleUniformSphere`.
    pub fn uniform_sphere(u0: f32, u1: f32) -> Vec3 {
        let z = 1.0 - 2.0 * u0;
        let r = (1.0 - z * z).max(0.0).sqrt();
        let phi = 2.0 * std::f32::consts::PI * u1;
        Vec3::new(r * phi.cos(), r * phi.sin(), z)
    }

    /// The radical inverse of `i` in base `base` (van der Corput / Halton component).
    pub fn radical_inverse(base: u32, mut i: u64) -> f32 {
        let inv_base = 1.0 / base as f64;
        let mut inv = inv_base;
        let mut reversed = 0.0f64;
        while i > 0 {
            let digit = i % base as u64;
            reversed += digit as f64 * inv;
            i /= base as u64;
            inv *= inv_base;
        }
        (reversed as f32).min(1.0 - f32::EPSILON / 2.0)
    }

    /// Directions that break naive shading code: axes, their negatives, near-axes.
    pub fn special_units() -> Vec<Vec3> {
        let mut v = vec![
            Vec3::X,
            Vec3::Y,
            Vec3::Z,
            -Vec3::X,
            -Vec3::Y,
            -Vec3::Z,
            Vec3::new(1.0, 1.0, 0.0).normalize(),
            Vec3::new(1.0, 1e-7, 0.0).normalize(),
            Vec3::new(0.0, 1.0, 1e-6).normalize(),
            Vec3::new(1.0, 1.0, 1.0).normalize(),
            Vec3::new(-0.3, 0.8, -0.52).normalize(),
        ];
        // Slightly over-long "unit" vectors, as interpolated tangents produce.
        v.push(Vec3::new(1.000_000_2, 0.0, 0.0));
        v.push(Vec3::new(0.0, -1.000_000_2, 0.0));
        v
    }

    /// `(t, l, v)` triples covering the degenerate configurations: T parallel and
    /// anti-parallel to L and to V, L == V, L == -V, all three parallel, plus
    /// pairs of special directions.
    pub fn degenerate_triples(rng: &mut Pcg32) -> Vec<(Vec3, Vec3, Vec3)> {
        let specials = special_units();
        let mut out = Vec::new();
        for &t in &specials {
            let r = rng.unit();
            out.push((t, t, r)); // T parallel to L
            out.push((t, -t, r)); // T anti-parallel to L
            out.push((t, r, t)); // T parallel to V
            out.push((t, r, -t)); // T anti-parallel to V
            out.push((t, r, r)); // L == V
            out.push((t, r, -r)); // L == -V
            out.push((t, t, t)); // all parallel
            out.push((t, t, -t));
            for &u in &specials {
                out.push((t, u, u));
                out.push((t, u, -u));
                out.push((u, t, rng.unit()));
            }
        }
        out
    }

    /// Asserts every channel is finite and `>= 0`.
    #[track_caller]
    pub fn assert_finite_non_negative(c: Vec3, what: &dyn std::fmt::Debug) {
        assert!(
            c.is_finite() && c.min_element() >= 0.0,
            "non-finite or negative radiance {c:?} for {what:?}"
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const COMMON: &str = include_str!("../../../shaders/shading/common.wgsl");
    const KAJIYA_KAY: &str = include_str!("../../../shaders/shading/kajiya_kay.wgsl");
    const SEED_MARSCHNER: &str = include_str!("../../../shaders/shading/seed_marschner.wgsl");
    const PHYSICAL: &str = include_str!("../../../shaders/shading/physical.wgsl");

    /// A compute entry point that calls every public WGSL function once.
    const CALL_ALL: &str = r#"
@group(0) @binding(0) var<storage, read_write> out_rgb: array<vec4<f32>>;

@compute @workgroup_size(1)
fn main() {
    let t = vec3<f32>(0.0, 1.0, 0.0);
    let l = normalize(vec3<f32>(1.0, 1.0, 0.0));
    let v = vec3<f32>(0.0, 0.0, 1.0);
    let color = vec3<f32>(0.5, 0.4, 0.3);
    let light = vec3<f32>(1.5);
    let kk = KajiyaKayParams(0.5, 0.5, 0.2, 7.0);
    let sm = SeedMarschnerParams(0.5, 0.5, 0.2, 5.0, 8.0);
    let sigma_a = physical_sigma_a_from_color(color, 0.3)
        + physical_sigma_a_from_melanin(1.3, 0.2);
    let ph = PhysicalParams(0.3, 0.3, 2.0, 1.55, sigma_a, 0.0);
    let wo = normalize(vec3<f32>(0.2, 0.1, 0.9));
    let wi = normalize(vec3<f32>(-0.3, 0.5, 0.4));
    out_rgb[0] = vec4<f32>(kajiya_kay_shade(t, l, v, color, light, kk), 1.0);
    out_rgb[1] = vec4<f32>(seed_marschner_shade(t, l, v, color, light, sm), 1.0);
    out_rgb[2] = vec4<f32>(physical_shade(t, l, v, -1.0, light, ph), 1.0);
    out_rgb[3] = vec4<f32>(physical_eval_bsdf(ph, wo, wi, 0.25), 1.0);
    out_rgb[4] = vec4<f32>(physical_eval_bsdf_projected(ph, wo, wi, 1.0), 1.0);
}
"#;

    fn validate(source: &str) -> naga::Module {
        let module = match naga::front::wgsl::parse_str(source) {
            Ok(m) => m,
            Err(e) => panic!("WGSL parse error:\n{}", e.emit_to_string(source)),
        };
        let mut validator = naga::valid::Validator::new(
            naga::valid::ValidationFlags::all(),
            naga::valid::Capabilities::default(),
        );
        if let Err(e) = validator.validate(&module) {
            panic!("WGSL validation error:\n{}", e.emit_to_string(source));
        }
        module
    }

    #[test]
    fn each_wgsl_model_validates_after_common() {
        for model in [KAJIYA_KAY, SEED_MARSCHNER, PHYSICAL] {
            validate(&format!("{COMMON}\n{model}"));
        }
    }

    #[test]
    fn all_wgsl_models_validate_together_and_are_callable() {
        validate(&format!(
            "{COMMON}\n{KAJIYA_KAY}\n{SEED_MARSCHNER}\n{PHYSICAL}\n{CALL_ALL}"
        ));
    }

    #[test]
    fn every_wgsl_file_starts_with_a_comment_line() {
        for src in [COMMON, KAJIYA_KAY, SEED_MARSCHNER, PHYSICAL] {
            assert!(src.starts_with("// "), "{}", &src[..40]);
        }
    }

    /// The WGSL param structs have the Rust structs' size and field offsets, so the
    /// `#[repr(C)]` Rust values can be uploaded as they are.
    #[test]
    fn wgsl_param_structs_match_rust_layout() {
        let module = validate(&format!(
            "{COMMON}\n{KAJIYA_KAY}\n{SEED_MARSCHNER}\n{PHYSICAL}\n{CALL_ALL}"
        ));
        let layout = |name: &str| -> (u32, Vec<(String, u32)>) {
            let ty = module
                .types
                .iter()
                .find(|(_, t)| t.name.as_deref() == Some(name))
                .unwrap_or_else(|| panic!("struct {name} not in WGSL"))
                .1;
            match &ty.inner {
                naga::TypeInner::Struct { members, span } => (
                    *span,
                    members.iter().map(|m| (m.name.clone().unwrap(), m.offset)).collect(),
                ),
                other => panic!("{name} is not a struct: {other:?}"),
            }
        };
        use std::mem::{offset_of, size_of};
        let (span, fields) = layout("KajiyaKayParams");
        assert_eq!(span as usize, size_of::<KajiyaKayParams>());
        let rust = [
            ("ka", offset_of!(KajiyaKayParams, ka)),
            ("kd", offset_of!(KajiyaKayParams, kd)),
            ("ks", offset_of!(KajiyaKayParams, ks)),
            ("p", offset_of!(KajiyaKayParams, p)),
        ];
        assert_eq!(fields, rust.map(|(n, o)| (n.to_string(), o as u32)).to_vec());

        let (span, fields) = layout("SeedMarschnerParams");
        assert_eq!(span as usize, size_of::<SeedMarschnerParams>());
        let rust = [
            ("ka", offset_of!(SeedMarschnerParams, ka)),
            ("kd", offset_of!(SeedMarschnerParams, kd)),
            ("ks", offset_of!(SeedMarschnerParams, ks)),
            ("alpha_r_deg", offset_of!(SeedMarschnerParams, alpha_r_deg)),
            ("beta_r_deg", offset_of!(SeedMarschnerParams, beta_r_deg)),
        ];
        assert_eq!(fields, rust.map(|(n, o)| (n.to_string(), o as u32)).to_vec());

        let (span, fields) = layout("PhysicalParams");
        assert_eq!(span as usize, size_of::<PhysicalParams>());
        let rust = [
            ("beta_m", offset_of!(PhysicalParams, beta_m)),
            ("beta_n", offset_of!(PhysicalParams, beta_n)),
            ("alpha_deg", offset_of!(PhysicalParams, alpha_deg)),
            ("eta", offset_of!(PhysicalParams, eta)),
            ("sigma_a", offset_of!(PhysicalParams, sigma_a)),
            ("_pad", offset_of!(PhysicalParams, _pad)),
        ];
        assert_eq!(fields, rust.map(|(n, o)| (n.to_string(), o as u32)).to_vec());
    }

    /// `const NAME: f32 = literal;` of a WGSL source, parsed as Rust parses `f32`s.
    fn wgsl_f32_const(source: &str, name: &str) -> f32 {
        let prefix = format!("const {name}: f32 = ");
        let line = source
            .lines()
            .find(|l| l.starts_with(&prefix))
            .unwrap_or_else(|| panic!("no {name} in WGSL"));
        line[prefix.len()..].trim_end_matches(';').parse().unwrap()
    }

    /// The WGSL constants round to the same `f32`s as the Rust ones.
    #[test]
    fn wgsl_constants_equal_rust_constants() {
        assert_eq!(wgsl_f32_const(COMMON, "SHADING_PI"), PI);
        assert_eq!(wgsl_f32_const(COMMON, "SHADING_TWO_PI"), TWO_PI);
        assert_eq!(wgsl_f32_const(COMMON, "SHADING_DEG_TO_RAD"), DEG_TO_RAD);
        assert_eq!(DEG_TO_RAD, (std::f64::consts::PI / 180.0) as f32);
        assert_eq!(wgsl_f32_const(PHYSICAL, "PHYSICAL_BETA_MIN"), physical::BETA_MIN);
        assert_eq!(wgsl_f32_const(PHYSICAL, "PHYSICAL_MIN_COS"), physical::MIN_COS);
        assert_eq!(wgsl_f32_const(PHYSICAL, "PHYSICAL_COLOR_MIN"), physical::COLOR_MIN);
        assert_eq!(wgsl_f32_const(PHYSICAL, "PHYSICAL_AXIS_EPS2"), physical::AXIS_EPS2);
        assert_eq!(wgsl_f32_const(PHYSICAL, "PHYSICAL_MIN_POSITIVE"), f32::MIN_POSITIVE);
        physical::check_private_constants(|name| wgsl_f32_const(PHYSICAL, name));
    }

    #[test]
    fn safe_helpers_cover_their_edges() {
        assert_eq!(safe_pow(0.0, 0.0), 1.0);
        assert_eq!(safe_pow(-0.5, 0.0), 1.0);
        assert_eq!(safe_pow(-0.5, 8.0), 0.0);
        assert_eq!(safe_pow(0.0, 8.0), 0.0);
        assert!((safe_pow(0.5, 2.0) - 0.25).abs() < 1e-7);
        assert_eq!(safe_sqrt(-1e-9), 0.0);
        assert!((safe_asin(1.000_001) - PI / 2.0).abs() < 1e-6);
        assert!((TWO_PI - 2.0 * PI).abs() == 0.0);
        assert!((DEG_TO_RAD - PI / 180.0).abs() <= f32::EPSILON * DEG_TO_RAD);
        for n in test_support::special_units() {
            let n = n.normalize();
            let p = perpendicular(n);
            assert!(p.is_finite() && (p.length() - 1.0).abs() < 1e-5, "{n:?} -> {p:?}");
            assert!(p.dot(n).abs() < 1e-5, "{n:?} -> {p:?}");
        }
    }

    #[test]
    fn model_enum_dispatches_to_each_model() {
        let i = ShadingInputs {
            tangent: Vec3::Y,
            to_light: Vec3::new(1.0, 1.0, 0.0).normalize(),
            to_viewer: Vec3::Z,
            h: 0.3,
            color: Vec3::new(0.5, 0.4, 0.3),
            light: Vec3::splat(1.5),
        };
        let kk = KajiyaKayParams::default();
        let sm = SeedMarschnerParams::default();
        let ph = PhysicalParams::default();
        assert_eq!(
            ShadingModel::KajiyaKay(kk).shade(&i),
            kajiya_kay::shade(i.tangent, i.to_light, i.to_viewer, i.color, i.light, &kk)
        );
        assert_eq!(
            ShadingModel::SeedMarschner(sm).shade(&i),
            seed_marschner::shade(i.tangent, i.to_light, i.to_viewer, i.color, i.light, &sm)
        );
        assert_eq!(
            ShadingModel::Physical(ph).shade(&i),
            physical::shade(i.tangent, i.to_light, i.to_viewer, i.h, i.light, &ph)
        );
    }
}
