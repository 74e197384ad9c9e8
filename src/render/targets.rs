//! Render targets: image size in, colour (RGBA16F) and depth (D32F) textures out (fresh, or kept from an earlier frame by a `TexturePool`), and their read-back (also of R32F) to f32 pixels.

use super::context::{Gpu, GpuError};
use std::sync::{Arc, Mutex};

/// Colour format of every hair and scalp target (blendable and filterable everywhere).
pub const COLOR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;
/// Depth format.
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// A texture and its default view; one taken from a `TexturePool` goes back to it when dropped.
pub struct Target {
    /// The texture.
    pub texture: wgpu::Texture,
    /// Its view.
    pub view: wgpu::TextureView,
    home: Option<(TexturePool, String)>,
}

impl Target {
    /// A texture of no pool, with its default view.
    pub fn new(texture: wgpu::Texture) -> Target {
        Target {
            view: texture.create_view(&Default::default()),
            texture,
            home: None,
        }
    }
}

impl Drop for Target {
    fn drop(&mut self) {
        if let Some((pool, label)) = self.home.take() {
            pool.put(label, self.texture.clone());
        }
    }
}

/// The usage of every colour and depth target.
const TARGET_USAGE: wgpu::TextureUsages = wgpu::TextureUsages::RENDER_ATTACHMENT
    .union(wgpu::TextureUsages::COPY_SRC)
    .union(wgpu::TextureUsages::COPY_DST)
    .union(wgpu::TextureUsages::TEXTURE_BINDING);

/// A colour or depth target's descriptor.
fn target_desc(label: &str, format: wgpu::TextureFormat, width: u32, height: u32) -> wgpu::TextureDescriptor<'_> {
    wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage: TARGET_USAGE,
        view_formats: &[],
    }
}

/// Create a colour or depth target (not pooled: for what lives as long as the renderer).
pub fn target(gpu: &Gpu, label: &str, format: wgpu::TextureFormat, width: u32, height: u32) -> Target {
    Target::new(gpu.device.create_texture(&target_desc(label, format, width, height)))
}

/// Textures kept for the next frame that asks for the same label, size, format and usage (the scalp's colour and depth,
/// peel layers, the light's maps): lavapipe backs a fresh texture with fresh pages, and a frame's targets (up to 400 MB
/// with 4096² maps) would fault them in again every frame. A texture goes back when its `Target` drops, after every
/// command that uses it was submitted; the queue runs commands in order, and every pass clears or wholly writes a pooled
/// target before it reads it (wgpu zero-fills only fresh textures).
#[derive(Clone, Default)]
pub struct TexturePool(Arc<Mutex<Vec<(String, wgpu::Texture)>>>);

/// Free textures kept, newest first (a frame of 3 raster peel layers holds about 10 at once; a size no longer asked for ages out).
const POOL_TEXTURES: usize = 24;

impl TexturePool {
    /// A texture like `desc` (its default view), kept from an earlier frame when one matches.
    pub fn texture(&self, device: &wgpu::Device, desc: &wgpu::TextureDescriptor) -> Target {
        let label = desc.label.unwrap_or_default();
        let mut free = self.0.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
        let same = |(l, t): &(String, wgpu::Texture)| {
            l == label
                && t.size() == desc.size
                && t.format() == desc.format
                && t.usage() == desc.usage
                && t.dimension() == desc.dimension
                && t.mip_level_count() == desc.mip_level_count
                && t.sample_count() == desc.sample_count
        };
        let texture = match free.iter().position(same) {
            Some(i) => free.remove(i).1,
            None => device.create_texture(desc),
        };
        Target {
            view: texture.create_view(&Default::default()),
            texture,
            home: Some((self.clone(), label.to_string())),
        }
    }

    /// A colour or depth target, kept from an earlier frame when one matches.
    pub fn target(&self, gpu: &Gpu, label: &str, format: wgpu::TextureFormat, width: u32, height: u32) -> Target {
        self.texture(&gpu.device, &target_desc(label, format, width, height))
    }

    fn put(&self, label: String, texture: wgpu::Texture) {
        let mut free = self.0.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
        free.insert(0, (label, texture));
        free.truncate(POOL_TEXTURES);
    }
}

/// Read a colour (RGBA16F -> 4 x f32 per pixel) or depth (D32F -> 1 x f32) target.
pub fn read(gpu: &Gpu, t: &Target) -> Result<Vec<f32>, GpuError> {
    read_layer(gpu, &t.texture, 0)
}

/// Read one array layer of a colour or depth texture.
pub fn read_layer(gpu: &Gpu, texture: &wgpu::Texture, array_layer: u32) -> Result<Vec<f32>, GpuError> {
    let size = wgpu::Extent3d {
        depth_or_array_layers: 1,
        ..texture.size()
    };
    let (w, h) = (size.width, size.height);
    let format = texture.format();
    // Depth and R32Float (the compute peel's depth) are one f32 per pixel; colour is RGBA16F.
    let single = format == DEPTH_FORMAT || format == wgpu::TextureFormat::R32Float;
    let texel = format
        .block_copy_size(
            Some(wgpu::TextureAspect::All)
                .filter(|_| format != DEPTH_FORMAT)
                .or(Some(wgpu::TextureAspect::DepthOnly)),
        )
        .unwrap_or(4);
    let unpadded = w * texel;
    let padded = unpadded.div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
    let bytes = padded as u64 * h as u64;
    let staging = gpu.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("comb.targets.readback"),
        size: bytes,
        usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
        mapped_at_creation: false,
    });
    let mut encoder = gpu.device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
        label: Some("comb.targets.readback"),
    });
    encoder.copy_texture_to_buffer(
        wgpu::TexelCopyTextureInfo {
            texture,
            mip_level: 0,
            origin: wgpu::Origin3d {
                x: 0,
                y: 0,
                z: array_layer,
            },
            aspect: if format == DEPTH_FORMAT {
                wgpu::TextureAspect::DepthOnly
            } else {
                wgpu::TextureAspect::All
            },
        },
        wgpu::TexelCopyBufferInfo {
            buffer: &staging,
            layout: wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(padded),
                rows_per_image: Some(h),
            },
        },
        size,
    );
    gpu.queue.submit([encoder.finish()]);
    let raw = gpu.map_read(&staging, bytes)?;
    let mut out = Vec::with_capacity((w * h * if single { 1 } else { 4 }) as usize);
    for row in raw.chunks_exact(padded as usize) {
        let row = &row[..unpadded as usize];
        if single {
            out.extend(
                row.chunks_exact(4)
                    .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]])),
            );
        } else {
            out.extend(
                row.chunks_exact(2)
                    .map(|b| half::f16::from_le_bytes([b[0], b[1]]).to_f32()),
            );
        }
    }
    Ok(out)
}
