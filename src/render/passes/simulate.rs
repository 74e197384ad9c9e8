//! The guide dynamics pass: the rest pose, the simulation state and the scalp's signed distance field on the GPU, and a
//! frame's head motion and dynamics settings in; the state one frame (`substeps` fixed sub-steps) later out, one
//! dispatch of shaders/simulate.wgsl (one invocation per guide). CPU twin: src/twin/simulate.rs.

use crate::render::context::{Gpu, GpuError};
use crate::render::pipeline::workgroup_grid;
use crate::render::shaders::Stage;
use crate::twin::simulate::{Rest, Rigid, Sdf, SimParams, State};
use glam::Vec3;
use wgpu::util::DeviceExt;

/// The uniforms of one frame (keep in sync with `SimUniforms` in shaders/simulate.wgsl; tests/suite/dynamics.rs checks
/// the layout with naga).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, bytemuck::Pod, bytemuck::Zeroable)]
pub struct SimUniforms {
    /// The head's rotation at the frame's start (quaternion x, y, z, w).
    pub from_rotation: [f32; 4],
    /// The head's rotation at the frame's end.
    pub to_rotation: [f32; 4],
    /// The head's translation at the frame's start.
    pub from_translation: [f32; 3],
    /// The sub-step, seconds.
    pub dt: f32,
    /// The head's translation at the frame's end.
    pub to_translation: [f32; 3],
    /// dynamics.global_stiffness at this step (`SimParams::per_step`).
    pub global_stiffness: f32,
    /// dynamics.gravity.
    pub gravity: [f32; 3],
    /// dynamics.local_stiffness at this step.
    pub local_stiffness: f32,
    /// dynamics.wind.
    pub wind: [f32; 3],
    /// dynamics.damping.
    pub damping: f32,
    /// The field's first voxel centre.
    pub sdf_origin: [f32; 3],
    /// The field's voxel edge.
    pub sdf_voxel: f32,
    /// The field's voxels per axis.
    pub sdf_dims: [u32; 3],
    /// 1 when there is a field.
    pub has_sdf: u32,
    /// Guides.
    pub guides: u32,
    /// Points per guide.
    pub points: u32,
    /// Sub-steps this frame.
    pub substeps: u32,
    /// Sub-steps taken before this frame (the wind's clock).
    pub first_step: u32,
    /// dynamics.drag.
    pub drag: f32,
    /// dynamics.collision_margin.
    pub margin: f32,
    /// dynamics.friction.
    pub friction: f32,
    /// dynamics.gust_strength.
    pub gust_strength: f32,
    /// dynamics.gust_frequency.
    pub gust_frequency: f32,
    /// Padding to 16 bytes.
    pub _pad: [f32; 3],
}

impl SimUniforms {
    /// The uniforms of a frame from `from` to `to`, `first_step` sub-steps after the start.
    pub fn new(p: &SimParams, from: &Rigid, to: &Rigid, sdf: &Sdf, rest: &Rest, first_step: u32) -> SimUniforms {
        SimUniforms {
            from_rotation: from.rotation.to_array(),
            to_rotation: to.rotation.to_array(),
            from_translation: from.translation.to_array(),
            dt: p.dt(),
            to_translation: to.translation.to_array(),
            global_stiffness: p.per_step(p.global_stiffness),
            gravity: p.gravity.to_array(),
            local_stiffness: p.per_step(p.local_stiffness),
            wind: p.wind.to_array(),
            damping: p.damping,
            sdf_origin: sdf.origin.to_array(),
            sdf_voxel: sdf.voxel.max(f32::MIN_POSITIVE),
            sdf_dims: sdf.dims,
            has_sdf: u32::from(!sdf.is_empty()),
            guides: rest.guides() as u32,
            points: rest.points_per_guide,
            substeps: p.substeps.max(1),
            first_step,
            drag: p.drag,
            margin: p.collision_margin,
            friction: p.friction,
            gust_strength: p.gust_strength,
            gust_frequency: p.gust_frequency,
            _pad: [0.0; 3],
        }
    }
}

/// The pipeline and the simulation's buffers.
pub struct Simulate {
    pipeline: wgpu::ComputePipeline,
    bind: wgpu::BindGroup,
    uniforms: wgpu::Buffer,
    /// `guides x points` vec4 positions (world).
    pub positions: wgpu::Buffer,
    previous: wgpu::Buffer,
    guides: u32,
    vertices: u64,
}

fn entry(binding: u32, b: &wgpu::Buffer) -> wgpu::BindGroupEntry<'_> {
    wgpu::BindGroupEntry {
        binding,
        resource: b.as_entire_binding(),
    }
}

fn vec4s(points: &[Vec3]) -> Vec<[f32; 4]> {
    let mut v: Vec<[f32; 4]> = points.iter().map(|p| [p.x, p.y, p.z, 0.0]).collect();
    if v.is_empty() {
        v.push([0.0; 4]);
    }
    v
}

impl Simulate {
    /// Build the pipeline and upload the rest pose, the state and the field.
    pub fn new(gpu: &Gpu, rest: &Rest, state: &State, sdf: &Sdf) -> Result<Simulate, GpuError> {
        gpu.scoped("simulate", || Self::build(gpu, rest, state, sdf))
    }

    fn build(gpu: &Gpu, rest: &Rest, state: &State, sdf: &Sdf) -> Simulate {
        let device = &gpu.device;
        let (pipeline, layout) =
            crate::render::pipeline::compute_stage(device, Stage::Simulate, &[true, true, false, false, true]);
        let init = |label: &str, bytes: &[u8], usage: wgpu::BufferUsages| {
            device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents: bytes,
                usage,
            })
        };
        let rw = wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST;
        // The rest points carry each point's clearance in w.
        let mut rest_w = vec4s(&rest.points);
        for (v, c) in rest_w.iter_mut().zip(&rest.clearance) {
            v[3] = *c;
        }
        let rest_points = init(
            "comb.simulate.rest_points",
            bytemuck::cast_slice(&rest_w),
            wgpu::BufferUsages::STORAGE,
        );
        let rest_normals = init(
            "comb.simulate.rest_normals",
            bytemuck::cast_slice(&vec4s(&rest.normals)),
            wgpu::BufferUsages::STORAGE,
        );
        let positions = init(
            "comb.simulate.positions",
            bytemuck::cast_slice(&vec4s(&state.positions)),
            rw,
        );
        let previous = init(
            "comb.simulate.previous",
            bytemuck::cast_slice(&vec4s(&state.previous)),
            rw,
        );
        let distances = if sdf.is_empty() {
            vec![0.0f32]
        } else {
            sdf.distances.clone()
        };
        let field = init(
            "comb.simulate.sdf",
            bytemuck::cast_slice(&distances),
            wgpu::BufferUsages::STORAGE,
        );
        let uniforms = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("comb.simulate.uniforms"),
            size: std::mem::size_of::<SimUniforms>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let bind = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("comb.simulate.bind"),
            layout: &layout,
            entries: &[
                entry(0, &uniforms),
                entry(1, &rest_points),
                entry(2, &rest_normals),
                entry(3, &positions),
                entry(4, &previous),
                entry(5, &field),
            ],
        });
        Simulate {
            pipeline,
            bind,
            uniforms,
            positions,
            previous,
            guides: rest.guides() as u32,
            vertices: rest.points.len() as u64,
        }
    }

    /// Record and submit one frame (no wait).
    pub fn frame(&self, gpu: &Gpu, uniforms: &SimUniforms) {
        gpu.queue.write_buffer(&self.uniforms, 0, bytemuck::bytes_of(uniforms));
        let mut encoder = gpu.device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("comb.simulate"),
        });
        {
            let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("comb.simulate"),
                timestamp_writes: None,
            });
            pass.set_pipeline(&self.pipeline);
            pass.set_bind_group(0, &self.bind, &[]);
            let (x, y) = workgroup_grid(self.guides);
            pass.dispatch_workgroups(x, y, 1);
        }
        gpu.queue.submit([encoder.finish()]);
    }

    /// Replace the state (a reset).
    pub fn set_state(&self, gpu: &Gpu, state: &State) {
        gpu.queue
            .write_buffer(&self.positions, 0, bytemuck::cast_slice(&vec4s(&state.positions)));
        gpu.queue
            .write_buffer(&self.previous, 0, bytemuck::cast_slice(&vec4s(&state.previous)));
    }

    /// Read the positions and previous positions back.
    pub fn read(&self, gpu: &Gpu) -> Result<(Vec<Vec3>, Vec<Vec3>), GpuError> {
        let size = self.vertices * 16;
        let to_vec3 = |b: Vec<u8>| -> Vec<Vec3> {
            bytemuck::pod_collect_to_vec::<u8, [f32; 4]>(&b)
                .iter()
                .map(|v| Vec3::new(v[0], v[1], v[2]))
                .collect()
        };
        let p = to_vec3(gpu.read_buffer(&self.positions, size)?);
        let q = to_vec3(gpu.read_buffer(&self.previous, size)?);
        Ok((p, q))
    }
}
