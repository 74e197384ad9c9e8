//! Shader sources: the WGSL files under shaders/ (embedded at build time) in, one composed module source per stage out.
//!
//! WGSL has no includes: each stage is the shared files followed by the stage's own
//! file, concatenated here. Tests validate every composed stage with naga.

/// shaders/shared/types.wgsl
pub const TYPES: &str = include_str!("../../shaders/shared/types.wgsl");
/// shaders/shared/hash.wgsl
pub const HASH: &str = include_str!("../../shaders/shared/hash.wgsl");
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
/// shaders/reference_resolve.wgsl
pub const REFERENCE_RESOLVE: &str = include_str!("../../shaders/reference_resolve.wgsl");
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
/// shaders/shading/hair.wgsl (one hair point's radiance from the frame uniforms)
pub const SHADING_HAIR: &str = include_str!("../../shaders/shading/hair.wgsl");
/// shaders/shade_strands.wgsl
pub const SHADE_STRANDS: &str = include_str!("../../shaders/shade_strands.wgsl");
/// shaders/shading/eval.wgsl (compute shader evaluating the models on a grid, for the CPU-twin test)
pub const SHADING_EVAL: &str = include_str!("../../shaders/shading/eval.wgsl");

/// The shading library: common helpers then the three models.
pub fn shading_library() -> String {
    [SHADING_COMMON, KAJIYA_KAY, SEED_MARSCHNER, PHYSICAL].join("\n")
}

/// Every stage by name, composed.
pub fn stages() -> Vec<(&'static str, String)> {
    vec![
        ("interpolate", [TYPES, HASH, INTERPOLATE].join("\n")),
        ("ribbon", [TYPES, &shading_library(), SHADING_HAIR, SHADOW_LAYERS, SHADOW_LOOKUP, RIBBON_GEOMETRY, RIBBON].join("\n")),
        ("compute_raster", [TYPES, &shading_library(), SHADING_HAIR, SHADOW_LAYERS, RIBBON_GEOMETRY, COMPUTE_RASTER].join("\n")),
        ("shade_strands", [TYPES, &shading_library(), SHADING_HAIR, SHADE_STRANDS].join("\n")),
        ("scalp", [TYPES, SHADOW_LAYERS, SHADOW_LOOKUP, SCALP].join("\n")),
        ("reference_resolve", REFERENCE_RESOLVE.to_string()),
        ("shadow_strands", [TYPES, SHADOW_LAYERS, SHADOW_LOOKUP, SHADOW_STRANDS].join("\n")),
        ("shading_eval", [&shading_library(), SHADING_EVAL].join("\n")),
    ]
}

/// The composed source of one stage.
pub fn stage(name: &str) -> String {
    stages().into_iter().find(|(n, _)| *n == name).map(|(_, s)| s).unwrap_or_else(|| panic!("no shader stage {name}"))
}

/// Create a shader module for a stage.
pub fn module(device: &wgpu::Device, name: &'static str) -> wgpu::ShaderModule {
    device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(name),
        source: wgpu::ShaderSource::Wgsl(stage(name).into()),
    })
}
