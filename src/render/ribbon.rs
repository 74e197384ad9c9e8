//! The ribbon passes: interpolated strand buffers + frame uniforms in, camera-facing hair ribbons drawn into the current targets out.
//!
//! Every strand is one instance of a triangle strip of `2 x vertices` vertices, pulled
//! from the storage buffers (no vertex buffers); one draw per strand chunk, never per guide.

use super::context::Gpu;
use super::pipeline::{CompileLog, FrameBind, Shading};
use super::scene::StrandBuffers;
use super::shaders::{self, Stage};
use super::targets::{COLOR_FORMAT, DEPTH_FORMAT};
use std::collections::HashMap;
use std::sync::Mutex;

/// Which fragment stage a ribbon draw uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum RibbonKind {
    /// Shaded, premultiplied, blended "over" (unsorted alpha blending).
    Blend,
    /// Shaded, no blending, nearest fragment wins.
    Opaque,
    /// One depth-peeling layer: the nearest fragment behind the previous layer (group 2), shaded, premultiplied, not blended.
    Peel,
    /// The first depth-peeling layer: the nearest fragment (no previous layer, no discard: early depth rejection stays on).
    PeelFirst,
    /// One flat colour, no blending, no shading: the raster floor.
    Flat,
    /// Depth only, no fragment stage (the light's Z0 map).
    DepthOnly,
    /// Deep opacity maps: additive opacity into 8 layers (2 RGBA targets), no depth test.
    Opacity,
    /// Deep opacity maps with at most 4 layers: one RGBA target.
    Opacity4,
    /// Transmittance at the nearest fragment (the `shadow` layer).
    ShadowOut,
    /// Weighted blended OIT accumulation (2 targets: accumulation, revealage), depth tested, not written.
    Weighted,
    /// Exact: append every fragment to per-pixel lists (group 2: scalp depth + lists).
    FragmentList,
    /// The deep image's lists: every fragment and its strand (group 2 per chunk: scalp depth, lists, strands, chunk).
    DeepList,
}

/// Ribbon vertices drawn per strand side at `step`: every step-th vertex from the root, and the tip (vs_ribbon).
pub fn drawn_vertices(vertices: u32, step: u32) -> u32 {
    if vertices <= 1 {
        vertices
    } else {
        (vertices - 1).div_ceil(step.max(1)) + 1
    }
}

/// The ribbon pipelines (built on first use, per kind and shading variant) and layouts.
pub struct Ribbon {
    device: wgpu::Device,
    module: wgpu::ShaderModule,
    base: wgpu::PipelineLayout,
    shaded: wgpu::PipelineLayout,
    with_peel: wgpu::PipelineLayout,
    with_peel_shaded: wgpu::PipelineLayout,
    with_lists: wgpu::PipelineLayout,
    with_deep_lists: wgpu::PipelineLayout,
    pipelines: Mutex<HashMap<(RibbonKind, Shading), wgpu::RenderPipeline>>,
    compiles: CompileLog,
    /// Layout of the fragment-list bind group (group 2 of the exact method's list pass).
    pub list_layout: wgpu::BindGroupLayout,
    /// Layout of the deep image's list bind group (group 2, one per chunk: the lists, the strands, the chunk's first strand).
    pub deep_list_layout: wgpu::BindGroupLayout,
    /// Layout of the per-chunk strand bind group (group 1).
    pub strand_layout: wgpu::BindGroupLayout,
    /// Layout of the previous-layer depth bind group (group 2, peeling only).
    pub peel_layout: wgpu::BindGroupLayout,
}

impl RibbonKind {
    /// Whether the fragment stage shades hair (its pipeline depends on the shading variant).
    fn shades(self) -> bool {
        matches!(
            self,
            RibbonKind::Blend
                | RibbonKind::Opaque
                | RibbonKind::Peel
                | RibbonKind::PeelFirst
                | RibbonKind::Weighted
                | RibbonKind::FragmentList
                | RibbonKind::DeepList
        )
    }
}

fn storage_entry(binding: u32) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        // Compute too: the compute peel (compute_raster.rs) pulls the same ribbons.
        visibility: wgpu::ShaderStages::VERTEX_FRAGMENT.union(wgpu::ShaderStages::COMPUTE),
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Storage { read_only: true },
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

/// What one ribbon pipeline differs in: label, layout, fragment entry, colour targets and depth (None: no depth
/// attachment; else (write, compare)).
type Variant<'a> = (
    &'static str,
    &'a wgpu::PipelineLayout,
    Option<&'static str>,
    Vec<Option<wgpu::ColorTargetState>>,
    Option<(bool, wgpu::CompareFunction)>,
);
impl Ribbon {
    /// Build every variant.
    pub fn new(
        gpu: &Gpu,
        frame_layout: &wgpu::BindGroupLayout,
        shadow_layout: &wgpu::BindGroupLayout,
        compiles: CompileLog,
    ) -> Ribbon {
        let device = &gpu.device;
        let module = shaders::module(device, Stage::Ribbon);
        let strand_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("comb.ribbon.strands"),
            entries: &[
                storage_entry(0),
                storage_entry(1),
                storage_entry(2),
                storage_entry(3),
                storage_entry(4),
                storage_entry(5),
                // The hidden bits: read where the corners are made (no fragment stage needs them).
                wgpu::BindGroupLayoutEntry {
                    visibility: wgpu::ShaderStages::VERTEX.union(wgpu::ShaderStages::COMPUTE),
                    ..storage_entry(6)
                },
            ],
        });
        let peel_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("comb.ribbon.peel_depth"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::FRAGMENT,
                ty: wgpu::BindingType::Texture {
                    sample_type: wgpu::TextureSampleType::Depth,
                    view_dimension: wgpu::TextureViewDimension::D2,
                    multisampled: false,
                },
                count: None,
            }],
        });
        let list_storage = |binding| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::FRAGMENT,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Storage { read_only: false },
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        };
        let scalp_depth = wgpu::BindGroupLayoutEntry {
            binding: 0,
            visibility: wgpu::ShaderStages::FRAGMENT,
            ty: wgpu::BindingType::Texture {
                sample_type: wgpu::TextureSampleType::Depth,
                view_dimension: wgpu::TextureViewDimension::D2,
                multisampled: false,
            },
            count: None,
        };
        let list_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("comb.ribbon.fragment_lists"),
            entries: &[scalp_depth, list_storage(1), list_storage(2), list_storage(3)],
        });
        let chunk_uniform = wgpu::BindGroupLayoutEntry {
            binding: 5,
            visibility: wgpu::ShaderStages::FRAGMENT,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Uniform,
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        };
        let deep_list_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("comb.ribbon.deep_lists"),
            entries: &[
                scalp_depth,
                list_storage(1),
                list_storage(2),
                list_storage(3),
                list_storage(4),
                chunk_uniform,
            ],
        });
        let with_deep_lists = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("comb.ribbon.deep_list_layout"),
            bind_group_layouts: &[Some(frame_layout), Some(&strand_layout), Some(&deep_list_layout)],
            immediate_size: 0,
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
        let with_peel_shaded = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("comb.ribbon.peel_shaded_layout"),
            bind_group_layouts: &[
                Some(frame_layout),
                Some(&strand_layout),
                Some(&peel_layout),
                Some(shadow_layout),
            ],
            immediate_size: 0,
        });
        Ribbon {
            device: device.clone(),
            module,
            base,
            shaded,
            with_peel,
            with_peel_shaded,
            with_lists,
            with_deep_lists,
            pipelines: Mutex::new(HashMap::new()),
            compiles,
            list_layout,
            deep_list_layout,
            strand_layout,
            peel_layout,
        }
    }

    /// The pipeline of one kind and shading variant, built on first use.
    fn pipeline(&self, kind: RibbonKind, shading: Shading) -> wgpu::RenderPipeline {
        let shading = if kind.shades() { shading } else { Shading::default() };
        let mut cache = self.pipelines.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
        cache
            .entry((kind, shading))
            .or_insert_with(|| self.compiles.build(|| self.build(kind, shading)))
            .clone()
    }

    fn build(&self, kind: RibbonKind, shading: Shading) -> wgpu::RenderPipeline {
        let blend = |color: wgpu::BlendComponent| Some(wgpu::BlendState { color, alpha: color });
        let component = |src_factor, dst_factor| wgpu::BlendComponent {
            src_factor,
            dst_factor,
            operation: wgpu::BlendOperation::Add,
        };
        use wgpu::BlendFactor::{One, OneMinusSrc, OneMinusSrcAlpha, Zero};
        use wgpu::CompareFunction::{Always, Less};
        let target = |blend: Option<wgpu::BlendState>| {
            Some(wgpu::ColorTargetState {
                format: COLOR_FORMAT,
                blend,
                write_mask: wgpu::ColorWrites::ALL,
            })
        };
        let premultiplied_over = target(blend(component(One, OneMinusSrcAlpha)));
        let additive = target(blend(component(One, One)));
        let reveal = target(blend(component(Zero, OneMinusSrc)));
        let replace = target(None);
        // Every ribbon pipeline has the same vertex stage (strips, vertex pulling); they differ in
        // layout, fragment stage and targets, and depth (None: no depth attachment; else write, compare).
        let (label, layout, fragment, targets, depth): Variant = match kind {
            RibbonKind::Blend => (
                "comb.ribbon.blend",
                &self.shaded,
                Some("fs_shaded"),
                vec![premultiplied_over],
                Some((true, Less)),
            ),
            RibbonKind::Opaque => (
                "comb.ribbon.opaque",
                &self.shaded,
                Some("fs_opaque"),
                vec![replace],
                Some((true, Less)),
            ),
            RibbonKind::Peel => (
                "comb.ribbon.peel",
                &self.with_peel_shaded,
                Some("fs_peel"),
                vec![replace.clone()],
                Some((true, Less)),
            ),
            RibbonKind::PeelFirst => (
                "comb.ribbon.peel_first",
                &self.shaded,
                Some("fs_peel_first"),
                vec![replace.clone()],
                Some((true, Less)),
            ),
            RibbonKind::Flat => (
                "comb.ribbon.flat",
                &self.base,
                Some("fs_flat"),
                vec![replace],
                Some((true, Less)),
            ),
            RibbonKind::ShadowOut => (
                "comb.ribbon.shadow_out",
                &self.shaded,
                Some("fs_shadow_out"),
                vec![replace],
                Some((true, Less)),
            ),
            RibbonKind::DepthOnly => ("comb.ribbon.depth_only", &self.base, None, vec![], Some((true, Less))),
            RibbonKind::Weighted => (
                "comb.ribbon.weighted",
                &self.shaded,
                Some("fs_weighted"),
                vec![additive.clone(), reveal],
                Some((false, Less)),
            ),
            RibbonKind::FragmentList => (
                "comb.ribbon.fragment_list",
                &self.with_lists,
                Some("fs_fragment_list"),
                vec![],
                Some((false, Always)),
            ),
            RibbonKind::DeepList => (
                "comb.ribbon.deep_list",
                &self.with_deep_lists,
                Some("fs_deep_list"),
                vec![],
                Some((false, Always)),
            ),
            RibbonKind::Opacity => (
                "comb.ribbon.opacity",
                &self.with_peel,
                Some("fs_opacity"),
                vec![additive.clone(), additive],
                None,
            ),
            RibbonKind::Opacity4 => (
                "comb.ribbon.opacity4",
                &self.with_peel,
                Some("fs_opacity4"),
                vec![additive],
                None,
            ),
        };
        let constants = shading.constants();
        let options = wgpu::PipelineCompilationOptions {
            constants: &constants,
            ..Default::default()
        };
        self.device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some(label),
            layout: Some(layout),
            vertex: wgpu::VertexState {
                module: &self.module,
                entry_point: Some("vs_ribbon"),
                compilation_options: options.clone(),
                buffers: &[],
            },
            primitive: wgpu::PrimitiveState {
                topology: wgpu::PrimitiveTopology::TriangleStrip,
                cull_mode: None,
                ..Default::default()
            },
            depth_stencil: depth.map(|(write, compare)| wgpu::DepthStencilState {
                format: DEPTH_FORMAT,
                depth_write_enabled: Some(write),
                depth_compare: Some(compare),
                stencil: Default::default(),
                bias: Default::default(),
            }),
            multisample: Default::default(),
            fragment: fragment.map(|entry| wgpu::FragmentState {
                module: &self.module,
                entry_point: Some(entry),
                compilation_options: options,
                targets: &targets,
            }),
            multiview_mask: None,
            cache: None,
        })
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
                        wgpu::BindGroupEntry {
                            binding: 0,
                            resource: c.vertices.as_entire_binding(),
                        },
                        wgpu::BindGroupEntry {
                            binding: 1,
                            resource: c.attrs.as_entire_binding(),
                        },
                        wgpu::BindGroupEntry {
                            binding: 2,
                            resource: c.transmittance.as_entire_binding(),
                        },
                        wgpu::BindGroupEntry {
                            binding: 3,
                            resource: c.colors.as_entire_binding(),
                        },
                        wgpu::BindGroupEntry {
                            binding: 4,
                            resource: c.instance.as_entire_binding(),
                        },
                        wgpu::BindGroupEntry {
                            binding: 5,
                            resource: c.looks.as_entire_binding(),
                        },
                        wgpu::BindGroupEntry {
                            binding: 6,
                            resource: c.hidden.as_entire_binding(),
                        },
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
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: wgpu::BindingResource::TextureView(view),
            }],
        })
    }

    /// Draw every strand: one instanced strip draw per chunk.
    pub fn draw(
        &self,
        pass: &mut wgpu::RenderPass,
        kind: RibbonKind,
        frame: &FrameBind,
        strands: &StrandBuffers,
        binds: &[wgpu::BindGroup],
        extra: &[(u32, &wgpu::BindGroup)],
    ) {
        self.draw_chunks(pass, kind, frame, strands, binds, extra, None);
    }

    /// [`Ribbon::draw`], with group 2 set per chunk from `per_chunk` when given (the deep image's lists).
    #[allow(clippy::too_many_arguments)] // the draw's bindings, one per group of the ribbon layout
    pub fn draw_chunks(
        &self,
        pass: &mut wgpu::RenderPass,
        kind: RibbonKind,
        frame: &FrameBind,
        strands: &StrandBuffers,
        binds: &[wgpu::BindGroup],
        extra: &[(u32, &wgpu::BindGroup)],
        per_chunk: Option<&[wgpu::BindGroup]>,
    ) {
        let pipeline = self.pipeline(kind, frame.shading);
        pass.set_pipeline(&pipeline);
        pass.set_bind_group(0, &frame.bind, &[]);
        for (index, group) in extra {
            pass.set_bind_group(*index, *group, &[]);
        }
        for (i, (chunk, bind)) in strands.chunks.iter().zip(binds).enumerate() {
            pass.set_bind_group(1, bind, &[]);
            if let Some(group) = per_chunk.and_then(|g| g.get(i)) {
                pass.set_bind_group(2, group, &[]);
            }
            pass.draw(
                0..2 * drawn_vertices(strands.vertices_per_strand, frame.vertex_step.max(chunk.vertex_step)),
                0..chunk.count,
            );
        }
    }
}

#[cfg(test)]
mod tests {
    use super::drawn_vertices;

    #[test]
    fn every_step_draws_the_root_and_the_tip() {
        for vertices in [1u32, 2, 3, 8, 20, 32] {
            for step in 1..=8 {
                let n = drawn_vertices(vertices, step);
                let drawn: Vec<u32> = (0..n).map(|i| (i * step).min(vertices - 1)).collect();
                assert_eq!(drawn.first(), Some(&0));
                assert_eq!(
                    drawn.last(),
                    Some(&(vertices - 1)),
                    "{vertices} vertices, step {step}: {drawn:?}"
                );
                assert!(
                    drawn.windows(2).all(|w| w[0] < w[1]),
                    "{vertices} vertices, step {step}: repeats {drawn:?}"
                );
            }
        }
        assert_eq!(drawn_vertices(20, 1), 20);
        assert_eq!(drawn_vertices(20, 2), 11);
    }

    #[test]
    fn every_vertex_interpolates_between_two_drawn_ones() {
        use crate::twin::hair::transmittance_span;
        for vertices in [2u32, 3, 8, 20, 32] {
            for step in 1..=8 {
                let drawn: Vec<u32> = (0..drawn_vertices(vertices, step))
                    .map(|i| (i * step).min(vertices - 1))
                    .collect();
                for k in 0..vertices {
                    let (lo, hi, t) = transmittance_span(k, vertices, step);
                    assert!(
                        drawn.contains(&lo) && drawn.contains(&hi),
                        "{vertices}/{step}: vertex {k} uses {lo}, {hi} not in {drawn:?}"
                    );
                    assert!(
                        lo <= k && k <= hi && (0.0..=1.0).contains(&t),
                        "{vertices}/{step}: vertex {k}: {lo} {hi} {t}"
                    );
                    let exact = lo as f32 + t * (hi - lo) as f32;
                    assert!(
                        (exact - k as f32).abs() < 1e-5,
                        "{vertices}/{step}: vertex {k} sits at {exact}"
                    );
                }
            }
        }
    }
    #[test]
    fn the_vertices_the_camera_draws_read_only_looked_up_ones() {
        use crate::twin::hair::{lookup_step, transmittance_span};
        let (mut skipped, mut total) = (0u32, 0u32);
        for vertices in [2u32, 3, 8, 20, 24, 32] {
            for light in 1..=6 {
                for camera in 1..=8 {
                    let step = lookup_step(light, camera);
                    let looked_up: Vec<u32> = (0..drawn_vertices(vertices, step))
                        .map(|i| (i * step).min(vertices - 1))
                        .collect();
                    for i in 0..drawn_vertices(vertices, camera) {
                        let k = (i * camera).min(vertices - 1);
                        let (lo, hi, t) = transmittance_span(k, vertices, light);
                        // Each end it reads with a weight above 0 was looked up.
                        assert!(
                            (t >= 1.0 || looked_up.contains(&lo)) && (t <= 0.0 || looked_up.contains(&hi)),
                            "{vertices} vertices, light step {light}, camera step {camera}: vertex {k} reads {lo}, {hi} (t {t}), \
                             looked up {looked_up:?}"
                        );
                    }
                    total += drawn_vertices(vertices, light);
                    skipped += drawn_vertices(vertices, light) - looked_up.len() as u32;
                }
            }
        }
        // The camera's coarser steps do skip lookups.
        assert!(skipped * 4 > total, "{skipped} of {total} skipped");
    }
}
