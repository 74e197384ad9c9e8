//! The frame: a baked scene + render request in, the requested image layers (beauty, alpha, depth, peel.N) and the list of passes that ran, why, and their wall times out.
//!
//! Read `render` top to bottom: it is the whole frame, pass by pass, in data-flow order.
//! Only the passes the groom and the requested layers need are run.

use super::camera::Camera;
use super::context::{Gpu, GpuError};
use super::interpolate::{GuideBuffers, Interpolate, StrandBuffers};
use super::ribbon::{Ribbon, RibbonKind};
use super::scalp::{Scalp, ScalpKind, ScalpMesh};
use super::shadow::{self, LightSetup, ShadowMaps};
use super::targets::{self, Target, COLOR_FORMAT, DEPTH_FORMAT};
use crate::gpu::types::FrameUniforms;
use crate::groom::schema::{Absorption, Groom, Raster, ShadingRate, ShadowMethod, TransparencyMethod};
use super::compute_raster::{NearestLayers, ComputeRaster};
use super::timeline::{PassClock, Timeline};
use super::vertex_stage::VertexStage;
use super::ribbon::{CompileLog, FrameBind, Shading};
use crate::groom::Scene;
use crate::reference::{color, interpolate::InterpolateParams, shading::physical};
use std::time::Instant;
use wgpu::util::DeviceExt;

/// Most layers the exact reference peels before giving up (it stops at the first empty layer).
pub const MAX_REFERENCE_LAYERS: u32 = 1024;

/// An image layer a frame can produce.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Layer {
    /// Composited premultiplied RGBA.
    Beauty,
    /// Coverage of the beauty (its A channel).
    Alpha,
    /// Linear view depth of the nearest surface (camera.far where empty).
    Depth,
    /// One depth-peeling layer's premultiplied RGBA.
    Peel(u32),
    /// One deep opacity map layer (cumulative opacity, light space, shadows.map_size square).
    Opacity(u32),
    /// Transmittance from the light at the nearest surface, seen from the camera (1 where empty).
    Shadow,
    /// The exact transparency composite (peeling until empty), whatever the groom's method.
    Reference,
}

impl Layer {
    /// Parse a layer name as written in `--layers` and `outputs.layers`.
    pub fn parse(name: &str) -> Result<Layer, String> {
        match name {
            "beauty" => Ok(Layer::Beauty),
            "alpha" => Ok(Layer::Alpha),
            "depth" => Ok(Layer::Depth),
            "shadow" => Ok(Layer::Shadow),
            "reference" => Ok(Layer::Reference),
            _ => {
                let indexed = |prefix: &str| name.strip_prefix(prefix).and_then(|n| n.parse::<u32>().ok());
                if let Some(i) = indexed("peel.") {
                    Ok(Layer::Peel(i))
                } else if let Some(i) = indexed("opacity.") {
                    Ok(Layer::Opacity(i))
                } else {
                    Err(format!("unknown layer `{name}` (known: beauty, alpha, depth, peel.N, opacity.N, shadow, reference)"))
                }
            }
        }
    }

    /// The EXR part name.
    pub fn name(&self) -> String {
        match self {
            Layer::Beauty => "beauty".into(),
            Layer::Alpha => "alpha".into(),
            Layer::Depth => "depth".into(),
            Layer::Peel(i) => format!("peel.{i}"),
            Layer::Opacity(i) => format!("opacity.{i}"),
            Layer::Shadow => "shadow".into(),
            Layer::Reference => "reference".into(),
        }
    }

    /// Channels per pixel of this layer's image (4: RGBA, 1: single channel).
    pub fn channels(&self) -> usize {
        match self {
            Layer::Beauty | Layer::Peel(_) | Layer::Reference => 4,
            Layer::Alpha | Layer::Depth | Layer::Opacity(_) | Layer::Shadow => 1,
        }
    }
}

/// What to render.
#[derive(Clone, Debug)]
pub struct Request {
    /// Image width.
    pub width: u32,
    /// Image height.
    pub height: u32,
    /// Layers to produce.
    pub layers: Vec<Layer>,
    /// Also time the raster floor: the same strands as flat strips, no blending, no shading.
    pub floor: bool,
}

/// One pass that ran.
#[derive(Clone, Debug)]
pub struct Pass {
    /// Pass name (`interpolate`, `scalp`, `hair.blend`, `peel.0`, ...).
    pub name: String,
    /// Why it ran.
    pub why: String,
    /// Milliseconds: GPU time from the previous pass's end to this pass's end (see render/timeline.rs),
    /// or wall time (encode + submit + wait) where the device has no timestamp queries.
    pub ms: f64,
    /// Where `ms` comes from until the frame's timestamps are read.
    clock: Option<usize>,
}

impl Pass {
    /// A pass timed by the wall clock.
    pub fn wall(name: impl Into<String>, why: impl Into<String>, ms: f64) -> Pass {
        Pass { name: name.into(), why: why.into(), ms, clock: None }
    }
}

/// A rendered frame.
#[derive(Clone, Debug, Default)]
pub struct Frame {
    /// Width.
    pub width: u32,
    /// Height.
    pub height: u32,
    /// Requested layers with their pixels (`Layer::channels` per pixel, row-major from the top).
    pub layers: Vec<(Layer, Vec<f32>)>,
    /// Shadow map size (the size of `opacity.N` layers), 0 when no maps were made.
    pub shadow_map_size: u32,
    /// The passes that ran, in order.
    pub passes: Vec<Pass>,
    /// Wall time of the raster floor pass, when requested (not part of the frame).
    pub floor_ms: Option<f64>,
    /// Peel layers that held fragments.
    pub peel_layers: u32,
}

impl Frame {
    /// Pixels of a layer.
    pub fn layer(&self, layer: &Layer) -> Option<&[f32]> {
        self.layers.iter().find(|(l, _)| l == layer).map(|(_, d)| &d[..])
    }

    /// Width and height of a layer's image.
    pub fn size_of(&self, layer: &Layer) -> (u32, u32) {
        match layer {
            Layer::Opacity(_) => (self.shadow_map_size, self.shadow_map_size),
            _ => (self.width, self.height),
        }
    }

    /// Sum of pass times.
    pub fn total_ms(&self) -> f64 {
        self.passes.iter().map(|p| p.ms).sum()
    }
}

/// The GPU-side scene: guides, interpolated strands and the scalp mesh.
pub struct SceneGpu {
    /// Guides.
    pub guides: GuideBuffers,
    /// Interpolated strands.
    pub strands: StrandBuffers,
    binds: Vec<wgpu::BindGroup>,
    scalp: ScalpMesh,
    /// Bounds of every strand (guides grown by spread, noise and radius).
    pub hair_bounds: (glam::Vec3, glam::Vec3),
    /// Bounds of hair and scalp.
    pub scene_bounds: (glam::Vec3, glam::Vec3),
}

/// Pipelines and the device.
pub struct Renderer {
    /// The device.
    pub gpu: Gpu,
    frame_layout: wgpu::BindGroupLayout,
    interpolate: Interpolate,
    ribbon: Ribbon,
    scalp: Scalp,
    shadow_layout: wgpu::BindGroupLayout,
    no_shadows: shadow::ShadowMaps,
    strand_shadow: VertexStage,
    strand_shade: VertexStage,
    compiles: CompileLog,
    reference: super::reference::Reference,
    /// The compute peel (None: the device has no 64-bit atomics).
    compute_raster: Option<ComputeRaster>,
    /// Strand-chunk cap (None: the adapter's binding limit decides).
    pub max_chunk_strands: Option<u32>,
    timeline: std::sync::Mutex<Timeline>,
}

impl Renderer {
    /// Build every pipeline on `gpu`.
    pub fn new(gpu: Gpu) -> Result<Renderer, GpuError> {
        let compiles = CompileLog::default();
        let (frame_layout, interpolate, ribbon, scalp, shadow_layout, no_shadows, strand_shadow, strand_shade, reference) = gpu.scoped("pipelines", || {
            let frame_layout = gpu.device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some("comb.frame.uniforms"),
                entries: &[wgpu::BindGroupLayoutEntry {
                    binding: 0,
                    visibility: wgpu::ShaderStages::VERTEX_FRAGMENT | wgpu::ShaderStages::COMPUTE,
                    ty: wgpu::BindingType::Buffer { ty: wgpu::BufferBindingType::Uniform, has_dynamic_offset: false, min_binding_size: None },
                    count: None,
                }],
            });
            let shadow_layout = shadow::layout(&gpu);
            let interpolate = Interpolate::new(&gpu);
            let ribbon = Ribbon::new(&gpu, &frame_layout, &shadow_layout, compiles.clone());
            let scalp = Scalp::new(&gpu, &frame_layout, &shadow_layout);
            let no_shadows = shadow::allocate(&gpu, &shadow_layout, 1, 1);
            use super::vertex_stage::Buffer::{Attrs, Colors, Transmittance, Vertices};
            let strand_shadow = VertexStage::new(&gpu, "shadow_strands", false, &[Vertices, Transmittance], &frame_layout, &shadow_layout, compiles.clone());
            let strand_shade = VertexStage::new(&gpu, "shade_strands", true, &[Vertices, Attrs, Transmittance, Colors], &frame_layout, &shadow_layout, compiles.clone());
            let reference = super::reference::Reference::new(&gpu);
            let compute_raster = ComputeRaster::new(&gpu, &frame_layout, &ribbon.strand_layout, compiles.clone());
            (frame_layout, interpolate, ribbon, scalp, shadow_layout, no_shadows, strand_shadow, strand_shade, (reference, compute_raster))
        })?;
        let (reference, compute_raster) = reference;
        let timeline = std::sync::Mutex::new(Timeline::new(&gpu));
        Ok(Renderer { gpu, frame_layout, interpolate, ribbon, scalp, shadow_layout, no_shadows, strand_shadow, strand_shade, compiles, reference, compute_raster, timeline, max_chunk_strands: None })
    }

    /// Upload a scene and interpolate its strands (the `interpolate` pass).
    pub fn prepare(&self, scene: &Scene) -> Result<(SceneGpu, Pass), GpuError> {
        let t = Instant::now();
        let guides = Interpolate::upload(&self.gpu, &scene.guides);
        let strands = self.interpolate.run(&self.gpu, &guides, &InterpolateParams::from_groom(&scene.loaded.groom), self.max_chunk_strands)?;
        self.gpu.wait();
        let why = format!("{} strands x {} vertices from {} guides, {} dispatch(es)", strands.strands, strands.vertices_per_strand, guides.count, strands.chunks.len());
        let pass = Pass::wall("interpolate", why, t.elapsed().as_secs_f64() * 1e3);
        let binds = self.ribbon.bind_strands(&self.gpu, &strands);
        let scalp = Scalp::upload(&self.gpu, &scene.mesh);
        let s = &scene.loaded.groom.strands;
        let grow = s.spread + s.noise_amplitude * s.max_length * 1.5 + s.radius;
        let (lo, hi) = scene.guides.bounds();
        let hair_bounds = (lo - grow, hi + grow);
        let scene_bounds = shadow::bounds([hair_bounds.0, hair_bounds.1].into_iter().chain(scene.mesh.positions.iter().copied()));
        Ok((SceneGpu { guides, strands, binds, scalp, hair_bounds, scene_bounds }, pass))
    }

    /// Read back the vertex shading stage's radiance per strand vertex (written by the last frame rendered with shading.rate = vertex).
    pub fn read_strand_colors(&self, scene: &SceneGpu) -> Result<Vec<[f32; 4]>, GpuError> {
        let mut colors = Vec::new();
        for c in &scene.strands.chunks {
            colors.extend(bytemuck::pod_collect_to_vec::<u8, [f32; 4]>(&self.gpu.read_buffer(&c.colors, c.colors.size())?));
        }
        Ok(colors)
    }

    /// Read back the shadow_strands stage's transmittance per strand vertex (only the vertices the light drew are written; the rest keep their last value, 1 at first).
    pub fn read_strand_transmittance(&self, scene: &SceneGpu) -> Result<Vec<f32>, GpuError> {
        let mut t = Vec::new();
        for c in &scene.strands.chunks {
            t.extend(bytemuck::pod_collect_to_vec::<u8, f32>(&self.gpu.read_buffer(&c.transmittance, c.transmittance.size())?));
        }
        Ok(t)
    }

    /// Read back every interpolated strand (tests compare it with the CPU twin).
    pub fn read_strands(&self, scene: &SceneGpu) -> Result<(Vec<crate::gpu::types::StrandVertex>, Vec<crate::gpu::types::StrandAttr>), GpuError> {
        Interpolate::read_back(&self.gpu, &scene.strands)
    }

    /// Render one frame of a prepared scene.
    pub fn render(&self, groom: &Groom, scene: &SceneGpu, request: &Request) -> Result<Frame, GpuError> {
        self.gpu.scoped("frame", || self.render_unscoped(groom, scene, request))?
    }

    fn render_unscoped(&self, groom: &Groom, scene: &SceneGpu, req: &Request) -> Result<Frame, GpuError> {
        let (w, h) = (req.width, req.height);
        let camera = Camera::orbit(&groom.camera, w, h);
        let mut frame = Frame { width: w, height: h, ..Default::default() };
        let compiled_at_start = self.compiles.snapshot();
        self.timeline.lock().unwrap_or_else(|poisoned| poisoned.into_inner()).begin_frame(&self.gpu);
        let light = shadow::light_setup(groom, scene.hair_bounds, scene.scene_bounds);

        // 0. Shadows: only when shading uses them or a shadow layer is asked for.
        let wants_maps = req.layers.iter().any(|l| matches!(l, Layer::Shadow | Layer::Opacity(_)));
        let maps = if groom.shadows.enabled || wants_maps {
            Some(self.shadow_maps(&mut frame, groom, scene, &light, wants_maps)?)
        } else {
            None
        };
        let shadow_bind = &maps.as_ref().unwrap_or(&self.no_shadows).bind;
        let mut uniforms = frame_uniforms(groom, &camera, w, h);
        uniforms.wboit_depth_scale = groom.camera.distance;
        apply_shadow(&mut uniforms, groom, &light, groom.shadows.enabled, 0);
        let frame_bind = self.frame_bind(&uniforms, Shading::of(groom));
        if let (Some(maps), true) = (&maps, groom.shadows.enabled) {
            frame.passes.push(self.timed("shadow.strands", "shadows.enabled: transmittance per strand vertex, once for every hair pass", |enc| {
                // Only the vertices the light's passes drew (shadows.vertex_step); hair stages interpolate between them.
                let drawn = super::ribbon::drawn_vertices(scene.strands.vertices_per_strand, uniforms.shadow_vertex_step);
                self.strand_shadow.encode(&self.gpu, enc, &frame_bind, &maps.bind, &scene.strands, drawn);
            }));
        }
        if groom.shading.rate == ShadingRate::Vertex {
            frame.passes.push(self.timed("shade.strands", "shading.rate = vertex: the shading model once per strand vertex, for every hair pass", |enc| {
                self.strand_shade.encode(&self.gpu, enc, &frame_bind, shadow_bind, &scene.strands, scene.strands.vertices_per_strand);
            }));
        }

        // 1. Scalp: colour and depth that bound every hair layer.
        let (scalp_color, scalp_depth) = self.scalp_only(&mut frame, groom, &frame_bind, shadow_bind, scene, w, h);

        // 2. Hair, by transparency method.
        let method = groom.transparency.method;
        let mut weighted: Option<(Target, Target)> = None;
        let mut nearest: Option<NearestLayers> = None;
        // The exact reference: per-pixel fragment lists first, peeling until empty if they overflow.
        let exact = if method == TransparencyMethod::Reference { self.exact(&mut frame, groom, &frame_bind, scene, &scalp_color, &scalp_depth, w, h)? } else { None };
        let compute_peel = self.nearest_stage(groom, scene, &camera, &frame_bind, w, h);
        let (beauty_target, depth_target, peels) = match (method, compute_peel) {
            (TransparencyMethod::Opaque | TransparencyMethod::AlphaBlend, _) => {
                let (kind, name, why) = if method == TransparencyMethod::Opaque {
                    (RibbonKind::Opaque, "hair.opaque", "transparency.method = opaque")
                } else {
                    (RibbonKind::Blend, "hair.blend", "transparency.method = alpha_blend (unsorted, depth-tested and written)")
                };
                frame.passes.push(self.timed(name, why, |enc| {
                    let mut pass = begin(enc, name, &scalp_color, wgpu::LoadOp::Load, &scalp_depth, wgpu::LoadOp::Load, None);
                    self.ribbon.draw(&mut pass, kind, &frame_bind, &scene.strands, &scene.binds, &[(3, shadow_bind)]);
                }));
                (scalp_color, scalp_depth, Vec::new())
            }
            (TransparencyMethod::WeightedBlended, _) => {
                let accum = targets::target(&self.gpu, "comb.weighted.accum", COLOR_FORMAT, w, h);
                let revealage = targets::target(&self.gpu, "comb.weighted.revealage", COLOR_FORMAT, w, h);
                frame.passes.push(self.timed("hair.weighted", "transparency.method = weighted_blended (one accumulation pass)", |enc| {
                    let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
                        label: Some("comb.weighted"),
                        color_attachments: &[cleared(&accum.view, wgpu::Color::TRANSPARENT), cleared(&revealage.view, wgpu::Color::WHITE)],
                        depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                            view: &scalp_depth.view,
                            depth_ops: Some(wgpu::Operations { load: wgpu::LoadOp::Load, store: wgpu::StoreOp::Store }),
                            stencil_ops: None,
                        }),
                        timestamp_writes: None,
                        occlusion_query_set: None,
                        multiview_mask: None,
                    });
                    self.ribbon.draw(&mut pass, RibbonKind::Weighted, &frame_bind, &scene.strands, &scene.binds, &[(3, shadow_bind)]);
                }));
                weighted = Some((accum, revealage));
                let depth = self.hair_depth(&mut frame, req, "weighted blending writes no depth", &frame_bind, scene, scalp_depth, w, h);
                (scalp_color, depth, Vec::new())
            }
            (TransparencyMethod::Reference, _) if exact.is_some() => {
                let depth = self.hair_depth(&mut frame, req, "the fragment lists write no depth", &frame_bind, scene, scalp_depth, w, h);
                (scalp_color, depth, Vec::new())
            }
            (TransparencyMethod::DepthPeel, Ok(stage)) => {
                let k = groom.transparency.layers;
                let prepared = stage.prepare(&self.gpu, &scene.strands, &frame_bind, &scalp_depth, k, w, h);
                let why = format!("depth_peel, compute raster: every ribbon rasterized in compute, each pixel's {k} nearest fragments in front of the scalp kept (64-bit atomics)");
                frame.passes.push(self.timed("peel.expand", "depth_peel, compute raster: both ribbon corners of every strand vertex in window space, once", |enc| stage.encode_expand(enc, &frame_bind, &scene.binds, &prepared)));
                frame.passes.push(self.timed("peel.select", &why, |enc| stage.encode_select(enc, &frame_bind, &scene.binds, &prepared)));
                frame.passes.push(self.timed("peel.resolve", &format!("depth_peel, compute raster: the kept fragments shaded into {k} layers"), |enc| stage.encode_resolve(enc, &frame_bind, &scene.binds, &prepared)));
                nearest = Some(prepared.out);
                (scalp_color, prepared.depth, Vec::new())
            }
            (TransparencyMethod::DepthPeel | TransparencyMethod::Reference, compute_peel) => {
                let max_layers = if method == TransparencyMethod::Reference { MAX_REFERENCE_LAYERS } else { groom.transparency.layers };
                let peels = self.peel(&mut frame, method, max_layers, &frame_bind, shadow_bind, scene, &scalp_depth, w, h)?;
                if method == TransparencyMethod::DepthPeel {
                    // --explain says why peeling took raster passes.
                    if let (Err(reason), Some(first)) = (compute_peel, frame.passes.iter_mut().find(|p| p.name == "peel.0" || p.name == "peel.end")) {
                        first.why = format!("{} (transparency.raster: {reason})", first.why);
                    }
                }
                let first_depth = match peels.first() {
                    Some((_, d)) => d,
                    None => &scalp_depth,
                };
                let depth = targets::target(&self.gpu, "comb.peel.depth_out", DEPTH_FORMAT, w, h);
                let mut enc = self.gpu.device.create_command_encoder(&Default::default());
                copy_whole(&mut enc, first_depth, &depth);
                self.gpu.queue.submit([enc.finish()]);
                (scalp_color, depth, peels)
            }
        };

        // 3. The raster floor, outside the frame: flat strips, no blending, no shading.
        if req.floor {
            let color = targets::target(&self.gpu, "comb.floor.color", COLOR_FORMAT, w, h);
            let depth = targets::target(&self.gpu, "comb.floor.depth", DEPTH_FORMAT, w, h);
            // Timed alone: the frame's work is finished first, then the floor is submitted and waited for.
            self.gpu.wait();
            let t = Instant::now();
            let compiled_before = self.compiles.snapshot().1;
            let mut enc = self.gpu.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("comb.floor") });
            {
                let mut pass = begin(&mut enc, "comb.floor", &color, wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT), &depth, wgpu::LoadOp::Clear(1.0), None);
                self.ribbon.draw(&mut pass, RibbonKind::Flat, &frame_bind, &scene.strands, &scene.binds, &[]);
            }
            self.gpu.queue.submit([enc.finish()]);
            self.gpu.wait();
            frame.floor_ms = Some(t.elapsed().as_secs_f64() * 1e3 - (self.compiles.snapshot().1 - compiled_before));
        }

        // 4. Read back and composite what was asked for (passes run here are timed on their own).
        self.gpu.wait();
        let t = Instant::now();
        let compiled_at_readback = self.compiles.snapshot().1;
        let passes_before = frame.passes.len();
        let needs_beauty = req.layers.iter().any(|l| matches!(l, Layer::Beauty | Layer::Alpha));
        let mut peel_pixels = Vec::new();
        let wants_peels = needs_beauty || req.layers.iter().any(|l| matches!(l, Layer::Peel(_)));
        if !peels.is_empty() && wants_peels {
            for (c, _) in &peels {
                peel_pixels.push(targets::read(&self.gpu, c)?);
            }
        }
        if let Some(n) = &nearest {
            frame.peel_layers = n.filled(&self.gpu)?;
            if wants_peels {
                for i in 0..frame.peel_layers {
                    peel_pixels.push(n.read(&self.gpu, i)?);
                }
            }
        }
        let beauty = if needs_beauty {
            let mut base = targets::read(&self.gpu, &beauty_target)?;
            if !peel_pixels.is_empty() {
                composite_under(&peel_pixels, &mut base);
            }
            if let Some(pixels) = &exact {
                base.copy_from_slice(pixels);
            }
            if let Some((accum, revealage)) = &weighted {
                composite_weighted(&targets::read(&self.gpu, accum)?, &targets::read(&self.gpu, revealage)?, &mut base);
            }
            Some(base)
        } else {
            None
        };
        let reference = if req.layers.contains(&Layer::Reference) {
            if method == TransparencyMethod::Reference {
                beauty.clone()
            } else {
                let (color, depth) = self.scalp_only(&mut frame, groom, &frame_bind, shadow_bind, scene, w, h);
                match self.exact(&mut frame, groom, &frame_bind, scene, &color, &depth, w, h)? {
                    Some(pixels) => Some(pixels),
                    None => {
                        let layers = self.peel(&mut frame, TransparencyMethod::Reference, MAX_REFERENCE_LAYERS, &frame_bind, shadow_bind, scene, &depth, w, h)?;
                        let mut base = targets::read(&self.gpu, &color)?;
                        let pixels: Vec<Vec<f32>> = layers.iter().map(|(c, _)| targets::read(&self.gpu, c)).collect::<Result<_, _>>()?;
                        composite_under(&pixels, &mut base);
                        Some(base)
                    }
                }
            }
        } else {
            None
        };
        let shadow_view = if req.layers.contains(&Layer::Shadow) { Some(self.shadow_view(&mut frame, groom, &frame_bind, maps.as_ref().expect("maps exist when a shadow layer is requested"), scene, w, h)?) } else { None };
        for layer in &req.layers {
            let pixels = match layer {
                Layer::Beauty => beauty.clone().unwrap_or_default(),
                Layer::Alpha => beauty.as_ref().map(|b| b.chunks_exact(4).map(|p| p[3]).collect()).unwrap_or_default(),
                Layer::Depth => targets::read(&self.gpu, &depth_target)?.into_iter().map(|d| camera.linear_depth(d)).collect(),
                Layer::Peel(i) => match peel_pixels.get(*i as usize) {
                    Some(p) => p.clone(),
                    None => vec![0.0; (w * h * 4) as usize], // peeling stopped early: this layer is empty
                },
                Layer::Reference => reference.clone().unwrap_or_default(),
                Layer::Shadow => shadow_view.clone().unwrap_or_default(),
                Layer::Opacity(i) => {
                    let maps = maps.as_ref().expect("maps exist when an opacity layer is requested");
                    let rgba = targets::read_layer(&self.gpu, &maps.opacity, i / 4)?;
                    rgba.chunks_exact(4).map(|p| p[(i % 4) as usize]).collect()
                }
            };
            frame.layers.push((layer.clone(), pixels));
        }
        let times = self.timeline.lock().unwrap_or_else(|poisoned| poisoned.into_inner()).finish(&self.gpu)?;
        for p in &mut frame.passes {
            if let Some(i) = p.clock.take() {
                p.ms = times.get(i).copied().unwrap_or(f64::NAN);
            }
        }
        let nested: f64 = frame.passes[passes_before..].iter().map(|p| p.ms).sum();
        let (built, compiled_ms) = self.compiles.snapshot();
        let why = format!("layers: {}", req.layers.iter().map(Layer::name).collect::<Vec<_>>().join(", "));
        frame.passes.push(Pass::wall("readback", why, (t.elapsed().as_secs_f64() * 1e3 - nested - (compiled_ms - compiled_at_readback)).max(0.0)));
        if built > compiled_at_start.0 {
            let why = format!("{} pipeline variant(s) built on first use (once per renderer, for this frame's shading model and rate)", built - compiled_at_start.0);
            frame.passes.push(Pass::wall("compile", why, compiled_ms - compiled_at_start.1));
        }
        Ok(frame)
    }

    /// Depth peeling, front to back, until `max_layers` or the first empty layer.
    #[allow(clippy::too_many_arguments)]
    fn peel(
        &self,
        frame: &mut Frame,
        method: TransparencyMethod,
        max_layers: u32,
        frame_bind: &FrameBind,
        shadow_bind: &wgpu::BindGroup,
        scene: &SceneGpu,
        scalp_depth: &Target,
        w: u32,
        h: u32,
    ) -> Result<Vec<(Target, Target)>, GpuError> {
        // One occlusion query per layer, each resolved to its own aligned slot; the CPU reads each layer's count before drawing the next,
        // so peeling stops at the first empty layer.
        const SLOT: u64 = wgpu::QUERY_RESOLVE_BUFFER_ALIGNMENT;
        let query = self.gpu.device.create_query_set(&wgpu::QuerySetDescriptor { label: Some("comb.peel.samples"), ty: wgpu::QueryType::Occlusion, count: max_layers.max(1) });
        let resolve = self.gpu.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("comb.peel.samples"),
            size: SLOT * max_layers.max(1) as u64,
            usage: wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        let samples = |i: u32| -> Result<u64, GpuError> {
            let bytes = self.gpu.read_buffer_at(&resolve, SLOT * i as u64, 8)?;
            Ok(u64::from_le_bytes(bytes[..8].try_into().expect("8 bytes")))
        };
        let mut layers: Vec<(Target, Target)> = Vec::new();
        for i in 0..max_layers {
            let color = targets::target(&self.gpu, "comb.peel.color", COLOR_FORMAT, w, h);
            let depth = targets::target(&self.gpu, "comb.peel.depth", DEPTH_FORMAT, w, h);
            // Layer 0 has nothing in front of it (RibbonKind::PeelFirst); later layers peel behind the previous one.
            let peel_bind = layers.last().map(|(_, d)| self.ribbon.bind_peel_depth(&self.gpu, &d.view));
            let why = match method {
                TransparencyMethod::Reference => "reference: peel until a layer is empty".to_string(),
                _ => format!("depth_peel: layer {} of at most {max_layers}", i + 1),
            };
            let name = if method == TransparencyMethod::Reference { format!("reference.{i}") } else { format!("peel.{i}") };
            let mut pass = self.timed(&name, &why, |enc| {
                copy_whole(enc, scalp_depth, &depth);
                {
                    let mut pass = begin(enc, "comb.peel", &color, wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT), &depth, wgpu::LoadOp::Load, Some(&query));
                    pass.begin_occlusion_query(i);
                    match &peel_bind {
                        None => self.ribbon.draw(&mut pass, RibbonKind::PeelFirst, frame_bind, &scene.strands, &scene.binds, &[(3, shadow_bind)]),
                        Some(previous) => self.ribbon.draw(&mut pass, RibbonKind::Peel, frame_bind, &scene.strands, &scene.binds, &[(2, previous), (3, shadow_bind)]),
                    }
                    pass.end_occlusion_query();
                }
                enc.resolve_query_set(&query, i..i + 1, &resolve, SLOT * i as u64);
            });
            if samples(i)? == 0 {
                // The pass found no fragment behind the previous layer: peeling stops.
                pass.name = format!("{}.end", name.split('.').next().unwrap_or("peel"));
                pass.why = format!("layer {} is empty: peeling stops", i + 1);
                frame.passes.push(pass);
                break;
            }
            frame.passes.push(pass);
            layers.push((color, depth));
            if method == TransparencyMethod::Reference && i + 1 == max_layers {
                return Err(GpuError::Stage { stage: "reference", message: format!("more than {MAX_REFERENCE_LAYERS} layers of fragments; the exact reference did not finish") });
            }
        }
        frame.peel_layers = layers.len() as u32;
        Ok(layers)
    }

    /// The exact reference by per-pixel fragment lists; `None` (with the reason in the pass list) when they overflow.
    #[allow(clippy::too_many_arguments)]
    fn exact(&self, frame: &mut Frame, groom: &Groom, frame_bind: &FrameBind, scene: &SceneGpu, scalp_color: &Target, scalp_depth: &Target, w: u32, h: u32) -> Result<Option<Vec<f32>>, GpuError> {
        let lists = super::reference::Reference::lists(&self.gpu, w, h, groom.transparency.reference_budget);
        let bind = super::reference::Reference::bind_lists(&self.gpu, &self.ribbon.list_layout, scalp_depth, &lists);
        let scratch = targets::target(&self.gpu, "comb.reference.scratch_depth", DEPTH_FORMAT, w, h);
        let why = format!("reference: every fragment into per-pixel lists ({} nodes, {} per pixel)", lists.capacity, groom.transparency.reference_budget);
        frame.passes.push(self.timed("reference.lists", &why, |enc| {
            let mut pass = begin_depth(enc, "comb.reference.lists", &scratch);
            self.ribbon.draw(&mut pass, RibbonKind::FragmentList, frame_bind, &scene.strands, &scene.binds, &[(2, &bind)]);
        }));
        let t = Instant::now();
        let resolved = self.reference.resolve(&self.gpu, &lists, scalp_color, w, h)?;
        let why = match &resolved {
            Some(_) => "reference: sort every pixel's fragments and composite front to back".to_string(),
            None => "reference: the fragment lists overflowed (raise transparency.reference_budget); falling back to exact peeling until empty".to_string(),
        };
        frame.passes.push(Pass::wall("reference.resolve", why, t.elapsed().as_secs_f64() * 1e3));
        Ok(resolved)
    }

    /// The compute rasterizer when this frame's light maps use it (shadows.raster), else why not.
    fn light_stage(&self, groom: &Groom, scene: &SceneGpu, light_bind: &FrameBind, light: &LightSetup) -> Result<&ComputeRaster, &'static str> {
        if groom.shadows.raster == Raster::Hardware {
            return Err("hardware");
        }
        if groom.shadows.method == ShadowMethod::Reference {
            return Err("the 64-layer reference takes hardware passes");
        }
        if groom.shadows.raster == Raster::Auto && light.map_size > super::compute_raster::AUTO_MAX_LIGHT_MAP {
            return Err("auto, and maps over 1024² take hardware passes (faster there: wide strands, big copies)");
        }
        let stage = self.compute_raster.as_ref().ok_or("this device has no 64-bit atomics, so hardware passes")?;
        if ComputeRaster::light_fits(&self.gpu, &scene.strands, light_bind.vertex_step, light.layers, light.map_size) {
            Ok(stage)
        } else {
            Err("the maps exceed the device's buffer limit, so hardware passes")
        }
    }

    /// The compute rasterizer when this frame's depth peeling uses it (transparency.raster), else why not.
    fn nearest_stage(&self, groom: &Groom, scene: &SceneGpu, camera: &Camera, frame_bind: &FrameBind, w: u32, h: u32) -> Result<&ComputeRaster, &'static str> {
        let k = groom.transparency.layers;
        // The compute rasterizer drops a segment with a corner behind the eye where the hardware clips it at the near plane:
        // it runs only when every corner of the hair's bounds lies well beyond the near plane.
        let (lo, hi) = scene.hair_bounds;
        let nearest_corner = (0..8)
            .map(|i| glam::Vec3::new(if i & 1 == 0 { lo.x } else { hi.x }, if i & 2 == 0 { lo.y } else { hi.y }, if i & 4 == 0 { lo.z } else { hi.z }))
            .map(|c| -camera.view.transform_point3(c).z)
            .fold(f32::INFINITY, f32::min);
        match groom.transparency.raster {
            Raster::Hardware => Err("hardware"),
            Raster::Auto if k > super::compute_raster::AUTO_MAX_LAYERS => Err("auto, and more than 8 layers take hardware passes"),
            _ if !(nearest_corner > 2.0 * camera.near.max(1e-5)) => Err("the hair's bounds reach the near plane, where only hardware passes clip, so hardware passes"),
            _ => {
                let stage = self.compute_raster.as_ref().ok_or("this device has no 64-bit atomics, so hardware passes")?;
                if ComputeRaster::fits(&self.gpu, &scene.strands, frame_bind.vertex_step, k, w, h) {
                    Ok(stage)
                } else {
                    Err("the layers' slots exceed the device's buffer limit, so hardware passes")
                }
            }
        }
    }

    fn frame_bind(&self, uniforms: &FrameUniforms, shading: Shading) -> FrameBind {
        let buffer = self.gpu.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("comb.frame.uniforms"),
            contents: bytemuck::bytes_of(uniforms),
            usage: wgpu::BufferUsages::UNIFORM,
        });
        let bind = self.gpu.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("comb.frame.uniforms"),
            layout: &self.frame_layout,
            entries: &[wgpu::BindGroupEntry { binding: 0, resource: buffer.as_entire_binding() }],
        });
        FrameBind { bind, shading, vertex_step: uniforms.vertex_step.max(1) }
    }

    /// The nearest hair (or scalp) depth, by a depth-only hair pass, when the depth layer is requested and the method wrote none; else the scalp's depth.
    #[allow(clippy::too_many_arguments)]
    fn hair_depth(&self, frame: &mut Frame, req: &Request, why: &str, frame_bind: &FrameBind, scene: &SceneGpu, scalp_depth: Target, w: u32, h: u32) -> Target {
        if !req.layers.contains(&Layer::Depth) {
            return scalp_depth;
        }
        let depth = targets::target(&self.gpu, "comb.hair.depth", DEPTH_FORMAT, w, h);
        frame.passes.push(self.timed("hair.depth", &format!("the depth layer is requested and {why}"), |enc| {
            copy_whole(enc, &scalp_depth, &depth);
            let mut pass = begin_depth_load(enc, "comb.hair.depth", &depth);
            self.ribbon.draw(&mut pass, RibbonKind::DepthOnly, frame_bind, &scene.strands, &scene.binds, &[]);
        }));
        depth
    }

    /// The scalp pass: lit scalp colour and its depth (cleared only, when hidden).
    #[allow(clippy::too_many_arguments)]
    fn scalp_only(&self, frame: &mut Frame, groom: &Groom, frame_bind: &FrameBind, shadow_bind: &wgpu::BindGroup, scene: &SceneGpu, w: u32, h: u32) -> (Target, Target) {
        let color = targets::target(&self.gpu, "comb.scalp.color", COLOR_FORMAT, w, h);
        let depth = targets::target(&self.gpu, "comb.scalp.depth", DEPTH_FORMAT, w, h);
        let why = if groom.scalp.visible { "scalp.visible: the mesh hides hair behind it" } else { "scalp hidden: clears colour and depth only" };
        frame.passes.push(self.timed("scalp", why, |enc| {
            let mut pass = begin(enc, "comb.scalp", &color, wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT), &depth, wgpu::LoadOp::Clear(1.0), None);
            if groom.scalp.visible {
                self.scalp.draw(&mut pass, ScalpKind::Shaded, &frame_bind.bind, Some(shadow_bind), &scene.scalp);
            }
        }));
        (color, depth)
    }

    /// Deep opacity maps from the light: scalp depth, hair Z0, then cumulative opacity, 8 layers per pass.
    fn shadow_maps(&self, frame: &mut Frame, groom: &Groom, scene: &SceneGpu, light: &LightSetup, asked: bool) -> Result<ShadowMaps, GpuError> {
        let size = light.map_size;
        let maps = shadow::allocate(&self.gpu, &self.shadow_layout, size, light.layers);
        frame.shadow_map_size = size;
        let why_prefix = if groom.shadows.enabled { "shadows.enabled" } else if asked { "a shadow or opacity layer is requested" } else { "" };
        let mut base = frame_uniforms(groom, &light.camera, size, size);
        apply_shadow(&mut base, groom, light, false, 0);
        base.vertex_step = base.shadow_vertex_step;
        let light_bind = self.frame_bind(&base, Shading::default());
        frame.passes.push(self.timed("shadow.scalp", &format!("{why_prefix}: the scalp's depth from the light (it occludes hair behind it)"), |enc| {
            let mut pass = begin_depth(enc, "comb.shadow.scalp", &maps.scalp);
            if groom.scalp.visible {
                self.scalp.draw(&mut pass, ScalpKind::DepthOnly, &light_bind.bind, None, &scene.scalp);
            }
        }));
        let compute = self.light_stage(groom, scene, &light_bind, light);
        if let Ok(stage) = compute {
            let prepared = stage.prepare_light(&self.gpu, &scene.strands, &light_bind, light.layers, size);
            frame.passes.push(self.timed("shadow.expand", &format!("{why_prefix}, compute raster: both ribbon corners of every vertex the light draws, in the map's window, once"), |enc| {
                stage.encode_light_expand(enc, &light_bind, &scene.binds, &prepared);
            }));
            frame.passes.push(self.timed("shadow.z0", &format!("{why_prefix}, compute raster: the nearest hair depth from the light (Z0), by atomic min"), |enc| {
                stage.encode_light_z0(enc, &light_bind, &scene.binds, &prepared, &maps.z0);
            }));
            let views = [shadow::opacity_layer_view(&maps, 0), shadow::opacity_layer_view(&maps, 1)];
            frame.passes.push(self.timed("shadow.opacity.0", &format!("{why_prefix}, compute raster: opacity layers 0..{} of {}, by fixed-point atomic adds", light.layers, light.layers), |enc| {
                stage.encode_light_opacity(enc, &light_bind, &scene.binds, &prepared, [&views[0], &views[1]]);
            }));
            return Ok(maps);
        }
        let reason = compute.err().unwrap_or_default();
        frame.passes.push(self.timed("shadow.z0", &format!("{why_prefix}: the nearest hair depth from the light (Z0) (shadows.raster: {reason})"), |enc| {
            let mut pass = begin_depth(enc, "comb.shadow.z0", &maps.z0);
            self.ribbon.draw(&mut pass, RibbonKind::DepthOnly, &light_bind, &scene.strands, &scene.binds, &[]);
        }));
        let z0_bind = self.ribbon.bind_peel_depth(&self.gpu, &maps.z0.view);
        let passes = light.layers.div_ceil(shadow::LAYERS_PER_PASS);
        for p in 0..passes {
            let mut u = base;
            u.shadow_layer_base = p * shadow::LAYERS_PER_PASS;
            let bind = self.frame_bind(&u, Shading::default());
            let views = [shadow::opacity_layer_view(&maps, 2 * p), shadow::opacity_layer_view(&maps, 2 * p + 1)];
            let why = format!("{why_prefix}: opacity layers {}..{} of {}", u.shadow_layer_base, (u.shadow_layer_base + shadow::LAYERS_PER_PASS).min(light.layers), light.layers);
            // A pass with at most 4 layers left draws into one target.
            let (kind, targets) = if light.layers - u.shadow_layer_base <= 4 { (RibbonKind::Opacity4, 1) } else { (RibbonKind::Opacity, 2) };
            let attachments = [cleared(&views[0], wgpu::Color::TRANSPARENT), cleared(&views[1], wgpu::Color::TRANSPARENT)];
            frame.passes.push(self.timed(&format!("shadow.opacity.{p}"), &why, |enc| {
                let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
                    label: Some("comb.shadow.opacity"),
                    color_attachments: &attachments[..targets],
                    depth_stencil_attachment: None,
                    timestamp_writes: None,
                    occlusion_query_set: None,
                    multiview_mask: None,
                });
                self.ribbon.draw(&mut pass, kind, &bind, &scene.strands, &scene.binds, &[(2, &z0_bind)]);
            }));
        }
        Ok(maps)
    }

    /// The `shadow` layer: transmittance at the nearest surface (hair or scalp), 1 where nothing is.
    #[allow(clippy::too_many_arguments)]
    fn shadow_view(&self, frame: &mut Frame, groom: &Groom, frame_bind: &FrameBind, maps: &ShadowMaps, scene: &SceneGpu, w: u32, h: u32) -> Result<Vec<f32>, GpuError> {
        let color = targets::target(&self.gpu, "comb.shadow.view", COLOR_FORMAT, w, h);
        let depth = targets::target(&self.gpu, "comb.shadow.view_depth", DEPTH_FORMAT, w, h);
        frame.passes.push(self.timed("shadow.view", "the shadow layer is requested: transmittance at the nearest surface", |enc| {
            let mut pass = begin(enc, "comb.shadow.view", &color, wgpu::LoadOp::Clear(wgpu::Color::WHITE), &depth, wgpu::LoadOp::Clear(1.0), None);
            if groom.scalp.visible {
                self.scalp.draw(&mut pass, ScalpKind::ShadowOut, &frame_bind.bind, Some(&maps.bind), &scene.scalp);
            }
            self.ribbon.draw(&mut pass, RibbonKind::ShadowOut, frame_bind, &scene.strands, &scene.binds, &[(3, &maps.bind)]);
        }));
        Ok(targets::read(&self.gpu, &color)?.chunks_exact(4).map(|p| p[0]).collect())
    }

    /// Encode and submit one pass on the frame's timeline (its time is filled in when the frame is read back).
    fn timed(&self, name: &str, why: &str, encode: impl FnOnce(&mut wgpu::CommandEncoder)) -> Pass {
        let clock = self.timeline.lock().unwrap_or_else(|poisoned| poisoned.into_inner()).run(&self.gpu, &self.compiles, name, encode);
        match clock {
            PassClock::Wall(ms) => Pass::wall(name, why, ms),
            PassClock::Mark(i) => Pass { name: name.to_string(), why: why.to_string(), ms: f64::NAN, clock: Some(i) },
        }
    }
}

fn begin<'a>(
    enc: &'a mut wgpu::CommandEncoder,
    label: &str,
    color: &'a Target,
    color_load: wgpu::LoadOp<wgpu::Color>,
    depth: &'a Target,
    depth_load: wgpu::LoadOp<f32>,
    query: Option<&'a wgpu::QuerySet>,
) -> wgpu::RenderPass<'a> {
    enc.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some(label),
        color_attachments: &[Some(wgpu::RenderPassColorAttachment {
            view: &color.view,
            depth_slice: None,
            resolve_target: None,
            ops: wgpu::Operations { load: color_load, store: wgpu::StoreOp::Store },
        })],
        depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
            view: &depth.view,
            depth_ops: Some(wgpu::Operations { load: depth_load, store: wgpu::StoreOp::Store }),
            stencil_ops: None,
        }),
        timestamp_writes: None,
        occlusion_query_set: query,
        multiview_mask: None,
    })
}

fn begin_depth<'a>(enc: &'a mut wgpu::CommandEncoder, label: &str, depth: &'a Target) -> wgpu::RenderPass<'a> {
    enc.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some(label),
        color_attachments: &[],
        depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
            view: &depth.view,
            depth_ops: Some(wgpu::Operations { load: wgpu::LoadOp::Clear(1.0), store: wgpu::StoreOp::Store }),
            stencil_ops: None,
        }),
        timestamp_writes: None,
        occlusion_query_set: None,
        multiview_mask: None,
    })
}

fn cleared(view: &wgpu::TextureView, clear: wgpu::Color) -> Option<wgpu::RenderPassColorAttachment<'_>> {
    Some(wgpu::RenderPassColorAttachment {
        view,
        depth_slice: None,
        resolve_target: None,
        ops: wgpu::Operations { load: wgpu::LoadOp::Clear(clear), store: wgpu::StoreOp::Store },
    })
}

fn begin_depth_load<'a>(enc: &'a mut wgpu::CommandEncoder, label: &str, depth: &'a Target) -> wgpu::RenderPass<'a> {
    enc.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some(label),
        color_attachments: &[],
        depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
            view: &depth.view,
            depth_ops: Some(wgpu::Operations { load: wgpu::LoadOp::Load, store: wgpu::StoreOp::Store }),
            stencil_ops: None,
        }),
        timestamp_writes: None,
        occlusion_query_set: None,
        multiview_mask: None,
    })
}

/// Resolve weighted blended OIT over `base`: colour = accum.rgb / accum.a, coverage = 1 - revealage.
pub fn composite_weighted(accum: &[f32], revealage: &[f32], base: &mut [f32]) {
    for (px, out) in base.chunks_exact_mut(4).enumerate() {
        let a = &accum[px * 4..px * 4 + 4];
        let coverage = (1.0 - revealage[px * 4]).clamp(0.0, 1.0);
        let norm = a[3].max(1e-5);
        for c in 0..3 {
            out[c] = a[c] / norm * coverage + (1.0 - coverage) * out[c];
        }
        out[3] = coverage + (1.0 - coverage) * out[3];
    }
}

/// Fill the shadow fields of frame uniforms.
pub fn apply_shadow(u: &mut FrameUniforms, g: &Groom, light: &LightSetup, enabled: bool, layer_base: u32) {
    u.shadow_enabled = enabled as u32;
    u.shadow_layers = light.layers;
    u.light_view_proj = (light.camera.proj * light.camera.view).to_cols_array_2d();
    u.shadow_near = light.camera.near;
    u.shadow_far = light.camera.far;
    u.shadow_k = g.shadows.intensity;
    u.shadow_step = light.step;
    u.shadow_spacing = light.spacing;
    u.shadow_layer_base = layer_base;
    u.shadow_map_size = light.map_size as f32;
    u.pcf_radius = g.shadows.pcf_radius;
    u.scalp_bias = 1e-3 * light.extent.max(light.camera.far - light.camera.near);
    // The many-layer reference is what the approximations are scored against: every vertex.
    u.shadow_vertex_step = if g.shadows.method == ShadowMethod::Reference { 1 } else { g.shadows.vertex_step.max(1) };
}

fn copy_whole(enc: &mut wgpu::CommandEncoder, from: &Target, to: &Target) {
    enc.copy_texture_to_texture(from.texture.as_image_copy(), to.texture.as_image_copy(), from.texture.size());
}

/// Composite peeled layers front to back with under-blending, then over `base` (the scalp):
/// `C += (1 - A) c_i`, `A += (1 - A) a_i`, finally `C += (1 - A) C_base`.
pub fn composite_under(layers: &[Vec<f32>], base: &mut [f32]) {
    for (px, out) in base.chunks_exact_mut(4).enumerate() {
        let mut acc = [0.0f32; 4];
        for layer in layers {
            let src = &layer[px * 4..px * 4 + 4];
            let t = 1.0 - acc[3];
            for c in 0..4 {
                acc[c] += t * src[c];
            }
        }
        let t = 1.0 - acc[3];
        for c in 0..4 {
            out[c] = acc[c] + t * out[c];
        }
    }
}

/// The uniforms of a frame.
pub fn frame_uniforms(g: &Groom, camera: &Camera, w: u32, h: u32) -> FrameUniforms {
    let base = color::strand_color(g.strands.color, 0.0, 0.0);
    let sigma_a = match g.shading.absorption {
        Absorption::Color => physical::sigma_a_from_color(base, g.shading.beta_n),
        Absorption::Melanin => physical::sigma_a_from_melanin(g.shading.eumelanin, g.shading.pheomelanin),
    };
    FrameUniforms {
        view_proj: (camera.proj * camera.view).to_cols_array_2d(),
        view: camera.view.to_cols_array_2d(),
        camera_position: camera.eye.to_array(),
        focal_px: camera.focal_px,
        light_position: g.light.position,
        light_intensity: g.light.intensity,
        light_color: g.light.color,
        opacity: g.strands.opacity,
        base_color: base.to_array(),
        color_variation: g.strands.color_variation,
        viewport: [w as f32, h as f32],
        vertices: g.strands.vertices,
        ka: g.shading.ka,
        kd: g.shading.kd,
        ks: g.shading.ks,
        kajiya_kay_p: g.shading.kajiya_kay_p,
        alpha_r_deg: g.shading.alpha_r,
        beta_r: g.shading.beta_r,
        beta_m: g.shading.beta_m,
        beta_n: g.shading.beta_n,
        sigma_a: sigma_a.to_array(),
        alpha_deg: g.shading.alpha,
        eta: g.shading.eta,
        min_width_px: 1.0,
        vertex_step: 1,
        ..Default::default()
    }
}
