//! The GPU-side scene: what `Renderer::prepare` uploads and interpolates (guides, strand chunks, the scalp mesh, the strand bind groups, the bounds) in one place, read by every pass.

use super::context::Gpu;
use crate::groom::mesh::Mesh;
use glam::Vec3;
use wgpu::util::DeviceExt;

/// Guides on the GPU.
pub struct GuideBuffers {
    pub(crate) guides: wgpu::Buffer,
    pub(crate) points: wgpu::Buffer,
    pub(crate) uvs: wgpu::Buffer,
    /// Blend mode's per-strand roots and weights (a 64-byte placeholder in clump mode).
    pub(crate) blend: wgpu::Buffer,
    /// Strands the blend buffer holds (0 in clump mode).
    pub blend_strands: u32,
    /// Number of guides.
    pub count: u32,
    /// Control points per guide.
    pub control_points: u32,
}

/// One chunk of interpolated strands.
pub struct StrandChunk {
    /// Global index of the first strand.
    pub first_strand: u32,
    /// Strands in the chunk.
    pub count: u32,
    /// `count x vertices` `StrandVertex` values.
    pub vertices: wgpu::Buffer,
    /// `count` `StrandAttr` values.
    pub attrs: wgpu::Buffer,
    /// `count x vertices` (light transmittance, mean optical depth) pairs ((1, 0) until the shadow_strands stage writes them).
    pub transmittance: wgpu::Buffer,
    /// `count x vertices` linear radiances (vec4; written by the shade_strands stage when shading.rate = vertex).
    pub colors: wgpu::Buffer,
}

/// Every interpolated strand.
pub struct StrandBuffers {
    /// The chunks, in strand order.
    pub chunks: Vec<StrandChunk>,
    /// Vertices per strand.
    pub vertices_per_strand: u32,
    /// Total strands.
    pub strands: u32,
}

/// What the plan needs to know of the prepared scene.
#[derive(Clone, Debug)]
pub struct SceneShape {
    /// Strands.
    pub strands: u32,
    /// Vertices per strand.
    pub vertices_per_strand: u32,
    /// Strands per chunk, in order.
    pub chunk_strands: Vec<u32>,
    /// Bounds of every strand.
    pub hair_bounds: (Vec3, Vec3),
}

/// The scene on the GPU: guides, interpolated strands, the scalp mesh.
pub struct SceneGpu {
    /// Guides.
    pub guides: GuideBuffers,
    /// Interpolated strands.
    pub strands: StrandBuffers,
    /// One ribbon bind group (group 1) per strand chunk.
    pub(crate) binds: Vec<wgpu::BindGroup>,
    pub(crate) scalp: ScalpMesh,
    /// Bounds of every strand (guides grown by spread, noise and radius).
    pub hair_bounds: (glam::Vec3, glam::Vec3),
    /// Bounds of hair and scalp.
    pub scene_bounds: (glam::Vec3, glam::Vec3),
}

impl SceneGpu {
    /// What the frame plan needs to know of the scene.
    pub fn shape(&self) -> SceneShape {
        SceneShape {
            strands: self.strands.strands,
            vertices_per_strand: self.strands.vertices_per_strand,
            chunk_strands: self.strands.chunks.iter().map(|c| c.count).collect(),
            hair_bounds: self.hair_bounds,
        }
    }
}

/// The scalp mesh on the GPU.
pub struct ScalpMesh {
    pub(crate) vertices: wgpu::Buffer,
    pub(crate) indices: wgpu::Buffer,
    pub(crate) index_count: u32,
}

impl ScalpMesh {
    /// Upload a mesh.
    pub fn upload(gpu: &Gpu, mesh: &Mesh) -> ScalpMesh {
        let interleaved: Vec<[f32; 6]> = mesh
            .positions
            .iter()
            .zip(&mesh.normals)
            .map(|(p, n)| [p.x, p.y, p.z, n.x, n.y, n.z])
            .collect();
        let vertices = gpu.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("comb.scalp.vertices"),
            contents: bytemuck::cast_slice(&interleaved),
            usage: wgpu::BufferUsages::VERTEX,
        });
        let indices = gpu.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("comb.scalp.indices"),
            contents: bytemuck::cast_slice(&mesh.indices),
            usage: wgpu::BufferUsages::INDEX,
        });
        ScalpMesh { vertices, indices, index_count: mesh.indices.len() as u32 }
    }

}
