//! `sylva grow`: grow one plant and print a summary (text or one JSON object).

use std::path::PathBuf;
use std::time::Instant;

use clap::Args;
use serde::Serialize;

use super::Failure;
use super::preset_input::{load_with_overrides, with_threads};
use crate::model::allometry::{Allometry, measure};
use crate::model::growth::{GrowthReport, grow};
use crate::model::mesh::plant::plant_leaves;
use crate::model::preset::Preset;
use crate::model::scene::SceneCamera;
use crate::model::seed::Seed;

/// Screen height of `--camera` when it names none (px).
const DEFAULT_CAMERA_SCREEN_PX: f32 = 1080.0;

/// `--camera X,Y,Z:TX,TY,TZ[:FOV_DEG[:SCREEN_PX]]`, checked as a scene file's camera is.
fn parse_camera(text: &str) -> Result<SceneCamera, String> {
    let expected = "expected X,Y,Z:TX,TY,TZ[:FOV_DEG[:SCREEN_PX]]";
    let parts: Vec<&str> = text.split(':').collect();
    if !(2..=4).contains(&parts.len()) {
        return Err(format!("--camera = {text:?}: {expected}"));
    }
    let number = |s: &str| -> Result<f32, String> {
        s.trim()
            .parse::<f32>()
            .map_err(|_| format!("--camera = {text:?}: {s:?} is not a number ({expected})"))
    };
    let point = |s: &str| -> Result<[f32; 3], String> {
        let v = s.split(',').map(number).collect::<Result<Vec<f32>, String>>()?;
        <[f32; 3]>::try_from(v).map_err(|_| format!("--camera = {text:?}: {s:?} is not three numbers ({expected})"))
    };
    let camera = SceneCamera {
        position_m: point(parts[0])?,
        target_m: point(parts[1])?,
        fov_deg: parts
            .get(2)
            .map_or(Ok(crate::model::scene::file::DEFAULT_CAMERA_FOV_DEG), |s| number(s))?,
        screen_height_px: parts.get(3).map_or(Ok(DEFAULT_CAMERA_SCREEN_PX), |s| number(s))?,
    };
    let problems = camera.check("--camera");
    if !problems.is_empty() {
        return Err(problems.iter().map(|p| p.to_string()).collect::<Vec<_>>().join("; "));
    }
    Ok(camera)
}

/// Arguments of `sylva grow`.
#[derive(Debug, Args)]
pub struct GrowArgs {
    /// Preset file (RON).
    #[arg(long, required_unless_present = "scene")]
    pub preset: Option<PathBuf>,
    /// Grow a scene file (RON) instead: every plant together in one environment; prints one
    /// JSON summary (each plant and the stand), and with --out writes one glTF of all of them.
    #[arg(
        long,
        value_name = "FILE",
        conflicts_with_all = ["preset", "seed", "iterations", "overrides", "sketch", "error_budget", "mesh_sketch"]
    )]
    pub scene: Option<PathBuf>,
    /// Seed (default: the preset's).
    #[arg(long, allow_negative_numbers = true)]
    pub seed: Option<u64>,
    /// Iterations (default: the preset's growth.iterations).
    #[arg(long, allow_negative_numbers = true)]
    pub iterations: Option<u32>,
    /// Override a preset field, e.g. `--set allocation.lambda_start=0.5` (repeatable).
    #[arg(long = "set", value_name = "PATH=VALUE")]
    pub overrides: Vec<String>,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
    /// Also draw the skeleton (front and side views) to this PNG.
    #[arg(long, value_name = "PNG")]
    pub sketch: Option<PathBuf>,
    /// Height of each sketch view in pixels (the PNG is twice as wide).
    #[arg(long, default_value_t = 512, value_parser = clap::value_parser!(u32).range(16..=8192))]
    pub sketch_size: u32,
    /// Height of each level's view in the mesh sketch, in pixels (one view per level).
    #[arg(long, default_value_t = 256, value_parser = clap::value_parser!(u32).range(16..=8192))]
    pub mesh_sketch_size: u32,
    /// Mesh the plant and write it as glTF (.glb, or .gltf with a .bin beside it).
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
    /// With --scene and `competition: false`: write each plant as a plain node naming its
    /// variant's meshes instead of instancing them (EXT_mesh_gpu_instancing).
    #[arg(long, requires = "scene")]
    pub no_instancing: bool,
    /// With --scene: the camera it is seen from, `X,Y,Z:TX,TY,TZ[:FOV_DEG[:SCREEN_PX]]` (eye and
    /// target in metres, scene space; default 45° and 1080 px), in place of the scene file's
    /// `camera`. Each plant is exported with the detail its distance from the eye (to its centre)
    /// needs, as --view-distance would export it alone; none is culled. Without competition a
    /// variant is meshed for its nearest plant.
    #[arg(
        long,
        value_name = "EYE:TARGET[:FOV[:PX]]",
        requires = "scene",
        conflicts_with = "view_distance",
        allow_hyphen_values = true,
        value_parser = parse_camera
    )]
    pub camera: Option<SceneCamera>,
    /// Level-of-detail and view flags (used with --out).
    #[command(flatten)]
    pub lod: super::export::LodArgs,
    /// Error budget (mean ΔE of 4×4-pixel blocks against full detail, 0.1–100) for the view of
    /// --view-distance: Sylva measures renders (GPU) of the exported level to choose the cheapest
    /// voxel size, tube tolerance, twig cut-off and leaf pruning that stay within it.
    #[arg(
        long,
        value_name = "DELTA_E",
        requires = "view_distance",
        conflicts_with = "max_triangles"
    )]
    pub error_budget: Option<f32>,
    /// Draw the meshed plant's levels of detail (front views, CPU) to this PNG (needs --out).
    #[arg(long, value_name = "PNG", requires = "out")]
    pub mesh_sketch: Option<PathBuf>,
    /// Worker threads, 1–256 (default: all cores). Results are identical for any count.
    #[arg(long, value_parser = clap::value_parser!(u16).range(1..=256))]
    pub threads: Option<u16>,
}

/// The summary printed by `sylva grow --json`.
#[derive(Debug, Serialize)]
pub(crate) struct GrowSummary {
    /// Preset file as given.
    pub preset: String,
    /// Preset name.
    pub name: String,
    /// Seed used.
    pub seed: u64,
    /// Iterations requested (the preset's or `--iterations`).
    pub iterations_requested: u32,
    /// Internodes in the skeleton.
    pub internodes: usize,
    /// Live buds.
    pub buds: usize,
    /// Height above ground (m).
    pub height_m: f32,
    /// Crown width (m).
    pub crown_width_m: f32,
    /// Radius at the trunk base (m).
    pub trunk_radius_m: f32,
    /// Wall-clock growth time (s).
    pub grow_secs: f64,
    /// Stable skeleton hash (16 hex digits).
    pub skeleton_hash: String,
    /// Growth details: iterations run (space colonisation may stop before the requested count),
    /// stop reason, shedding, markers.
    #[serde(flatten)]
    pub report: GrowthReport,
    /// Forester's figures: DBH, crown base, leaves, crown projection, LAI.
    #[serde(flatten)]
    pub allometry: Allometry,
    /// Mesh and export figures, with --out.
    #[serde(flatten, skip_serializing_if = "Option::is_none")]
    pub export: Option<crate::model::export::ExportReport>,
}

/// Runs `sylva grow`.
pub(crate) fn run(a: &GrowArgs) -> Result<(), Failure> {
    let Some(preset_path) = &a.preset else {
        let scene = a.scene.as_deref().expect("clap requires --preset or --scene");
        return super::grow_scene::run(scene, a.out.as_deref(), &a.lod, a.camera, a.threads, !a.no_instancing);
    };
    let a = &PresetRun {
        args: a,
        preset: preset_path,
    };
    let preset = a.lod.apply(&load_with_overrides(a.preset, a.iterations, &a.overrides)?);
    let view = a.lod.view()?;
    let seed = Seed(a.seed.unwrap_or(preset.seed));
    let t0 = Instant::now();
    for (flag, png) in [("--sketch", &a.sketch), ("--mesh-sketch", &a.mesh_sketch)] {
        if let Some(png) = png {
            crate::model::sketch::check_png_path(flag, png).map_err(Failure::input)?;
        }
    }
    match &a.out {
        Some(out) => super::export::check_out_path(out)?,
        None if a.lod.is_set() => {
            return Err(Failure::input(
                "--lods, --view-distance, --screen-height-px, --fov-deg, --quantize, --lod-layout, --max-triangles, \
                 --lod-triangles, --impostor and --wind-data shape the export: add --out FILE",
            ));
        }
        None => {}
    }
    let (budgeted, grown) = match (a.error_budget, view) {
        (Some(max_delta_e), Some(view)) => {
            let seeded = Preset { seed: seed.0, ..preset };
            let (preset, view, grown) =
                with_threads(a.threads, || fit_to_budget(&seeded, view, max_delta_e, a.preset))??;
            let budgeted = super::export::Budgeted {
                preset,
                view,
                meshed: None,
            };
            (budgeted, grown)
        }
        _ => {
            let grown = with_threads(a.threads, || grow(&preset, seed))?
                .map_err(|e| Failure::input(format!("{e}: {}", a.preset.display())))?;
            let seeded = Preset { seed: seed.0, ..preset };
            // Only an export is fitted to a triangle budget.
            let budgeted = match &a.out {
                Some(_) => with_threads(a.threads, || {
                    super::export::fit_triangle_budget(&a.lod, seeded, &grown, view, a.preset)
                })??,
                None => super::export::Budgeted {
                    preset: seeded,
                    view,
                    meshed: None,
                },
            };
            (budgeted, grown)
        }
    };
    let preset = budgeted.preset.clone();
    let grow_secs = t0.elapsed().as_secs_f64();
    let stats = grown.skeleton.stats();
    let mut summary = GrowSummary {
        preset: a.preset.display().to_string(),
        name: preset.name.clone(),
        seed: seed.0,
        iterations_requested: preset.growth.iterations,
        internodes: stats.internodes,
        buds: stats.buds,
        height_m: stats.height_m,
        crown_width_m: stats.crown_width_m,
        trunk_radius_m: stats.trunk_radius_m,
        grow_secs,
        skeleton_hash: format!("{:016x}", grown.skeleton.hash()),
        report: grown.report.clone(),
        allometry: Allometry::default(),
        export: None,
    };
    // The blade's share of a leaf card, from the texture the export embeds.
    let opaque = crate::model::textures::leaf_opaque_fraction(preset.leaves.shape, preset.leaves.alpha_cutoff);
    if let Some(out) = &a.out {
        let baker = super::export::impostor_baker(preset.lod.impostor != crate::model::preset::ImpostorKind::Off)?;
        let (plant, export) = with_threads(a.threads, || {
            let origin = crate::model::export::Origin {
                preset_file: Some(a.preset),
                seed,
            };
            super::export::export_budgeted(&grown.skeleton, budgeted, origin, &a.lod, baker.as_deref(), out)
        })??;
        if let Some(png) = &a.mesh_sketch {
            let img = crate::model::sketch::draw_mesh(&plant, a.mesh_sketch_size, &preset.leaves);
            crate::model::sketch::write_png(&img, png).map_err(Failure::input)?;
        }
        // The mesh's own leaves: placed once.
        summary.allometry = measure(&grown.skeleton, &plant.leaves, opaque);
        summary.export = Some(export);
    } else {
        let leaves = with_threads(a.threads, || plant_leaves(&grown.skeleton, &preset.leaves, seed))?;
        summary.allometry = measure(&grown.skeleton, &leaves, opaque);
    }
    if let Some(png) = &a.sketch {
        crate::model::sketch::write_sketch(&grown.skeleton, png, a.sketch_size).map_err(Failure::input)?;
    }
    if a.json {
        println!("{}", serde_json::to_string(&summary).map_err(Failure::other)?);
    } else {
        println!(
            "{} (seed {}): {} internodes, {} buds after {} iterations ({:?})\n  height {:.2} m, crown width {:.2} m, trunk radius {:.1} mm\n  shed {} internodes; grown in {:.3} s; hash {}",
            summary.name,
            summary.seed,
            summary.internodes,
            summary.buds,
            summary.report.iterations_run,
            summary.report.stop_reason,
            summary.height_m,
            summary.crown_width_m,
            summary.trunk_radius_m * 1000.0,
            summary.report.shed_internodes,
            summary.grow_secs,
            summary.skeleton_hash
        );
        let m = &summary.allometry;
        println!(
            "  DBH {:.1} cm ({} stem{} at 1.3 m), crown base {:.2} m\n  {} leaves, leaf area {:.2} m² over a crown projection of {:.2} m² (LAI {:.2})",
            m.dbh_m * 100.0,
            m.stems_at_breast_height,
            if m.stems_at_breast_height == 1 { "" } else { "s" },
            m.crown_base_m,
            m.leaf_count,
            m.leaf_area_m2,
            m.crown_projection_m2,
            m.crown_lai
        );
        if let Some(e) = &summary.export {
            println!(
                "  wrote {} ({} bytes): {} leaves, triangles per LOD {:?}; meshed in {:.3} s, written in {:.3} s",
                e.out, e.bytes, e.leaves, e.triangles_per_lod, e.mesh_secs, e.export_secs
            );
            for line in &e.left_out {
                println!("  {line}");
            }
        }
        if summary.report.markers_initial > 0 {
            println!(
                "  markers: {} of {} consumed",
                summary.report.markers_initial - summary.report.markers_left,
                summary.report.markers_initial
            );
        }
    }
    Ok(())
}

/// `sylva grow --preset`'s arguments with the preset file known.
struct PresetRun<'a> {
    args: &'a GrowArgs,
    preset: &'a std::path::Path,
}

impl std::ops::Deref for PresetRun<'_> {
    type Target = GrowArgs;
    fn deref(&self) -> &GrowArgs {
        self.args
    }
}

/// What `grow` exports: the preset (fitted or not), the view to mesh for, the grown plant.
type Choice = (Preset, Option<crate::model::lod::ViewSpec>, crate::model::growth::Grown);

/// Chooses the cheapest settings within `max_delta_e` at `view` by measuring renders, prints
/// what was chosen, and returns the fitted preset with its grown plant.
#[cfg(feature = "render")]
fn fit_to_budget(
    preset: &Preset,
    view: crate::model::lod::ViewSpec,
    max_delta_e: f32,
    file: &std::path::Path,
) -> Result<Choice, Failure> {
    super::check_range("--error-budget", max_delta_e as f64, 0.1, 100.0)?;
    let off = crate::render::offscreen::Offscreen::new().map_err(super::render_failure)?;
    let fitted = crate::render::budget::fit(&off, preset, crate::render::budget::SceneBudget { view, max_delta_e })
        .map_err(|e| Failure::input(format!("{e}: {}", file.display())))?;
    eprintln!("error budget ΔE {max_delta_e}: {}", fitted.summary());
    for t in &fitted.tried {
        eprintln!(
            "  tried {} {}: ΔE {:.2}, {} triangles{}",
            t.knob,
            t.value,
            t.delta_e,
            t.triangles,
            if t.taken { " (taken)" } else { "" }
        );
    }
    Ok((fitted.preset, fitted.view, fitted.grown))
}

/// Without the renderer there is nothing to measure with.
#[cfg(not(feature = "render"))]
fn fit_to_budget(_: &Preset, _: crate::model::lod::ViewSpec, _: f32, _: &std::path::Path) -> Result<Choice, Failure> {
    Err(Failure::input(
        "--error-budget measures renders: this build has no renderer (feature `render`)",
    ))
}
