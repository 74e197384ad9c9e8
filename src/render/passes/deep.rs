//! The deep image (the `deep` layer and the crypto_* mattes): the scalp's layers and the strands (exact: every fragment into per-pixel lists with its strand, shaders/ribbon.wgsl `fs_deep_list`) or the depth peel's read-back layers (peel) in; every pixel's samples sorted front to back in linear view depth, the scalp last, out.
//!
//! Exact: `deep.lists` draws once with room for `transparency.exact_budget` fragments per pixel; when more were
//! appended it draws again with room for exactly as many (the count is known), so no fragment is ever dropped; past the
//! device's largest buffer the frame fails with the numbers. `deep.gather` reads the lists back and sorts each pixel on
//! every core, in the order the GPU resolve composites (a stable sort by NDC depth of the list order), so the deep
//! image flattens to the exact composite.

use super::list_buffers::FragmentLists;
use super::{FrameCtx, ScalpLayers};
use crate::export::deep::{DeepImage, Sample, SCALP};
use crate::render::camera::Camera;
use crate::render::context::{Gpu, GpuError};
use crate::render::pipeline;
use crate::render::record::{Pass, PassId};
use crate::render::ribbon::RibbonKind;
use crate::render::targets::{self, Target, DEPTH_FORMAT};
use std::time::Instant;
use wgpu::util::DeviceExt;

/// Every fragment of every pixel with its strand, and the scalp behind them.
pub fn exact(ctx: &FrameCtx, scalp: &ScalpLayers) -> Result<DeepImage, GpuError> {
    let gpu = ctx.gpu;
    let (w, h) = ctx.size;
    let max_nodes = FragmentLists::max_nodes(gpu);
    let budget = ctx.groom.transparency.exact_budget as u64;
    let mut capacity = (w as u64 * h as u64 * budget).min(max_nodes) as u32;
    let scratch = ctx.target("comb.deep.scratch_depth", DEPTH_FORMAT);
    loop {
        let lists = FragmentLists::with_capacity(gpu, w, h, capacity);
        let strands = gpu.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("comb.deep.strands"),
            size: (capacity as u64 + 1) * 4,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        let binds = chunk_binds(ctx, &scalp.depth, &lists, &strands);
        ctx.timed(
            PassId::DeepLists,
            format!("deep: every fragment and its strand into per-pixel lists ({capacity} nodes)"),
            |enc| {
                let mut pass = pipeline::render_pass(
                    enc,
                    "comb.deep.lists",
                    &[],
                    Some((&scratch.view, pipeline::CLEAR_DEPTH)),
                    None,
                );
                ctx.pipes.ribbon.draw_chunks(
                    &mut pass,
                    RibbonKind::DeepList,
                    &ctx.view,
                    &ctx.strands,
                    &ctx.binds,
                    &[],
                    Some(&binds),
                );
            },
        );
        let appended = u32::from_le_bytes(gpu.read_buffer(&lists.count, 4)?[..4].try_into().expect("4 bytes"));
        if appended < capacity {
            let t = Instant::now();
            let image = gather(
                gpu,
                &ctx.camera,
                &lists,
                Some((&strands, &ctx.strands)),
                appended,
                scalp,
                (w, h),
            )?;
            let why = format!(
                "deep: {} samples read back and sorted per pixel (at most {} in a pixel)",
                image.samples(),
                image.max_samples()
            );
            ctx.push(Pass::wall(PassId::DeepGather, why, t.elapsed().as_secs_f64() * 1e3));
            return Ok(image);
        }
        if appended as u64 + 1 > max_nodes {
            return Err(GpuError::Stage {
                stage: "deep",
                message: format!("the deep image has {appended} fragments and this device's largest buffer holds {max_nodes}: lower outputs.width and outputs.height, or use outputs.deep_source = peel"),
            });
        }
        capacity = appended + 1;
    }
}

/// Group 2 of the deep list draw, one per strand chunk: the scalp depth, the lists, the strands and the chunk's first strand.
fn chunk_binds(
    ctx: &FrameCtx,
    scalp_depth: &Target,
    lists: &FragmentLists,
    strands: &wgpu::Buffer,
) -> Vec<wgpu::BindGroup> {
    let gpu = ctx.gpu;
    ctx.scene
        .strands
        .chunks
        .iter()
        .map(|c| {
            let first = gpu.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("comb.deep.chunk"),
                contents: bytemuck::cast_slice(&[c.first_strand, 0, 0, 0]),
                usage: wgpu::BufferUsages::UNIFORM,
            });
            gpu.device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("comb.deep.lists"),
                layout: &ctx.pipes.ribbon.deep_list_layout,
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
                    wgpu::BindGroupEntry {
                        binding: 4,
                        resource: strands.as_entire_binding(),
                    },
                    wgpu::BindGroupEntry {
                        binding: 5,
                        resource: first.as_entire_binding(),
                    },
                ],
            })
        })
        .collect()
}

/// Read the lists (and each fragment's strand, when kept: else 0) back and sort every pixel (rows split over the
/// cores, joined in order), the scalp last.
pub fn gather(
    gpu: &Gpu,
    camera: &Camera,
    lists: &FragmentLists,
    strands: Option<(&wgpu::Buffer, &crate::render::scene::StrandBuffers)>,
    appended: u32,
    scalp: &ScalpLayers,
    (w, h): (u32, u32),
) -> Result<DeepImage, GpuError> {
    let pixels = w as usize * h as usize;
    let heads: Vec<u32> = bytemuck::pod_collect_to_vec(&gpu.read_buffer(&lists.heads, pixels as u64 * 4)?);
    let nodes: Vec<[u32; 4]> =
        bytemuck::pod_collect_to_vec(&gpu.read_buffer(&lists.nodes, (appended as u64 + 1) * 16)?);
    let ids: Vec<u32> = match strands {
        // The lists hold buffer slots (the rank order): each becomes the groom's strand.
        Some((b, order)) => bytemuck::pod_collect_to_vec::<u8, u32>(&gpu.read_buffer(b, (appended as u64 + 1) * 4)?)
            .into_iter()
            .map(|slot| order.strand_at(slot))
            .collect(),
        None => vec![0; appended as usize + 1],
    };
    let (scalp_rgba, scalp_depth) = (targets::read(gpu, &scalp.color)?, targets::read(gpu, &scalp.depth)?);
    let unpack = |v: u32| {
        [
            half::f16::from_bits(v as u16).to_f32(),
            half::f16::from_bits((v >> 16) as u16).to_f32(),
        ]
    };
    let pixel_samples = |p: usize, out: &mut Vec<(f32, Sample)>| {
        out.clear();
        let mut n = heads[p] as usize;
        // A list is at most every node long: a corrupt link cannot loop forever.
        while n != 0 && n < nodes.len() && out.len() < nodes.len() {
            let node = nodes[n];
            let (rg, ba) = (unpack(node[0]), unpack(node[1]));
            let ndc = f32::from_bits(node[2]);
            out.push((
                ndc,
                Sample {
                    z: camera.linear_depth(ndc),
                    rgba: [rg[0], rg[1], ba[0], ba[1]],
                    strand: ids[n],
                },
            ));
            n = node[3] as usize;
        }
        // The resolve's insertion sort is stable over the list order: so is this one.
        out.sort_by(|a, b| a.0.total_cmp(&b.0));
    };
    let scalp_sample = |p: usize| {
        let a = scalp_rgba[4 * p + 3];
        (a > 0.0).then(|| Sample {
            z: camera.linear_depth(scalp_depth[p]),
            rgba: [scalp_rgba[4 * p], scalp_rgba[4 * p + 1], scalp_rgba[4 * p + 2], a],
            strand: SCALP,
        })
    };
    Ok(build_rows(w, h, appended as usize, |p, buf, samples| {
        pixel_samples(p, buf);
        samples.extend(buf.iter().map(|(_, s)| *s));
        samples.extend(scalp_sample(p));
    }))
}

/// A deep image built row band by row band on every core: `fill(pixel, scratch, samples)` gives a pixel's samples.
fn build_rows(
    w: u32,
    h: u32,
    samples_hint: usize,
    fill: impl Fn(usize, &mut Vec<(f32, Sample)>, &mut Vec<Sample>) + Sync,
) -> DeepImage {
    let threads = std::thread::available_parallelism()
        .map_or(1, |n| n.get())
        .clamp(1, h.max(1) as usize);
    let band = (h as usize).div_ceil(threads);
    let parts: Vec<DeepImage> = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..threads)
            .map(|t| {
                let fill = &fill;
                scope.spawn(move || {
                    let (y0, y1) = ((t * band).min(h as usize), ((t + 1) * band).min(h as usize));
                    let mut img = DeepImage::with_capacity(w, (y1 - y0) as u32, samples_hint / threads + 16);
                    let (mut scratch, mut samples) = (Vec::new(), Vec::new());
                    for p in y0 * w as usize..y1 * w as usize {
                        samples.clear();
                        fill(p, &mut scratch, &mut samples);
                        img.push_pixel(&samples);
                    }
                    img
                })
            })
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().expect("a deep gather thread panicked"))
            .collect()
    });
    let mut out = DeepImage::with_capacity(w, h, parts.iter().map(DeepImage::samples).sum());
    for part in parts {
        let base = out.samples() as u32;
        out.offsets.extend(part.offsets[1..].iter().map(|o| o + base));
        out.z.extend(part.z);
        out.rgba.extend(part.rgba);
        out.strand.extend(part.strand);
    }
    out
}

/// The scalp's depth, read back before the depth peel's targets take its place (the deep image from the peel).
pub struct ScalpDepth {
    /// NDC depth per pixel (1 where no scalp is).
    pub depth: Vec<f32>,
    /// How long the read took, ms (counted in deep.gather).
    pub ms: f64,
}

impl ScalpDepth {
    /// Read the scalp's depth target.
    pub fn read(ctx: &FrameCtx, scalp: &ScalpLayers) -> Result<ScalpDepth, GpuError> {
        let t = Instant::now();
        let depth = targets::read(ctx.gpu, &scalp.depth)?;
        Ok(ScalpDepth {
            depth,
            ms: t.elapsed().as_secs_f64() * 1e3,
        })
    }
}

/// The deep image from the depth peel: each read-back layer where it holds hair (alpha > 0) at its depth, the scalp
/// last. `depths` holds each layer's NDC depth per pixel, layer-major (None where the layer is empty); the strands are
/// not known this way (0).
pub fn from_peel(
    camera: &Camera,
    (w, h): (u32, u32),
    peels: &[Vec<f32>],
    depths: &[Vec<Option<f32>>],
    scalp_rgba: &[f32],
    scalp_depth: &[f32],
) -> DeepImage {
    build_rows(w, h, peels.len() * 1024, |p, _, samples| {
        for (layer, depth) in peels.iter().zip(depths) {
            let c = &layer[4 * p..4 * p + 4];
            if let (true, Some(Some(d))) = (c[3] > 0.0, depth.get(p)) {
                samples.push(Sample {
                    z: camera.linear_depth(*d),
                    rgba: [c[0], c[1], c[2], c[3]],
                    strand: 0,
                });
            }
        }
        let a = scalp_rgba[4 * p + 3];
        if a > 0.0 {
            samples.push(Sample {
                z: camera.linear_depth(scalp_depth[p]),
                rgba: [scalp_rgba[4 * p], scalp_rgba[4 * p + 1], scalp_rgba[4 * p + 2], a],
                strand: SCALP,
            });
        }
    })
}
