//! Output: a groom in, the render request it asks for (layers checked against its methods); a rendered frame in, its EXR parts, the files written atomically, and the `--timings` / `--explain` report out. Also the GPU memory estimate `comb check` prints.

use super::record::{Frame, Layer, Request};
use super::Renderer;
use crate::export::atomic;
use crate::export::deep::SCALP;
use crate::export::exr::{self, Part};
use crate::groom::mesh::MeshSize;
use crate::groom::schema::{Groom, TransparencyMethod};
use crate::groom::{GroomError, Scene};
use anyhow::Context;
use std::path::Path;

/// The render request a groom asks for (its layers were checked against its methods when it was loaded).
pub fn render_request(g: &Groom, floor: bool) -> Result<Request, GroomError> {
    let layers = crate::groom::outputs::requested(g).map_err(|message| GroomError::Invalid {
        file: "outputs.layers / --layers".into(),
        path: "outputs.layers".into(),
        message,
    })?;
    Ok(Request {
        width: g.outputs.width,
        height: g.outputs.height,
        layers,
        floor,
    })
}

/// Render one frame of a scene and write the EXR (and PNG, and the deep EXR when the `deep` layer is asked) atomically;
/// nothing is written on failure. `deep` is the deep file's path (default: [`deep_path`] of `output`).
pub fn render_to_files(
    renderer: &Renderer,
    scene: &Scene,
    request: &Request,
    output: &Path,
    png: Option<&Path>,
    deep: Option<&Path>,
) -> anyhow::Result<Frame> {
    let (prepared, interpolate_pass) = renderer.prepare(scene)?;
    let frame = renderer
        .render(&scene.loaded.groom, &prepared, request)?
        .with_prepare(interpolate_pass);
    let metadata = frame_metadata(&frame, scene, &renderer.gpu.info);
    let (parts, mut warnings) = frame_parts(&frame, scene);
    let (bytes, more) = exr::encode_with(&parts, &metadata, true)?;
    warnings.extend(more);
    let deep_bytes = encode_deep(&frame, scene.loaded.groom.outputs.deep_compression, &metadata)?;
    for w in warnings {
        eprintln!("warning: {w}");
    }
    let preview = match png {
        Some(_) => {
            let beauty = match frame.layer(&Layer::Beauty) {
                Some(b) => b.to_vec(),
                None => {
                    renderer
                        .render(
                            &scene.loaded.groom,
                            &prepared,
                            &Request {
                                layers: vec![Layer::Beauty],
                                floor: false,
                                ..request.clone()
                            },
                        )?
                        .layers
                        .remove(0)
                        .1
                }
            };
            Some(exr::png_preview(frame.width, frame.height, &beauty).map_err(|e| anyhow::anyhow!(e))?)
        }
        None => None,
    };
    let deep_file = deep.map(Path::to_path_buf).unwrap_or_else(|| deep_path(output));
    let mut files: Vec<(&Path, &[u8])> = vec![(output, &bytes)];
    if let (Some(path), Some(bytes)) = (png, &preview) {
        files.push((path, bytes));
    }
    if let Some(bytes) = &deep_bytes {
        files.push((&deep_file, bytes));
    }
    write_files(&files)?;
    Ok(frame)
}

/// Where the deep EXR of `output` goes when no path is given: `NAME.deep.exr` beside `NAME.exr`.
pub fn deep_path(output: &Path) -> std::path::PathBuf {
    let name = output
        .file_name()
        .map(|n| n.to_string_lossy().to_string())
        .unwrap_or_default();
    let stem = name
        .strip_suffix(".exr")
        .or_else(|| name.strip_suffix(".EXR"))
        .unwrap_or(&name);
    output.with_file_name(format!("{stem}.deep.exr"))
}

/// The deep EXR's bytes, when the frame asked for the `deep` layer.
pub fn encode_deep(
    frame: &Frame,
    compression: crate::groom::schema::DeepCompression,
    metadata: &exr::Metadata,
) -> anyhow::Result<Option<Vec<u8>>> {
    match (frame.plan.as_ref().is_some_and(|p| p.deep_layer), frame.deep()) {
        (true, Some(image)) => Ok(Some(crate::export::deep::encode(image, compression, metadata)?)),
        _ => Ok(None),
    }
}

/// The commit comb was built from (build.rs; "unknown" outside a git checkout).
pub const COMMIT: &str = env!("COMB_COMMIT");

/// What every EXR header of a frame says: the camera as OpenEXR's standard `worldToCamera` and `worldToNDC` (Imath's
/// row-vector m44f; camera space left-handed, +z the view direction; NDC (0, 0) the display window's top left and
/// (1, 1) its bottom right, as RenderMan and Arnold write them and Nuke reads them), `near` / `far` (the clip planes)
/// and `software`, and how
/// the frame was made: `comb/groom` (the groom file; a baked file names the groom it was baked from), `comb/version`,
/// `comb/commit`, `comb/adapter` and `comb/settings` (the whole groom as rendered, compact RON).
pub fn frame_metadata(frame: &Frame, scene: &Scene, adapter: &wgpu::AdapterInfo) -> exr::Metadata {
    use crate::export::exr::Attr;
    use glam::{Mat4, Vec4};
    let g = &scene.loaded.groom;
    let camera = crate::render::camera::Camera::orbit(&g.camera, frame.width, frame.height);
    let flip_z = Mat4::from_diagonal(Vec4::new(1.0, 1.0, -1.0, 1.0));
    let to_ndc = Mat4::from_cols(
        Vec4::new(0.5, 0.0, 0.0, 0.0),
        Vec4::new(0.0, -0.5, 0.0, 0.0),
        Vec4::new(0.0, 0.0, 1.0, 0.0),
        Vec4::new(0.5, 0.5, 0.0, 1.0),
    );
    // Imath's row-major storage of the row-vector matrix is glam's column-major array of the column-vector one.
    let world_to_camera = (flip_z * camera.view).to_cols_array();
    let world_to_ndc = (to_ndc * camera.proj * camera.view).to_cols_array();
    let groom_path = match &scene.loaded.origin {
        crate::groom::Origin::File(p) => std::fs::canonicalize(p)
            .unwrap_or_else(|_| p.clone())
            .display()
            .to_string(),
        crate::groom::Origin::Embedded => "<embedded grooms/hairball.ron>".to_string(),
    };
    let ascii = |s: String| {
        s.chars()
            .map(|c| if c.is_ascii() && !c.is_ascii_control() { c } else { '?' })
            .collect::<String>()
    };
    let settings = ron::to_string(g).unwrap_or_default();
    exr::Metadata(vec![
        ("worldToCamera".into(), Attr::M44(world_to_camera)),
        ("worldToNDC".into(), Attr::M44(world_to_ndc)),
        ("near".into(), Attr::F32(camera.near)),
        ("far".into(), Attr::F32(camera.far)),
        (
            "software".into(),
            Attr::Text(format!("comb {} ({})", env!("CARGO_PKG_VERSION"), COMMIT)),
        ),
        ("comb/groom".into(), Attr::Text(ascii(groom_path))),
        ("comb/version".into(), Attr::Text(env!("CARGO_PKG_VERSION").into())),
        ("comb/commit".into(), Attr::Text(COMMIT.into())),
        (
            "comb/adapter".into(),
            Attr::Text(ascii(format!(
                "{} ({:?}, {})",
                adapter.name, adapter.backend, adapter.driver_info
            ))),
        ),
        ("comb/settings".into(), Attr::Text(ascii(settings))),
    ])
}

/// EXR parts for a rendered frame: its flat layers, then its Cryptomatte layers (from the exact deep samples), and any
/// warnings (IDs past outputs.matte_ranks).
pub fn frame_parts(frame: &Frame, scene: &Scene) -> (Vec<Part>, Vec<String>) {
    let mut parts = exr_parts(frame);
    let mut warnings = Vec::new();
    if let Some(big) = parts.iter().find(|p| p.width > frame.width || p.height > frame.height) {
        warnings.push(format!(
            "part {} is {}x{}, larger than the image's {}x{}: OpenImageIO and Nuke read such multi-part files, Blender 5 cannot (it overruns its buffer); for Blender leave opacity.N out or render at least shadows.map_size pixels each way",
            big.name, big.width, big.height, frame.width, frame.height
        ));
    }
    let Some(deep) = &frame.deep_exact else {
        return (parts, warnings);
    };
    let g = &scene.loaded.groom;
    let per_guide = g.strands.drawn_per_guide() as usize;
    let guides = &scene.guides;
    let guide_of = |s: u32| -> usize {
        match &guides.blend {
            Some(b) if (s as usize) < b.count() => {
                let (w, i) = (b.weights[s as usize], b.guides[s as usize]);
                i[(0..w.len()).max_by(|&a, &c| w[a].total_cmp(&w[c])).unwrap_or(0)] as usize
            }
            _ => s as usize / per_guide.max(1),
        }
    };
    let group_of = |guide: usize| guides.group.get(guide).copied().unwrap_or(0);
    let ranks = g.outputs.matte_ranks as usize;
    for &layer in frame.plan.as_ref().map_or(&[][..], |p| &p.mattes[..]) {
        use crate::groom::outputs::Matte as M;
        let name = Layer::Matte(layer).name();
        let matte = match layer {
            M::Guide => {
                let mut names: Vec<String> = (0..guides.count()).map(|i| format!("guide_{i}")).collect();
                names.push("scalp".into());
                let scalp = names.len() - 1;
                crate::export::cryptomatte::matte(
                    &name,
                    deep,
                    &names,
                    |s| if s == SCALP { scalp } else { guide_of(s).min(scalp) },
                    ranks,
                )
            }
            M::Group => {
                let mut ids: Vec<u32> = (0..guides.count()).map(group_of).collect();
                ids.sort_unstable();
                ids.dedup();
                let mut names: Vec<String> = ids.iter().map(|i| format!("group_{i}")).collect();
                names.push("scalp".into());
                let scalp = names.len() - 1;
                crate::export::cryptomatte::matte(
                    &name,
                    deep,
                    &names,
                    |s| {
                        if s == SCALP {
                            scalp
                        } else {
                            ids.binary_search(&group_of(guide_of(s))).unwrap_or(scalp)
                        }
                    },
                    ranks,
                )
            }
            M::Strand => {
                let strands = guides.blend.as_ref().map_or(guides.count() * per_guide, |b| b.count());
                let mut names: Vec<String> = (0..strands)
                    .map(|s| format!("guide_{}/strand_{}", s / per_guide.max(1), s % per_guide.max(1)))
                    .collect();
                names.push("scalp".into());
                let scalp = names.len() - 1;
                crate::export::cryptomatte::matte(
                    &name,
                    deep,
                    &names,
                    |s| if s == SCALP { scalp } else { (s as usize).min(scalp) },
                    ranks,
                )
            }
        };
        if matte.truncated.0 > 0 {
            warnings.push(format!("{name}: {} pixels hold more IDs than outputs.matte_ranks = {ranks}; the most coverage one of them lost is {:.4}", matte.truncated.0, matte.truncated.1));
        }
        // The first part's header names every matte too: readers that take one header (Nuke's Cryptomatte) find it.
        let shared = matte.part.metadata.clone();
        parts.push(matte.part);
        parts[0].metadata.0.extend(shared.0);
    }
    (parts, warnings)
}

/// EXR parts for a rendered frame's flat layers.
pub fn exr_parts(frame: &Frame) -> Vec<Part> {
    frame
        .layers
        .iter()
        .filter_map(|(layer, pixels)| {
            let (w, h) = frame.size_of(layer);
            Some(match layer {
                Layer::Beauty | Layer::Peel(_) | Layer::Exact => Part::rgba(&layer.name(), w, h, pixels, true),
                Layer::Alpha => Part::single("alpha", w, h, "A", pixels.clone(), true),
                Layer::Depth => Part::single("depth", w, h, "Z", pixels.clone(), false),
                Layer::Shadow => Part::single("shadow", w, h, "Y", pixels.clone(), true),
                Layer::Opacity(_) => Part::single(&layer.name(), w, h, "A", pixels.clone(), false),
                Layer::Matte(_) | Layer::Deep => return None,
            })
        })
        .collect()
}

/// The `--timings` / `--explain` table.
pub fn pass_report(frame: &Frame, explain: bool) -> String {
    let mut out = String::new();
    if let (true, Some(plan)) = (explain, &frame.plan) {
        out += &plan.explain();
    }
    out += "pass              ms       x floor";
    if explain {
        out += "  why";
    }
    out += "\n";
    let floor = frame.floor_ms;
    let ratio = |ms: f64| {
        floor
            .map(|f| format!("{:>7.2}", ms / f.max(1e-9)))
            .unwrap_or_else(|| "      -".into())
    };
    for p in &frame.passes {
        out += &format!("{:<14} {:>9.2}  {}", p.name(), p.ms, ratio(p.ms));
        if explain {
            out += &format!("  {}", p.why);
        }
        out += "\n";
    }
    let total = frame.counted_ms();
    out += &format!(
        "{:<14} {:>9.2}  {}  (all passes but readback)\n",
        "frame",
        total,
        ratio(total)
    );
    if let Some(f) = floor {
        out += &format!(
            "{:<14} {:>9.2}     1.00  (bare flat-colour strips, same strands; not part of the frame)\n",
            "floor", f
        );
    }
    if let Some(plan) = &frame.plan {
        let lod = &plan.lod;
        out += &format!(
            "strands drawn  {} of {} ({} placement(s); lod: --explain says why)\n",
            lod.drawn(),
            lod.strands as u64 * lod.instances.len() as u64,
            lod.instances.len()
        );
        if let Some(hidden) = &frame.occluded {
            out += &format!(
                "occluded       {} of them wholly behind the scalp: the light's passes drew them, the camera's skipped them\n",
                hidden.iter().sum::<u64>()
            );
        }
    }
    out
}

/// Estimated memory of rendering a groom, in bytes, by buffer: what the renderer allocates on the device (on
/// lavapipe that is system memory too) for `guides` guides. The compute peel's per-pixel slots and layers, the light's
/// compute buffers and every colour target and read-back layer are counted. The compute peel's working memory per
/// strand vertex and the fixed cost of the device are calibrated against peak resident memory measured on lavapipe
/// (`/usr/bin/time -f %M comb render`, 1920x1080, depth_peel 3: 585 MB at 400 guides, 1.75 GB at 4,000, 2.49 GB at
/// 8,000; this estimate gives 0.69, 1.74 and 2.9 GB). A test keeps it within 10 % below and 3x above a measured peak.
///
/// `max_binding` is the device's largest storage binding when one is open (the fragment lists are capped at it); without
/// a device, [`ASSUMED_MAX_BINDING`].
pub fn gpu_memory_estimate(
    g: &Groom,
    guides: usize,
    looks_along: bool,
    scalp: MeshSize,
    max_binding: Option<u64>,
) -> Vec<(&'static str, u64)> {
    let strands = guides as u64 * g.strands.drawn_per_guide() as u64;
    let vertices = strands * g.strands.vertices as u64;
    let pixels = g.outputs.width as u64 * g.outputs.height as u64;
    // Colour and depth targets and their read-back, per pixel: the scalp's (28 B), then what the method adds.
    let per_pixel_targets = 28
        + match g.transparency.method {
            TransparencyMethod::DepthPeel => 28 * g.transparency.layers as u64,
            TransparencyMethod::WeightedBlended => 48,
            // The exact peel (on overflow): two layers' targets, one read back, the accumulator and the composite.
            TransparencyMethod::Exact => 72,
            _ => 0,
        };
    // Peel slots (8 B) and kept layers (8 B) per layer and pixel, when peeling in compute; fragment-list nodes (16 B),
    // as many as the budget asks and the device's binding holds.
    let per_method = match g.transparency.method {
        TransparencyMethod::DepthPeel => pixels * 16 * g.transparency.layers as u64,
        TransparencyMethod::Exact => {
            (pixels * 16 * g.transparency.exact_budget as u64).min(max_binding.unwrap_or(ASSUMED_MAX_BINDING))
        }
        _ => 0,
    };
    let map = (g.shadows.map_size.largest() as u64).pow(2);
    let shadow = if g.shadows.enabled {
        map * (4
            + 4
            + 8 * crate::render::shadow::layer_count(g).div_ceil(4) as u64
            + 4 * crate::render::shadow::layer_count(g) as u64)
    } else {
        0
    };
    vec![
        ("guides", guides as u64 * (48 + 16 * g.guides.control_points as u64)),
        (
            "strand vertices (position, tangent, transmittance and optical depth, colour)",
            vertices * (32 + 8 + 16),
        ),
        (
            "strand attributes (size, look)",
            strands * std::mem::size_of::<crate::gpu::types::StrandAttr>() as u64,
        ),
        (
            "strand vertices' own look (guides with a colour or roughness along them)",
            if looks_along {
                vertices * std::mem::size_of::<crate::gpu::types::VertexLook>() as u64
            } else {
                0
            },
        ),
        (
            "ribbon corners and working memory (compute raster)",
            vertices
                * if g.transparency.method == TransparencyMethod::DepthPeel {
                    COMPUTE_PEEL_BYTES_PER_VERTEX
                } else {
                    0
                },
        ),
        (
            "light's ribbon corners (compute raster)",
            if g.shadows.enabled {
                vertices / crate::render::shadow::vertex_step(g) as u64
                    * std::mem::size_of::<crate::gpu::types::WindowVertex>() as u64
            } else {
                0
            },
        ),
        ("device, pipelines and driver", DEVICE_BYTES),
        (
            "framebuffers (colour + depth per layer, read back)",
            pixels * per_pixel_targets,
        ),
        ("per-pixel peel slots or fragment lists", per_method),
        ("shadow maps (Z0, scalp, opacity; compute copies)", shadow),
        (
            "scalp mesh (CPU copies, GPU buffers, closest-point BVH)",
            scalp.vertices * SCALP_BYTES_PER_VERTEX + scalp.triangles * SCALP_BYTES_PER_TRIANGLE,
        ),
    ]
}

/// The scalp's memory per vertex: the mesh (position, normal, UV, material factor, textured, and with a normal map its
/// tangent and scale: up to 72 B), the interleaved upload (72 B) and its GPU buffer (72 B; lavapipe's are host memory).
const SCALP_BYTES_PER_VERTEX: u64 = 216;

/// The scalp's memory per triangle: the mesh's indices (12 B), the upload's wound copy and its GPU buffer (24 B), the
/// closest-point BVH (order, nodes and build centroids: about 40 B) and the closed-mesh test's sorted edges (24 B).
/// Measured (a 19.5M-triangle glTF of 2,900 instances, 400 guides at 640x360): peak 1,694 MiB, estimate 3,044 MiB.
const SCALP_BYTES_PER_TRIANGLE: u64 = 100;

/// The largest storage binding assumed without a device (wgpu adapters report at most 4 GiB).
pub const ASSUMED_MAX_BINDING: u64 = 4 << 30;

/// The compute peel's memory per strand vertex (window corners, 48 B, and what lavapipe allocates around its passes),
/// measured: see [`gpu_memory_estimate`].
const COMPUTE_PEEL_BYTES_PER_VERTEX: u64 = 150;

/// The device, its pipelines and the driver, measured on lavapipe.
const DEVICE_BYTES: u64 = 200 << 20;

/// Bytes of memory available to this process now (`MemAvailable`), when the system says.
pub fn available_memory() -> Option<u64> {
    let info = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = info.lines().find(|l| l.starts_with("MemAvailable:"))?;
    line.split_whitespace()
        .nth(1)?
        .parse::<u64>()
        .ok()
        .map(|kib| kib * 1024)
}

/// The 1-minute load average, on systems with /proc/loadavg (what else the machine was doing while something was timed).
pub fn load_average() -> Option<f32> {
    std::fs::read_to_string("/proc/loadavg")
        .ok()?
        .split_whitespace()
        .next()?
        .parse()
        .ok()
}

/// This process's peak resident memory so far, in bytes (`VmHWM` of /proc/self/status: the process's own address space
/// only; getrusage's maxrss also counts the parent's memory at the fork, so a child of a large process reads large).
pub fn peak_memory() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    line.split_whitespace()
        .nth(1)?
        .parse::<u64>()
        .ok()
        .map(|kib| kib * 1024)
}

/// Refuse, before anything is allocated, a groom whose render needs more memory than this machine has available or
/// images larger than the device draws: exit 2 naming the field, the need and the limit. `guides` is the guide count
/// (a baked file's own), `looks_along` whether they carry a colour or roughness along them (once read; false before);
/// with a `device`, its texture and binding limits are checked too.
pub fn preflight(
    g: &Groom,
    guides: usize,
    looks_along: bool,
    scalp: MeshSize,
    file: &str,
    device: Option<&crate::render::Gpu>,
) -> Result<(), GroomError> {
    let max_texture = device.map(|d| d.limits.max_texture_dimension_2d);
    let max_binding = device.map(|d| d.max_binding_bytes());
    let invalid = |path: &str, message: String| GroomError::Invalid {
        file: file.to_string(),
        path: path.into(),
        message,
    };
    if let Some(max) = max_texture {
        for (path, size) in [
            ("outputs.width", g.outputs.width),
            ("outputs.height", g.outputs.height),
            ("shadows.map_size", g.shadows.map_size.largest()),
        ] {
            if size > max {
                return Err(invalid(
                    path,
                    format!("{size} pixels is more than this device's largest texture ({max})"),
                ));
            }
        }
    }
    let estimate = gpu_memory_estimate(g, guides, looks_along, scalp, max_binding);
    let need: u64 = estimate.iter().map(|(_, b)| b).sum();
    if let Some(available) = available_memory() {
        if need > available {
            let gib = |b: u64| b as f64 / (1u64 << 30) as f64;
            let (largest, _) = estimate.into_iter().max_by_key(|(_, b)| *b).unwrap_or(("", 0));
            let field =
                if largest.starts_with("strand") || largest.starts_with("ribbon") || largest.starts_with("guides") {
                    "guides.count"
                } else if largest.starts_with("shadow") {
                    "shadows.map_size"
                } else if largest.starts_with("scalp") {
                    "scalp.mesh"
                } else {
                    "outputs.width"
                };
            return Err(invalid(field, format!("rendering needs about {:.1} GiB (most for {largest}), and this machine has {:.1} GiB available (`comb check` lists the estimate)", gib(need), gib(available))));
        }
    }
    Ok(())
}

/// [`preflight_strands`] for an input (a groom or a baked file), named as its origin.
pub fn preflight_strands_of(input: &crate::groom::Input) -> Result<(), GroomError> {
    let loaded = input.groom();
    preflight_strands(&loaded.groom, input.guide_count(), &loaded.origin.display_name())
}

/// Refuse, before interpolating, writing every strand on the CPU (`bake --strands`, `export-usd --strands`) when it
/// needs more memory than is available.
pub fn preflight_strands(g: &Groom, guides: usize, file: &str) -> Result<(), GroomError> {
    // Positions and tangents per vertex, then the written copy.
    let need = guides as u64 * g.strands.drawn_per_guide() as u64 * g.strands.vertices as u64 * (12 + 12 + 16);
    match available_memory() {
        Some(available) if need > available => Err(GroomError::Invalid {
            file: file.to_string(),
            path: "guides.count".into(),
            message: format!(
                "writing every strand needs about {:.1} GiB and this machine has {:.1} GiB available",
                need as f64 / (1u64 << 30) as f64,
                available as f64 / (1u64 << 30) as f64
            ),
        }),
        _ => Ok(()),
    }
}

/// Write a file atomically, creating its directory.
pub fn write_file(path: &Path, bytes: &[u8]) -> anyhow::Result<()> {
    write_files(&[(path, bytes)])
}

/// Write every file atomically, all or none (missing directories created, and removed again on failure).
pub fn write_files(files: &[(&Path, &[u8])]) -> anyhow::Result<()> {
    let names = files
        .iter()
        .map(|(p, _)| p.display().to_string())
        .collect::<Vec<_>>()
        .join(", ");
    atomic::write_all(files).with_context(|| format!("cannot write {names} (nothing was written)"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn guides_with_a_look_along_them_count_one_per_strand_vertex() {
        let g = Groom::default();
        let sum = |looks_along| -> u64 {
            gpu_memory_estimate(&g, 100, looks_along, MeshSize::default(), None)
                .iter()
                .map(|(_, b)| b)
                .sum()
        };
        let vertices = 100 * g.strands.drawn_per_guide() as u64 * g.strands.vertices as u64;
        let look = std::mem::size_of::<crate::gpu::types::VertexLook>() as u64;
        assert_eq!(sum(true) - sum(false), vertices * look);
    }
}
