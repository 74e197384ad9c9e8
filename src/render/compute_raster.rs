//! Depth peeling in compute (`transparency.peel_by = nearest`): frame uniforms, strand chunks and the scalp depth in; k peeled layers (premultiplied RGBA16F, one buffer), the nearest depth and the count of layers that hold fragments out.
//!
//! Three compute passes replace k raster passes (shaders/compute_raster.wgsl): `peel.expand` puts every ribbon corner in window space once; `peel.select` rasterizes
//! every ribbon segment itself and keeps each pixel's k nearest fragments with 64-bit atomics;
//! `peel.resolve` shades exactly those fragments into their layers. On lavapipe a raster pass pays
//! about 0.27 µs of single-threaded triangle setup per triangle, so k passes over a million
//! triangles cost k x 300 ms; the compute passes run on every core. Needs 64-bit integers and
//! buffer atomics (`Gpu::int64_atomics`); without them `auto` peels by raster passes.

use super::context::Gpu;
use super::interpolate::StrandBuffers;
use super::ribbon::{drawn_vertices, CompileLog, FrameBind, Shading};
use super::targets::{self, Target};
use std::collections::HashMap;
use std::sync::Mutex;
use wgpu::util::DeviceExt;

/// The nearest depth (NDC z, like the raster passes' depth targets).
pub const DEPTH_OUT_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R32Float;

/// Most layers `auto` peels in compute: the slots take 8 bytes per layer and pixel (8 layers at 1920x1080: 133 MB).
pub const AUTO_MAX_LAYERS: u32 = 8;

/// The uniforms of one chunk's dispatches (shaders/compute_raster.wgsl `PeelParams`).
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct PeelParams {
    layers: u32,
    first_segment: u32,
    segments: u32,
    strands: u32,
}

/// What the compute peel wrote.
pub struct NearestLayers {
    /// k premultiplied RGBA16F layers, nearest first, one after the other (a buffer: on lavapipe storage-texture stores cost more than the shading).
    colors: wgpu::Buffer,
    /// Pixels per layer.
    pixels: u64,
    /// Per layer: nonzero when some pixel has a fragment there.
    occupied: wgpu::Buffer,
    /// Layers asked for.
    pub layers: u32,
}

impl NearestLayers {
    /// Layers that hold at least one fragment (they come first: a pixel fills its slots in order).
    pub fn filled(&self, gpu: &Gpu) -> Result<u32, super::context::GpuError> {
        let bytes = gpu.read_buffer(&self.occupied, 4 * self.layers as u64)?;
        Ok(bytemuck::pod_collect_to_vec::<u8, u32>(&bytes).iter().take_while(|&&o| o != 0).count() as u32)
    }

    /// Layer i's premultiplied RGBA, 4 x f32 per pixel, row-major from the top.
    pub fn read(&self, gpu: &Gpu, i: u32) -> Result<Vec<f32>, super::context::GpuError> {
        let bytes = gpu.read_buffer_at(&self.colors, 8 * self.pixels * i as u64, 8 * self.pixels)?;
        Ok(bytes.chunks_exact(2).map(|b| half::f16::from_le_bytes([b[0], b[1]]).to_f32()).collect())
    }
}

/// The three entry points of shaders/compute_raster.wgsl.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
enum Stage {
    Expand,
    Select,
    Resolve,
}

/// Bytes of one drawn vertex's window corners (`WindowVertex`).
const WINDOW_VERTEX_BYTES: u64 = 48;

/// The three pipelines (resolve per shading variant) and their layouts.
pub struct ComputeRaster {
    device: wgpu::Device,
    module: wgpu::ShaderModule,
    layout: wgpu::BindGroupLayout,
    pipeline_layout: wgpu::PipelineLayout,
    pipelines: Mutex<HashMap<(Stage, Shading), wgpu::ComputePipeline>>,
    compiles: CompileLog,
}

impl ComputeRaster {
    /// Build the stage; `None` when the device has no 64-bit atomics (the module would not compile).
    pub fn new(gpu: &Gpu, frame_layout: &wgpu::BindGroupLayout, strand_layout: &wgpu::BindGroupLayout, compiles: CompileLog) -> Option<ComputeRaster> {
        if !gpu.int64_atomics {
            return None;
        }
        let storage = |binding, read_only| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::COMPUTE,
            ty: wgpu::BindingType::Buffer { ty: wgpu::BufferBindingType::Storage { read_only }, has_dynamic_offset: false, min_binding_size: None },
            count: None,
        };
        let storage_texture = |binding, format, view_dimension| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::COMPUTE,
            ty: wgpu::BindingType::StorageTexture { access: wgpu::StorageTextureAccess::WriteOnly, format, view_dimension },
            count: None,
        };
        let layout = gpu.device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("comb.compute_raster"),
            entries: &[
                wgpu::BindGroupLayoutEntry {
                    binding: 0,
                    visibility: wgpu::ShaderStages::COMPUTE,
                    ty: wgpu::BindingType::Texture { sample_type: wgpu::TextureSampleType::Depth, view_dimension: wgpu::TextureViewDimension::D2, multisampled: false },
                    count: None,
                },
                storage(1, false),
                storage(2, false),
                storage_texture(3, DEPTH_OUT_FORMAT, wgpu::TextureViewDimension::D2),
                storage(4, false),
                wgpu::BindGroupLayoutEntry {
                    binding: 5,
                    visibility: wgpu::ShaderStages::COMPUTE,
                    ty: wgpu::BindingType::Buffer { ty: wgpu::BufferBindingType::Uniform, has_dynamic_offset: false, min_binding_size: None },
                    count: None,
                },
                storage(6, false),
            ],
        });
        let pipeline_layout = gpu.device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("comb.compute_raster"),
            bind_group_layouts: &[Some(frame_layout), Some(strand_layout), Some(&layout)],
            immediate_size: 0,
        });
        let module = super::shaders::module(&gpu.device, "compute_raster");
        Some(ComputeRaster { device: gpu.device.clone(), module, layout, pipeline_layout, pipelines: Mutex::new(HashMap::new()), compiles })
    }

    /// A stage's pipeline for a shading variant (only resolve shades), built on first use.
    fn pipeline(&self, stage: Stage, shading: Shading) -> wgpu::ComputePipeline {
        let shading = if stage == Stage::Resolve { shading } else { Shading::default() };
        let (label, entry) = match stage {
            Stage::Expand => ("comb.compute_raster.expand", "expand_nearest"),
            Stage::Select => ("comb.compute_raster.select", "select_nearest"),
            Stage::Resolve => ("comb.compute_raster.resolve", "resolve_nearest"),
        };
        let mut cache = self.pipelines.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
        cache
            .entry((stage, shading))
            .or_insert_with(|| {
                self.compiles.build(|| {
                    let constants = shading.constants();
                    self.device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                        label: Some(label),
                        layout: Some(&self.pipeline_layout),
                        module: &self.module,
                        entry_point: Some(entry),
                        compilation_options: wgpu::PipelineCompilationOptions { constants: &constants, ..Default::default() },
                        cache: None,
                    })
                })
            })
            .clone()
    }

    /// Whether `layers` layers at w x h fit the device: the slots and the layers are one buffer each of 8 bytes per layer and pixel,
    /// a chunk's window corners another (48 bytes per drawn vertex), and segment ids are 32-bit.
    pub fn fits(gpu: &Gpu, strands: &StrandBuffers, vertex_step: u32, layers: u32, w: u32, h: u32) -> bool {
        let drawn = drawn_vertices(strands.vertices_per_strand, vertex_step) as u64;
        let segments = drawn.saturating_sub(1) * strands.strands as u64;
        let bytes = 8 * layers as u64 * w as u64 * h as u64;
        let corners = strands.chunks.iter().map(|c| c.count as u64 * drawn * WINDOW_VERTEX_BYTES).max().unwrap_or(0);
        !strands.chunks.is_empty() && segments < u32::MAX as u64 && bytes.max(corners) <= gpu.max_binding_bytes()
    }

    /// Allocate the outputs and the per-chunk bind groups for one frame.
    pub fn prepare(&self, gpu: &Gpu, strands: &StrandBuffers, frame: &FrameBind, scalp_depth: &Target, layers: u32, w: u32, h: u32) -> Prepared {
        let slots = gpu.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("comb.compute_raster.slots"),
            size: 8 * layers as u64 * w as u64 * h as u64,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let pixels = w as u64 * h as u64;
        let colors = gpu.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("comb.compute_raster.layers"),
            size: 8 * layers as u64 * pixels,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let depth_texture = gpu.device.create_texture(&wgpu::TextureDescriptor {
            label: Some("comb.compute_raster.depth"),
            size: wgpu::Extent3d { width: w, height: h, depth_or_array_layers: 1 },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: DEPTH_OUT_FORMAT,
            usage: wgpu::TextureUsages::STORAGE_BINDING | wgpu::TextureUsages::COPY_SRC,
            view_formats: &[],
        });
        let depth = Target { view: depth_texture.create_view(&Default::default()), texture: depth_texture };
        let occupied = gpu.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("comb.compute_raster.occupied"),
            size: 4 * layers as u64,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let segments = drawn_vertices(strands.vertices_per_strand, frame.vertex_step).saturating_sub(1);
        let mut first_segment = 0u32;
        let chunks = strands
            .chunks
            .iter()
            .map(|chunk| {
                let params = PeelParams { layers, first_segment, segments, strands: chunk.count };
                first_segment += chunk.count * segments;
                let corners = gpu.device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some("comb.compute_raster.window_vertices"),
                    size: (chunk.count as u64 * (segments as u64 + 1) * WINDOW_VERTEX_BYTES).max(WINDOW_VERTEX_BYTES),
                    usage: wgpu::BufferUsages::STORAGE,
                    mapped_at_creation: false,
                });
                let uniforms = gpu.device.create_buffer_init(&wgpu::util::BufferInitDescriptor { label: Some("comb.compute_raster.params"), contents: bytemuck::bytes_of(&params), usage: wgpu::BufferUsages::UNIFORM });
                let bind = gpu.device.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("comb.compute_raster"),
                    layout: &self.layout,
                    entries: &[
                        wgpu::BindGroupEntry { binding: 0, resource: wgpu::BindingResource::TextureView(&scalp_depth.view) },
                        wgpu::BindGroupEntry { binding: 1, resource: slots.as_entire_binding() },
                        wgpu::BindGroupEntry { binding: 2, resource: colors.as_entire_binding() },
                        wgpu::BindGroupEntry { binding: 3, resource: wgpu::BindingResource::TextureView(&depth.view) },
                        wgpu::BindGroupEntry { binding: 4, resource: occupied.as_entire_binding() },
                        wgpu::BindGroupEntry { binding: 5, resource: uniforms.as_entire_binding() },
                        wgpu::BindGroupEntry { binding: 6, resource: corners.as_entire_binding() },
                    ],
                });
                (bind, chunk.count * segments, chunk.count * (segments + 1))
            })
            .collect();
        Prepared { slots, chunks, out: NearestLayers { colors, pixels, occupied, layers }, depth, size: (w, h) }
    }

    /// `peel.expand`: both window corners of every drawn vertex, chunk by chunk.
    pub fn encode_expand(&self, enc: &mut wgpu::CommandEncoder, frame: &FrameBind, strand_binds: &[wgpu::BindGroup], p: &Prepared) {
        self.dispatch(enc, Stage::Expand, frame, strand_binds, p, |&(_, _, drawn)| super::vertex_stage::workgroup_grid(drawn));
    }

    /// `peel.select`: clear the slots, then every chunk's segments offered to their pixels.
    pub fn encode_select(&self, enc: &mut wgpu::CommandEncoder, frame: &FrameBind, strand_binds: &[wgpu::BindGroup], p: &Prepared) {
        // Slots hold inverted keys, so zero (what clear_buffer writes) is empty; layers start transparent.
        enc.clear_buffer(&p.slots, 0, None);
        enc.clear_buffer(&p.out.occupied, 0, None);
        enc.clear_buffer(&p.out.colors, 0, None);
        self.dispatch(enc, Stage::Select, frame, strand_binds, p, |&(_, segments, _)| super::vertex_stage::workgroup_grid(segments));
    }

    /// `peel.resolve`: each pixel's kept fragments shaded into their layers, chunk by chunk.
    pub fn encode_resolve(&self, enc: &mut wgpu::CommandEncoder, frame: &FrameBind, strand_binds: &[wgpu::BindGroup], p: &Prepared) {
        let (w, h) = p.size;
        self.dispatch(enc, Stage::Resolve, frame, strand_binds, p, |_| (w.div_ceil(8), h.div_ceil(8)));
    }

    /// One compute pass of `stage`: a dispatch per chunk of the size `grid` gives.
    fn dispatch(&self, enc: &mut wgpu::CommandEncoder, stage: Stage, frame: &FrameBind, strand_binds: &[wgpu::BindGroup], p: &Prepared, grid: impl Fn(&(wgpu::BindGroup, u32, u32)) -> (u32, u32)) {
        let pipeline = self.pipeline(stage, frame.shading);
        let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("comb.compute_raster"), timestamp_writes: None });
        pass.set_pipeline(&pipeline);
        pass.set_bind_group(0, &frame.bind, &[]);
        for (strands, chunk) in strand_binds.iter().zip(&p.chunks) {
            pass.set_bind_group(1, strands, &[]);
            pass.set_bind_group(2, &chunk.0, &[]);
            let (x, y) = grid(chunk);
            pass.dispatch_workgroups(x, y, 1);
        }
    }
}

/// One frame's buffers and bind groups.
pub struct Prepared {
    slots: wgpu::Buffer,
    /// Per chunk: its bind group, segments and drawn vertices.
    chunks: Vec<(wgpu::BindGroup, u32, u32)>,
    /// The layers.
    pub out: NearestLayers,
    /// NDC depth of each pixel's nearest fragment (the scalp's where no hair is), R32Float.
    pub depth: Target,
    size: (u32, u32),
}
