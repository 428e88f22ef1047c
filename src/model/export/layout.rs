//! How an export lays out its levels of detail for the engine that reads it:
//!
//! - [`LodLayout::Msft`]: one file, the finest level in the scene naming the coarser ones in
//!   `MSFT_lod` (Babylon.js reads the chain; three.js shows the finest level only);
//! - [`LodLayout::Nodes`]: one file, every level a node `<name>_LOD<k>` under one parent in the
//!   scene (the naming Unity's model importer groups into an LOD group; a viewer that knows no
//!   LODs shows every level on top of each other);
//! - [`LodLayout::Files`]: one file per level, `<stem>_LOD<k>.glb` (or `.gltf`) beside the path
//!   asked for, and `<stem>_lods.json`, a manifest with each level's switch coverage and
//!   distance.

use std::path::{Path, PathBuf};

use serde::Serialize;

use crate::model::mesh::plant::PlantMesh;

/// The vertical field of view the manifest's switch distances are given for (degrees).
pub const MANIFEST_FOV_DEG: f32 = 45.0;

/// Where the levels of detail go.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum LodLayout {
    /// One file; the coarser levels chained to the finest by `MSFT_lod`.
    #[default]
    Msft,
    /// One file; a node per level, `<name>_LOD<k>`, all in the scene under one parent.
    Nodes,
    /// A file per level and a JSON manifest.
    Files,
}

impl LodLayout {
    /// Every layout, in the order the CLI and the editor list them.
    pub const ALL: [LodLayout; 3] = [LodLayout::Msft, LodLayout::Nodes, LodLayout::Files];

    /// The name on the command line (`--lod-layout`).
    pub fn name(self) -> &'static str {
        match self {
            LodLayout::Msft => "msft",
            LodLayout::Nodes => "nodes",
            LodLayout::Files => "files",
        }
    }

    /// The layout named `name`, or a one-line error naming the choices.
    pub fn parse(name: &str) -> Result<Self, String> {
        Self::ALL
            .into_iter()
            .find(|l| l.name() == name)
            .ok_or_else(|| format!("--lod-layout = {name:?}: expected one of msft, nodes, files"))
    }

    /// One line for menus: what the layout is for.
    pub fn summary(self) -> &'static str {
        match self {
            LodLayout::Msft => "one file, MSFT_lod chain (Babylon.js; three.js shows the finest)",
            LodLayout::Nodes => "one file, nodes NAME_LOD0… under a parent (Unity's LOD naming)",
            LodLayout::Files => "a file per level NAME_LOD<k> and NAME_lods.json",
        }
    }
}

/// The files a [`LodLayout::Files`] export of `levels` levels to `out` writes: one per level
/// (`<stem>_LOD<k>` with `out`'s extension) and the manifest (`<stem>_lods.json`), all beside
/// `out`.
pub fn level_files(out: &Path, levels: usize) -> (Vec<PathBuf>, PathBuf) {
    let stem = out
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let extension = out
        .extension()
        .map(|e| e.to_string_lossy().into_owned())
        .unwrap_or_default();
    let files = (0..levels)
        .map(|k| out.with_file_name(format!("{stem}_LOD{k}.{extension}")))
        .collect();
    (files, out.with_file_name(format!("{stem}_lods.json")))
}

/// The manifest of a [`LodLayout::Files`] export.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LodManifest {
    /// What wrote it.
    pub generator: String,
    /// Preset name.
    pub preset: String,
    /// The seed, as text (JavaScript numbers lose seeds above 2^53).
    pub seed: String,
    /// The plant's larger extent (m): the size screen coverages refer to.
    pub extent_m: f32,
    /// What the numbers mean.
    pub note: &'static str,
    /// The vertical field of view the switch distances are for (degrees).
    pub fov_deg: f32,
    /// The levels, finest first.
    pub levels: Vec<ManifestLevel>,
}

/// One level of a [`LodManifest`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ManifestLevel {
    /// The level's file name (beside the manifest).
    pub file: String,
    /// Triangles in the level.
    pub triangles: usize,
    /// Switch to the next level when the plant covers less than this fraction of the screen
    /// height (0 for the last level: never culled).
    pub screen_coverage: f32,
    /// The camera distance (m) of that switch at `fov_deg` (`None` for the last level).
    pub switch_distance_m: Option<f32>,
}

impl LodManifest {
    /// The manifest for `plant` written as `files` (one per level).
    pub fn new(plant: &PlantMesh, preset_name: &str, seed: u64, files: &[PathBuf]) -> Self {
        let half_fov_tan = (0.5 * MANIFEST_FOV_DEG.to_radians()).tan();
        let impostor = plant.impostor.iter().map(|i| (i.mesh.triangle_count(), 0.0));
        let levels = plant
            .lods
            .iter()
            .map(|lod| (lod.triangle_count(), lod.level.screen_coverage))
            .chain(impostor)
            .zip(files)
            .map(|((triangles, coverage), file)| {
                ManifestLevel {
                    file: file
                        .file_name()
                        .map(|n| n.to_string_lossy().into_owned())
                        .unwrap_or_default(),
                    triangles,
                    screen_coverage: coverage,
                    // The plant fills `coverage` of the screen height where extent / (2 d tan(fov/2))
                    // equals it.
                    switch_distance_m: (coverage > 0.0).then(|| plant.extent_m / (2.0 * half_fov_tan * coverage)),
                }
            })
            .collect();
        LodManifest {
            generator: format!("Sylva {}", env!("CARGO_PKG_VERSION")),
            preset: preset_name.to_string(),
            seed: seed.to_string(),
            extent_m: plant.extent_m,
            note: "draw level k while the plant covers at least levels[k].screen_coverage of the screen \
                   height (its extent over the visible height), the next level below it; \
                   switch_distance_m is that switch's camera distance at fov_deg",
            fov_deg: MANIFEST_FOV_DEG,
            levels,
        }
    }

    /// The manifest as pretty JSON with a final newline.
    pub fn to_json(&self) -> Vec<u8> {
        let mut text = serde_json::to_vec_pretty(self).expect("a manifest always serialises");
        text.push(b'\n');
        text
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_bad_names_say_the_choices() {
        for layout in LodLayout::ALL {
            assert_eq!(LodLayout::parse(layout.name()), Ok(layout));
        }
        let e = LodLayout::parse("unity").unwrap_err();
        assert!(e.contains("--lod-layout") && e.contains("msft, nodes, files"), "{e}");
    }

    #[test]
    fn level_files_sit_beside_the_path_asked_for() {
        let (files, manifest) = level_files(Path::new("out/my oak.glb"), 2);
        assert_eq!(
            files,
            [
                PathBuf::from("out/my oak_LOD0.glb"),
                PathBuf::from("out/my oak_LOD1.glb")
            ]
        );
        assert_eq!(manifest, PathBuf::from("out/my oak_lods.json"));
        let (files, _) = level_files(Path::new("t.gltf"), 1);
        assert_eq!(files, [PathBuf::from("t_LOD0.gltf")]);
    }
}
