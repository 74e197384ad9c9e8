//! The frame's passes, one file each: a `FrameCtx` (device, pipelines, groom, scene, plan, cameras, the pass timeline) and the previous passes' typed outputs in, each pass's typed output out.
//!
//! frame.rs calls them in data-flow order; each file says what goes in and out and names its WGSL.

pub mod composite;
pub mod deep;
pub mod floor;
pub mod fragment_lists;
pub mod hair;
pub mod interpolate;
pub mod light_maps;
pub mod list_buffers;
pub mod occlusion;
pub mod peel;
pub mod readback;
pub mod scalp;
pub mod shade;
pub mod shadow_lookup;
pub mod shadow_view;
pub mod simulate;
pub mod weighted;

use std::cell::RefCell;
use std::sync::Mutex;

use super::camera::Camera;
use super::compute_raster::{ComputeRaster, NearestLayers};
use super::context::Gpu;
use super::pipeline::{CompileLog, FrameBind, Shading};
use super::plan::FramePlan;
use super::record::{Pass, PassId, Request};
use super::ribbon::Ribbon;
use super::scene::SceneGpu;
use super::shaders::Stage;
use super::shadow::{self, LightSetup, ShadowMaps};
use super::targets::{Target, TexturePool};
use super::timeline::{PassClock, Timeline};
use super::uniforms;
use super::vertex_stage::{Buffer, VertexStage};
use crate::gpu::types::FrameUniforms;
use crate::groom::schema::Groom;
use wgpu::util::DeviceExt;

/// Every pipeline and layout the passes use, built once per renderer (hair variants on first use).
pub struct Pipelines {
    pub(crate) frame_layout: wgpu::BindGroupLayout,
    pub(crate) interpolate: interpolate::Interpolate,
    pub(crate) ribbon: Ribbon,
    pub(crate) scalp: scalp::Scalp,
    pub(crate) occlusion: occlusion::Occlusion,
    pub(crate) shadow_layout: wgpu::BindGroupLayout,
    /// 1x1 maps bound where shading reads no shadows.
    pub(crate) no_shadows: ShadowMaps,
    pub(crate) strand_shadow: VertexStage,
    pub(crate) strand_shade: VertexStage,
    pub(crate) fragment_lists: fragment_lists::Resolve,
    /// The compute rasterizer (None: the device has no 64-bit atomics).
    pub(crate) compute_raster: Option<ComputeRaster>,
    pub(crate) compiles: CompileLog,
    /// The frames' render targets and maps, kept for the next frame.
    pub(crate) targets: TexturePool,
}

impl Pipelines {
    /// Build every pipeline on `gpu`.
    pub fn new(gpu: &Gpu) -> Pipelines {
        let compiles = CompileLog::default();
        let frame_layout = gpu.device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("comb.frame.uniforms"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX_FRAGMENT | wgpu::ShaderStages::COMPUTE,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            }],
        });
        let shadow_layout = shadow::layout(gpu);
        let ribbon = Ribbon::new(gpu, &frame_layout, &shadow_layout, compiles.clone());
        let targets = TexturePool::default();
        let compute_raster = ComputeRaster::new(gpu, &frame_layout, &ribbon.strand_layout, compiles.clone());
        use Buffer::{Attrs, Colors, Hidden, Instance, Looks, Transmittance, Vertices};
        Pipelines {
            interpolate: interpolate::Interpolate::new(gpu),
            scalp: scalp::Scalp::new(gpu, &frame_layout, &shadow_layout),
            occlusion: occlusion::Occlusion::new(gpu, &frame_layout),
            no_shadows: shadow::allocate(gpu, &targets, &shadow_layout, 1, 1),
            strand_shadow: VertexStage::new(
                gpu,
                Stage::ShadowStrands,
                &[Vertices, Attrs, Instance, Hidden, Transmittance],
                &frame_layout,
                &shadow_layout,
                compiles.clone(),
            ),
            strand_shade: VertexStage::new(
                gpu,
                Stage::ShadeStrands,
                &[Vertices, Attrs, Transmittance, Instance, Looks, Hidden, Colors],
                &frame_layout,
                &shadow_layout,
                compiles.clone(),
            ),
            fragment_lists: fragment_lists::Resolve::new(gpu),
            compute_raster,
            ribbon,
            frame_layout,
            shadow_layout,
            compiles,
            targets,
        }
    }
}

/// What every pass of one frame reads, and the passes it has run.
pub struct FrameCtx<'a> {
    /// The device.
    pub gpu: &'a Gpu,
    /// The pipelines.
    pub pipes: &'a Pipelines,
    /// The groom.
    pub groom: &'a Groom,
    /// The prepared scene.
    pub scene: &'a SceneGpu,
    /// What runs, and why.
    pub plan: &'a FramePlan,
    /// What was asked.
    pub req: &'a Request,
    /// Image width and height.
    pub size: (u32, u32),
    /// The camera.
    pub camera: Camera,
    /// The light's camera and layers.
    pub light: LightSetup,
    /// The camera's uniforms (group 0 of every camera pass).
    pub view: FrameBind,
    /// The values `view` holds.
    pub view_uniforms: FrameUniforms,
    /// The strands every pass draws: each placement's level-of-detail prefix of the rank order (`plan.lod`).
    pub strands: crate::render::scene::StrandBuffers,
    /// One ribbon bind group (group 1) per chunk of `strands`.
    pub binds: Vec<wgpu::BindGroup>,
    /// The scalp's placements (an instance vertex buffer of object-to-world matrices) and their count.
    pub scalp_instances: (wgpu::Buffer, u32),
    timeline: &'a Mutex<Timeline>,
    passes: RefCell<Vec<Pass>>,
}

impl<'a> FrameCtx<'a> {
    /// Start a frame: cameras, the camera's uniforms, the timeline.
    pub fn begin(
        gpu: &'a Gpu,
        pipes: &'a Pipelines,
        timeline: &'a Mutex<Timeline>,
        groom: &'a Groom,
        scene: &'a SceneGpu,
        plan: &'a FramePlan,
        req: &'a Request,
    ) -> FrameCtx<'a> {
        let size = plan.size;
        let camera = Camera::orbit(&groom.camera, size.0, size.1);
        let light = plan.light_setup;
        timeline
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner())
            .begin_frame(gpu);
        let mut camera_uniforms = uniforms::camera_uniforms(groom, &camera, &light, size);
        uniforms::apply_lod(&mut camera_uniforms, plan.lod.cull);
        camera_uniforms.occlusion = plan.occlusion as u32;
        let view = bind(gpu, pipes, &camera_uniforms, Shading::of(groom));
        let placements: Vec<_> = plan
            .lod
            .instances
            .iter()
            .map(|i| {
                let instance = crate::gpu::types::StrandInstance::new(
                    i.model,
                    i.scale,
                    {
                        let t = &i.decision.thinning;
                        (t.fraction, t.fade, t.scale)
                    },
                    i.decision.vertex_step,
                );
                (instance, i.decision.drawn, i.screen)
            })
            .collect();
        let strands = scene
            .strands
            .placed(gpu, &placements, (plan.shadow_lookup, plan.shade_vertices));
        let binds = pipes.ribbon.bind_strands(gpu, &strands);
        let scalp_instances = scalp::instances(gpu, &plan.lod);
        FrameCtx {
            gpu,
            pipes,
            groom,
            scene,
            plan,
            req,
            size,
            camera,
            light,
            view,
            view_uniforms: camera_uniforms,
            strands,
            binds,
            scalp_instances,
            timeline,
            passes: RefCell::new(Vec::new()),
        }
    }

    /// Encode and submit one pass on the frame's timeline (its time is filled in when the frame is read back).
    pub fn timed(&self, id: PassId, why: impl Into<String>, encode: impl FnOnce(&mut wgpu::CommandEncoder)) {
        let clock = self
            .timeline
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner())
            .run(self.gpu, &self.pipes.compiles, &id.name(), encode);
        let why = why.into();
        self.push(match clock {
            PassClock::Wall(ms) => Pass::wall(id, why, ms),
            PassClock::Mark(i) => Pass {
                id,
                why,
                ms: f64::NAN,
                clock: Some(i),
            },
        });
    }

    /// Record a pass timed by its caller.
    pub fn push(&self, pass: Pass) {
        self.passes.borrow_mut().push(pass);
    }

    /// Change the last pass's id and reason (a peel loop's empty layer).
    pub fn rename_last(&self, id: PassId, why: String) {
        if let Some(last) = self.passes.borrow_mut().last_mut() {
            last.id = id;
            last.why = why;
        }
    }

    /// A colour or depth target of the image's size (kept from an earlier frame when one matches).
    pub fn target(&self, label: &str, format: wgpu::TextureFormat) -> Target {
        self.pipes
            .targets
            .target(self.gpu, label, format, self.size.0, self.size.1)
    }

    /// A bind group of frame uniforms.
    pub fn bind(&self, uniforms: &FrameUniforms, shading: Shading) -> FrameBind {
        bind(self.gpu, self.pipes, uniforms, shading)
    }

    /// The passes run so far, their times filled in from the timeline (waits for the GPU).
    pub fn finish(self) -> Result<Vec<Pass>, super::context::GpuError> {
        let times = self
            .timeline
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner())
            .finish(self.gpu)?;
        let mut passes = self.passes.into_inner();
        for p in &mut passes {
            if let Some(i) = p.clock.take() {
                p.ms = times.get(i).copied().unwrap_or(f64::NAN);
            }
        }
        Ok(passes)
    }
}

fn bind(gpu: &Gpu, pipes: &Pipelines, uniforms: &FrameUniforms, shading: Shading) -> FrameBind {
    let buffer = gpu.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("comb.frame.uniforms"),
        contents: bytemuck::bytes_of(uniforms),
        usage: wgpu::BufferUsages::UNIFORM,
    });
    let bind = gpu.device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("comb.frame.uniforms"),
        layout: &pipes.frame_layout,
        entries: &[wgpu::BindGroupEntry {
            binding: 0,
            resource: buffer.as_entire_binding(),
        }],
    });
    FrameBind {
        bind,
        shading,
        vertex_step: uniforms.vertex_step.max(1),
    }
}

/// The lit scalp: colour and depth, which bound every hair layer.
pub struct ScalpLayers {
    /// Premultiplied RGBA (transparent where no scalp is).
    pub color: Target,
    /// Its depth (1 where no scalp is).
    pub depth: Target,
}

/// What a transparency path leaves over the scalp's colour, for readback to composite.
pub enum Over {
    /// Nothing: the hair was drawn into the scalp's colour.
    Nothing,
    /// Raster peel layers, nearest first.
    Peeled {
        /// Premultiplied RGBA.
        colors: Vec<Target>,
        /// The depth of layers 1.. (layer 0's is `HairLayers::depth`; the scalp's where a layer is empty).
        later_depths: Vec<Target>,
    },
    /// The compute peel's layers.
    Nearest(Box<NearestLayers>),
    /// Weighted blended OIT accumulation and revealage.
    Weighted {
        /// Σ w c, Σ w a (boxed, as the other large targets: the enum stays small).
        accum: Box<Target>,
        /// Π (1 - a).
        revealage: Box<Target>,
    },
    /// The exact composite over the scalp, already read back; with the exact peel, the requested peel.N layers and how
    /// many layers it peeled.
    Exact {
        /// Premultiplied RGBA, the final composite.
        pixels: Vec<f32>,
        /// The first peeled layers (as many as peel.N layers are requested).
        peels: Vec<Vec<f32>>,
        /// Layers peeled (0 for the fragment lists).
        peeled: u32,
    },
}

/// The hair of one frame: the base colour, what goes over it, and the nearest surface's depth.
pub struct HairLayers {
    /// The scalp's colour (with the hair in it for opaque and alpha blending).
    pub base: Target,
    /// What composites over the base.
    pub over: Over,
    /// Depth of the nearest surface the path wrote: the hair's, or only the scalp's (see `depth_has_hair`).
    pub depth: Target,
    /// Whether `depth` holds the hair (weighted blending and fragment lists write none; the compute peel keeps it in its
    /// layers, `Over::Nearest`).
    pub depth_has_hair: bool,
}
