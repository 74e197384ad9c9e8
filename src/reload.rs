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
    /// The mesh and hair map the last groom that parsed names (watched even while they are missing or broken, so
    /// creating or fixing them triggers a reload).
    assets: Vec<PathBuf>,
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
        let mut r = Reloader {
            path: path.to_path_buf(),
            overrides: overrides.to_vec(),
            assets: Vec::new(),
            scene: None,
            error: None,
            generation: 0,
        };
        r.reload();
        r
    }

    /// Load and bake again; swap only on success.
    pub fn reload(&mut self) -> Outcome {
        let opened = groom::open(Some(&self.path), &self.overrides).inspect(|input| {
            self.assets = input.groom().assets().into_iter().map(|(p, _)| p).collect();
        });
        match opened.and_then(groom::scene) {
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

    /// Every file a reload depends on: the groom, and the mesh, hair map and curves file the last groom that parsed names (whether
    /// or not they exist yet).
    pub fn watched(&self) -> Vec<PathBuf> {
        std::iter::once(self.path.clone())
            .chain(self.assets.iter().cloned())
            .collect()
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
        Debounce {
            window,
            last_event: None,
        }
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
        self.last_event
            .map(|t| self.window.saturating_sub(now.duration_since(t)))
    }
}

/// File watching: the parent directories of a set of files, filtered to those files.
pub struct Watcher {
    _debouncer: notify_debouncer_mini::Debouncer<notify_debouncer_mini::notify::RecommendedWatcher>,
    events: std::sync::mpsc::Receiver<notify_debouncer_mini::DebounceEventResult>,
    files: HashSet<PathBuf>,
    debounce: Debounce,
    /// Some watched file's directory did not exist: its nearest existing ancestor is watched instead, and the
    /// watcher must be made again once the directory appears (`incomplete`).
    incomplete: bool,
}

fn normalise(p: &Path) -> PathBuf {
    let absolute = if p.is_absolute() {
        p.to_path_buf()
    } else {
        std::env::current_dir().unwrap_or_default().join(p)
    };
    match (
        absolute.parent().and_then(|d| std::fs::canonicalize(d).ok()),
        absolute.file_name(),
    ) {
        (Some(dir), Some(name)) => dir.join(name),
        _ => absolute,
    }
}

impl Watcher {
    /// Watch `files` (their directories, non-recursively) with quiet window `window`.
    pub fn new(files: &[PathBuf], window: Duration) -> Result<Watcher, String> {
        let (tx, rx) = std::sync::mpsc::channel();
        let mut debouncer =
            notify_debouncer_mini::new_debouncer(Duration::from_millis(25), tx).map_err(|e| e.to_string())?;
        let files: HashSet<PathBuf> = files.iter().map(|f| normalise(f)).collect();
        let dirs: HashSet<PathBuf> = files.iter().filter_map(|f| f.parent().map(Path::to_path_buf)).collect();
        let mut incomplete = false;
        for dir in dirs {
            // A directory that does not exist yet: watch the nearest one that does, to see it created.
            let existing = dir
                .ancestors()
                .find(|d| d.is_dir())
                .unwrap_or(Path::new("/"))
                .to_path_buf();
            incomplete |= existing != dir;
            debouncer
                .watcher()
                .watch(&existing, notify_debouncer_mini::notify::RecursiveMode::NonRecursive)
                .map_err(|e| format!("cannot watch {}: {e}", existing.display()))?;
        }
        Ok(Watcher {
            _debouncer: debouncer,
            events: rx,
            files,
            debounce: Debounce::new(window),
            incomplete,
        })
    }

    /// Whether a watched file's directory was missing when this watcher was made (make it again after a reload).
    pub fn incomplete(&self) -> bool {
        self.incomplete
    }

    /// An event at `path` matters: it is a watched file, or a directory on the way to one.
    fn relevant(&self, path: &Path) -> bool {
        let path = normalise(path);
        self.files
            .iter()
            .any(|f| *f == path || (self.incomplete && f.starts_with(&path)))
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
            let wait = self
                .debounce
                .remaining(now)
                .unwrap_or(deadline - now)
                .min(deadline - now);
            match self.events.recv_timeout(wait.max(Duration::from_millis(1))) {
                Ok(Ok(notify_debouncer_mini::DebouncedEventBatch::Events(events))) => {
                    if events.iter().any(|e| self.relevant(&e.path)) {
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
