//! The groom schema: RON sections in, typed `Groom` and the field table (path, type, default, range, unit, doc) out.
//!
//! Every field is declared exactly once, in a `section!` block below. The macro
//! generates the serde struct, its `Default` (the seed's values, thesis Table 5.1),
//! and the rows of [`fields`], which validation, `comb schema`, the docs and the
//! viewer's sliders all read. Adding a field is adding one line here.

pub use super::keys::Key;
use serde::{Deserialize, Serialize};
use std::sync::OnceLock;

/// The groom file format version this build reads and writes.
pub const GROOM_VERSION: u32 = 1;

/// A value with numeric components that the schema can range-check.
pub trait Numeric {
    /// Type name shown by `comb schema`.
    const TYPE: &'static str;
    /// The components as f64 (one for scalars, three for vectors).
    fn components(&self) -> Vec<f64>;
    /// Set from components (already validated to have the right count).
    fn set_components(&mut self, c: &[f64]);
    /// Number of components.
    const LEN: usize;
}

impl Numeric for f32 {
    const TYPE: &'static str = "f32";
    const LEN: usize = 1;
    fn components(&self) -> Vec<f64> {
        vec![*self as f64]
    }
    fn set_components(&mut self, c: &[f64]) {
        *self = c[0] as f32;
    }
}

impl Numeric for u32 {
    const TYPE: &'static str = "u32";
    const LEN: usize = 1;
    fn components(&self) -> Vec<f64> {
        vec![*self as f64]
    }
    fn set_components(&mut self, c: &[f64]) {
        *self = c[0].round().clamp(0.0, u32::MAX as f64) as u32;
    }
}

impl Numeric for [f32; 3] {
    const TYPE: &'static str = "(f32, f32, f32)";
    const LEN: usize = 3;
    fn components(&self) -> Vec<f64> {
        self.iter().map(|&x| x as f64).collect()
    }
    fn set_components(&mut self, c: &[f64]) {
        for (dst, src) in self.iter_mut().zip(c) {
            *dst = *src as f32;
        }
    }
}

/// `shadows.map_size`: the light maps' width and height in texels, or `auto`: chosen every frame from the hair's size
/// on screen (render/shadow.rs `auto_map_size`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MapSize {
    /// Chosen per frame: no more texels across the hair than `AUTO_TEXELS_PER_PIXEL` x the pixels across it on screen,
    /// a power of two in `AUTO_MAP_SIZES`.
    Auto,
    /// This many texels each way.
    Fixed(u32),
}

impl MapSize {
    /// Smallest and largest size `auto` takes, texels.
    pub const AUTO_MAP_SIZES: (u32, u32) = (128, 4096);
    /// Texels across the hair in the maps, at most, per pixel across it on the image (`auto`).
    pub const AUTO_TEXELS_PER_PIXEL: f32 = 1.5;

    /// The fixed size, None for `auto`.
    pub fn fixed(self) -> Option<u32> {
        match self {
            MapSize::Auto => None,
            MapSize::Fixed(n) => Some(n),
        }
    }

    /// The largest size this can take: the fixed size, or `auto`'s ceiling (memory estimates, device limits).
    pub fn largest(self) -> u32 {
        self.fixed().unwrap_or(Self::AUTO_MAP_SIZES.1)
    }
}

impl std::fmt::Display for MapSize {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            MapSize::Auto => f.write_str("auto"),
            MapSize::Fixed(n) => write!(f, "{n}"),
        }
    }
}

/// A size is one component; `auto` has none, so range checks pass it by and sliders show none.
impl Numeric for MapSize {
    const TYPE: &'static str = "u32 or auto";
    const LEN: usize = 1;
    fn components(&self) -> Vec<f64> {
        self.fixed().map(|n| vec![n as f64]).unwrap_or_default()
    }
    fn set_components(&mut self, c: &[f64]) {
        let mut n = 0u32;
        n.set_components(c);
        *self = MapSize::Fixed(n);
    }
}

impl Serialize for MapSize {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        match self {
            MapSize::Auto => s.serialize_unit_variant("MapSize", 0, "auto"),
            MapSize::Fixed(n) => s.serialize_u32(*n),
        }
    }
}

/// Numbers are sizes; `auto` is the word (a string in JSON). RON hands a visitor a bare word as a unit value, the word
/// itself lost, so a unit reads as `auto` here and load.rs `parse` checks the file's text says `auto` there.
impl<'de> Deserialize<'de> for MapSize {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> std::result::Result<Self, D::Error> {
        struct SizeOrAuto;
        impl<'de> serde::de::Visitor<'de> for SizeOrAuto {
            type Value = MapSize;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str("a size in texels (a whole number) or auto")
            }
            fn visit_u64<E: serde::de::Error>(self, v: u64) -> std::result::Result<MapSize, E> {
                u32::try_from(v)
                    .map(MapSize::Fixed)
                    .map_err(|_| E::invalid_value(serde::de::Unexpected::Unsigned(v), &self))
            }
            fn visit_i64<E: serde::de::Error>(self, v: i64) -> std::result::Result<MapSize, E> {
                u32::try_from(v)
                    .map(MapSize::Fixed)
                    .map_err(|_| E::invalid_value(serde::de::Unexpected::Signed(v), &self))
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> std::result::Result<MapSize, E> {
                if v == "auto" {
                    Ok(MapSize::Auto)
                } else {
                    Err(E::invalid_value(serde::de::Unexpected::Str(v), &self))
                }
            }
            fn visit_unit<E: serde::de::Error>(self) -> std::result::Result<MapSize, E> {
                Ok(MapSize::Auto)
            }
            fn visit_enum<A: serde::de::EnumAccess<'de>>(self, data: A) -> std::result::Result<MapSize, A::Error> {
                let (VariantName(name), variant) = data.variant()?;
                serde::de::VariantAccess::unit_variant(variant)?;
                self.visit_str(&name)
            }
        }
        deserializer.deserialize_any(SizeOrAuto)
    }
}

/// One row of the field table.
#[derive(Clone, Debug)]
pub struct FieldSpec {
    /// Dotted path, as used by `--set` and shown in errors: `strands.max_length`.
    pub path: &'static str,
    /// Type as shown to users.
    pub ty: String,
    /// The default, as RON text.
    pub default: String,
    /// Inclusive range for numeric fields (every component), `None` otherwise.
    pub range: Option<(f64, f64)>,
    /// Unit of numeric fields ("" for non-numeric).
    pub unit: &'static str,
    /// One-line description.
    pub doc: String,
    /// Allowed values for choice fields (enums).
    pub choices: &'static [&'static str],
    /// Old spellings of choices still read (with a warning), as (old, new).
    pub renamed: &'static [(&'static str, &'static str)],
    /// Reads the numeric components of this field (numeric fields only).
    pub get: Option<fn(&Groom) -> Vec<f64>>,
    /// Writes the numeric components of this field (numeric fields only).
    pub set: Option<fn(&mut Groom, &[f64])>,
    /// True for integer fields (sliders step by one).
    pub integer: bool,
}

/// Choice types (enums) list their RON spellings for the schema.
pub trait Choices {
    /// The RON spellings of every variant.
    const CHOICES: &'static [&'static str];
    /// Old spellings still read, as (old, new).
    const RENAMED: &'static [(&'static str, &'static str)] = &[];
}

impl Choices for bool {
    const CHOICES: &'static [&'static str] = &["true", "false"];
}
impl Choices for String {
    const CHOICES: &'static [&'static str] = &[];
}
impl Choices for Option<String> {
    const CHOICES: &'static [&'static str] = &[];
}
impl Choices for Vec<String> {
    const CHOICES: &'static [&'static str] = &[];
}
impl Choices for Vec<Key> {
    const CHOICES: &'static [&'static str] = &[];
}
impl Choices for Vec<Instance> {
    const CHOICES: &'static [&'static str] = &[];
}

macro_rules! field_spec {
    ($sec:ident, $field:ident, $ty:ty, $default:expr, $doc:expr, num($min:expr, $max:expr, $unit:literal)) => {
        FieldSpec {
            path: concat!(stringify!($sec), ".", stringify!($field)),
            ty: <$ty as Numeric>::TYPE.to_string(),
            default: ron::to_string(&$default).unwrap_or_default(),
            range: Some(($min as f64, $max as f64)),
            unit: $unit,
            doc: $doc.trim().to_string(),
            choices: &[],
            renamed: &[],
            get: Some(|g: &Groom| Numeric::components(&g.$sec.$field)),
            set: Some(|g: &mut Groom, c: &[f64]| Numeric::set_components(&mut g.$sec.$field, c)),
            integer: <$ty as Numeric>::TYPE.starts_with("u32"),
        }
    };
    ($sec:ident, $field:ident, $ty:ty, $default:expr, $doc:expr, other) => {
        FieldSpec {
            path: concat!(stringify!($sec), ".", stringify!($field)),
            ty: stringify!($ty).replace(' ', ""),
            default: ron::to_string(&$default).unwrap_or_default(),
            range: None,
            unit: "",
            doc: $doc.trim().to_string(),
            choices: <$ty as Choices>::CHOICES,
            renamed: <$ty as Choices>::RENAMED,
            get: None,
            set: None,
            integer: false,
        }
    };
}

macro_rules! section {
    (
        $(#[doc = $sdoc:literal])*
        pub struct $name:ident in $sec:ident {
            $(
                $(#[doc = $doc:literal])*
                $(#[was = $was:literal])?
                $field:ident : $ty:ty = $default:expr => $kind:ident $( ( $($arg:tt)* ) )? ;
            )*
        }
    ) => {
        $(#[doc = $sdoc])*
        #[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
        #[serde(deny_unknown_fields, default)]
        pub struct $name {
            $(
                $(#[doc = $doc])*
                $(#[serde(alias = $was)])?
                pub $field: $ty,
            )*
        }

        impl Default for $name {
            fn default() -> Self {
                Self { $( $field: $default, )* }
            }
        }

        impl $name {
            /// Fields of this section read under an old name: (old path, new path).
            fn renamed_fields() -> Vec<(&'static str, &'static str)> {
                vec![ $( $( (concat!(stringify!($sec), ".", $was), concat!(stringify!($sec), ".", stringify!($field))), )? )* ]
            }

            fn field_specs() -> Vec<FieldSpec> {
                vec![ $( field_spec!($sec, $field, $ty, { let d: $ty = $default; d }, concat!($($doc),*), $kind $( ( $($arg)* ) )?) ),* ]
            }
        }
    };
}

macro_rules! choice {
    (
        $(#[doc = $sdoc:literal])*
        pub enum $name:ident {
            $( $(#[doc = $doc:literal])* $variant:ident = $ron:literal $( | was $old:literal at $path:literal )? ),* $(,)?
        }
    ) => {
        $(#[doc = $sdoc])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
        #[serde(rename_all = "snake_case")]
        pub enum $name { $( $(#[doc = $doc])* $variant ),* }

        impl Choices for $name {
            const CHOICES: &'static [&'static str] = &[ $( $ron ),* ];
            const RENAMED: &'static [(&'static str, &'static str)] = &[ $( $( ($old, $ron), )? )* ];
        }

        impl $name {
            /// The value of a RON name, or of its old spelling (noted by [`note_renamed`]).
            fn from_ron(name: &str) -> Option<Self> {
                $(
                    if name == $ron {
                        return Some($name::$variant);
                    }
                    $(
                        if name == $old {
                            note_renamed($path, $old, $ron);
                            return Some($name::$variant);
                        }
                    )?
                )*
                None
            }
        }

        impl<'de> Deserialize<'de> for $name {
            fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> std::result::Result<Self, D::Error> {
                struct Names;
                impl<'de> serde::de::Visitor<'de> for Names {
                    type Value = $name;
                    fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                        write!(f, "one of {}", <$name as Choices>::CHOICES.join(", "))
                    }
                    fn visit_str<E: serde::de::Error>(self, v: &str) -> std::result::Result<$name, E> {
                        $name::from_ron(v).ok_or_else(|| E::unknown_variant(v, <$name as Choices>::CHOICES))
                    }
                    fn visit_enum<A: serde::de::EnumAccess<'de>>(self, data: A) -> std::result::Result<$name, A::Error> {
                        let (VariantName(name), variant) = data.variant()?;
                        let value = $name::from_ron(&name)
                            .ok_or_else(|| serde::de::Error::unknown_variant(&name, <$name as Choices>::CHOICES))?;
                        serde::de::VariantAccess::unit_variant(variant)?;
                        Ok(value)
                    }
                }
                deserializer.deserialize_enum(stringify!($name), <$name as Choices>::CHOICES, Names)
            }
        }
    };
}

/// A unit variant's name, read as an identifier (RON writes `depth_peel`, JSON `"depth_peel"`).
struct VariantName(String);

impl<'de> Deserialize<'de> for VariantName {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> std::result::Result<Self, D::Error> {
        struct Name;
        impl serde::de::Visitor<'_> for Name {
            type Value = VariantName;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str("a variant name")
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> std::result::Result<VariantName, E> {
                Ok(VariantName(v.to_string()))
            }
        }
        deserializer.deserialize_identifier(Name)
    }
}

thread_local! {
    /// Old spellings read on this thread since the last [`take_renamed`]: (field path, old, new).
    static RENAMED: std::cell::RefCell<Vec<Renamed>> = const { std::cell::RefCell::new(Vec::new()) };
}

/// An old spelling the groom used, still read: the field path, what was written and what it is called now.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Renamed {
    /// The schema path (`transparency.method`) or, for a renamed field, the field's new path.
    pub path: &'static str,
    /// What the groom wrote.
    pub old: &'static str,
    /// Its name now.
    pub new: &'static str,
}

/// Note that an old spelling was read (the loader turns these into warnings that name the file and line).
pub fn note_renamed(path: &'static str, old: &'static str, new: &'static str) {
    RENAMED.with(|r| r.borrow_mut().push(Renamed { path, old, new }));
}

/// The old spellings noted on this thread since the last call, each once.
pub fn take_renamed() -> Vec<Renamed> {
    let mut all = RENAMED.with(|r| std::mem::take(&mut *r.borrow_mut()));
    let mut seen = Vec::new();
    all.retain(|r| {
        let new = !seen.contains(r);
        seen.push(r.clone());
        new
    });
    all
}

/// Layers of the many-layer opacity map (`shadows.method = many_layers`).
pub const MANY_LAYERS_SHADOW_LAYERS: u32 = 64;

choice! {
    /// Which shading model lights the strands.
    pub enum ShadingModel {
        /// Kajiya and Kay 1989 (thesis eq. 2.3-2.4).
        KajiyaKay = "kajiya_kay",
        /// The seed's simplified Marschner (thesis eq. 3.3-3.9), NaN-safe.
        SeedMarschner = "seed_marschner",
        /// d'Eon 2011 longitudinal + Chiang 2016 azimuthal scattering (pbrt-v4 HairBxDF).
        Physical = "physical",
    }
}

choice! {
    /// Where the shading model is evaluated.
    pub enum ShadingRate {
        /// Once per covered pixel (exact for the model; costs a full evaluation per fragment and per peel layer).
        Fragment = "fragment",
        /// Once per strand vertex in a compute pass, interpolated along the ribbon (the physical model averages the fibre's width); hair passes only blend a colour.
        Vertex = "vertex",
    }
}

choice! {
    /// Light the physical model scatters through other strands before it reaches a point.
    pub enum MultipleScattering {
        /// Single scattering only: the light that reaches a point unscattered (its shadow transmittance) and what the fibre there scatters toward the camera.
        Off = "off",
        /// Dual scattering (Zinke et al. 2008): the light forward-scattered by the strands in front of the point (their count from the deep opacity maps) with its longitudinal spread, and the light back-scattered by the hair around it, from per-fibre averages of the same model tabulated over the light's angle each frame.
        Dual = "dual",
    }
}

choice! {
    /// Where the deep EXR's samples come from.
    pub enum DeepSource {
        /// Every fragment of every pixel (the fragment lists, an extra hair pass): the truth; flattens to the exact composite.
        Exact = "exact",
        /// The depth peel's nearest transparency.layers fragments (no extra hair pass): flattens to the depth_peel beauty.
        Peel = "peel",
    }
}

choice! {
    /// Compression of the deep EXR (the three OpenEXR reads for deep data; its 16-line ZIP is refused there).
    pub enum DeepCompression {
        /// No compression.
        None = "none",
        /// Run-length encoding.
        Rle = "rle",
        /// zlib, one scanline per block.
        Zips = "zips",
    }
}

choice! {
    /// How a deep opacity map becomes transmittance.
    pub enum ShadowTransmittance {
        /// From the strands' own opacity: a crossing of coverage c transmits 1 - opacity x c (the maps hold the optical depth -ln(1 - opacity x c) and transmittance is exp(-depth)); shadows.intensity is not used.
        Strands = "strands",
        /// The seed's artistic constant: transmittance = exp(-shadows.intensity x the summed opacity).
        Intensity = "intensity",
    }
}

choice! {
    /// Where the physical model's absorption comes from.
    pub enum Absorption {
        /// From `strands.color` (Chiang et al. 2016 polynomial).
        Color = "color",
        /// From `shading.eumelanin` and `shading.pheomelanin`.
        Melanin = "melanin",
    }
}

choice! {
    /// How overlapping transparent strands are composited.
    pub enum TransparencyMethod {
        /// No blending: the nearest fragment wins.
        Opaque = "opaque",
        /// Unsorted alpha blending (the seed's baseline, wrong occlusion).
        AlphaBlend = "alpha_blend",
        /// Front-to-back depth peeling with `transparency.layers` layers.
        DepthPeel = "depth_peel",
        /// Weighted blended order-independent transparency (McGuire and Bavoil 2013): one pass, approximate.
        WeightedBlended = "weighted_blended",
        /// Exact: every fragment of every pixel sorted and composited (per-pixel lists; peeling until empty if they overflow). Was `reference`, still read with a warning.
        Exact = "exact" | was "reference" at "transparency.method",
    }
}

choice! {
    /// Who rasterizes hair ribbons for depth peeling or the deep opacity maps (the same pixels either way: compute follows the raster rules).
    pub enum Raster {
        /// `compute` where the device has 64-bit atomics and compute was measured faster (peeling: at most 8 layers; shadows: deep opacity maps of at most 2048², the fitted size), else `hardware`.
        Auto = "auto",
        /// The raster pipeline: one pass per peel layer (stopping at the first empty one); the light's Z0 and opacity passes.
        Hardware = "hardware",
        /// Compute passes that rasterize every ribbon segment themselves: peeling keeps each pixel's k nearest fragments with 64-bit atomics (8 bytes per layer and pixel) and shades only those; the light's maps by atomic min and add. Falls back to `hardware` where unsupported, saying why in --explain.
        Compute = "compute",
    }
}

choice! {
    /// Strand level of detail.
    pub enum LodMode {
        /// From the hair's size on screen.
        Auto = "auto",
        /// Every strand and vertex.
        Off = "off",
    }
}

choice! {
    /// How hair self-shadowing is computed.
    pub enum ShadowMethod {
        /// Deep opacity maps with `shadows.layers` layers (Yuksel and Keyser 2008).
        DeepOpacity = "deep_opacity",
        /// 64 uniform layers over the hair's whole depth extent: what deep opacity maps are scored against. Was `reference`, still read with a warning.
        ManyLayers = "many_layers" | was "reference" at "shadows.method",
    }
}

choice! {
    /// Hair-type presets (thesis 5.2) over the styling stages: each sets the fields in [`HairType::settings`].
    pub enum HairType {
        /// Length 0.5, noise 0.1, a little droop.
        Normal = "normal",
        /// Length 0.5, helical curls.
        Curly = "curly",
        /// Length 1.0, hanging under gravity.
        Long = "long",
        /// Length 1.0, hanging, curled.
        LongCurly = "long_curly",
    }
}

impl HairType {
    /// The fields this hair type sets (dotted path, RON value), unless the file sets them itself.
    pub fn settings(self) -> &'static [(&'static str, &'static str)] {
        const CURLS: [(&str, &str); 4] = [
            ("curl.radius", "0.03"),
            ("curl.frequency", "4"),
            ("curl.start", "0.15"),
            ("clump.strength", "0.3"),
        ];
        match self {
            HairType::Normal => &[
                ("strands.max_length", "0.5"),
                ("strands.noise_amplitude", "0.1"),
                ("gravity.strength", "1.5"),
                ("collision.enabled", "true"),
            ],
            HairType::Curly => &[
                ("strands.max_length", "0.5"),
                ("strands.noise_amplitude", "0.05"),
                ("gravity.strength", "1"),
                ("collision.enabled", "true"),
                CURLS[0],
                CURLS[1],
                CURLS[2],
                CURLS[3],
            ],
            HairType::Long => &[
                ("strands.max_length", "1.0"),
                ("strands.noise_amplitude", "0.1"),
                ("gravity.strength", "12"),
                ("collision.enabled", "true"),
                ("clump.strength", "0.2"),
            ],
            HairType::LongCurly => &[
                ("strands.max_length", "1.0"),
                ("strands.noise_amplitude", "0.05"),
                ("gravity.strength", "12"),
                ("collision.enabled", "true"),
                ("curl.radius", "0.04"),
                ("curl.frequency", "6"),
                ("curl.start", "0.15"),
                ("clump.strength", "0.3"),
            ],
        }
    }
}

choice! {
    /// Quality presets chosen from the Pareto front `comb bench` measures (docs/TRADEOFFS.md): each sets the speed/accuracy knobs in [`Preset::settings`].
    pub enum Preset {
        /// Fastest useful image: unsorted blending, one shadow layer, per-vertex shading, 8 vertices.
        Preview = "preview",
        /// Interactive look development: weighted blended transparency, 4 shadow layers, 16 vertices.
        Lookdev = "lookdev",
        /// Final frames: exact transparency, the 64-layer (many_layers) shadows, per-fragment shading, 32 vertices.
        Final = "final",
    }
}

impl Preset {
    /// Every preset, in order of cost.
    pub const ALL: [Preset; 3] = [Preset::Preview, Preset::Lookdev, Preset::Final];

    /// The fields this preset sets, as `PATH=VALUE` pairs (the same paths as `--set`).
    pub fn settings(self) -> &'static [(&'static str, &'static str)] {
        match self {
            Preset::Preview => &[
                ("transparency.method", "alpha_blend"),
                ("shadows.method", "deep_opacity"),
                ("shadows.layers", "1"),
                ("shadows.vertex_step", "4"),
                ("shading.rate", "vertex"),
                ("strands.vertices", "8"),
            ],
            Preset::Lookdev => &[
                ("transparency.method", "weighted_blended"),
                ("shadows.method", "deep_opacity"),
                ("shadows.layers", "4"),
                ("shading.rate", "vertex"),
                ("strands.vertices", "16"),
            ],
            Preset::Final => &[
                ("transparency.method", "exact"),
                ("shadows.method", "many_layers"),
                ("shading.rate", "fragment"),
                ("strands.vertices", "32"),
            ],
        }
    }

    /// The RON name ("lookdev").
    pub fn name(self) -> &'static str {
        Self::CHOICES[Self::ALL.iter().position(|p| *p == self).unwrap_or(0)]
    }
}

section! {
    /// The surface hair grows from, and the map that says where and how long.
    pub struct Scalp in scalp {
        /// The scalp mesh, relative to the groom file: glTF 2.0 (.gltf or .glb), or a USD stage (.usda, .usdc, .usdz: its UsdGeomMesh, or scalp.prim; its transforms, upAxis, metersPerUnit, normals, primvars:st and displayColor).
        mesh: String = "../assets/sphere.glb".to_string() => other;
        /// The UsdGeomMesh prim to read when scalp.mesh is a USD stage (e.g. "/Head/scalp"); None: the stage's only Mesh (several are an error that lists them).
        prim: Option<String> = None => other;
        /// PNG/JPEG hair map in UV0 space: alpha < 0.05 grows no hair, otherwise length = max_length x alpha. None: full length everywhere.
        hair_map: Option<String> = Some("../assets/hairmap.png".to_string()) => other;
        /// Draw the scalp mesh (it always occludes hair behind it when drawn).
        visible: bool = true => other;
        /// Shade the scalp with its glTF material: the baseColor factor and texture, and the normal texture where there is one (Cycles gets the same). false, or a mesh without a material, takes scalp.color.
        use_material: bool = true => other;
        /// The scalp's colour, sRGB, where it has no material or scalp.use_material is false (default: a neutral skin tone).
        color: [f32; 3] = [0.80, 0.62, 0.52] => num(0, 1, "sRGB");
        /// The head's rigid translation (keyable: animation.keys moves the head and the styled guides ride on it).
        translate: [f32; 3] = [0.0, 0.0, 0.0] => num(-1e4, 1e4, "scene units");
        /// The head's rigid rotation about its origin, Euler angles applied X, then Y, then Z (keyable).
        rotate: [f32; 3] = [0.0, 0.0, 0.0] => num(-3600, 3600, "degrees");
        /// The glTF scalp's node animation to play by frame (translation and rotation channels on the mesh's node and its parents; STEP, LINEAR, CUBICSPLINE): `first` (the file's first, if it has any), `none` (off), an index (0, 1, ...) or an animation's name. Frame f plays at f / dynamics.fps seconds (as Blender exports frame f), composed under scalp.translate / scalp.rotate; a render without --frames shows the mesh as the file poses it.
        animation: String = "first".to_string() => other;
    }
}

choice! {
    /// Which curves of an imported file become guides.
    pub enum Take {
        /// Every curve.
        All = "all",
        /// Only the curves whose `primvars:groom_guide` is 1 (a dense groom's guides).
        Flagged = "flagged",
    }
}

section! {
    /// Guide hairs: the baked, simulated-or-authored curves strands follow.
    pub struct Guides in guides {
        /// Curves file the guides come from, relative to the groom file: USD (.usda, .usdc, .usdz: every BasisCurves prim, or guides.prim) or cyHair (.hair). None grows guides.count straight guides on the scalp. comb works in metres, like glTF: USD points are scaled by the stage's metersPerUnit (and its upAxis turned to Y), then by guides.scale. Each curve is resampled to guides.control_points points at even curve parameters and bound to the scalp mesh (root UV, normal).
        source: Option<String> = None => other;
        /// USD prim path to read (e.g. "/Groom/hair"); None reads every BasisCurves prim on the stage.
        prim: Option<String> = None => other;
        /// Which time sample of time-sampled attributes (points, counts, widths, colours) an imported file gives: None takes each attribute's default value, else its earliest sample; a number (written as text: "12" or "-0.5") is a USD time code and takes the sample held at it (the last at or before it, the first before every sample), as USD holds samples. For an Alembic file the number is seconds (Alembic's time: Blender writes frame f at f / fps) and every property (points, widths, groom_* attributes, transforms) takes its sample nearest it, the earlier of two as near; a property's time sampling gives its sample i the time start + i x step (uniform; cyclic and acyclic samplings list their times); None takes the first sample.
        time: Option<String> = None => other;
        /// Refuse a curves file holding a curve its basis cannot use (fewer vertices than its basis needs, a Bézier count off 3k + 1): by default such a curve is skipped, with one warning per prim that names the curves and why.
        strict: bool = false => other;
        /// Which curves of the file become guides: all, or flagged (primvars:groom_guide = 1).
        take: Take = Take::All => other;
        /// A cyHair file is Z-up (as the published models are): turn it to comb's Y-up. USD stages say their own upAxis.
        z_up: bool = true => other;
        /// Multiplies imported points and widths, after USD's metersPerUnit (0.01 for a cyHair model in centimetres).
        scale: f32 = 1.0 => num(1e-6, 1e6, "");
        /// Imported roots farther than this from the scalp mesh are reported (how many, the worst distance); they stay where the file put them.
        bind_tolerance: f32 = 0.01 => num(0, 1000, "scene units");
        /// Imported curves keep the file's widths as their root radius (widths / 2); false uses strands.radius.
        file_widths: bool = true => other;
        /// Number of guide hairs placed on the scalp (generated guides; an imported file has its own count).
        count: u32 = 400 => num(1, 1_000_000, "count");
        /// Control points per guide, root to tip (imported curves are resampled to this many).
        control_points: u32 = 8 => num(2, 64, "count");
        /// Seed of the placement PRNG: the same seed gives byte-identical guides.
        seed: u32 = 1 => num(0, u32::MAX, "");
    }
}

choice! {
    /// How strands follow the guides.
    pub enum StrandMode {
        /// Strands spread in a disc around one guide each (wisps; the seed's mode).
        Clump = "clump",
        /// Strands rooted all over the scalp, each blending its nearest guides of one group (continuous hair, sharp partings).
        Blend = "blend",
    }
}

section! {
    /// Strands interpolated around each guide on the GPU (and by the CPU twin).
    pub struct Strands in strands {
        /// clump: per_guide strands in a disc of radius spread around each guide; blend: guides x per_guide strands rooted over the scalp by the guide placer's sampler (hair map included), each taking the shape of its 3 nearest guides of the nearest one's group (groom_group_id), with weights that change continuously across the scalp.
        mode: StrandMode = StrandMode::Clump => other;
        /// Strands interpolated from each guide (strand 0 follows its guide exactly). 0: the curves are the strands: each guide is drawn once, as it is (no spread, no noise), the mode for a file that already holds every strand.
        per_guide: u32 = 64 => num(0, 64, "count");
        /// Vertices per strand, root to tip (Catmull-Rom resampled).
        vertices: u32 = 20 => num(2, 64, "count");
        /// Radius of the disc around the guide root that its strands spread over.
        spread: f32 = 0.3 => num(0, 1, "scene units");
        /// Noise displacement at the tip, as a fraction of the strand length (curl).
        noise_amplitude: f32 = 0.2 => num(0, 1, "fraction of length");
        /// Noise cycles along a strand, root to tip.
        noise_frequency: f32 = 0.5 => num(0, 32, "cycles per strand");
        /// Longest strand; the hair map's alpha scales it.
        max_length: f32 = 0.5 => num(0.01, 2, "scene units");
        /// Strand radius at the root; it tapers to zero at the tip.
        radius: f32 = 0.001 => num(0, 0.1, "scene units");
        /// Hair colour, sRGB-encoded (thesis default 97, 87, 77).
        color: [f32; 3] = [97.0 / 255.0, 87.0 / 255.0, 77.0 / 255.0] => num(0, 1, "sRGB");
        /// Per-strand random brightness variation of the Kajiya-Kay and seed Marschner colour (the physical model takes its per-strand colour from the variation section).
        color_variation: f32 = 0.5 => num(0, 5, "");
        /// Opacity of one strand at full coverage.
        opacity: f32 = 0.7 => num(0, 1, "");
    }
}

choice! {
    /// What `comb.vector` is.
    pub enum CombToward {
        /// A direction: every guide is combed along it.
        Direction = "direction",
        /// A point: every guide is combed toward it.
        Point = "point",
    }
}

section! {
    /// Per-strand variation of the look, deterministic per strand (Blender's Principled Hair offers the same): random melanin and roughness, grey strands and a root-to-tip colour change, in every shading model. Each strand's colour and roughness is a channel through every shading path (and the Cycles ground truth).
    pub struct Variation in variation {
        /// Random melanin (Principled Hair's Random Color): each strand's absorption is scaled by 1 + 2 (u - 0.5) x this, u uniform per strand; the Kajiya-Kay and seed Marschner colour follows as colour^sqrt(that scale), the colour a fibre of that absorption shows.
        melanin: f32 = 0.0 => num(0, 1, "");
        /// Random roughness (Principled Hair's Random Roughness): each strand's roughness is scaled by 1 + 2 (u - 0.5) x this (the physical model's beta_m and beta_n; the other models' specular lobe width).
        roughness: f32 = 0.0 => num(0, 1, "");
        /// Fraction of the strands that are grey or white, in variation.grey_color (a uniform sample of the strands).
        grey_fraction: f32 = 0.0 => num(0, 1, "fraction of strands");
        /// The colour of the grey strands, sRGB.
        grey_color: [f32; 3] = [0.80, 0.80, 0.78] => num(0, 1, "sRGB");
        /// Root-to-tip colour change: how far a strand's colour moves toward variation.tip_color at the tip (0: off; blended in absorption for the physical model).
        tip_blend: f32 = 0.0 => num(0, 1, "");
        /// The colour at the tip, sRGB.
        tip_color: [f32; 3] = [0.85, 0.70, 0.45] => num(0, 1, "sRGB");
        /// Fraction of the length where the change begins; it grows to variation.tip_blend at the tip (smoothstep).
        tip_start: f32 = 0.5 => num(0, 1, "fraction of length");
    }
}

section! {
    /// Styling stage 1 (bake): cut guides to a fraction of their length, with per-guide random variation (the hair map still scales length before this).
    pub struct Length in length {
        /// Fraction of each guide's length kept (1: no cut).
        keep: f32 = 1.0 => num(0.05, 1, "fraction of length");
        /// Per-guide random shortening: a guide keeps keep x (1 - variation x u), u uniform in [0, 1) per guide.
        variation: f32 = 0.0 => num(0, 0.95, "fraction of length");
    }
}

section! {
    /// Styling stage 2 (bake): comb the guides toward a direction or a point, blended with the scalp normal near the root.
    pub struct Comb in comb {
        /// How far the hair turns from its root direction to the combed one (0: off, 1: fully combed past the root blend).
        strength: f32 = 0.0 => num(0, 1, "");
        /// comb.vector is a direction or a point.
        toward: CombToward = CombToward::Direction => other;
        /// The direction (need not be unit) or the point the hair is combed toward.
        vector: [f32; 3] = [0.0, -1.0, -1.0] => num(-1e4, 1e4, "scene units");
        /// Fraction of the length over which the direction blends from the scalp normal to the combed one (smoothstep).
        root_blend: f32 = 0.3 => num(0.01, 1, "fraction of length");
        /// A parting: the plane through comb.part_origin normal to the combed direction splits the guides; those behind it are combed the opposite way, and the two sides become guide groups 0 and 1 (blend-mode strands never mix them). Direction mode only.
        parting: bool = false => other;
        /// A point on the parting plane.
        part_origin: [f32; 3] = [0.0, 0.0, 0.0] => num(-1e4, 1e4, "scene units");
    }
}

section! {
    /// Styling stage 3 (bake): gravity. Each guide is an inextensible chain of its segments in static equilibrium under its own weight, stiffer toward the root; segment lengths are kept exactly.
    pub struct Gravity in gravity {
        /// Weight over bending stiffness, rho g L^3 / EI at the root (0: off; about 1 bends a horizontal guide visibly, 20 hangs it).
        strength: f32 = 0.0 => num(0, 100, "");
        /// How much stiffer the root is than the tip: EI(s) = EI_tip x (1 + (ratio - 1) (1 - s/L)^2).
        stiffness_ratio: f32 = 4.0 => num(1, 100, "");
        /// The direction of gravity.
        direction: [f32; 3] = [0.0, -1.0, 0.0] => num(-1, 1, "");
    }
}

section! {
    /// Styling stage 4 (bake): scalp collision. Vertices that end inside the scalp mesh are pushed out along its normal, then segment lengths are restored root to tip (follow the leader).
    pub struct Collision in collision {
        /// Resolve collisions with the scalp.
        enabled: bool = false => other;
        /// Distance kept between hair and scalp.
        margin: f32 = 0.005 => num(0, 1, "scene units");
    }
}

section! {
    /// Strand stage (interpolation): clump strands toward their guide along the strand.
    pub struct Clump in clump {
        /// How far strands are pulled onto their guide at the tip (0: off, 1: they meet it).
        strength: f32 = 0.0 => num(0, 1, "");
        /// Profile exponent: the pull at u along the strand is strength x u^shape (small: clumped from near the root).
        shape: f32 = 1.0 => num(0.1, 10, "");
    }
}

section! {
    /// Strand stage (interpolation): helical curl around each strand's path, in a frame carried along it (not today's noise).
    pub struct Curl in curl {
        /// Helix radius (0: off).
        radius: f32 = 0.0 => num(0, 0.5, "scene units");
        /// Turns of the helix root to tip.
        frequency: f32 = 3.0 => num(0, 64, "turns per strand");
        /// Fraction of the length over which the radius grows from 0 to full (curls start below the root).
        start: f32 = 0.2 => num(0, 1, "fraction of length");
        /// Per-strand phase: 0, every strand of a guide curls in phase (ringlets); 1, each strand at its own random phase.
        phase_variation: f32 = 0.3 => num(0, 1, "");
    }
}

section! {
    /// Strand stage (interpolation): frizz, a small high-frequency displacement growing to the tip.
    pub struct Frizz in frizz {
        /// Displacement at the tip as a fraction of the strand length (0: off).
        amplitude: f32 = 0.0 => num(0, 0.5, "fraction of length");
        /// Noise cycles root to tip.
        frequency: f32 = 20.0 => num(1, 200, "cycles per strand");
    }
}

section! {
    /// How strands are lit.
    pub struct Shading in shading {
        /// Shading model.
        model: ShadingModel = ShadingModel::SeedMarschner => other;
        /// Where the model is evaluated: per strand vertex (default: on the hairball its beauty differs from per-fragment by RMSE 1e-5 to 5e-4, and hair passes cost about a third), or per fragment (close-ups, few vertices per strand, the physical model's variation across the fibre).
        rate: ShadingRate = ShadingRate::Vertex => other;
        /// Ambient weight of the Kajiya-Kay and seed Marschner models (hair and scalp); the physical model has no ambient term (its multiple scattering is shading.multiple_scattering).
        ka: f32 = 0.5 => num(0, 5, "");
        /// Diffuse weight of the Kajiya-Kay and seed Marschner models (hair and scalp); under the physical model the scalp is a Lambertian surface of albedo its colour.
        kd: f32 = 0.5 => num(0, 5, "");
        /// Specular weight.
        ks: f32 = 0.2 => num(0, 5, "");
        /// Kajiya-Kay specular exponent p.
        kajiya_kay_p: f32 = 7.0 => num(1, 1024, "");
        /// Seed Marschner longitudinal shift of the R lobe.
        alpha_r: f32 = 5.0 => num(5, 10, "degrees");
        /// Seed Marschner longitudinal width (cosine exponent) of the R lobe.
        beta_r: f32 = 8.0 => num(0, 30, "");
        /// Physical model longitudinal roughness.
        beta_m: f32 = 0.3 => num(0.01, 1, "");
        /// Physical model azimuthal roughness.
        beta_n: f32 = 0.3 => num(0.01, 1, "");
        /// Physical model cuticle scale tilt.
        alpha: f32 = 2.0 => num(0, 10, "degrees");
        /// Physical model index of refraction.
        eta: f32 = 1.55 => num(1, 3, "");
        /// Physical model absorption source.
        absorption: Absorption = Absorption::Color => other;
        /// Eumelanin concentration (absorption = melanin).
        eumelanin: f32 = 1.3 => num(0, 10, "");
        /// Pheomelanin concentration (absorption = melanin).
        pheomelanin: f32 = 0.0 => num(0, 10, "");
        /// Multiple scattering for the physical model (the other models ignore it): dual scattering from the deep opacity maps (the default: with it the head grooms came within 10 % of Cycles' full light transport, docs/TRADEOFFS.md; with shadows off, only its local back-scattering), or off (single scattering only).
        multiple_scattering: MultipleScattering = MultipleScattering::Dual => other;
    }
}

section! {
    /// The single point light (thesis Table 5.1).
    pub struct Light in light {
        /// Light position.
        position: [f32; 3] = [-1.831, 7.465, 9.726] => num(-1e4, 1e4, "scene units");
        /// Light colour, linear.
        color: [f32; 3] = [1.0, 1.0, 1.0] => num(0, 1, "linear RGB");
        /// Light intensity multiplier.
        intensity: f32 = 1.5 => num(0, 100, "");
    }
}

section! {
    /// The orbit camera.
    pub struct Camera in camera {
        /// Orbit angle around +Y, 0 looks down -Z.
        yaw: f32 = 0.0 => num(-360, 360, "degrees");
        /// Orbit elevation, positive looks down on the target.
        pitch: f32 = 10.0 => num(-89.9, 89.9, "degrees");
        /// Distance from the target.
        distance: f32 = 4.2 => num(1e-4, 1e6, "scene units");
        /// Point the camera orbits and looks at.
        target: [f32; 3] = [0.0, 0.0, 0.0] => num(-1e6, 1e6, "scene units");
        /// Vertical field of view.
        fov: f32 = 45.0 => num(1, 170, "degrees");
        /// Near clip plane distance.
        near: f32 = 0.01 => num(1e-6, 1e6, "scene units");
        /// Far clip plane distance.
        far: f32 = 100.0 => num(1e-5, 1e7, "scene units");
        /// Viewer zoom sensitivity multiplier.
        zoom_sensitivity: f32 = 1.0 => num(0.1, 2, "");
    }
}

section! {
    /// Order-independent transparency.
    pub struct Transparency in transparency {
        /// Compositing method.
        method: TransparencyMethod = TransparencyMethod::DepthPeel => other;
        /// Depth-peeling layers (peeling stops early at the first empty layer).
        layers: u32 = 3 => num(1, 16, "count");
        /// Who rasterizes the peel layers: one hardware pass per layer, or compute passes that keep each pixel's nearest fragments (auto: compute up to 8 layers where the device has 64-bit atomics; docs/TRADEOFFS.md measures both).
        raster: Raster = Raster::Auto => other;
        /// The exact method's fragment-list storage, in fragments per pixel on average (capped by the adapter's buffer limit); when it overflows the exact method falls back to peeling until empty. Was `reference_budget`, still read with a warning.
        #[was = "reference_budget"]
        exact_budget: u32 = 16 => num(1, 256, "fragments per pixel");
    }
}

section! {
    /// Self-shadowing with deep opacity maps (Yuksel and Keyser 2008).
    pub struct Shadows in shadows {
        /// Render shadows.
        enabled: bool = true => other;
        /// Deep opacity maps, or many_layers (64 uniform layers) that they are scored against.
        method: ShadowMethod = ShadowMethod::DeepOpacity => other;
        /// What the maps' opacity means: strands (default: each crossing transmits what the strand's opacity lets through; on the hairball shadowed direct light came within 3 % of Cycles' ray-traced shadows, the seed's intensity 10 was 41 % darker: docs/TRADEOFFS.md) or the seed's intensity constant.
        transmittance: ShadowTransmittance = ShadowTransmittance::Strands => other;
        /// Shadow intensity k of shadows.transmittance = intensity: transmittance = exp(-k x summed opacity).
        intensity: f32 = 10.0 => num(0, 50, "");
        /// Deep opacity map layers.
        layers: u32 = 4 => num(1, 8, "count");
        /// Depth of the first layer as a fraction of the hair's depth extent from the light; layer i ends at (2^(i+1) - 1) x this (the seed's {1, 3, 7} x 0.0005).
        layer_size: f32 = 0.02 => num(1e-5, 1, "fraction of depth extent");
        /// Light map width and height, texels, or auto: from the hair's size on screen every frame, at most 1.5 texels across the hair per pixel across it on the image (a power of two, 128 to 4096; --explain says what it chose and why). A fixed size is the density over the scene's whole cone: with shadows.fit the map keeps only its fitted window's texels at that density (or sparser, at most 1.5 texels across the visible hair per image pixel), so fitting never costs more than the whole cone. Default 1024, not auto: on the ancestor's shot auto chooses 1024 as well (comb render --explain), and auto's size steps by 2x as the hair's size on screen crosses a power of two, which doubles the PCF footprint in the scene, so a dolly's shadows would change softness in steps; a fixed size keeps them over a shot.
        map_size: MapSize = MapSize::Fixed(1024) => num(16, 8192, "pixels");
        /// Fit the light's frustum to what the frame's visible pixels read (the drawn hair and the scalp inside the camera's view, off centre): every texel where one is read. false: the cone of the whole scene's bounding sphere, the same window whatever the camera (maps that do not move with the camera over a shot).
        fit: bool = true => other;
        /// Percentage-closer filtering radius: (2r + 1)^2 texels are averaged.
        pcf_radius: u32 = 1 => num(0, 3, "texels");
        /// The light's passes (Z0, opacity) draw every n-th strand vertex (and always the tip), and hair looks up its transmittance at those vertices, interpolating between: 1/n of the light's triangles and lookups, a coarser polyline in maps that PCF blurs anyway. 1 is every vertex (the many_layers method always is); 2, the default, measured shadow RMSE 0.0179 against 0.0169 and beauty RMSE 7e-4 against 1, for 30 % less light-pass time and 40 % less lookup time (docs/TRADEOFFS.md).
        vertex_step: u32 = 2 => num(1, 8, "vertices");
        /// Who rasterizes the light's Z0 and opacity maps: the hardware passes or compute passes (deep_opacity only; many_layers always takes the hardware passes). Auto: compute for maps up to 2048² (the size after `shadows.fit`) where the device has 64-bit atomics; on lavapipe compute measured faster up to 2048², even at 2896² and 2x slower at 4096².
        raster: Raster = Raster::Auto => other;
    }
}

section! {
    /// Level of detail and culling: draw only what the shot can show (docs/TRADEOFFS.md measures it). Strands are laid out in a fixed rank order, so any fraction is a uniform sample and a larger fraction only adds strands; the strands kept are widened to carry the dropped ones' coverage (a sub-pixel strand of alpha a kept 1 time in n draws with alpha n x a, Cook et al. 2007), so coverage, brightness and the light maps stay where they were.
    pub struct Lod in lod {
        /// auto: keep as many strands as the hair's size on screen needs (all of them when it spans `screen_size` of the image, else falling with the square of its size, and never fewer than `strands_per_pixel` over its footprint) and skip vertices on segments shorter than `segment_px`; off: every strand and vertex.
        mode: LodMode = LodMode::Auto => other;
        /// log2 of a multiplier of the strands kept: +1 keeps twice as many, -1 half.
        bias: f32 = 0.0 => num(-8, 8, "log2");
        /// Hair whose bounds span at least this fraction of the image height is drawn whole (a close-up changes nothing); smaller hair keeps (size / this)^2 of its strands, unless the density rule keeps more.
        screen_size: f32 = 0.5 => num(0.001, 100, "fraction of the image height");
        /// Never fewer strands than this over each pixel of the hair's footprint (the default hairball has about 2.9 at its own distance and 23 at eight times it).
        strands_per_pixel: f32 = 4.0 => num(0.5, 1024, "strands per pixel");
        /// Strands just past the kept fraction fade out over this share of it, so a dolly never pops.
        fade: f32 = 0.25 => num(0, 1, "fraction of the kept strands");
        /// Never keep fewer than this fraction of the strands.
        min_fraction: f32 = 0.01 => num(1e-6, 1, "fraction");
        /// Longest drawn ribbon segment at the hair's nearest depth: consecutive strand vertices closer than this on screen are skipped (always the root and the tip).
        segment_px: f32 = 4.0 => num(0.25, 64, "pixels");
        /// Largest distance a skipped vertex may lie from the drawn chord (curvature is kept).
        chord_px: f32 = 0.5 => num(0.01, 16, "pixels");
        /// Skip strands whose bounds lie outside the view (the light's passes: outside the light's), and (with `occlusion`) strands wholly behind the opaque scalp. Exact: no visible pixel changes.
        cull: bool = true => other;
        /// With `cull`: strands whose bounds lie wholly behind the scalp (tested against a depth pyramid of the scalp's depth, after the scalp pass) skip the camera's hair passes; the light's passes still draw them, so they still shadow. Exact: no visible pixel changes. Off: only the view's bounds cull (the bench measures the pyramid's cost and gain with it).
        occlusion: bool = true => other;
    }
}

section! {
    /// Crowds: the same groom placed several times, sharing one bake and one interpolation; each placement has its own level of detail and culling, and all of them share the light's maps (so heads shadow each other).
    pub struct Crowd in crowd {
        /// Where the groom stands: [(translate: (x, y, z), rotate: (x, y, z), scale: s), ...], rotate in degrees applied x, then y, then z (as scalp.rotate), scale uniform (0.001 ..= 1000); at most 10,000. Empty: once, where the file puts it.
        instances: Vec<Instance> = Vec::new() => other;
    }
}

section! {
    /// What `comb render` produces.
    pub struct Outputs in outputs {
        /// Image width.
        width: u32 = 1920 => num(1, 16384, "pixels");
        /// Image height.
        height: u32 = 1080 => num(1, 16384, "pixels");
        /// EXR parts to write: beauty, alpha, depth, peel.N, opacity.N, shadow, exact (the exact composite; was `reference`), crypto_guide, crypto_group, crypto_strand (Cryptomatte mattes from the exact fragments), and deep (a separate deep EXR: `--deep FILE`, else OUT.deep.exr beside the EXR).
        layers: Vec<String> = vec!["beauty".to_string(), "depth".to_string()] => other;
        /// Where the deep EXR's samples come from: every fragment (exact: the fragment lists; flattens to the exact composite) or the depth peel's transparency.layers nearest (peel: no extra hair pass; flattens to the depth_peel beauty).
        deep_source: DeepSource = DeepSource::Exact => other;
        /// Compression of the deep EXR (OpenEXR reads these three for deep data): zips (zlib per scanline, the default: docs/TRADEOFFS.md measures the sizes), rle or none.
        deep_compression: DeepCompression = DeepCompression::Zips => other;
        /// Most IDs a crypto_* layer keeps per pixel, ranked by coverage (a frame writes as many ranks as its most crowded pixel needs, up to this, rounded up to even); coverage past the last rank is reported, never silently dropped.
        matte_ranks: u32 = 64 => num(2, 256, "IDs per pixel");
    }
}

section! {
    /// Guide dynamics: the styled guides simulated over a frame range (position-based, on the GPU), pulled back toward their styled shape, under gravity and wind, kept out of the scalp. Off: the hair is the bake's styled pose at every frame.
    pub struct Dynamics in dynamics {
        /// Simulate the guides (the strands follow them through interpolation).
        enabled: bool = false => other;
        /// Pull of every guide vertex toward its styled position in the head's frame, per step of 1/192 s (converted to the actual step, so sub-steps and fps do not change it; 0: none, 1: rigid).
        global_stiffness: f32 = 0.02 => num(0, 1, "");
        /// Pull of every segment toward its styled direction relative to its parent segment, per step of 1/192 s (keeps the style).
        local_stiffness: f32 = 0.3 => num(0, 1, "");
        /// Velocity lost per second (0: none).
        damping: f32 = 2.0 => num(0, 100, "per second");
        /// Sub-steps per frame (a fast turn needs more: nothing moves farther than a collision margin per sub-step).
        substeps: u32 = 8 => num(1, 256, "count");
        /// Frames per second of the animation: the time step is 1 / (fps x substeps).
        fps: f32 = 24.0 => num(1, 1000, "frames per second");
        /// Gravity.
        gravity: [f32; 3] = [0.0, -9.81, 0.0] => num(-1000, 1000, "scene units per second squared");
        /// Mean wind velocity (the air the hair is dragged toward).
        wind: [f32; 3] = [0.0, 0.0, 0.0] => num(-1000, 1000, "scene units per second");
        /// Gusts: the wind's speed varies by up to this fraction, smoothly, deterministically in time (0: steady).
        gust_strength: f32 = 0.0 => num(0, 10, "fraction of the wind");
        /// How often the gusts change.
        gust_frequency: f32 = 0.5 => num(0, 100, "hertz");
        /// Drag toward the wind's velocity per second.
        drag: f32 = 1.0 => num(0, 1000, "per second");
        /// Distance kept between hair and scalp (the signed distance field of the mesh).
        collision_margin: f32 = 0.01 => num(0, 1, "scene units");
        /// Tangential velocity lost on contact with the scalp (0: slides freely, 1: sticks).
        friction: f32 = 0.3 => num(0, 1, "");
        /// A simulation cache (`comb simulate -o FILE.usdc` or `FILE.usda`, relative to the groom file): frames take their guides from it instead of simulating. None simulates.
        cache: Option<String> = None => other;
    }
}

section! {
    /// Frame-range animation (`comb render --frames`, `comb farm`): frame f is a pure function of the groom and f. A render without `--frames` is the groom as written.
    pub struct Animation in animation {
        /// The frame at which the turntable and the light orbit start: there the camera and light are where the file puts them.
        start_frame: u32 = 1 => num(0, 1000000, "frame");
        /// Frames one turn takes: frame start_frame + period_frames has turned by turntable_degrees (and light_orbit_degrees), so a 360 degree turn over frames 1-120 never shows the same view twice.
        period_frames: u32 = 120 => num(1, 1000000, "frames");
        /// Camera yaw added per period (360: a turntable; 0: off), about camera.target; the yaw is wrapped into -180 ..= 180.
        turntable_degrees: f32 = 0.0 => num(-3600, 3600, "degrees");
        /// The light turned about the vertical axis through camera.target per period (0: off).
        light_orbit_degrees: f32 = 0.0 => num(-3600, 3600, "degrees");
        /// Keyed values of numeric fields: [(path: "light.intensity", frame: 1, value: 1.0, interp: smooth), ...]; value is a number or a tuple, interp (linear, smooth) says how it moves to the path's next key; before the first key and after the last it holds. Every path must be a numeric `comb schema` field (not animation.* or outputs.*), every value inside its range.
        keys: Vec<Key> = Vec::new() => other;
    }
}

impl Camera {
    /// The orbit camera's eye: `distance` from `target`, yawed about +Y (0 looks down -Z) and pitched up from the horizon.
    pub fn eye(&self) -> glam::Vec3 {
        let (yaw, pitch) = (self.yaw.to_radians(), self.pitch.to_radians());
        let dir = glam::Vec3::new(pitch.cos() * yaw.sin(), pitch.sin(), pitch.cos() * yaw.cos());
        glam::Vec3::from(self.target) + dir * self.distance
    }
}

/// Most placements `crowd.instances` holds.
pub const MAX_INSTANCES: usize = 10_000;

/// One placement of the groom in a crowd: `(translate: (x, y, z), rotate: (x, y, z), scale: s)`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Instance {
    /// Translation, scene units.
    #[serde(default)]
    pub translate: [f32; 3],
    /// Rotation in degrees about x, then y, then z.
    #[serde(default)]
    pub rotate: [f32; 3],
    /// Uniform scale.
    #[serde(default = "unit_scale")]
    pub scale: f32,
}

fn unit_scale() -> f32 {
    1.0
}

impl Default for Instance {
    fn default() -> Self {
        Instance {
            translate: [0.0; 3],
            rotate: [0.0; 3],
            scale: 1.0,
        }
    }
}

impl Instance {
    /// Object to world: scale, then rotate (x, then y, then z), then translate.
    pub fn matrix(&self) -> glam::Mat4 {
        let [x, y, z] = self.rotate.map(f32::to_radians);
        let rotation = glam::Quat::from_rotation_z(z) * glam::Quat::from_rotation_y(y) * glam::Quat::from_rotation_x(x);
        glam::Mat4::from_scale_rotation_translation(
            glam::Vec3::splat(self.scale),
            rotation.normalize(),
            self.translate.into(),
        )
    }
}

impl Crowd {
    /// Every placement: the file's, or the groom once where it stands.
    pub fn placements(&self) -> Vec<Instance> {
        if self.instances.is_empty() {
            vec![Instance::default()]
        } else {
            self.instances.clone()
        }
    }
}

impl Strands {
    /// Strands drawn per guide: `per_guide`, or 1 when it is 0 (the curves are the strands, each drawn once as it is).
    pub fn drawn_per_guide(&self) -> u32 {
        self.per_guide.max(1)
    }
}

/// A whole groom: everything from scalp to outputs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Groom {
    /// File format version; must be [`GROOM_VERSION`].
    pub version: u32,
    /// Optional hair-type preset applied before the file's own strand values are read.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hair_type: Option<HairType>,
    /// Optional quality preset (preview, lookdev, final) applied before the file's own values are read.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub preset: Option<Preset>,
    /// Scalp mesh and hair map.
    #[serde(default)]
    pub scalp: Scalp,
    /// Guide placement.
    #[serde(default)]
    pub guides: Guides,
    /// Strand interpolation.
    #[serde(default)]
    pub strands: Strands,
    /// Per-strand variation of the look.
    #[serde(default)]
    pub variation: Variation,
    /// Styling: cut and length variation (bake).
    #[serde(default)]
    pub length: Length,
    /// Styling: comb direction (bake).
    #[serde(default)]
    pub comb: Comb,
    /// Styling: gravity (bake).
    #[serde(default)]
    pub gravity: Gravity,
    /// Styling: scalp collision (bake).
    #[serde(default)]
    pub collision: Collision,
    /// Styling: clump (interpolation).
    #[serde(default)]
    pub clump: Clump,
    /// Styling: curl (interpolation).
    #[serde(default)]
    pub curl: Curl,
    /// Styling: frizz (interpolation).
    #[serde(default)]
    pub frizz: Frizz,
    /// Shading.
    #[serde(default)]
    pub shading: Shading,
    /// Light.
    #[serde(default)]
    pub light: Light,
    /// Camera.
    #[serde(default)]
    pub camera: Camera,
    /// Transparency.
    #[serde(default)]
    pub transparency: Transparency,
    /// Shadows.
    #[serde(default)]
    pub shadows: Shadows,
    /// Level of detail and culling.
    #[serde(default)]
    pub lod: Lod,
    /// Crowds: the groom placed several times.
    #[serde(default)]
    pub crowd: Crowd,
    /// Outputs.
    #[serde(default)]
    pub outputs: Outputs,
    /// Guide dynamics.
    #[serde(default)]
    pub dynamics: Dynamics,
    /// Animation over a frame range.
    #[serde(default)]
    pub animation: Animation,
}

impl Default for Groom {
    fn default() -> Self {
        Groom {
            version: GROOM_VERSION,
            hair_type: None,
            preset: None,
            scalp: Scalp::default(),
            guides: Guides::default(),
            strands: Strands::default(),
            variation: Variation::default(),
            length: Length::default(),
            comb: Comb::default(),
            gravity: Gravity::default(),
            collision: Collision::default(),
            clump: Clump::default(),
            curl: Curl::default(),
            frizz: Frizz::default(),
            shading: Shading::default(),
            light: Light::default(),
            camera: Camera::default(),
            transparency: Transparency::default(),
            shadows: Shadows::default(),
            lod: Lod::default(),
            crowd: Crowd::default(),
            outputs: Outputs::default(),
            dynamics: Dynamics::default(),
            animation: Animation::default(),
        }
    }
}

/// `f()` of every section, in file order, concatenated.
macro_rules! every_section {
    ($f:ident) => {
        [
            Scalp::$f(),
            Guides::$f(),
            Strands::$f(),
            Variation::$f(),
            Length::$f(),
            Comb::$f(),
            Gravity::$f(),
            Collision::$f(),
            Clump::$f(),
            Curl::$f(),
            Frizz::$f(),
            Shading::$f(),
            Light::$f(),
            Camera::$f(),
            Transparency::$f(),
            Shadows::$f(),
            Lod::$f(),
            Crowd::$f(),
            Outputs::$f(),
            Dynamics::$f(),
            Animation::$f(),
        ]
        .concat()
    };
}

/// Every field of the schema, in file order.
pub fn fields() -> &'static [FieldSpec] {
    static FIELDS: OnceLock<Vec<FieldSpec>> = OnceLock::new();
    FIELDS.get_or_init(|| {
        let mut all = vec![FieldSpec {
            path: "hair_type",
            ty: "Option<HairType>".into(),
            default: "None".into(),
            range: None,
            unit: "",
            doc: "Hair-type preset (thesis 5.2); sets strands.max_length and strands.noise_amplitude unless the file sets them.".into(),
            choices: HairType::CHOICES,
            renamed: &[],
            get: None,
            set: None,
            integer: false,
        }, FieldSpec {
            path: "preset",
            ty: "Option<Preset>".into(),
            default: "None".into(),
            range: None,
            unit: "",
            doc: "Quality preset chosen from the measured Pareto front (docs/TRADEOFFS.md); sets transparency, shadow, shading-rate and vertex fields unless the file sets them.".into(),
            choices: Preset::CHOICES,
            renamed: &[],
            get: None,
            set: None,
            integer: false,
        }];
        all.extend(every_section!(field_specs));
        all
    })
}

/// Fields still read under an old name, as (old path, new path): `transparency.reference_budget` is
/// `transparency.exact_budget` now.
pub fn renamed_fields() -> &'static [(&'static str, &'static str)] {
    static RENAMED_FIELDS: OnceLock<Vec<(&'static str, &'static str)>> = OnceLock::new();
    RENAMED_FIELDS.get_or_init(|| every_section!(renamed_fields))
}

/// The field with this dotted path.
pub fn field(path: &str) -> Option<&'static FieldSpec> {
    fields().iter().find(|f| f.path == path)
}

/// Section names, as written in RON.
pub const SECTIONS: &[&str] = &[
    "scalp",
    "guides",
    "strands",
    "length",
    "comb",
    "gravity",
    "collision",
    "clump",
    "curl",
    "frizz",
    "shading",
    "light",
    "camera",
    "transparency",
    "shadows",
    "lod",
    "crowd",
    "outputs",
    "animation",
];
