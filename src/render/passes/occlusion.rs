//! `occlusion`: the scalp's depth (`ScalpLayers`), the camera's uniforms and the frame's strand chunks in, the farthest-depth pyramid (of the scalp's depth over the hair's rectangle on the image) and each chunk's hidden bits (the strands wholly behind the scalp, which every camera hair pass after it skips) out, with how many each placement hid; shaders/occlusion.wgsl.
//!
//! One timed pass of compute dispatches: the pyramid's level 0 from the depth, each level above from the one below
//! (each over its texels over the hair's rectangle only: `Pyramid::texels`), then one test per strand of every chunk (its placed bounding sphere's nearest depth against the pyramid over its
//! screen rectangle). The light's passes and the raster floor do not read the bits (their uniforms' `occlusion` is 0):
//! hidden hair still shadows. CPU twin: src/twin/occlusion.rs.

use super::{FrameCtx, ScalpLayers};
use crate::gpu::types::{OcclusionChunk, PyramidUniforms, PYRAMID_LEVELS};
use crate::render::context::{Gpu, GpuError};
use crate::render::pipeline::workgroup_grid;
use crate::render::record::PassId;
use crate::render::shaders::{self, Stage};
use crate::twin::occlusion::Pyramid;
use wgpu::util::DeviceExt;

/// The pyramid's and the test's pipelines.
pub struct Occlusion {
    build_layout: wgpu::BindGroupLayout,
    strands_layout: wgpu::BindGroupLayout,
    pyramid_layout: wgpu::BindGroupLayout,
    base: wgpu::ComputePipeline,
    reduce: wgpu::ComputePipeline,
    test: wgpu::ComputePipeline,
}

/// What the pass leaves: the pyramid and each chunk's count of hidden strands (the hidden bits are in the chunks).
pub struct Occluded {
    /// Every level of the pyramid, level 0 first (`twin::occlusion::Pyramid`'s layout).
    pub pyramid: wgpu::Buffer,
    /// One u32 per chunk of the frame's strands: how many it hid.
    pub counts: wgpu::Buffer,
    /// The pyramid's layout (sizes and offsets; its depths are the GPU's).
    pub layout: Pyramid,
}

fn entry(binding: u32, ty: wgpu::BindingType) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty,
        count: None,
    }
}

fn buffer(ty: wgpu::BufferBindingType) -> wgpu::BindingType {
    wgpu::BindingType::Buffer {
        ty,
        has_dynamic_offset: false,
        min_binding_size: None,
    }
}

impl Occlusion {
    /// Build the pipelines; `frame_layout` is the frame-uniform bind group layout.
    pub fn new(gpu: &Gpu, frame_layout: &wgpu::BindGroupLayout) -> Occlusion {
        use wgpu::BufferBindingType::{Storage, Uniform};
        let device = &gpu.device;
        let module = shaders::module(device, Stage::Occlusion);
        let layout = |label: &str, entries: &[wgpu::BindGroupLayoutEntry]| {
            device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some(label),
                entries,
            })
        };
        let build_layout = layout(
            "comb.occlusion.build",
            &[
                entry(
                    0,
                    wgpu::BindingType::Texture {
                        sample_type: wgpu::TextureSampleType::Depth,
                        view_dimension: wgpu::TextureViewDimension::D2,
                        multisampled: false,
                    },
                ),
                entry(1, buffer(Storage { read_only: false })),
                entry(2, buffer(Uniform)),
            ],
        );
        let strands_layout = layout(
            "comb.occlusion.strands",
            &[
                entry(0, buffer(Storage { read_only: true })),
                entry(1, buffer(Storage { read_only: true })),
                entry(2, buffer(Storage { read_only: false })),
                entry(3, buffer(Uniform)),
            ],
        );
        let pyramid_layout = layout(
            "comb.occlusion.pyramid",
            &[
                entry(0, buffer(Storage { read_only: true })),
                entry(1, buffer(Storage { read_only: false })),
                entry(2, buffer(Uniform)),
            ],
        );
        let pipeline = |label: &str, groups: &[Option<&wgpu::BindGroupLayout>], entry_point: &str| {
            let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some(label),
                bind_group_layouts: groups,
                immediate_size: 0,
            });
            device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some(label),
                layout: Some(&layout),
                module: &module,
                entry_point: Some(entry_point),
                compilation_options: Default::default(),
                cache: None,
            })
        };
        let build_groups = [Some(frame_layout), Some(&build_layout)];
        let test_groups = [Some(frame_layout), None, Some(&strands_layout), Some(&pyramid_layout)];
        Occlusion {
            base: pipeline("comb.occlusion.pyramid_base", &build_groups, "pyramid_base"),
            reduce: pipeline("comb.occlusion.pyramid_reduce", &build_groups, "pyramid_reduce"),
            test: pipeline("comb.occlusion.test_strands", &test_groups, "test_strands"),
            build_layout,
            strands_layout,
            pyramid_layout,
        }
    }
}

/// The pyramid's uniforms for an image (its layout) with `build` the level a dispatch makes.
fn uniforms(layout: &Pyramid, build: usize) -> PyramidUniforms {
    let mut level = [[0u32; 4]; PYRAMID_LEVELS];
    for (i, (&(w, h), &offset)) in layout.sizes.iter().zip(&layout.offsets).enumerate() {
        level[i] = [w, h, offset, 0];
    }
    PyramidUniforms {
        levels: layout.sizes.len() as u32,
        build: build as u32,
        image: [layout.image.0, layout.image.1],
        level,
        rect: layout.rect,
    }
}

/// Build the pyramid of the scalp's depth and test every strand the camera draws against it.
pub fn run(ctx: &FrameCtx, scalp: &ScalpLayers) -> Occluded {
    let (gpu, stage) = (ctx.gpu, &ctx.pipes.occlusion);
    let device = &gpu.device;
    // Only where the hair can land (the plan's rectangle): farther pixels never hide a strand that draws.
    let (w, h) = ctx.size;
    let layout = Pyramid::layout(w, h, ctx.plan.lod.hair_rect.unwrap_or([0, 0, w, h]));
    let pyramid = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("comb.occlusion.pyramid"),
        size: (layout.depth.len() as u64 * 4).max(16),
        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
        mapped_at_creation: false,
    });
    let chunks = &ctx.strands.chunks;
    let counts = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("comb.occlusion.counts"),
        size: (chunks.len() as u64 * 4).max(16),
        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
        mapped_at_creation: false,
    });
    let uniform = |label: &str, bytes: &[u8]| {
        device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some(label),
            contents: bytes,
            usage: wgpu::BufferUsages::UNIFORM,
        })
    };
    let builds: Vec<wgpu::BindGroup> = (0..layout.sizes.len())
        .map(|level| {
            let u = uniform("comb.occlusion.level", bytemuck::bytes_of(&uniforms(&layout, level)));
            device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("comb.occlusion.build"),
                layout: &stage.build_layout,
                entries: &[
                    wgpu::BindGroupEntry {
                        binding: 0,
                        resource: wgpu::BindingResource::TextureView(&scalp.depth.view),
                    },
                    wgpu::BindGroupEntry {
                        binding: 1,
                        resource: pyramid.as_entire_binding(),
                    },
                    wgpu::BindGroupEntry {
                        binding: 2,
                        resource: u.as_entire_binding(),
                    },
                ],
            })
        })
        .collect();
    let levels = uniform("comb.occlusion.levels", bytemuck::bytes_of(&uniforms(&layout, 0)));
    let pyramid_bind = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("comb.occlusion.pyramid"),
        layout: &stage.pyramid_layout,
        entries: &[
            wgpu::BindGroupEntry {
                binding: 0,
                resource: pyramid.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 1,
                resource: counts.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 2,
                resource: levels.as_entire_binding(),
            },
        ],
    });
    let strand_binds: Vec<(wgpu::BindGroup, u32)> = chunks
        .iter()
        .enumerate()
        .map(|(i, c)| {
            let chunk = OcclusionChunk {
                strands: c.count,
                counter: i as u32,
                _pad: [0; 2],
            };
            let u = uniform("comb.occlusion.chunk", bytemuck::bytes_of(&chunk));
            let bind = device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("comb.occlusion.strands"),
                layout: &stage.strands_layout,
                entries: &[
                    wgpu::BindGroupEntry {
                        binding: 0,
                        resource: c.attrs.as_entire_binding(),
                    },
                    wgpu::BindGroupEntry {
                        binding: 1,
                        resource: c.instance.as_entire_binding(),
                    },
                    wgpu::BindGroupEntry {
                        binding: 2,
                        resource: c.hidden.as_entire_binding(),
                    },
                    wgpu::BindGroupEntry {
                        binding: 3,
                        resource: u.as_entire_binding(),
                    },
                ],
            });
            (bind, c.count)
        })
        .collect();
    let why = format!(
        "lod.cull, the scalp visible: a {}-level farthest-depth pyramid of the scalp ({}x{} px tiles), each drawn strand's bounding sphere tested against it",
        layout.sizes.len(),
        crate::twin::occlusion::TILE_PX,
        crate::twin::occlusion::TILE_PX
    );
    ctx.timed(PassId::Occlusion, why, |enc| {
        let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("comb.occlusion"),
            timestamp_writes: None,
        });
        pass.set_bind_group(0, &ctx.view.bind, &[]);
        for (level, bind) in builds.iter().enumerate() {
            pass.set_pipeline(if level == 0 { &stage.base } else { &stage.reduce });
            pass.set_bind_group(1, bind, &[]);
            let [x0, y0, x1, y1] = layout.texels(level);
            pass.dispatch_workgroups((x1 - x0).div_ceil(8), (y1 - y0).div_ceil(8), 1);
        }
        pass.set_pipeline(&stage.test);
        pass.set_bind_group(3, &pyramid_bind, &[]);
        for (bind, strands) in &strand_binds {
            pass.set_bind_group(2, bind, &[]);
            let (x, y) = workgroup_grid(*strands);
            pass.dispatch_workgroups(x, y, 1);
        }
    });
    Occluded {
        pyramid,
        counts,
        layout,
    }
}

impl Occluded {
    /// How many strands each placement hid (the frame's chunks run placement by placement, `scene_strands` strand ids
    /// each); waits for the GPU.
    pub fn read(&self, ctx: &FrameCtx) -> Result<Vec<u64>, GpuError> {
        let chunks = &ctx.strands.chunks;
        let bytes = ctx.gpu.read_buffer(&self.counts, (chunks.len() as u64 * 4).max(4))?;
        let counts: Vec<u32> = bytemuck::pod_collect_to_vec(&bytes);
        let per = ctx.scene.strands.strands.max(1);
        let mut out = vec![0u64; ctx.plan.lod.instances.len().max(1)];
        for (c, n) in chunks.iter().zip(counts) {
            let placement = ((c.first_strand / per) as usize).min(out.len() - 1);
            out[placement] += n as u64;
        }
        Ok(out)
    }

    /// The pyramid as the GPU built it.
    pub fn read_pyramid(&self, gpu: &Gpu) -> Result<Pyramid, GpuError> {
        let bytes = gpu.read_buffer(&self.pyramid, self.layout.depth.len() as u64 * 4)?;
        Ok(Pyramid {
            depth: bytemuck::pod_collect_to_vec(&bytes),
            ..self.layout.clone()
        })
    }
}

/// One chunk as the occlusion pass saw it.
pub struct ChunkReadback {
    /// Its strands' attributes (the whole chunk, slot order).
    pub attrs: Vec<crate::gpu::types::StrandAttr>,
    /// Its placement.
    pub instance: crate::gpu::types::StrandInstance,
    /// Strands of it the placement draws.
    pub count: u32,
    /// The bits (strand s: word s / 32, bit s % 32): not drawn by the camera (wholly behind the scalp, thinned out or
    /// outside the view).
    pub hidden: Vec<u32>,
}

/// What the occlusion pass computed for a frame (tests compare it with the CPU twin, src/twin/occlusion.rs).
pub struct Readback {
    /// The camera's uniforms.
    pub uniforms: crate::gpu::types::FrameUniforms,
    /// The scalp's depth, rows from the top.
    pub scalp_depth: Vec<f32>,
    /// The pyramid the GPU built.
    pub pyramid: Pyramid,
    /// Every chunk of the frame's strands.
    pub chunks: Vec<ChunkReadback>,
    /// Hidden strands per placement, as the pass counted them.
    pub counts: Vec<u64>,
}

impl Occluded {
    /// Read back everything the pass computed (waits for the GPU).
    pub fn read_back(&self, ctx: &FrameCtx, scalp: &ScalpLayers) -> Result<Readback, GpuError> {
        let gpu = ctx.gpu;
        let mut chunks = Vec::new();
        for c in &ctx.strands.chunks {
            let attrs = bytemuck::pod_collect_to_vec(&gpu.read_buffer(&c.attrs, c.attrs.size())?);
            let instance = bytemuck::pod_read_unaligned(&gpu.read_buffer(&c.instance, c.instance.size())?);
            let hidden = bytemuck::pod_collect_to_vec(&gpu.read_buffer(&c.hidden, c.hidden.size())?);
            chunks.push(ChunkReadback {
                attrs,
                instance,
                count: c.count,
                hidden,
            });
        }
        Ok(Readback {
            uniforms: ctx.view_uniforms,
            scalp_depth: crate::render::targets::read(gpu, &scalp.depth)?,
            pyramid: self.read_pyramid(gpu)?,
            chunks,
            counts: self.read(ctx)?,
        })
    }
}
