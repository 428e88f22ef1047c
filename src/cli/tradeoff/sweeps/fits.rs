//! The error-budget fits: the cheapest settings within a ΔE budget per preset and distance.

use std::time::Instant;

use super::super::measure::Scene;
use super::super::plot::Series;
use super::{Plan, Row, Sweep, pick};
use crate::model::growth::grow;
use crate::model::preset::Preset;
use crate::model::seed::Seed;

/// Model only what a scene requires: the settings [`crate::render::budget::fit`] chooses within
/// a ΔE budget for each preset at three on-screen sizes, what it measured and what it saved.
pub(crate) fn scene_fits(
    scene: &Scene,
    presets: &[Preset],
    max_delta_e: f32,
    plan: Plan,
) -> Result<Vec<Sweep>, String> {
    let sizes = pick(plan, &[600.0f32, 150.0, 30.0], &[0, 2]);
    let fov = 45f32.to_radians();
    let screen_px = 720.0;
    let mut rows = Vec::new();
    let mut series = Vec::new();
    for preset in presets {
        let t0 = Instant::now();
        let grown = grow(preset, Seed(preset.seed)).map_err(|e| e.to_string())?;
        let grow_secs = t0.elapsed().as_secs_f64();
        let extent_m = grown.skeleton.stats().extent_m();
        let mut points = Vec::new();
        for &px in &sizes {
            let view = crate::model::lod::ViewSpec {
                distance_m: extent_m / (2.0 * (0.5 * fov).tan()) * screen_px / px,
                screen_height_px: screen_px,
                fov_y_rad: fov,
            };
            let f = crate::render::budget::fit_grown(
                &scene.offscreen,
                preset,
                grown.clone(),
                grow_secs,
                crate::render::budget::SceneBudget { view, max_delta_e },
            )?;
            let p = &f.preset;
            rows.push(Row {
                setting: format!(
                    "{}, {px:.0} px ({:.0} m): {}",
                    preset.name,
                    view.distance_m,
                    match f.view {
                        None => "full detail".to_string(),
                        Some(_) => format!(
                            "full detail at {}×, λ {:.2}, twig cut {} px, tolerance {} px, voxel ×{}",
                            f.full_detail_multiple,
                            f.kept_fraction,
                            p.lod.twig_cut_px,
                            p.lod.tolerance_px,
                            f.voxel_factor
                        ),
                    }
                ),
                costs: vec![
                    f.triangles as f64,
                    f.triangles_full as f64,
                    100.0 * (1.0 - f.triangles as f64 / f.triangles_full.max(1) as f64),
                    f.grow_secs.0,
                ],
                errors: vec![f.delta_e as f64, max_delta_e as f64],
            });
            points.push((f.triangles as f64, f.delta_e as f64));
        }
        series.push(Series {
            label: preset.name.clone(),
            points,
        });
    }
    Ok(vec![Sweep {
        title: "Model only what a scene requires".into(),
        about: format!(
            "For a view (the plant 600, 150 or 30 px tall on a 720 px screen, 45° field of view) and an error budget of ΔE {max_delta_e} (4×4-pixel blocks against every leaf and twig), `render::budget::fit` meshes the plant for the view and renders that level exactly as the export writes it. Starting from full detail it takes, round after round, the next coarser value of whichever knob saves the most triangles within budget: leaf pruning (`lod.full_detail_height_px` as a multiple of the plant's height at the view, so λ with the preset's h), twig cut-off and tube tolerance (pixels of the view); then the shadow-grid voxel size. `sylva grow --out … --view-distance D --screen-height-px H --error-budget E`, `sylva render --error-budget E` and the editor's export use it. *saved %* is triangles drawn at the view against full detail."
        ),
        cost_names: vec!["triangles", "full detail", "saved %", "grow s"],
        error_names: vec!["ΔE measured", "budget"],
        rows,
        series,
        log_x: true,
        id: "scene_fit",
    }])
}
