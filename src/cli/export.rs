//! Meshing and export shared by `sylva grow --out` and `sylva batch`: the view and LOD flags,
//! and one function from skeleton to file with timings.

use std::path::Path;
use std::time::Instant;

use clap::Args;
use serde::Serialize;

use super::Failure;
use crate::model::export::{Provenance, build_document, check_destination, write_document};
use crate::model::lod::ViewSpec;
use crate::model::mesh::plant::{PlantMesh, build_plant_mesh};
use crate::model::preset::Preset;
use crate::model::seed::Seed;
use crate::model::skeleton::Skeleton;

/// Level-of-detail and "model only what a scene requires" flags.
#[derive(Clone, Debug, Default, Args)]
pub struct LodArgs {
    /// Levels of detail in the export, 1–8 (default: the preset's lod.levels); a level that
    /// would repeat the one before (a far view) is merged into it.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=8))]
    pub lods: Option<u32>,
    /// Closest distance (m) the plant will be seen from: detail that would not show there is left
    /// out. Needs --screen-height-px.
    #[arg(long, value_name = "M", requires = "screen_height_px", allow_negative_numbers = true)]
    pub view_distance: Option<f32>,
    /// Screen (image) height in pixels for --view-distance.
    #[arg(long, value_name = "PX", requires = "view_distance")]
    pub screen_height_px: Option<f32>,
    /// Vertical field of view in degrees for --view-distance (default 45).
    #[arg(long, value_name = "DEG", requires = "view_distance")]
    pub fov_deg: Option<f32>,
}

/// The field of view when `--fov-deg` is not given (degrees).
pub const DEFAULT_FOV_DEG: f32 = 45.0;

impl LodArgs {
    /// True when any of these flags was given.
    pub fn is_set(&self) -> bool {
        self.lods.is_some() || self.view_distance.is_some() || self.screen_height_px.is_some() || self.fov_deg.is_some()
    }

    /// The view, checked, if one was given.
    pub fn view(&self) -> Result<Option<ViewSpec>, Failure> {
        let (Some(d), Some(px)) = (self.view_distance, self.screen_height_px) else {
            return Ok(None);
        };
        if !(d > 0.0 && d <= 1e7) {
            return Err(Failure::input(format!(
                "--view-distance = {d}: expected greater than 0, at most 1e7 m"
            )));
        }
        super::check_range("--screen-height-px", px as f64, 1.0, 100_000.0)?;
        let fov_deg = self.fov_deg.unwrap_or(DEFAULT_FOV_DEG);
        super::check_range("--fov-deg", fov_deg as f64, 0.1, 179.0)?;
        Ok(Some(ViewSpec {
            distance_m: d,
            screen_height_px: px,
            fov_y_rad: fov_deg.to_radians(),
        }))
    }

    /// `preset` with `--lods` applied.
    pub fn apply(&self, preset: &Preset) -> Preset {
        let mut p = preset.clone();
        if let Some(n) = self.lods {
            p.lod.levels = n;
        }
        p
    }
}

/// Checks an export path before any work (see [`check_destination`]); bad paths are input errors.
pub fn check_out_path(out: &Path) -> Result<(), Failure> {
    check_destination(out).map(|_| ()).map_err(Failure::input)
}

/// What meshing and writing produced.
#[derive(Clone, Debug, Serialize)]
pub struct ExportSummary {
    /// Output file.
    pub out: String,
    /// Triangles per level, finest first.
    pub triangles_per_lod: Vec<usize>,
    /// Leaves on the plant (the finest level may keep fewer when a view is given).
    pub leaves: usize,
    /// What each level leaves out against full detail.
    pub left_out: Vec<String>,
    /// Meshing time, with the sanity check of every level (s).
    pub mesh_secs: f64,
    /// Document building and writing time (s).
    pub export_secs: f64,
    /// Bytes written.
    pub bytes: u64,
}

/// Meshes `skeleton` and writes it to `out` (.glb or .gltf). The writer checks `out` again;
/// callers that have slow work to do first check it with [`check_out_path`] before.
pub fn mesh_and_export(
    skeleton: &Skeleton,
    preset: &Preset,
    preset_file: &Path,
    seed: Seed,
    view: Option<ViewSpec>,
    out: &Path,
) -> Result<(PlantMesh, ExportSummary), Failure> {
    let t0 = Instant::now();
    let plant = build_plant_mesh(skeleton, preset, seed, view);
    // Every mesh must be sane before it leaves (DESIGN: no NaN, no zero-area triangle, unit
    // normals); a failure here is a bug, reported rather than written.
    plant.sanity_check().map_err(|e| {
        Failure::other(format!(
            "internal error, nothing written (please report): {e}: {}",
            out.display()
        ))
    })?;
    let triangles_per_lod = plant.triangles_per_lod();
    if triangles_per_lod.iter().all(|&t| t == 0) {
        return Err(Failure::input(format!(
            "nothing is left to draw: at this view the plant is {:.2} px tall, below what shows; \
             give a nearer --view-distance or a taller --screen-height-px: {}",
            plant.lods.first().map_or(0.0, |l| l.level.plant_height_px),
            out.display()
        )));
    }
    let mesh_secs = t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    let provenance = Provenance {
        preset_name: preset.name.clone(),
        preset_file: preset_file
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default(),
        seed: seed.0,
    };
    let doc = build_document(&plant, &preset.leaves, &provenance);
    let bytes = write_document(&doc, out).map_err(Failure::other)?;
    let export_secs = t1.elapsed().as_secs_f64();
    let summary = ExportSummary {
        out: out.display().to_string(),
        triangles_per_lod,
        leaves: plant.leaves.len(),
        left_out: plant.left_out(),
        mesh_secs,
        export_secs,
        bytes,
    };
    Ok((plant, summary))
}
