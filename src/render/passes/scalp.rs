//! `scalp`: the scalp mesh, the camera's uniforms and the shadow maps in, `ScalpLayers` (the lit opaque scalp's colour and depth, which bound every hair layer) out; shaders/scalp.wgsl.
//!
//! The pipelines also draw the scalp's depth from the light (passes/light_maps.rs) and its transmittance for the
//! `shadow` layer (passes/shadow_view.rs).

use super::{FrameCtx, ScalpLayers};
use crate::render::context::Gpu;
use crate::render::pipeline;
use crate::render::record::PassId;
use crate::render::scene::ScalpMesh;
use crate::render::shaders::{self, Stage};
use crate::render::shadow::ShadowMaps;
use crate::render::targets::{COLOR_FORMAT, DEPTH_FORMAT};

/// Draw the lit scalp (or only clear, when it is hidden).
pub fn run(ctx: &FrameCtx, maps: &ShadowMaps) -> ScalpLayers {
    let color = ctx.target("comb.scalp.color", COLOR_FORMAT);
    let depth = ctx.target("comb.scalp.depth", DEPTH_FORMAT);
    let visible = ctx.groom.scalp.visible;
    let why = if visible {
        "scalp.visible: the mesh hides hair behind it"
    } else {
        "scalp hidden: clears colour and depth only"
    };
    let material = ctx.pipes.scalp.material(&ctx.gpu.device, &ctx.scene.scalp);
    ctx.timed(PassId::Scalp, why, |enc| {
        let mut pass = pipeline::render_pass(
            enc,
            "comb.scalp",
            &[pipeline::color(&color.view, pipeline::CLEAR)],
            Some((&depth.view, pipeline::CLEAR_DEPTH)),
            None,
        );
        if visible {
            ctx.pipes.scalp.draw(
                &mut pass,
                ScalpKind::Shaded,
                ctx.plan.scalp.camera,
                &ctx.view.bind,
                Some(&maps.bind),
                Some(&material),
                &ctx.scene.scalp,
                &ctx.scalp_instances,
            );
        }
    });
    ScalpLayers { color, depth }
}

/// The scalp's placements as an instance vertex buffer: one object-to-world matrix (four column vec4s) per placement.
pub fn instances(gpu: &Gpu, lod: &crate::render::plan::LodPlan) -> (wgpu::Buffer, u32) {
    use wgpu::util::DeviceExt;
    let models: Vec<[[f32; 4]; 4]> = lod.instances.iter().map(|i| i.model.to_cols_array_2d()).collect();
    let buffer = gpu.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("comb.scalp.instances"),
        contents: bytemuck::cast_slice(&models),
        usage: wgpu::BufferUsages::VERTEX,
    });
    (buffer, models.len() as u32)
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

/// The scalp pipelines, each drawing every face or (for a closed mesh seen from outside, plan.rs `scalp_cull`) the front faces only.
pub struct Scalp {
    /// Group 1 of the shaded pass: the material's base-colour texture, its sampler and the normal texture.
    material_layout: wgpu::BindGroupLayout,
    sampler: wgpu::Sampler,
    shaded: [wgpu::RenderPipeline; 2],
    depth_only: [wgpu::RenderPipeline; 2],
    shadow_out: [wgpu::RenderPipeline; 2],
}

impl Scalp {
    /// Build the pipeline; `frame_layout` is the frame-uniform bind group layout.
    pub fn new(gpu: &Gpu, frame_layout: &wgpu::BindGroupLayout, shadow_layout: &wgpu::BindGroupLayout) -> Scalp {
        let device = &gpu.device;
        let module = shaders::module(device, Stage::Scalp);
        let texture_entry = |binding: u32| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::FRAGMENT,
            ty: wgpu::BindingType::Texture {
                sample_type: wgpu::TextureSampleType::Float { filterable: true },
                view_dimension: wgpu::TextureViewDimension::D2,
                multisampled: false,
            },
            count: None,
        };
        let material_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("comb.scalp.material"),
            entries: &[
                texture_entry(0),
                wgpu::BindGroupLayoutEntry {
                    binding: 1,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
                    count: None,
                },
                texture_entry(2),
            ],
        });
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("comb.scalp.sampler"),
            address_mode_u: wgpu::AddressMode::Repeat,
            address_mode_v: wgpu::AddressMode::Repeat,
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            ..Default::default()
        });
        let shaded_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("comb.scalp.shaded_layout"),
            bind_group_layouts: &[Some(frame_layout), Some(&material_layout), None, Some(shadow_layout)],
            immediate_size: 0,
        });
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
        let make = |label: &str, layout: &wgpu::PipelineLayout, entry: Option<&str>, cull: bool| {
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(label),
                layout: Some(layout),
                vertex: wgpu::VertexState {
                    module: &module,
                    entry_point: Some("vs_scalp"),
                    compilation_options: Default::default(),
                    buffers: &[
                        Some(wgpu::VertexBufferLayout {
                            array_stride: (crate::render::scene::SCALP_VERTEX_FLOATS * 4) as u64,
                            step_mode: wgpu::VertexStepMode::Vertex,
                            attributes: &wgpu::vertex_attr_array![
                                0 => Float32x3, 1 => Float32x3, 2 => Float32x2, 3 => Float32x4, 4 => Float32,
                                9 => Float32x4, 10 => Float32
                            ],
                        }),
                        // Each placement's object-to-world matrix, by columns.
                        Some(wgpu::VertexBufferLayout {
                            array_stride: 64,
                            step_mode: wgpu::VertexStepMode::Instance,
                            attributes: &wgpu::vertex_attr_array![
                                5 => Float32x4, 6 => Float32x4, 7 => Float32x4, 8 => Float32x4
                            ],
                        }),
                    ],
                },
                primitive: wgpu::PrimitiveState {
                    cull_mode: cull.then_some(wgpu::Face::Back),
                    ..Default::default()
                },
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
            })
        };
        let both = |label: &str, layout: &wgpu::PipelineLayout, entry: Option<&str>| {
            [make(label, layout, entry, false), make(label, layout, entry, true)]
        };
        Scalp {
            shaded: both("comb.scalp", &shaded_layout, Some("fs_scalp")),
            material_layout,
            sampler,
            depth_only: both("comb.scalp.depth_only", &depth_layout, None),
            shadow_out: both("comb.scalp.shadow_out", &layout, Some("fs_scalp_shadow")),
        }
    }

    /// The shaded draw's group 1: the mesh's base-colour texture, the sampler and the normal texture.
    pub fn material(&self, device: &wgpu::Device, mesh: &ScalpMesh) -> wgpu::BindGroup {
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("comb.scalp.material"),
            layout: &self.material_layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::TextureView(&mesh.texture),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::Sampler(&self.sampler),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: wgpu::BindingResource::TextureView(&mesh.normal_texture),
                },
            ],
        })
    }

    /// Draw the scalp into an open pass (only its front faces when `cull_back`), once per placement in `instances`.
    #[allow(clippy::too_many_arguments)] // the pass, which draw, culling, one bind group per group it binds, the mesh, its placements
    pub fn draw(
        &self,
        pass: &mut wgpu::RenderPass,
        kind: ScalpKind,
        cull_back: bool,
        frame: &wgpu::BindGroup,
        shadow: Option<&wgpu::BindGroup>,
        material: Option<&wgpu::BindGroup>,
        mesh: &ScalpMesh,
        instances: &(wgpu::Buffer, u32),
    ) {
        let pipelines = match kind {
            ScalpKind::Shaded => &self.shaded,
            ScalpKind::DepthOnly => &self.depth_only,
            ScalpKind::ShadowOut => &self.shadow_out,
        };
        pass.set_pipeline(&pipelines[cull_back as usize]);
        pass.set_bind_group(0, frame, &[]);
        if let Some(material) = material {
            pass.set_bind_group(1, material, &[]);
        }
        if let (Some(shadow), false) = (shadow, kind == ScalpKind::DepthOnly) {
            pass.set_bind_group(3, shadow, &[]);
        }
        pass.set_vertex_buffer(0, mesh.vertices.slice(..));
        pass.set_vertex_buffer(1, instances.0.slice(..));
        pass.set_index_buffer(mesh.indices.slice(..), wgpu::IndexFormat::Uint32);
        pass.draw_indexed(0..mesh.index_count, 0, 0..instances.1);
    }
}
