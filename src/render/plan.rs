//! The frame plan: groom + request + scene shape + adapter capabilities in; which passes a frame runs, on which rasterizer, and why each, out.
//!
//! Built once per frame on the CPU, before any GPU work: the frame (frame.rs) runs it, `--explain` prints it, the bench
//! and the pass-list tests read it. Only the length of a raster peel loop (it stops at the first empty layer) and the
//! fragment lists' overflow (then the exact peel runs instead) are left to the GPU; `check` knows both.

use super::camera::Camera;
use super::compute_raster::{ComputeRaster, AUTO_MAX_LAYERS, AUTO_MAX_LIGHT_MAP};
use super::request::{Layer, PassId, Request};
use super::scene::SceneShape;
use super::shadow::{self, LAYERS_PER_PASS};
use crate::groom::schema::{
    DeepSource, Groom, MultipleScattering, Raster, ShadingModel, ShadingRate, ShadowMethod, ShadowTransmittance,
    TransparencyMethod,
};
use glam::Vec3;

/// What the adapter can do that changes the plan.
#[derive(Clone, Copy, Debug)]
pub struct Caps {
    /// 64-bit integers and buffer atomics: the compute rasterizer.
    pub int64_atomics: bool,
    /// Largest storage binding, bytes.
    pub max_binding_bytes: u64,
}

/// Who draws a set of ribbons.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Rasterizer {
    /// Raster pipelines (render/ribbon.rs).
    Hardware,
    /// Compute passes (render/compute_raster.rs).
    Compute,
}

/// A rasterizer and why it was taken (empty when the groom's choice was simply honoured).
#[derive(Clone, Debug)]
pub struct RasterChoice {
    /// The rasterizer.
    pub raster: Rasterizer,
    /// Why, when it is not what the groom asked for or `auto` chose hardware.
    pub why: String,
}

impl RasterChoice {
    /// Why the hardware passes run, as `--explain` words it (`hardware` when the groom asked for them).
    pub fn reason(&self) -> &str {
        if self.why.is_empty() {
            "hardware"
        } else {
            &self.why
        }
    }
}

/// The deep opacity maps from the light.
#[derive(Clone, Debug)]
pub struct LightPlan {
    /// Why the maps are made.
    pub why: &'static str,
    /// Map width and height (`shadows.map_size`, or what `auto` chose).
    pub map_size: u32,
    /// How the size was chosen and what the frustum is fitted to, as `--explain` words it.
    pub fit: String,
    /// Opacity layers.
    pub layers: u32,
    /// Who draws Z0 and opacity.
    pub raster: RasterChoice,
    /// What the maps' opacity means (shadows.transmittance).
    pub transmittance: &'static str,
}

impl LightPlan {
    /// Raster opacity passes (8 layers each); the compute light pass draws every layer in one.
    pub fn opacity_passes(&self) -> u32 {
        match self.raster.raster {
            Rasterizer::Compute => 1,
            Rasterizer::Hardware => self.layers.div_ceil(LAYERS_PER_PASS),
        }
    }
}

/// Which of the scalp's faces its passes draw.
#[derive(Clone, Debug)]
pub struct ScalpCull {
    /// Back faces culled in the camera's passes (`scalp`, `shadow.view`).
    pub camera: bool,
    /// Back faces culled in the light's `shadow.scalp`.
    pub light: bool,
    /// Why, as `--explain` words it.
    pub why: &'static str,
}

/// How the hair is composited.
#[derive(Clone, Debug)]
pub enum HairPath {
    /// Nearest fragment wins.
    Opaque,
    /// Unsorted "over" blending.
    AlphaBlend,
    /// Weighted blended OIT.
    Weighted,
    /// Every fragment in per-pixel lists, sorted (the exact method); the exact peel when they overflow.
    FragmentLists,
    /// The k nearest layers.
    DepthPeel {
        /// k.
        layers: u32,
        /// Who rasterizes them.
        raster: RasterChoice,
    },
}

/// Every decision of one frame.
#[derive(Clone, Debug)]
pub struct FramePlan {
    /// Image size.
    pub size: (u32, u32),
    /// The light's maps, when shading uses them or a shadow or opacity layer is asked for.
    pub light: Option<LightPlan>,
    /// Transmittance per strand vertex (`shadows.enabled`).
    pub shadow_lookup: bool,
    /// The shading model once per strand vertex (`shading.rate = vertex`).
    pub shade_vertices: bool,
    /// Multiple scattering, and why (dual scattering runs inside the shading passes: no pass of its own).
    pub scattering: &'static str,
    /// The scalp's faces: back faces culled where no eye can see them (a closed mesh seen from outside), so the scalp's
    /// shading runs once per pixel instead of also under the faces the depth test later hides.
    pub scalp: ScalpCull,
    /// The hair's compositing.
    pub hair: HairPath,
    /// A depth-only hair pass: the depth layer is asked and the path writes no hair depth.
    pub hair_depth: bool,
    /// The exact composite again, for the `exact` layer of a frame whose method is not exact.
    pub exact_layer: bool,
    /// The `shadow` layer's pass.
    pub shadow_view: bool,
    /// Every fragment of every pixel with its strand (deep.lists, deep.gather): the deep layer from exact samples, or a
    /// crypto_* matte.
    pub deep_exact: bool,
    /// The deep layer from the depth peel's layers (deep.gather after read-back: no extra hair pass).
    pub deep_peel: bool,
    /// The exact composite (the exact method's beauty, or the exact layer) is the deep image's samples
    /// flattened: no list pass of its own when deep_exact drew every fragment already.
    pub exact_from_deep: bool,
    /// The `deep` layer is asked (a deep EXR beside the flat one).
    pub deep_layer: bool,
    /// The Cryptomatte layers asked, in order.
    pub mattes: Vec<crate::groom::outputs::Matte>,
    /// The raster floor, timed after the frame.
    pub floor: bool,
    /// How many strands and vertices the frame draws, and what it culls.
    pub lod: LodPlan,
    /// The occlusion pass after the scalp (lod.cull and a visible scalp): strands wholly behind the scalp skip every
    /// camera hair pass after it (the vertex stages, the rasterizers, the lists); the light's passes still draw them.
    pub occlusion: bool,
    /// The light's camera and layers: its frustum fitted to what the frame's visible pixels read (computed whether or
    /// not the maps are drawn: the camera's uniforms carry it).
    pub light_setup: shadow::LightSetup,
}

/// The frame's level of detail and culling, per placement of the groom (src/twin/lod.rs decides; every strand pass
/// draws each placement's `decision.drawn` strands).
#[derive(Clone, Debug)]
pub struct LodPlan {
    /// Each placement: the groom once, or every `crowd.instances` entry.
    pub instances: Vec<InstanceLod>,
    /// Strands in the groom.
    pub strands: u32,
    /// Vertices per strand.
    pub vertices: u32,
    /// Strands outside the view volume (the camera's, or the light's for its passes) are skipped.
    pub cull: bool,
    /// `lod.occlusion` (with `cull` and a visible scalp: the frame's `occlusion`).
    pub occlusion: bool,
    /// Bounds of every placement's hair, world space (the light's maps are fitted to them).
    pub hair_bounds: (Vec3, Vec3),
    /// Where on the image any drawn hair can land, pixels (x0, y0, x1, y1), every placement's drawn hair bounds
    /// projected (grown by the level of detail's widening and two pixels): the compute peel clears its slots and lists
    /// its tiles only there. None: anywhere (some bounds reach behind the camera).
    pub hair_rect: Option<[u32; 4]>,
    /// Bounds of every placement's hair and scalp.
    pub scene_bounds: (Vec3, Vec3),
    /// Why, as `--explain` words it.
    pub why: String,
}

/// One placement's level of detail.
#[derive(Clone, Debug)]
pub struct InstanceLod {
    /// Strands kept, their fade and carried optical depth, the vertex step it needs.
    pub decision: crate::twin::lod::Decision,
    /// Object to world.
    pub model: glam::Mat4,
    /// Its uniform scale.
    pub scale: f32,
    /// Some of its hair's bounds lie inside the camera's view (else its strands only cast shadows).
    pub in_view: bool,
    /// In a crowd, its hair and scalp bounds on the image, pixels (x0, y0, x1, y1); None when not a crowd or when the
    /// bounds reach behind the camera.
    pub screen: Option<[u32; 4]>,
    /// `--explain`'s line for it.
    pub why: String,
}

impl LodPlan {
    /// The strands every pass of the frame draws, over all placements.
    pub fn drawn(&self) -> u32 {
        self.instances.iter().map(|i| i.decision.drawn).sum()
    }

    /// The first placement's decision (the only one without a crowd).
    pub fn decision(&self) -> &crate::twin::lod::Decision {
        &self.instances[0].decision
    }
}

/// The bounds of a box placed by `m`.
fn placed_bounds(m: glam::Mat4, b: (Vec3, Vec3)) -> (Vec3, Vec3) {
    shadow::bounds(shadow::corners(b).map(|c| m.transform_point3(c)))
}

/// The pixels (x0, y0, x1, y1) a box covers on the image, grown by two pixels for widened ribbons; None when part of it
/// lies behind the camera's near plane.
fn screen_rect(camera: &Camera, bounds: (Vec3, Vec3), (w, h): (u32, u32)) -> Option<[u32; 4]> {
    let m = camera.proj * camera.view;
    let (mut a, mut b) = (glam::Vec2::MAX, glam::Vec2::MIN);
    for c in shadow::corners(bounds) {
        let clip = m * c.extend(1.0);
        if clip.w.partial_cmp(&(camera.near * 0.5)) != Some(std::cmp::Ordering::Greater) || !clip.is_finite() {
            return None;
        }
        let ndc = glam::Vec2::new(clip.x, clip.y) / clip.w;
        let px = glam::Vec2::new((ndc.x + 1.0) * 0.5 * w as f32, (1.0 - ndc.y) * 0.5 * h as f32);
        (a, b) = (a.min(px), b.max(px));
    }
    let clamp = |v: f32, max: u32| v.clamp(0.0, max as f32) as u32;
    Some([
        clamp(a.x - 2.0, w),
        clamp(a.y - 2.0, h),
        clamp((b.x + 2.0).ceil(), w),
        clamp((b.y + 2.0).ceil(), h),
    ])
}

/// Decide the level of detail of a frame, per placement, from how big its hair is on screen.
pub fn lod_plan(groom: &Groom, req: &Request, shape: &SceneShape) -> LodPlan {
    use crate::groom::schema::LodMode;
    use crate::twin::lod;
    let l = &groom.lod;
    let camera = Camera::orbit(&groom.camera, req.width, req.height);
    let forward = (Vec3::from(groom.camera.target) - camera.eye).normalize_or(Vec3::NEG_Z);
    let planes = super::camera::view_planes(camera.proj * camera.view);
    let opaque = groom.transparency.method == TransparencyMethod::Opaque;
    let settings = lod::Settings {
        auto: l.mode == LodMode::Auto,
        bias: l.bias,
        strands_per_pixel: if opaque { f32::INFINITY } else { l.strands_per_pixel },
        screen_size: l.screen_size,
        fade: l.fade,
        min_fraction: l.min_fraction,
        segment_px: l.segment_px,
        chord_px: l.chord_px,
    };
    let placements = groom.crowd.placements();
    let crowd = placements.len() > 1;
    let mut instances = Vec::with_capacity(placements.len());
    let (mut hair_bounds, mut scene_bounds) = ((Vec3::MAX, Vec3::MIN), (Vec3::MAX, Vec3::MIN));
    for (i, p) in placements.iter().enumerate() {
        let model = p.matrix();
        let (lo, hi) = placed_bounds(model, shape.hair_bounds);
        let scene = placed_bounds(model, shape.scene_bounds);
        hair_bounds = (hair_bounds.0.min(lo), hair_bounds.1.max(hi));
        scene_bounds = (scene_bounds.0.min(scene.0), scene_bounds.1.max(scene.1));
        let center = 0.5 * (lo + hi);
        let radius = 0.5 * (hi - lo).length();
        let in_view = planes
            .iter()
            .all(|q| Vec3::from_slice(&q[..3]).dot(center) + q[3] >= -radius);
        let view = lod::View {
            strands: shape.strands,
            vertices: shape.vertices_per_strand,
            mean_length: shape.mean_length * p.scale,
            hair_radius: 0.5 * (hi - lo).max_element(),
            depth: (center - camera.eye).dot(forward),
            focal_px: camera.focal_px,
            height_px: req.height as f32,
            turn: shape.turn,
            wave_turn: shape.wave_turn,
            wave_amplitude: shape.wave_amplitude * p.scale,
        };
        let d = lod::decide(&settings, &view);
        let strands = if d.drawn == shape.strands {
            format!("all {} strands", shape.strands)
        } else {
            format!(
                "{} of {} strands ({:.1} % whole, fading over the next {:.1} %, each widened {:.2}x to carry the rest)",
                d.drawn,
                shape.strands,
                100.0 * d.thinning.fraction,
                100.0 * d.thinning.fade,
                d.thinning.scale
            )
        };
        let kept = if settings.auto {
            format!("{:.1}", settings.strands_per_pixel.min(1e9) * 2f32.powf(l.bias))
        } else {
            "all".into()
        };
        let vertices = if d.vertex_step == 1 {
            format!("every vertex ({:.1} px segments)", d.segment_px)
        } else {
            format!(
                "every {}th of {} vertices and the tip ({:.1} px segments at the nearest hair)",
                d.vertex_step, shape.vertices_per_strand, d.segment_px
            )
        };
        let place = if crowd {
            format!("instance {i}: ")
        } else {
            String::new()
        };
        let seen = if in_view {
            ""
        } else {
            "; outside the view: its strands only cast shadows"
        };
        let why = format!(
            "{place}{strands}; {:.2} of the image height, {:.1} strands over a pixel of its footprint ({kept} kept at least); {vertices}{seen}",
            d.screen_size, d.density
        );
        instances.push(InstanceLod {
            decision: d,
            model,
            scale: p.scale,
            in_view,
            screen: if crowd {
                screen_rect(&camera, scene, (req.width, req.height))
            } else {
                None
            },
            why,
        });
    }
    let mode = match (l.mode, opaque) {
        (LodMode::Off, _) => "off (lod.mode)",
        (LodMode::Auto, true) => "auto, every strand: opaque hair has no coverage to carry dropped strands",
        (LodMode::Auto, false) => "auto",
    };
    let cull = if l.cull {
        "strands whose bounds lie outside the view skipped (the light's passes: outside the light's)"
    } else {
        "no culling (lod.cull is false)"
    };
    let why = if crowd {
        let drawn: u64 = instances.iter().map(|i| i.decision.drawn as u64).sum();
        let outside = instances.iter().filter(|i| !i.in_view).count();
        let mut w = format!(
            "{mode}: {} instances, {drawn} of {} strands drawn, {outside} outside the view; {cull}",
            instances.len(),
            instances.len() as u64 * shape.strands as u64
        );
        for i in &instances {
            w += &format!("\n                {}", i.why);
        }
        w
    } else {
        format!("{mode}: {}; {cull}", instances[0].why)
    };
    let hair_rect = hair_rect(&camera, shape, &instances, (req.width, req.height));
    LodPlan {
        instances,
        strands: shape.strands,
        vertices: shape.vertices_per_strand,
        cull: l.cull,
        occlusion: l.occlusion,
        hair_bounds,
        hair_rect,
        scene_bounds,
        why,
    }
}

/// Where on the image the placements' drawn hair can land ([`LodPlan::hair_rect`]): each one's hair bounds (the
/// guides grown by spread, noise and radius) grown by curl's and frizz's reach and by its widest ribbon (the radius
/// times the thinning's carried coverage), projected; empty ([0, 0, 0, 0]) when nothing is drawn in view.
fn hair_rect(camera: &Camera, shape: &SceneShape, instances: &[InstanceLod], size: (u32, u32)) -> Option<[u32; 4]> {
    let mut rect: Option<[u32; 4]> = None;
    for i in instances.iter().filter(|i| i.in_view && i.decision.drawn > 0) {
        let (lo, hi) = shape.hair_bounds;
        let grow =
            shape.wave_amplitude.max(0.0) + shape.max_radius.max(0.0) * (i.decision.thinning.scale.max(1.0) - 1.0);
        if !grow.is_finite() {
            return None;
        }
        let r = screen_rect(camera, placed_bounds(i.model, (lo - grow, hi + grow)), size)?;
        rect = Some(match rect {
            None => r,
            Some(a) => [a[0].min(r[0]), a[1].min(r[1]), a[2].max(r[2]), a[3].max(r[3])],
        });
    }
    Some(rect.unwrap_or([0; 4]))
}

impl FramePlan {
    /// Plan a frame.
    pub fn new(groom: &Groom, req: &Request, shape: &SceneShape, caps: &Caps) -> FramePlan {
        let maps_asked = req.wants(|l| matches!(l, Layer::Shadow | Layer::Opacity(_)));
        let lod = lod_plan(groom, req, shape);
        let (fit, fit_why) = light_fit(groom, req, shape, &lod);
        let light_setup = shadow::light_setup(groom, &fit);
        let light = (groom.shadows.enabled || maps_asked).then(|| LightPlan {
            why: if groom.shadows.enabled {
                "shadows.enabled"
            } else {
                "a shadow or opacity layer is requested"
            },
            map_size: fit.map_size,
            fit: if groom.shadows.fit {
                format!(
                    "{fit_why}; the frustum off centre over what the visible pixels read, {:.2} of the scene's cone across",
                    light_setup.cone_share
                )
            } else {
                format!("{fit_why}; the scene's whole cone (shadows.fit is false)")
            },
            layers: shadow::layer_count(groom),
            raster: light_raster(groom, shape, caps, fit.map_size),
            transmittance: match groom.shadows.transmittance {
                ShadowTransmittance::Strands => "transmittance from strand opacity (optical depth)",
                ShadowTransmittance::Intensity => "transmittance exp(-shadows.intensity x opacity)",
            },
        });
        let method = groom.transparency.method;
        let hair = match method {
            TransparencyMethod::Opaque => HairPath::Opaque,
            TransparencyMethod::AlphaBlend => HairPath::AlphaBlend,
            TransparencyMethod::WeightedBlended => HairPath::Weighted,
            TransparencyMethod::Exact => HairPath::FragmentLists,
            TransparencyMethod::DepthPeel => HairPath::DepthPeel {
                layers: groom.transparency.layers,
                raster: peel_raster(groom, req, shape, caps),
            },
        };
        let depth_asked = req.layers.contains(&Layer::Depth);
        let deep_exact = req.wants(|l| matches!(l, Layer::Matte(_)))
            || (req.layers.contains(&Layer::Deep) && groom.outputs.deep_source == DeepSource::Exact);
        FramePlan {
            size: (req.width, req.height),
            shadow_lookup: groom.shadows.enabled,
            shade_vertices: groom.shading.rate == ShadingRate::Vertex,
            scattering: match (groom.shading.multiple_scattering, groom.shading.model) {
                (MultipleScattering::Off, _) => "off (shading.multiple_scattering)",
                (MultipleScattering::Dual, ShadingModel::Physical) if groom.shadows.enabled => "dual scattering: forward scattering from the deep opacity maps, local back-scattering",
                (MultipleScattering::Dual, ShadingModel::Physical) => "dual scattering: local back-scattering only (shadows.enabled is false: no maps to count strands with)",
                (MultipleScattering::Dual, _) => "off: dual scattering is the physical model's (shading.model is not physical)",
            },
            hair_depth: depth_asked && matches!(hair, HairPath::Weighted | HairPath::FragmentLists),
            exact_layer: req.layers.contains(&Layer::Exact) && method != TransparencyMethod::Exact,
            shadow_view: req.layers.contains(&Layer::Shadow),
            deep_exact,
            deep_peel: req.layers.contains(&Layer::Deep) && groom.outputs.deep_source == DeepSource::Peel && matches!(hair, HairPath::DepthPeel { .. }),
            deep_layer: req.layers.contains(&Layer::Deep),
            exact_from_deep: deep_exact && (matches!(hair, HairPath::FragmentLists) || req.layers.contains(&Layer::Exact)),
            mattes: req.layers.iter().filter_map(|l| if let Layer::Matte(m) = l { Some(*m) } else { None }).collect(),
            floor: req.floor,
            lod,
            occlusion: groom.lod.cull && groom.lod.occlusion && groom.scalp.visible,
            scalp: scalp_cull(groom, req, shape),
            light,
            light_setup,
            hair,
        }
    }

    /// Whether, and how, strands hidden behind the scalp are skipped, as `--explain` words it.
    pub fn occlusion_why(&self) -> &'static str {
        match (self.occlusion, self.lod.cull, self.lod.occlusion) {
            (true, _, _) => "strands wholly behind the scalp skip the camera's hair passes: after the scalp, a farthest-depth pyramid of its depth, each drawn strand's bounding sphere tested against it (the light's passes still draw them)",
            (false, false, _) => "off (lod.cull is false)",
            (false, true, false) => "off (lod.occlusion is false)",
            (false, true, true) => "off: the scalp is hidden (scalp.visible is false), nothing is behind it",
        }
    }

    /// The passes this plan runs, in order (a raster peel loop as its first layer; `interpolate` and `compile` not included).
    pub fn passes(&self) -> Vec<PassId> {
        let mut out = Vec::new();
        if let Some(light) = &self.light {
            out.push(PassId::ShadowScalp);
            if light.raster.raster == Rasterizer::Compute {
                out.push(PassId::ShadowExpand);
            }
            out.push(PassId::ShadowZ0);
            out.extend((0..light.opacity_passes()).map(PassId::ShadowOpacity));
        }
        out.push(PassId::Scalp);
        if self.occlusion {
            out.push(PassId::Occlusion);
        }
        if self.shadow_lookup {
            out.push(PassId::ShadowStrands);
        }
        if self.shade_vertices {
            out.push(PassId::ShadeStrands);
        }
        if self.deep_exact {
            out.extend([PassId::DeepLists, PassId::DeepGather]);
        }
        match &self.hair {
            HairPath::Opaque => out.push(PassId::HairOpaque),
            HairPath::AlphaBlend => out.push(PassId::HairBlend),
            HairPath::Weighted => out.push(PassId::HairWeighted),
            HairPath::FragmentLists if self.exact_from_deep => out.push(PassId::ListsResolve),
            HairPath::FragmentLists => out.extend([PassId::ListsDraw, PassId::ListsResolve]),
            HairPath::DepthPeel { raster, .. } if raster.raster == Rasterizer::Compute => {
                out.extend([PassId::PeelExpand, PassId::PeelSelect, PassId::PeelResolve])
            }
            HairPath::DepthPeel { .. } => out.push(PassId::Peel(0)),
        }
        if self.hair_depth {
            out.push(PassId::HairDepth);
        }
        if self.exact_layer && self.exact_from_deep {
            out.push(PassId::ListsResolve);
        } else if self.exact_layer {
            out.extend([PassId::Scalp, PassId::ListsDraw, PassId::ListsResolve]);
        }
        if self.shadow_view {
            out.push(PassId::ShadowView);
        }
        if self.deep_peel {
            out.push(PassId::DeepGather);
        }
        out.push(PassId::Readback);
        out
    }

    /// Whether the passes a frame ran are this plan's: raster peel loops may have any length, and fragment lists that
    /// overflowed are followed by the exact peel (which writes the hair depth, so no hair.depth pass follows).
    pub fn check(&self, ran: &[PassId]) -> Result<(), String> {
        let mut seen: Vec<PassId> = Vec::new();
        for id in ran
            .iter()
            .filter(|id| !matches!(id, PassId::Compile | PassId::Interpolate))
            .map(|id| id.loop_head())
        {
            if seen.last() != Some(&id) || !matches!(id, PassId::Peel(0) | PassId::ExactPeel(0)) {
                seen.push(id);
            }
        }
        let mut expected = self.passes();
        let mut i = 0;
        while i < seen.len() {
            if seen[i] == PassId::ExactPeel(0) && i > 0 && seen[i - 1] == PassId::ListsResolve {
                seen.remove(i);
                // The overflow fallback of the frame's own lists writes the depth a hair.depth pass would have.
                if let Some(d) = expected
                    .iter()
                    .position(|p| *p == PassId::HairDepth)
                    .filter(|_| seen[..i].iter().filter(|p| **p == PassId::ListsResolve).count() == 1)
                {
                    expected.remove(d);
                }
                continue;
            }
            i += 1;
        }
        if seen == expected {
            Ok(())
        } else {
            Err(format!("planned {:?}, ran {:?}", expected, seen))
        }
    }

    /// `--explain`'s header: each decision and why.
    pub fn explain(&self) -> String {
        let raster = |r: &RasterChoice| match (r.raster, r.why.as_str()) {
            (Rasterizer::Compute, _) => "compute raster".to_string(),
            (Rasterizer::Hardware, "") => "hardware raster".to_string(),
            (Rasterizer::Hardware, why) => format!("hardware raster ({why})"),
        };
        let mut out = String::from("plan:\n");
        match &self.light {
            Some(l) => {
                out += &format!(
                    "  shadows       {}: deep opacity maps {}², {} layers, {}, {}\n                {}\n",
                    l.why,
                    l.map_size,
                    l.layers,
                    raster(&l.raster),
                    l.transmittance,
                    l.fit
                )
            }
            None => out += "  shadows       off: shadows.enabled is false and no shadow or opacity layer is asked\n",
        }
        out += &format!("  scalp         {}\n", self.scalp.why);
        out += &format!("  lod           {}\n", self.lod.why);
        out += &format!("  occlusion     {}\n", self.occlusion_why());
        out += &format!(
            "  shading       {}\n",
            if self.shade_vertices {
                "once per strand vertex (shading.rate = vertex)"
            } else {
                "per fragment (shading.rate = fragment)"
            }
        );
        out += &format!("  scattering    {}\n", self.scattering);
        let hair = match &self.hair {
            HairPath::Opaque => "opaque".to_string(),
            HairPath::AlphaBlend => "alpha_blend, unsorted".to_string(),
            HairPath::Weighted => "weighted_blended".to_string(),
            HairPath::FragmentLists if self.exact_from_deep => {
                "exact: the deep image's samples composited (no list pass of its own)".to_string()
            }
            HairPath::FragmentLists => "exact: per-pixel fragment lists, exact peel on overflow".to_string(),
            HairPath::DepthPeel { layers, raster: r } => format!("depth_peel {layers} layers, {}", raster(r)),
        };
        out += &format!("  transparency  {hair}\n");
        let mut extra = Vec::new();
        if self.hair_depth {
            extra.push("hair.depth (the depth layer; this method writes none)");
        }
        if self.exact_layer {
            extra.push("the exact composite (the exact layer)");
        }
        if self.shadow_view {
            extra.push("shadow.view (the shadow layer)");
        }
        if self.deep_exact {
            extra.push(
                "deep.lists + deep.gather (every fragment with its strand: the exact deep image, the crypto mattes)",
            );
        }
        if self.deep_peel {
            extra.push("deep.gather (the deep image from the depth peel's layers)");
        }
        if self.floor {
            extra.push("the raster floor, timed after the frame");
        }
        if !extra.is_empty() {
            out += &format!("  also          {}\n", extra.join("; "));
        }
        out
    }
}

/// What the light's maps are fitted to and their size, and why (`--explain`): the receivers are every placement's drawn
/// hair inside the camera's view volume grown by the strand vertices a visible ribbon segment reads its transmittance
/// from (the camera's vertex step plus the light's, in segments) and two pixels, and its scalp inside the volume grown
/// by two pixels; `shadows.map_size = auto` sizes the maps from the visible hair's size on the image
/// (render/shadow.rs `auto_map_size`).
fn light_fit(groom: &Groom, req: &Request, shape: &SceneShape, lod: &LodPlan) -> (shadow::LightFit, String) {
    use crate::groom::schema::MapSize;
    let camera = Camera::orbit(&groom.camera, req.width, req.height);
    let view_proj = camera.proj * camera.view;
    let planes = super::camera::view_planes(view_proj);
    // Two pixels at the farthest corner of a box, scene units.
    let pixels = |b: (Vec3, Vec3)| {
        let far = shadow::corners(b)
            .iter()
            .map(|c| (*c - camera.eye).length())
            .fold(0.0f32, f32::max);
        2.0 * far / camera.focal_px.max(1e-30)
    };
    // The visible hair (its size on the image and in the light's window: auto's measure), the receivers (the hair grown
    // by the vertices a visible segment reads, and the scalp).
    let (mut hair, mut receivers) = (Vec::new(), Vec::new());
    for i in &lod.instances {
        let placed = placed_bounds(i.model, shape.hair_bounds);
        if i.decision.drawn > 0 {
            let steps = (i.decision.vertex_step + shadow::vertex_step(groom)) as f32;
            let grow = steps * shape.segment_reach * i.scale + pixels(placed);
            hair.extend(shadow::clip_box(placed, &planes, 0.0));
            receivers.extend(shadow::clip_box(placed, &planes, grow));
        }
        if groom.scalp.visible {
            let scalp = placed_bounds(i.model, shape.scalp_bounds);
            receivers.extend(shadow::clip_box(scalp, &planes, pixels(scalp)));
        }
    }
    if !groom.shadows.fit {
        receivers.clear();
    }
    let cone = shadow::cone(groom, lod.scene_bounds);
    let margin = shadow::window_margin(groom);
    // The hair's size on the image: its bounding sphere's (the level of detail's screen size), or less where part of it
    // lies outside the frame (the extent of its clipped box on the image).
    let sphere_px = lod
        .instances
        .iter()
        .filter(|i| i.in_view && i.decision.drawn > 0)
        .map(|i| i.decision.screen_size * req.height as f32)
        .fold(0.0f32, f32::max);
    let px = if lod.instances.len() > 1 {
        image_span(view_proj, camera.near, &hair, (req.width, req.height))
    } else {
        image_span(view_proj, camera.near, &hair, (req.width, req.height)).min(sphere_px)
    };
    let tight = shadow::window(&cone, &receivers, 1024, margin, 0.0);
    let share = shadow::window_share(&cone, tight, &hair);
    // The hair's extent in the light's view at unit depth, and the window side that puts n texels of it at most
    // AUTO_TEXELS_PER_PIXEL per pixel across it on the image.
    let hair_side = share * (tight[1] - tight[0]);
    let per_pixel = MapSize::AUTO_TEXELS_PER_PIXEL;
    let sparse_side = |n: u32| {
        if hair.is_empty() || px.is_nan() || px < 1.0 {
            0.0
        } else {
            hair_side * n as f32 / (per_pixel * px)
        }
    };
    let (map_size, min_side, why) = match groom.shadows.map_size {
        MapSize::Fixed(n) if groom.shadows.fit && !receivers.is_empty() => {
            // A fixed size is the density the user asked for over the scene's whole cone: the fitted window keeps that
            // density (or a sparser one, at most AUTO_TEXELS_PER_PIXEL across the visible hair per image pixel) and the
            // map drops the texels outside it, so fitting never costs more fill than the whole cone did.
            let cone_side = 2.0 * cone.tan_half;
            let tight_side = tight[1] - tight[0];
            let sparse = sparse_side(1);
            let per_texel = (cone_side / n as f32).max(sparse);
            let m = ((tight_side / per_texel).ceil() as u32).clamp(16, n);
            let side = m as f32 * per_texel;
            let min_side = side * (m as f32 - 2.0 * margin).max(1.0) / m as f32;
            let why = if m < n {
                format!(
                    "{m}² of {n}² (shadows.map_size): the fitted window ({:.2} of the scene's cone across) at the density {n}² gives the whole cone{}",
                    tight_side / cone_side,
                    if sparse > cone_side / n as f32 {
                        format!(", or less: the visible hair spans {px:.0} px of the image, at most {per_pixel} texels per pixel across it")
                    } else {
                        String::new()
                    }
                )
            } else {
                format!("{n}² (shadows.map_size)")
            };
            (m, min_side, why)
        }
        MapSize::Fixed(n) => (n, 0.0, format!("{n}² (shadows.map_size)")),
        MapSize::Auto => {
            let n = shadow::auto_map_size(px, share);
            let (lo, hi) = MapSize::AUTO_MAP_SIZES;
            let why = if hair.is_empty() {
                format!("{n}² (auto: no hair in view)")
            } else {
                format!(
                    "{n}² (auto: the visible hair spans {px:.0} px of the image and {share:.2} of the light's window; at most {per_pixel} texels across it per pixel, a power of two in {lo}..{hi})"
                )
            };
            (n, 0.0, why)
        }
    };
    (
        shadow::LightFit {
            hair: lod.hair_bounds,
            scene: lod.scene_bounds,
            receivers,
            map_size,
            min_side,
        },
        why,
    )
}

/// The larger extent, pixels, of points on a w x h image (clipped to it); the image's larger side when one lies behind
/// the near plane.
fn image_span(view_proj: glam::Mat4, near: f32, points: &[Vec3], (w, h): (u32, u32)) -> f32 {
    let (mut a, mut b) = (glam::Vec2::MAX, glam::Vec2::MIN);
    for p in points {
        let clip = view_proj * p.extend(1.0);
        if clip.w.partial_cmp(&(0.5 * near)) != Some(std::cmp::Ordering::Greater) {
            return w.max(h) as f32;
        }
        let px = glam::Vec2::new(
            (clip.x / clip.w + 1.0) * 0.5 * w as f32,
            (1.0 - clip.y / clip.w) * 0.5 * h as f32,
        );
        let px = px.clamp(glam::Vec2::ZERO, glam::Vec2::new(w as f32, h as f32));
        (a, b) = (a.min(px), b.max(px));
    }
    if points.is_empty() {
        return 0.0;
    }
    (b - a).max_element().max(0.0)
}

/// Whether the scalp's back faces can be culled: the mesh is closed and wound to face out (render/scene.rs
/// `closed_winding`), and the eye lies outside it with the near plane clear of it (the camera's: its near rectangle
/// lies closer than the scalp's bounds; the light's: it lies outside the scene's bounding sphere, which its near plane
/// bounds, render/shadow.rs `light_setup`).
fn scalp_cull(groom: &Groom, req: &Request, shape: &SceneShape) -> ScalpCull {
    if !groom.scalp.visible {
        return ScalpCull {
            camera: false,
            light: false,
            why: "hidden (scalp.visible is false): its passes only clear",
        };
    }
    if !shape.scalp_closed {
        return ScalpCull {
            camera: false,
            light: false,
            why: "every face drawn: the mesh is not closed and consistently wound (or past the 4,000,000 triangles the closed test takes)",
        };
    }
    let camera = Camera::orbit(&groom.camera, req.width, req.height);
    let (lo, hi) = shape.scalp_bounds;
    let outside = (lo - camera.eye).max(camera.eye - hi).max(Vec3::ZERO).length();
    let t = (groom.camera.fov.to_radians() * 0.5).tan();
    let aspect = req.width.max(1) as f32 / req.height.max(1) as f32;
    let near_corner = camera.near * (1.0 + t * t * (1.0 + aspect * aspect)).sqrt();
    let camera_culls = outside.is_finite() && outside > 1.01 * near_corner;
    let (slo, shi) = shape.scene_bounds;
    let light_distance = (Vec3::from(groom.light.position) - 0.5 * (slo + shi)).length();
    let light_culls = light_distance > 0.5 * (shi - slo).length() * 1.001;
    let why = match (camera_culls, light_culls) {
        (true, true) => "back faces culled: a closed mesh, the camera and the light outside it",
        (true, false) => "back faces culled for the camera (a closed mesh seen from outside); every face for the light, which is inside the scene's bounds",
        (false, true) => "back faces culled for the light (a closed mesh lit from outside); every face for the camera, whose near plane reaches the mesh's bounds",
        (false, false) => "every face drawn: the camera's near plane and the light reach the mesh's bounds",
    };
    ScalpCull {
        camera: camera_culls,
        light: light_culls,
        why,
    }
}

/// Who draws the light's maps (`shadows.raster`), and why when it is not compute.
fn light_raster(groom: &Groom, shape: &SceneShape, caps: &Caps, size: u32) -> RasterChoice {
    let hardware = |why: String| RasterChoice {
        raster: Rasterizer::Hardware,
        why,
    };
    let layers = shadow::layer_count(groom);
    if groom.shadows.raster == Raster::Hardware {
        return hardware(String::new());
    }
    if groom.shadows.method == ShadowMethod::ManyLayers {
        return hardware("many_layers (64 layers) takes hardware passes".into());
    }
    if groom.shadows.raster == Raster::Auto && size > AUTO_MAX_LIGHT_MAP {
        return hardware(format!(
            "auto, and maps over {AUTO_MAX_LIGHT_MAP}² take hardware passes (faster there: the compute passes clear, accumulate and copy every texel of every layer)"
        ));
    }
    if !caps.int64_atomics {
        return hardware("this device has no 64-bit atomics, so hardware passes".into());
    }
    if !ComputeRaster::light_fits(shape, caps.max_binding_bytes, shadow::vertex_step(groom), layers, size) {
        return hardware("the maps exceed the device's buffer limit, so hardware passes".into());
    }
    RasterChoice {
        raster: Rasterizer::Compute,
        why: String::new(),
    }
}

/// Who draws the peel layers (`transparency.raster`), and why when it is not compute.
fn peel_raster(groom: &Groom, req: &Request, shape: &SceneShape, caps: &Caps) -> RasterChoice {
    let hardware = |why: &str| RasterChoice {
        raster: Rasterizer::Hardware,
        why: why.to_string(),
    };
    let k = groom.transparency.layers;
    // The compute rasterizer drops a segment with a corner behind the eye where the hardware clips it at the near plane:
    // it runs only when every corner of the hair's bounds lies well beyond the near plane.
    let camera = Camera::orbit(&groom.camera, req.width, req.height);
    let (lo, hi) = shape.hair_bounds;
    let nearest_corner = (0..8)
        .map(|i| {
            Vec3::new(
                if i & 1 == 0 { lo.x } else { hi.x },
                if i & 2 == 0 { lo.y } else { hi.y },
                if i & 4 == 0 { lo.z } else { hi.z },
            )
        })
        .map(|c| -camera.view.transform_point3(c).z)
        .fold(f32::INFINITY, f32::min);
    match groom.transparency.raster {
        Raster::Hardware => hardware(""),
        Raster::Auto if k > AUTO_MAX_LAYERS => hardware("auto, and more than 8 layers take hardware passes"),
        // Not beyond twice the near plane, or not a number.
        _ if nearest_corner.partial_cmp(&(2.0 * camera.near.max(1e-5))) != Some(std::cmp::Ordering::Greater) => {
            hardware("the hair's bounds reach the near plane, where only hardware passes clip, so hardware passes")
        }
        _ if !caps.int64_atomics => hardware("this device has no 64-bit atomics, so hardware passes"),
        // The camera's passes draw every strand vertex.
        _ if !ComputeRaster::fits(shape, caps.max_binding_bytes, 1, k, req.width, req.height) => {
            hardware("the layers' slots exceed the device's buffer limit, so hardware passes")
        }
        _ => RasterChoice {
            raster: Rasterizer::Compute,
            why: String::new(),
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::groom::load;

    fn plan(overrides: &[&str], layers: &[Layer], caps: Caps) -> FramePlan {
        let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
        let g = load::load_default(&o).unwrap().groom;
        let shape = SceneShape {
            strands: 25_600,
            vertices_per_strand: 20,
            chunk_strands: vec![25_600],
            hair_bounds: (Vec3::splat(-1.5), Vec3::splat(1.5)),
            scene_bounds: (Vec3::splat(-1.5), Vec3::splat(1.5)),
            scalp_closed: true,
            scalp_bounds: (Vec3::splat(-1.0), Vec3::splat(1.0)),
            mean_length: 0.45,
            turn: 0.02,
            wave_turn: 0.0,
            wave_amplitude: 0.0,
            max_radius: 0.002,
            segment_reach: 0.05,
        };
        FramePlan::new(
            &g,
            &Request {
                width: 320,
                height: 180,
                layers: layers.to_vec(),
                floor: false,
            },
            &shape,
            &caps,
        )
    }

    const LAVAPIPE: Caps = Caps {
        int64_atomics: true,
        max_binding_bytes: 128 << 20,
    };
    const NO_ATOMICS: Caps = Caps {
        int64_atomics: false,
        max_binding_bytes: 128 << 20,
    };

    #[test]
    fn only_what_the_groom_and_layers_need_is_planned() {
        let p = plan(
            &[
                "shadows.enabled=false",
                "shading.rate=fragment",
                "transparency.method=opaque",
            ],
            &[Layer::Beauty],
            LAVAPIPE,
        );
        assert_eq!(
            p.passes(),
            vec![PassId::Scalp, PassId::Occlusion, PassId::HairOpaque, PassId::Readback]
        );
        // Occlusion culling needs lod.cull, lod.occlusion and a scalp to hide hair.
        for off in ["lod.cull=false", "lod.occlusion=false", "scalp.visible=false"] {
            let p = plan(
                &[
                    "shadows.enabled=false",
                    "shading.rate=fragment",
                    "transparency.method=opaque",
                    off,
                ],
                &[Layer::Beauty],
                LAVAPIPE,
            );
            assert_eq!(
                p.passes(),
                vec![PassId::Scalp, PassId::HairOpaque, PassId::Readback],
                "{off}"
            );
            assert!(p.explain().contains("occlusion     off"), "{off}: {}", p.explain());
        }
        let p = plan(
            &["shadows.enabled=false", "transparency.method=weighted_blended"],
            &[Layer::Beauty, Layer::Depth, Layer::Shadow, Layer::Exact],
            LAVAPIPE,
        );
        assert!(
            p.light.is_some() && !p.shadow_lookup,
            "a shadow layer makes maps but shading does not look them up"
        );
        assert_eq!(
            p.passes()[p.passes().len() - 10..],
            [
                PassId::Scalp,
                PassId::Occlusion,
                PassId::ShadeStrands,
                PassId::HairWeighted,
                PassId::HairDepth,
                PassId::Scalp,
                PassId::ListsDraw,
                PassId::ListsResolve,
                PassId::ShadowView,
                PassId::Readback
            ]
        );
    }

    #[test]
    fn the_rasterizer_and_its_reason_follow_the_groom_and_the_device() {
        let peel = |p: &FramePlan| match &p.hair {
            HairPath::DepthPeel { raster, .. } => raster.clone(),
            other => panic!("{other:?}"),
        };
        let p = plan(
            &["transparency.method=depth_peel", "transparency.layers=3"],
            &[Layer::Beauty],
            LAVAPIPE,
        );
        assert_eq!(peel(&p).raster, Rasterizer::Compute);
        assert_eq!(
            p.light.as_ref().unwrap().raster.raster,
            Rasterizer::Compute,
            "1024² maps: auto takes compute"
        );
        let p = plan(
            &["transparency.method=depth_peel", "transparency.layers=3"],
            &[Layer::Beauty],
            NO_ATOMICS,
        );
        assert!(
            peel(&p).why.contains("64-bit atomics") && p.light.as_ref().unwrap().raster.why.contains("64-bit atomics")
        );
        let p = plan(
            &["transparency.method=depth_peel", "transparency.layers=9"],
            &[Layer::Beauty],
            LAVAPIPE,
        );
        assert!(peel(&p).why.contains("more than 8"));
        assert_eq!(
            p.passes().iter().filter(|id| matches!(id, PassId::Peel(_))).count(),
            1,
            "a raster loop is planned as its first layer"
        );
        // A whole 4096² map (fitted, the map keeps only the texels of its window: fewer).
        let p = plan(
            &["shadows.map_size=4096", "shadows.fit=false"],
            &[Layer::Beauty],
            LAVAPIPE,
        );
        let light = p.light.unwrap();
        assert_eq!((light.raster.raster, light.opacity_passes()), (Rasterizer::Hardware, 1));
        assert!(light.raster.why.contains("over 2048²"), "{}", light.raster.why);
        // A whole 2048² map, and a 4096² one fitted to a window of at most 2048² (the size auto weighs is the fitted one).
        let p = plan(
            &["shadows.map_size=2048", "shadows.fit=false"],
            &[Layer::Beauty],
            LAVAPIPE,
        );
        assert_eq!(p.light.unwrap().raster.raster, Rasterizer::Compute);
        let p = plan(&["shadows.map_size=4096"], &[Layer::Beauty], LAVAPIPE);
        let light = p.light.unwrap();
        assert!(light.map_size <= 2048, "{}", light.map_size);
        assert_eq!(light.raster.raster, Rasterizer::Compute);
        let p = plan(&["shadows.method=many_layers"], &[Layer::Beauty], LAVAPIPE);
        assert_eq!(p.light.unwrap().opacity_passes(), 8, "64 layers, 8 per raster pass");
        assert!(plan(
            &["transparency.method=depth_peel", "camera.distance=0.5"],
            &[Layer::Beauty],
            LAVAPIPE
        )
        .explain()
        .contains("near plane"));
    }

    #[test]
    fn scalp_back_faces_are_culled_only_where_no_eye_sees_them() {
        let p = plan(&[], &[Layer::Beauty], LAVAPIPE);
        assert!(p.scalp.camera && p.scalp.light, "{}", p.scalp.why);
        let p = plan(&["camera.distance=0.5"], &[Layer::Beauty], LAVAPIPE);
        assert!(
            !p.scalp.camera && p.scalp.light,
            "the eye inside the scalp's bounds: {}",
            p.scalp.why
        );
        let p = plan(&["light.position=(0.5,0,0)"], &[Layer::Beauty], LAVAPIPE);
        assert!(
            p.scalp.camera && !p.scalp.light,
            "the light inside the scene: {}",
            p.scalp.why
        );
        assert!(p.explain().contains("every face for the light"));
        let p = plan(&["scalp.visible=false"], &[Layer::Beauty], LAVAPIPE);
        assert!(!p.scalp.camera && !p.scalp.light);
    }

    #[test]
    fn check_accepts_loops_and_the_overflow_fallback_only() {
        let p = plan(&["transparency.method=exact"], &[Layer::Beauty, Layer::Depth], LAVAPIPE);
        let mut ran = p.passes();
        assert_eq!(p.check(&ran), Ok(()));
        let lists = ran.iter().position(|id| *id == PassId::ListsResolve).unwrap();
        let depth = ran.iter().position(|id| *id == PassId::HairDepth).unwrap();
        ran.remove(depth);
        ran.splice(
            lists + 1..lists + 1,
            [PassId::ExactPeel(0), PassId::ExactPeel(1), PassId::ExactPeelEnd],
        );
        assert_eq!(p.check(&ran), Ok(()), "{ran:?}");
        ran.retain(|id| *id != PassId::Scalp);
        assert!(p.check(&ran).is_err());
    }
}
