//! Atomic file output: write into a temporary file in the target's folder,
//! then rename over the target, so a failed run never leaves half a file.

use crate::error::{Error, Result};
use std::io::{BufWriter, Write};
use std::path::Path;

/// Calls `write` with a buffered writer on a temporary file beside `path` and
/// renames it to `path` only if `write` succeeded. (No fsync: the rename
/// protects against failed runs, not power loss, as most build tools do.)
pub fn write_atomic<F>(path: &Path, write: F) -> Result<()>
where
    F: FnOnce(&mut dyn Write) -> std::io::Result<()>,
{
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    let mut builder = tempfile::Builder::new();
    builder.prefix(".shellprint-").suffix(".part");
    // Temporary files are private (0600) by default; the result is an
    // ordinary output file, so ask for 0666 and let the umask decide.
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        builder.permissions(std::fs::Permissions::from_mode(0o666));
    }
    let tmp = builder
        .tempfile_in(dir)
        .map_err(|e| Error::write(path, e))?;
    {
        let mut out = BufWriter::with_capacity(1 << 20, tmp.as_file());
        write(&mut out).map_err(|e| Error::write(path, e))?;
        out.flush().map_err(|e| Error::write(path, e))?;
    }
    tmp.persist(path).map_err(|e| Error::write(path, e.error))?;
    Ok(())
}
