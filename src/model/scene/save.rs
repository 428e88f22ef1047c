//! Writing scene files: a [`SceneFile`] as RON (format version 1, read back identical by
//! [`super::Scene::parse`]), written atomically; preset paths kept relative to the scene file's
//! folder, and rebased when the scene is saved into another folder.

use std::path::{Component, Path, PathBuf};

use super::{SceneError, SceneFile};
use crate::model::atomic_write::write_atomically;

impl SceneFile {
    /// The scene as RON text, every field written (comments of the file it was read from are
    /// not kept: RON has no place for them in the parsed value).
    pub fn to_ron_string(&self) -> Result<String, SceneError> {
        let config = ron::ser::PrettyConfig::new()
            .struct_names(false)
            .indentor("    ".to_string());
        ron::ser::to_string_pretty(self, config).map_err(|e| SceneError::Serialise(e.to_string()))
    }

    /// Writes the scene to a temporary file beside `path`, then renames it over `path`: a
    /// failure leaves the old file as it was. Preset paths are written as they are (relative to
    /// the scene's folder): see [`Self::rebased`] to save into another folder.
    pub fn save(&self, path: &Path) -> Result<(), SceneError> {
        let text = self.to_ron_string()?;
        write_atomically(path, text.as_bytes()).map_err(|(action, source)| SceneError::Io {
            action,
            source,
            path: path.to_path_buf(),
        })
    }

    /// Every preset path this file names, plants' then scatters' species, mutably.
    fn preset_paths_mut(&mut self) -> impl Iterator<Item = &mut PathBuf> {
        let plants = self.plants.iter_mut().map(|p| &mut p.preset);
        let species = self
            .scatter
            .iter_mut()
            .flat_map(|s| s.species.iter_mut().map(|sp| &mut sp.preset));
        plants.chain(species)
    }

    /// The same scene with every relative preset path rewritten from `from_dir` (the folder it
    /// was read from) to `to_dir` (where it will be saved), so each still names the same file.
    /// Absolute paths stay as they are.
    pub fn rebased(&self, from_dir: &Path, to_dir: &Path) -> SceneFile {
        let mut out = self.clone();
        for p in out.preset_paths_mut() {
            if p.is_relative() {
                *p = relative_path(&from_dir.join(&*p), to_dir);
            }
        }
        out
    }
}

/// `target` as a path relative to the folder `base` (with `..` where it lies outside it), both
/// made absolute and, where they exist, canonical first; `target` unchanged when the two share
/// no root (another drive).
pub fn relative_path(target: &Path, base: &Path) -> PathBuf {
    let full = |p: &Path| {
        std::fs::canonicalize(p)
            .or_else(|_| std::path::absolute(p))
            .map(|p| normalised(&p))
            .unwrap_or_else(|_| p.to_path_buf())
    };
    let (t, b) = (full(target), full(base));
    let (tc, bc): (Vec<Component>, Vec<Component>) = (t.components().collect(), b.components().collect());
    if tc.first() != bc.first() {
        return target.to_path_buf();
    }
    let shared = tc.iter().zip(&bc).take_while(|(a, b)| a == b).count();
    let mut out = PathBuf::new();
    for _ in shared..bc.len() {
        out.push("..");
    }
    for c in &tc[shared..] {
        out.push(c.as_os_str());
    }
    out
}

/// `p` with `.` dropped and `name/..` folded (a path that does not exist cannot be canonicalised).
fn normalised(p: &Path) -> PathBuf {
    let mut out = PathBuf::new();
    for c in p.components() {
        match c {
            Component::CurDir => {}
            Component::ParentDir => {
                if !out.pop() {
                    out.push("..");
                }
            }
            other => out.push(other.as_os_str()),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::scene::Scene;

    fn scenes_dir() -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes")
    }

    #[test]
    fn the_shipped_scenes_write_and_read_back_identical() {
        for name in ["mixed_broadleaf_stand", "conifer_plantation", "beside_a_building"] {
            let path = scenes_dir().join(format!("{name}.ron"));
            let text = std::fs::read_to_string(&path).unwrap();
            let file = Scene::parse(&text, &path).unwrap();
            let written = file.to_ron_string().unwrap();
            assert!(written.contains("format_version: 1"), "{written}");
            assert_eq!(Scene::parse(&written, &path).unwrap(), file, "{name}");
        }
    }

    #[test]
    fn relative_paths_climb_out_of_the_base_and_rebase_keeps_the_file() {
        assert_eq!(
            relative_path(Path::new("/a/b/presets/oak.ron"), Path::new("/a/b/scenes")),
            PathBuf::from("../presets/oak.ron")
        );
        assert_eq!(
            relative_path(Path::new("/a/x.ron"), Path::new("/a")),
            PathBuf::from("x.ron")
        );
        let path = scenes_dir().join("beside_a_building.ron");
        let file = Scene::parse(&std::fs::read_to_string(&path).unwrap(), &path).unwrap();
        let moved = file.rebased(&scenes_dir(), &scenes_dir().join("deeper/still"));
        assert_eq!(
            moved.plants[0].preset,
            PathBuf::from("../../../presets/small_leaved_lime.ron")
        );
        let back = moved.rebased(&scenes_dir().join("deeper/still"), &scenes_dir());
        assert_eq!(back, file);
    }
}
