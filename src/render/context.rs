//! The headless GPU context: environment (WGPU_BACKEND, --adapter / COMB_ADAPTER) in, a wgpu device and queue with the adapter's own limits out.
//!
//! Gotcha measured on GPU-less Linux: with no Vulkan driver wgpu silently falls back
//! to GL llvmpipe, which lacks float32 blending and filtering and cannot `textureLoad`
//! a depth texture. Install Mesa lavapipe (`tools/setup.sh`, apt `mesa-vulkan-drivers`)
//! and set `WGPU_BACKEND=vulkan`; tests assert the backend.

/// Errors creating or using the GPU.
#[derive(Debug, thiserror::Error)]
pub enum GpuError {
    /// No adapter matched.
    #[error("no usable GPU adapter{wanted}: {hint}")]
    NoAdapter {
        /// " matching `name`" or "".
        wanted: String,
        /// What to do about it.
        hint: String,
    },
    /// The device could not be created.
    #[error("cannot create a device on {adapter}: {message}")]
    Device {
        /// The adapter.
        adapter: String,
        /// wgpu's message.
        message: String,
    },
    /// A validation or out-of-memory error raised while building or running a pass.
    #[error("GPU error in {stage}: {message}")]
    Stage {
        /// The pass.
        stage: &'static str,
        /// wgpu's message.
        message: String,
    },
    /// A buffer could not be read back.
    #[error("GPU readback failed: {0}")]
    Readback(String),
}

/// Install hint shown when no adapter is found.
pub const NO_ADAPTER_HINT: &str = "on a machine without a GPU install Mesa lavapipe (software Vulkan): run `bash tools/setup.sh` or `apt-get install mesa-vulkan-drivers`, then set WGPU_BACKEND=vulkan";

/// `desc` with the primary backends unless WGPU_BACKEND names one (no silent fallback to GL).
pub fn instance_descriptor(mut desc: wgpu::InstanceDescriptor) -> wgpu::InstanceDescriptor {
    if std::env::var_os("WGPU_BACKEND").is_none() {
        desc.backends = wgpu::Backends::PRIMARY;
    }
    desc
}

/// The adapter `wanted` (or env COMB_ADAPTER) names (first whose name contains it, case-insensitive), else the
/// high-performance default; with a `surface`, only adapters that can present to it.
pub async fn choose_adapter(
    instance: &wgpu::Instance,
    wanted: Option<&str>,
    surface: Option<&wgpu::Surface<'_>>,
) -> Result<wgpu::Adapter, GpuError> {
    let wanted = wanted
        .map(str::to_string)
        .or_else(|| std::env::var("COMB_ADAPTER").ok())
        .filter(|s| !s.is_empty());
    let compatible = |a: &wgpu::Adapter| surface.is_none_or(|s| a.is_surface_supported(s));
    let chosen = match &wanted {
        Some(name) => {
            let needle = name.to_lowercase();
            instance
                .enumerate_adapters(wgpu::Backends::all())
                .await
                .into_iter()
                .find(|a| a.get_info().name.to_lowercase().contains(&needle) && compatible(a))
        }
        None => instance
            .request_adapter(&wgpu::RequestAdapterOptions {
                power_preference: wgpu::PowerPreference::HighPerformance,
                force_fallback_adapter: false,
                compatible_surface: surface,
                apply_limit_buckets: false,
            })
            .await
            .ok(),
    };
    chosen.ok_or_else(|| GpuError::NoAdapter {
        wanted: format!(
            "{}{}",
            wanted.map(|n| format!(" matching `{n}`")).unwrap_or_default(),
            if surface.is_some() {
                " that can present to this window"
            } else {
                ""
            }
        ),
        hint: NO_ADAPTER_HINT.into(),
    })
}

/// A device, its queue and what it is.
pub struct Gpu {
    /// The device.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
    /// Adapter name, backend, driver.
    pub info: wgpu::AdapterInfo,
    /// The limits granted (the adapter's own).
    pub limits: wgpu::Limits,
    /// Whether render-pass timestamp queries are available.
    pub timestamps: bool,
    /// Whether shaders may use 64-bit integers and every 64-bit buffer atomic (the compute peel, render/compute_raster.rs).
    pub int64_atomics: bool,
    /// How many times the CPU has waited for the GPU (a frame's timeline restarts a pass's clock after a wait).
    pub waits: std::sync::atomic::AtomicU64,
}

impl Gpu {
    /// Open a device. `adapter` (or env `COMB_ADAPTER`) picks the first adapter whose name contains it (case-insensitive).
    pub fn new(adapter: Option<&str>) -> Result<Gpu, GpuError> {
        pollster::block_on(Self::new_async(adapter))
    }

    async fn new_async(adapter: Option<&str>) -> Result<Gpu, GpuError> {
        let instance = wgpu::Instance::new(instance_descriptor(
            wgpu::InstanceDescriptor::new_without_display_handle_from_env(),
        ));
        let adapter = choose_adapter(&instance, adapter, None).await?;
        Self::open(&adapter, "comb.device").await
    }

    /// Open a device on `adapter` with the adapter's own limits (and timestamp queries and 64-bit atomics when it has them).
    pub async fn open(adapter: &wgpu::Adapter, label: &str) -> Result<Gpu, GpuError> {
        let info = adapter.get_info();
        let has = adapter.features();
        let timestamps = has.contains(wgpu::Features::TIMESTAMP_QUERY);
        let int64 = wgpu::Features::SHADER_INT64 | wgpu::Features::SHADER_INT64_ATOMIC_ALL_OPS;
        let int64_atomics = has.contains(int64);
        let limits = adapter.limits();
        let mut features = wgpu::Features::empty();
        if timestamps {
            features |= wgpu::Features::TIMESTAMP_QUERY;
        }
        if int64_atomics {
            features |= int64;
        }
        let (device, queue) = adapter
            .request_device(&wgpu::DeviceDescriptor {
                label: Some(label),
                required_features: features,
                required_limits: limits.clone(),
                ..Default::default()
            })
            .await
            .map_err(|e| GpuError::Device {
                adapter: info.name.clone(),
                message: e.to_string(),
            })?;
        Ok(Gpu {
            device,
            queue,
            info,
            limits,
            timestamps,
            int64_atomics,
            waits: Default::default(),
        })
    }

    /// One line describing the adapter: name, backend, driver.
    pub fn describe(&self) -> String {
        format!(
            "{} ({:?}, {} {})",
            self.info.name, self.info.backend, self.info.driver, self.info.driver_info
        )
    }

    /// Largest storage binding usable for one buffer.
    pub fn max_binding_bytes(&self) -> u64 {
        self.limits
            .max_storage_buffer_binding_size
            .min(self.limits.max_buffer_size)
    }

    /// Wait for all submitted work.
    pub fn wait(&self) {
        self.waits.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let _ = self.device.poll(wgpu::PollType::wait_indefinitely());
    }

    /// Run `f` inside validation and out-of-memory error scopes; any error becomes a `GpuError::Stage`.
    pub fn scoped<T>(&self, stage: &'static str, f: impl FnOnce() -> T) -> Result<T, GpuError> {
        let oom = self.device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
        let validation = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let value = f();
        let v = pollster::block_on(validation.pop());
        let o = pollster::block_on(oom.pop());
        match v.or(o) {
            Some(e) => Err(GpuError::Stage {
                stage,
                message: e.to_string(),
            }),
            None => Ok(value),
        }
    }

    /// Copy a buffer to the CPU (blocking).
    pub fn read_buffer(&self, buffer: &wgpu::Buffer, size: u64) -> Result<Vec<u8>, GpuError> {
        self.read_buffer_at(buffer, 0, size)
    }

    /// Copy `size` bytes from `offset` of a COPY_SRC buffer back to the CPU (waits for the GPU).
    pub fn read_buffer_at(&self, buffer: &wgpu::Buffer, offset: u64, size: u64) -> Result<Vec<u8>, GpuError> {
        if size == 0 {
            return Ok(Vec::new());
        }
        let staging = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("comb.readback.staging"),
            size,
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        let mut encoder = self.device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("comb.readback"),
        });
        encoder.copy_buffer_to_buffer(buffer, offset, &staging, 0, size);
        self.queue.submit([encoder.finish()]);
        self.map_read(&staging, size)
    }

    /// Map a MAP_READ buffer and copy its bytes out.
    pub fn map_read(&self, staging: &wgpu::Buffer, size: u64) -> Result<Vec<u8>, GpuError> {
        let (tx, rx) = std::sync::mpsc::channel();
        staging.map_async(wgpu::MapMode::Read, 0..size, move |r| {
            let _ = tx.send(r);
        });
        self.wait();
        rx.recv()
            .map_err(|e| GpuError::Readback(e.to_string()))?
            .map_err(|e| GpuError::Readback(e.to_string()))?;
        let bytes = staging
            .get_mapped_range(0..size)
            .map_err(|e| GpuError::Readback(e.to_string()))?
            .to_vec();
        staging.unmap();
        Ok(bytes)
    }
}
