//! The per-pixel fragment lists both exact paths draw into (fragment_lists.rs's `exact.lists`, deep.rs's `deep.lists`): an image size and a node capacity (or fragments per pixel) in; zeroed head, node and count buffers out. Below both, so deep.rs needs nothing of the resolve, and fragment_lists.rs reaches deep.rs only for its CPU sort (`deep::gather`).

use crate::render::context::Gpu;

/// Bytes of one list node (packed RGBA half, depth, next).
pub const NODE_BYTES: u64 = 16;

/// The per-pixel lists of one frame.
pub struct FragmentLists {
    /// Head node per pixel (0 = empty).
    pub heads: wgpu::Buffer,
    /// The nodes.
    pub nodes: wgpu::Buffer,
    /// Nodes appended (may exceed capacity: that is the overflow signal).
    pub count: wgpu::Buffer,
    /// Node capacity.
    pub capacity: u32,
}

impl FragmentLists {
    /// Allocate zeroed lists for a `w x h` image with `budget` fragments per pixel.
    pub fn with_budget(gpu: &Gpu, w: u32, h: u32, budget: u32) -> FragmentLists {
        Self::with_capacity(
            gpu,
            w,
            h,
            (w as u64 * h as u64 * budget as u64).min(Self::max_nodes(gpu)) as u32,
        )
    }

    /// The most nodes one binding of this device holds.
    pub fn max_nodes(gpu: &Gpu) -> u64 {
        (gpu.max_binding_bytes() / NODE_BYTES - 1).min(u32::MAX as u64 - 1)
    }

    /// Allocate zeroed lists for a `w x h` image with room for `capacity` nodes.
    pub fn with_capacity(gpu: &Gpu, w: u32, h: u32, capacity: u32) -> FragmentLists {
        let pixels = w as u64 * h as u64;
        let zeroed = |label, size: u64| {
            gpu.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size,
                usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
                mapped_at_creation: false, // wgpu zero-initialises buffers
            })
        };
        FragmentLists {
            heads: zeroed("comb.exact.heads", pixels * 4),
            nodes: zeroed("comb.exact.nodes", (capacity as u64 + 1) * NODE_BYTES),
            count: zeroed("comb.exact.count", 4),
            capacity,
        }
    }
}
