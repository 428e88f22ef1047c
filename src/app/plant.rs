//! The editor's background jobs: growing a plant (keeping a skeleton per iteration, see
//! [`super::snapshots`]), meshing one for the viewport, and exporting glTF. Pure model calls run
//! on worker threads; nothing here names egui or wgpu.

use std::path::Path;
use std::sync::{Arc, OnceLock};
use std::time::Instant;

use super::jobs::{JobContext, JobResult};
use super::preview::{PREVIEW_FOV_Y_RAD, PREVIEW_SCREEN_HEIGHT_PX, PreviewSchedule, PreviewSlot};
use super::snapshots::Snapshots;
use crate::model::export::{ExportOptions, ExportReport, Origin, export_meshed_plant, export_plant};
use crate::model::growth::{Grower, GrowthReport};
use crate::model::lod::ViewSpec;
use crate::model::mesh::plant::{ImpostorBake, PlantMesh, add_impostor, build_plant_mesh};
use crate::model::preset::{ImpostorKind, Preset};
use crate::model::seed::Seed;
use crate::model::skeleton::{Skeleton, SkeletonStats};
use crate::render::impostor::ImpostorBaker;

/// A finished growth run.
#[derive(Debug)]
pub struct GrownPlant {
    /// The preset it was grown from.
    pub preset: Preset,
    /// Skeletons per iteration.
    pub snapshots: Snapshots,
    /// What the run did.
    pub report: GrowthReport,
    /// Growth wall time (s).
    pub grow_secs: f64,
}

/// A skeleton meshed for display, with what the stats panel shows.
#[derive(Clone, Debug)]
pub struct MeshedPlant {
    /// The level chain and leaves.
    pub mesh: Arc<PlantMesh>,
    /// The preset whose geometry, leaf and LOD options made it.
    pub preset: Preset,
    /// Iteration of the skeleton meshed.
    pub iteration: u32,
    /// Skeleton figures.
    pub stats: SkeletonStats,
    /// Meshing wall time (s), the impostor's bake not included.
    pub mesh_secs: f64,
    /// With an impostor (`lod.impostor`): the time its bake took (s).
    pub impostor_secs: Option<f64>,
    /// Why the impostor the preset asks for is missing (its bake failed): the mesh levels are
    /// drawn at every size instead.
    pub impostor_error: Option<String>,
    /// A coarse preview of a growth still running (see the `preview` module).
    pub preview: bool,
}

/// The renderer's impostor baker for the editor's mesh jobs: a headless device of its own (not
/// the viewport's, whose frames would wait behind a bake on a software driver), opened by the
/// first job whose preset asks for an impostor, on that job's thread, and kept for the next. A
/// preset without an impostor never opens it. Clones share the one baker.
#[derive(Clone, Default)]
pub(crate) struct ImpostorBakerSlot(Arc<OnceLock<Result<ImpostorBaker, String>>>);

impl ImpostorBakerSlot {
    /// The baker, opened on first use (blocks while another thread opens it).
    pub(crate) fn get(&self) -> Result<&ImpostorBaker, String> {
        self.0
            .get_or_init(|| ImpostorBaker::new().map_err(|e| format!("no device to bake the impostor on: {e}")))
            .as_ref()
            .map_err(Clone::clone)
    }

    #[cfg(test)]
    /// Whether a job opened the baker's device.
    pub(crate) fn opened(&self) -> bool {
        self.0.get().is_some()
    }
}

/// How a growth job keeps its history and shows the tree while it grows.
#[derive(Clone)]
pub(crate) struct GrowSettings {
    /// Memory the per-iteration skeletons may take (bytes).
    pub snapshot_budget_bytes: usize,
    /// Least time between growing previews (`None`: none).
    pub preview_interval: Option<std::time::Duration>,
    /// Where previews go.
    pub previews: PreviewSlot<MeshedPlant>,
    /// What bakes the finished plant's impostor, when its preset asks for one.
    pub impostor: ImpostorBakerSlot,
}

/// What a growth job returns: the run and its last iteration meshed.
#[derive(Debug)]
pub struct GrowOutput {
    /// The run.
    pub grown: Arc<GrownPlant>,
    /// Its final skeleton, meshed.
    pub meshed: MeshedPlant,
}

/// Grows `preset` one iteration at a time, checking for cancellation between iterations, then
/// meshes the result. Progress: iterations run over requested (growth takes most of the time).
/// Only iterations the snapshots keep are copied (a 1M-internode skeleton is a few hundred MB),
/// and every so often the newest is meshed coarsely into `settings.previews`.
pub(crate) fn grow_job(preset: Preset, settings: GrowSettings, ctx: &JobContext) -> Option<JobResult<GrowOutput>> {
    let t0 = Instant::now();
    let seed = Seed(preset.seed);
    let mut grower = match Grower::new(&preset, seed) {
        Ok(g) => g,
        Err(e) => return Some(Err(e.to_string())),
    };
    let mut snapshots = Snapshots::with_budget(settings.snapshot_budget_bytes);
    snapshots.push(0, Arc::new(grower.skeleton().clone()));
    let mut schedule = PreviewSchedule::new(settings.preview_interval);
    let total = preset.growth.iterations.max(1) as f32;
    let mut failure = None;
    loop {
        if ctx.is_cancelled() {
            return None;
        }
        match grower.step() {
            Ok(true) => {
                let iteration = grower.iteration();
                let keep = snapshots.keeps(iteration);
                let preview = schedule.due();
                if keep || preview {
                    let skeleton = Arc::new(grower.skeleton().clone());
                    if preview {
                        // A preview that fails to mesh is skipped: the finished plant reports it.
                        if let Ok(m) = mesh_preview(&skeleton, iteration, &preset) {
                            schedule.meshed(m.mesh_secs);
                            settings.previews.put(m);
                        } else {
                            schedule.meshed(0.0);
                        }
                    }
                    if keep {
                        snapshots.push(iteration, skeleton);
                    }
                }
                ctx.set_progress(0.9 * iteration as f32 / total);
            }
            Ok(false) => break,
            Err(e) => {
                failure = Some(e.to_string());
                break;
            }
        }
    }
    let grow_secs = t0.elapsed().as_secs_f64();
    let final_iteration = grower.iteration();
    let mut grown = grower.finish();
    // The finished skeleton is always kept, moved rather than copied when the stride skipped it.
    if snapshots.last().is_none_or(|(it, _)| it != final_iteration) {
        let skeleton = std::mem::take(&mut grown.skeleton);
        snapshots.push(final_iteration, Arc::new(skeleton));
    }
    if let Some(e) = failure {
        return Some(Err(format!(
            "growth stopped at iteration {}: {e}",
            grown.report.iterations_run
        )));
    }
    // The last snapshot is the finished skeleton (radii are final after every step).
    let (iteration, skeleton) = snapshots.last().expect("the seedling is always kept");
    if ctx.is_cancelled() {
        return None;
    }
    let meshed = match mesh_skeleton(&skeleton, iteration, &preset, &settings.impostor, ctx)? {
        Ok(m) => m,
        Err(e) => return Some(Err(e)),
    };
    ctx.set_progress(1.0);
    Some(Ok(GrowOutput {
        grown: Arc::new(GrownPlant {
            preset,
            snapshots,
            report: grown.report,
            grow_secs,
        }),
        meshed,
    }))
}

/// Meshes one skeleton at full detail with the preset's LOD chain and, when the preset asks for
/// one, its impostor baked by `impostor` (as `sylva render` and the export bake it: for every
/// size, the mesh levels it replaces left out). A failed bake keeps the mesh levels and says why.
/// `None` when `ctx` was cancelled before the bake (bakes take turns on the one device, so a
/// stale one would hold up the newest).
pub(crate) fn mesh_skeleton(
    skeleton: &Skeleton,
    iteration: u32,
    preset: &Preset,
    impostor: &ImpostorBakerSlot,
    ctx: &JobContext,
) -> Option<JobResult<MeshedPlant>> {
    let t0 = Instant::now();
    let mut mesh = build_plant_mesh(skeleton, preset, Seed(preset.seed), None);
    let mesh_secs = t0.elapsed().as_secs_f64();
    let (mut impostor_secs, mut impostor_error) = (None, None);
    if preset.lod.impostor != ImpostorKind::Off {
        if ctx.is_cancelled() {
            return None;
        }
        let t1 = Instant::now();
        match impostor
            .get()
            .and_then(|baker| add_impostor(&mut mesh, preset, None, baker))
        {
            Ok(()) => impostor_secs = Some(t1.elapsed().as_secs_f64()),
            Err(e) => impostor_error = Some(format!("the impostor was not baked: {e}")),
        }
    }
    Some(
        finish_mesh(mesh, skeleton, iteration, preset, mesh_secs).map(|m| MeshedPlant {
            impostor_secs,
            impostor_error,
            ..m
        }),
    )
}

/// Meshes one skeleton with the preset's LOD chain for `view` (`None`: every size), no impostor.
pub(crate) fn mesh_for_view(
    skeleton: &Skeleton,
    iteration: u32,
    preset: &Preset,
    view: Option<ViewSpec>,
) -> JobResult<MeshedPlant> {
    let t0 = Instant::now();
    let mesh = build_plant_mesh(skeleton, preset, Seed(preset.seed), view);
    finish_mesh(mesh, skeleton, iteration, preset, t0.elapsed().as_secs_f64())
}

/// `mesh`, checked, with what the stats panel shows.
fn finish_mesh(
    mesh: PlantMesh,
    skeleton: &Skeleton,
    iteration: u32,
    preset: &Preset,
    mesh_secs: f64,
) -> JobResult<MeshedPlant> {
    mesh.sanity_check()
        .map_err(|e| format!("internal error meshing the plant (please report): {e}"))?;
    Ok(MeshedPlant {
        mesh: Arc::new(mesh),
        preset: preset.clone(),
        iteration,
        stats: skeleton.stats(),
        mesh_secs,
        impostor_secs: None,
        impostor_error: None,
        preview: false,
    })
}

/// Meshes `skeleton` for `options.view` (detail that would not show there is left out) and writes
/// glTF to `path` atomically ([`export_plant`]), its attributes and levels as `options` say: a
/// failure leaves any file already there untouched.
pub fn export_job(
    skeleton: &Skeleton,
    preset: &Preset,
    preset_file: Option<&Path>,
    options: &ExportOptions<'_>,
    path: &Path,
) -> JobResult<ExportReport> {
    with_impostor_baker(preset, options, |options| {
        export_plant(skeleton, preset, origin(preset, preset_file), options, path)
    })
}

/// [`export_job`] for a plant already meshed from `preset` (per-level triangle budgets fit each
/// level on its own): written as [`export_meshed_plant`] writes it, the impostor baked here.
pub(crate) fn export_meshed_job(
    plant: PlantMesh,
    preset: &Preset,
    preset_file: Option<&Path>,
    options: &ExportOptions<'_>,
    path: &Path,
) -> JobResult<ExportReport> {
    let start = Instant::now();
    with_impostor_baker(preset, options, |options| {
        export_meshed_plant(plant, preset, origin(preset, preset_file), options, start, path)
    })
}

fn origin<'a>(preset: &Preset, preset_file: Option<&'a Path>) -> Origin<'a> {
    Origin {
        preset_file,
        seed: Seed(preset.seed),
    }
}

/// Runs `export` with `options`, given an impostor baker (a device of the export thread's own)
/// when the preset asks for an impostor and `options` brings none.
fn with_impostor_baker(
    preset: &Preset,
    options: &ExportOptions<'_>,
    export: impl FnOnce(&ExportOptions<'_>) -> Result<(PlantMesh, ExportReport), crate::model::export::ExportError>,
) -> JobResult<ExportReport> {
    let baker = if preset.lod.impostor != ImpostorKind::Off && options.impostor.is_none() {
        Some(ImpostorBaker::new().map_err(|e| e.to_string())?)
    } else {
        None
    };
    let options = ExportOptions {
        impostor: options.impostor.or(baker.as_ref().map(|b| b as &dyn ImpostorBake)),
        ..*options
    };
    export(&options).map(|(_, report)| report).map_err(|e| e.to_string())
}

/// Meshes `skeleton` as a growing preview: one level of detail, for the plant filling an
/// `PREVIEW_SCREEN_HEIGHT_PX`-high view.
pub(crate) fn mesh_preview(skeleton: &Skeleton, iteration: u32, preset: &Preset) -> JobResult<MeshedPlant> {
    let mut one_level = preset.clone();
    one_level.lod.levels = 1;
    let extent_m = skeleton.stats().extent_m().max(1e-3);
    let view = ViewSpec {
        distance_m: extent_m / (2.0 * (0.5 * PREVIEW_FOV_Y_RAD).tan()),
        screen_height_px: PREVIEW_SCREEN_HEIGHT_PX,
        fov_y_rad: PREVIEW_FOV_Y_RAD,
    };
    let mut m = mesh_for_view(skeleton, iteration, &one_level, Some(view))?;
    // The stats panel and the mesh options compare against the preset the user edits.
    m.preset = preset.clone();
    m.preview = true;
    Ok(m)
}
