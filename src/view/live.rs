//! The viewer's state without a window: a groom file (+ `--set` overrides), panel edits and reload events in; the groom on screen, what must rerun (bake, interpolate or only the frame), the error to show and the save-back text out.
//!
//! The groom on screen is the last good file plus the panel's unsaved edits (`dirty`
//! field paths; `--set` overrides start out as such edits). A reload of the file keeps
//! those edits on top of the new file, so neither our own save coming back through the
//! watcher nor an editor's save loses them, and a reload that changes nothing reruns
//! nothing (our own save never loops). Only the stages that depend on a changed value
//! rerun: [`stage_for`] compares two grooms.
//!
//! A frame is rendered at one of two [`Quality`] levels: the groom's own settings, or a
//! preview (the `preview` preset's settings on top of the groom: unsorted blending, one
//! shadow layer, 8 vertices; at half resolution), which the window shows first after a change when the groom's
//! own frame is slow, and then replaces when idle. Each level keeps its prepared strands on
//! the GPU; only a change that needs interpolation (or a bake) prepares them again.
//!
//! With `dynamics.enabled` the guides on screen are a live simulation's ([`super::sim`]): every simulated frame
//! prepares the strands again from the posed scene; a bake, a valid reload or a new start frame restarts it from rest.

use super::sim::LiveSim;
use crate::groom::{self, load, schema, Groom, GroomError, LoadedGroom, Scene};
use crate::reload::{Outcome, Reloader};
use crate::render::{Frame, GpuError, Layer, Renderer, Request};
use crate::render::{Pass, SceneGpu};
use crate::twin::interpolate::InterpolateParams;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::time::{Instant, SystemTime};

/// What has to rerun after a change, cheapest first.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Stage {
    /// Nothing changed.
    None,
    /// Only the frame: shading, light, camera, transparency, shadows, scalp visibility.
    Render,
    /// Interpolation (strands per guide, vertices, spread, noise, radius, seed), then the frame.
    Prepare,
    /// Guide placement and growth (guides, scalp mesh or hair map, max length), then interpolation and the frame.
    Bake,
}

/// The cheapest stage that brings `old` up to date with `new`.
pub fn stage_for(old: &Groom, new: &Groom) -> Stage {
    if !groom::same_guides(old, new) {
        Stage::Bake
    } else if InterpolateParams::from_groom(old) != InterpolateParams::from_groom(new) {
        Stage::Prepare
    } else if old != new {
        Stage::Render
    } else {
        Stage::None
    }
}

/// Which settings a frame is rendered with.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Quality {
    /// The groom's own settings.
    #[default]
    Groom,
    /// The `preview` preset's settings on top of the groom (what the window shows first after a change).
    Preview,
}

impl Quality {
    /// What the panel says is on screen.
    pub fn describe(self) -> &'static str {
        match self {
            Quality::Groom => "the groom's own settings",
            Quality::Preview => "preview (preset preview: alpha_blend, 1 shadow layer, 8 vertices, half resolution); the groom's settings follow when idle",
        }
    }

    /// The image size a frame of this quality renders for a `width` x `height` viewport: the preview at half the
    /// resolution (the viewport scales it up), which quarters its per-pixel passes, read-back and upload.
    pub fn size(self, width: u32, height: u32) -> (u32, u32) {
        match self {
            Quality::Groom => (width.max(1), height.max(1)),
            Quality::Preview => (width.div_ceil(2).max(1), height.div_ceil(2).max(1)),
        }
    }
}

/// The groom a frame of `quality` renders: `g` itself, or `g` with the `preview` preset's settings applied.
pub fn at_quality(g: &Groom, quality: Quality) -> Groom {
    let mut out = g.clone();
    if quality == Quality::Preview {
        for (path, value) in schema::Preset::Preview.settings() {
            // Every preset setting is a valid value of its field (the presets are tested to load).
            let _ = load::apply_override(&mut out, &format!("{path}={value}"));
        }
    }
    out
}

/// One panel edit: a schema field and its new value.
#[derive(Clone, Debug, PartialEq)]
pub enum Edit {
    /// Numeric components (one, or three for vectors and colours), as the field's setter takes them.
    Numeric(&'static str, Vec<f64>),
    /// A choice or flag, in its RON spelling (`depth_peel`, `true`), as `--set` takes it.
    Choice(&'static str, String),
}

impl Edit {
    /// The field this edit changes.
    pub fn path(&self) -> &'static str {
        match self {
            Edit::Numeric(p, _) | Edit::Choice(p, _) => p,
        }
    }
}

/// What a file reload did to the viewer.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Reloaded {
    /// A new good groom is on screen (with the unsaved panel edits on top); `stage` says what reruns.
    Swapped(Stage),
    /// The file was invalid (or unreadable): the last good groom stays, `error` says why.
    Kept,
    /// The file is what is already on screen (e.g. our own save): nothing reruns.
    Unchanged,
    /// There is no file to reload (the embedded default groom).
    NoFile,
}

/// The viewer's state.
pub struct Live {
    reloader: Option<Reloader>,
    path: Option<PathBuf>,
    baked_input: bool,
    /// The groom on screen: the last good file plus unsaved panel edits.
    pub groom: Groom,
    /// The last good groom as read from the file (what "revert" and the camera reset go back to).
    pub file_groom: Groom,
    /// Guides and scalp baked for `groom`.
    pub scene: Scene,
    /// Fields edited in the panel (or by `--set`) and not saved yet.
    pub dirty: BTreeSet<&'static str>,
    /// What must rerun on the GPU before the next frame (`Prepare` or `Render`; bakes happen on the CPU when the change is made).
    pub pending: Stage,
    /// The error of the last file reload, with its file:line:column, until the next good one.
    pub file_error: Option<String>,
    /// The error of the last rejected panel edit, save or GPU stage.
    pub edit_error: Option<String>,
    /// Good loads of the file so far (1 after opening).
    pub generation: u64,
    /// When the change now being loaded was saved (the newest modification time of the watched files).
    pub saved_at: Option<SystemTime>,
    /// Time of the last bake, in milliseconds.
    pub bake_ms: Option<f64>,
    prepared: Option<SceneGpu>,
    /// The preview's strands (its own vertex count) and whether they need preparing again.
    preview: Option<SceneGpu>,
    preview_stale: bool,
    /// The live simulation (with `dynamics.enabled`), and the scene version it was started on.
    pub sim: Option<LiveSim>,
    sim_scene: u64,
    /// Bumped by every bake and valid reload: a simulation of an older scene restarts from rest.
    scene_version: u64,
}

/// What the user asked of the live simulation (keys and panel buttons).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SimAction {
    /// Play if paused, pause if playing (Space).
    TogglePlay,
    /// One frame, pausing first (`.`).
    Step,
    /// Back to rest at the start frame, the head straight (Home).
    Reset,
    /// Turn the head by (yaw, pitch) degrees (arrow keys, Shift+drag).
    Turn(f32, f32),
    /// The head's turn back to none (0).
    Straighten,
}

fn static_path(path: &str) -> Option<&'static str> {
    schema::field(path).map(|f| f.path)
}

/// Copy one field (by dotted path) from one groom to another.
fn copy_field(from: &Groom, to: &mut Groom, path: &str) -> Result<(), String> {
    let source = serde_json::to_value(from).map_err(|e| e.to_string())?;
    let mut tree = serde_json::to_value(&*to).map_err(|e| e.to_string())?;
    let mut value = &source;
    for key in path.split('.') {
        value = value.get(key).unwrap_or(&serde_json::Value::Null);
    }
    let mut slot = &mut tree;
    for key in path.split('.') {
        let map = slot.as_object_mut().ok_or_else(|| format!("`{path}` is not a field"))?;
        slot = map.entry(key.to_string()).or_insert(serde_json::Value::Null);
    }
    *slot = value.clone();
    *to = serde_json::from_value(tree).map_err(|e| e.to_string())?;
    Ok(())
}

/// The RON spelling of a choice or flag field's current value (`depth_peel`, `true`; `None` for an unset option, as `comb schema` prints it).
pub fn choice_value(g: &Groom, path: &str) -> String {
    let tree = serde_json::to_value(g).unwrap_or_default();
    let mut value = &tree;
    for key in path.split('.') {
        value = value.get(key).unwrap_or(&serde_json::Value::Null);
    }
    match value {
        serde_json::Value::String(s) => s.clone(),
        serde_json::Value::Bool(b) => b.to_string(),
        serde_json::Value::Null => "None".into(),
        other => other.to_string(),
    }
}

/// The fields that differ between two grooms, as `path: old -> new` (schema order).
pub fn changes(old: &Groom, new: &Groom) -> Vec<String> {
    let show = |g: &Groom, spec: &schema::FieldSpec| match spec.get {
        Some(get) => {
            let v: Vec<String> = get(g).iter().map(|x| format!("{}", *x as f32)).collect();
            if v.len() == 1 {
                v[0].clone()
            } else {
                format!("({})", v.join(", "))
            }
        }
        None => choice_value(g, spec.path),
    };
    schema::fields()
        .iter()
        .filter_map(|spec| {
            let (a, b) = (show(old, spec), show(new, spec));
            (a != b).then(|| format!("{}: {a} -> {b}", spec.path))
        })
        .collect()
}

fn validate(g: &Groom) -> Result<(), GroomError> {
    load::validate(g, &|path| format!("panel ({path})"))
}

/// The newest modification time of some files (missing files are skipped).
pub fn newest_mtime(files: &[PathBuf]) -> Option<SystemTime> {
    files
        .iter()
        .filter_map(|f| std::fs::metadata(f).and_then(|m| m.modified()).ok())
        .max()
}

impl Live {
    /// Open a groom file (or, with `None`, the embedded default) and apply `--set` overrides as unsaved edits.
    /// A groom that does not load is an error here (there is nothing to show yet).
    pub fn open(path: Option<&Path>, overrides: &[String]) -> Result<Live, GroomError> {
        let (reloader, scene) = match path {
            Some(p) => {
                let reloader = Reloader::open(p, &[]);
                let Some(scene) = reloader.scene.clone() else {
                    // Load again for the typed error (the reloader keeps only its text).
                    return Err(groom::open(Some(p), &[])
                        .and_then(groom::scene)
                        .err()
                        .unwrap_or_else(|| GroomError::Invalid {
                            file: p.display().to_string(),
                            path: "groom".into(),
                            message: reloader.error.clone().unwrap_or_default(),
                        }));
                };
                (Some(reloader), scene)
            }
            None => (None, groom::scene(groom::open(None, &[])?)?),
        };
        let baked_input = path
            .and_then(|p| groom::read::head(p, 8).ok())
            .is_some_and(|b| groom::baked::is_baked(&b));
        let file_groom = scene.loaded.groom.clone();
        let mut live = Live {
            reloader,
            path: path.map(Path::to_path_buf),
            baked_input,
            groom: file_groom.clone(),
            file_groom,
            scene,
            dirty: BTreeSet::new(),
            pending: Stage::Prepare,
            file_error: None,
            edit_error: None,
            generation: 1,
            saved_at: None,
            bake_ms: None,
            prepared: None,
            preview: None,
            preview_stale: true,
            sim: None,
            sim_scene: 0,
            scene_version: 0,
        };
        let mut edited = live.groom.clone();
        for arg in overrides {
            let p = load::apply_override(&mut edited, arg)?;
            if let Some(path) = static_path(&p) {
                live.mark_dirty(path);
            }
        }
        load::validate(&edited, &|path| format!("--set {path}"))?;
        if !groom::same_guides(&live.groom, &edited) {
            live.scene = groom::bake(LoadedGroom {
                groom: edited.clone(),
                origin: live.scene.loaded.origin.clone(),
            })?;
        }
        live.groom = edited;
        Ok(live)
    }

    /// The groom file, if there is one.
    pub fn path(&self) -> Option<&Path> {
        self.path.as_deref()
    }

    /// Every file the groom on screen depends on (the groom, its mesh and hair map); empty for the embedded default.
    pub fn watched(&self) -> Vec<PathBuf> {
        self.reloader.as_ref().map(Reloader::watched).unwrap_or_default()
    }

    /// Whether panel edits can be written back (a RON groom file, not the embedded default or a baked file).
    pub fn can_save(&self) -> Result<&Path, String> {
        match &self.path {
            None => Err("the embedded default groom has no file: open a groom file to save edits".into()),
            Some(_) if self.baked_input => {
                Err("a baked .guides file is not a groom file: edits cannot be saved into it".into())
            }
            Some(p) => Ok(p),
        }
    }

    /// Apply a panel edit: validated like a file, baked at once if it changes the guides.
    /// A rejected edit changes nothing and is returned (and kept in `edit_error`).
    pub fn apply(&mut self, edit: &Edit) -> Result<Stage, String> {
        let result = self.try_apply(edit);
        match &result {
            Ok(_) => self.edit_error = None,
            Err(e) => self.edit_error = Some(e.clone()),
        }
        result
    }

    fn try_apply(&mut self, edit: &Edit) -> Result<Stage, String> {
        let spec = schema::field(edit.path()).ok_or_else(|| format!("unknown field `{}`", edit.path()))?;
        let mut next = self.groom.clone();
        match edit {
            Edit::Numeric(_, values) => {
                let set = spec.set.ok_or_else(|| format!("{} is not numeric", spec.path))?;
                let want = spec.get.map(|g| g(&next).len()).unwrap_or(0);
                if values.len() != want {
                    return Err(format!("{} takes {want} number(s), got {}", spec.path, values.len()));
                }
                set(&mut next, values);
            }
            Edit::Choice(_, value) => {
                load::apply_override(&mut next, &format!("{}={value}", spec.path)).map_err(|e| e.to_string())?;
            }
        }
        validate(&next).map_err(|e| e.to_string())?;
        let stage = stage_for(&self.groom, &next);
        if stage == Stage::None {
            return Ok(Stage::None);
        }
        if stage == Stage::Bake {
            self.rebake(&next)?;
        }
        self.groom = next;
        self.mark_dirty(spec.path);
        self.need(stage);
        Ok(stage)
    }

    /// What reruns before the next frame after a change of `stage` (a bake has already run on the CPU): both qualities'
    /// strands are prepared again when it needs interpolation.
    fn need(&mut self, stage: Stage) {
        self.pending = self.pending.max(stage.min(Stage::Prepare));
        self.preview_stale |= stage >= Stage::Prepare;
    }

    fn mark_dirty(&mut self, path: &'static str) {
        self.dirty.insert(path);
        if let (Some(hair_type), "hair_type") = (self.groom.hair_type, path) {
            // The hair type writes its settings as well.
            self.dirty.extend(hair_type.settings().iter().map(|(p, _)| *p));
        }
    }

    fn rebake(&mut self, g: &Groom) -> Result<(), String> {
        let t = Instant::now();
        self.scene = groom::bake(LoadedGroom {
            groom: g.clone(),
            origin: self.scene.loaded.origin.clone(),
        })
        .map_err(|e| e.to_string())?;
        self.bake_ms = Some(t.elapsed().as_secs_f64() * 1e3);
        self.scene_version += 1;
        Ok(())
    }

    /// Camera edits (orbit, zoom, pan): no validation error is possible past clamping, only the frame reruns.
    pub fn set_camera(&mut self, camera: schema::Camera) {
        let mut next = self.groom.clone();
        next.camera = camera;
        if validate(&next).is_err() || next == self.groom {
            return;
        }
        let (before, after) = (&self.groom.camera, &next.camera);
        for (path, changed) in [
            ("camera.yaw", before.yaw != after.yaw),
            ("camera.pitch", before.pitch != after.pitch),
            ("camera.distance", before.distance != after.distance),
            ("camera.target", before.target != after.target),
            (
                "camera.zoom_sensitivity",
                before.zoom_sensitivity != after.zoom_sensitivity,
            ),
        ] {
            if changed {
                self.dirty.insert(path);
            }
        }
        self.groom = next;
        self.pending = self.pending.max(Stage::Render);
    }

    /// Put the camera back where the file has it.
    pub fn reset_camera(&mut self) {
        self.groom.camera = self.file_groom.camera.clone();
        self.dirty.retain(|p| !p.starts_with("camera."));
        self.pending = self.pending.max(Stage::Render);
    }

    /// Drop every unsaved edit: back to the file.
    pub fn revert(&mut self) -> Result<Stage, String> {
        let file = self.file_groom.clone();
        let stage = stage_for(&self.groom, &file);
        if stage == Stage::Bake {
            self.rebake(&file)?;
        }
        self.groom = file;
        self.dirty.clear();
        self.need(stage);
        Ok(stage)
    }

    /// Read the file again (after the watcher saw a save). A good file replaces the groom, with the
    /// unsaved edits re-applied on top; a bad one keeps everything and sets `file_error`.
    pub fn reload(&mut self) -> Reloaded {
        let Some(reloader) = self.reloader.as_mut() else {
            return Reloaded::NoFile;
        };
        let saved_at = newest_mtime(&reloader.watched());
        if reloader.reload() == Outcome::Kept {
            self.file_error = reloader.error.clone();
            return Reloaded::Kept;
        }
        self.file_error = None;
        self.generation = reloader.generation;
        let Some(scene) = reloader.scene.clone() else {
            return Reloaded::Kept;
        };
        let file = scene.loaded.groom.clone();
        let mut merged = file.clone();
        let mut dropped = Vec::new();
        for path in self.dirty.clone() {
            let mut candidate = merged.clone();
            if copy_field(&self.groom, &mut candidate, path).is_ok() && validate(&candidate).is_ok() {
                merged = candidate;
            } else {
                dropped.push(path);
            }
        }
        for path in &dropped {
            self.dirty.remove(path);
        }
        if !dropped.is_empty() {
            self.edit_error = Some(format!(
                "the new file conflicts with unsaved edits of {}: the file's values are used",
                dropped.join(", ")
            ));
        }
        let same_assets = scene.guides == self.scene.guides
            && scene.mesh.positions == self.scene.mesh.positions
            && scene.mesh.indices == self.scene.mesh.indices;
        let mut stage = stage_for(&self.groom, &merged);
        if !same_assets {
            stage = stage.max(Stage::Prepare);
        }
        self.file_groom = file.clone();
        if groom::same_guides(&file, &merged) {
            // The reloader baked the file's guides, which are the ones on screen.
            self.scene = scene;
        } else if let Err(e) = self.rebake(&merged) {
            // Unsaved edits change the guides and do not bake with the new file: the file wins.
            self.edit_error = Some(e);
            self.dirty.clear();
            stage = Stage::Prepare.max(stage_for(&self.groom, &file));
            merged = file;
            self.scene = scene;
        } else {
            stage = Stage::Bake;
        }
        self.groom = merged;
        if stage == Stage::None {
            return Reloaded::Unchanged;
        }
        self.saved_at = saved_at;
        self.need(stage);
        // A valid save restarts the simulation from rest (on the new scene).
        self.scene_version += 1;
        Reloaded::Swapped(stage)
    }

    /// The groom on screen as the text a save writes: pretty RON, every field, schema order.
    pub fn save_text(&self) -> String {
        load::to_ron(&self.groom)
    }

    /// Write the groom on screen back to its file, atomically; the edits are then saved (not dirty).
    /// The text is checked to load back to exactly the groom on screen before anything is written.
    pub fn save(&mut self) -> Result<PathBuf, String> {
        let result = self.try_save();
        if let Err(e) = &result {
            self.edit_error = Some(e.clone());
        }
        result
    }

    fn try_save(&mut self) -> Result<PathBuf, String> {
        let path = self.can_save()?.to_path_buf();
        let text = self.save_text();
        let back = load::load_text(&text, groom::Origin::File(path.clone()), &[])
            .map_err(|e| format!("not saved: the text would not load back: {e}"))?;
        if back.groom != self.groom {
            return Err("not saved: the RON text does not load back to the groom on screen".into());
        }
        crate::export::atomic::write_atomic(&path, text.as_bytes())
            .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
        self.file_groom = self.groom.clone();
        self.dirty.clear();
        self.edit_error = None;
        Ok(path)
    }

    /// Run the GPU stages still pending (upload and interpolation) before a frame at `quality`; returns the interpolate pass
    /// if it ran. On failure the last prepared strands stay and the error is kept in `edit_error`.
    pub fn prepare(&mut self, renderer: &Renderer, quality: Quality) -> Result<Option<Pass>, GpuError> {
        let fresh = match quality {
            Quality::Groom => self.pending < Stage::Prepare && self.prepared.is_some(),
            Quality::Preview => !self.preview_stale && self.preview.is_some(),
        };
        if quality == Quality::Groom && self.pending < Stage::Prepare {
            self.pending = Stage::None;
        }
        if fresh {
            return Ok(None);
        }
        // With a simulation: the scene posed by its head, with its guides.
        let mut posed = self.sim.as_ref().map(|s| s.posed(&self.scene, &self.groom));
        let target = posed.as_mut().unwrap_or(&mut self.scene);
        target.loaded.groom = at_quality(&self.groom, quality);
        let result = renderer.prepare(target);
        self.scene.loaded.groom = self.groom.clone();
        match quality {
            Quality::Groom => self.pending = Stage::None,
            Quality::Preview => self.preview_stale = false,
        }
        match result {
            Ok((prepared, pass)) => {
                match quality {
                    Quality::Groom => self.prepared = Some(prepared),
                    Quality::Preview => self.preview = Some(prepared),
                }
                Ok(Some(pass))
            }
            Err(e) => {
                self.edit_error = Some(e.to_string());
                Err(e)
            }
        }
    }

    /// Whether a preview differs from the groom's own frame (a groom already at the preview's settings has none).
    pub fn preview_differs(&self) -> bool {
        let mut preview = at_quality(&self.groom, Quality::Preview);
        preview.preset = self.groom.preset;
        preview != self.groom
    }

    /// Render the beauty layer of the groom on screen at `width` x `height` and `quality` (runs pending stages first).
    pub fn render(
        &mut self,
        renderer: &Renderer,
        width: u32,
        height: u32,
        quality: Quality,
    ) -> Result<Frame, GpuError> {
        let interpolate = self.prepare(renderer, quality).ok().flatten();
        let prepared = match quality {
            Quality::Groom => &self.prepared,
            Quality::Preview => &self.preview,
        };
        let Some(prepared) = prepared else {
            return Err(GpuError::Stage {
                stage: "interpolate",
                message: self.edit_error.clone().unwrap_or_default(),
            });
        };
        let request = Request {
            width: width.max(1),
            height: height.max(1),
            layers: vec![Layer::Beauty],
            floor: false,
        };
        let frame = renderer.render(&at_quality(&self.groom, quality), prepared, &request)?;
        Ok(match interpolate {
            Some(pass) => frame.with_prepare(pass),
            None => frame,
        })
    }

    /// Start, restart or stop the simulation to match the groom on screen: started at rest when `dynamics.enabled`
    /// (again after a bake, a valid reload or a new `animation.start_frame`), dropped when off. True when the guides
    /// on screen changed (the strands are then prepared again).
    pub fn sync_sim(&mut self, gpu: &crate::render::Gpu) -> bool {
        let want = self.groom.dynamics.enabled;
        let current = self
            .sim
            .as_ref()
            .is_some_and(|s| self.sim_scene == self.scene_version && s.start_frame == self.groom.animation.start_frame);
        if want && current {
            return false;
        }
        if !want {
            return match self.sim.take() {
                Some(_) => {
                    eprintln!("sim: off (dynamics.enabled = false)");
                    self.need(Stage::Prepare);
                    true
                }
                None => false,
            };
        }
        let was_playing = self.sim.as_ref().is_some_and(|s| s.playing);
        match LiveSim::new(&self.scene, &self.groom, Some(gpu)) {
            Ok(mut s) => {
                s.set_playing(was_playing);
                eprintln!(
                    "sim: at rest at frame {} ({} guides, {} sub-steps of 1/{} s a frame)",
                    s.frame,
                    self.scene.guides.count(),
                    self.groom.dynamics.substeps,
                    self.groom.dynamics.fps * self.groom.dynamics.substeps as f32
                );
                self.sim = Some(s);
            }
            Err(e) => {
                self.edit_error = Some(format!("the simulation cannot start: {e}"));
                self.sim = None;
            }
        }
        self.sim_scene = self.scene_version;
        self.need(Stage::Prepare);
        true
    }

    /// Advance a playing simulation with the wall clock; true when it moved (the strands are then prepared again).
    pub fn advance_sim(&mut self, gpu: &crate::render::Gpu, now: Instant) -> bool {
        let Some(sim) = self.sim.as_mut() else { return false };
        match sim.tick(Some(gpu), &self.scene, &self.groom, now) {
            Ok(0) => false,
            Ok(_) => {
                self.need(Stage::Prepare);
                true
            }
            Err(e) => {
                sim.set_playing(false);
                self.edit_error = Some(format!("the simulation stopped: {e}"));
                false
            }
        }
    }

    /// Whether a simulation is running with the wall clock.
    pub fn sim_playing(&self) -> bool {
        self.sim.as_ref().is_some_and(|s| s.playing)
    }

    /// Play, pause, step, reset or turn the head; true when the guides on screen changed.
    pub fn sim_action(&mut self, gpu: &crate::render::Gpu, action: SimAction) -> bool {
        let Some(sim) = self.sim.as_mut() else {
            self.edit_error = Some("no simulation: set dynamics.enabled to simulate the guides".into());
            return false;
        };
        let moved = match action {
            SimAction::TogglePlay => {
                let on = !sim.playing;
                sim.set_playing(on);
                match on {
                    true => eprintln!("sim: playing from frame {}", sim.frame),
                    false => eprintln!("sim: paused at frame {}", sim.frame),
                }
                false
            }
            SimAction::Step => {
                sim.set_playing(false);
                match sim.step(Some(gpu), &self.scene, &self.groom) {
                    Ok(()) => {
                        eprintln!("sim: stepped to frame {}", sim.frame);
                        true
                    }
                    Err(e) => {
                        self.edit_error = Some(format!("the simulation stopped: {e}"));
                        false
                    }
                }
            }
            SimAction::Reset => {
                sim.reset(Some(gpu));
                eprintln!("sim: reset to rest at frame {}", sim.frame);
                true
            }
            SimAction::Turn(yaw, pitch) => {
                sim.turn(yaw, pitch);
                eprintln!(
                    "sim: head turn yaw {:.1} pitch {:.1} degrees",
                    sim.turn_deg[0], sim.turn_deg[1]
                );
                false
            }
            SimAction::Straighten => {
                sim.turn_deg = [0.0, 0.0];
                eprintln!("sim: head turn yaw 0.0 pitch 0.0 degrees");
                false
            }
        };
        if moved {
            self.need(Stage::Prepare);
        }
        moved
    }

    /// Guides, strands and vertices of the groom on screen.
    pub fn counts(&self) -> (u64, u64, u64) {
        let guides = self.scene.guides.count() as u64;
        let strands = guides * self.groom.strands.drawn_per_guide() as u64;
        (guides, strands, strands * self.groom.strands.vertices as u64)
    }
}
