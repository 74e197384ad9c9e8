//! The scalp pass: the groom's mesh + frame uniforms in, the lit opaque scalp in colour and depth out (it bounds every hair layer).

use super::context::Gpu;
use super::shaders;
use super::targets::{COLOR_FORMAT, DEPTH_FORMAT};
use crate::groom::mesh::Mesh;
use wgpu::util::DeviceExt;

/// The scalp mesh on the GPU.
pub struct ScalpMesh {
    vertices: wgpu::Buffer,
    indices: wgpu::Buffer,
    index_count: u32,
}

/// Which scalp draw.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ScalpKind {
    /// Lit, shadowed by hair.
    Shaded,
    /// Depth only (the light's scalp map).
    DepthOnly,
    /// Transmittance from the light (the `shadow` layer).
    ShadowOut,
}

/// The scalp pipelines.
pub struct Scalp {
    shaded: wgpu::RenderPipeline,
    depth_only: wgpu::RenderPipeline,
    shadow_out: wgpu::RenderPipeline,
}

impl Scalp {
    /// Build the pipeline; `frame_layout` is the frame-uniform bind group layout.
    pub fn new(gpu: &Gpu, frame_layout: &wgpu::BindGroupLayout, shadow_layout: &wgpu::BindGroupLayout) -> Scalp {
        let device = &gpu.device;
        let module = shaders::module(device, "scalp");
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("comb.scalp.layout"),
            bind_group_layouts: &[Some(frame_layout), None, None, Some(shadow_layout)],
            immediate_size: 0,
        });
        let depth_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("comb.scalp.depth_layout"),
            bind_group_layouts: &[Some(frame_layout)],
            immediate_size: 0,
        });
        let color_targets = [Some(wgpu::ColorTargetState::from(COLOR_FORMAT))];
        let make = |label: &str, layout: &wgpu::PipelineLayout, entry: Option<&str>| device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some(label),
            layout: Some(layout),
            vertex: wgpu::VertexState {
                module: &module,
                entry_point: Some("vs_scalp"),
                compilation_options: Default::default(),
                buffers: &[Some(wgpu::VertexBufferLayout {
                    array_stride: 24,
                    step_mode: wgpu::VertexStepMode::Vertex,
                    attributes: &wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3],
                })],
            },
            primitive: wgpu::PrimitiveState { cull_mode: None, ..Default::default() },
            depth_stencil: Some(wgpu::DepthStencilState {
                format: DEPTH_FORMAT,
                depth_write_enabled: Some(true),
                depth_compare: Some(wgpu::CompareFunction::Less),
                stencil: Default::default(),
                bias: Default::default(),
            }),
            multisample: Default::default(),
            fragment: entry.map(|entry| wgpu::FragmentState {
                module: &module,
                entry_point: Some(entry),
                compilation_options: Default::default(),
                targets: &color_targets,
            }),
            multiview_mask: None,
            cache: None,
        });
        Scalp {
            shaded: make("comb.scalp", &layout, Some("fs_scalp")),
            depth_only: make("comb.scalp.depth_only", &depth_layout, None),
            shadow_out: make("comb.scalp.shadow_out", &layout, Some("fs_scalp_shadow")),
        }
    }

    /// Upload a mesh.
    pub fn upload(gpu: &Gpu, mesh: &Mesh) -> ScalpMesh {
        let interleaved: Vec<[f32; 6]> = mesh
            .positions
            .iter()
            .zip(&mesh.normals)
            .map(|(p, n)| [p.x, p.y, p.z, n.x, n.y, n.z])
            .collect();
        let vertices = gpu.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("comb.scalp.vertices"),
            contents: bytemuck::cast_slice(&interleaved),
            usage: wgpu::BufferUsages::VERTEX,
        });
        let indices = gpu.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("comb.scalp.indices"),
            contents: bytemuck::cast_slice(&mesh.indices),
            usage: wgpu::BufferUsages::INDEX,
        });
        ScalpMesh { vertices, indices, index_count: mesh.indices.len() as u32 }
    }

    /// Draw the scalp into an open pass.
    pub fn draw(&self, pass: &mut wgpu::RenderPass, kind: ScalpKind, frame: &wgpu::BindGroup, shadow: Option<&wgpu::BindGroup>, mesh: &ScalpMesh) {
        pass.set_pipeline(match kind {
            ScalpKind::Shaded => &self.shaded,
            ScalpKind::DepthOnly => &self.depth_only,
            ScalpKind::ShadowOut => &self.shadow_out,
        });
        pass.set_bind_group(0, frame, &[]);
        if let (Some(shadow), false) = (shadow, kind == ScalpKind::DepthOnly) {
            pass.set_bind_group(3, shadow, &[]);
        }
        pass.set_vertex_buffer(0, mesh.vertices.slice(..));
        pass.set_index_buffer(mesh.indices.slice(..), wgpu::IndexFormat::Uint32);
        pass.draw_indexed(0..mesh.index_count, 0, 0..1);
    }
}
