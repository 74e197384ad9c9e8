//! Fragment lists, the exact transparency (`transparency.method = exact`, and the `exact` layer): the scalp's layers and the strands in; every fragment of every pixel sorted by depth and composited over the scalp out, or the exact peel's layers when the lists overflow.
//!
//! Pass 1 (`exact.lists`, shaders/ribbon.wgsl `fs_fragment_list`) appends each shaded hair
//! fragment in front of the scalp to its pixel's linked list with fragment atomics.
//! Pass 2 (`exact.resolve`, shaders/fragment_lists.wgsl) sorts each list and composites it
//! front to back over the scalp; where a pixel holds more fragments than the GPU sort does (32),
//! every pixel is sorted and composited on the CPU instead (passes/deep.rs, the same order). Node
//! storage is `transparency.exact_budget` fragments per pixel, capped by the adapter's binding
//! limit; any overflow is detected, never truncated: it falls back to the exact peel.

use super::list_buffers::FragmentLists;
use super::peel::{self, Loop};
use super::{scalp, FrameCtx, HairLayers, Over, ScalpLayers};
use crate::render::context::{Gpu, GpuError};
use crate::render::pipeline;
use crate::render::record::{Pass, PassId};
use crate::render::ribbon::RibbonKind;
use crate::render::shaders::{self, Stage};
use crate::render::shadow::ShadowMaps;
use crate::render::targets::{Target, DEPTH_FORMAT};
use bytemuck::{Pod, Zeroable};
use std::time::Instant;
use wgpu::util::DeviceExt;

/// The exact composite over the scalp: the lists when they hold every fragment, else the exact peel until empty.
pub fn run(ctx: &FrameCtx, scalp: ScalpLayers, maps: &ShadowMaps) -> Result<HairLayers, GpuError> {
    let gpu = ctx.gpu;
    let (w, h) = ctx.size;
    let budget = ctx.groom.transparency.exact_budget;
    let lists = FragmentLists::with_budget(gpu, w, h, budget);
    let bind = Resolve::bind_lists(gpu, &ctx.pipes.ribbon.list_layout, &scalp.depth, &lists);
    let scratch = ctx.target("comb.exact.scratch_depth", DEPTH_FORMAT);
    ctx.timed(
        PassId::ListsDraw,
        format!(
            "exact: every fragment into per-pixel lists ({} nodes, {budget} per pixel)",
            lists.capacity
        ),
        |enc| {
            let mut pass = pipeline::render_pass(
                enc,
                "comb.exact.lists",
                &[],
                Some((&scratch.view, pipeline::CLEAR_DEPTH)),
                None,
            );
            ctx.pipes.ribbon.draw(
                &mut pass,
                RibbonKind::FragmentList,
                &ctx.view,
                &ctx.strands,
                &ctx.binds,
                &[(2, &bind)],
            );
        },
    );
    let t = Instant::now();
    let resolved = ctx.pipes.fragment_lists.resolve(gpu, &lists, &scalp.color, w, h)?;
    let (pixels, why) = match resolved {
        Resolved::Pixels(pixels) => (Some(pixels), "exact: sort every pixel's fragments and composite front to back".to_string()),
        // The lists hold every fragment, only too many in some pixel for the GPU's sort: sorted on every CPU core.
        Resolved::TooDeep(appended) => {
            let image = super::deep::gather(gpu, &ctx.camera, &lists, None, appended, &scalp, (w, h))?;
            let why = format!("exact: a pixel holds {} fragments, more than the GPU sort's {MAX_PER_PIXEL}: every pixel sorted and composited on the CPU", image.max_samples());
            (Some(image.flatten()), why)
        }
        Resolved::Overflow => (None, "exact: the fragment lists overflowed (raise transparency.exact_budget); falling back to exact peeling until empty".to_string()),
    };
    ctx.push(Pass::wall(PassId::ListsResolve, why, t.elapsed().as_secs_f64() * 1e3));
    match pixels {
        Some(pixels) => Ok(HairLayers {
            base: scalp.color,
            over: Over::Exact {
                pixels,
                peels: Vec::new(),
                peeled: 0,
            },
            depth: scalp.depth,
            depth_has_hair: false,
        }),
        None => peel::raster(ctx, Loop::Exact, scalp, maps),
    }
}

/// Fragments one pixel's GPU sort holds (`MAX_PER_PIXEL` in shaders/fragment_lists.wgsl).
pub const MAX_PER_PIXEL: u32 = 32;

/// What the GPU resolve made of the lists.
pub enum Resolved {
    /// Every pixel composited (premultiplied RGBA).
    Pixels(Vec<f32>),
    /// The lists hold every fragment (this many), but some pixel more than the GPU sorts.
    TooDeep(u32),
    /// More fragments were appended than the lists hold.
    Overflow,
}

/// The `exact` layer of a frame whose method is not exact: a scalp of its own, then [`run`]; the composite's pixels.
pub fn exact_layer(ctx: &FrameCtx, maps: &ShadowMaps) -> Result<Vec<f32>, GpuError> {
    match run(ctx, scalp::run(ctx, maps), maps)?.over {
        Over::Exact { pixels, .. } => Ok(pixels),
        _ => Err(GpuError::Stage {
            stage: "exact",
            message: "the exact path returned no composite".into(),
        }),
    }
}

/// The exact composite from the deep image's samples (every fragment, sorted, the scalp last), flattened on the CPU:
/// the frame drew its lists once, for the deep image (plan.exact_from_deep).
pub fn composite_deep(ctx: &FrameCtx, image: &crate::export::deep::DeepImage) -> Vec<f32> {
    let t = Instant::now();
    let pixels = image.flatten();
    ctx.push(Pass::wall(
        PassId::ListsResolve,
        "exact: the deep image's samples composited front to back (its lists hold every fragment)",
        t.elapsed().as_secs_f64() * 1e3,
    ));
    pixels
}

/// The exact method's hair from the deep image's samples ([`composite_deep`]).
pub fn from_deep(ctx: &FrameCtx, scalp: ScalpLayers, image: &crate::export::deep::DeepImage) -> HairLayers {
    HairLayers {
        base: scalp.color,
        over: Over::Exact {
            pixels: composite_deep(ctx, image),
            peels: Vec::new(),
            peeled: 0,
        },
        depth: scalp.depth,
        depth_has_hair: false,
    }
}

/// Keep in sync with `ResolveParams` in shaders/fragment_lists.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct ResolveParams {
    /// Image width.
    pub width: u32,
    /// Image height.
    pub height: u32,
    /// Node capacity (nodes 1..capacity are valid).
    pub capacity: u32,
    /// Padding.
    pub _pad0: u32,
}

/// The resolve pipeline.
pub struct Resolve {
    pipeline: wgpu::ComputePipeline,
}

impl Resolve {
    /// Build the resolve pipeline.
    pub fn new(gpu: &Gpu) -> Resolve {
        let module = shaders::module(&gpu.device, Stage::FragmentLists);
        let pipeline = gpu.device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some("comb.exact.resolve"),
            layout: None,
            module: &module,
            entry_point: Some("main"),
            compilation_options: Default::default(),
            cache: None,
        });
        Resolve { pipeline }
    }

    /// Bind group of the list pass (group 2): the scalp depth and the lists.
    pub fn bind_lists(
        gpu: &Gpu,
        layout: &wgpu::BindGroupLayout,
        scalp_depth: &Target,
        lists: &FragmentLists,
    ) -> wgpu::BindGroup {
        gpu.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("comb.exact.lists"),
            layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::TextureView(&scalp_depth.view),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: lists.heads.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: lists.nodes.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 3,
                    resource: lists.count.as_entire_binding(),
                },
            ],
        })
    }

    /// Sort and composite every list over the scalp.
    pub fn resolve(
        &self,
        gpu: &Gpu,
        lists: &FragmentLists,
        scalp_color: &Target,
        w: u32,
        h: u32,
    ) -> Result<Resolved, GpuError> {
        let appended = u32::from_le_bytes(gpu.read_buffer(&lists.count, 4)?[..4].try_into().expect("4 bytes"));
        if appended >= lists.capacity {
            return Ok(Resolved::Overflow);
        }
        let params = ResolveParams {
            width: w,
            height: h,
            capacity: lists.capacity,
            _pad0: 0,
        };
        let uniform = gpu.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("comb.exact.params"),
            contents: bytemuck::bytes_of(&params),
            usage: wgpu::BufferUsages::UNIFORM,
        });
        let size = w as u64 * h as u64 * 16;
        let out = gpu.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("comb.exact.resolved"),
            size,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        let overflow = gpu.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("comb.exact.overflow"),
            size: 4,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        let bind = gpu.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("comb.exact.resolve"),
            layout: &self.pipeline.get_bind_group_layout(0),
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: uniform.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: lists.heads.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: lists.nodes.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 3,
                    resource: wgpu::BindingResource::TextureView(&scalp_color.view),
                },
                wgpu::BindGroupEntry {
                    binding: 4,
                    resource: out.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 5,
                    resource: overflow.as_entire_binding(),
                },
            ],
        });
        let mut enc = gpu.device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("comb.exact.resolve"),
        });
        {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("comb.exact.resolve"),
                timestamp_writes: None,
            });
            pass.set_pipeline(&self.pipeline);
            pass.set_bind_group(0, &bind, &[]);
            pass.dispatch_workgroups(w.div_ceil(8), h.div_ceil(8), 1);
        }
        gpu.queue.submit([enc.finish()]);
        let overflowed = u32::from_le_bytes(gpu.read_buffer(&overflow, 4)?[..4].try_into().expect("4 bytes"));
        if overflowed > 0 {
            return Ok(Resolved::TooDeep(appended));
        }
        Ok(Resolved::Pixels(bytemuck::pod_collect_to_vec(
            &gpu.read_buffer(&out, size)?,
        )))
    }
}
