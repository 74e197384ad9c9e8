//! The interpolation pass: baked guides + strand parameters in, GPU buffers of the strands' vertices (position, tangent) and attributes out, filled as far as a frame draws.
//!
//! `Renderer::prepare` allocates every strand's buffers; each frame then interpolates the prefix of the rank order its
//! level of detail draws that no earlier frame filled (`fill`: a far shot interpolates a few strands, a dolly in adds
//! the rest), one compute dispatch per chunk it reaches; strands are split into chunks only when one chunk's vertex
//! buffer would exceed the adapter's storage binding limit (128 MiB on lavapipe). CPU twin: src/twin/interpolate.rs.

use crate::gpu::types::{BlendStrand, Guide, InterpolateUniforms, StrandAttr, StrandVertex, VertexLook};
use crate::groom::GuideSet;
use crate::render::context::{Gpu, GpuError};
use crate::render::pipeline::workgroup_grid;
use crate::render::scene::{GuideBuffers, Interpolation, SceneGpu, StrandBuffers, StrandChunk};
use crate::render::shaders::Stage;
use crate::twin::interpolate::InterpolateParams;
use std::sync::Mutex;
use wgpu::util::DeviceExt;

/// The compute pipeline.
pub struct Interpolate {
    pipeline: wgpu::ComputePipeline,
    layout: wgpu::BindGroupLayout,
}

impl Interpolate {
    /// Build the pipeline.
    pub fn new(gpu: &Gpu) -> Interpolate {
        // Guides, control points, vertices (written), attributes (written), guide UVs, blend strands, the rank order,
        // the guides' look along them, every vertex's look (written).
        let (pipeline, layout) = crate::render::pipeline::compute_stage(
            &gpu.device,
            Stage::Interpolate,
            &[true, true, false, false, true, true, true, true, false],
        );
        Interpolate { pipeline, layout }
    }

    /// Upload guides.
    pub fn upload(gpu: &Gpu, set: &GuideSet) -> GuideBuffers {
        let guides: Vec<Guide> = (0..set.count())
            .map(|i| Guide {
                root: set.roots[i].to_array(),
                length: set.lengths[i],
                normal: set.normals[i].to_array(),
                radius: set.radius.get(i).copied().unwrap_or(-1.0),
                color: set
                    .color
                    .get(i)
                    .map_or([-1.0; 3], |c| c.max(glam::Vec3::ZERO).to_array()),
                roughness: set.roughness_of(i),
            })
            .collect();
        // w: the radius at each control point when the file had widths along its curves (interpolate.wgsl write_radii),
        // else -1 (the root radius tapers).
        let radius_at = |i: usize| set.point_radius.get(i).copied().unwrap_or(-1.0);
        let points: Vec<[f32; 4]> = set
            .points
            .iter()
            .enumerate()
            .map(|(i, p)| [p.x, p.y, p.z, radius_at(i)])
            .collect();
        // The look along the guides (interpolate.wgsl write_looks): the colour per control point (x = -1: none) and the
        // roughness multiplier in w (1: none); nothing (one unused element) when the guides carry neither.
        let point_looks: Vec<[f32; 4]> = if set.point_color.is_empty() && set.point_roughness.is_empty() {
            vec![]
        } else {
            (0..set.points.len())
                .map(|i| {
                    let c = set
                        .point_color
                        .get(i)
                        .map_or([-1.0; 3], |c| c.max(glam::Vec3::ZERO).to_array());
                    [c[0], c[1], c[2], set.point_roughness.get(i).copied().unwrap_or(1.0)]
                })
                .collect()
        };
        let uvs: Vec<[f32; 2]> = set.uvs.iter().map(|uv| uv.to_array()).collect();
        let blend: Vec<BlendStrand> = set.blend.as_ref().map_or_else(Vec::new, |b| {
            (0..b.count())
                .map(|s| {
                    let (g, w) = (b.guides[s], b.weights[s]);
                    BlendStrand {
                        root: b.roots[s].to_array(),
                        w0: w[0],
                        normal: b.normals[s].to_array(),
                        w1: w[1],
                        uv: b.uvs[s].to_array(),
                        w2: w[2],
                        _pad0: 0,
                        guides: [g[0], g[1], g[2], 0],
                    }
                })
                .collect()
        });
        let make = |label: &str, bytes: &[u8]| {
            // Storage bindings must not be empty, and hold at least one element (BlendStrand, the largest, is 64 bytes).
            let bytes = if bytes.is_empty() { &[0u8; 64][..] } else { bytes };
            gpu.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents: bytes,
                usage: wgpu::BufferUsages::STORAGE,
            })
        };
        GuideBuffers {
            guides: make("comb.interpolate.guides", bytemuck::cast_slice(&guides)),
            points: make("comb.interpolate.points", bytemuck::cast_slice(&points)),
            uvs: make("comb.interpolate.uvs", bytemuck::cast_slice(&uvs)),
            blend: make("comb.interpolate.blend", bytemuck::cast_slice(&blend)),
            vertex_look: !point_looks.is_empty(),
            point_looks: make("comb.interpolate.point_looks", bytemuck::cast_slice(&point_looks)),
            blend_strands: blend.len() as u32,
            count: set.count() as u32,
            control_points: set.control_points,
        }
    }

    /// Strands per chunk for this adapter (or `max_chunk` if smaller).
    pub fn chunk_strands(gpu: &Gpu, vertices: u32, max_chunk: Option<u32>) -> u32 {
        let per_strand = vertices as u64 * std::mem::size_of::<StrandVertex>() as u64;
        let by_limit = (gpu.max_binding_bytes() / per_strand).max(1);
        // One invocation per strand on a 2D grid of workgroups (of 64); the shader's strand index is a u32.
        let per_dim = gpu.limits.max_compute_workgroups_per_dimension as u64;
        let by_dispatch = (per_dim * per_dim * 64).min(u32::MAX as u64);
        (by_limit.min(by_dispatch).min(u32::MAX as u64) as u32)
            .min(max_chunk.unwrap_or(u32::MAX))
            .max(1)
    }

    /// Allocate every strand's buffers, in chunks (nothing is interpolated yet: [`Interpolate::fill`] interpolates the
    /// prefix of the rank order a frame draws).
    pub fn allocate(
        gpu: &Gpu,
        guides: &GuideBuffers,
        p: &InterpolateParams,
        max_chunk: Option<u32>,
    ) -> Result<(StrandBuffers, Interpolation), GpuError> {
        gpu.scoped("interpolate", || Self::allocate_chunks(gpu, guides, p, max_chunk))
    }

    fn allocate_chunks(
        gpu: &Gpu,
        guides: &GuideBuffers,
        p: &InterpolateParams,
        max_chunk: Option<u32>,
    ) -> (StrandBuffers, Interpolation) {
        let total = guides.count * p.strands_per_guide;
        let per_chunk = Self::chunk_strands(gpu, p.vertices, max_chunk);
        let guide_order = crate::twin::lod::guide_order(guides.count, p.seed);
        let order = gpu.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("comb.interpolate.guide_order"),
            contents: if guide_order.is_empty() {
                &[0u8; 4]
            } else {
                bytemuck::cast_slice(&guide_order)
            },
            usage: wgpu::BufferUsages::STORAGE,
        });
        let mut chunks = Vec::new();
        let mut first = 0u32;
        while first < total {
            let count = per_chunk.min(total - first);
            let usage = wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC;
            let vertices = gpu.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("comb.interpolate.vertices"),
                size: count as u64 * p.vertices as u64 * std::mem::size_of::<StrandVertex>() as u64,
                usage,
                mapped_at_creation: false,
            });
            let attrs = gpu.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("comb.interpolate.attrs"),
                size: count as u64 * std::mem::size_of::<StrandAttr>() as u64,
                usage,
                mapped_at_creation: false,
            });
            // Every vertex's look when the guides carry one along them, else one unused element (ribbon_geometry.wgsl
            // and shade_strands.wgsl read a longer buffer as "every vertex has its own look").
            let looks = gpu.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("comb.interpolate.looks"),
                size: if guides.vertex_look {
                    count as u64 * p.vertices as u64 * std::mem::size_of::<VertexLook>() as u64
                } else {
                    std::mem::size_of::<VertexLook>() as u64
                },
                usage,
                mapped_at_creation: false,
            });
            let transmittance = gpu.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("comb.shadow_strands.transmittance"),
                contents: bytemuck::cast_slice(&vec![1.0f32; (count * p.vertices) as usize]),
                usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
            });
            let colors = gpu.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("comb.shade_strands.colors"),
                size: count as u64 * p.vertices as u64 * 16,
                usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
                mapped_at_creation: false,
            });
            let instance = gpu.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("comb.interpolate.instance"),
                contents: bytemuck::bytes_of(&crate::gpu::types::StrandInstance::default()),
                usage: wgpu::BufferUsages::STORAGE,
            });
            chunks.push(StrandChunk {
                first_strand: first,
                count,
                vertices,
                attrs,
                looks,
                transmittance,
                colors,
                instance,
                hidden: crate::render::scene::hidden_bits(gpu, count),
                vertex_step: 1,
                screen: None,
            });
            first += count;
        }
        let strands = StrandBuffers {
            chunks,
            vertices_per_strand: p.vertices,
            strands: total,
            per_guide: p.strands_per_guide,
            guide_order,
        };
        (
            strands,
            Interpolation {
                params: *p,
                order,
                done: Mutex::new(0),
            },
        )
    }

    /// Interpolate the strands of the scene's buffer slots `done..upto` (a prefix of the rank order grows: what an
    /// earlier frame interpolated stays), one dispatch per chunk they reach, into `encoder`; false when every slot below
    /// `upto` already was.
    pub fn fill(&self, gpu: &Gpu, encoder: &mut wgpu::CommandEncoder, scene: &SceneGpu, upto: u32) -> bool {
        let (guides, strands, interpolation) = (&scene.guides, &scene.strands, &scene.interpolation);
        let mut done = interpolation
            .done
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner());
        let upto = upto.min(strands.strands);
        if upto <= *done {
            return false;
        }
        let from = *done;
        let p = &interpolation.params;
        for chunk in &strands.chunks {
            let (lo, hi) = (chunk.first_strand, chunk.first_strand + chunk.count);
            let (a, b) = (from.max(lo), upto.min(hi));
            if a >= b {
                continue;
            }
            let uniforms = InterpolateUniforms {
                guide_count: guides.count,
                strands_per_guide: p.strands_per_guide,
                vertices: p.vertices,
                control_points: guides.control_points,
                seed: p.seed,
                first_strand: lo,
                first_local: a - lo,
                strand_count: b - lo,
                mode: u32::from(
                    p.mode == crate::groom::schema::StrandMode::Blend && guides.blend_strands >= strands.strands,
                ),
                spread: p.spread,
                noise_amplitude: p.noise_amplitude,
                noise_frequency: p.noise_frequency,
                radius: p.radius,
                clump_strength: p.style.clump_strength,
                clump_shape: p.style.clump_shape,
                curl_radius: p.style.curl_radius,
                curl_frequency: p.style.curl_frequency,
                curl_start: p.style.curl_start,
                curl_phase_variation: p.style.curl_phase_variation,
                frizz_amplitude: p.style.frizz_amplitude,
                frizz_frequency: p.style.frizz_frequency,
                base_color: p.look.base_color.to_array(),
                color_variation: p.look.color_variation,
                sigma_a: p.look.sigma_a.to_array(),
                melanin_variation: p.look.melanin,
                grey_color: p.look.grey_color.to_array(),
                grey_fraction: p.look.grey_fraction,
                grey_sigma_a: p.look.grey_sigma_a.to_array(),
                roughness_variation: p.look.roughness,
                beta_n: p.look.beta_n,
                vertex_look: u32::from(guides.vertex_look),
                ..Default::default()
            };
            let uniform = gpu.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("comb.interpolate.uniforms"),
                contents: bytemuck::bytes_of(&uniforms),
                usage: wgpu::BufferUsages::UNIFORM,
            });
            let buffers = [
                &uniform,
                &guides.guides,
                &guides.points,
                &chunk.vertices,
                &chunk.attrs,
                &guides.uvs,
                &guides.blend,
                &interpolation.order,
                &guides.point_looks,
                &chunk.looks,
            ];
            let entries: Vec<_> = buffers
                .iter()
                .enumerate()
                .map(|(i, b)| wgpu::BindGroupEntry {
                    binding: i as u32,
                    resource: b.as_entire_binding(),
                })
                .collect();
            let bind = gpu.device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("comb.interpolate.bind"),
                layout: &self.layout,
                entries: &entries,
            });
            let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("comb.interpolate"),
                timestamp_writes: None,
            });
            pass.set_pipeline(&self.pipeline);
            pass.set_bind_group(0, &bind, &[]);
            let (x, y) = workgroup_grid(b - a);
            pass.dispatch_workgroups(x, y, 1);
        }
        *done = upto;
        true
    }

    /// Interpolate every strand of the scene not yet interpolated, and wait for it (read-backs and exports need them all).
    pub fn fill_all(&self, gpu: &Gpu, scene: &SceneGpu) {
        let mut encoder = gpu.device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("comb.interpolate"),
        });
        if self.fill(gpu, &mut encoder, scene, scene.strands.strands) {
            gpu.queue.submit([encoder.finish()]);
            gpu.wait();
        }
    }

    /// Read every strand vertex's look back (for tests), in the groom's strand order; empty when the guides carry no
    /// look along them.
    pub fn read_looks(gpu: &Gpu, strands: &StrandBuffers) -> Result<Vec<VertexLook>, GpuError> {
        let mut looks = Vec::new();
        for c in &strands.chunks {
            if c.looks.size() <= std::mem::size_of::<VertexLook>() as u64 {
                return Ok(vec![]);
            }
            looks.extend(bytemuck::pod_collect_to_vec::<u8, VertexLook>(
                &gpu.read_buffer(&c.looks, c.looks.size())?,
            ));
        }
        Ok(strands.in_groom_order(&looks, strands.vertices_per_strand as usize))
    }

    /// Read every strand back (for tests and exports): positions and tangents, strand-major, then attributes, both in
    /// the groom's strand order (the buffers hold the rank order).
    pub fn read_back(gpu: &Gpu, strands: &StrandBuffers) -> Result<(Vec<StrandVertex>, Vec<StrandAttr>), GpuError> {
        let (mut verts, mut attrs) = (Vec::new(), Vec::new());
        for c in &strands.chunks {
            let vb = gpu.read_buffer(&c.vertices, c.vertices.size())?;
            verts.extend(bytemuck::pod_collect_to_vec::<u8, StrandVertex>(&vb));
            let ab = gpu.read_buffer(&c.attrs, c.attrs.size())?;
            attrs.extend(bytemuck::pod_collect_to_vec::<u8, StrandAttr>(&ab));
        }
        Ok((
            strands.in_groom_order(&verts, strands.vertices_per_strand as usize),
            strands.in_groom_order(&attrs, 1),
        ))
    }
}

/// The frame's interpolation: the prefix of the rank order its placements draw (the largest of them), where no earlier
/// frame of the scene filled it; nothing when one did.
pub fn run(ctx: &super::FrameCtx) {
    let scene = ctx.scene;
    let upto = ctx
        .plan
        .lod
        .instances
        .iter()
        .map(|i| i.decision.drawn)
        .max()
        .unwrap_or(0)
        .min(scene.strands.strands);
    let done = scene.interpolation.done();
    if upto <= done {
        return;
    }
    let why = format!(
        "strands {done}..{upto} of {} in rank order x {} vertices from {} guides (the prefix this frame draws; each \
         frame of the scene adds what it draws beyond the last)",
        scene.strands.strands, scene.strands.vertices_per_strand, scene.guides.count
    );
    ctx.timed(crate::render::record::PassId::Interpolate, why, |enc| {
        ctx.pipes.interpolate.fill(ctx.gpu, enc, scene, upto);
    });
}
