//! Per-strand-vertex compute stages: frame uniforms, a chunk's strand buffers (and the shadow maps) in, one value per strand vertex written to a chunk buffer out.
//!
//! Two stages use it, each once per frame so every hair pass (each peel layer) reads a value
//! instead of recomputing it per fragment: `shadow_strands` (transmittance from the deep
//! opacity maps) and `shade_strands` (the shading model, for `shading.rate = vertex`).

use super::context::Gpu;
use super::pipeline::{workgroup_grid, CompileLog, FrameBind, Shading};
use super::scene::{StrandBuffers, StrandChunk};
use super::shaders::Stage;
use std::collections::HashMap;
use std::sync::Mutex;

/// Which chunk buffer a binding of group 1 is.
#[derive(Clone, Copy, Debug)]
pub enum Buffer {
    /// Positions and tangents (read).
    Vertices,
    /// Per-strand attributes (read).
    Attrs,
    /// Per-vertex light transmittance.
    Transmittance,
    /// Per-vertex radiance (shading.rate = vertex).
    Colors,
    /// Per-vertex look (read; one unused element when the guides carry no look along them).
    Looks,
    /// The chunk's placement and level of detail (read).
    Instance,
    /// One bit per strand: wholly behind the scalp (read; the occlusion pass writes it).
    Hidden,
}

impl Buffer {
    fn of(self, chunk: &StrandChunk) -> &wgpu::Buffer {
        match self {
            Buffer::Vertices => &chunk.vertices,
            Buffer::Attrs => &chunk.attrs,
            Buffer::Transmittance => &chunk.transmittance,
            Buffer::Colors => &chunk.colors,
            Buffer::Looks => &chunk.looks,
            Buffer::Instance => &chunk.instance,
            Buffer::Hidden => &chunk.hidden,
        }
    }
}

/// A compute pipeline over every strand vertex: group 0 frame, group 1 the chosen chunk buffers (the last one written), group 3 shadow maps.
/// Pipelines are built on first use per shading variant (the shading pipeline constants).
pub struct VertexStage {
    device: wgpu::Device,
    module: wgpu::ShaderModule,
    pipeline_layout: wgpu::PipelineLayout,
    pipelines: Mutex<HashMap<Shading, wgpu::ComputePipeline>>,
    layout: wgpu::BindGroupLayout,
    buffers: Vec<Buffer>,
    label: &'static str,
    shades: bool,
    compiles: CompileLog,
}

impl VertexStage {
    /// Build `stage` binding `buffers` in order; the last is the output. The shade_strands stage declares the shading
    /// pipeline constants (shaders/shading/hair.wgsl); the others ignore the shading variant.
    pub fn new(
        gpu: &Gpu,
        stage: Stage,
        buffers: &[Buffer],
        frame_layout: &wgpu::BindGroupLayout,
        shadow_layout: &wgpu::BindGroupLayout,
        compiles: CompileLog,
    ) -> VertexStage {
        let (name, shades) = (stage.name(), stage == Stage::ShadeStrands);
        let entries: Vec<_> = (0..buffers.len() as u32)
            .map(|binding| wgpu::BindGroupLayoutEntry {
                binding,
                visibility: wgpu::ShaderStages::COMPUTE,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Storage {
                        read_only: binding + 1 < buffers.len() as u32,
                    },
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            })
            .collect();
        let layout = gpu.device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some(name),
            entries: &entries,
        });
        let pipeline_layout = gpu.device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some(name),
            bind_group_layouts: &[Some(frame_layout), Some(&layout), None, Some(shadow_layout)],
            immediate_size: 0,
        });
        let module = super::shaders::module(&gpu.device, stage);
        VertexStage {
            device: gpu.device.clone(),
            module,
            pipeline_layout,
            pipelines: Mutex::new(HashMap::new()),
            layout,
            buffers: buffers.to_vec(),
            label: name,
            shades,
            compiles,
        }
    }

    /// The pipeline for a shading variant (the stages that do not shade ignore it), built on first use.
    pub fn pipeline(&self, shading: Shading) -> wgpu::ComputePipeline {
        let shading = if self.shades { shading } else { Shading::default() };
        let mut cache = self.pipelines.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
        cache
            .entry(shading)
            .or_insert_with(|| {
                self.compiles.build(|| {
                    let constants = if self.shades {
                        shading.constants().to_vec()
                    } else {
                        Vec::new()
                    };
                    self.device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                        label: Some(self.label),
                        layout: Some(&self.pipeline_layout),
                        module: &self.module,
                        entry_point: Some("main"),
                        compilation_options: wgpu::PipelineCompilationOptions {
                            constants: &constants,
                            ..Default::default()
                        },
                        cache: None,
                    })
                })
            })
            .clone()
    }

    /// Encode one dispatch per strand chunk, `per_strand(chunk)` invocations per strand (the vertices a stage visits:
    /// those the light's passes or the chunk's placement draw, so no invocation idles on a skipped vertex).
    pub fn encode(
        &self,
        enc: &mut wgpu::CommandEncoder,
        frame: &FrameBind,
        shadow: &wgpu::BindGroup,
        strands: &StrandBuffers,
        per_strand: impl Fn(&StrandChunk) -> u32,
    ) {
        let pipeline = self.pipeline(frame.shading);
        for chunk in &strands.chunks {
            let entries: Vec<_> = self
                .buffers
                .iter()
                .enumerate()
                .map(|(i, b)| wgpu::BindGroupEntry {
                    binding: i as u32,
                    resource: b.of(chunk).as_entire_binding(),
                })
                .collect();
            let bind = self.device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some(self.label),
                layout: &self.layout,
                entries: &entries,
            });
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some(self.label),
                timestamp_writes: None,
            });
            pass.set_pipeline(&pipeline);
            pass.set_bind_group(0, &frame.bind, &[]);
            pass.set_bind_group(1, &bind, &[]);
            pass.set_bind_group(3, shadow, &[]);
            let (x, y) = workgroup_grid(chunk.count * per_strand(chunk));
            pass.dispatch_workgroups(x, y, 1);
        }
    }
}
