//! Exporting one plant, the one way every caller does it (`sylva grow --out`, `sylva batch`, the
//! editor): mesh the skeleton for the view, check every level is sane, refuse a plant with
//! nothing left to draw, record where it came from, build the document and write it atomically.

use std::path::{Path, PathBuf};
use std::time::Instant;

use serde::Serialize;

use super::layout::{LodLayout, LodManifest, level_files};
use super::{
    DocumentLevels, ExportError, Provenance, QuantizationReport, StagedDocument, VertexEncoding, build_levels_document,
    check_destination, io_error, stage_document,
};
use crate::model::atomic_write::StagedFile;
use crate::model::lod::ViewSpec;
use crate::model::mesh::plant::{ImpostorBake, MeshWind, PlantMesh, add_impostor, build_plant_mesh_with};
use crate::model::preset::{ImpostorKind, Preset};
use crate::model::seed::Seed;
use crate::model::skeleton::Skeleton;

/// Which wind data an export writes (`--wind-data`, docs/wind.md). Off unless asked for: the
/// attributes are 64 bytes a vertex in f32, which doubles a file, and only an engine with a wind
/// shader reads them.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum WindData {
    /// The `_WIND_ANCHOR_1`, `_WIND_ANCHOR_2`, `_WIND_BRANCH` and `_WIND_PARAMS` attributes.
    Attributes,
    /// Those, and COLOR_0 holding the packed form instead of bark tints and leaf colours.
    Colour,
    /// None.
    #[default]
    Off,
}

impl WindData {
    /// `--wind-data attributes|colour|off`.
    pub fn parse(name: &str) -> Result<Self, String> {
        match name {
            "attributes" => Ok(Self::Attributes),
            "colour" | "color" => Ok(Self::Colour),
            "off" => Ok(Self::Off),
            _ => Err(format!(
                "--wind-data = {name:?}: expected one of attributes, colour, off"
            )),
        }
    }

    /// What the meshes must be built with for this: nothing is built for `Off`.
    pub fn mesh_wind(self) -> MeshWind {
        match self {
            Self::Attributes | Self::Colour => MeshWind::Streams,
            Self::Off => MeshWind::Omitted,
        }
    }

    /// `plant` carrying what this asks for (meshes carry the attributes as built).
    pub fn apply(self, plant: PlantMesh) -> PlantMesh {
        match self {
            Self::Attributes => plant,
            Self::Colour => plant.with_wind_colours(),
            Self::Off => plant.without_wind(),
        }
    }
}

/// What an export meshed and wrote.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ExportReport {
    /// The file written (`.glb`, or `.gltf` with its `.bin` beside it); for the `files` layout,
    /// the manifest.
    pub out: String,
    /// How the levels were laid out (`msft`, `nodes` or `files`).
    pub lod_layout: &'static str,
    /// Every glTF file written (one, or one per level for the `files` layout), then the manifest.
    pub files: Vec<String>,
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
    /// With an impostor: the time its bake took (s; the renderer's atlas and its PNGs).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub impostor_bake_secs: Option<f64>,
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

/// How an export is meshed and written.
#[derive(Clone, Copy, Debug, Default)]
pub struct ExportOptions<'a> {
    /// The closest view: detail that would not show there is left out (`None`: every size).
    pub view: Option<ViewSpec>,
    /// f32 or quantised attributes.
    pub encoding: VertexEncoding,
    /// Where the levels of detail go.
    pub layout: LodLayout,
    /// What bakes the impostor when the preset asks for one (`lod.impostor`): the renderer's
    /// `render::impostor::ImpostorBaker`, which the model cannot name; `None` refuses such a
    /// preset ([`ExportError::NoImpostorBaker`]).
    pub impostor: Option<&'a dyn ImpostorBake>,
    /// The wind data written (docs/wind.md).
    pub wind: WindData,
}

impl PartialEq for ExportOptions<'_> {
    /// Same view, encoding and layout, and the same baker (by address) or none.
    fn eq(&self, other: &Self) -> bool {
        let same_baker = match (self.impostor, other.impostor) {
            (None, None) => true,
            (Some(a), Some(b)) => std::ptr::addr_eq(a, b),
            _ => false,
        };
        (self.view, self.encoding, self.layout, self.wind) == (other.view, other.encoding, other.layout, other.wind)
            && same_baker
    }
}

/// Meshes `skeleton` as `preset` says for `options.view` and writes it to `out` (`.glb` or
/// `.gltf`; for [`LodLayout::Files`], one file per level beside it and a manifest, see
/// [`super::layout`]). Nothing is written when a level fails its sanity check (a bug, reported as
/// [`ExportError::Internal`]) or when nothing is left to draw at that view
/// ([`ExportError::NothingToDraw`]); a failed write leaves every file already there as it was.
pub fn export_plant(
    skeleton: &Skeleton,
    preset: &Preset,
    origin: Origin<'_>,
    options: &ExportOptions<'_>,
    out: &Path,
) -> Result<(PlantMesh, ExportReport), ExportError> {
    let t0 = Instant::now();
    let plant = build_plant_mesh_with(skeleton, preset, origin.seed, options.view, options.wind.mesh_wind());
    export_meshed_plant(plant, preset, origin, options, t0, out)
}

/// [`export_plant`] of a plant already meshed from `preset` (`options.view` sets only the
/// impostor's coverage), its meshing begun at `mesh_start` (for the report's `mesh_secs`).
pub fn export_meshed_plant(
    plant: PlantMesh,
    preset: &Preset,
    origin: Origin<'_>,
    options: &ExportOptions<'_>,
    mesh_start: Instant,
    out: &Path,
) -> Result<(PlantMesh, ExportReport), ExportError> {
    let ExportOptions {
        view,
        encoding,
        layout,
        impostor,
        wind,
    } = *options;
    let plant = wind.apply(plant);
    let baker = match (preset.lod.impostor, impostor) {
        (ImpostorKind::Off, _) => None,
        (_, Some(baker)) => Some(baker),
        (kind, None) => {
            return Err(ExportError::NoImpostorBaker {
                kind,
                path: out.to_path_buf(),
            });
        }
    };
    let t0 = mesh_start;
    let mut plant = plant;
    if plant.triangles_per_lod().iter().all(|&t| t == 0) {
        return Err(ExportError::NothingToDraw {
            height_px: plant.lods.first().map_or(0.0, |l| l.level.plant_height_px),
            path: out.to_path_buf(),
        });
    }
    let mesh_secs = t0.elapsed().as_secs_f64();
    let impostor_bake_secs = match baker {
        Some(baker) => {
            let t = Instant::now();
            add_impostor(&mut plant, preset, view, baker).map_err(|message| ExportError::ImpostorBake {
                message,
                path: out.to_path_buf(),
            })?;
            Some(t.elapsed().as_secs_f64())
        }
        None => None,
    };
    let triangles_per_lod = plant.triangles_per_lod();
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
    // Every mesh is sane before it leaves (no NaN, no zero-area triangle, unit normals). The
    // check runs while the files are written under temporary names, which are only renamed into
    // place once the check has passed (a failed check removes them): the check costs no time.
    let (sane, staged) = rayon::join(
        || plant.sanity_check(),
        || stage_layout(&plant, preset, &provenance, encoding, layout, out),
    );
    sane.map_err(|message| ExportError::Internal {
        message,
        path: out.to_path_buf(),
    })?;
    let Staged {
        documents,
        quantization,
        report_path,
        files,
    } = staged?;
    let bytes = documents.commit()?;
    let report = ExportReport {
        out: report_path.display().to_string(),
        lod_layout: layout.name(),
        files: files.iter().map(|f| f.display().to_string()).collect(),
        triangles_per_lod,
        leaves: plant.leaves.len(),
        left_out: plant.left_out(),
        mesh_secs,
        export_secs: t1.elapsed().as_secs_f64(),
        bytes,
        quantization,
        impostor_bake_secs,
    };
    Ok((plant, report))
}

/// An export's files, written and synced under temporary names.
struct Staged {
    documents: StagedDocument,
    quantization: Option<QuantizationReport>,
    /// The path the report names (the manifest for [`LodLayout::Files`]).
    report_path: PathBuf,
    /// The glTF files, then the manifest.
    files: Vec<PathBuf>,
}

/// Builds and stages the documents of `layout`.
fn stage_layout(
    plant: &PlantMesh,
    preset: &Preset,
    provenance: &Provenance,
    encoding: VertexEncoding,
    layout: LodLayout,
    out: &Path,
) -> Result<Staged, ExportError> {
    let one_file = |levels| {
        let doc = build_levels_document(plant, preset, provenance, encoding, levels);
        Ok(Staged {
            documents: stage_document(&doc, out)?,
            quantization: doc.quantization,
            report_path: out.to_path_buf(),
            files: vec![out.to_path_buf()],
        })
    };
    match layout {
        LodLayout::Msft => one_file(DocumentLevels::Chain),
        LodLayout::Nodes => one_file(DocumentLevels::Nodes),
        LodLayout::Files => {
            check_destination(out)?;
            let (level_paths, manifest_path) = level_files(out, plant.level_count());
            let mut documents = StagedDocument::default();
            let mut quantization = None;
            for (k, path) in level_paths.iter().enumerate() {
                let doc = build_levels_document(plant, preset, provenance, encoding, DocumentLevels::One(k));
                documents.append(stage_document(&doc, path)?);
                // Every level is on the same grid: the first level's report stands for all.
                quantization = quantization.or(doc.quantization);
            }
            if manifest_path.is_dir() {
                return Err(ExportError::IsFolder(manifest_path));
            }
            let manifest = LodManifest::new(plant, &provenance.preset_name, provenance.seed, &level_paths);
            let json = manifest.to_json();
            let staged = StagedFile::stage(&manifest_path, &[&json]).map_err(|e| io_error(e, &manifest_path))?;
            documents.push(staged, manifest_path.clone(), json.len() as u64);
            let mut files = level_paths;
            files.push(manifest_path.clone());
            Ok(Staged {
                documents,
                quantization,
                report_path: manifest_path,
                files,
            })
        }
    }
}
