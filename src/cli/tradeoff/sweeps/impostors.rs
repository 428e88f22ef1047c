//! The impostor (`lod.impostor = Billboards`) against the mesh levels it replaces, at three
//! on-screen sizes, measured as the error-budget fit measures; its atlas size and view count;
//! and the metric's floor (the plant turned a little).

use std::time::Instant;

use glam::{Quat, Vec3};
use image::RgbaImage;

use super::super::measure::Scene;
use super::super::measure::diff;
use super::super::plot::Series;
use super::{Plan, Row, Sweep, pick};
use crate::model::growth::grow;
use crate::model::lod::ViewSpec;
use crate::model::mesh::plant::{PlantMesh, add_impostor, build_plant_mesh};
use crate::model::preset::{ImpostorKind, Preset};
use crate::model::seed::Seed;
use crate::model::textures::{bark_pngs, leaf_albedo_png};
use crate::render::budget::{SceneBudget, as_exported, fit_grown, measuring_camera};
use crate::render::offscreen::Offscreen;
use crate::render::renderer::PreparedFrame;
use crate::render::{OrbitCamera, PlantDrawData, RenderSettings};

/// `lod.impostor_height_px` as a multiple of the largest size measured: the impostor stands in
/// at every size (the bake does not depend on it).
const SWITCH_MULTIPLE: f32 = 1.5;

/// Atlas side (px) and views of the impostor at every size (the defaults).
const DEFAULT_ATLAS: (u32, u32) = (512, 4);

/// Atlas sides and views tried at 60 px.
const ATLASES: [(u32, u32); 6] = [(256, 4), (512, 4), (1024, 4), (256, 8), (512, 8), (1024, 8)];

/// Timed renders of each frame (after one untimed warm-up); the median is kept.
const RUNS: usize = 3;

/// The error-budget fit's budget for the fitted rows (ΔE, 4×4 blocks).
const FIT_BUDGET: f32 = 3.0;

/// The fitted rows are measured at this size and below (the fit near full detail takes most of
/// the sweep's time; the scene-fit section has it at 150 px).
const FIT_AT_MOST_PX: f32 = 60.0;

/// The turn of the metric's floor (degrees about the trunk).
const FLOOR_TURN_DEG: f32 = 3.0;

/// The impostor at 120, 60 and 30 px on a 720 px screen against full detail (every leaf and
/// twig), beside the mesh level the view selects and the level the error-budget fit exports;
/// six atlas sizes and view counts at 60 px with their bake time; and the plant turned by 3°.
pub(crate) fn impostors(scene: &Scene, preset: &Preset, plan: Plan) -> Result<Vec<Sweep>, String> {
    let off = &scene.offscreen;
    let seed = Seed(preset.seed);
    let t0 = Instant::now();
    let grown = grow(preset, seed).map_err(|e| e.to_string())?;
    let grow_secs = t0.elapsed().as_secs_f64();
    let mut chain = preset.clone();
    chain.lod.impostor = ImpostorKind::Off;
    let full = build_plant_mesh(&grown.skeleton, &chain, seed, None);
    let reference_draw = off.upload(&full, &chain);
    let (bark_albedo, bark_normal) = bark_pngs(chain.geometry.bark);
    let mesh_texture_bytes = (bark_albedo.len() + bark_normal.len() + leaf_albedo_png(chain.leaves.shape).len()) as f64;
    let extent_m = grown.skeleton.stats().extent_m();
    let fov = 45f32.to_radians();
    let screen_px = 720.0;
    let sizes = pick(plan, &[120.0f32, 60.0, 30.0], &[1]);
    let atlases = pick(plan, &ATLASES, &[0, 1]);
    let measure_px = measuring_camera(
        Vec3::ZERO,
        &ViewSpec {
            distance_m: 1.0,
            screen_height_px: screen_px,
            fov_y_rad: fov,
        },
    )
    .1;
    let largest = sizes.iter().copied().fold(0.0f32, f32::max);
    let baker = off.impostor_baker();
    // Bakes one impostor per atlas and view count (the first bake also builds the baker's
    // pipelines on the device: warm it with an untimed one).
    let bake = |(atlas, views): (u32, u32)| -> Result<(PlantMesh, Preset, f64), String> {
        let mut p = chain.clone();
        p.lod.impostor = ImpostorKind::Billboards;
        p.lod.impostor_atlas_px = atlas;
        p.lod.impostor_views = views;
        p.lod.impostor_height_px = SWITCH_MULTIPLE * largest;
        let mut plant = full.clone();
        let t = Instant::now();
        add_impostor(&mut plant, &p, None, &baker)?;
        Ok((plant, p, t.elapsed().as_secs_f64()))
    };
    bake((256, 4))?;
    let (default_plant, default_preset, default_bake_s) = bake(DEFAULT_ATLAS)?;
    let default_draw = off
        .upload(&default_plant, &default_preset)
        .with_bounds_of(&reference_draw);
    let default_bytes = default_plant.impostor.as_ref().map_or(0, |i| i.texture_bytes()) as f64;

    let mut rows = Vec::new();
    let mut impostor_points = Vec::new();
    let mut mesh_points = Vec::new();
    let mut fit_points = Vec::new();
    let mut atlas_points = Vec::new();
    let mut floor_points = Vec::new();
    for &px in &sizes {
        let view = ViewSpec {
            distance_m: extent_m / (2.0 * (0.5 * fov).tan()) * screen_px / px,
            screen_height_px: screen_px,
            fov_y_rad: fov,
        };
        let (camera, size) = measuring_camera(reference_draw.centre_m, &view);
        let at = |what: &str| format!("{px:.0} px ({:.0} m): {what}", view.distance_m);
        let chosen = RenderSettings {
            lod_distance_m: Some(view.distance_m),
            ..as_exported()
        };
        let (reference, reference_frame, reference_ms) = timed(off, &reference_draw, &camera, size, &as_exported())?;
        let background = off
            .render_without_plant(&full, &chain, &reference_draw, &camera, size, size)
            .map_err(|e| e.to_string())?;
        rows.push(Row {
            setting: at("full detail, the reference"),
            costs: vec![
                reference_frame.triangles(&reference_draw) as f64,
                mesh_texture_bytes,
                reference_ms,
                f64::NAN,
            ],
            errors: vec![0.0; 3],
        });
        let errors = |img: &RgbaImage| {
            let d = diff(img, &reference, &background);
            vec![
                d.block_delta_e as f64,
                d.mean_delta_e as f64,
                d.silhouette_difference as f64,
            ]
        };
        if px == 60.0 {
            // Orbit the camera about the trunk (the vertical through the origin): the plant
            // (with the sun and ground) turned the other way.
            let mut turned = camera;
            turned.azimuth_rad += FLOOR_TURN_DEG.to_radians();
            let horizontal = |c: &OrbitCamera| {
                let d = c.eye_m() - c.target_m;
                Vec3::new(d.x, 0.0, d.z).normalize_or_zero()
            };
            turned.target_m = Quat::from_rotation_arc(horizontal(&camera), horizontal(&turned)) * camera.target_m;
            let (img, frame, ms) = timed(off, &reference_draw, &turned, size, &as_exported())?;
            let e = errors(&img);
            floor_points.push((frame.triangles(&reference_draw) as f64, e[0]));
            rows.push(Row {
                setting: at(&format!(
                    "the metric's floor: full detail turned {FLOOR_TURN_DEG}° about the trunk"
                )),
                costs: vec![
                    frame.triangles(&reference_draw) as f64,
                    mesh_texture_bytes,
                    ms,
                    f64::NAN,
                ],
                errors: e,
            });
        }
        // (a) The impostor, as the renderer draws it below its size.
        let impostor_row = |draw: &PlantDrawData, bytes: f64, bake_s: f64, what: String| -> Result<Row, String> {
            let (img, frame, ms) = timed(off, draw, &camera, size, &chosen)?;
            if !frame.impostor {
                return Err(format!("the impostor is not drawn at {px} px"));
            }
            Ok(Row {
                setting: at(&what),
                costs: vec![frame.triangles(draw) as f64, bytes, ms, bake_s],
                errors: errors(&img),
            })
        };
        let (atlas, views) = DEFAULT_ATLAS;
        let row = impostor_row(
            &default_draw,
            default_bytes,
            default_bake_s,
            format!("impostor ({atlas} px atlas, {views} views)"),
        )?;
        impostor_points.push((row.costs[0], row.errors[0]));
        rows.push(row);
        if px == 60.0 {
            for &(atlas, views) in atlases.iter().filter(|&&a| a != DEFAULT_ATLAS) {
                let (plant, p, bake_s) = bake((atlas, views))?;
                let draw = off.upload(&plant, &p).with_bounds_of(&reference_draw);
                let bytes = plant.impostor.as_ref().map_or(0, |i| i.texture_bytes()) as f64;
                let row = impostor_row(
                    &draw,
                    bytes,
                    bake_s,
                    format!("impostor, {atlas} px atlas, {views} views"),
                )?;
                atlas_points.push((row.costs[0], row.errors[0]));
                rows.push(row);
            }
        }
        // (b) The chain's level (and λ) the view selects, the mesh the export draws there.
        let (img, frame, ms) = timed(off, &reference_draw, &camera, size, &chosen)?;
        let e = errors(&img);
        let triangles = frame.triangles(&reference_draw) as f64;
        mesh_points.push((triangles, e[0]));
        rows.push(Row {
            setting: at(&format!(
                "mesh LOD{} the view selects (λ {:.2})",
                frame.lod.bark_level, frame.lod.kept_fraction
            )),
            costs: vec![triangles, mesh_texture_bytes, ms, f64::NAN],
            errors: e,
        });
        // (c) The level the error-budget fit exports for the view.
        if px > FIT_AT_MOST_PX {
            continue;
        }
        let f = fit_grown(
            off,
            &chain,
            grown.clone(),
            grow_secs,
            SceneBudget {
                view,
                max_delta_e: FIT_BUDGET,
            },
        )?;
        let fitted = match f.view {
            None => full.clone(),
            Some(v) => {
                let mut one = f.preset.clone();
                one.lod.levels = 1;
                build_plant_mesh(&f.grown.skeleton, &one, seed, Some(v)).level_as_exported(0)
            }
        };
        let draw = off.upload(&fitted, &f.preset).with_bounds_of(&reference_draw);
        let (img, frame, ms) = timed(off, &draw, &camera, size, &as_exported())?;
        let e = errors(&img);
        let triangles = frame.triangles(&draw) as f64;
        fit_points.push((triangles, e[0]));
        rows.push(Row {
            setting: at(&format!(
                "mesh level the error-budget fit exports (ΔE {FIT_BUDGET}; λ {:.2}, twig cut {} px)",
                f.kept_fraction, f.preset.lod.twig_cut_px
            )),
            costs: vec![triangles, mesh_texture_bytes, ms, f64::NAN],
            errors: e,
        });
    }
    let line = |label: &str, points: Vec<(f64, f64)>| Series {
        label: label.into(),
        points,
    };
    let mut series = vec![
        line("impostor", impostor_points),
        line("mesh level the view selects", mesh_points),
        line("error-budget fit", fit_points),
    ];
    if !atlas_points.is_empty() {
        series.push(line("impostor at 60 px: atlas and views", atlas_points));
    }
    if !floor_points.is_empty() {
        series.push(line("floor: turned 3 deg", floor_points));
    }
    Ok(vec![Sweep {
        title: "Impostor against mesh levels".into(),
        about: format!(
            "The plant 120, 60 and 30 px tall on a 720 px screen (45° field of view), rendered with the error-budget fit's camera and measure ({measure_px}² px images) against full detail (every leaf and twig): (a) its impostor (`lod.impostor = Billboards`, `lod.impostor_height_px` {SWITCH_MULTIPLE}× the largest size so the renderer draws it at each; the bake does not depend on that switch), (b) the mesh level and kept leaf fraction λ the view selects from the chain (what the renderer, and a viewer of the export, draws there without an impostor), and (c) at {FIT_AT_MOST_PX} px and below, the single level the error-budget fit exports for the view within ΔE {FIT_BUDGET} (the fit's own search; at 120 px it would take most of this section's time). At 60 px the impostor is baked with atlases of 256, 512 (the default) and 1024 px and with 4 and 8 views; *bake s* is `add_impostor`'s wall time (the bake on the device, the bleed and the PNG encoding). *texture bytes* of the impostor are its two atlas PNGs (`Impostor::texture_bytes`, mips made on load); of a mesh level the bark albedo, bark normal and leaf PNGs the export embeds (shared by every mesh level). *frame ms* is the median of {RUNS} renders of that frame (after a warm-up; readback included) on the report's adapter (lavapipe, Mesa's software Vulkan, when it says llvmpipe: CPU time, not a GPU's). The metric's floor: full detail seen from {FLOOR_TURN_DEG}° further round its trunk (the plant, sun and ground turned) differs from itself by the ΔE in its row, so a ΔE near that asks for nearly the same picture.",
        ),
        cost_names: vec!["triangles", "texture bytes", "frame ms", "bake s"],
        error_names: vec!["ΔE 4×4 blocks", "ΔE per pixel", "silhouette diff"],
        rows,
        series,
        log_x: true,
        id: "impostor",
    }])
}

/// Renders `draw` once untimed, then [`RUNS`] times: the last image, its frame and the median
/// wall time (ms).
fn timed(
    off: &Offscreen,
    draw: &PlantDrawData,
    camera: &OrbitCamera,
    size: u32,
    settings: &RenderSettings,
) -> Result<(RgbaImage, PreparedFrame, f64), String> {
    off.render(draw, camera, size, size, settings)
        .map_err(|e| e.to_string())?;
    let mut ms = Vec::with_capacity(RUNS);
    let mut last = None;
    for _ in 0..RUNS {
        let t = Instant::now();
        let shot = off
            .render(draw, camera, size, size, settings)
            .map_err(|e| e.to_string())?;
        ms.push(t.elapsed().as_secs_f64() * 1e3);
        last = Some(shot);
    }
    ms.sort_by(f64::total_cmp);
    let (image, frame) = last.expect("at least one run");
    Ok((image, frame, ms[RUNS / 2]))
}
