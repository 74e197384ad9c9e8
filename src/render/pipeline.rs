//! Pipeline helpers every pass shares: the frame's uniform bind group and shading variant in, pipeline constants, the compile log, workgroup grids and render-pass descriptors out.
//!
//! Kept below the passes and the rasterizers (ribbon.rs, compute_raster.rs, vertex_stage.rs), so none of them imports another for these.

use std::sync::Mutex;

use crate::groom::schema::{Groom, ShadingModel, ShadingRate};

/// Invocations per workgroup of the one-dimensional compute stages (`@workgroup_size(64)` in their WGSL).
pub const WORKGROUP: u32 = 64;

/// Largest workgroup count of one dispatch dimension that every adapter allows.
pub const MAX_GROUPS_PER_DIMENSION: u32 = 65_535;

/// The pipeline constants a hair pipeline is compiled with (shaders/shading/hair.wgsl).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct Shading {
    /// 0 Kajiya-Kay, 1 seed Marschner, 2 physical.
    pub model: u32,
    /// The colour comes from the shade_strands stage (shading.rate = vertex).
    pub vertex_rate: bool,
    /// The physical model adds dual scattering (shading.multiple_scattering = dual).
    pub dual: bool,
}

impl Shading {
    /// The groom's model and rate.
    pub fn of(groom: &Groom) -> Shading {
        let model = match groom.shading.model {
            ShadingModel::KajiyaKay => 0,
            ShadingModel::SeedMarschner => 1,
            ShadingModel::Physical => 2,
        };
        Shading {
            model,
            vertex_rate: groom.shading.rate == ShadingRate::Vertex,
            dual: crate::render::uniforms::dual_scattering(groom),
        }
    }

    /// As WGSL pipeline-overridable constants.
    pub fn constants(&self) -> [(&'static str, f64); 3] {
        [
            ("SHADING_MODEL", self.model as f64),
            ("SHADING_RATE", self.vertex_rate as u32 as f64),
            ("MULTIPLE_SCATTERING", self.dual as u32 as f64),
        ]
    }
}

/// Pipelines built on first use and the wall time that took, shared by the stages that build lazily
/// (the frame reports it as its own `compile` pass and takes it out of the pass that triggered it).
#[derive(Clone, Default)]
pub struct CompileLog(std::sync::Arc<Mutex<(u32, f64)>>);

impl CompileLog {
    /// Build a pipeline, logging its wall time.
    pub fn build<T>(&self, build: impl FnOnce() -> T) -> T {
        let t = std::time::Instant::now();
        let built = build();
        let mut log = self.0.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
        log.0 += 1;
        log.1 += t.elapsed().as_secs_f64() * 1e3;
        built
    }

    /// (pipelines built, milliseconds) so far.
    pub fn snapshot(&self) -> (u32, f64) {
        *self.0.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
    }
}

/// The frame uniforms' bind group (group 0) and the shading variant the frame's hair pipelines use.
pub struct FrameBind {
    /// Group 0.
    pub bind: wgpu::BindGroup,
    /// Pipeline constants of every shaded hair pass.
    pub shading: Shading,
    /// Strand vertices between two drawn ribbon vertices (the uniforms' `vertex_step`).
    pub vertex_step: u32,
}

/// Workgroups (of [`WORKGROUP`]) covering `n` invocations as a 2D grid whose rows stay within the per-dimension limit.
pub fn workgroup_grid(n: u32) -> (u32, u32) {
    let total = n.div_ceil(WORKGROUP).max(1);
    let x = total.min(MAX_GROUPS_PER_DIMENSION);
    (x, total.div_ceil(x))
}

/// A colour attachment that loads or clears `view` and stores.
pub fn color(view: &wgpu::TextureView, load: wgpu::LoadOp<wgpu::Color>) -> Option<wgpu::RenderPassColorAttachment<'_>> {
    Some(wgpu::RenderPassColorAttachment {
        view,
        depth_slice: None,
        resolve_target: None,
        ops: wgpu::Operations {
            load,
            store: wgpu::StoreOp::Store,
        },
    })
}

/// Clear to transparent black.
pub const CLEAR: wgpu::LoadOp<wgpu::Color> = wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT);

/// Clear depth to the far plane.
pub const CLEAR_DEPTH: wgpu::LoadOp<f32> = wgpu::LoadOp::Clear(1.0);

/// Begin a render pass on `colors` and an optional depth attachment (loaded or cleared, stored), with an optional occlusion query set.
pub fn render_pass<'a>(
    enc: &'a mut wgpu::CommandEncoder,
    label: &str,
    colors: &[Option<wgpu::RenderPassColorAttachment<'a>>],
    depth: Option<(&'a wgpu::TextureView, wgpu::LoadOp<f32>)>,
    occlusion: Option<&'a wgpu::QuerySet>,
) -> wgpu::RenderPass<'a> {
    enc.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some(label),
        color_attachments: colors,
        depth_stencil_attachment: depth.map(|(view, load)| wgpu::RenderPassDepthStencilAttachment {
            view,
            depth_ops: Some(wgpu::Operations {
                load,
                store: wgpu::StoreOp::Store,
            }),
            stencil_ops: None,
        }),
        timestamp_writes: None,
        occlusion_query_set: occlusion,
        multiview_mask: None,
    })
}

/// A compute stage with one bind group, as interpolation and the simulation have it: binding 0 a uniform buffer, then a
/// storage buffer per entry of `storage` from binding 1 (`true`: read-only). Its pipeline (entry point `main`) and the
/// group's layout.
pub fn compute_stage(
    device: &wgpu::Device,
    stage: super::shaders::Stage,
    storage: &[bool],
) -> (wgpu::ComputePipeline, wgpu::BindGroupLayout) {
    let buffer = |binding: u32, ty: wgpu::BufferBindingType| wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Buffer {
            ty,
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    };
    let entries: Vec<wgpu::BindGroupLayoutEntry> = std::iter::once(buffer(0, wgpu::BufferBindingType::Uniform))
        .chain(
            storage
                .iter()
                .zip(1u32..)
                .map(|(&read_only, binding)| buffer(binding, wgpu::BufferBindingType::Storage { read_only })),
        )
        .collect();
    let name = stage.name();
    let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some(&format!("comb.{name}.layout")),
        entries: &entries,
    });
    let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some(&format!("comb.{name}.pipeline_layout")),
        bind_group_layouts: &[Some(&layout)],
        immediate_size: 0,
    });
    let module = super::shaders::module(device, stage);
    let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label: Some(&format!("comb.{name}")),
        layout: Some(&pipeline_layout),
        module: &module,
        entry_point: Some("main"),
        compilation_options: Default::default(),
        cache: None,
    });
    (pipeline, layout)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_grid_covers_every_vertex_within_the_limit() {
        for n in [1, 63, 64, 65, 64 * 65_535, 64 * 65_535 + 1, 20_000_000, u32::MAX / 2] {
            let (x, y) = workgroup_grid(n);
            assert!(
                x <= MAX_GROUPS_PER_DIMENSION && y <= MAX_GROUPS_PER_DIMENSION,
                "{n}: {x} x {y}"
            );
            assert!(
                x as u64 * y as u64 * WORKGROUP as u64 >= n as u64,
                "{n}: {x} x {y} covers too little"
            );
            assert!(
                (x as u64 * (y as u64 - 1)) * (WORKGROUP as u64) < n as u64,
                "{n}: a whole row is idle"
            );
        }
    }
}
