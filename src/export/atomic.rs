//! Atomic file output: bytes + destinations in; every destination replaced whole (temp file in the same directory, fsync, rename), all of them or none, out.
//!
//! A reader (a compositor polling an EXR, a farm job) sees the old file or the new one, never a partial one; a failure
//! leaves the old files untouched, no temp file and no directory it created behind. Only regular files are replaced
//! (never `/dev/null`, a FIFO or a directory), and never a file the command reads. Temp files are named
//! `.NAME.PID.tmp`: SIGINT and SIGTERM remove the ones in flight (see [`on_termination`]), and the next write next to
//! an output removes those of processes that no longer run (SIGKILL).

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// Temp files being written now, removed if the process is told to stop.
static IN_FLIGHT: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

fn in_flight() -> std::sync::MutexGuard<'static, Vec<PathBuf>> {
    IN_FLIGHT.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// Why an output path is refused.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// The path exists and is not a regular file.
    #[error("{0}: is {1}; comb replaces only regular files")]
    NotRegular(PathBuf, &'static str),
    /// The path is one of the command's inputs (or another of its outputs).
    #[error("{0}: is also {1}; refusing to replace it")]
    Collides(PathBuf, String),
}

/// Check each output before anything is computed: an existing one must be a regular file, none may be an input or
/// another output. `inputs` are (path, what it is) pairs.
pub fn check_outputs(outputs: &[&Path], inputs: &[(&Path, &str)]) -> Result<(), OutputError> {
    let same = |a: &Path, b: &Path| match (a.canonicalize(), b.canonicalize()) {
        (Ok(x), Ok(y)) => x == y,
        _ => false,
    };
    for (i, out) in outputs.iter().enumerate() {
        if let Some(kind) = std::fs::metadata(out)
            .ok()
            .as_ref()
            .and_then(crate::groom::read::not_regular)
        {
            return Err(OutputError::NotRegular(out.to_path_buf(), kind));
        }
        for (input, what) in inputs {
            if same(out, input) {
                return Err(OutputError::Collides(out.to_path_buf(), format!("the {what}")));
            }
        }
        for other in &outputs[..i] {
            if same(out, other) || out == other {
                return Err(OutputError::Collides(
                    out.to_path_buf(),
                    "another output of this command".into(),
                ));
            }
        }
    }
    Ok(())
}

/// Write `bytes` to `path` atomically.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    write_all(&[(path, bytes)])
}

/// Write to `path` atomically through a callback that fills the temp file.
pub fn write_atomic_with(
    path: &Path,
    fill: impl FnOnce(&mut std::fs::File) -> std::io::Result<()>,
) -> std::io::Result<()> {
    check_outputs(&[path], &[]).map_err(|e| std::io::Error::new(std::io::ErrorKind::InvalidInput, e.to_string()))?;
    let tmp = temp_for(path)?;
    let result = fill_temp(&tmp, fill).and_then(|()| std::fs::rename(&tmp, path));
    finish(&[tmp], result)
}

/// Write every file or none: directories that are missing are created, every temp file is written and synced, and
/// only then are they renamed over their destinations. On any failure the temps and the created directories are
/// removed and no destination changes.
pub fn write_all(files: &[(&Path, &[u8])]) -> std::io::Result<()> {
    // Whoever calls, a device node, FIFO or directory is never renamed over.
    let outputs: Vec<&Path> = files.iter().map(|(p, _)| *p).collect();
    check_outputs(&outputs, &[]).map_err(|e| std::io::Error::new(std::io::ErrorKind::InvalidInput, e.to_string()))?;
    let mut created: Vec<PathBuf> = Vec::new();
    let result = (|| {
        for (path, _) in files {
            if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
                create_dirs(dir, &mut created)?;
            }
        }
        Ok(())
    })();
    let mut temps = Vec::new();
    let result = result.and_then(|()| {
        for (path, bytes) in files {
            let tmp = temp_for(path)?;
            temps.push(tmp.clone());
            fill_temp(&tmp, |f| f.write_all(bytes))?;
        }
        for ((path, _), tmp) in files.iter().zip(&temps) {
            std::fs::rename(tmp, path)?;
        }
        Ok(())
    });
    let result = finish(&temps, result);
    if result.is_err() {
        for dir in created.iter().rev() {
            let _ = std::fs::remove_dir(dir);
        }
    }
    result
}

/// Create `dir` and its missing parents, recording each one created.
fn create_dirs(dir: &Path, created: &mut Vec<PathBuf>) -> std::io::Result<()> {
    if dir.exists() {
        return Ok(());
    }
    if let Some(parent) = dir.parent().filter(|p| !p.as_os_str().is_empty()) {
        create_dirs(parent, created)?;
    }
    std::fs::create_dir(dir)?;
    created.push(dir.to_path_buf());
    Ok(())
}

/// The temp file next to `path` (registered as in flight); stale temps of dead processes beside it are removed first.
fn temp_for(path: &Path) -> std::io::Result<PathBuf> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let name = path
        .file_name()
        .ok_or_else(|| std::io::Error::new(std::io::ErrorKind::InvalidInput, "output path has no file name"))?;
    let name = name.to_string_lossy();
    remove_stale(&dir, &name);
    let tmp = dir.join(format!(".{name}.{}.tmp", std::process::id()));
    in_flight().push(tmp.clone());
    Ok(tmp)
}

fn fill_temp(tmp: &Path, fill: impl FnOnce(&mut std::fs::File) -> std::io::Result<()>) -> std::io::Result<()> {
    let mut file = std::fs::File::create(tmp)?;
    fill(&mut file)?;
    file.sync_all()
}

/// Forget the temps (renamed, or removed on failure).
fn finish(temps: &[PathBuf], result: std::io::Result<()>) -> std::io::Result<()> {
    if result.is_err() {
        for tmp in temps {
            let _ = std::fs::remove_file(tmp);
        }
    }
    in_flight().retain(|t| !temps.contains(t));
    result
}

/// Remove `.NAME.PID.tmp` files in `dir` whose process no longer runs (left by a SIGKILL or a power cut).
fn remove_stale(dir: &Path, name: &str) {
    let prefix = format!(".{name}.");
    let Ok(entries) = std::fs::read_dir(dir) else { return };
    for entry in entries.flatten() {
        let file = entry.file_name();
        let file = file.to_string_lossy();
        let Some(pid) = file
            .strip_prefix(&prefix)
            .and_then(|rest| rest.strip_suffix(".tmp"))
            .and_then(|p| p.parse::<u32>().ok())
        else {
            continue;
        };
        if pid != std::process::id() && !Path::new(&format!("/proc/{pid}")).exists() {
            let _ = std::fs::remove_file(entry.path());
        }
    }
}

/// Remove every temp file in flight (called on SIGINT / SIGTERM before the process exits).
pub fn remove_in_flight() {
    for tmp in in_flight().drain(..) {
        let _ = std::fs::remove_file(tmp);
    }
}

/// From now on, SIGINT and SIGTERM remove the temp files in flight and exit with 128 + the signal's number. Call once,
/// first thing in `main`, before any other thread starts: the signals are blocked in every thread and taken by one
/// thread that waits for them.
pub fn on_termination() {
    // SAFETY: plain libc calls on a locally owned signal set; the mask is set before other threads exist, so every
    // thread inherits it and only the waiting thread receives these signals.
    unsafe {
        let mut set: libc::sigset_t = std::mem::zeroed();
        libc::sigemptyset(&mut set);
        libc::sigaddset(&mut set, libc::SIGINT);
        libc::sigaddset(&mut set, libc::SIGTERM);
        if libc::pthread_sigmask(libc::SIG_BLOCK, &set, std::ptr::null_mut()) != 0 {
            return;
        }
        let set = SigSet(set);
        std::thread::Builder::new()
            .name("comb-signals".into())
            .spawn(move || {
                let set = set;
                let mut signal = 0;
                if libc::sigwait(&set.0, &mut signal) == 0 {
                    remove_in_flight();
                    // _exit, not exit: atexit handlers and static destructors (the Vulkan driver's among them) must not
                    // run while the render threads are still using them; a SIGTERM mid-frame crashed with SIGSEGV.
                    libc::_exit(128 + signal);
                }
            })
            .ok();
    }
}

struct SigSet(libc::sigset_t);
// SAFETY: a sigset_t is plain data.
unsafe impl Send for SigSet {}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn all_or_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let a = dir.path().join("a.txt");
        std::fs::write(&a, b"old").unwrap();
        // The second destination's directory cannot be made (a file is in the way): nothing changes.
        let blocker = dir.path().join("file");
        std::fs::write(&blocker, b"x").unwrap();
        let b = blocker.join("sub/b.txt");
        assert!(write_all(&[(&a, b"new"), (&b, b"new")]).is_err());
        assert_eq!(std::fs::read(&a).unwrap(), b"old");
        let c = dir.path().join("new/dir/c.txt");
        let d = dir.path().join("new/dir/file/d.txt");
        std::fs::create_dir_all(dir.path().join("new/dir")).unwrap();
        std::fs::write(dir.path().join("new/dir/file"), b"x").unwrap();
        assert!(write_all(&[(&c, b"1"), (&d, b"2")]).is_err());
        assert!(!c.exists(), "the first output is not committed when the second fails");
        let names: Vec<_> = std::fs::read_dir(dir.path().join("new/dir"))
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, vec![std::ffi::OsString::from("file")], "no temp left: {names:?}");
        write_all(&[(&a, b"1"), (&dir.path().join("x/y/z.txt"), b"2")]).unwrap();
        assert_eq!(std::fs::read(dir.path().join("x/y/z.txt")).unwrap(), b"2");
    }

    #[test]
    fn stale_temps_of_dead_processes_are_removed() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("out.exr");
        // PIDs above the kernel's pid_max (4,194,304 at most) never run.
        let stale = dir.path().join(".out.exr.4999999.tmp");
        let live = dir.path().join(format!(".out.exr.{}.tmp", std::process::id()));
        std::fs::write(&stale, b"partial").unwrap();
        std::fs::write(&live, b"ours").unwrap();
        write_atomic(&out, b"done").unwrap();
        assert!(!stale.exists(), "a dead process's temp is cleaned");
        assert!(!live.exists(), "our own temp became the output");
        assert_eq!(std::fs::read(&out).unwrap(), b"done");
    }

    #[test]
    fn only_regular_files_that_are_not_inputs_are_replaced() {
        let dir = tempfile::tempdir().unwrap();
        let input = dir.path().join("g.ron");
        std::fs::write(&input, b"()").unwrap();
        let out = dir.path().join("o.exr");
        assert!(check_outputs(&[&out], &[(&input, "groom")]).is_ok());
        assert!(matches!(
            check_outputs(&[Path::new("/dev/null")], &[]),
            Err(OutputError::NotRegular(_, "a character device"))
        ));
        assert!(matches!(
            check_outputs(&[dir.path()], &[]),
            Err(OutputError::NotRegular(_, "a directory"))
        ));
        assert!(matches!(
            check_outputs(&[&input], &[(&input, "groom")]),
            Err(OutputError::Collides(..))
        ));
        assert!(matches!(
            check_outputs(&[&out, &out], &[]),
            Err(OutputError::Collides(..))
        ));
    }
}
