//! Render targets: image size in, colour (RGBA16F) and depth (D32F) textures out, and their read-back (also of R32F) to f32 pixels.

use super::context::{Gpu, GpuError};

/// Colour format of every hair and scalp target (blendable and filterable everywhere).
pub const COLOR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;
/// Depth format.
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// A texture and its default view.
pub struct Target {
    /// The texture.
    pub texture: wgpu::Texture,
    /// Its view.
    pub view: wgpu::TextureView,
}

/// Create a colour or depth target.
pub fn target(gpu: &Gpu, label: &str, format: wgpu::TextureFormat, width: u32, height: u32) -> Target {
    let texture = gpu.device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d { width, height, depth_or_array_layers: 1 },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC | wgpu::TextureUsages::COPY_DST | wgpu::TextureUsages::TEXTURE_BINDING,
        view_formats: &[],
    });
    let view = texture.create_view(&Default::default());
    Target { texture, view }
}

/// Read a colour (RGBA16F -> 4 x f32 per pixel) or depth (D32F -> 1 x f32) target.
pub fn read(gpu: &Gpu, t: &Target) -> Result<Vec<f32>, GpuError> {
    read_layer(gpu, &t.texture, 0)
}

/// Read one array layer of a colour or depth texture.
pub fn read_layer(gpu: &Gpu, texture: &wgpu::Texture, array_layer: u32) -> Result<Vec<f32>, GpuError> {
    let size = wgpu::Extent3d { depth_or_array_layers: 1, ..texture.size() };
    let (w, h) = (size.width, size.height);
    let format = texture.format();
    // Depth and R32Float (the compute peel's depth) are one f32 per pixel; colour is RGBA16F.
    let single = format == DEPTH_FORMAT || format == wgpu::TextureFormat::R32Float;
    let texel = format.block_copy_size(Some(wgpu::TextureAspect::All).filter(|_| format != DEPTH_FORMAT).or(Some(wgpu::TextureAspect::DepthOnly))).unwrap_or(4);
    let unpadded = w * texel;
    let padded = unpadded.div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
    let bytes = padded as u64 * h as u64;
    let staging = gpu.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("comb.targets.readback"),
        size: bytes,
        usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
        mapped_at_creation: false,
    });
    let mut encoder = gpu.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("comb.targets.readback") });
    encoder.copy_texture_to_buffer(
        wgpu::TexelCopyTextureInfo {
            texture,
            mip_level: 0,
            origin: wgpu::Origin3d { x: 0, y: 0, z: array_layer },
            aspect: if format == DEPTH_FORMAT { wgpu::TextureAspect::DepthOnly } else { wgpu::TextureAspect::All },
        },
        wgpu::TexelCopyBufferInfo { buffer: &staging, layout: wgpu::TexelCopyBufferLayout { offset: 0, bytes_per_row: Some(padded), rows_per_image: Some(h) } },
        size,
    );
    gpu.queue.submit([encoder.finish()]);
    let raw = gpu.map_read(&staging, bytes)?;
    let mut out = Vec::with_capacity((w * h * if single { 1 } else { 4 }) as usize);
    for row in raw.chunks_exact(padded as usize) {
        let row = &row[..unpadded as usize];
        if single {
            out.extend(row.chunks_exact(4).map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]])));
        } else {
            out.extend(row.chunks_exact(2).map(|b| half::f16::from_le_bytes([b[0], b[1]]).to_f32()));
        }
    }
    Ok(out)
}
