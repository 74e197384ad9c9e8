//! The ribbon passes: interpolated strand buffers + frame uniforms in, camera-facing hair ribbons drawn into the current targets out.
//!
//! Every strand is one instance of a triangle strip of `2 x vertices` vertices, pulled
//! from the storage buffers (no vertex buffers); one draw per strand chunk, never per guide.

use super::context::Gpu;
use super::interpolate::StrandBuffers;
use super::shaders;
use super::targets::{COLOR_FORMAT, DEPTH_FORMAT};

/// Which fragment stage a ribbon draw uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RibbonKind {
    /// Shaded, premultiplied, blended "over" (unsorted alpha blending).
    Blend,
    /// Shaded, no blending, nearest fragment wins.
    Opaque,
    /// Depth only: the nearest fragment behind the previous peel layer (others discarded).
    PeelDepth,
    /// Shaded at exactly the depth `PeelDepth` found (depth test Equal, early-z intact).
    PeelShade,
    /// One flat colour, no blending, no shading: the raster floor.
    Flat,
    /// Depth only, no fragment stage (the light's Z0 map).
    DepthOnly,
    /// Deep opacity maps: additive opacity into 8 layers (2 RGBA targets), no depth test.
    Opacity,
    /// Transmittance at the nearest fragment (the `shadow` layer).
    ShadowOut,
    /// Weighted blended OIT accumulation (2 targets: accumulation, revealage), depth tested, not written.
    Weighted,
    /// Exact reference: append every fragment to per-pixel lists (group 2: scalp depth + lists).
    FragmentList,
}

/// The ribbon pipelines and layouts.
pub struct Ribbon {
    blend: wgpu::RenderPipeline,
    opaque: wgpu::RenderPipeline,
    peel_depth: wgpu::RenderPipeline,
    peel_shade: wgpu::RenderPipeline,
    flat: wgpu::RenderPipeline,
    depth_only: wgpu::RenderPipeline,
    opacity: wgpu::RenderPipeline,
    shadow_out: wgpu::RenderPipeline,
    weighted: wgpu::RenderPipeline,
    fragment_list: wgpu::RenderPipeline,
    /// Layout of the fragment-list bind group (group 2 of the reference's list pass).
    pub list_layout: wgpu::BindGroupLayout,
    /// Layout of the per-chunk strand bind group (group 1).
    pub strand_layout: wgpu::BindGroupLayout,
    /// Layout of the previous-layer depth bind group (group 2, peeling only).
    pub peel_layout: wgpu::BindGroupLayout,
}

fn storage_entry(binding: u32) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
        ty: wgpu::BindingType::Buffer { ty: wgpu::BufferBindingType::Storage { read_only: true }, has_dynamic_offset: false, min_binding_size: None },
        count: None,
    }
}

impl Ribbon {
    /// Build every variant.
    pub fn new(gpu: &Gpu, frame_layout: &wgpu::BindGroupLayout, shadow_layout: &wgpu::BindGroupLayout) -> Ribbon {
        let device = &gpu.device;
        let module = shaders::module(device, "ribbon");
        let strand_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("comb.ribbon.strands"),
            entries: &[storage_entry(0), storage_entry(1), storage_entry(2)],
        });
        let peel_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("comb.ribbon.peel_depth"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::FRAGMENT,
                ty: wgpu::BindingType::Texture { sample_type: wgpu::TextureSampleType::Depth, view_dimension: wgpu::TextureViewDimension::D2, multisampled: false },
                count: None,
            }],
        });
        let list_storage = |binding| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::FRAGMENT,
            ty: wgpu::BindingType::Buffer { ty: wgpu::BufferBindingType::Storage { read_only: false }, has_dynamic_offset: false, min_binding_size: None },
            count: None,
        };
        let list_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("comb.ribbon.fragment_lists"),
            entries: &[
                wgpu::BindGroupLayoutEntry {
                    binding: 0,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Texture { sample_type: wgpu::TextureSampleType::Depth, view_dimension: wgpu::TextureViewDimension::D2, multisampled: false },
                    count: None,
                },
                list_storage(1),
                list_storage(2),
                list_storage(3),
            ],
        });
        let with_lists = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("comb.ribbon.list_layout"),
            bind_group_layouts: &[Some(frame_layout), Some(&strand_layout), Some(&list_layout)],
            immediate_size: 0,
        });
        let base = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("comb.ribbon.layout"),
            bind_group_layouts: &[Some(frame_layout), Some(&strand_layout)],
            immediate_size: 0,
        });
        let with_peel = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("comb.ribbon.peel_layout"),
            bind_group_layouts: &[Some(frame_layout), Some(&strand_layout), Some(&peel_layout)],
            immediate_size: 0,
        });
        let shaded = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("comb.ribbon.shaded_layout"),
            bind_group_layouts: &[Some(frame_layout), Some(&strand_layout), None, Some(shadow_layout)],
            immediate_size: 0,
        });
        let blend = |color: wgpu::BlendComponent| Some(wgpu::BlendState { color, alpha: color });
        let component = |src_factor, dst_factor| wgpu::BlendComponent { src_factor, dst_factor, operation: wgpu::BlendOperation::Add };
        use wgpu::BlendFactor::{One, OneMinusSrc, OneMinusSrcAlpha, Zero};
        use wgpu::CompareFunction::{Always, Equal, Less};
        let premultiplied_over = blend(component(One, OneMinusSrcAlpha));
        let additive = blend(component(One, One));
        let reveal = blend(component(Zero, OneMinusSrc));
        let target = |blend: Option<wgpu::BlendState>, write_mask| Some(wgpu::ColorTargetState { format: COLOR_FORMAT, blend, write_mask });
        let all = wgpu::ColorWrites::ALL;
        // Every ribbon pipeline: the same vertex stage (strips, vertex pulling); they differ in
        // layout, fragment stage and targets, and depth (None: no depth attachment; else write, compare).
        let pipeline = |label: &str, layout: &wgpu::PipelineLayout, fragment: Option<(&str, &[Option<wgpu::ColorTargetState>])>, depth: Option<(bool, wgpu::CompareFunction)>| {
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(label),
                layout: Some(layout),
                vertex: wgpu::VertexState { module: &module, entry_point: Some("vs_ribbon"), compilation_options: Default::default(), buffers: &[] },
                primitive: wgpu::PrimitiveState { topology: wgpu::PrimitiveTopology::TriangleStrip, cull_mode: None, ..Default::default() },
                depth_stencil: depth.map(|(write, compare)| wgpu::DepthStencilState {
                    format: DEPTH_FORMAT,
                    depth_write_enabled: Some(write),
                    depth_compare: Some(compare),
                    stencil: Default::default(),
                    bias: Default::default(),
                }),
                multisample: Default::default(),
                fragment: fragment.map(|(entry, targets)| wgpu::FragmentState { module: &module, entry_point: Some(entry), compilation_options: Default::default(), targets }),
                multiview_mask: None,
                cache: None,
            })
        };
        Ribbon {
            blend: pipeline("comb.ribbon.blend", &shaded, Some(("fs_shaded", &[target(premultiplied_over, all)])), Some((true, Less))),
            opaque: pipeline("comb.ribbon.opaque", &shaded, Some(("fs_opaque", &[target(None, all)])), Some((true, Less))),
            peel_depth: pipeline("comb.ribbon.peel_depth", &with_peel, Some(("fs_peel_depth", &[target(None, wgpu::ColorWrites::empty())])), Some((true, Less))),
            peel_shade: pipeline("comb.ribbon.peel_shade", &shaded, Some(("fs_shaded", &[target(None, all)])), Some((false, Equal))),
            flat: pipeline("comb.ribbon.flat", &base, Some(("fs_flat", &[target(None, all)])), Some((true, Less))),
            shadow_out: pipeline("comb.ribbon.shadow_out", &shaded, Some(("fs_shadow_out", &[target(None, all)])), Some((true, Less))),
            depth_only: pipeline("comb.ribbon.depth_only", &base, None, Some((true, Less))),
            weighted: pipeline("comb.ribbon.weighted", &shaded, Some(("fs_weighted", &[target(additive, all), target(reveal, all)])), Some((false, Less))),
            fragment_list: pipeline("comb.ribbon.fragment_list", &with_lists, Some(("fs_fragment_list", &[])), Some((false, Always))),
            opacity: pipeline("comb.ribbon.opacity", &with_peel, Some(("fs_opacity", &[target(additive, all), target(additive, all)])), None),
            list_layout,
            strand_layout,
            peel_layout,
        }
    }

    /// One bind group per strand chunk.
    pub fn bind_strands(&self, gpu: &Gpu, strands: &StrandBuffers) -> Vec<wgpu::BindGroup> {
        strands
            .chunks
            .iter()
            .map(|c| {
                gpu.device.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("comb.ribbon.strands"),
                    layout: &self.strand_layout,
                    entries: &[
                        wgpu::BindGroupEntry { binding: 0, resource: c.vertices.as_entire_binding() },
                        wgpu::BindGroupEntry { binding: 1, resource: c.attrs.as_entire_binding() },
                        wgpu::BindGroupEntry { binding: 2, resource: c.transmittance.as_entire_binding() },
                    ],
                })
            })
            .collect()
    }

    /// Bind a depth texture as the previous peel layer.
    pub fn bind_peel_depth(&self, gpu: &Gpu, view: &wgpu::TextureView) -> wgpu::BindGroup {
        gpu.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("comb.ribbon.peel_depth"),
            layout: &self.peel_layout,
            entries: &[wgpu::BindGroupEntry { binding: 0, resource: wgpu::BindingResource::TextureView(view) }],
        })
    }

    /// Draw every strand: one instanced strip draw per chunk.
    pub fn draw(
        &self,
        pass: &mut wgpu::RenderPass,
        kind: RibbonKind,
        frame: &wgpu::BindGroup,
        strands: &StrandBuffers,
        binds: &[wgpu::BindGroup],
        extra: &[(u32, &wgpu::BindGroup)],
    ) {
        let pipeline = match kind {
            RibbonKind::Blend => &self.blend,
            RibbonKind::Opaque => &self.opaque,
            RibbonKind::PeelDepth => &self.peel_depth,
            RibbonKind::PeelShade => &self.peel_shade,
            RibbonKind::Flat => &self.flat,
            RibbonKind::DepthOnly => &self.depth_only,
            RibbonKind::Opacity => &self.opacity,
            RibbonKind::ShadowOut => &self.shadow_out,
            RibbonKind::Weighted => &self.weighted,
            RibbonKind::FragmentList => &self.fragment_list,
        };
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, frame, &[]);
        for (index, group) in extra {
            pass.set_bind_group(*index, *group, &[]);
        }
        for (chunk, bind) in strands.chunks.iter().zip(binds) {
            pass.set_bind_group(1, bind, &[]);
            pass.draw(0..2 * strands.vertices_per_strand, 0..chunk.count);
        }
    }
}
