// Exact transparency resolve: per-pixel fragment lists (premultiplied colour, depth) + the scalp colour in, every pixel's fragments sorted by depth and composited front to back over the scalp out.
// Lists longer than MAX_PER_PIXEL (fragment_lists.rs MAX_PER_PIXEL) set `overflow`; the frame then sorts on the CPU, never returning a truncated reference.

struct FragmentNode {
    color: vec2<u32>,
    depth: f32,
    next: u32,
}

struct ResolveParams {
    width: u32,
    height: u32,
    capacity: u32,
    _pad0: u32,
}

const MAX_PER_PIXEL: u32 = 32u;

@group(0) @binding(0) var<uniform> resolve: ResolveParams;
@group(0) @binding(1) var<storage, read> heads: array<u32>;
@group(0) @binding(2) var<storage, read> nodes: array<FragmentNode>;
@group(0) @binding(3) var scalp_color: texture_2d<f32>;
@group(0) @binding(4) var<storage, read_write> resolved: array<vec4<f32>>;
@group(0) @binding(5) var<storage, read_write> overflow: atomic<u32>;

@compute @workgroup_size(8, 8)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    if (id.x >= resolve.width || id.y >= resolve.height) {
        return;
    }
    let pixel = id.y * resolve.width + id.x;
    let base = textureLoad(scalp_color, vec2<i32>(i32(id.x), i32(id.y)), 0);
    if (heads[pixel] == 0u) {
        // Most pixels hold no hair: skip the (zero-initialised) sort arrays entirely.
        resolved[pixel] = base;
        return;
    }
    var depth: array<f32, MAX_PER_PIXEL>;
    var color: array<vec4<f32>, MAX_PER_PIXEL>;
    var n = 0u;
    var node = heads[pixel];
    loop {
        if (node == 0u || node > resolve.capacity) {
            break;
        }
        if (n == MAX_PER_PIXEL) {
            atomicAdd(&overflow, 1u);
            break;
        }
        let f = nodes[node];
        // Insertion sort, nearest first.
        var i = n;
        loop {
            if (i == 0u || depth[i - 1u] <= f.depth) {
                break;
            }
            depth[i] = depth[i - 1u];
            color[i] = color[i - 1u];
            i -= 1u;
        }
        depth[i] = f.depth;
        color[i] = vec4<f32>(unpack2x16float(f.color.x), unpack2x16float(f.color.y));
        n += 1u;
        node = f.next;
    }
    var acc = vec4<f32>(0.0);
    for (var i = 0u; i < n; i++) {
        acc += (1.0 - acc.a) * color[i];
    }
    resolved[pixel] = acc + (1.0 - acc.a) * base;
}
