//! Writing files so that a failure never leaves a half-written file or clobbers a good one.

use std::io::Write;
use std::path::Path;

/// Writes `bytes` to a temporary file beside `path`, syncs it, then renames it over `path`.
///
/// On failure the temporary file is removed and `path` is untouched; the error says which step
/// failed ("write" or "rename").
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), (&'static str, std::io::Error)> {
    write_parts_atomically(path, &[bytes])
}

/// [`write_atomically`] for a file given as consecutive parts (written in order, not joined in
/// memory first).
pub fn write_parts_atomically(path: &Path, parts: &[&[u8]]) -> Result<(), (&'static str, std::io::Error)> {
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = dir.join(format!(".{name}.tmp-{}", std::process::id()));
    let result = (|| {
        let mut f = std::fs::File::create(&tmp).map_err(|e| ("write", e))?;
        for part in parts {
            f.write_all(part).map_err(|e| ("write", e))?;
        }
        f.sync_all().map_err(|e| ("write", e))?;
        std::fs::rename(&tmp, path).map_err(|e| ("rename", e))
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}
