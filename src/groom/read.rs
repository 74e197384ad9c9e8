//! Reading user files: a path and a size cap in; the bytes of a regular file out, or an error that says why not (a FIFO, a device, a directory, a file past the cap).
//!
//! Every file comb reads on a user's behalf (grooms, baked files, meshes and their buffers, hair maps, EXR inputs)
//! goes through here, so none of them can block on a FIFO, stream `/dev/zero` until memory runs out, or allocate
//! more than its cap. The caps are documented in README.md ("Limits").

use std::fs::File;
use std::io::{self, Read};
use std::path::Path;

/// Largest groom file (RON text; a real groom is a few KiB).
pub const MAX_GROOM_BYTES: u64 = 64 << 20;
/// Largest glTF file, and largest external buffer of one.
pub const MAX_MESH_BYTES: u64 = 1 << 30;
/// Largest hair map file (PNG or JPEG, before decoding).
pub const MAX_HAIR_MAP_BYTES: u64 = 256 << 20;
/// Largest baked guide file (1,000,000 guides of 64 control points are 0.8 GB).
pub const MAX_BAKED_BYTES: u64 = 2 << 30;
/// Largest EXR `comb compare` reads.
pub const MAX_EXR_BYTES: u64 = 2 << 30;

/// What a path that is not a regular file is (`a FIFO (named pipe)`, ...), None for a regular file (or a symlink to one).
pub fn not_regular(meta: &std::fs::Metadata) -> Option<&'static str> {
    if meta.is_file() {
        None
    } else {
        Some(kind(meta))
    }
}

/// What a path is, for an error message.
fn kind(meta: &std::fs::Metadata) -> &'static str {
    use std::os::unix::fs::FileTypeExt;
    let t = meta.file_type();
    if t.is_dir() {
        "a directory"
    } else if t.is_fifo() {
        "a FIFO (named pipe)"
    } else if t.is_char_device() {
        "a character device"
    } else if t.is_block_device() {
        "a block device"
    } else if t.is_socket() {
        "a socket"
    } else {
        "not a regular file"
    }
}

fn refuse(message: String) -> io::Error {
    io::Error::new(io::ErrorKind::InvalidInput, message)
}

/// Open `path` for reading only if it is a regular file (checked before opening, and again on the open file, which is
/// opened non-blocking so a FIFO swapped in between cannot block the open).
pub fn open_regular(path: &Path) -> io::Result<File> {
    let meta = std::fs::metadata(path)?;
    if !meta.is_file() {
        return Err(refuse(format!(
            "{} is {}, not a regular file",
            path.display(),
            kind(&meta)
        )));
    }
    use std::os::unix::fs::OpenOptionsExt;
    let file = std::fs::OpenOptions::new()
        .read(true)
        .custom_flags(libc::O_NONBLOCK)
        .open(path)?;
    let meta = file.metadata()?;
    if !meta.is_file() {
        return Err(refuse(format!(
            "{} is {}, not a regular file",
            path.display(),
            kind(&meta)
        )));
    }
    Ok(file)
}

/// The first `n` bytes (fewer if the file is shorter) of a regular file: enough to tell a baked file from a groom.
pub fn head(path: &Path, n: u64) -> io::Result<Vec<u8>> {
    let mut bytes = Vec::new();
    open_regular(path)?.take(n).read_to_end(&mut bytes)?;
    Ok(bytes)
}

/// Read a whole regular file of at most `cap` bytes.
pub fn read_regular(path: &Path, cap: u64) -> io::Result<Vec<u8>> {
    let file = open_regular(path)?;
    let len = file.metadata()?.len();
    if len > cap {
        return Err(refuse(format!(
            "{} is {len} bytes, over the {cap}-byte limit for this kind of file",
            path.display()
        )));
    }
    let mut bytes = Vec::with_capacity(len as usize);
    // The file may grow after the check: read at most one byte past the cap to see it.
    file.take(cap + 1).read_to_end(&mut bytes)?;
    if bytes.len() as u64 > cap {
        return Err(refuse(format!(
            "{} grew past the {cap}-byte limit while being read",
            path.display()
        )));
    }
    Ok(bytes)
}

/// What a Git LFS pointer says, when `bytes` is one (a small text file `version https://git-lfs.github.com/spec/v1`,
/// `oid sha256:...`, `size N` that a clone without `git lfs pull` holds in place of the real file), whatever the
/// file's name: the message that says so, for every asset comb reads.
pub fn lfs_pointer(bytes: &[u8]) -> Option<String> {
    const MAGIC: &[u8] = b"version https://git-lfs.github.com/spec/";
    if bytes.len() > 1024 || !bytes.starts_with(MAGIC) {
        return None;
    }
    let text = String::from_utf8_lossy(bytes);
    let field = |key: &str| text.lines().find_map(|l| l.strip_prefix(key)).map(str::trim);
    let oid = field("oid ").unwrap_or("?");
    let size = field("size ").unwrap_or("?");
    Some(format!(
        "this is a Git LFS pointer (oid {oid}, {size} bytes), not the file itself: fetch it with `git lfs pull` in its repository"
    ))
}

/// The folder a file's relative references resolve against: its parent, or the current directory for a bare file
/// name (`g.ron`'s parent is the empty path, which `canonicalize` and `read_dir` refuse).
pub fn folder_of(file: &std::path::Path) -> std::path::PathBuf {
    match file.parent() {
        Some(dir) if !dir.as_os_str().is_empty() => dir.to_path_buf(),
        _ => std::path::PathBuf::from("."),
    }
}

/// A glTF's buffer or image file named by a relative URI, which must stay inside `base` (the glTF's folder).
pub fn read_uri(uri: &str, base: Option<&Path>) -> std::result::Result<Vec<u8>, String> {
    let base =
        base.ok_or("an external buffer needs the glTF's folder, and this mesh has none (bundled or in memory)")?;
    let decoded = urlencoding::decode(uri).map_err(|_| "the URI's %-escapes are not UTF-8")?;
    if decoded.contains("://") || Path::new(decoded.as_ref()).is_absolute() {
        return Err("only relative file URIs inside the glTF's folder are read".into());
    }
    // A bare folder (the empty path of a glTF named without one) is the current directory.
    let base = if base.as_os_str().is_empty() {
        Path::new(".")
    } else {
        base
    };
    let path = base.join(decoded.as_ref());
    let inside = |p: &Path| -> std::io::Result<bool> { Ok(p.canonicalize()?.starts_with(base.canonicalize()?)) };
    match inside(&path) {
        Ok(true) => {}
        Ok(false) => return Err("it leaves the glTF's folder; comb reads buffers only from there".into()),
        Err(e) => return Err(format!("cannot read it: {e}")),
    }
    read_regular(&path, MAX_MESH_BYTES).map_err(|e| format!("cannot read it: {e}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_regular_files_within_the_cap_are_read() {
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("a.txt");
        std::fs::write(&file, b"hello").unwrap();
        assert_eq!(read_regular(&file, 5).unwrap(), b"hello");
        assert!(read_regular(&file, 4).unwrap_err().to_string().contains("limit"));
        assert!(read_regular(dir.path(), 1 << 20)
            .unwrap_err()
            .to_string()
            .contains("directory"));
        assert!(read_regular(Path::new("/dev/zero"), 1 << 20)
            .unwrap_err()
            .to_string()
            .contains("character device"));
        let fifo = dir.path().join("pipe");
        let c = std::ffi::CString::new(fifo.to_str().unwrap()).unwrap();
        assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
        // Nothing writes to the FIFO: opening it for reading would block forever.
        assert!(read_regular(&fifo, 1 << 20).unwrap_err().to_string().contains("FIFO"));
    }
}
