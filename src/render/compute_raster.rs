//! Compute rasterization of hair ribbons (shaders/compute_raster.wgsl): frame uniforms (the camera's or the light's), strand chunks and, for peeling, the scalp depth in; out, either k peeled layers (premultiplied RGBA16F, one buffer), the nearest depth and the count of layers that hold fragments (`transparency.raster = compute`), or the light's Z0 and deep opacity maps in the textures the raster passes fill (`shadows.raster = compute`).
//!
//! Peeling takes three compute passes instead of k raster passes: `peel.expand` puts both ribbon
//! corners of every strand vertex in window space once; `peel.select` rasterizes every segment
//! and keeps each pixel's k nearest fragments with 64-bit atomics; `peel.resolve` shades exactly
//! those. The light's maps take `shadow.expand`, then one compute pass each (Z0 by atomic min,
//! opacity by fixed-point atomic adds) and a full-screen copy into the map textures.
//!
//! Why: on lavapipe a raster pass pays about 0.27 µs of single-threaded triangle setup per
//! triangle, so every pass over a million triangles costs about 300 ms, however few pixels it
//! shades; these passes run on every core. Needs 64-bit integers and buffer atomics
//! (`Gpu::int64_atomics`); without them `auto` takes the raster passes. Segments are not clipped
//! at the near plane (one behind the eye is dropped), so peeling takes the hardware passes when
//! the hair's bounds reach the near plane (render/plan.rs `peel_raster`).

use super::context::{Gpu, GpuError};
use super::pipeline::{self, workgroup_grid, CompileLog, FrameBind, Shading};
use super::ribbon::drawn_vertices;
use super::scene::{SceneShape, StrandBuffers};
use super::shaders::{self, Stage};
use super::targets::{Target, COLOR_FORMAT, DEPTH_FORMAT};
use crate::gpu::types::{PeelParams, WindowVertex};
use std::collections::HashMap;
use std::sync::Mutex;
use wgpu::util::DeviceExt;

/// Most layers `auto` peels in compute: the slots take 8 bytes per layer and pixel (8 layers at 1920x1080: 133 MB).
pub const AUTO_MAX_LAYERS: u32 = 8;

/// Largest shadow map `auto` draws in compute: its passes clear, accumulate and copy every texel of every layer, so
/// they lose to the hardware passes on big maps. Measured on lavapipe at 1920x1080 (2026-12-25, the light's passes,
/// medians of 3, compute against hardware): the ancestor's shot over the whole cone at 1024² 214 against 590 ms, at
/// 1448² 342 against 582, at 2048² 675 against 761, at 2896² about even (1,107-1,150 against 1,156-1,297), at 4096²
/// 2,636-2,683 against 1,343-1,395; fitted (1069²) 304 against 672; the hairball at 2048² 449 against 691 (fitted,
/// 1625², 383 against 724); suzanne_long at 2048² 815 against 1,317 (fitted at 1024, 980², 387 against 888).
pub const AUTO_MAX_LIGHT_MAP: u32 = 2048;

/// Most deep opacity layers the compute light pass draws (one pass; many_layers (64 layers) takes the raster passes).
pub const MAX_LIGHT_LAYERS: u32 = 8;

/// Bindings the light's opacity layers are split over (shaders/compute_raster.wgsl `light_opacity_0..3`).
const OPACITY_BINDINGS: u32 = 4;

/// The large per-frame buffers (slots, layers, window corners, the light's maps), kept for the next frame that asks for the
/// same label and size: lavapipe backs a fresh buffer with fresh pages, and faulting in the 100+ MB a 1080p frame needs costs
/// it tens of milliseconds of kernel time per frame. A buffer goes back when its owner drops it, after every command that uses
/// it was submitted; the queue runs commands in order, and every user writes a buffer before it reads it.
#[derive(Clone, Default)]
struct BufferPool(std::sync::Arc<Mutex<HashMap<&'static str, Vec<wgpu::Buffer>>>>);

/// Free buffers kept per label (a frame uses one per strand chunk for the corners).
const POOL_PER_LABEL: usize = 8;

impl BufferPool {
    fn take(&self, device: &wgpu::Device, label: &'static str, size: u64, usage: wgpu::BufferUsages) -> Pooled {
        let mut free = self.0.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
        let list = free.entry(label).or_default();
        let buffer = match list.iter().position(|b| b.size() == size && b.usage() == usage) {
            Some(i) => list.swap_remove(i),
            None => device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size,
                usage,
                mapped_at_creation: false,
            }),
        };
        Pooled {
            buffer: Some(buffer),
            label,
            pool: self.clone(),
        }
    }
}

/// A buffer on loan from the pool; it goes back when dropped.
pub struct Pooled {
    buffer: Option<wgpu::Buffer>,
    label: &'static str,
    pool: BufferPool,
}

impl std::ops::Deref for Pooled {
    type Target = wgpu::Buffer;
    fn deref(&self) -> &wgpu::Buffer {
        self.buffer.as_ref().expect("a pooled buffer is only taken on drop")
    }
}

impl Drop for Pooled {
    fn drop(&mut self) {
        if let Some(buffer) = self.buffer.take() {
            let mut free = self.pool.0.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
            let list = free.entry(self.label).or_default();
            // The newest first; a size no longer asked for ages out.
            list.insert(0, buffer);
            list.truncate(POOL_PER_LABEL);
        }
    }
}

/// The tiles of a w x h image that a rectangle of its pixels (x0, y0, x1, y1, the end exclusive) touches: (x0, y0, x1,
/// y1) in tiles, the end exclusive, inside the image and never inverted.
fn tiles_over((w, h): (u32, u32), [x0, y0, x1, y1]: [u32; 4]) -> [u32; 4] {
    let (tx, ty) = (w.div_ceil(TILE), h.div_ceil(TILE));
    let (a, b) = ((x0 / TILE).min(tx), (y0 / TILE).min(ty));
    [a, b, x1.div_ceil(TILE).clamp(a, tx), y1.div_ceil(TILE).clamp(b, ty)]
}

/// What the compute peel keeps: its layers, the image's size and where on it the hair can land (render/plan.rs
/// `hair_rect`; None: anywhere).
#[derive(Clone, Copy, Debug)]
pub struct PeelImage {
    /// Layers kept per pixel.
    pub layers: u32,
    /// Width and height, pixels.
    pub size: (u32, u32),
    /// Pixels (x0, y0, x1, y1, the end exclusive).
    pub hair_rect: Option<[u32; 4]>,
}

/// What the compute peel wrote.
pub struct NearestLayers {
    /// k premultiplied RGBA16F layers, nearest first, one after the other (a buffer: on lavapipe storage-texture stores cost more than the shading).
    colors: Pooled,
    /// Each pixel's k kept keys, nearest first, inverted (!(depth bits << 32 | fragment id + 1); id 0: none).
    keys: Pooled,
    /// Pixels per layer.
    pixels: u64,
    /// Pixels per row.
    width: u32,
    /// The pixels whose slots init_nearest set (x0, y0, x1, y1, the end exclusive): every other one kept nothing.
    hair: [u32; 4],
    /// Per layer: nonzero when some pixel has a fragment there.
    occupied: wgpu::Buffer,
    /// Layers asked for.
    pub layers: u32,
    /// Each pixel of the hair's tiles' nearest NDC depth, the hair's or else the scalp's, rows of `depth_pitch` floats
    /// (init_nearest and resolve_nearest write them; no other pixel is written).
    depth_rows: Pooled,
    depth_pitch: u32,
}

impl NearestLayers {
    /// Every pixel's nearest NDC depth, row-major from the top: the rows inside the pixels init_nearest set, `scalp` (the
    /// scalp's depth, read back) elsewhere. No image-sized copy runs in the frame for it (the two took about 5 ms of
    /// a 1920x1080 frame on lavapipe, most of a far shot's resolve).
    pub fn read_depth(&self, gpu: &Gpu, scalp: &[f32]) -> Result<Vec<f32>, GpuError> {
        let width = self.width.max(1) as u64;
        let rows_used = (self.hair[3] as u64).min(self.pixels / width);
        let bytes = gpu.read_buffer(&self.depth_rows, 4 * self.depth_pitch as u64 * rows_used)?;
        let rows: Vec<f32> = bytemuck::pod_collect_to_vec(&bytes);
        Ok(scalp
            .iter()
            .enumerate()
            .map(|(p, &s)| match self.set_at(p as u64) {
                Some((x, y)) => rows.get((y * self.depth_pitch + x) as usize).copied().unwrap_or(s),
                None => s,
            })
            .collect())
    }

    /// Pixel `p`'s (x, y) when init_nearest set it (inside `hair`), else None: what the frame wrote for it is valid.
    fn set_at(&self, p: u64) -> Option<(u32, u32)> {
        let width = self.width.max(1) as u64;
        let (x, y) = ((p % width) as u32, (p / width) as u32);
        let [x0, y0, x1, y1] = self.hair;
        ((x0..x1).contains(&x) && (y0..y1).contains(&y)).then_some((x, y))
    }

    /// Layers that hold at least one fragment (they come first: a pixel fills its slots in order).
    pub fn filled(&self, gpu: &Gpu) -> Result<u32, GpuError> {
        let bytes = gpu.read_buffer(&self.occupied, 4 * self.layers as u64)?;
        Ok(bytemuck::pod_collect_to_vec::<u8, u32>(&bytes)
            .iter()
            .take_while(|&&o| o != 0)
            .count() as u32)
    }

    /// Layer i's premultiplied RGBA, 4 x f32 per pixel, row-major from the top (transparent outside the pixels whose
    /// slots init_nearest set: the buffer is not cleared there).
    pub fn read(&self, gpu: &Gpu, i: u32) -> Result<Vec<f32>, GpuError> {
        let bytes = gpu.read_buffer_at(&self.colors, 8 * self.pixels * i as u64, 8 * self.pixels)?;
        Ok(bytes
            .chunks_exact(8)
            .enumerate()
            .flat_map(|(p, b)| {
                let set = self.set_at(p as u64).is_some();
                (0..4).map(move |c| {
                    if set {
                        half::f16::from_le_bytes([b[2 * c], b[2 * c + 1]]).to_f32()
                    } else {
                        0.0
                    }
                })
            })
            .collect())
    }

    /// Every pixel's kept NDC depths, `layers` per pixel nearest first (None where the pixel kept fewer).
    pub fn read_depths(&self, gpu: &Gpu) -> Result<Vec<Option<f32>>, GpuError> {
        let bytes = gpu.read_buffer(&self.keys, 8 * self.pixels * self.layers as u64)?;
        let k = self.layers.max(1) as usize;
        Ok(bytemuck::pod_collect_to_vec::<u8, u64>(&bytes)
            .into_iter()
            .enumerate()
            .map(|(i, slot)| {
                let key = !slot;
                let set = self.set_at((i / k) as u64).is_some();
                (set && key & 0xFFFF_FFFF != 0).then(|| f32::from_bits((key >> 32) as u32))
            })
            .collect())
    }
}

/// The compute entry points, by what they draw for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
enum Kernel {
    PeelInit,
    PeelExpand,
    PeelSelect,
    PeelTiles,
    PeelResolve,
    LightExpand,
    LightZ0,
    LightOpacity,
}

impl Kernel {
    /// (entry point, RASTER_TARGET).
    fn entry(self) -> (&'static str, u32) {
        match self {
            Kernel::PeelInit => ("init_nearest", 0),
            Kernel::PeelExpand => ("expand_nearest", 0),
            Kernel::PeelSelect => ("raster_segments", 0),
            Kernel::PeelTiles => ("tile_nearest", 0),
            Kernel::PeelResolve => ("resolve_nearest", 0),
            Kernel::LightExpand => ("expand_nearest", 1),
            Kernel::LightZ0 => ("raster_segments", 1),
            Kernel::LightOpacity => ("raster_segments", 2),
        }
    }
}

/// The full-screen copies of the light's buffers into the map textures (fragment entry points).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
enum MapCopy {
    /// `fs_z0`: Z0 into a depth target.
    Z0,
    /// `fs_opacity4`: up to 4 layers into one colour target.
    Opacity4,
    /// `fs_opacity8`: up to 8 layers into two.
    Opacity8,
}

impl MapCopy {
    fn entry(self) -> &'static str {
        match self {
            MapCopy::Z0 => "fs_z0",
            MapCopy::Opacity4 => "fs_opacity4",
            MapCopy::Opacity8 => "fs_opacity8",
        }
    }
}

/// Bytes of one drawn vertex's window corners (`WindowVertex`, layout-tested against the WGSL).
const WINDOW_VERTEX_BYTES: u64 = std::mem::size_of::<WindowVertex>() as u64;

/// Pixels per side of a resolve tile (`TILE` in shaders/compute_raster.wgsl, checked by a test).
pub const TILE: u32 = 8;

/// Per chunk: its bind group, segments and drawn vertices.
/// A chunk's bind group, its segments, its drawn vertices, and (a crowd's placement) its rectangle of tiles on screen:
/// (x0, y0, width, height) in tiles.
type Chunk = (wgpu::BindGroup, u32, u32, Option<[u32; 4]>);

/// The pipelines (resolve per shading variant) and their layouts.
pub struct ComputeRaster {
    device: wgpu::Device,
    module: wgpu::ShaderModule,
    layout: wgpu::BindGroupLayout,
    compute_layout: wgpu::PipelineLayout,
    copy_layout: wgpu::PipelineLayout,
    spares: Spares,
    pipelines: Mutex<HashMap<(Kernel, Shading, u32), wgpu::ComputePipeline>>,
    copies: Mutex<HashMap<(MapCopy, u32), wgpu::RenderPipeline>>,
    compiles: CompileLog,
    pool: BufferPool,
}

impl ComputeRaster {
    /// Build the stage; `None` when the device has no 64-bit atomics (the module would not compile).
    pub fn new(
        gpu: &Gpu,
        frame_layout: &wgpu::BindGroupLayout,
        strand_layout: &wgpu::BindGroupLayout,
        compiles: CompileLog,
    ) -> Option<ComputeRaster> {
        if !gpu.int64_atomics {
            return None;
        }
        // One layout for every entry point: wgpu checks every binding an entry point's code names, before the RASTER_TARGET
        // constant removes the other targets' code, so each pass binds stand-ins (`Spares`) for what it does not use.
        let entry = |binding, ty| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::COMPUTE | wgpu::ShaderStages::FRAGMENT,
            ty,
            count: None,
        };
        let storage = wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Storage { read_only: false },
            has_dynamic_offset: false,
            min_binding_size: None,
        };
        let uniform = wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Uniform,
            has_dynamic_offset: false,
            min_binding_size: None,
        };
        let layout = gpu.device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("comb.compute_raster"),
            entries: &[
                entry(
                    0,
                    wgpu::BindingType::Texture {
                        sample_type: wgpu::TextureSampleType::Depth,
                        view_dimension: wgpu::TextureViewDimension::D2,
                        multisampled: false,
                    },
                ),
                entry(1, storage),
                entry(2, storage),
                entry(3, storage),
                entry(4, storage),
                entry(5, uniform),
                entry(6, storage),
                entry(7, storage),
                entry(8, storage),
                entry(9, storage),
                entry(10, storage),
                entry(11, storage),
                entry(12, storage),
                entry(13, storage),
            ],
        });
        let pipeline_layout = |label, groups: &[Option<&wgpu::BindGroupLayout>]| {
            gpu.device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some(label),
                bind_group_layouts: groups,
                immediate_size: 0,
            })
        };
        let compute_layout = pipeline_layout(
            "comb.compute_raster",
            &[Some(frame_layout), Some(strand_layout), Some(&layout)],
        );
        let copy_layout = pipeline_layout("comb.compute_raster.copy", &[Some(frame_layout), None, Some(&layout)]);
        let spares = Spares::new(gpu);
        let module = shaders::module(&gpu.device, Stage::ComputeRaster);
        Some(ComputeRaster {
            device: gpu.device.clone(),
            module,
            layout,
            compute_layout,
            copy_layout,
            spares,
            pipelines: Mutex::new(HashMap::new()),
            copies: Mutex::new(HashMap::new()),
            compiles,
            pool: BufferPool::default(),
        })
    }

    /// A stage's pipeline for a shading variant (only resolve shades) and the opacity bindings in use (only the light's
    /// opacity pass adds to them), built on first use.
    fn pipeline(&self, kernel: Kernel, shading: Shading, split: u32) -> wgpu::ComputePipeline {
        let shading = if kernel == Kernel::PeelResolve {
            shading
        } else {
            Shading::default()
        };
        let split = if kernel == Kernel::LightOpacity {
            split
        } else {
            OPACITY_BINDINGS
        };
        let (entry, target) = kernel.entry();
        let mut cache = self.pipelines.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
        cache
            .entry((kernel, shading, split))
            .or_insert_with(|| {
                self.compiles.build(|| {
                    let mut constants = shading.constants().to_vec();
                    constants.push(("RASTER_TARGET", target as f64));
                    constants.push(("OPACITY_SPLIT", split as f64));
                    self.device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                        label: Some(entry),
                        layout: Some(&self.compute_layout),
                        module: &self.module,
                        entry_point: Some(entry),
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

    /// A full-screen copy of the light's buffers (`fs_z0` into a depth target, `fs_opacity4` / `fs_opacity8` into 1 or 2
    /// colour targets) reading `split` opacity bindings, built on first use.
    fn copy(&self, copy: MapCopy, split: u32) -> wgpu::RenderPipeline {
        let mut cache = self.copies.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
        cache
            .entry((copy, split))
            .or_insert_with(|| {
                self.compiles.build(|| {
                    let colour = Some(wgpu::ColorTargetState {
                        format: COLOR_FORMAT,
                        blend: None,
                        write_mask: wgpu::ColorWrites::ALL,
                    });
                    let targets = match copy {
                        MapCopy::Opacity4 => vec![colour],
                        MapCopy::Opacity8 => vec![colour.clone(), colour],
                        MapCopy::Z0 => vec![],
                    };
                    let entry = copy.entry();
                    let depth = (copy == MapCopy::Z0).then_some(wgpu::DepthStencilState {
                        format: DEPTH_FORMAT,
                        depth_write_enabled: Some(true),
                        depth_compare: Some(wgpu::CompareFunction::Always),
                        stencil: Default::default(),
                        bias: Default::default(),
                    });
                    self.device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                        label: Some(entry),
                        layout: Some(&self.copy_layout),
                        vertex: wgpu::VertexState {
                            module: &self.module,
                            entry_point: Some("vs_fullscreen"),
                            compilation_options: Default::default(),
                            buffers: &[],
                        },
                        primitive: Default::default(),
                        depth_stencil: depth,
                        multisample: Default::default(),
                        fragment: Some(wgpu::FragmentState {
                            module: &self.module,
                            entry_point: Some(entry),
                            compilation_options: wgpu::PipelineCompilationOptions {
                                constants: &[("OPACITY_SPLIT", split as f64)],
                                ..Default::default()
                            },
                            targets: &targets,
                        }),
                        multiview_mask: None,
                        cache: None,
                    })
                })
            })
            .clone()
    }

    /// Whether `layers` peel layers at w x h fit the device: the slots and the layers are one buffer each of 8 bytes per layer and pixel,
    /// a chunk's window corners another (one `WindowVertex` per drawn vertex), and segment ids are 32-bit.
    pub fn fits(shape: &SceneShape, max_binding: u64, vertex_step: u32, layers: u32, w: u32, h: u32) -> bool {
        Self::corners_fit(shape, max_binding, vertex_step) && 8 * layers as u64 * w as u64 * h as u64 <= max_binding
    }

    /// Opacity layers of size² per binding (4 bytes per layer and texel), and how many bindings `layers` need.
    fn opacity_split(max_binding: u64, layers: u32, size: u32) -> (u32, u32) {
        let per = (max_binding / (4 * size as u64 * size as u64)).min(layers as u64) as u32;
        (per, if per == 0 { u32::MAX } else { layers.div_ceil(per) })
    }

    /// Whether the light's `layers` opacity layers of size² fit the four opacity bindings.
    pub fn light_fits(shape: &SceneShape, max_binding: u64, vertex_step: u32, layers: u32, size: u32) -> bool {
        let z0 = 4 * size as u64 * size as u64;
        Self::corners_fit(shape, max_binding, vertex_step)
            && layers <= MAX_LIGHT_LAYERS
            && z0 <= max_binding
            && Self::opacity_split(max_binding, layers, size).1 <= OPACITY_BINDINGS
    }

    fn corners_fit(shape: &SceneShape, max_binding: u64, vertex_step: u32) -> bool {
        let drawn = drawn_vertices(shape.vertices_per_strand, vertex_step) as u64;
        let segments = drawn.saturating_sub(1) * shape.strands as u64;
        let corners = shape
            .chunk_strands
            .iter()
            .map(|&c| c as u64 * drawn * WINDOW_VERTEX_BYTES)
            .max()
            .unwrap_or(0);
        // Fragment ids are 1 + 2 x segment + triangle in 32 bits.
        !shape.chunk_strands.is_empty() && 2 * segments + 2 < u32::MAX as u64 && corners <= max_binding
    }

    /// One bind group per chunk on `layout`: its params (`base` with each chunk's segment range) and window corners
    /// (bindings 5, 6) after the frame's `shared` entries.
    fn chunks(
        &self,
        gpu: &Gpu,
        strands: &StrandBuffers,
        vertex_step: u32,
        base: PeelParams,
        shared: &[wgpu::BindGroupEntry],
        image: Option<(u32, u32)>,
    ) -> (Vec<Chunk>, Vec<Pooled>) {
        let mut first_segment = 0u32;
        strands
            .chunks
            .iter()
            .map(|chunk| {
                let segments =
                    drawn_vertices(strands.vertices_per_strand, vertex_step.max(chunk.vertex_step)).saturating_sub(1);
                // A placement's own rectangle of the image's tiles (the camera's resolve only).
                let tiles = image.zip(chunk.screen).map(|(size, rect)| {
                    let [a, b, c, d] = tiles_over(size, rect);
                    [a, b, c - a, d - b]
                });
                let params = PeelParams {
                    first_segment,
                    segments,
                    strands: chunk.count,
                    tiles_listed: if tiles.is_some() { 0 } else { base.tiles_listed },
                    tile_origin: tiles.map_or(0, |[a, b, _, _]| a.min(0xFFFF) | b.min(0xFFFF) << 16),
                    ..base
                };
                first_segment += chunk.count * segments;
                let size = (chunk.count as u64 * (segments as u64 + 1) * WINDOW_VERTEX_BYTES).max(WINDOW_VERTEX_BYTES);
                let corners = self.pool.take(
                    &gpu.device,
                    "comb.compute_raster.window_vertices",
                    size,
                    wgpu::BufferUsages::STORAGE,
                );
                let uniforms = gpu.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some("comb.compute_raster.params"),
                    contents: bytemuck::bytes_of(&params),
                    usage: wgpu::BufferUsages::UNIFORM,
                });
                let mut entries = shared.to_vec();
                entries.push(wgpu::BindGroupEntry {
                    binding: 5,
                    resource: uniforms.as_entire_binding(),
                });
                entries.push(wgpu::BindGroupEntry {
                    binding: 6,
                    resource: corners.as_entire_binding(),
                });
                let bind = gpu.device.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("comb.compute_raster"),
                    layout: &self.layout,
                    entries: &entries,
                });
                (
                    (bind, chunk.count * segments, chunk.count * (segments + 1), tiles),
                    corners,
                )
            })
            .unzip()
    }

    /// Allocate the peel's outputs and the per-chunk bind groups for one frame.
    pub fn prepare(
        &self,
        gpu: &Gpu,
        strands: &StrandBuffers,
        frame: &FrameBind,
        scalp_depth: &Target,
        PeelImage {
            layers,
            size: (w, h),
            hair_rect,
        }: PeelImage,
    ) -> Prepared {
        let pixels = w as u64 * h as u64;
        // The tiles any hair can land in (the whole image when the plan does not know).
        let hair_tiles = tiles_over((w, h), hair_rect.unwrap_or([0, 0, w, h]));
        let usage = wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST;
        let buffer = |label, size| {
            gpu.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size,
                usage,
                mapped_at_creation: false,
            })
        };
        // init_nearest sets the slots and layers of the hair's tiles; nothing else reads them.
        let slots = self.pool.take(
            &gpu.device,
            "comb.compute_raster.slots",
            8 * layers as u64 * pixels,
            usage,
        );
        let colors = self.pool.take(
            &gpu.device,
            "comb.compute_raster.layers",
            8 * layers as u64 * pixels,
            usage,
        );
        let occupied = buffer("comb.compute_raster.occupied", 4 * layers as u64);
        // init_nearest writes the scalp's depth of every pixel of the hair's tiles, resolve the hair's where it has some;
        // read back under the scalp's depth elsewhere (NearestLayers::read_depth).
        let depth_pitch = w.next_multiple_of(64);
        let depth_rows = self.pool.take(
            &gpu.device,
            "comb.compute_raster.depth",
            4 * depth_pitch as u64 * h as u64,
            wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
        );
        // Resolve runs only on the tiles that hold hair, by an indirect dispatch whose x is the tile count (at most 65,535).
        let tiles = (w.div_ceil(TILE), h.div_ceil(TILE));
        let listed = tiles.0 as u64 * tiles.1 as u64 <= gpu.limits.max_compute_workgroups_per_dimension as u64;
        let tile_list = buffer(
            "comb.compute_raster.tile_list",
            4 * (tiles.0 as u64 * tiles.1 as u64).max(1),
        );
        let tile_count = gpu.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("comb.compute_raster.tile_count"),
            contents: bytemuck::cast_slice(&[0u32, 1, 1]),
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
        });
        let tile_args = gpu.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("comb.compute_raster.tile_args"),
            size: 12,
            usage: wgpu::BufferUsages::INDIRECT | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let shared = [
            wgpu::BindGroupEntry {
                binding: 0,
                resource: wgpu::BindingResource::TextureView(&scalp_depth.view),
            },
            wgpu::BindGroupEntry {
                binding: 1,
                resource: slots.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 2,
                resource: colors.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 3,
                resource: depth_rows.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 4,
                resource: occupied.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 7,
                resource: self.spares.buffer.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 8,
                resource: self.spares.buffer.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 9,
                resource: self.spares.buffer.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 10,
                resource: self.spares.buffer.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 11,
                resource: self.spares.buffer.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 12,
                resource: tile_list.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 13,
                resource: tile_count.as_entire_binding(),
            },
        ];
        let base = PeelParams {
            layers,
            layers_per_binding: 1,
            tiles_listed: listed as u32,
            depth_pitch,
            hair_tiles,
            ..Default::default()
        };
        let (chunks, corners) = self.chunks(gpu, strands, frame.vertex_step, base, &shared, Some((w, h)));
        Prepared {
            tiles: listed.then_some((tile_count, tile_args)),
            chunks,
            _buffers: corners,
            out: NearestLayers {
                colors,
                keys: slots,
                pixels,
                width: w,
                hair: hair_tiles.map(|t| t * TILE),
                occupied,
                layers,
                depth_rows,
                depth_pitch,
            },
            size: (w, h),
            hair_tiles,
        }
    }

    /// `peel.expand`: both window corners of every drawn vertex, chunk by chunk.
    pub fn encode_expand(
        &self,
        enc: &mut wgpu::CommandEncoder,
        frame: &FrameBind,
        strand_binds: &[wgpu::BindGroup],
        p: &Prepared,
    ) {
        self.dispatch(
            enc,
            (Kernel::PeelExpand, OPACITY_BINDINGS),
            frame,
            strand_binds,
            &p.chunks,
            |&(_, _, drawn, _)| workgroup_grid(drawn),
        );
    }

    /// `peel.select`: clear the slots, then every chunk's segments offered to their pixels.
    pub fn encode_select(
        &self,
        enc: &mut wgpu::CommandEncoder,
        frame: &FrameBind,
        strand_binds: &[wgpu::BindGroup],
        p: &Prepared,
    ) {
        // Inside the hair's tiles, slots start as each pixel's scalp sentinel, layers transparent and the nearest depth
        // the scalp's (init_nearest; resolve writes the hair's); outside them nothing is written or read in the frame.
        enc.clear_buffer(&p.out.occupied, 0, None);
        let [x0, y0, x1, y1] = p.hair_tiles;
        self.dispatch(
            enc,
            (Kernel::PeelInit, OPACITY_BINDINGS),
            frame,
            strand_binds,
            &p.chunks[..1],
            |_| (x1 - x0, y1 - y0),
        );
        self.dispatch(
            enc,
            (Kernel::PeelSelect, OPACITY_BINDINGS),
            frame,
            strand_binds,
            &p.chunks,
            |&(_, segments, _, _)| workgroup_grid(segments),
        );
    }

    /// `peel.resolve`: the tiles that hold hair listed, then each of their
    /// pixels' kept fragments shaded into their layers and the hair's nearest depth into the depth rows, chunk by chunk.
    pub fn encode_resolve(
        &self,
        enc: &mut wgpu::CommandEncoder,
        frame: &FrameBind,
        strand_binds: &[wgpu::BindGroup],
        p: &Prepared,
    ) {
        let (w, h) = p.size;
        let grid = (w.div_ceil(TILE), h.div_ceil(TILE));
        let [x0, y0, x1, y1] = p.hair_tiles;
        self.dispatch(
            enc,
            (Kernel::PeelTiles, OPACITY_BINDINGS),
            frame,
            strand_binds,
            &p.chunks[..1],
            |_| (x1 - x0, y1 - y0),
        );
        match &p.tiles {
            None => self.dispatch(
                enc,
                (Kernel::PeelResolve, OPACITY_BINDINGS),
                frame,
                strand_binds,
                &p.chunks,
                |c| c.3.map_or(grid, |[_, _, w, h]| (w, h)),
            ),
            Some((count, args)) => {
                enc.copy_buffer_to_buffer(count, 0, args, 0, 12);
                let pipeline = self.pipeline(Kernel::PeelResolve, frame.shading, OPACITY_BINDINGS);
                let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                    label: Some("comb.compute_raster.resolve"),
                    timestamp_writes: None,
                });
                pass.set_pipeline(&pipeline);
                pass.set_bind_group(0, &frame.bind, &[]);
                for (strands, chunk) in strand_binds.iter().zip(&p.chunks) {
                    pass.set_bind_group(1, strands, &[]);
                    pass.set_bind_group(2, &chunk.0, &[]);
                    match chunk.3 {
                        // A placement's own tiles: resolve visits only its rectangle (its params say so).
                        Some([_, _, w, h]) => pass.dispatch_workgroups(w, h, 1),
                        None => pass.dispatch_workgroups_indirect(args, 0),
                    }
                }
            }
        }
    }

    /// Allocate the light's buffers (Z0 and `layers` opacity layers of size²) and bind groups for one frame.
    pub fn prepare_light(
        &self,
        gpu: &Gpu,
        strands: &StrandBuffers,
        light: &FrameBind,
        layers: u32,
        size: u32,
    ) -> LightPrepared {
        let texels = size as u64 * size as u64;
        // shadow.expand clears both before the light's passes add to them.
        let buffer = |label, size| {
            self.pool.take(
                &gpu.device,
                label,
                size,
                wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
            )
        };
        let z0 = buffer("comb.compute_raster.light_z0", 4 * texels);
        let (per, count) = Self::opacity_split(gpu.max_binding_bytes(), layers, size);
        let opacity: Vec<Pooled> = (0..count)
            .map(|i| {
                buffer(
                    "comb.compute_raster.light_opacity",
                    4 * per.min(layers - i * per) as u64 * texels,
                )
            })
            .collect();
        let sp = &self.spares;
        let mut shared = vec![
            wgpu::BindGroupEntry {
                binding: 0,
                resource: wgpu::BindingResource::TextureView(&sp.depth.view),
            },
            wgpu::BindGroupEntry {
                binding: 1,
                resource: sp.buffer.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 2,
                resource: sp.buffer.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 3,
                resource: sp.buffer.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 4,
                resource: sp.buffer.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 7,
                resource: z0.as_entire_binding(),
            },
        ];
        for i in 0..OPACITY_BINDINGS {
            shared.push(wgpu::BindGroupEntry {
                binding: 8 + i,
                resource: opacity.get(i as usize).map_or(&sp.buffer, |b| b).as_entire_binding(),
            });
        }
        shared.push(wgpu::BindGroupEntry {
            binding: 12,
            resource: sp.buffer.as_entire_binding(),
        });
        shared.push(wgpu::BindGroupEntry {
            binding: 13,
            resource: sp.buffer.as_entire_binding(),
        });
        let base = PeelParams {
            layers,
            layers_per_binding: per,
            ..Default::default()
        };
        let (chunks, corners) = self.chunks(gpu, strands, light.vertex_step, base, &shared, None);
        LightPrepared {
            chunks,
            _corners: corners,
            z0,
            opacity,
            layers,
            split: count,
        }
    }

    /// `shadow.expand`: both window corners of every vertex the light draws, in the map's window.
    pub fn encode_light_expand(
        &self,
        enc: &mut wgpu::CommandEncoder,
        light: &FrameBind,
        strand_binds: &[wgpu::BindGroup],
        p: &LightPrepared,
    ) {
        enc.clear_buffer(&p.z0, 0, None);
        for b in &p.opacity {
            enc.clear_buffer(b, 0, None);
        }
        self.dispatch(
            enc,
            (Kernel::LightExpand, OPACITY_BINDINGS),
            light,
            strand_binds,
            &p.chunks,
            |&(_, _, drawn, _)| workgroup_grid(drawn),
        );
    }

    /// `shadow.z0`: each texel's nearest hair depth, copied into the Z0 depth target.
    pub fn encode_light_z0(
        &self,
        enc: &mut wgpu::CommandEncoder,
        light: &FrameBind,
        strand_binds: &[wgpu::BindGroup],
        p: &LightPrepared,
        z0: &Target,
    ) {
        self.dispatch(
            enc,
            (Kernel::LightZ0, OPACITY_BINDINGS),
            light,
            strand_binds,
            &p.chunks,
            |&(_, segments, _, _)| workgroup_grid(segments),
        );
        let mut pass = pipeline::render_pass(
            enc,
            "comb.compute_raster.z0_copy",
            &[],
            Some((&z0.view, pipeline::CLEAR_DEPTH)),
            None,
        );
        self.draw_copy(&mut pass, MapCopy::Z0, light, p);
    }

    /// `shadow.opacity.0`: every layer's opacity, copied into the opacity map's layer views (layers 0-3, 4-7).
    pub fn encode_light_opacity(
        &self,
        enc: &mut wgpu::CommandEncoder,
        light: &FrameBind,
        strand_binds: &[wgpu::BindGroup],
        p: &LightPrepared,
        views: [&wgpu::TextureView; 2],
    ) {
        self.dispatch(
            enc,
            (Kernel::LightOpacity, p.split),
            light,
            strand_binds,
            &p.chunks,
            |&(_, segments, _, _)| workgroup_grid(segments),
        );
        let targets = if p.layers <= 4 { 1 } else { 2 };
        let attachments: Vec<_> = views[..targets]
            .iter()
            .map(|view| pipeline::color(view, pipeline::CLEAR))
            .collect();
        let mut pass = pipeline::render_pass(enc, "comb.compute_raster.opacity_copy", &attachments, None, None);
        self.draw_copy(
            &mut pass,
            if targets == 1 {
                MapCopy::Opacity4
            } else {
                MapCopy::Opacity8
            },
            light,
            p,
        );
    }

    fn draw_copy(&self, pass: &mut wgpu::RenderPass, copy: MapCopy, light: &FrameBind, p: &LightPrepared) {
        let Some((bind, _, _, _)) = p.chunks.first() else {
            return;
        };
        pass.set_pipeline(&self.copy(copy, p.split));
        pass.set_bind_group(0, &light.bind, &[]);
        pass.set_bind_group(2, bind, &[]);
        pass.draw(0..3, 0..1);
    }

    /// One compute pass of `stage`: a dispatch per chunk of the size `grid` gives.
    fn dispatch(
        &self,
        enc: &mut wgpu::CommandEncoder,
        (kernel, split): (Kernel, u32),
        frame: &FrameBind,
        strand_binds: &[wgpu::BindGroup],
        chunks: &[Chunk],
        grid: impl Fn(&Chunk) -> (u32, u32),
    ) {
        let pipeline = self.pipeline(kernel, frame.shading, split);
        let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("comb.compute_raster"),
            timestamp_writes: None,
        });
        pass.set_pipeline(&pipeline);
        pass.set_bind_group(0, &frame.bind, &[]);
        for (strands, chunk) in strand_binds.iter().zip(chunks) {
            pass.set_bind_group(1, strands, &[]);
            pass.set_bind_group(2, &chunk.0, &[]);
            let (x, y) = grid(chunk);
            pass.dispatch_workgroups(x, y, 1);
        }
    }
}

/// Stand-ins for the bindings a pass does not use (see `ComputeRaster::new`).
struct Spares {
    buffer: wgpu::Buffer,
    depth: Target,
}

impl Spares {
    fn new(gpu: &Gpu) -> Spares {
        let buffer = gpu.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("comb.compute_raster.spare"),
            size: 256,
            usage: wgpu::BufferUsages::STORAGE,
            mapped_at_creation: false,
        });
        let texture = |format, usage| {
            let texture = gpu.device.create_texture(&wgpu::TextureDescriptor {
                label: Some("comb.compute_raster.spare"),
                size: wgpu::Extent3d {
                    width: 1,
                    height: 1,
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage,
                view_formats: &[],
            });
            Target::new(texture)
        };
        Spares {
            buffer,
            depth: texture(DEPTH_FORMAT, wgpu::TextureUsages::TEXTURE_BINDING),
        }
    }
}

impl Prepared {
    /// The layers, with the hair's nearest depth (the frame's passes that used the rest were submitted).
    pub fn into_output(self) -> NearestLayers {
        self.out
    }
}

/// One frame's peel buffers and bind groups.
pub struct Prepared {
    /// The listed tiles' count ([x, 1, 1], written by tile_nearest) and the indirect dispatch arguments it is copied to; None
    /// when the image has more tiles than one dispatch dimension allows (resolve then runs on every tile).
    tiles: Option<(wgpu::Buffer, wgpu::Buffer)>,
    chunks: Vec<Chunk>,
    /// The slots and each chunk's window corners, held until the frame's passes are submitted.
    _buffers: Vec<Pooled>,
    /// The layers.
    pub out: NearestLayers,
    size: (u32, u32),
    /// The tiles any hair can land in (PeelParams::hair_tiles): tile_nearest visits only these.
    hair_tiles: [u32; 4],
}

/// One frame's light buffers and bind groups.
pub struct LightPrepared {
    chunks: Vec<Chunk>,
    /// Each chunk's window corners.
    _corners: Vec<Pooled>,
    z0: Pooled,
    opacity: Vec<Pooled>,
    layers: u32,
    /// Opacity bindings in use (the shader's OPACITY_SPLIT).
    split: u32,
}
