//! Frame sequences in one process: a groom (or baked file), a frame list and output patterns in; every frame's EXR (and PNG) written atomically with a "finished" marker, complete frames skipped, and what was reused between frames out.
//!
//! Frame f is a pure function of (groom, f): its groom is [`animation::at_frame`], and the work that does not depend
//! on what changed since the previous frame is kept, exactly as the viewer's stages do (bake > interpolate > render):
//! the guides are baked once while the guide fields stay the same, the strands interpolated once while the strand
//! fields stay the same, and a turntable or an orbiting light only re-renders. Each EXR part carries the text
//! attribute [`TAG`] = [`frame_key`]: the frame number and a hash of the frame's groom. A frame is complete when its
//! EXR decodes whole and its marker matches (and its PNG, when asked for, decodes); such frames are skipped unless
//! `force`. Outputs are written by export::atomic (temp + rename), so a killed run leaves no partial frame.
//! Encoding and writing a frame runs on a second thread while the next frame renders.

use super::frames::Pattern;
use crate::export::exr;
use crate::groom::animation;
use crate::groom::load::{self, LoadedGroom};
use crate::groom::schema::Groom;
use crate::groom::{self, GroomError, Input, Scene};
use crate::render::output::{frame_metadata, frame_parts, render_request, write_files};
use crate::render::{Layer, Renderer, Request, SceneGpu};
use crate::twin::interpolate::InterpolateParams;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The EXR attribute that marks a finished frame.
pub const TAG: &str = "comb.frame";

/// Where a sequence's frames go.
#[derive(Clone, Debug)]
pub struct Outputs {
    /// The EXR of each frame.
    pub exr: Pattern,
    /// The sRGB PNG preview of each frame, when asked for.
    pub png: Option<Pattern>,
}

impl Outputs {
    /// The files of frame `f`.
    pub fn paths(&self, f: u32) -> (PathBuf, Option<PathBuf>) {
        (self.exr.path(f), self.png.as_ref().map(|p| p.path(f)))
    }
}

/// What happened to one frame.
#[derive(Clone, Debug, PartialEq)]
pub enum Done {
    /// Rendered and written.
    Rendered {
        /// The frame.
        frame: u32,
        /// Its render time (the frame's passes and read-back), ms.
        render_ms: f64,
        /// The time to encode and write it, ms.
        write_ms: f64,
    },
    /// Its outputs were already complete.
    Skipped {
        /// The frame.
        frame: u32,
    },
}

/// What a sequence did.
#[derive(Clone, Debug, Default)]
pub struct Report {
    /// Frames rendered, in order.
    pub rendered: Vec<u32>,
    /// Frames skipped because they were complete.
    pub skipped: Vec<u32>,
    /// Times the guides were baked (or read from a baked file) and uploaded.
    pub bakes: usize,
    /// Times the strands were interpolated.
    pub prepares: usize,
    /// Wall time of baking, ms.
    pub bake_ms: f64,
    /// Wall time of uploading and interpolating, ms.
    pub prepare_ms: f64,
    /// Each rendered frame's render time (passes + read-back), ms.
    pub render_ms: Vec<f64>,
    /// Each rendered frame's encode + write time (on the writer thread), ms.
    pub write_ms: Vec<f64>,
    /// Wall time of the whole sequence, ms.
    pub total_ms: f64,
    /// Frames the guide simulation stepped (those before the first rendered one included; 0 from a cache).
    pub simulated_frames: u64,
    /// Frames whose guides were read from `dynamics.cache`.
    pub cache_reads: usize,
}

/// The marker of frame `f` rendered from the frame's groom `g`: `frame F groom HASH` (FNV-1a 64 of its RON).
pub fn frame_key(g: &Groom, f: u32) -> String {
    format!(
        "frame {f} groom {:016x}",
        groom::baked::fnv1a64(load::to_ron(g).as_bytes())
    )
}

/// The groom of frame `f`, validated (an orbit can carry the light past its range): errors name the groom and frame.
pub fn frame_groom(base: &LoadedGroom, f: u32) -> Result<Groom, GroomError> {
    let g = animation::at_frame(&base.groom, f);
    let name = base.origin.display_name();
    load::validate(&g, &|_| format!("{name} at frame {f} (animated)"))?;
    Ok(g)
}

/// Whether a frame's outputs are there and finished.
#[derive(Clone, Debug, PartialEq)]
pub enum State {
    /// No EXR.
    Missing,
    /// The EXR decodes whole, carries this frame's marker, and the PNG (if asked for) decodes.
    Complete,
    /// There, but not this frame finished: why.
    Incomplete(String),
}

/// Read a frame's outputs back and say whether they are complete for `key`.
pub fn frame_state(exr_path: &Path, png: Option<&Path>, key: &str) -> State {
    let bytes = match groom::read::read_regular(exr_path, groom::read::MAX_EXR_BYTES) {
        Ok(b) => b,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return State::Missing,
        Err(e) => return State::Incomplete(format!("cannot read it: {e}")),
    };
    match exr::decode_tag(&bytes, TAG) {
        Err(e) => return State::Incomplete(format!("does not decode: {e}")),
        Ok(None) => return State::Incomplete(format!("has no `{TAG}` marker (not written by a comb frame range)")),
        Ok(Some(found)) if found != key => {
            return State::Incomplete(format!("is `{found}`, this frame is `{key}` (the groom changed)"))
        }
        Ok(Some(_)) => {}
    }
    if let Some(png) = png {
        match groom::read::read_regular(png, groom::read::MAX_EXR_BYTES) {
            Ok(b) if image::load_from_memory_with_format(&b, image::ImageFormat::Png).is_ok() => {}
            Ok(_) => return State::Incomplete(format!("{}: does not decode as PNG", png.display())),
            Err(e) => return State::Incomplete(format!("{}: {e}", png.display())),
        }
    }
    State::Complete
}

/// True when `b`'s strands are what `a`'s interpolation made (its parameters and the bounds prepare derives).
fn same_strands(a: &Groom, b: &Groom) -> bool {
    let (sa, sb) = (&a.strands, &b.strands);
    InterpolateParams::from_groom(a) == InterpolateParams::from_groom(b)
        && (sa.spread, sa.noise_amplitude, sa.radius) == (sb.spread, sb.noise_amplitude, sb.radius)
}

/// The calling thread at the lowest CPU priority (nice 19, this thread only): encoding a frame takes the cycles the
/// renderer leaves, instead of slowing the next frame's render on a machine whose cores it keeps busy.
fn lower_priority() {
    // SAFETY: gettid and setpriority have no memory preconditions; on Linux a thread id names one thread here.
    unsafe {
        let tid = libc::syscall(libc::SYS_gettid) as libc::id_t;
        libc::setpriority(libc::PRIO_PROCESS, tid, 19);
    }
}

/// One rendered frame on its way to the writer thread.
struct Encoded {
    frame: u32,
    render_ms: f64,
    image: crate::render::Frame,
    /// The EXR's parts (flat layers and Cryptomatte mattes) and every header's metadata (the frame's marker included).
    parts: Vec<exr::Part>,
    metadata: exr::Metadata,
    /// The deep file's compression (outputs.deep_compression of this frame's groom).
    deep_compression: crate::groom::schema::DeepCompression,
    /// The beauty layer for the PNG when the EXR does not hold it.
    extra_beauty: Option<Vec<f32>>,
}

/// Encode and write one frame, all files or none.
fn write_frame(out: &Outputs, e: Encoded) -> anyhow::Result<Done> {
    let t = Instant::now();
    let (bytes, warnings) = exr::encode_with(&e.parts, &e.metadata, false)?;
    for w in warnings {
        eprintln!("warning: frame {}: {w}", e.frame);
    }
    let deep = crate::render::output::encode_deep(&e.image, e.deep_compression, &e.metadata)?;
    let (exr_path, png_path) = out.paths(e.frame);
    let deep_path = crate::render::output::deep_path(&exr_path);
    let beauty = e.extra_beauty.as_deref().or_else(|| e.image.layer(&Layer::Beauty));
    let preview = match (&png_path, beauty) {
        (Some(_), Some(beauty)) => {
            Some(exr::png_preview(e.image.width, e.image.height, beauty).map_err(|m| anyhow::anyhow!(m))?)
        }
        _ => None,
    };
    let mut files: Vec<(&Path, &[u8])> = vec![(&exr_path, &bytes)];
    if let (Some(p), Some(b)) = (&png_path, &preview) {
        files.push((p, b));
    }
    if let Some(b) = &deep {
        files.push((&deep_path, b));
    }
    write_files(&files)?;
    Ok(Done::Rendered {
        frame: e.frame,
        render_ms: e.render_ms,
        write_ms: t.elapsed().as_secs_f64() * 1e3,
    })
}

/// Render `frames` of `input` to `out`, in the order given, skipping complete frames unless `force`. `on_frame` hears
/// of every frame as it is skipped or written.
pub fn render_sequence(
    renderer: &Renderer,
    input: Input,
    frames: &[u32],
    out: &Outputs,
    force: bool,
    on_frame: &(dyn Fn(&Done) + Sync),
) -> anyhow::Result<Report> {
    let start = Instant::now();
    let base = input.groom().clone();
    let mut report = Report::default();
    let (tx, rx) = std::sync::mpsc::sync_channel::<Encoded>(1);
    std::thread::scope(|s| -> anyhow::Result<()> {
        let writer = s.spawn(move || -> anyhow::Result<Vec<Done>> {
            lower_priority();
            let mut done = Vec::new();
            for e in rx {
                let d = write_frame(out, e)?;
                on_frame(&d);
                done.push(d);
            }
            Ok(done)
        });
        let rendered = (|| -> anyhow::Result<()> {
            let mut current: Option<(Scene, SceneGpu)> = None;
            // The guides' motion (simulation or cache), made again whenever the guides are baked again.
            let mut motion: Option<crate::sim::Motion> = None;
            let mut posed_last = false;
            for &f in frames {
                let g = frame_groom(&base, f)?;
                let key = frame_key(&g, f);
                let (exr_path, png_path) = out.paths(f);
                if !force && frame_state(&exr_path, png_path.as_deref(), &key) == State::Complete {
                    report.skipped.push(f);
                    on_frame(&Done::Skipped { frame: f });
                    continue;
                }
                let rebake = current
                    .as_ref()
                    .is_none_or(|(scene, _)| !groom::same_guides(&scene.loaded.groom, &g));
                if rebake {
                    motion = None;
                }
                let reprepare = rebake
                    || posed_last
                    || current
                        .as_ref()
                        .is_some_and(|(scene, _)| !same_strands(&scene.loaded.groom, &g));
                let mut scene = match current.take() {
                    Some((scene, prepared)) if !rebake => {
                        current = Some((scene, prepared));
                        None
                    }
                    _ => {
                        let t = Instant::now();
                        let loaded = LoadedGroom {
                            groom: g.clone(),
                            origin: base.origin.clone(),
                        };
                        let frame_input = match &input {
                            Input::Baked(baked, guides) if groom::same_guides(&baked.groom, &g) => {
                                Input::Baked(loaded, guides.clone())
                            }
                            _ => Input::Groom(loaded),
                        };
                        let scene = groom::scene(frame_input)?;
                        report.bakes += 1;
                        report.bake_ms += t.elapsed().as_secs_f64() * 1e3;
                        Some(scene)
                    }
                };
                // The head's pose and the guides' motion: a moving frame is posed and prepared on its own.
                let unposed = scene
                    .as_ref()
                    .or(current.as_ref().map(|(s, _)| s))
                    .expect("a scene is baked or kept");
                if motion.is_none() {
                    motion = Some(crate::sim::Motion::new(unposed, Some(&renderer.gpu))?);
                }
                let head = crate::sim::head_at(&unposed.mesh, &g, f as f64);
                let moves = motion.as_ref().is_some_and(|m| m.moves(&head));
                let posed_scene = if moves {
                    let m = motion.as_mut().expect("made above");
                    let stepped = m.simulated_frames();
                    let points = m.points(Some(&renderer.gpu), f)?;
                    report.simulated_frames += m.simulated_frames() - stepped;
                    report.cache_reads += usize::from(matches!(m, crate::sim::Motion::Cache(_)));
                    Some(crate::sim::pose(unposed, &g, &head, points.as_deref()))
                } else {
                    None
                };
                if reprepare || moves {
                    let mut scene = scene
                        .take()
                        .or_else(|| current.take().map(|(s, _)| s))
                        .expect("a scene is baked or kept");
                    scene.loaded.groom = g.clone();
                    let t = Instant::now();
                    let prepared = renderer.prepare(posed_scene.as_ref().unwrap_or(&scene))?.0;
                    report.prepares += 1;
                    report.prepare_ms += t.elapsed().as_secs_f64() * 1e3;
                    current = Some((scene, prepared));
                }
                posed_last = moves;
                let (scene, prepared) = current.as_mut().expect("prepared above");
                scene.loaded.groom = g.clone();
                let scene: &Scene = posed_scene.as_ref().unwrap_or(scene);
                let request = render_request(&g, false)?;
                let t = Instant::now();
                let frame = renderer.render(&g, prepared, &request)?;
                let extra_beauty = match (&out.png, frame.layer(&Layer::Beauty)) {
                    (Some(_), None) => Some(
                        renderer
                            .render(
                                &g,
                                prepared,
                                &Request {
                                    layers: vec![Layer::Beauty],
                                    floor: false,
                                    ..request.clone()
                                },
                            )?
                            .layers
                            .remove(0)
                            .1,
                    ),
                    _ => None,
                };
                let render_ms = t.elapsed().as_secs_f64() * 1e3;
                report.rendered.push(f);
                report.render_ms.push(render_ms);
                let (parts, warnings) = frame_parts(&frame, scene);
                for w in warnings {
                    eprintln!("warning: frame {f}: {w}");
                }
                let metadata = frame_metadata(&frame, scene, &renderer.gpu.info).text(TAG, key);
                let encoded = Encoded {
                    frame: f,
                    render_ms,
                    image: frame,
                    parts,
                    metadata,
                    deep_compression: g.outputs.deep_compression,
                    extra_beauty,
                };
                if tx.send(encoded).is_err() {
                    break; // the writer stopped on an error: it is reported below
                }
            }
            Ok(())
        })();
        drop(tx);
        let written = writer
            .join()
            .map_err(|_| anyhow::anyhow!("the frame writer thread panicked"))?;
        let done = written?;
        rendered?;
        report.write_ms = done
            .iter()
            .filter_map(|d| {
                if let Done::Rendered { write_ms, .. } = d {
                    Some(*write_ms)
                } else {
                    None
                }
            })
            .collect();
        Ok(())
    })?;
    report.total_ms = start.elapsed().as_secs_f64() * 1e3;
    Ok(report)
}
