//! Writing files so that a failure never leaves a half-written file or clobbers a good one.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// Makes temporary names unique within the process (parallel exports beside each other).
static NEXT_TEMP: AtomicU64 = AtomicU64::new(0);

/// The folder a file goes into: its parent, or "." for a bare file name.
pub(crate) fn parent_dir(path: &Path) -> &Path {
    path.parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."))
}

/// What failed ("write" or "rename") and the OS error.
pub(crate) type WriteError = (&'static str, std::io::Error);

/// A complete, synced temporary file beside its destination, not yet renamed into place.
/// Dropping it without [`StagedFile::commit`] removes it.
#[derive(Debug)]
pub(crate) struct StagedFile {
    temp: PathBuf,
    path: PathBuf,
    committed: bool,
}

impl StagedFile {
    /// Writes `parts` (in order) to a temporary file beside `path` and syncs it.
    pub(crate) fn stage(path: &Path, parts: &[&[u8]]) -> Result<Self, WriteError> {
        let mut w = StagedWriter::create(path)?;
        for part in parts {
            w.write(part)?;
        }
        w.finish()
    }

    /// An empty temporary file beside `path`, open for writing.
    fn create(path: &Path) -> Result<(Self, std::fs::File), WriteError> {
        let dir = parent_dir(path);
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let unique = NEXT_TEMP.fetch_add(1, Ordering::Relaxed);
        let staged = Self {
            temp: dir.join(format!(".{name}.tmp-{}-{unique}", std::process::id())),
            path: path.to_path_buf(),
            committed: false,
        };
        let f = std::fs::OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(true)
            .open(&staged.temp)
            .map_err(|e| ("write", e))?;
        Ok((staged, f))
    }

    /// Renames the temporary file over the destination.
    pub(crate) fn commit(mut self) -> Result<(), WriteError> {
        std::fs::rename(&self.temp, &self.path).map_err(|e| ("rename", e))?;
        self.committed = true;
        Ok(())
    }
}

/// A temporary file beside its destination written piece by piece (through a buffer), so a
/// large file never has to be whole in memory; [`StagedWriter::finish`] syncs it into a
/// [`StagedFile`]. Dropping it unfinished removes it.
#[derive(Debug)]
pub(crate) struct StagedWriter {
    file: std::io::BufWriter<std::fs::File>,
    staged: StagedFile,
    len: u64,
}

impl StagedWriter {
    /// An empty temporary file beside `path`.
    pub(crate) fn create(path: &Path) -> Result<Self, WriteError> {
        let (staged, f) = StagedFile::create(path)?;
        Ok(Self {
            file: std::io::BufWriter::with_capacity(1 << 20, f),
            staged,
            len: 0,
        })
    }

    /// Appends `bytes`.
    pub(crate) fn write(&mut self, bytes: &[u8]) -> Result<(), WriteError> {
        self.file.write_all(bytes).map_err(|e| ("write", e))?;
        self.len += bytes.len() as u64;
        Ok(())
    }

    /// Bytes written so far.
    pub(crate) fn len(&self) -> u64 {
        self.len
    }

    /// Appends everything `other` holds (copied file to file by the OS, not through memory);
    /// `other`'s temporary file is removed.
    pub(crate) fn append_file(&mut self, other: StagedWriter) -> Result<(), WriteError> {
        use std::io::Seek;
        let io = |e| ("write", e);
        let mut from = other.file.into_inner().map_err(|e| io(e.into_error()))?;
        from.rewind().map_err(io)?;
        self.file.flush().map_err(io)?;
        let copied = std::io::copy(&mut from, self.file.get_mut()).map_err(io)?;
        self.len += copied;
        drop(other.staged);
        Ok(())
    }

    /// Flushes and syncs the file: it is complete, ready to be renamed into place.
    pub(crate) fn finish(self) -> Result<StagedFile, WriteError> {
        let f = self.file.into_inner().map_err(|e| ("write", e.into_error()))?;
        f.sync_all().map_err(|e| ("write", e))?;
        Ok(self.staged)
    }
}

impl Drop for StagedFile {
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_file(&self.temp);
        }
    }
}

/// Writes `bytes` to a temporary file beside `path`, syncs it, then renames it over `path`.
///
/// On failure the temporary file is removed and `path` is untouched; the error says which step
/// failed ("write" or "rename").
pub(crate) fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), WriteError> {
    write_parts_atomically(path, &[bytes])
}

/// [`write_atomically`] for a file given as consecutive parts (written in order, not joined in
/// memory first).
pub(crate) fn write_parts_atomically(path: &Path, parts: &[&[u8]]) -> Result<(), WriteError> {
    StagedFile::stage(path, parts)?.commit()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("sylva-atomic-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    fn leftovers(dir: &Path) -> Vec<String> {
        std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| n.contains(".tmp-"))
            .collect()
    }

    #[test]
    fn a_failed_rename_removes_the_temporary_and_keeps_the_target() {
        let dir = scratch("rename");
        // Renaming a file over a non-empty folder fails.
        let target = dir.join("taken");
        std::fs::create_dir(&target).unwrap();
        std::fs::write(target.join("keep.txt"), b"precious").unwrap();
        let (what, _) = write_atomically(&target, b"new").unwrap_err();
        assert_eq!(what, "rename");
        assert_eq!(std::fs::read(target.join("keep.txt")).unwrap(), b"precious");
        assert!(leftovers(&dir).is_empty());
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn a_staged_file_not_committed_leaves_nothing() {
        let dir = scratch("staged");
        let target = dir.join("file.bin");
        std::fs::write(&target, b"old").unwrap();
        let staged = StagedFile::stage(&target, &[b"new ", b"parts"]).unwrap();
        assert_eq!(leftovers(&dir).len(), 1);
        drop(staged);
        assert!(leftovers(&dir).is_empty());
        assert_eq!(std::fs::read(&target).unwrap(), b"old");
        StagedFile::stage(&target, &[b"new ", b"parts"])
            .unwrap()
            .commit()
            .unwrap();
        assert_eq!(std::fs::read(&target).unwrap(), b"new parts");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
