//! Timing: benchmark cases (a baked scene, a resolution) in; per-pass and per-frame samples taken round robin after a warm-up, and the warm-up frame's error against a reference, out.

use super::stats::{self, LayerError, Summary};
use super::BenchError;
use crate::export::exr::Part;
use crate::groom::{self, Scene, Set};
use crate::render::plan::LodPlan;
use crate::render::{Frame, Layer, PassId, Renderer, Request};
use std::path::Path;
use std::time::Instant;

/// The layers whose error a ladder case reports (the warm-up frame renders them; timed frames render beauty only).
pub const ERROR_LAYERS: [Layer; 4] = [Layer::Beauty, Layer::Alpha, Layer::Depth, Layer::Shadow];

/// One configuration to time.
pub struct Case {
    /// Which knob or experiment this point belongs to (`transparency`, `guides`, `strands`, ...).
    pub group: String,
    /// What the point is, as shown in tables and on plots.
    pub label: String,
    /// The overrides that make it, on top of the bench's groom.
    pub overrides: Vec<Set>,
    /// The baked scene.
    pub scene: Scene,
    /// Image size.
    pub width: u32,
    /// Image size.
    pub height: u32,
    /// Wall time of each timed frame: interpolation plus every pass but readback (ms).
    pub frames: Vec<f64>,
    /// The raster floor of each timed frame (bare flat-colour strips of the same strands, ms).
    pub floors: Vec<f64>,
    /// Per pass, its time in each timed frame (ms; passes that share an id are summed).
    pub passes: Vec<(PassId, Vec<f64>)>,
    /// Peel layers that held fragments (last frame).
    pub peel_layers: u32,
    /// Error of the warm-up frame against the reference (ladder cases).
    pub errors: Vec<LayerError>,
    /// The layers each timed frame renders (beauty; the deep suite adds `deep`).
    pub layers: Vec<Layer>,
    /// The level of detail and culling the last frame drew with (its plan's `lod`).
    pub lod: Option<LodPlan>,
    /// Strands the last frame's camera passes skipped as wholly behind the scalp (None: no occlusion pass).
    pub occluded: Option<u64>,
    /// The light's map size and its window's width over the scene's cone, in the last frame (None: no maps).
    pub light: Option<(u32, f32)>,
}

impl Case {
    /// Load the bench's groom with `overrides` and bake it.
    pub fn new(
        group: &str,
        label: &str,
        input: Option<&Path>,
        base: &[String],
        overrides: &[Set],
        size: (u32, u32),
    ) -> Result<Case, BenchError> {
        let all: Vec<String> = base.iter().cloned().chain(Set::args(overrides)).collect();
        let scene = groom::scene(groom::open(input, &all)?)?;
        Ok(Case::from_scene(group, label, overrides, scene, size))
    }

    /// A case of a scene baked already (`overrides` are what made its groom, for the tables).
    pub fn from_scene(group: &str, label: &str, overrides: &[Set], scene: Scene, size: (u32, u32)) -> Case {
        Case {
            group: group.into(),
            label: label.into(),
            overrides: overrides.to_vec(),
            scene,
            width: size.0,
            height: size.1,
            frames: vec![],
            floors: vec![],
            passes: vec![],
            peel_layers: 0,
            errors: vec![],
            layers: vec![Layer::Beauty],
            lod: None,
            occluded: None,
            light: None,
        }
    }

    /// Strands the scene draws.
    pub fn strands(&self) -> u64 {
        self.scene.guides.count() as u64 * self.scene.loaded.groom.strands.drawn_per_guide() as u64
    }

    /// Median, min and max frame time.
    pub fn frame(&self) -> Summary {
        stats::summarize(&self.frames).unwrap_or(Summary {
            median: f64::NAN,
            min: f64::NAN,
            max: f64::NAN,
            runs: 0,
        })
    }

    /// Median floor.
    pub fn floor(&self) -> f64 {
        stats::summarize(&self.floors).map(|s| s.median).unwrap_or(f64::NAN)
    }

    /// Median, min and max of every pass, in frame order.
    pub fn pass_summaries(&self) -> Vec<(String, Summary)> {
        self.passes
            .iter()
            .filter_map(|(id, v)| stats::summarize(v).map(|s| (id.name(), s)))
            .collect()
    }

    /// The error of one layer (`beauty`, ...), if measured.
    pub fn error(&self, layer: &str) -> Option<&LayerError> {
        self.errors.iter().find(|e| e.layer == layer)
    }

    /// Render one frame (interpolation included, as in every frame); record it when `keep`.
    pub(crate) fn sample(&mut self, r: &Renderer, layers: Vec<Layer>, keep: bool) -> Result<Frame, BenchError> {
        let (prepared, interpolate) = r.prepare(&self.scene)?;
        let req = Request {
            width: self.width,
            height: self.height,
            layers,
            floor: true,
        };
        let frame = r.render(&self.scene.loaded.groom, &prepared, &req)?;
        self.peel_layers = frame.peel_layers;
        self.lod = frame.plan.as_ref().map(|p| p.lod.clone());
        self.occluded = frame.occluded.as_ref().map(|v| v.iter().sum());
        self.light = frame
            .plan
            .as_ref()
            .and_then(|p| p.light.as_ref().map(|l| (l.map_size, p.light_setup.cone_share)));
        if keep {
            let counted: Vec<_> = frame.passes.iter().filter(|p| p.id.counts_in_frame()).collect();
            self.frames.push(interpolate.ms + frame.counted_ms());
            self.floors.push(frame.floor_ms.unwrap_or(f64::NAN));
            let mut add = |id: PassId, ms: f64| match self.passes.iter_mut().find(|(n, _)| *n == id) {
                Some((_, v)) if v.len() == self.frames.len() => *v.last_mut().expect("non-empty") += ms,
                Some((_, v)) => v.push(ms),
                None => self.passes.push((id, vec![ms])),
            };
            add(PassId::Interpolate, interpolate.ms);
            for p in counted {
                add(p.id, p.ms);
            }
        }
        Ok(frame)
    }
}

/// EXR parts of a frame's layers (what `comb render` would write).
pub fn parts(frame: &Frame) -> Vec<Part> {
    crate::render::output::exr_parts(frame)
}

/// What `run` reports after each frame: the case and whether it was the warm-up.
pub type Tick<'a> = &'a mut dyn FnMut(&str);

/// Time every case: one warm-up round, then `runs` rounds round robin (so a shared machine's drift hits every case alike).
/// With `reference = Some(i)`, the warm-up renders the error layers, case `i` first, and every case's error against it is kept.
pub fn run(
    r: &Renderer,
    cases: &mut [Case],
    runs: usize,
    reference: Option<usize>,
    tick: Tick,
) -> Result<(), BenchError> {
    let mut order: Vec<usize> = (0..cases.len()).collect();
    if let Some(i) = reference.filter(|&i| i < cases.len()) {
        order.retain(|&j| j != i);
        order.insert(0, i);
    }
    let mut reference_parts: Option<Vec<Part>> = None;
    for &i in &order {
        let t = Instant::now();
        let scored = reference.is_some_and(|i| i < cases.len());
        let layers = if scored {
            ERROR_LAYERS.to_vec()
        } else {
            cases[i].layers.clone()
        };
        let frame = cases[i].sample(r, layers, false)?;
        check_finite(&cases[i].label, &frame)?;
        if scored {
            let mut mine = parts(&frame);
            // The exact-transparency path composites fragment lists and writes no hair depth: a case
            // that uses it gets the nearest surface's depth from an opaque frame of the same scene.
            if cases[i].scene.loaded.groom.transparency.method == crate::groom::schema::TransparencyMethod::Exact {
                let mut nearest = cases[i].scene.loaded.groom.clone();
                nearest.transparency.method = crate::groom::schema::TransparencyMethod::Opaque;
                let (prepared, _) = r.prepare(&cases[i].scene)?;
                let req = Request {
                    width: cases[i].width,
                    height: cases[i].height,
                    layers: vec![Layer::Depth],
                    floor: false,
                };
                let depth = parts(&r.render(&nearest, &prepared, &req)?);
                for part in mine.iter_mut().filter(|p| p.name == "depth") {
                    if let Some(d) = depth.iter().find(|d| d.name == "depth") {
                        *part = d.clone();
                    }
                }
            }
            match &reference_parts {
                None => {
                    cases[i].errors = stats::layer_errors(&mine, &mine).map_err(BenchError::Compare)?;
                    reference_parts = Some(mine);
                }
                Some(reference) => {
                    cases[i].errors = stats::layer_errors(&mine, reference).map_err(BenchError::Compare)?
                }
            }
        }
        tick(&format!(
            "{} (warm-up, {:.0} ms)",
            cases[i].label,
            t.elapsed().as_secs_f64() * 1e3
        ));
    }
    for _ in 0..runs {
        for &i in &order {
            let layers = cases[i].layers.clone();
            cases[i].sample(r, layers, true)?;
            tick(&cases[i].label);
        }
    }
    Ok(())
}

/// Refuse frames with NaN or infinite pixels: a bench number from a broken frame is no number.
fn check_finite(label: &str, frame: &Frame) -> Result<(), BenchError> {
    for (layer, pixels) in &frame.layers {
        let bad = pixels.iter().filter(|v| !v.is_finite()).count();
        if bad > 0 {
            return Err(BenchError::NotFinite(format!(
                "{label}: layer {} has {bad} non-finite values",
                layer.name()
            )));
        }
    }
    Ok(())
}
