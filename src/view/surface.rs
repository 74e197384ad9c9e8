//! The window's GPU side: a winit window (+ `--adapter` / COMB_ADAPTER, WGPU_BACKEND) in, one wgpu device shared by the renderer and egui, the configured swapchain and screenshots of it out.
//!
//! `render::Gpu` opens its device without a surface; a window needs the adapter to be
//! compatible with its surface, from the same instance. This builds the same `Gpu`
//! (same adapter choice, features and limits as `render::context`) from an instance
//! that made the window's surface, so the hair renderer and egui share one device and the
//! rendered image never leaves the GPU for another device.

use crate::render::{Gpu, GpuError};
use std::sync::Arc;
use winit::window::Window;

/// The swapchain and what it supports.
pub struct Surface {
    /// The window's surface.
    pub surface: wgpu::Surface<'static>,
    /// Its configuration (format, size, present mode).
    pub config: wgpu::SurfaceConfiguration,
    /// Whether swapchain images can be copied out (screenshots read the swapchain itself then).
    pub copy_src: bool,
}

/// Open the instance, the window's surface, a compatible adapter and its device.
pub fn open(
    window: Arc<Window>,
    display: winit::event_loop::OwnedDisplayHandle,
    adapter: Option<&str>,
) -> Result<(Gpu, Surface), GpuError> {
    pollster::block_on(open_async(window, display, adapter))
}

async fn open_async(
    window: Arc<Window>,
    display: winit::event_loop::OwnedDisplayHandle,
    adapter: Option<&str>,
) -> Result<(Gpu, Surface), GpuError> {
    let instance = wgpu::Instance::new(crate::render::context::instance_descriptor(
        wgpu::InstanceDescriptor::new_with_display_handle_from_env(Box::new(display)),
    ));
    let size = window.inner_size();
    let surface = instance.create_surface(window).map_err(|e| GpuError::Device {
        adapter: "the window".into(),
        message: format!("cannot create a surface: {e}"),
    })?;
    let chosen = crate::render::context::choose_adapter(&instance, adapter, Some(&surface)).await?;
    let gpu = Gpu::open(&chosen, "comb.view.device").await?;
    let (device, info) = (&gpu.device, &gpu.info);
    // The hair passes run inside error scopes; anything else (egui, the swapchain) is logged, not a crash.
    device.on_uncaptured_error(Arc::new(|e| eprintln!("GPU error (viewer): {e}")));
    let caps = surface.get_capabilities(&chosen);
    // egui blends in gamma space: it wants a non-sRGB swapchain format.
    let format = egui_wgpu::preferred_framebuffer_format(&caps.formats).map_err(|e| GpuError::Device {
        adapter: info.name.clone(),
        message: format!("the window surface offers no format: {e}"),
    })?;
    let copy_src = caps.usages.contains(wgpu::TextureUsages::COPY_SRC);
    let usage = if copy_src {
        wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC
    } else {
        wgpu::TextureUsages::RENDER_ATTACHMENT
    };
    let config = wgpu::SurfaceConfiguration {
        usage,
        format,
        width: size.width.max(1),
        height: size.height.max(1),
        // Frames on a software rasteriser take far longer than a refresh: do not wait for a (virtual) vblank.
        present_mode: wgpu::PresentMode::AutoNoVsync,
        desired_maximum_frame_latency: 2,
        alpha_mode: caps
            .alpha_modes
            .first()
            .copied()
            .unwrap_or(wgpu::CompositeAlphaMode::Auto),
        view_formats: vec![],
        color_space: Default::default(),
    };
    surface.configure(device, &config);
    Ok((
        gpu,
        Surface {
            surface,
            config,
            copy_src,
        },
    ))
}

impl Surface {
    /// Follow a window resize.
    pub fn resize(&mut self, device: &wgpu::Device, width: u32, height: u32) {
        if width > 0 && height > 0 && (width, height) != (self.config.width, self.config.height) {
            self.config.width = width;
            self.config.height = height;
            self.surface.configure(device, &self.config);
        }
    }

    /// Reconfigure after the swapchain went out of date.
    pub fn reconfigure(&self, device: &wgpu::Device) {
        self.surface.configure(device, &self.config);
    }
}

/// Copy a texture of an 8-bit RGBA or BGRA format to tightly packed RGBA8 rows (blocking).
pub fn read_rgba8(gpu: &Gpu, texture: &wgpu::Texture) -> Result<(u32, u32, Vec<u8>), GpuError> {
    let (w, h) = (texture.width(), texture.height());
    let row = w * 4;
    let padded = row.div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
    let size = padded as u64 * h as u64;
    let staging = gpu.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("comb.view.screenshot"),
        size,
        usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
        mapped_at_creation: false,
    });
    let mut encoder = gpu.device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
        label: Some("comb.view.screenshot"),
    });
    encoder.copy_texture_to_buffer(
        texture.as_image_copy(),
        wgpu::TexelCopyBufferInfo {
            buffer: &staging,
            layout: wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(padded),
                rows_per_image: Some(h),
            },
        },
        wgpu::Extent3d {
            width: w,
            height: h,
            depth_or_array_layers: 1,
        },
    );
    gpu.queue.submit([encoder.finish()]);
    let bytes = gpu.map_read(&staging, size)?;
    let bgra = matches!(
        texture.format(),
        wgpu::TextureFormat::Bgra8Unorm | wgpu::TextureFormat::Bgra8UnormSrgb
    );
    let mut out = Vec::with_capacity((row * h) as usize);
    for y in 0..h as usize {
        let line = &bytes[y * padded as usize..y * padded as usize + row as usize];
        for px in line.chunks_exact(4) {
            if bgra {
                out.extend_from_slice(&[px[2], px[1], px[0], 255]);
            } else {
                out.extend_from_slice(&[px[0], px[1], px[2], 255]);
            }
        }
    }
    Ok((w, h, out))
}
