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
    /// The guides' look along them (colour and roughness per control point, vec4; a 64-byte placeholder without).
    pub(crate) point_looks: wgpu::Buffer,
    /// True when the guides carry a look along them: interpolation writes every vertex's (`StrandChunk::looks`).
    pub vertex_look: bool,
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
    /// `count x vertices` `VertexLook` values when the guides carry a look along them, else one unused element (the
    /// shaders tell the two apart by its length).
    pub looks: wgpu::Buffer,
    /// `count x vertices` light transmittances (f32; 1 until the shadow_strands stage writes them).
    pub transmittance: wgpu::Buffer,
    /// `count x vertices` linear radiances (vec4; written by the shade_strands stage when shading.rate = vertex).
    pub colors: wgpu::Buffer,
    /// Where the chunk's strands stand and their level of detail (`StrandInstance`; identity and every strand as
    /// interpolated, a frame's own for each placement).
    pub instance: wgpu::Buffer,
    /// One bit per strand (word s / 32, bit s % 32): not drawn by the camera (wholly behind the scalp, thinned out or
    /// outside the view), written by the occlusion pass and read by the camera's strand passes after it instead of
    /// their own bounds test (zero, and unread, in a frame without it).
    pub hidden: wgpu::Buffer,
    /// Strand vertices between two drawn ribbon vertices (the instance's; the larger of it and the frame's is drawn).
    pub vertex_step: u32,
    /// A crowd placement's bounds on the camera's image, pixels (x0, y0, x1, y1): the compute peel's resolve visits
    /// only those tiles. None: anywhere.
    pub screen: Option<[u32; 4]>,
}

/// Every interpolated strand.
pub struct StrandBuffers {
    /// The chunks, in strand order.
    pub chunks: Vec<StrandChunk>,
    /// Vertices per strand.
    pub vertices_per_strand: u32,
    /// Total strands.
    pub strands: u32,
    /// Strands per guide.
    pub per_guide: u32,
    /// The guides in rank order (src/twin/lod.rs): slot s holds strand s / guides of guide `guide_order[s % guides]`.
    pub guide_order: Vec<u32>,
}

impl StrandBuffers {
    /// The groom's strand (guide x per_guide + k) at buffer slot `slot` (of any placement: slots run on, one groom's
    /// worth per placement).
    pub fn strand_at(&self, slot: u32) -> u32 {
        crate::twin::lod::strand_at(slot % self.strands.max(1), self.per_guide, &self.guide_order)
    }

    /// Per-slot values (`per` of them per strand) rearranged into the groom's strand order.
    pub fn in_groom_order<T: Copy>(&self, by_slot: &[T], per: usize) -> Vec<T> {
        let mut out = by_slot.to_vec();
        for (slot, values) in by_slot.chunks_exact(per.max(1)).enumerate() {
            let s = self.strand_at(slot as u32) as usize * per;
            if let Some(dst) = out.get_mut(s..s + per) {
                dst.copy_from_slice(values);
            }
        }
        out
    }

    /// A frame's strands: for each placement (its `StrandInstance` and how many strands it draws, a prefix of the rank
    /// order), the scene's chunks up to that many, bound with the placement's instance. The first placement keeps the
    /// chunks' own per-vertex buffers (light transmittance, colour); every other one gets its own, sized to what it
    /// draws, where `own` says the frame writes them (shadow lookups, vertex shading); strand ids (first_strand) run on
    /// past the groom's strands, one groom's worth per placement.
    pub fn placed(
        &self,
        gpu: &super::context::Gpu,
        placements: &[(crate::gpu::types::StrandInstance, u32, Option<[u32; 4]>)],
        own: (bool, bool),
    ) -> StrandBuffers {
        let mut chunks = Vec::new();
        let mut drawn = 0u32;
        let per_vertex = |label: &str, count: u32, bytes: u64| {
            gpu.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: (count as u64 * self.vertices_per_strand as u64 * bytes).max(16),
                usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
                mapped_at_creation: false,
            })
        };
        for (i, (instance, count, screen)) in placements.iter().enumerate() {
            let buffer = gpu.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("comb.frame.instance"),
                contents: bytemuck::bytes_of(instance),
                // Read back by the occlusion pass's test readback (passes/occlusion.rs).
                usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
            });
            let mut left = (*count).min(self.strands);
            for c in &self.chunks {
                let n = c.count.min(left);
                if n == 0 {
                    break;
                }
                left -= n;
                drawn += n;
                let (transmittance, colors) = if i == 0 {
                    (c.transmittance.clone(), c.colors.clone())
                } else {
                    (
                        if own.0 {
                            per_vertex("comb.frame.transmittance", n, 4)
                        } else {
                            c.transmittance.clone()
                        },
                        if own.1 {
                            per_vertex("comb.frame.colors", n, 16)
                        } else {
                            c.colors.clone()
                        },
                    )
                };
                chunks.push(StrandChunk {
                    first_strand: (i as u64 * self.strands as u64 + c.first_strand as u64).min(u32::MAX as u64) as u32,
                    count: n,
                    vertices: c.vertices.clone(),
                    attrs: c.attrs.clone(),
                    looks: c.looks.clone(),
                    transmittance,
                    colors,
                    instance: buffer.clone(),
                    hidden: hidden_bits(gpu, c.count),
                    vertex_step: instance.vertex_step,
                    screen: *screen,
                });
            }
        }
        StrandBuffers {
            chunks,
            vertices_per_strand: self.vertices_per_strand,
            strands: drawn,
            per_guide: self.per_guide,
            guide_order: Vec::new(),
        }
    }
}

/// A chunk's hidden bits: one u32 word per 32 of its `strands` (zeroed: every strand drawn).
pub fn hidden_bits(gpu: &super::context::Gpu, strands: u32) -> wgpu::Buffer {
    gpu.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("comb.occlusion.hidden"),
        size: (strands.div_ceil(32) as u64 * 4).max(16),
        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
        mapped_at_creation: false,
    })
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
    /// Bounds of hair and scalp.
    pub scene_bounds: (Vec3, Vec3),
    /// The scalp is a closed, consistently wound mesh (its triangles uploaded facing out): its back faces are hidden
    /// from every eye outside it, and with the bounds below the plan culls them.
    pub scalp_closed: bool,
    /// Bounds of the scalp mesh.
    pub scalp_bounds: (Vec3, Vec3),
    /// Mean guide length (the level of detail's strand length on screen).
    pub mean_length: f32,
    /// The guides' largest turn between consecutive strand segments, radians.
    pub turn: f32,
    /// Curl's and frizz's largest turn between consecutive strand segments, radians.
    pub wave_turn: f32,
    /// How far curl and frizz move a strand off its guide's path, scene units.
    pub wave_amplitude: f32,
    /// The largest strand radius (the groom's, or an imported file's widths / 2), scene units before a placement's scale.
    pub max_radius: f32,
    /// The longest strand segment, at most (scene units, before a placement's scale): a ribbon segment that shows in a
    /// view reads its transmittance from strand vertices within (the camera's vertex step + the light's) of these of
    /// the view.
    pub segment_reach: f32,
}

/// What a scene needs to interpolate more of its strands later (passes/interpolate.rs `fill`): the parameters, the rank
/// order's buffer and how many slots (a prefix of the rank order) are interpolated so far.
pub struct Interpolation {
    pub(crate) params: crate::twin::interpolate::InterpolateParams,
    pub(crate) order: wgpu::Buffer,
    pub(crate) done: std::sync::Mutex<u32>,
}

impl Interpolation {
    /// Slots interpolated so far.
    pub fn done(&self) -> u32 {
        *self.done.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
    }
}

/// The scene on the GPU: guides, interpolated strands, the scalp mesh.
pub struct SceneGpu {
    /// Guides.
    pub guides: GuideBuffers,
    /// The strands' buffers, interpolated as far as `interpolation` says (frames fill the prefix they draw).
    pub strands: StrandBuffers,
    /// What the frames need to interpolate more of `strands`.
    pub(crate) interpolation: Interpolation,
    pub(crate) scalp: ScalpMesh,
    /// Bounds of every strand (guides grown by spread, noise and radius).
    pub hair_bounds: (glam::Vec3, glam::Vec3),
    /// Bounds of hair and scalp.
    pub scene_bounds: (glam::Vec3, glam::Vec3),
    /// Mean guide length.
    pub mean_length: f32,
    /// The guides' largest turn between consecutive strand segments, radians.
    pub turn: f32,
    /// Curl's and frizz's largest turn between consecutive strand segments, radians.
    pub wave_turn: f32,
    /// How far curl and frizz move a strand off its guide's path, scene units.
    pub wave_amplitude: f32,
    /// The largest strand radius (SceneShape::max_radius).
    pub max_radius: f32,
    /// The longest strand segment, at most (SceneShape::segment_reach).
    pub segment_reach: f32,
}

impl SceneGpu {
    /// Strands interpolated so far: the prefix of the rank order the frames rendered from it drew.
    pub fn interpolated(&self) -> u32 {
        self.interpolation.done()
    }

    /// What the frame plan needs to know of the scene.
    pub fn shape(&self) -> SceneShape {
        SceneShape {
            strands: self.strands.strands,
            vertices_per_strand: self.strands.vertices_per_strand,
            chunk_strands: self.strands.chunks.iter().map(|c| c.count).collect(),
            hair_bounds: self.hair_bounds,
            scene_bounds: self.scene_bounds,
            scalp_closed: self.scalp.closed,
            scalp_bounds: self.scalp.bounds,
            mean_length: self.mean_length,
            turn: self.turn,
            wave_turn: self.wave_turn,
            wave_amplitude: self.wave_amplitude,
            max_radius: self.max_radius,
            segment_reach: self.segment_reach,
        }
    }
}

/// The scalp mesh on the GPU.
pub struct ScalpMesh {
    pub(crate) vertices: wgpu::Buffer,
    pub(crate) indices: wgpu::Buffer,
    pub(crate) index_count: u32,
    /// Closed and consistently wound, uploaded facing out (`closed_winding`).
    pub closed: bool,
    /// Bounds of its vertices.
    pub bounds: (Vec3, Vec3),
    /// The material's base-colour texture (sRGB; 1x1 white without one).
    pub(crate) texture: wgpu::TextureView,
    /// The material's normal texture (linear; 1x1 flat without one).
    pub(crate) normal_texture: wgpu::TextureView,
}

/// Floats per scalp vertex: position, normal, UV0, the material's colour factor (alpha: it has a material), textured,
/// the normal map's tangent (w: the bitangent's sign) and scale (0: none).
pub const SCALP_VERTEX_FLOATS: usize = 18;

/// Meshes past this many triangles are not tested for closure ([`closed_winding`] answers `None`): a scalp is far
/// smaller, and an open mesh is drawn without back-face culling, the same pixels.
pub const CLOSED_TEST_MAX_TRIANGLES: usize = 4_000_000;

/// Whether a triangle mesh is closed and consistently wound once vertices at the same position are merged (a UV sphere's
/// seams and poles), and which way: `Some(true)` when its counter-clockwise faces (wgpu's front faces) enclose a positive
/// volume, i.e. face out; `None` when it is open or inconsistently wound (or past [`CLOSED_TEST_MAX_TRIANGLES`]).
/// Triangles with two merged corners are skipped. Sorted keys, no hash maps: vertices welded by sorting their position
/// bits, then every directed edge sorted once and looked up reversed.
pub fn closed_winding(positions: &[Vec3], indices: &[u32]) -> Option<bool> {
    if indices.len() / 3 > CLOSED_TEST_MAX_TRIANGLES {
        return None;
    }
    let key = |i: u32| {
        let p = positions[i as usize];
        [p.x.to_bits(), p.y.to_bits(), p.z.to_bits()]
    };
    let mut order: Vec<u32> = (0..positions.len() as u32).collect();
    order.sort_unstable_by_key(|&i| key(i));
    let mut ids = vec![0u32; positions.len()];
    let mut id = 0u32;
    for (k, &v) in order.iter().enumerate() {
        if k > 0 && key(v) != key(order[k - 1]) {
            id += 1;
        }
        ids[v as usize] = id;
    }
    drop(order);
    // Every directed edge of a closed, consistently wound mesh appears once, and its reverse once.
    let mut edges: Vec<u64> = Vec::with_capacity(indices.len());
    let mut volume = 0.0f64;
    for t in indices.chunks_exact(3) {
        let c = [t[0], t[1], t[2]].map(|i| ids.get(i as usize).copied());
        let [Some(a), Some(b), Some(d)] = c else { return None };
        if a == b || b == d || d == a {
            continue;
        }
        for (from, to) in [(a, b), (b, d), (d, a)] {
            edges.push((from as u64) << 32 | to as u64);
        }
        let [p, q, r] = [t[0], t[1], t[2]].map(|i| positions[i as usize].as_dvec3());
        volume += p.dot(q.cross(r));
    }
    edges.sort_unstable();
    let once = edges.windows(2).all(|w| w[0] != w[1]);
    let reversed = |e: u64| e.rotate_right(32);
    let closed = !edges.is_empty() && once && edges.iter().all(|&e| edges.binary_search(&reversed(e)).is_ok());
    (closed && volume.is_finite() && volume != 0.0).then_some(volume > 0.0)
}

impl ScalpMesh {
    /// Upload a mesh (a closed one wound to face out, so that culling its back faces hides nothing).
    pub fn upload(gpu: &Gpu, mesh: &Mesh) -> ScalpMesh {
        let interleaved: Vec<[f32; SCALP_VERTEX_FLOATS]> = (0..mesh.positions.len())
            .map(|i| {
                let (p, n) = (mesh.positions[i], mesh.normals.get(i).copied().unwrap_or(Vec3::Y));
                let uv = mesh.uvs.get(i).copied().unwrap_or_default();
                let f = mesh.base_color.get(i).copied().unwrap_or_default();
                let textured = mesh.textured.get(i).copied().unwrap_or(0.0);
                let t = mesh.tangents.get(i).copied().unwrap_or_default();
                let scale = mesh.normal_scale.get(i).copied().unwrap_or(0.0);
                [
                    p.x, p.y, p.z, n.x, n.y, n.z, uv.x, uv.y, f.x, f.y, f.z, f.w, textured, t.x, t.y, t.z, t.w, scale,
                ]
            })
            .collect();
        let vertices = gpu.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("comb.scalp.vertices"),
            contents: bytemuck::cast_slice(&interleaved),
            usage: wgpu::BufferUsages::VERTEX,
        });
        let winding = closed_winding(&mesh.positions, &mesh.indices);
        let mut order = mesh.indices.clone();
        if winding == Some(false) {
            order.chunks_exact_mut(3).for_each(|t| t.swap(1, 2));
        }
        let indices = gpu.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("comb.scalp.indices"),
            contents: bytemuck::cast_slice(&order),
            usage: wgpu::BufferUsages::INDEX,
        });
        let bounds = super::shadow::bounds(mesh.positions.iter().copied());
        let white = crate::groom::material::Texture {
            width: 1,
            height: 1,
            rgba: vec![255; 4],
            image: 0,
        };
        let flat = crate::groom::material::Texture {
            rgba: vec![128, 128, 255, 255],
            ..white.clone()
        };
        let upload = |t: &crate::groom::material::Texture, label: &str, format: wgpu::TextureFormat| {
            let size = wgpu::Extent3d {
                width: t.width,
                height: t.height,
                depth_or_array_layers: 1,
            };
            gpu.device
                .create_texture_with_data(
                    &gpu.queue,
                    &wgpu::TextureDescriptor {
                        label: Some(label),
                        size,
                        mip_level_count: 1,
                        sample_count: 1,
                        dimension: wgpu::TextureDimension::D2,
                        format,
                        usage: wgpu::TextureUsages::TEXTURE_BINDING,
                        view_formats: &[],
                    },
                    wgpu::util::TextureDataOrder::LayerMajor,
                    &t.rgba,
                )
                .create_view(&Default::default())
        };
        let texture = upload(
            mesh.texture.as_ref().unwrap_or(&white),
            "comb.scalp.base_color",
            wgpu::TextureFormat::Rgba8UnormSrgb,
        );
        let normal_texture = upload(
            mesh.normal_texture.as_ref().unwrap_or(&flat),
            "comb.scalp.normal",
            wgpu::TextureFormat::Rgba8Unorm,
        );
        ScalpMesh {
            vertices,
            indices,
            index_count: mesh.indices.len() as u32,
            closed: winding.is_some(),
            bounds,
            texture,
            normal_texture,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A UV sphere as glTF exporters write it: seams and poles duplicated, the pole rows' triangles degenerate once merged.
    fn uv_sphere(rings: u32, segments: u32) -> (Vec<Vec3>, Vec<u32>) {
        let mut p = Vec::new();
        for r in 0..=rings {
            for s in 0..=segments {
                let (theta, phi) = (
                    std::f32::consts::PI * r as f32 / rings as f32,
                    std::f32::consts::TAU * (s % segments) as f32 / segments as f32,
                );
                let v = if r == 0 {
                    Vec3::Y
                } else if r == rings {
                    Vec3::NEG_Y
                } else {
                    Vec3::new(theta.sin() * phi.cos(), theta.cos(), -theta.sin() * phi.sin())
                };
                p.push(v);
            }
        }
        let mut idx = Vec::new();
        let at = |r: u32, s: u32| r * (segments + 1) + s;
        for r in 0..rings {
            for s in 0..segments {
                idx.extend([
                    at(r, s),
                    at(r + 1, s),
                    at(r + 1, s + 1),
                    at(r, s),
                    at(r + 1, s + 1),
                    at(r, s + 1),
                ]);
            }
        }
        (p, idx)
    }

    #[test]
    fn closed_meshes_and_their_winding_are_recognised() {
        let (p, idx) = uv_sphere(8, 12);
        assert_eq!(
            closed_winding(&p, &idx),
            Some(true),
            "counter-clockwise seen from outside"
        );
        let flipped: Vec<u32> = idx.chunks_exact(3).flat_map(|t| [t[0], t[2], t[1]]).collect();
        assert_eq!(closed_winding(&p, &flipped), Some(false));
        let open = &idx[..idx.len() / 2];
        assert_eq!(closed_winding(&p, open), None, "a hemisphere is open");
        let mut mixed = idx.clone();
        mixed.swap(7, 8);
        assert_eq!(closed_winding(&p, &mixed), None, "one triangle wound the other way");
        assert_eq!(closed_winding(&p, &[0, 1, 9999]), None, "an index past the vertices");
        assert_eq!(closed_winding(&[], &[]), None);
    }
}
