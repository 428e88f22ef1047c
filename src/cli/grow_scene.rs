//! `sylva grow --scene FILE`: grow every plant of a scene together, print one JSON object (each
//! plant's figures and the stand's), and with `--out` write one glTF holding every plant at its
//! place.

use std::path::Path;
use std::time::Instant;

use serde::Serialize;

use super::Failure;
use super::export::LodArgs;
use super::preset_input::with_threads;
use crate::model::export::{
    InstanceExport, Origin, PlacedExport, SceneExportReport, VariantExport, export_instanced_scene, export_scene,
};
use crate::model::growth::StopReason;
use crate::model::growth::stand::GrownStand;
use crate::model::scene::measure::{Crown, measure_crown};
use crate::model::scene::{GrownVariants, PlantView, Scene, SceneCamera, grow_scene, grow_variants};
use crate::model::seed::Seed;

/// One plant of the summary.
#[derive(Debug, Serialize)]
struct PlantSummary {
    /// Where the scene declares it.
    label: String,
    /// Preset file.
    preset: String,
    /// Preset name.
    name: String,
    /// Seed (without competition: its variant's).
    seed: u64,
    /// Its variant, when the plants do not compete.
    #[serde(skip_serializing_if = "Option::is_none")]
    variant: Option<String>,
    /// Trunk base `(x, z)` (m).
    position_m: [f32; 2],
    /// Yaw (degrees).
    yaw_deg: f32,
    /// Stand iteration it started at.
    start_iteration: u32,
    /// Its own iterations run.
    iterations: u32,
    /// Why it stopped.
    stop_reason: StopReason,
    /// Internodes in its skeleton.
    internodes: usize,
    /// Internodes it shed.
    shed_internodes: u64,
    /// Crown figures (m, scene space).
    #[serde(flatten)]
    crown: Crown,
    /// With a camera: how it sees the plant, and what the export kept for that.
    #[serde(flatten, skip_serializing_if = "Option::is_none")]
    view: Option<PlantViewSummary>,
}

/// A plant seen from the scene's camera.
#[derive(Debug, Serialize)]
struct PlantViewSummary {
    /// Distance from the eye to the centre of the plant's bounds (m).
    distance_m: f32,
    /// Its on-screen height there (px).
    height_px: f32,
    /// Triangles written for it, all levels (without competition: its variant's, written once).
    #[serde(skip_serializing_if = "Option::is_none")]
    triangles: Option<usize>,
    /// Triangles per level, finest first, with --out.
    #[serde(skip_serializing_if = "Option::is_none")]
    triangles_per_lod: Option<Vec<usize>>,
    /// What each level leaves out against full detail, with --out (as `sylva grow --out` says
    /// for one plant).
    #[serde(skip_serializing_if = "Option::is_none")]
    left_out: Option<Vec<String>>,
}

/// The stand as a whole.
#[derive(Debug, Serialize)]
struct StandSummary {
    /// Scene file.
    scene: String,
    /// Scene name.
    name: String,
    /// Plants grown.
    plants: usize,
    /// Whether they grew together (one shadow grid) or as variants, each alone.
    competition: bool,
    /// Variants grown (all species), without competition.
    #[serde(skip_serializing_if = "Option::is_none")]
    variants: Option<usize>,
    /// Stand iterations run.
    iterations: u32,
    /// The camera each plant's detail was chosen for (the scene's, or --camera).
    #[serde(skip_serializing_if = "Option::is_none")]
    camera: Option<SceneCamera>,
    /// Shared grid voxel (m).
    voxel_size_m: f32,
    /// Voxels the shared grid allocated (0 without competition: no shared grid).
    grid_voxels: u64,
    /// Bytes the shared grid holds (virtual: pages never shaded are not resident).
    grid_bytes: u64,
    /// Markers the shared set started with (space-colonisation plants; absent in a grid).
    #[serde(skip_serializing_if = "Option::is_none")]
    markers_initial: Option<u64>,
    /// Markers left at the end.
    #[serde(skip_serializing_if = "Option::is_none")]
    markers_left: Option<u64>,
    /// Internodes of all plants.
    internodes: usize,
    /// Mean height (m).
    mean_height_m: f32,
    /// Mean forester's crown base (m).
    mean_crown_base_m: f32,
    /// Mean crown width (m).
    mean_crown_width_m: f32,
    /// Wall-clock growth time (s).
    grow_secs: f64,
    /// Peak heap during growth (bytes), when the counting allocator is installed.
    #[serde(skip_serializing_if = "Option::is_none")]
    grow_peak_heap_bytes: Option<usize>,
    /// The export, with --out.
    #[serde(skip_serializing_if = "Option::is_none")]
    export: Option<SceneExportReport>,
}

/// The whole summary.
#[derive(Debug, Serialize)]
struct SceneSummary {
    stand: StandSummary,
    plants: Vec<PlantSummary>,
}

/// Runs `sylva grow --scene` (`camera`: --camera, in place of the scene's; `instancing`: a
/// scene without competition draws its variants' instances with EXT_mesh_gpu_instancing).
pub(super) fn run(
    path: &Path,
    out: Option<&Path>,
    lod: &LodArgs,
    camera: Option<SceneCamera>,
    threads: Option<u16>,
    instancing: bool,
) -> Result<(), Failure> {
    if let Some(out) = out {
        super::export::check_out_path(out)?;
    } else if lod.is_set() {
        return Err(Failure::input(
            "--lods, --quantize, --impostor, --wind-data and the other export flags shape the export: add --out FILE",
        ));
    }
    if lod.max_triangles.is_some() || !lod.lod_triangles.is_empty() {
        return Err(Failure::input(
            "--max-triangles and --lod-triangles fit one plant: a scene exports each plant's own chain",
        ));
    }
    let view = lod.view()?;
    let GrownScene {
        mut scene,
        grown,
        grow_secs,
        grow_peak_heap_bytes,
    } = load_and_grow(path, threads, |p| lod.apply(p))?;
    // --camera in place of the file's; --view-distance (one view for every plant) in place of
    // either.
    scene.camera = if view.is_some() { None } else { camera.or(scene.camera) };
    // Each plant's view from the camera (its skeleton placed: without competition, its variant's).
    let views: Option<Vec<PlantView>> = scene.camera.map(|c| {
        scene
            .plants
            .iter()
            .enumerate()
            .map(|(i, p)| c.view_of_plant(&grown.plant(i, p.seed).0.skeleton, &p.placement()))
            .collect()
    });
    let view_of = |i: usize| views.as_ref().map(|v| v[i].view);
    let mut plants: Vec<PlantSummary> = with_threads(threads, || {
        scene
            .plants
            .iter()
            .enumerate()
            .map(|(i, p)| {
                let (g, seed, variant) = grown.plant(i, p.seed);
                PlantSummary {
                    label: p.label.clone(),
                    preset: p.preset_file.display().to_string(),
                    name: p.preset.name.clone(),
                    seed: seed.0,
                    variant,
                    position_m: p.position_m,
                    yaw_deg: p.yaw_deg,
                    start_iteration: p.start_iteration,
                    iterations: g.report.iterations_run,
                    stop_reason: g.report.stop_reason,
                    internodes: g.skeleton.len(),
                    shed_internodes: g.report.shed_internodes,
                    crown: measure_crown(&g.skeleton, &p.preset, seed, &p.placement()),
                    view: views.as_ref().map(|v| PlantViewSummary {
                        distance_m: v[i].distance_m,
                        height_px: v[i].height_px,
                        triangles: None,
                        triangles_per_lod: None,
                        left_out: None,
                    }),
                }
            })
            .collect()
    })?;
    let export = match out {
        Some(out) => {
            let baker = super::export::impostor_baker(
                scene
                    .plants
                    .iter()
                    .any(|p| p.preset.lod.impostor != crate::model::preset::ImpostorKind::Off),
            )?;
            let options = lod.export_options(view, baker.as_deref());
            let name = if scene.name.is_empty() { "scene" } else { &scene.name };
            let stand = match &grown {
                Grown::Stand(stand) => stand,
                Grown::Variants(v) => {
                    // A variant is meshed for its nearest plant: the closest it is seen from.
                    let mut nearest: Vec<Option<crate::model::lod::ViewSpec>> = vec![None; v.variants.len()];
                    for (i, &k) in v.plant_variant.iter().enumerate() {
                        if let Some(seen) = view_of(i) {
                            let near = nearest[k].is_none_or(|n| seen.distance_m < n.distance_m);
                            if near {
                                nearest[k] = Some(seen);
                            }
                        }
                    }
                    let variants: Vec<VariantExport<'_>> = v
                        .variants
                        .iter()
                        .zip(&nearest)
                        .map(|(v, &view)| VariantExport {
                            name: &v.name,
                            skeleton: &v.grown.skeleton,
                            preset: &v.preset,
                            origin: Origin {
                                preset_file: Some(&v.preset_file),
                                seed: v.seed,
                            },
                            view,
                        })
                        .collect();
                    let instances: Vec<InstanceExport<'_>> = scene
                        .plants
                        .iter()
                        .zip(&v.plant_variant)
                        .map(|(p, &variant)| {
                            let placement = p.placement();
                            InstanceExport {
                                name: &p.label,
                                variant,
                                translation_m: placement.translation_m,
                                rotation: placement.rotation(),
                            }
                        })
                        .collect();
                    let report = with_threads(threads, || {
                        export_instanced_scene(name, &variants, &instances, instancing, &scene.obstacles, &options, out)
                    })?
                    .map_err(super::export::export_failure)?;
                    add_export(&mut plants, &report);
                    return print_summary(
                        path,
                        &scene,
                        &grown,
                        plants,
                        grow_secs,
                        grow_peak_heap_bytes,
                        Some(report),
                    );
                }
            };
            let placed: Vec<PlacedExport<'_>> = scene
                .plants
                .iter()
                .zip(&stand.plants)
                .enumerate()
                .map(|(i, (p, g))| PlacedExport::of_scene_plant(p, &g.skeleton, p.seed, view_of(i)))
                .collect();
            let report = with_threads(threads, || export_scene(name, &placed, &scene.obstacles, &options, out))?
                .map_err(super::export::export_failure)?;
            add_export(&mut plants, &report);
            Some(report)
        }
        None => None,
    };
    print_summary(path, &scene, &grown, plants, grow_secs, grow_peak_heap_bytes, export)
}

/// Each plant's triangles and what was left out, from the export, into its view's summary.
fn add_export(plants: &mut [PlantSummary], report: &SceneExportReport) {
    let per_plant = report.triangles_per_plant.iter().zip(&report.left_out_per_plant);
    for (p, (triangles, left_out)) in plants.iter_mut().zip(per_plant) {
        if let Some(v) = &mut p.view {
            v.triangles = Some(triangles.iter().sum());
            v.triangles_per_lod = Some(triangles.clone());
            v.left_out = Some(left_out.clone());
        }
    }
}

/// A scene loaded and grown as `sylva grow --scene` grows it.
pub(super) struct GrownScene {
    /// The scene, each preset adjusted.
    pub scene: Scene,
    /// Its plants.
    pub grown: Grown,
    /// Wall-clock growth time (s).
    pub grow_secs: f64,
    /// Peak heap during growth (bytes), when the counting allocator is installed.
    pub grow_peak_heap_bytes: Option<usize>,
}

/// Loads the scene at `path`, adjusts each plant's preset with `adjust` (the LOD flags) and
/// grows it: together in one grid, or as variants without competition (`sylva grow --scene`
/// and `sylva render --scene`).
pub(super) fn load_and_grow(
    path: &Path,
    threads: Option<u16>,
    adjust: impl Fn(&crate::model::preset::Preset) -> crate::model::preset::Preset,
) -> Result<GrownScene, Failure> {
    let mut scene = Scene::load(path).map_err(Failure::input)?;
    for p in &mut scene.plants {
        p.preset = adjust(&p.preset);
    }
    let t0 = Instant::now();
    crate::model::heap::reset_peak();
    let failed = |e: crate::model::growth::GrowthError| Failure::input(format!("{e}: {}", path.display()));
    let grown = if scene.competition {
        Grown::Stand(with_threads(threads, || grow_scene(&scene))?.map_err(failed)?)
    } else {
        Grown::Variants(with_threads(threads, || grow_variants(&scene))?.map_err(failed)?)
    };
    let grow_peak_heap_bytes = crate::model::heap::peak_since_reset_bytes();
    Ok(GrownScene {
        scene,
        grown,
        grow_secs: t0.elapsed().as_secs_f64(),
        grow_peak_heap_bytes,
    })
}

/// A scene grown: together, or as variants.
pub(super) enum Grown {
    Stand(GrownStand),
    Variants(GrownVariants),
}

impl Grown {
    /// Plant `i`'s growth, seed and (for variants) variant name; `seed` is the scene's for it.
    pub(super) fn plant(&self, i: usize, seed: Seed) -> (&crate::model::growth::Grown, Seed, Option<String>) {
        match self {
            Grown::Stand(s) => (&s.plants[i], seed, None),
            Grown::Variants(v) => {
                let variant = &v.variants[v.plant_variant[i]];
                (&variant.grown, variant.seed, Some(variant.name.clone()))
            }
        }
    }
}

/// Prints the summary of a grown scene.
fn print_summary(
    path: &Path,
    scene: &Scene,
    grown: &Grown,
    plants: Vec<PlantSummary>,
    grow_secs: f64,
    grow_peak_heap_bytes: Option<usize>,
    export: Option<SceneExportReport>,
) -> Result<(), Failure> {
    let n = plants.len().max(1) as f32;
    let mean = |f: fn(&PlantSummary) -> f32| plants.iter().map(f).sum::<f32>() / n;
    let markers = match grown {
        Grown::Stand(s) if s.markers_initial > 0 => Some((s.markers_initial, s.markers_left)),
        _ => None,
    };
    let (iterations, grid_voxels, grid_bytes, variants) = match grown {
        Grown::Stand(s) => (s.iterations, s.grid_voxels, s.grid_bytes, None),
        Grown::Variants(v) => (
            v.variants
                .iter()
                .map(|g| g.grown.report.iterations_run)
                .max()
                .unwrap_or(0),
            0,
            0,
            Some(v.variants.len()),
        ),
    };
    let summary = SceneSummary {
        stand: StandSummary {
            scene: path.display().to_string(),
            name: scene.name.clone(),
            plants: plants.len(),
            competition: scene.competition,
            variants,
            iterations,
            camera: scene.camera,
            voxel_size_m: scene.voxel_size_m,
            grid_voxels,
            grid_bytes,
            markers_initial: markers.map(|m| m.0),
            markers_left: markers.map(|m| m.1),
            internodes: plants.iter().map(|p| p.internodes).sum(),
            mean_height_m: mean(|p| p.crown.height_m),
            mean_crown_base_m: mean(|p| p.crown.crown_base_m),
            mean_crown_width_m: mean(|p| p.crown.crown_width_m),
            grow_secs,
            grow_peak_heap_bytes,
            export,
        },
        plants,
    };
    println!("{}", serde_json::to_string(&summary).map_err(Failure::other)?);
    Ok(())
}
