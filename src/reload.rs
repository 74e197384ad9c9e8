//! Live reload: a groom path (+ overrides) and file-system events in, the last good baked scene, the current error and a debounced "reload now" out.
//!
//! Editors save in several steps (write, rename, chmod), so events are debounced: a reload
//! happens once the watched files have been quiet for the debounce window. Parent
//! directories are watched, not the files, so a save by rename keeps being seen. A failed
//! reload never replaces the last good scene; it only sets `error` until the next good save.

use crate::groom::{self, GroomError, Scene};
use std::collections::HashSet;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// Default quiet window before a reload.
pub const DEBOUNCE: Duration = Duration::from_millis(200);

/// What a reload did.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Outcome {
    /// The new groom was valid and baked: it replaced the scene.
    Swapped,
    /// The new groom was invalid: the last good scene stays, `error` says why.
    Kept,
}

/// The reload state machine (no window, no GPU).
pub struct Reloader {
    path: PathBuf,
    overrides: Vec<String>,
    /// The last scene that loaded and baked (None until one has).
    pub scene: Option<Scene>,
    /// The error of the last attempt, if it failed (file:line:column and message).
    pub error: Option<String>,
    /// Successful loads so far.
    pub generation: u64,
}

impl Reloader {
    /// Load `path` once; a failure is recorded in `error`, not returned.
    pub fn open(path: &Path, overrides: &[String]) -> Reloader {
        let mut r = Reloader { path: path.to_path_buf(), overrides: overrides.to_vec(), scene: None, error: None, generation: 0 };
        r.reload();
        r
    }

    /// Load and bake again; swap only on success.
    pub fn reload(&mut self) -> Outcome {
        match groom::open(Some(&self.path), &self.overrides).and_then(groom::scene) {
            Ok(scene) => {
                self.scene = Some(scene);
                self.error = None;
                self.generation += 1;
                Outcome::Swapped
            }
            Err(e) => {
                self.error = Some(describe(&e));
                Outcome::Kept
            }
        }
    }

    /// Every file the current scene depends on: the groom, its mesh and its hair map.
    pub fn watched(&self) -> Vec<PathBuf> {
        let mut files = vec![self.path.clone()];
        if let Some(scene) = &self.scene {
            let g = &scene.loaded.groom;
            files.extend(scene.loaded.origin.resolve(&g.scalp.mesh));
            if let Some(map) = &g.scalp.hair_map {
                files.extend(scene.loaded.origin.resolve(map));
            }
        }
        files
    }
}

fn describe(e: &GroomError) -> String {
    e.to_string()
}

/// Quiet-period debouncing with an injected clock: events push the deadline out; `due` fires once.
#[derive(Clone, Debug)]
pub struct Debounce {
    window: Duration,
    last_event: Option<Instant>,
}

impl Debounce {
    /// A debouncer with this quiet window.
    pub fn new(window: Duration) -> Debounce {
        Debounce { window, last_event: None }
    }

    /// A relevant event happened at `now`.
    pub fn event(&mut self, now: Instant) {
        self.last_event = Some(now);
    }

    /// True once, when the files have been quiet for the window since the last event.
    pub fn due(&mut self, now: Instant) -> bool {
        match self.last_event {
            Some(t) if now.duration_since(t) >= self.window => {
                self.last_event = None;
                true
            }
            _ => false,
        }
    }

    /// Time until `due` can fire (None when nothing is pending).
    pub fn remaining(&self, now: Instant) -> Option<Duration> {
        self.last_event.map(|t| self.window.saturating_sub(now.duration_since(t)))
    }
}

/// File watching: the parent directories of a set of files, filtered to those files.
pub struct Watcher {
    _debouncer: notify_debouncer_mini::Debouncer<notify_debouncer_mini::notify::RecommendedWatcher>,
    events: std::sync::mpsc::Receiver<notify_debouncer_mini::DebounceEventResult>,
    files: HashSet<PathBuf>,
    debounce: Debounce,
}

fn normalise(p: &Path) -> PathBuf {
    let absolute = if p.is_absolute() { p.to_path_buf() } else { std::env::current_dir().unwrap_or_default().join(p) };
    match (absolute.parent().and_then(|d| std::fs::canonicalize(d).ok()), absolute.file_name()) {
        (Some(dir), Some(name)) => dir.join(name),
        _ => absolute,
    }
}

impl Watcher {
    /// Watch `files` (their directories, non-recursively) with quiet window `window`.
    pub fn new(files: &[PathBuf], window: Duration) -> Result<Watcher, String> {
        let (tx, rx) = std::sync::mpsc::channel();
        let mut debouncer = notify_debouncer_mini::new_debouncer(Duration::from_millis(25), tx).map_err(|e| e.to_string())?;
        let files: HashSet<PathBuf> = files.iter().map(|f| normalise(f)).collect();
        let dirs: HashSet<PathBuf> = files.iter().filter_map(|f| f.parent().map(Path::to_path_buf)).collect();
        for dir in dirs {
            debouncer
                .watcher()
                .watch(&dir, notify_debouncer_mini::notify::RecursiveMode::NonRecursive)
                .map_err(|e| format!("cannot watch {}: {e}", dir.display()))?;
        }
        Ok(Watcher { _debouncer: debouncer, events: rx, files, debounce: Debounce::new(window) })
    }

    /// Block until a watched file changed and then stayed quiet for the window, or `timeout` passed.
    /// Returns true when a reload is due.
    pub fn wait(&mut self, timeout: Duration) -> bool {
        let deadline = Instant::now() + timeout;
        loop {
            let now = Instant::now();
            if self.debounce.due(now) {
                return true;
            }
            if now >= deadline {
                return false;
            }
            let wait = self.debounce.remaining(now).unwrap_or(deadline - now).min(deadline - now);
            match self.events.recv_timeout(wait.max(Duration::from_millis(1))) {
                Ok(Ok(notify_debouncer_mini::DebouncedEventBatch::Events(events))) => {
                    if events.iter().any(|e| self.files.contains(&normalise(&e.path))) {
                        self.debounce.event(Instant::now());
                    }
                }
                // Missed events: the files may have changed, so reload to be safe.
                Ok(Ok(_rescan)) => self.debounce.event(Instant::now()),
                Ok(Err(_)) | Err(std::sync::mpsc::RecvTimeoutError::Timeout) => {}
                Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => return false,
            }
        }
    }
}
