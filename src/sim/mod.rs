//! The moving head and the guide dynamics, above the renderer: a baked scene and a frame in; the scene posed at that
//! frame (the scalp mesh and the styled guides carried by the head: the glTF's node animation under `scalp.translate` /
//! `scalp.rotate`, or the simulated guides) out. `sdf` builds the scalp's signed distance field, `run` advances a
//! simulation frame by frame (on the GPU through render/passes/simulate.rs, or on the CPU twin, twin/simulate.rs),
//! `cache` writes and reads a simulation cache (time-sampled BasisCurves: USD's crate format through `usdc` and
//! `usdc_read`, or USDA).

pub mod cache;
pub mod run;
pub mod sdf;
pub mod usdc;
pub mod usdc_read;

use crate::groom::mesh::Mesh;
use crate::groom::schema::Groom;
use crate::groom::{GuideSet, Scene};
use crate::twin::simulate::Rest;
pub use crate::twin::simulate::Rigid;
use glam::Vec3;

/// The head's transform a groom (of one frame) states: `scalp.translate` / `scalp.rotate` alone (a render without
/// `--frames`, which shows the mesh as its file poses it).
pub fn head(groom: &Groom) -> Rigid {
    Rigid::from_euler_deg(groom.scalp.translate, groom.scalp.rotate)
}

/// The head's transform at frame `f` (which may fall between frames): the scalp's glTF node animation at
/// `f / dynamics.fps` seconds (`scalp.animation`), then `frame_groom`'s `scalp.translate` / `scalp.rotate` on top
/// (`p_world = G (A p)`, G the groom's transform, A the animation's).
pub fn head_at(mesh: &Mesh, frame_groom: &Groom, f: f64) -> Rigid {
    let groom = head(frame_groom);
    let Some(anim) = mesh.animation.as_deref() else {
        return groom;
    };
    let m = anim.motion_at(crate::groom::node_animation::seconds(f, frame_groom.dynamics.fps));
    let a = Rigid {
        rotation: m.rotation.as_quat(),
        translation: m.translation.as_vec3(),
    };
    compose(&groom, &a)
}

/// `outer` after `inner`: `p -> outer(inner(p))`.
pub fn compose(outer: &Rigid, inner: &Rigid) -> Rigid {
    Rigid {
        rotation: (outer.rotation * inner.rotation).normalize(),
        translation: outer.rotation * inner.translation + outer.translation,
    }
}

/// A mesh carried by `head` (positions, normals and the normal map's tangents).
pub fn pose_mesh(mesh: &Mesh, head: &Rigid) -> Mesh {
    let mut m = mesh.clone();
    m.positions.iter_mut().for_each(|p| *p = head.point(*p));
    m.normals
        .iter_mut()
        .for_each(|n| *n = (head.rotation * *n).normalize_or_zero());
    m.tangents
        .iter_mut()
        .for_each(|t| *t = (head.rotation * t.truncate()).normalize_or_zero().extend(t.w));
    m
}

/// Guides carried by `head` (roots, normals, points); `points` replaces the carried points (world space, from a
/// simulation or a cache) when given and of the right length.
pub fn pose_guides(guides: &GuideSet, head: &Rigid, points: Option<&[Vec3]>) -> GuideSet {
    let mut g = guides.clone();
    g.roots.iter_mut().for_each(|p| *p = head.point(*p));
    g.normals
        .iter_mut()
        .for_each(|n| *n = (head.rotation * *n).normalize_or_zero());
    match points {
        Some(p) if p.len() == g.points.len() => g.points.copy_from_slice(p),
        _ => g.points.iter_mut().for_each(|p| *p = head.point(*p)),
    }
    if let Some(blend) = g.blend.as_mut() {
        blend.roots.iter_mut().for_each(|p| *p = head.point(*p));
        blend
            .normals
            .iter_mut()
            .for_each(|n| *n = (head.rotation * *n).normalize_or_zero());
    }
    g
}

/// The scene of a frame: the baked `scene` (head frame) with the groom `frame_groom`, posed by the head transform `h`
/// ([`head_at`], or [`head`] for the groom as written) and, when given, the simulated points.
pub fn pose(scene: &Scene, frame_groom: &Groom, h: &Rigid, points: Option<&[Vec3]>) -> Scene {
    let h = *h;
    Scene {
        loaded: crate::groom::load::LoadedGroom {
            groom: frame_groom.clone(),
            origin: scene.loaded.origin.clone(),
        },
        mesh: if h.is_identity() {
            scene.mesh.clone()
        } else {
            pose_mesh(&scene.mesh, &h)
        },
        guides: if h.is_identity() && points.is_none() {
            scene.guides.clone()
        } else {
            pose_guides(&scene.guides, &h, points)
        },
        import: scene.import.clone(),
        style: scene.style.clone(),
    }
}

/// The styled guides as the simulation's rest pose (head frame), every vertex but the root pushed out of the field by
/// the margin (the bake's collision leaves a few inside a concave scalp's creases) with its segment lengths kept (a
/// few rounds of push and follow the leader), and each point's clearance (what collision keeps it from the scalp).
pub fn rest_pose(guides: &GuideSet, sdf: &crate::twin::simulate::Sdf, margin: f32) -> Rest {
    let n = guides.control_points as usize;
    let mut points = guides.points.clone();
    if !sdf.is_empty() && n > 0 {
        for g in 0..guides.count() {
            let chain = &mut points[g * n..(g + 1) * n];
            let lengths: Vec<f32> = chain.windows(2).map(|w| (w[1] - w[0]).length()).collect();
            for _round in 0..PUSH_ROUNDS {
                for i in 1..n {
                    let mut x = chain[i];
                    let depth = margin - sdf.distance(x);
                    if depth > 0.0 {
                        x += sdf.gradient(x) * depth;
                    }
                    let dir = (x - chain[i - 1]).normalize_or_zero();
                    chain[i] = if dir == Vec3::ZERO {
                        x
                    } else {
                        chain[i - 1] + dir * lengths[i - 1]
                    };
                }
            }
        }
    }
    let clearance = points
        .iter()
        .map(|p| {
            if sdf.is_empty() {
                margin
            } else {
                sdf.distance(*p).min(margin)
            }
        })
        .collect();
    Rest {
        points_per_guide: guides.control_points,
        points,
        normals: guides.normals.clone(),
        clearance,
    }
}

/// Rounds of push-out and follow the leader that settle the rest pose outside the scalp.
const PUSH_ROUNDS: usize = 6;

/// Where a frame's guide points come from.
pub enum Motion {
    /// The styled pose carried by the head (dynamics off, no cache).
    Styled,
    /// Simulated from the start frame.
    Simulated(Box<run::Simulation>),
    /// Read from `dynamics.cache`.
    Cache(cache::Cache),
}

/// The cache a groom names, resolved against its file.
pub fn cache_path(loaded: &crate::groom::load::LoadedGroom) -> Option<std::path::PathBuf> {
    let p = loaded.groom.dynamics.cache.as_ref()?;
    Some(loaded.origin.resolve(p).unwrap_or_else(|| std::path::PathBuf::from(p)))
}

/// The cache `dynamics.cache` names, opened and checked against the scene's guides (None without one): a missing,
/// foreign or mismatched cache is bad input (exit 2), like a missing mesh. Checked: its curve and point counts, and
/// its first frame's roots against the scene's guide roots carried by that frame's head (a cache of another groom with the
/// same counts puts its roots elsewhere).
pub fn open_cache(scene: &Scene) -> Result<Option<cache::Cache>, crate::groom::GroomError> {
    let Some(path) = cache_path(&scene.loaded) else {
        return Ok(None);
    };
    let bad = |message: String| crate::groom::GroomError::Invalid {
        file: scene.loaded.origin.display_name(),
        path: "dynamics.cache".into(),
        message,
    };
    let c = cache::Cache::open(&path).map_err(|e| bad(e.to_string()))?;
    let guides = &scene.guides;
    let per = guides.control_points as usize;
    if c.points != guides.points.len()
        || c.shape
            .is_some_and(|s| s.guides != guides.count() || s.points_per_guide != per)
    {
        let held = match c.shape {
            Some(s) => format!("{} curves of {} points", s.guides, s.points_per_guide),
            None => format!("{} points per frame", c.points),
        };
        return Err(bad(format!(
            "{}: {held}, the groom's guides are {} of {per} points (simulated from another groom?)",
            path.display(),
            guides.count(),
        )));
    }
    let first = c.frame(c.first).map_err(|e| bad(e.to_string()))?;
    let h = head(&crate::groom::animation::at_frame(&scene.loaded.groom, c.first));
    let (lo, hi) = scene.mesh.bounds();
    let tolerance = 1e-4 * (hi - lo).max_element().max(1e-3);
    if per > 0 {
        for g in 0..guides.count() {
            let at = first[g * per];
            let want = h.point(guides.points[g * per]);
            if (at - want).length() > tolerance {
                return Err(bad(format!(
                    "{}: frame {}'s guide {g} is rooted at ({}, {}, {}), the groom's at ({}, {}, {}) (simulated from another groom, or the groom changed since?)",
                    path.display(),
                    c.first,
                    at.x,
                    at.y,
                    at.z,
                    want.x,
                    want.y,
                    want.z
                )));
            }
        }
    }
    Ok(Some(c))
}

impl Motion {
    /// The motion of `scene` under its groom: the cache when `dynamics.cache` is set, a simulation when
    /// `dynamics.enabled`, else the styled pose.
    pub fn new(scene: &Scene, gpu: Option<&crate::render::Gpu>) -> anyhow::Result<Motion> {
        if let Some(c) = open_cache(scene)? {
            return Ok(Motion::Cache(c));
        }
        if scene.loaded.groom.dynamics.enabled {
            return Ok(Motion::Simulated(Box::new(run::Simulation::new(
                scene,
                &scene.loaded.groom,
                gpu,
            )?)));
        }
        Ok(Motion::Styled)
    }

    /// The guide points of frame `f` (world space), None for the styled pose.
    pub fn points(&mut self, gpu: Option<&crate::render::Gpu>, f: u32) -> anyhow::Result<Option<Vec<Vec3>>> {
        Ok(match self {
            Motion::Styled => None,
            Motion::Simulated(sim) => Some(sim.advance_to(gpu, f)?),
            Motion::Cache(c) => Some(c.frame(f)?),
        })
    }

    /// Frames the simulation has stepped so far (resets included; 0 for a cache or the styled pose).
    pub fn simulated_frames(&self) -> u64 {
        match self {
            Motion::Simulated(sim) => sim.frames_stepped,
            _ => 0,
        }
    }

    /// True when frames must be posed (and prepared) one by one: the guides move, or the frame's head `h` ([`head_at`]).
    pub fn moves(&self, h: &Rigid) -> bool {
        !matches!(self, Motion::Styled) || !h.is_identity()
    }
}

/// What [`simulate_to_cache`] did.
#[derive(Clone, Debug, Default)]
pub struct CacheReport {
    /// Frames written.
    pub frames: usize,
    /// Frames simulated before the first written one (from animation.start_frame).
    pub warm_up: u32,
    /// Time simulating, ms.
    pub simulate_ms: f64,
    /// Time writing, ms.
    pub write_ms: f64,
}

/// Simulate frames `first..=last` of a baked scene (head frame; its groom with its animation) and write them to a
/// cache at `path`: the simulated guides when `dynamics.enabled`, else the styled guides carried by the head.
pub fn simulate_to_cache(
    scene: &Scene,
    first: u32,
    last: u32,
    gpu: Option<&crate::render::Gpu>,
    path: &std::path::Path,
) -> anyhow::Result<CacheReport> {
    let base = &scene.loaded.groom;
    let t = std::time::Instant::now();
    let mut sim = if base.dynamics.enabled {
        Some(run::Simulation::new(scene, base, gpu)?)
    } else {
        None
    };
    let mut frames = Vec::with_capacity((last - first + 1) as usize);
    for f in first..=last {
        let points = match sim.as_mut() {
            Some(sim) => sim.advance_to(gpu, f)?,
            None => {
                let h = head_at(&scene.mesh, &crate::groom::animation::at_frame(base, f), f as f64);
                scene.guides.points.iter().map(|&p| h.point(p)).collect()
            }
        };
        frames.push(points);
    }
    let simulate_ms = t.elapsed().as_secs_f64() * 1e3;
    let t = std::time::Instant::now();
    let guides = scene.guides.count();
    let widths: Vec<f32> = (0..guides)
        .map(|g| scene.guides.radius_of(g, base.strands.radius))
        .collect();
    let shape = cache::Shape {
        guides,
        points_per_guide: scene.guides.control_points as usize,
    };
    cache::write(path, first, &frames, shape, &widths, base.dynamics.fps)?;
    Ok(CacheReport {
        frames: frames.len(),
        warm_up: first.saturating_sub(base.animation.start_frame.saturating_add(1)),
        simulate_ms,
        write_ms: t.elapsed().as_secs_f64() * 1e3,
    })
}
