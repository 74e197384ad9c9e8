//! GPU structs shared with shaders/shared/types.wgsl: Rust values in, bytes with the WGSL layout out. A test checks every size and offset with naga.

use bytemuck::{Pod, Zeroable};

/// Parameters of one interpolation dispatch (one chunk of strands). Keep in sync with `InterpolateUniforms` in types.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct InterpolateUniforms {
    /// Number of guides.
    pub guide_count: u32,
    /// Strands per guide.
    pub strands_per_guide: u32,
    /// Vertices per strand.
    pub vertices: u32,
    /// Control points per guide.
    pub control_points: u32,
    /// Hash seed.
    pub seed: u32,
    /// Global index of this chunk's first strand.
    pub first_strand: u32,
    /// Strands in this chunk.
    pub strand_count: u32,
    /// 0: clump mode (strands around one guide); 1: blend mode (strands blend the guides of their `BlendStrand`).
    pub mode: u32,
    /// Offset disc radius.
    pub spread: f32,
    /// Noise amplitude (fraction of length).
    pub noise_amplitude: f32,
    /// Noise cycles per strand.
    pub noise_frequency: f32,
    /// Strand root radius.
    pub radius: f32,
    /// Clump pull at the tip (0: off).
    pub clump_strength: f32,
    /// Clump profile exponent.
    pub clump_shape: f32,
    /// Curl helix radius (0: off).
    pub curl_radius: f32,
    /// Curl turns per strand.
    pub curl_frequency: f32,
    /// Fraction of the length over which the curl grows.
    pub curl_start: f32,
    /// Per-strand share of the curl phase.
    pub curl_phase_variation: f32,
    /// Frizz at the tip, fraction of the guide length (0: off).
    pub frizz_amplitude: f32,
    /// Frizz cycles per strand.
    pub frizz_frequency: f32,
    /// The strands' linear colour (a guide with its own colour replaces it).
    pub base_color: [f32; 3],
    /// Brightness variation of the colour (`strands.color_variation`).
    pub color_variation: f32,
    /// The physical model's absorption of `base_color` (the groom's absorption source).
    pub sigma_a: [f32; 3],
    /// Random melanin: a strand's absorption is scaled by 1 + 2 (u - 0.5) x this.
    pub melanin_variation: f32,
    /// Linear colour of the grey strands.
    pub grey_color: [f32; 3],
    /// Fraction of grey strands.
    pub grey_fraction: f32,
    /// Absorption of the grey strands.
    pub grey_sigma_a: [f32; 3],
    /// Random roughness: a strand's roughness is scaled by 1 + 2 (u - 0.5) x this.
    pub roughness_variation: f32,
    /// The physical model's azimuthal roughness (a guide's own colour becomes absorption with it).
    pub beta_n: f32,
    /// 1: the guides carry a look along them (`point_looks`: colour and roughness per control point) and every strand
    /// vertex gets its own `VertexLook`; 0: the look is per strand only (nothing is written per vertex).
    pub vertex_look: u32,
    /// The chunk's first strand this dispatch writes (a frame fills the prefix of the rank order it draws, continuing
    /// where the last one stopped); `strand_count` is where it stops.
    pub first_local: u32,
    /// Padding.
    pub _pad2: u32,
}

/// One blend-mode strand: its root, normal and UV, the three guides it blends and their weights. Keep in sync with
/// `BlendStrand` in types.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct BlendStrand {
    /// Root position.
    pub root: [f32; 3],
    /// Weight of the first guide.
    pub w0: f32,
    /// Unit root normal.
    pub normal: [f32; 3],
    /// Weight of the second guide.
    pub w1: f32,
    /// Root UV.
    pub uv: [f32; 2],
    /// Weight of the third guide.
    pub w2: f32,
    /// Padding.
    pub _pad0: u32,
    /// The three guides (the fourth is padding).
    pub guides: [u32; 4],
}

/// One guide's root frame. Keep in sync with `Guide` in types.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct Guide {
    /// Root position.
    pub root: [f32; 3],
    /// Guide length.
    pub length: f32,
    /// Unit root normal.
    pub normal: [f32; 3],
    /// Root radius of this guide's strands (an imported file's widths / 2); negative: the uniforms' radius.
    pub radius: f32,
    /// Linear colour of this guide's strands (an imported file's colour); a negative first component: the uniforms'.
    pub color: [f32; 3],
    /// Multiplier of this guide's strands' roughness (an imported file's `groom_roughness` at the root; 1 without).
    pub roughness: f32,
}

/// One interpolated vertex. Keep in sync with `StrandVertex` in types.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct StrandVertex {
    /// Position.
    pub position: [f32; 3],
    /// The ribbon's radius here, when its strand's `vertex_radius` is 1 (else 0, unwritten: the taper is drawn).
    pub radius: f32,
    /// Unit tangent, root to tip.
    pub tangent: [f32; 3],
    /// Padding.
    pub _pad1: f32,
}

/// A strand's look at one of its vertices, when its guides carry one along them (an imported file's colour or roughness
/// per control point): the per-strand look's channel (`StrandAttr`'s colour, absorption and roughness) at that vertex,
/// before the root-to-tip change. Keep in sync with `VertexLook` in types.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct VertexLook {
    /// Linear colour (Kajiya-Kay, seed Marschner).
    pub color: [f32; 3],
    /// Multiplier of the shading model's roughness.
    pub roughness: f32,
    /// The physical model's absorption.
    pub sigma_a: [f32; 3],
    /// Padding.
    pub _pad0: f32,
}

/// Per-strand attributes: the strand's size and its look (the colour and roughness channel every shading model reads).
/// Keep in sync with `StrandAttr` in types.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct StrandAttr {
    /// Root radius.
    pub radius: f32,
    /// Multiplier of the shading model's roughness (1: the groom's).
    pub roughness: f32,
    /// Root UV.
    pub root_uv: [f32; 2],
    /// Linear colour at the root (Kajiya-Kay, seed Marschner).
    pub color: [f32; 3],
    /// 1: each vertex carries its own radius (`StrandVertex::radius`); 0: `radius` tapers linearly to 0 at the tip.
    pub vertex_radius: u32,
    /// The physical model's absorption at the root.
    pub sigma_a: [f32; 3],
    /// Its normalized rank, (slot + 0.5) / strands: the level of detail keeps the lowest (src/twin/lod.rs).
    pub lod_rank: f32,
    /// Its bounding sphere: centre and radius (every vertex, grown by the widest radius), which culling tests.
    pub bounds: [f32; 4],
}

/// One placement of a chunk of strands in a frame (group 1 of every strand pass, beside the chunk's buffers): object to
/// world, and the strands' level of detail there. Keep in sync with `StrandInstance` in types.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct StrandInstance {
    /// Object to world (scale, rotation, translation).
    pub model: [[f32; 4]; 4],
    /// Its uniform scale (radii and bounds grow by it).
    pub scale: f32,
    /// Ranks below this are drawn whole (src/twin/lod.rs `Thinning`; 1: every strand).
    pub lod_fraction: f32,
    /// The fade above `lod_fraction`, in rank (0: a hard cut).
    pub lod_fade: f32,
    /// Every drawn strand's optical depth is multiplied by its fade weight and this.
    pub lod_scale: f32,
    /// Strand vertices between two drawn ribbon vertices (the larger of this and the frame's `vertex_step`).
    pub vertex_step: u32,
    /// Padding.
    pub _pad0: u32,
    /// Padding.
    pub _pad1: u32,
    /// Padding.
    pub _pad2: u32,
}

impl StrandInstance {
    /// `model` with the thinning (kept fraction, fade, carried scale: src/twin/lod.rs `Thinning`), drawing every
    /// `vertex_step`-th vertex.
    pub fn new(
        model: glam::Mat4,
        scale: f32,
        (fraction, fade, carried): (f32, f32, f32),
        vertex_step: u32,
    ) -> StrandInstance {
        StrandInstance {
            model: model.to_cols_array_2d(),
            scale,
            lod_fraction: fraction,
            lod_fade: fade,
            lod_scale: carried,
            vertex_step: vertex_step.max(1),
            _pad0: 0,
            _pad1: 0,
            _pad2: 0,
        }
    }
}

impl Default for StrandInstance {
    fn default() -> Self {
        StrandInstance::new(glam::Mat4::IDENTITY, 1.0, (1.0, 0.0, 1.0), 1)
    }
}

/// Per-frame camera, light and shading values. Keep in sync with `FrameUniforms` in types.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct FrameUniforms {
    /// Projection x view.
    pub view_proj: [[f32; 4]; 4],
    /// World to view.
    pub view: [[f32; 4]; 4],
    /// Camera position (world).
    pub camera_position: [f32; 3],
    /// Focal length in pixels (height / (2 tan(fov / 2))).
    pub focal_px: f32,
    /// Light position (world).
    pub light_position: [f32; 3],
    /// Light intensity.
    pub light_intensity: f32,
    /// Light colour (linear).
    pub light_color: [f32; 3],
    /// Strand opacity.
    pub opacity: f32,
    /// The scalp's linear colour (its material's baseColor factor, or scalp.color); its texture multiplies it.
    pub scalp_color: [f32; 3],
    /// Root-to-tip colour change at the tip (0: off).
    pub tip_blend: f32,
    /// Viewport size in pixels.
    pub viewport: [f32; 2],
    /// Vertices per strand.
    pub vertices: u32,
    /// Padding (the shading model is a pipeline constant: see shaders/shading/hair.wgsl).
    pub _pad_model: u32,
    /// Ambient weight.
    pub ka: f32,
    /// Diffuse weight.
    pub kd: f32,
    /// Specular weight.
    pub ks: f32,
    /// Kajiya-Kay exponent.
    pub kajiya_kay_p: f32,
    /// Seed Marschner alpha_R (degrees).
    pub alpha_r_deg: f32,
    /// Seed Marschner beta_R.
    pub beta_r: f32,
    /// Physical longitudinal roughness.
    pub beta_m: f32,
    /// Physical azimuthal roughness.
    pub beta_n: f32,
    /// Physical absorption coefficient.
    pub sigma_a: [f32; 3],
    /// Physical scale tilt (degrees).
    pub alpha_deg: f32,
    /// Physical index of refraction.
    pub eta: f32,
    /// Strands narrower than this many pixels are widened to it, alpha scaled by coverage.
    pub min_width_px: f32,
    /// 1 when hair and scalp look up the deep opacity maps.
    pub shadow_enabled: u32,
    /// Deep opacity map layers.
    pub shadow_layers: u32,
    /// The light's projection x view (the shadow maps' camera).
    pub light_view_proj: [[f32; 4]; 4],
    /// Light camera near plane.
    pub shadow_near: f32,
    /// Light camera far plane.
    pub shadow_far: f32,
    /// Shadow intensity k: transmittance = exp(-k x opacity).
    pub shadow_k: f32,
    /// Layer size in light-space distance (first layer for geometric spacing, every layer for uniform).
    pub shadow_step: f32,
    /// 0: geometric layers ending at (2^(k+1) - 1) x step (the seed's {1, 3, 7}); 1: uniform, (k + 1) x step.
    pub shadow_spacing: u32,
    /// First layer written by this opacity pass (8 per pass).
    pub shadow_layer_base: u32,
    /// Shadow map width and height.
    pub shadow_map_size: f32,
    /// PCF kernel radius in texels.
    pub pcf_radius: u32,
    /// Depth bias of the scalp's shadow-map test, light-space distance.
    pub scalp_bias: f32,
    /// Weighted blended OIT: view depth is divided by this (the orbit distance) before weighting.
    pub wboit_depth_scale: f32,
    /// Strand vertices between two drawn ribbon vertices (1: every vertex; the light's passes use shadows.vertex_step).
    pub vertex_step: u32,
    /// The light's vertex step: transmittance is looked up at every n-th strand vertex and the tip, and interpolated between (1 for the reference).
    pub shadow_vertex_step: u32,
    /// 1: the light's opacity passes add optical depth -ln(1 - alpha) (shadows.transmittance = strands; shadow_k is then 1); 0: alpha.
    pub shadow_optical_depth: u32,
    /// Optical depth of one full-coverage strand crossing, -ln(1 - opacity) capped (dual scattering counts crossings with it).
    pub strand_depth: f32,
    /// The scalp's slope-scaled shadow bias: light-space distance per unit of light distance and of tan(angle to the
    /// light), 1.5 texels' footprint (1.5 / the light's focal length in texels).
    pub scalp_slope_bias: f32,
    /// Where the root-to-tip change begins, fraction of the length.
    pub tip_start: f32,
    /// Linear colour at the tip (Kajiya-Kay, seed Marschner).
    pub tip_color: [f32; 3],
    /// Padding.
    pub _pad_scalp: f32,
    /// The physical model's absorption at the tip.
    pub tip_sigma_a: [f32; 3],
    /// The opacity of one crossing as the light's maps hold it: strand opacity x the strands' mean coverage of a map
    /// texel (thin strands are widened to a texel, their alpha scaled by coverage). Dual scattering counts crossings with
    /// it (`strand_depth` is its optical depth).
    pub crossing_opacity: f32,
    /// Padding.
    pub _pad_lod: [f32; 2],
    /// 1: strands the occlusion pass found wholly behind the scalp (their bit in the chunk's hidden words) are not
    /// drawn: the camera's passes after it (shaders/occlusion.wgsl); 0 for the light's passes and the raster floor.
    pub occlusion: u32,
    /// 1: strands whose bounds lie outside this frame's view volume (the camera's, or the light's) are not drawn.
    pub cull: u32,
    /// The view volume's six planes (left, right, bottom, top, near, far), normalized, pointing in: culling tests them.
    pub cull_planes: [[f32; 4]; 6],
    /// Dual scattering's per-fibre table (src/twin/shading/dual.rs `table`; zeros when it is off).
    pub dual: DualTable,
}

/// vec4s in dual scattering's table: 16 bins of 6, then one (twin/shading/dual.rs `TABLE` is checked against it).
pub const DUAL_TABLE: usize = 97;

/// Dual scattering's table in the frame uniforms: `DUAL_TABLE` vec4s (twin/shading/dual.rs `table`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct DualTable(pub [[f32; 4]; DUAL_TABLE]);

impl Default for DualTable {
    fn default() -> Self {
        DualTable([[0.0; 4]; DUAL_TABLE])
    }
}

/// A struct's layout as Rust lays it out: (WGSL struct name, size, [(field, offset)]).
pub type Layout = (&'static str, usize, Vec<(&'static str, usize)>);

/// Every shared struct's [`Layout`], for the layout test.
pub fn layouts() -> Vec<Layout> {
    use std::mem::{offset_of, size_of};
    macro_rules! layout {
        ($t:ident { $($f:ident),* }) => {
            (stringify!($t), size_of::<$t>(), vec![$((stringify!($f), offset_of!($t, $f))),*])
        };
    }
    vec![
        layout!(InterpolateUniforms {
            guide_count,
            strands_per_guide,
            vertices,
            control_points,
            seed,
            first_strand,
            strand_count,
            mode,
            spread,
            noise_amplitude,
            noise_frequency,
            radius,
            clump_strength,
            clump_shape,
            curl_radius,
            curl_frequency,
            curl_start,
            curl_phase_variation,
            frizz_amplitude,
            frizz_frequency,
            base_color,
            color_variation,
            sigma_a,
            melanin_variation,
            grey_color,
            grey_fraction,
            grey_sigma_a,
            roughness_variation,
            beta_n,
            vertex_look,
            first_local,
            _pad2
        }),
        layout!(BlendStrand {
            root,
            w0,
            normal,
            w1,
            uv,
            w2,
            _pad0,
            guides
        }),
        layout!(Guide {
            root,
            length,
            normal,
            radius,
            color,
            roughness
        }),
        layout!(StrandVertex {
            position,
            radius,
            tangent,
            _pad1
        }),
        layout!(VertexLook {
            color,
            roughness,
            sigma_a,
            _pad0
        }),
        layout!(StrandInstance {
            model,
            scale,
            lod_fraction,
            lod_fade,
            lod_scale,
            vertex_step,
            _pad0,
            _pad1,
            _pad2
        }),
        layout!(StrandAttr {
            radius,
            roughness,
            root_uv,
            color,
            vertex_radius,
            sigma_a,
            lod_rank,
            bounds
        }),
        layout!(PeelParams {
            layers,
            first_segment,
            segments,
            strands,
            layers_per_binding,
            tiles_listed,
            depth_pitch,
            tile_origin,
            hair_tiles
        }),
        layout!(PyramidUniforms {
            levels,
            build,
            image,
            level,
            rect
        }),
        layout!(OcclusionChunk { strands, counter, _pad }),
        layout!(WindowVertex {
            minus,
            plus,
            z,
            inv_w,
            coverage,
            clipped,
            _pad
        }),
        layout!(FrameUniforms {
            view_proj,
            view,
            camera_position,
            focal_px,
            light_position,
            light_intensity,
            light_color,
            opacity,
            scalp_color,
            tip_blend,
            viewport,
            vertices,
            _pad_model,
            ka,
            kd,
            ks,
            kajiya_kay_p,
            alpha_r_deg,
            beta_r,
            beta_m,
            beta_n,
            sigma_a,
            alpha_deg,
            eta,
            min_width_px,
            shadow_enabled,
            shadow_layers,
            light_view_proj,
            shadow_near,
            shadow_far,
            shadow_k,
            shadow_step,
            shadow_spacing,
            shadow_layer_base,
            shadow_map_size,
            pcf_radius,
            scalp_bias,
            wboit_depth_scale,
            vertex_step,
            shadow_vertex_step,
            shadow_optical_depth,
            strand_depth,
            scalp_slope_bias,
            tip_start,
            tip_color,
            _pad_scalp,
            tip_sigma_a,
            crossing_opacity,
            _pad_lod,
            occlusion,
            cull,
            cull_planes,
            dual
        }),
    ]
}

/// One drawn strand vertex's ribbon corners in window space, written by the compute rasterizer's expand pass and read by
/// every segment that shares it (`WindowVertex` in shaders/compute_raster.wgsl).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct WindowVertex {
    /// Fixed-point window position of the - corner.
    pub minus: [i32; 2],
    /// Fixed-point window position of the + corner.
    pub plus: [i32; 2],
    /// NDC depth of the - and + corners.
    pub z: [f32; 2],
    /// 1/w of the - and + corners.
    pub inv_w: [f32; 2],
    /// The ribbon's coverage at this vertex (true width over drawn width).
    pub coverage: f32,
    /// 1 when a corner is behind the eye.
    pub clipped: u32,
    /// Padding.
    pub _pad: [u32; 2],
}

/// Most levels of the occlusion pass's depth pyramid (a 16384-pixel side needs 13 above its 4-pixel tiles).
pub const PYRAMID_LEVELS: usize = 16;

/// The occlusion pass's farthest-depth pyramid (`PyramidUniforms` in shaders/occlusion.wgsl; CPU twin
/// src/twin/occlusion.rs): its levels, the level a dispatch builds, the image, each level's place in the buffer.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct PyramidUniforms {
    /// Levels in use.
    pub levels: u32,
    /// The level this dispatch builds (0: from the scalp's depth).
    pub build: u32,
    /// Image width and height, pixels.
    pub image: [u32; 2],
    /// Each level's width, height, first element in the pyramid buffer, and 0.
    pub level: [[u32; 4]; PYRAMID_LEVELS],
    /// The pixels the base level reads (x0, y0, x1, y1, the end exclusive; twin/occlusion.rs `Pyramid::rect`).
    pub rect: [u32; 4],
}

/// One chunk of strands the occlusion pass tests (`OcclusionChunk` in shaders/occlusion.wgsl).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct OcclusionChunk {
    /// The chunk's strands this placement draws.
    pub strands: u32,
    /// Its slot in the counts buffer (how many it hid).
    pub counter: u32,
    /// Padding.
    pub _pad: [u32; 2],
}

/// The uniforms of one strand chunk's compute-raster dispatches (`PeelParams` in shaders/compute_raster.wgsl).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct PeelParams {
    /// Peel layers kept per pixel, or deep opacity layers.
    pub layers: u32,
    /// Global id of the chunk's first segment.
    pub first_segment: u32,
    /// Segments per strand.
    pub segments: u32,
    /// Strands in the chunk.
    pub strands: u32,
    /// Deep opacity layers per opacity binding.
    pub layers_per_binding: u32,
    /// 1: resolve runs on the listed tiles only.
    pub tiles_listed: u32,
    /// Floats per row of the nearest-depth buffer (the image width rounded up to 64: whole 256-byte rows for the copy into
    /// its texture).
    pub depth_pitch: u32,
    /// The first tile (x in the low 16 bits, y in the high) of resolve's grid when it runs over the chunk's own
    /// rectangle of tiles (a crowd's placement: tiles_listed is then 0).
    pub tile_origin: u32,
    /// The tiles any hair can land in (x0, y0, x1, y1, the end exclusive; render/plan.rs `hair_rect`): init_nearest
    /// sets the slots and tile_nearest visits only these.
    pub hair_tiles: [u32; 4],
}

/// One shading evaluation for the WGSL-vs-CPU test. Keep in sync with `ShadingEvalInput` in shaders/shading/eval.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct ShadingEvalInput {
    /// Unit tangent.
    pub t: [f32; 3],
    /// Offset across the fibre in [-1, 1].
    pub h: f32,
    /// Unit direction to the light.
    pub l: [f32; 3],
    /// 0 Kajiya-Kay, 1 seed Marschner, 2 physical.
    pub model: u32,
    /// Unit direction to the viewer.
    pub v: [f32; 3],
    /// Ambient weight.
    pub ka: f32,
    /// Base colour (linear).
    pub color: [f32; 3],
    /// Diffuse weight.
    pub kd: f32,
    /// Light colour x intensity.
    pub light: [f32; 3],
    /// Specular weight.
    pub ks: f32,
    /// Physical absorption.
    pub sigma_a: [f32; 3],
    /// Kajiya-Kay exponent.
    pub kajiya_kay_p: f32,
    /// Seed Marschner alpha_R (degrees).
    pub alpha_r_deg: f32,
    /// Seed Marschner beta_R.
    pub beta_r: f32,
    /// Physical longitudinal roughness.
    pub beta_m: f32,
    /// Physical azimuthal roughness.
    pub beta_n: f32,
    /// Physical scale tilt (degrees).
    pub alpha_deg: f32,
    /// Physical index of refraction.
    pub eta: f32,
    /// Padding.
    pub _pad0: f32,
    /// Padding.
    pub _pad1: f32,
}

/// Layout of the test-only shading evaluation struct.
pub fn eval_layout() -> (&'static str, usize, Vec<(&'static str, usize)>) {
    use std::mem::{offset_of, size_of};
    type S = ShadingEvalInput;
    (
        "ShadingEvalInput",
        size_of::<S>(),
        vec![
            ("t", offset_of!(S, t)),
            ("h", offset_of!(S, h)),
            ("l", offset_of!(S, l)),
            ("model", offset_of!(S, model)),
            ("v", offset_of!(S, v)),
            ("ka", offset_of!(S, ka)),
            ("color", offset_of!(S, color)),
            ("kd", offset_of!(S, kd)),
            ("light", offset_of!(S, light)),
            ("ks", offset_of!(S, ks)),
            ("sigma_a", offset_of!(S, sigma_a)),
            ("kajiya_kay_p", offset_of!(S, kajiya_kay_p)),
            ("alpha_r_deg", offset_of!(S, alpha_r_deg)),
            ("beta_r", offset_of!(S, beta_r)),
            ("beta_m", offset_of!(S, beta_m)),
            ("beta_n", offset_of!(S, beta_n)),
            ("alpha_deg", offset_of!(S, alpha_deg)),
            ("eta", offset_of!(S, eta)),
            ("_pad0", offset_of!(S, _pad0)),
            ("_pad1", offset_of!(S, _pad1)),
        ],
    )
}
