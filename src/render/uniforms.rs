//! Frame uniforms: groom + camera (or the light's setup) in, the `FrameUniforms` every pass binds as group 0 out.

use super::camera::Camera;
use super::shadow::{self, LightSetup};
use crate::gpu::types::FrameUniforms;
use crate::groom::schema::{Groom, MultipleScattering, ShadingModel, ShadowTransmittance};
use crate::twin::{color, shading::dual, shading::physical};

/// Thinnest ribbon drawn, in pixels: thinner strands are widened to it with alpha scaled by coverage.
pub const MIN_WIDTH_PX: f32 = 1.0;

/// The uniforms of a frame seen by `camera` at w x h (dual scattering's table included when it is on).
pub fn frame_uniforms(g: &Groom, camera: &Camera, w: u32, h: u32) -> FrameUniforms {
    let mut u = unshaded_uniforms(g, camera, w, h);
    if dual_scattering(g) {
        u.dual = crate::gpu::types::DualTable(dual::table(&physical_params(g, glam::Vec3::from(u.sigma_a))));
    }
    u
}

/// The same without dual scattering's table (the light's passes shade nothing; the table costs a few ms of CPU).
fn unshaded_uniforms(g: &Groom, camera: &Camera, w: u32, h: u32) -> FrameUniforms {
    let sigma_a = color::groom_sigma_a(g);
    let tip = color::Tip::from_groom(g);
    FrameUniforms {
        view_proj: (camera.proj * camera.view).to_cols_array_2d(),
        view: camera.view.to_cols_array_2d(),
        camera_position: camera.eye.to_array(),
        focal_px: camera.focal_px,
        light_position: g.light.position,
        light_intensity: g.light.intensity,
        light_color: g.light.color,
        opacity: g.strands.opacity,
        scalp_color: color::strand_color(g.scalp.color, 0.0, 0.0).to_array(),
        tip_blend: tip.blend,
        tip_start: tip.start,
        tip_color: tip.color.to_array(),
        tip_sigma_a: tip.sigma_a.to_array(),
        viewport: [w as f32, h as f32],
        vertices: g.strands.vertices,
        // The physical model has no ambient term, on the hair or the scalp.
        ka: if g.shading.model == ShadingModel::Physical {
            0.0
        } else {
            g.shading.ka
        },
        // Under the physical model the scalp is a Lambertian surface of albedo its colour (scalp_kd).
        kd: scalp_kd(g),
        ks: g.shading.ks,
        kajiya_kay_p: g.shading.kajiya_kay_p,
        alpha_r_deg: g.shading.alpha_r,
        beta_r: g.shading.beta_r,
        beta_m: g.shading.beta_m,
        beta_n: g.shading.beta_n,
        sigma_a: sigma_a.to_array(),
        alpha_deg: g.shading.alpha,
        eta: g.shading.eta,
        min_width_px: MIN_WIDTH_PX,
        vertex_step: 1,
        strand_depth: dual::strand_depth(g.strands.opacity),
        crossing_opacity: g.strands.opacity,
        ..Default::default()
    }
}

/// The diffuse weight: `shading.kd`, or 1 / pi under the physical model, whose hair has no diffuse term and whose
/// scalp is then a Lambertian surface (radiance = albedo / pi x cos x irradiance; kd x colour above 1 / pi would
/// reflect more light than reaches it).
pub fn scalp_kd(g: &Groom) -> f32 {
    if g.shading.model == ShadingModel::Physical {
        std::f32::consts::FRAC_1_PI
    } else {
        g.shading.kd
    }
}

/// Dual scattering is on: the physical model with `shading.multiple_scattering = dual` (the other models ignore it).
pub fn dual_scattering(g: &Groom) -> bool {
    g.shading.model == ShadingModel::Physical && g.shading.multiple_scattering == MultipleScattering::Dual
}

fn physical_params(g: &Groom, sigma_a: glam::Vec3) -> physical::PhysicalParams {
    physical::PhysicalParams {
        beta_m: g.shading.beta_m,
        beta_n: g.shading.beta_n,
        alpha_deg: g.shading.alpha,
        eta: g.shading.eta,
        sigma_a,
        _pad: 0.0,
    }
}

/// Fill the shadow fields of frame uniforms (`enabled`: the passes look the maps up).
pub fn apply_shadow(u: &mut FrameUniforms, g: &Groom, light: &LightSetup, enabled: bool) {
    u.shadow_enabled = enabled as u32;
    u.shadow_layers = light.layers;
    u.light_view_proj = (light.camera.proj * light.camera.view).to_cols_array_2d();
    u.shadow_near = light.camera.near;
    u.shadow_far = light.camera.far;
    // Optical depth in the maps: exp(-depth) is the transmittance itself.
    let strands = g.shadows.transmittance == ShadowTransmittance::Strands;
    u.shadow_optical_depth = strands as u32;
    u.shadow_k = if strands { 1.0 } else { g.shadows.intensity };
    u.shadow_step = light.step;
    u.shadow_spacing = light.spacing;
    u.shadow_layer_base = 0;
    u.shadow_map_size = light.map_size as f32;
    u.pcf_radius = g.shadows.pcf_radius;
    u.scalp_bias = 1e-3 * light.extent.max(light.camera.far - light.camera.near);
    // A surface at angle theta to the light changes depth by texel x tan(theta) across one texel of the map: the scalp's
    // own test adds 1.5 texels of that (shadow_lookup.wgsl `shadow_lookup_surface`), so it never shadows its lit side.
    u.scalp_slope_bias = 1.5 / light.camera.focal_px.max(1e-6);
    u.shadow_vertex_step = shadow::vertex_step(g);
    // Dual scattering counts the crossings in front of a point from its direct transmittance, ln T / ln(1 - o)
    // (dual.wgsl `dual_crossings`), o one crossing as the maps hold it: the strand's opacity times its mean coverage of a
    // texel, not a full-coverage one (which counted about a tenth of the crossings of thin opaque hair and let most of its
    // light through as forward-scattered).
    u.crossing_opacity = g.strands.opacity * mean_texel_coverage(g.strands.radius, light);
    u.strand_depth = dual::strand_depth(u.crossing_opacity);
}

/// Fill the culling fields: whether strands outside this frame's view volume are skipped, and its planes (each
/// placement's thinning is in its `StrandInstance`). Dual scattering keeps counting crossings with the unthinned
/// crossing: the thinned maps' transmittance is every strand's (src/twin/lod.rs `carried_alpha`), so the count from it
/// is every strand's too (their optical depth is not: a kept crossing saturates near opacity 1, and counting from the
/// maps' mean depth made suzanne_long at 8x its distance 8 % darker than with every strand).
pub fn apply_lod(u: &mut FrameUniforms, cull: bool) {
    u.cull = cull as u32;
    u.cull_planes = super::camera::view_planes(glam::Mat4::from_cols_array_2d(&u.view_proj));
}

/// The mean share of a light-map texel a strand covers along its length: root width 2r tapering to 0, at the hair's
/// distance from the light, each texel covered min(width / texel, 1).
pub fn mean_texel_coverage(radius: f32, light: &LightSetup) -> f32 {
    let distance = 0.5 * (light.camera.near + light.camera.far);
    let w = 2.0 * radius.max(0.0) * light.camera.focal_px / distance.max(1e-6);
    if !w.is_finite() {
        return 1.0;
    }
    // The mean over u of min(w (1 - u), 1).
    if w <= 1.0 {
        0.5 * w
    } else {
        1.0 - 0.5 / w
    }
}

/// The camera's uniforms of a frame: the view, the light's lookup (when shadows are on) and the weighted blend's depth scale.
pub fn camera_uniforms(g: &Groom, camera: &Camera, light: &LightSetup, (w, h): (u32, u32)) -> FrameUniforms {
    let mut u = frame_uniforms(g, camera, w, h);
    u.wboit_depth_scale = g.camera.distance;
    apply_shadow(&mut u, g, light, g.shadows.enabled);
    u
}

/// The light's uniforms: its camera over the map, drawing every `shadows.vertex_step`-th vertex.
pub fn light_uniforms(g: &Groom, light: &LightSetup) -> FrameUniforms {
    let mut u = unshaded_uniforms(g, &light.camera, light.map_size, light.map_size);
    apply_shadow(&mut u, g, light, false);
    u.vertex_step = u.shadow_vertex_step;
    u
}
