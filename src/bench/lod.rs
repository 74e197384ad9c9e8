//! The `lod` suite: the bench's sizes, groom and overrides in; timed cases (the groom and grooms/suzanne_long.ron at 1x..16x their own camera distance with `lod.mode` auto and off, exact transparency at 8x, a view with half the hair outside the frame with culling on and off and the light's frustum fitted or the whole cone, the own view (and suzanne_long's front) with occlusion culling on and off, the ancestor's own shot with 4096² and 1024² maps, fitted or not, and auto maps), what each frame drew (its plan's `lod`), and every auto frame against the off frame of the same view (mean luminance and alpha ratios, RMSE, PSNR) out.
//!
//! Every case of the suite is timed in one round robin (`measure::run`), so the drift of a shared machine hits every
//! row alike; the comparison frames are rendered after the timed ones, one pair at a time, and not timed.

use super::measure::{self, Case};
use super::stats;
use super::suites::Sizes;
use super::BenchError;
use crate::groom::schema::LodMode;
use crate::groom::{self, Scene, Set};
use crate::render::camera::Camera;
use crate::render::{Layer, Renderer};
use glam::Vec3;
use std::path::{Path, PathBuf};

/// Camera distances of the distance rows, multiples of the groom's own `camera.distance`.
pub const DISTANCES: [u32; 5] = [1, 2, 4, 8, 16];
/// The distance whose auto/off pair is measured again with `transparency.method=exact`.
pub const EXACT_AT: u32 = 8;
/// The second groom of the distance and culling rows, from the repository root.
pub const SUZANNE_LONG: &str = "grooms/suzanne_long.ron";
/// The ancestor's own shot as a groom (its head, hair map, camera, light, counts and shading from
/// ../shared/ancestor/README.md), from the repository root.
pub const ANCESTOR_GROOM: &str = "docs/look/ancestor.ron";
/// The date of the side-by-side measurement the ancestor's README reports.
pub const ANCESTOR_DATE: &str = "2026-12-18";

/// One shot of the ancestor's README table "Measured side by side": its map size and the times as the README writes them.
#[derive(Clone, Copy, Debug)]
pub struct AncestorShot {
    /// The light's deep opacity map size (the shot's only difference).
    pub map_size: u32,
    /// The README's name of the shot.
    pub shot: &'static str,
    /// The ancestor's frame, median of frames 2-4.
    pub ancestor: &'static str,
    /// comb's frame on the same shot that day (frame minus first-use compile, 3 processes).
    pub comb: &'static str,
}

/// The ancestor's README (dated [`ANCESTOR_DATE`]), quoted.
pub const ANCESTOR_SHOTS: [AncestorShot; 2] = [
    AncestorShot {
        map_size: 4096,
        shot: "4096² maps",
        ancestor: "3,136-3,521 ms",
        comb: "1,829-2,366 ms (7.9-12x its bare strip pass)",
    },
    AncestorShot {
        map_size: 1024,
        shot: "1024² maps",
        ancestor: "2,602-2,776 ms",
        comb: "574-722 ms (1.9-2.1x its bare strip pass)",
    },
];

/// Which table a case belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Part {
    /// The groom at a multiple of its own camera distance, lod auto or off.
    Distance,
    /// The same at [`EXACT_AT`] with exact transparency.
    Exact,
    /// The groom's own distance with half the hair outside the frame, lod off, culling on or off.
    Cull,
    /// The ancestor's own shot.
    Ancestor,
    /// The groom's own view (and suzanne_long's from the front, its hair combed back behind the head), lod off,
    /// `lod.occlusion` on or off.
    Occlusion,
}

/// One timed case and where it sits in the tables.
pub struct LodCase {
    /// The timed frames.
    pub case: Case,
    /// Its table.
    pub part: Part,
    /// `hairball` (or the bench groom's file stem), `suzanne_long`, `ancestor`.
    pub groom: String,
    /// Camera distance over the groom's own.
    pub multiple: u32,
    /// `lod.mode` is auto.
    pub auto: bool,
    /// `lod.cull`.
    pub cull: bool,
    /// Camera target shifted sideways so the hair's centre sits at the frame's left edge.
    pub half_outside: bool,
    /// `lod.occlusion`.
    pub occlusion: bool,
    /// The camera faces the head's front (`camera.yaw=0`) instead of the groom's own yaw.
    pub front: bool,
    /// `shadows.map_size` (0: auto; the size it chose is the case's `light`).
    pub map_size: u32,
    /// `shadows.fit`: the light's frustum fitted to what the visible pixels read (false: the scene's whole cone, the
    /// frustum before the fit).
    pub fit: bool,
    /// The case whose floor this row is divided by: the groom's x1 frame with every strand and vertex (lod off), the
    /// case itself for the ancestor's rows.
    pub floor_of: usize,
    /// Mean luminance and alpha of its untimed comparison frame's beauty (distance and exact rows).
    pub mean: Option<(f64, f64)>,
}

/// An auto frame against the lod-off frame of the same view.
#[derive(Clone, Debug)]
pub struct Comparison {
    /// The auto case (index into [`LodSuite::cases`]).
    pub auto: usize,
    /// The off case.
    pub off: usize,
    /// Mean luminance of the beauty (premultiplied, every pixel), auto over off.
    pub luminance_ratio: f64,
    /// Mean alpha, auto over off.
    pub alpha_ratio: f64,
    /// Beauty RMSE (premultiplied RGBA) of auto against off.
    pub rmse: f64,
    /// Its PSNR, peak 1 (infinite when identical).
    pub psnr_db: f64,
}

/// The suite's results (empty when it did not run).
#[derive(Default)]
pub struct LodSuite {
    /// Every case, in table order.
    pub cases: Vec<LodCase>,
    /// Auto against off, per distance and groom (and at [`EXACT_AT`] with exact transparency).
    pub comparisons: Vec<Comparison>,
    /// Why the ancestor's rows are missing, when its files are absent.
    pub ancestor_absent: Option<String>,
    /// The ancestor's README, when present, and whether it still gives the quoted times.
    pub ancestor_readme: Option<(PathBuf, bool)>,
}

impl LodSuite {
    /// The x1 bare strip pass of case `i`'s groom (its own floor for the ancestor's rows), ms.
    pub fn floor(&self, i: usize) -> f64 {
        self.cases
            .get(self.cases[i].floor_of)
            .map_or(f64::NAN, |c| c.case.floor())
    }

    /// Strands drawn of the strands in the groom, and ribbon vertices drawn per strand of its vertices, by the last
    /// frame's plan.
    pub fn drawn(&self, i: usize) -> (u32, u32, u32, u32) {
        match &self.cases[i].case.lod {
            Some(l) => (
                l.drawn(),
                l.strands,
                crate::render::ribbon::drawn_vertices(l.vertices, l.decision().vertex_step),
                l.vertices,
            ),
            None => (0, 0, 0, 0),
        }
    }

    /// The comparison whose auto case is `i`.
    pub fn comparison(&self, i: usize) -> Option<&Comparison> {
        self.comparisons.iter().find(|c| c.auto == i)
    }

    /// The index of the first case matching.
    pub fn find(&self, f: impl Fn(&LodCase) -> bool) -> Option<usize> {
        self.cases.iter().position(f)
    }
}

/// How many frames the suite renders (for the progress bar): warm-ups, timed frames and comparison pairs.
pub fn frame_count(sizes: &Sizes) -> usize {
    // Distances (auto, off), exact (auto, off), half outside (cull on, off, and on with the light's whole cone), own view
    // (occlusion on, off); suzanne_long's front view (occlusion on, off); the ancestor's shots fitted or not, and auto.
    let per_groom = DISTANCES.len() * 2 + 2 + 3 + 2;
    let cases = 2 * per_groom + 2 + 2 * ANCESTOR_SHOTS.len() + 1;
    let pairs = 2 * (DISTANCES.len() + 1);
    cases * (1 + sizes.runs) + 2 * pairs
}

/// A groom of the suite, baked once: every case clones its guides (nothing the cases change is baked).
struct Baked {
    name: String,
    input: Option<PathBuf>,
    args: Vec<String>,
    scene: Scene,
}

impl Baked {
    fn new(name: &str, input: Option<&Path>, base: &[String], sizes: &Sizes) -> Result<Baked, BenchError> {
        let own = groom::open(input, base)?;
        let g = &own.groom().groom;
        let mut args = base.to_vec();
        if sizes.guide_divisor > 1 {
            args.push(Set::new("guides.count", (g.guides.count / sizes.guide_divisor).max(1)).to_string());
        }
        if sizes.map_divisor > 1 {
            if let Some(n) = g.shadows.map_size.fixed() {
                args.push(Set::new("shadows.map_size", sizes.map(n)).to_string());
            }
        }
        let scene = groom::scene(groom::open(input, &args)?)?;
        Ok(Baked {
            name: name.into(),
            input: input.map(Path::to_path_buf),
            args,
            scene,
        })
    }

    /// A case of this groom with `o` on top (validated like any groom; the baked guides are shared).
    fn case(&self, group: &str, label: &str, o: Vec<Set>, size: (u32, u32)) -> Result<Case, BenchError> {
        let all: Vec<String> = self.args.iter().cloned().chain(Set::args(&o)).collect();
        let loaded = groom::open(self.input.as_deref(), &all)?.groom().clone();
        let scene = Scene {
            loaded,
            ..self.scene.clone()
        };
        Ok(Case::from_scene(group, label, &o, scene, size))
    }

    fn distance(&self) -> f32 {
        self.scene.loaded.groom.camera.distance
    }
}

/// The camera target that puts the hair's centre (of the guides' bounds) on the left edge of the frame: the camera
/// moves sideways along its right axis, looking the same way.
pub fn half_outside_target(scene: &Scene, size: (u32, u32)) -> [f32; 3] {
    let s = &scene.loaded.groom.camera;
    let camera = Camera::orbit(s, size.0, size.1);
    let target = Vec3::from(s.target);
    let (lo, hi) = scene.guides.bounds();
    let centre = if scene.guides.count() > 0 {
        0.5 * (lo + hi)
    } else {
        target
    };
    let forward = (target - camera.eye).normalize_or(Vec3::NEG_Z);
    let right = forward.cross(Vec3::Y).normalize_or(Vec3::X);
    let rel = centre - camera.eye;
    let half_width = (s.fov.to_radians() * 0.5).tan() * size.0.max(1) as f32 / size.1.max(1) as f32;
    let shift = rel.dot(right) + rel.dot(forward) * half_width;
    (target + right * shift).to_array()
}

/// Render one untimed beauty frame of a case: its EXR parts and the mean luminance and alpha of its beauty.
fn beauty(r: &Renderer, case: &mut Case) -> Result<(Vec<crate::export::exr::Part>, (f64, f64)), BenchError> {
    let frame = case.sample(r, vec![Layer::Beauty], false)?;
    let mean = frame
        .layer(&Layer::Beauty)
        .map_or((f64::NAN, f64::NAN), stats::mean_luminance_alpha);
    Ok((measure::parts(&frame), mean))
}

/// Where a case sits in the tables (a [`LodCase`] without its frames).
struct Row {
    part: Part,
    groom: String,
    multiple: u32,
    auto: bool,
    cull: bool,
    half_outside: bool,
    occlusion: bool,
    front: bool,
    map_size: u32,
    fit: bool,
    floor_of: usize,
}

/// Run the suite: build every case, time them all round robin, then compare each auto frame with its off frame.
pub fn run(
    r: &Renderer,
    sizes: &Sizes,
    input: Option<&Path>,
    base: &[String],
    tick: measure::Tick,
) -> Result<LodSuite, BenchError> {
    let size = (sizes.width, sizes.height);
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let first = match input {
        Some(p) => p
            .file_stem()
            .map_or("groom".into(), |s| s.to_string_lossy().into_owned()),
        None => "hairball".into(),
    };
    let suzanne = root.join(SUZANNE_LONG);
    let grooms = [
        Baked::new(&first, input, base, sizes)?,
        Baked::new("suzanne_long", Some(&suzanne), base, sizes)?,
    ];
    let mut suite = LodSuite::default();
    let (mut cases, mut rows, mut pairs) = (Vec::<Case>::new(), Vec::<Row>::new(), Vec::new());
    for g in &grooms {
        let d0 = g.distance();
        let x1_off = cases.len();
        let mut add = |cases: &mut Vec<Case>, c: Case, part, multiple, half_outside| {
            let groom = &c.scene.loaded.groom;
            rows.push(Row {
                map_size: groom.shadows.map_size.fixed().unwrap_or(0),
                fit: groom.shadows.fit,
                part,
                groom: g.name.clone(),
                multiple,
                auto: groom.lod.mode == LodMode::Auto,
                cull: groom.lod.cull,
                half_outside,
                occlusion: groom.lod.occlusion,
                front: part == Part::Occlusion && groom.camera.yaw != g.scene.loaded.groom.camera.yaw,
                floor_of: x1_off,
            });
            cases.push(c);
            cases.len() - 1
        };
        let mode = |auto: bool| if auto { "auto" } else { "off" };
        for (part, multiples) in [(Part::Distance, &DISTANCES[..]), (Part::Exact, &[EXACT_AT][..])] {
            for &m in multiples {
                let mut pair = [0; 2];
                for auto in [false, true] {
                    let mut o = vec![
                        Set::new("camera.distance", d0 * m as f32),
                        Set::new("lod.mode", mode(auto)),
                    ];
                    let mut label = format!("{} x{m}, lod {}", g.name, mode(auto));
                    if part == Part::Exact {
                        o.push(Set::new("transparency.method", "exact"));
                        label += ", exact transparency";
                    }
                    let c = g.case("lod", &label, o, size)?;
                    pair[auto as usize] = add(&mut cases, c, part, m, false);
                }
                pairs.push((pair[1], pair[0]));
            }
        }
        let [x, y, z] = half_outside_target(&g.scene, size);
        // With culling and the light fitted (the default), without culling, and with culling but the light's frustum
        // the scene's whole cone (the frame before the fit, measured in the same run).
        for (cull, fit) in [(true, true), (false, true), (true, false)] {
            let mut o = vec![
                Set::new("lod.mode", "off"),
                Set::new("lod.cull", cull),
                Set::new("camera.target", format!("({x}, {y}, {z})")),
            ];
            let mut label = format!("{} x1, half outside the frame, lod off, cull {cull}", g.name);
            if !fit {
                o.push(Set::new("shadows.fit", false));
                label += ", the light's whole cone";
            }
            let c = g.case("lod", &label, o, size)?;
            add(&mut cases, c, Part::Cull, 1, true);
        }
        // Occlusion: the own view, and suzanne_long from the front (its hair combed back, behind the head).
        let views: &[Option<f32>] = if g.name == "suzanne_long" {
            &[None, Some(0.0)]
        } else {
            &[None]
        };
        for &yaw in views {
            for occlusion in [true, false] {
                let mut o = vec![Set::new("lod.mode", "off"), Set::new("lod.occlusion", occlusion)];
                let view = match yaw {
                    Some(y) => {
                        o.push(Set::new("camera.yaw", y));
                        "from the front"
                    }
                    None => "own view",
                };
                let label = format!("{} x1, {view}, lod off, occlusion {occlusion}", g.name);
                let c = g.case("lod", &label, o, size)?;
                add(&mut cases, c, Part::Occlusion, 1, false);
            }
        }
    }

    // The ancestor's own shot, when its files are here.
    let ancestor = root.join(ANCESTOR_GROOM);
    let loaded = if ancestor.is_file() {
        Some(groom::open(Some(&ancestor), base)?)
    } else {
        suite.ancestor_absent = Some(format!("{} not found", ancestor.display()));
        None
    };
    if let Some(loaded) = loaded {
        let assets = loaded.groom().assets();
        if let Some((p, what)) = assets.iter().find(|(p, _)| !p.is_file()) {
            suite.ancestor_absent = Some(format!("its {what} {} not found", p.display()));
        } else {
            if let Some((mesh, _)) = assets.first() {
                let readme = mesh.with_file_name("README.md");
                if let Ok(text) = std::fs::read_to_string(&readme) {
                    let quoted = text.contains(ANCESTOR_DATE)
                        && ANCESTOR_SHOTS
                            .iter()
                            .all(|s| text.contains(s.ancestor) && text.contains(s.comb));
                    suite.ancestor_readme = Some((readme, quoted));
                }
            }
            let g = Baked::new("ancestor", Some(&ancestor), base, sizes)?;
            // Each shot's map size with the light's frustum the scene's whole cone (before the fit) and fitted, then
            // shadows.map_size = auto.
            let shots = ANCESTOR_SHOTS
                .iter()
                .flat_map(|s| [(Some(s.map_size), false), (Some(s.map_size), true)])
                .chain([(None, true)]);
            for (shot, fit) in shots {
                let map = shot.map(|m| sizes.map(m));
                let mut o = vec![Set::new(
                    "shadows.map_size",
                    map.map_or("auto".to_string(), |m| m.to_string()),
                )];
                let mut label = match map {
                    Some(m) => format!("the ancestor's own shot, {m}² maps"),
                    None => "the ancestor's own shot, auto maps".into(),
                };
                if !fit {
                    o.push(Set::new("shadows.fit", false));
                    label += ", the light's whole cone";
                }
                let c = g.case("lod", &label, o, size)?;
                rows.push(Row {
                    part: Part::Ancestor,
                    groom: g.name.clone(),
                    multiple: 1,
                    auto: g.scene.loaded.groom.lod.mode == LodMode::Auto,
                    cull: g.scene.loaded.groom.lod.cull,
                    half_outside: false,
                    occlusion: g.scene.loaded.groom.lod.occlusion,
                    front: false,
                    map_size: map.unwrap_or(0),
                    fit,
                    floor_of: cases.len(),
                });
                cases.push(c);
            }
        }
    }

    measure::run(r, &mut cases, sizes.runs, None, &mut *tick)?;
    suite.cases = cases
        .into_iter()
        .zip(rows)
        .map(|(case, w)| LodCase {
            case,
            part: w.part,
            groom: w.groom,
            multiple: w.multiple,
            auto: w.auto,
            cull: w.cull,
            half_outside: w.half_outside,
            occlusion: w.occlusion,
            front: w.front,
            map_size: w.map_size,
            fit: w.fit,
            floor_of: w.floor_of,
            mean: None,
        })
        .collect();

    for (auto, off) in pairs {
        let (theirs, (lo, ao)) = beauty(r, &mut suite.cases[off].case)?;
        tick(&format!("{} (compared)", suite.cases[off].case.label));
        let (mine, (la, aa)) = beauty(r, &mut suite.cases[auto].case)?;
        tick(&format!("{} (compared)", suite.cases[auto].case.label));
        suite.cases[off].mean = Some((lo, ao));
        suite.cases[auto].mean = Some((la, aa));
        let e = stats::layer_errors(&mine, &theirs).map_err(BenchError::Compare)?;
        let b = e
            .iter()
            .find(|e| e.layer == "beauty")
            .ok_or_else(|| BenchError::Compare("no beauty layer".into()))?;
        suite.comparisons.push(Comparison {
            auto,
            off,
            luminance_ratio: stats::ratio(la, lo),
            alpha_ratio: stats::ratio(aa, ao),
            rmse: b.rmse,
            psnr_db: b.psnr_db,
        });
    }
    Ok(suite)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn half_outside_puts_the_hair_centre_on_the_left_edge() {
        let scene = groom::scene(groom::open(None, &["guides.count=20".into()]).unwrap()).unwrap();
        let size = (1920, 1080);
        let t = half_outside_target(&scene, size);
        let mut moved = scene.loaded.groom.camera.clone();
        moved.target = t;
        let camera = Camera::orbit(&moved, size.0, size.1);
        let (lo, hi) = scene.guides.bounds();
        let clip = camera.proj * camera.view * (0.5 * (lo + hi)).extend(1.0);
        assert!((clip.x / clip.w + 1.0).abs() < 1e-3, "NDC x {}", clip.x / clip.w);
        assert!((clip.y / clip.w).abs() < 0.5, "still vertically in the frame");
    }

    #[test]
    fn the_frame_count_counts_every_case() {
        let sizes = Sizes::quick();
        assert_eq!(frame_count(&sizes), (2 * 17 + 2 + 5) * (1 + sizes.runs) + 2 * 12);
    }
}
