//! glTF 2.0 export of a meshed plant: `.glb` (one file) or `.gltf` + `.bin` (textures inside the
//! `.bin`), with f32 attributes or quantised ones (`KHR_mesh_quantization`). Metres, Y up.
//! Files are written to a temporary name and renamed, so a failure never leaves a partial file
//! or destroys an existing one.

// Only the trade-off sweep (which renders) reads a quantised plant back.
#[cfg(any(feature = "render", test))]
mod dequantize;
mod document;
mod glb;
pub mod layout;
mod plant;
mod quantize;
mod scene;

use std::path::{Path, PathBuf};

use thiserror::Error;

#[cfg(feature = "render")]
pub(crate) use dequantize::dequantized;
pub use document::{
    Document, DocumentLevels, Provenance, build_document, build_encoded_document, build_levels_document,
};
pub use glb::{glb_head, to_glb};
pub use layout::LodLayout;
pub use plant::{ExportOptions, ExportReport, Origin, WindData, export_meshed_plant, export_plant};
pub use quantize::{QuantizationReport, VertexEncoding};
pub use scene::{InstanceExport, PlacedExport, SceneExportReport, VariantExport, export_instanced_scene, export_scene};

use crate::model::atomic_write::{StagedFile, parent_dir};

/// GLB files are limited to 4 GiB by their 32-bit length fields.
pub(crate) const GLB_MAX_BYTES: u64 = u32::MAX as u64;

/// Why an export failed. File paths come last.
#[derive(Debug, Error)]
pub enum ExportError {
    /// A level failed its sanity check: a bug, reported rather than written.
    #[error("internal error, nothing written (please report): {message}: {path}")]
    Internal {
        /// What the check found.
        message: String,
        /// The export file.
        path: PathBuf,
    },
    /// At the view asked for, the plant is too small for any of it to show.
    #[error(
        "nothing is left to draw: at this view the plant is {height_px:.2} px tall, below what shows; \
         bring the view nearer or raise the screen height: {path}"
    )]
    NothingToDraw {
        /// The plant's height on screen (px).
        height_px: f32,
        /// The export file.
        path: PathBuf,
    },
    /// The preset asks for an impostor and no renderer was given to bake it.
    #[error(
        "lod.impostor = {kind:?} needs the renderer to bake it, and this export has none (a build without \
         the `render` feature, or a library caller that passed no baker): {path}"
    )]
    NoImpostorBaker {
        /// The kind asked for.
        kind: crate::model::preset::ImpostorKind,
        /// The export file.
        path: PathBuf,
    },
    /// Baking the impostor failed (the renderer's reason).
    #[error("baking the impostor failed: {message}: {path}")]
    ImpostorBake {
        /// What went wrong.
        message: String,
        /// The export file.
        path: PathBuf,
    },
    /// The extension is neither `.glb` nor `.gltf`.
    #[error("export file name must be NAME.glb or NAME.gltf: {0}")]
    UnknownFormat(PathBuf),
    /// The folder to write into does not exist.
    #[error("the folder to export into does not exist: {folder} (for {path})")]
    MissingFolder {
        /// The missing folder.
        folder: PathBuf,
        /// The export file.
        path: PathBuf,
    },
    /// The path names a folder.
    #[error("the export path is a folder, not a file: {0}")]
    IsFolder(PathBuf),
    /// A scene is one file: the `files` layout (one file per level) cannot hold it.
    #[error("a scene exports as one file: use --lod-layout msft or nodes, not files: {0}")]
    SceneNeedsOneFile(PathBuf),
    /// The plant is too big for one GLB.
    #[error("the export is {bytes} bytes, past GLB's 4 GiB limit (write .gltf instead, or use fewer levels): {path}")]
    TooLarge {
        /// Size it would have.
        bytes: u64,
        /// The file.
        path: PathBuf,
    },
    /// Writing or renaming failed.
    #[error("{action} failed: {source}: {path}")]
    Io {
        /// "write" or "rename".
        action: &'static str,
        /// The OS error.
        source: std::io::Error,
        /// The file.
        path: PathBuf,
    },
}

impl ExportError {
    /// True when the request itself was wrong (a bad path, a view too far to show anything),
    /// false for failures of the machine (I/O) or of the program (a failed check).
    pub fn is_bad_request(&self) -> bool {
        matches!(
            self,
            ExportError::UnknownFormat(_)
                | ExportError::MissingFolder { .. }
                | ExportError::IsFolder(_)
                | ExportError::SceneNeedsOneFile(_)
                | ExportError::NothingToDraw { .. }
                | ExportError::NoImpostorBaker { .. }
        )
    }
}

/// The two glTF file forms.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// Binary glTF: one self-contained file.
    Glb,
    /// JSON glTF plus a `.bin` beside it.
    Gltf,
}

impl Format {
    /// The format a file name asks for.
    pub fn from_path(path: &Path) -> Result<Self, ExportError> {
        match path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase)
            .as_deref()
        {
            Some("glb") => Ok(Self::Glb),
            Some("gltf") => Ok(Self::Gltf),
            _ => Err(ExportError::UnknownFormat(path.to_path_buf())),
        }
    }
}

/// Checks that `path` can take an export before any work is done: a known extension, an
/// existing folder, and no folder in the way of the file (or, for `.gltf`, of its `.bin`).
pub fn check_destination(path: &Path) -> Result<Format, ExportError> {
    let format = Format::from_path(path)?;
    let folder = parent_dir(path);
    if !folder.is_dir() {
        return Err(ExportError::MissingFolder {
            folder: folder.to_path_buf(),
            path: path.to_path_buf(),
        });
    }
    let bin_path = path.with_extension("bin");
    let written = match format {
        Format::Glb => vec![path],
        Format::Gltf => vec![path, &bin_path],
    };
    if let Some(in_the_way) = written.iter().find(|p| p.is_dir()) {
        return Err(ExportError::IsFolder(in_the_way.to_path_buf()));
    }
    Ok(format)
}

/// Writes `doc` to `path` (format from the extension); returns the bytes written.
///
/// For `.gltf` the buffer goes to `<stem>.bin` beside it. Both are written and synced under
/// temporary names before either is renamed, so a failed write leaves the old pair as it was.
pub fn write_document(doc: &Document, path: &Path) -> Result<u64, ExportError> {
    stage_document(doc, path)?.commit()
}

/// A document written and synced under temporary names beside its destination, not yet renamed
/// into place: dropping it removes the temporaries and leaves the destination as it was.
#[derive(Debug, Default)]
pub(crate) struct StagedDocument {
    /// The staged files with their destinations (`.bin` first for `.gltf`).
    files: Vec<(StagedFile, PathBuf)>,
    /// Bytes written.
    bytes: u64,
}

impl StagedDocument {
    /// Adds `other`'s files, to be renamed with these.
    pub(crate) fn append(&mut self, other: StagedDocument) {
        self.files.extend(other.files);
        self.bytes += other.bytes;
    }

    /// Adds one staged file of `bytes` bytes bound for `path`.
    pub(crate) fn push(&mut self, file: StagedFile, path: PathBuf, bytes: u64) {
        self.files.push((file, path));
        self.bytes += bytes;
    }

    /// Renames every staged file over its destination; returns the bytes written.
    pub(crate) fn commit(self) -> Result<u64, ExportError> {
        for (file, path) in self.files {
            file.commit().map_err(|e| io_error(e, &path))?;
        }
        Ok(self.bytes)
    }
}

/// Writes `doc` for `path` under temporary names and syncs it (see [`write_document`]).
pub(crate) fn stage_document(doc: &Document, path: &Path) -> Result<StagedDocument, ExportError> {
    // Checked before anything is staged, so a failed rename cannot leave one file of a pair new.
    let format = check_destination(path)?;
    let stage = |path: &Path, parts: &[&[u8]]| {
        StagedFile::stage(path, parts)
            .map(|f| (f, path.to_path_buf()))
            .map_err(|e| io_error(e, path))
    };
    match format {
        Format::Glb => {
            let head = glb_head(doc);
            let len = (head.len() + doc.bin_len()) as u64;
            if len > GLB_MAX_BYTES {
                return Err(ExportError::TooLarge {
                    bytes: len,
                    path: path.to_path_buf(),
                });
            }
            let parts: Vec<&[u8]> = std::iter::once(&head[..])
                .chain(doc.chunks.iter().map(|c| &c[..]))
                .collect();
            Ok(StagedDocument {
                files: vec![stage(path, &parts)?],
                bytes: len,
            })
        }
        Format::Gltf if doc.bin_len() == 0 => {
            let text = serde_json::to_vec_pretty(&doc.json).expect("a serde_json::Value always serialises");
            Ok(StagedDocument {
                files: vec![stage(path, &[&text])?],
                bytes: text.len() as u64,
            })
        }
        Format::Gltf => {
            let bin_path = path.with_extension("bin");
            let bin_name = bin_path
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default();
            let mut json = doc.json.clone();
            json["buffers"][0]["uri"] = serde_json::Value::String(uri_escape(&bin_name));
            let text = serde_json::to_vec_pretty(&json).expect("a serde_json::Value always serialises");
            let parts: Vec<&[u8]> = doc.chunks.iter().map(|c| &c[..]).collect();
            // Both files complete before either is renamed: a failed write leaves the old pair.
            let bin = stage(&bin_path, &parts)?;
            let gltf = stage(path, &[&text])?;
            Ok(StagedDocument {
                files: vec![bin, gltf],
                bytes: (text.len() + doc.bin_len()) as u64,
            })
        }
    }
}

pub(crate) fn io_error((action, source): (&'static str, std::io::Error), path: &Path) -> ExportError {
    ExportError::Io {
        action,
        source,
        path: path.to_path_buf(),
    }
}

/// A file name as a relative URI: unreserved characters kept, everything else percent-encoded.
pub(crate) fn uri_escape(name: &str) -> String {
    let mut out = String::new();
    for b in name.bytes() {
        if b.is_ascii_alphanumeric() || b"-._~".contains(&b) {
            out.push(b as char);
        } else {
            out.push_str(&format!("%{b:02X}"));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn formats_and_uris() {
        assert_eq!(Format::from_path(Path::new("a/tree.GLB")).unwrap(), Format::Glb);
        assert_eq!(Format::from_path(Path::new("tree.gltf")).unwrap(), Format::Gltf);
        assert!(Format::from_path(Path::new("tree.obj")).is_err());
        assert!(Format::from_path(Path::new("tree")).is_err());
        assert_eq!(uri_escape("my tree#1.bin"), "my%20tree%231.bin");
    }
}
