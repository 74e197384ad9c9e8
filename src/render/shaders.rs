//! Shader sources: the WGSL files under shaders/ (embedded at build time) in, one composed module source per stage out.
//!
//! WGSL has no includes: each stage is the shared files followed by the stage's own
//! file, concatenated here. Tests validate every composed stage with naga.

/// shaders/shared/types.wgsl
pub const TYPES: &str = include_str!("../../shaders/shared/types.wgsl");
/// shaders/shared/hash.wgsl
pub const HASH: &str = include_str!("../../shaders/shared/hash.wgsl");
/// Strand level of detail and culling (src/twin/lod.rs).
pub const LOD: &str = include_str!("../../shaders/shared/lod.wgsl");
/// shaders/interpolate.wgsl
pub const INTERPOLATE: &str = include_str!("../../shaders/interpolate.wgsl");
/// shaders/ribbon.wgsl
pub const RIBBON: &str = include_str!("../../shaders/ribbon.wgsl");
/// shaders/ribbon_geometry.wgsl (the ribbon corners and their shading inputs, shared by the raster and compute hair passes)
pub const RIBBON_GEOMETRY: &str = include_str!("../../shaders/ribbon_geometry.wgsl");
/// shaders/compute_raster.wgsl
pub const COMPUTE_RASTER: &str = include_str!("../../shaders/compute_raster.wgsl");
/// shaders/shadow_layers.wgsl (layer boundaries and light depths, shared by the lookup and both opacity passes)
pub const SHADOW_LAYERS: &str = include_str!("../../shaders/shadow_layers.wgsl");
/// shaders/shadow_lookup.wgsl
pub const SHADOW_LOOKUP: &str = include_str!("../../shaders/shadow_lookup.wgsl");
/// shaders/shadow_strands.wgsl
pub const SHADOW_STRANDS: &str = include_str!("../../shaders/shadow_strands.wgsl");
/// shaders/fragment_lists.wgsl (the exact transparency's resolve: sort each pixel's list, composite)
pub const FRAGMENT_LISTS: &str = include_str!("../../shaders/fragment_lists.wgsl");
/// shaders/scalp.wgsl
pub const SCALP: &str = include_str!("../../shaders/scalp.wgsl");
/// shaders/shading/common.wgsl
pub const SHADING_COMMON: &str = include_str!("../../shaders/shading/common.wgsl");
/// shaders/shading/kajiya_kay.wgsl
pub const KAJIYA_KAY: &str = include_str!("../../shaders/shading/kajiya_kay.wgsl");
/// shaders/shading/seed_marschner.wgsl
pub const SEED_MARSCHNER: &str = include_str!("../../shaders/shading/seed_marschner.wgsl");
/// shaders/shading/physical.wgsl
pub const PHYSICAL: &str = include_str!("../../shaders/shading/physical.wgsl");
/// shaders/shading/dual.wgsl (dual scattering for the physical model; reads the frame uniforms' table)
pub const DUAL: &str = include_str!("../../shaders/shading/dual.wgsl");
/// shaders/shading/hair.wgsl (one hair point's radiance from the frame uniforms)
pub const SHADING_HAIR: &str = include_str!("../../shaders/shading/hair.wgsl");
/// shaders/simulate.wgsl (the guide dynamics; its own structs)
pub const SIMULATE: &str = include_str!("../../shaders/simulate.wgsl");
/// shaders/shade_strands.wgsl
pub const SHADE_STRANDS: &str = include_str!("../../shaders/shade_strands.wgsl");
/// shaders/occlusion.wgsl (the scalp's depth pyramid and the strands' occlusion test)
pub const OCCLUSION: &str = include_str!("../../shaders/occlusion.wgsl");
/// shaders/shading/eval.wgsl (compute shader evaluating the models on a grid, for the CPU-twin test)
pub const SHADING_EVAL: &str = include_str!("../../shaders/shading/eval.wgsl");

/// The shading library: common helpers then the three models.
pub fn shading_library() -> String {
    [SHADING_COMMON, KAJIYA_KAY, SEED_MARSCHNER, PHYSICAL].join("\n")
}

/// A composed shader module: one per GPU stage (the file it ends with names it).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Stage {
    /// passes/interpolate.rs
    Interpolate,
    /// ribbon.rs: every raster hair pass
    Ribbon,
    /// compute_raster.rs: the compute peel and light maps
    ComputeRaster,
    /// passes/shade.rs
    ShadeStrands,
    /// passes/scalp.rs
    Scalp,
    /// passes/fragment_lists.rs: the resolve
    FragmentLists,
    /// passes/shadow_lookup.rs
    ShadowStrands,
    /// the shading models on a grid, for the CPU-twin test
    ShadingEval,
    /// passes/simulate.rs: the guide dynamics
    Simulate,
    /// passes/occlusion.rs: the depth pyramid and the strands' occlusion test
    Occlusion,
}

impl Stage {
    /// Every stage.
    pub const ALL: [Stage; 10] = [
        Stage::Interpolate,
        Stage::Ribbon,
        Stage::ComputeRaster,
        Stage::ShadeStrands,
        Stage::Scalp,
        Stage::FragmentLists,
        Stage::ShadowStrands,
        Stage::ShadingEval,
        Stage::Simulate,
        Stage::Occlusion,
    ];

    /// The stage's name (its last file's stem; the module's label).
    pub fn name(self) -> &'static str {
        match self {
            Stage::Interpolate => "interpolate",
            Stage::Ribbon => "ribbon",
            Stage::ComputeRaster => "compute_raster",
            Stage::ShadeStrands => "shade_strands",
            Stage::Scalp => "scalp",
            Stage::FragmentLists => "fragment_lists",
            Stage::ShadowStrands => "shadow_strands",
            Stage::ShadingEval => "shading_eval",
            Stage::Simulate => "simulate",
            Stage::Occlusion => "occlusion",
        }
    }

    /// The composed source: the shared files, then the stage's own.
    pub fn source(self) -> String {
        match self {
            // The physical model's colour fit turns a guide's own colour into absorption.
            Stage::Interpolate => [TYPES, HASH, SHADING_COMMON, PHYSICAL, INTERPOLATE].join("\n"),
            Stage::Ribbon => [
                TYPES,
                &shading_library(),
                DUAL,
                SHADING_HAIR,
                SHADOW_LAYERS,
                SHADOW_LOOKUP,
                LOD,
                RIBBON_GEOMETRY,
                RIBBON,
            ]
            .join("\n"),
            Stage::ComputeRaster => [
                TYPES,
                &shading_library(),
                DUAL,
                SHADING_HAIR,
                SHADOW_LAYERS,
                LOD,
                RIBBON_GEOMETRY,
                COMPUTE_RASTER,
            ]
            .join("\n"),
            Stage::ShadeStrands => [TYPES, &shading_library(), DUAL, SHADING_HAIR, LOD, SHADE_STRANDS].join("\n"),
            Stage::Scalp => [TYPES, SHADOW_LAYERS, SHADOW_LOOKUP, SCALP].join("\n"),
            Stage::FragmentLists => FRAGMENT_LISTS.to_string(),
            Stage::ShadowStrands => [TYPES, SHADOW_LAYERS, SHADOW_LOOKUP, LOD, SHADOW_STRANDS].join("\n"),
            Stage::ShadingEval => [&shading_library(), SHADING_EVAL].join("\n"),
            Stage::Simulate => SIMULATE.to_string(),
            Stage::Occlusion => [TYPES, LOD, OCCLUSION].join("\n"),
        }
    }
}

/// Every stage by name, composed.
pub fn stages() -> Vec<(&'static str, String)> {
    Stage::ALL.iter().map(|s| (s.name(), s.source())).collect()
}

/// Create a shader module for a stage.
pub fn module(device: &wgpu::Device, stage: Stage) -> wgpu::ShaderModule {
    device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(stage.name()),
        source: wgpu::ShaderSource::Wgsl(stage.source().into()),
    })
}
