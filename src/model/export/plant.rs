//! Exporting one plant, the one way every caller does it (`sylva grow --out`, `sylva batch`, the
//! editor): mesh the skeleton for the view, check every level is sane, refuse a plant with
//! nothing left to draw, record where it came from, build the document and write it atomically.

use std::path::Path;
use std::time::Instant;

use serde::Serialize;

use super::{ExportError, Provenance, QuantizationReport, VertexEncoding, build_encoded_document, stage_document};
use crate::model::lod::ViewSpec;
use crate::model::mesh::plant::{PlantMesh, build_plant_mesh};
use crate::model::preset::Preset;
use crate::model::seed::Seed;
use crate::model::skeleton::Skeleton;

/// What an export meshed and wrote.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ExportReport {
    /// The file written (`.glb`, or `.gltf` with its `.bin` beside it).
    pub out: String,
    /// Triangles per level, finest first.
    pub triangles_per_lod: Vec<usize>,
    /// Leaves on the plant (the finest level may keep fewer when a view is given).
    pub leaves: usize,
    /// What each level leaves out against full detail.
    pub left_out: Vec<String>,
    /// Meshing time (s).
    pub mesh_secs: f64,
    /// Document building, writing and syncing time, with the sanity check of every level
    /// (which runs beside the write) (s).
    pub export_secs: f64,
    /// Bytes written.
    pub bytes: u64,
    /// With `--quantize`: the grids chosen and their error bounds.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub quantization: Option<QuantizationReport>,
}

/// Where the plant to export comes from: its preset file (only the file name is recorded, so
/// the bytes do not depend on how the path was typed) and seed.
#[derive(Clone, Copy, Debug)]
pub struct Origin<'a> {
    /// The preset file, if the preset came from one.
    pub preset_file: Option<&'a Path>,
    /// The seed it was grown with.
    pub seed: Seed,
}

/// Meshes `skeleton` as `preset` says for `view` (detail that would not show there is left out;
/// `None`: every size) and writes it to `out` (`.glb` or `.gltf`). Nothing is written when a
/// level fails its sanity check (a bug, reported as [`ExportError::Internal`]) or when nothing is
/// left to draw at that view ([`ExportError::NothingToDraw`]); a failed write leaves any file
/// already at `out` as it was. `encoding` chooses f32 or quantised attributes.
pub fn export_plant(
    skeleton: &Skeleton,
    preset: &Preset,
    origin: Origin<'_>,
    view: Option<ViewSpec>,
    encoding: VertexEncoding,
    out: &Path,
) -> Result<(PlantMesh, ExportReport), ExportError> {
    let t0 = Instant::now();
    let plant = build_plant_mesh(skeleton, preset, origin.seed, view);
    let triangles_per_lod = plant.triangles_per_lod();
    if triangles_per_lod.iter().all(|&t| t == 0) {
        return Err(ExportError::NothingToDraw {
            height_px: plant.lods.first().map_or(0.0, |l| l.level.plant_height_px),
            path: out.to_path_buf(),
        });
    }
    let mesh_secs = t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    let provenance = Provenance {
        preset_name: preset.name.clone(),
        preset_file: origin
            .preset_file
            .and_then(Path::file_name)
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default(),
        seed: origin.seed.0,
    };
    let doc = build_encoded_document(&plant, preset, &provenance, encoding);
    // Every mesh is sane before it leaves (no NaN, no zero-area triangle, unit normals). The
    // check runs while the file is written under a temporary name, which is only renamed into
    // place once the check has passed (a failed check removes it): the check costs no time.
    let (sane, staged) = rayon::join(|| plant.sanity_check(), || stage_document(&doc, out));
    sane.map_err(|message| ExportError::Internal {
        message,
        path: out.to_path_buf(),
    })?;
    let bytes = staged?.commit()?;
    let report = ExportReport {
        out: out.display().to_string(),
        triangles_per_lod,
        leaves: plant.leaves.len(),
        left_out: plant.left_out(),
        mesh_secs,
        export_secs: t1.elapsed().as_secs_f64(),
        bytes,
        quantization: doc.quantization.clone(),
    };
    Ok((plant, report))
}
