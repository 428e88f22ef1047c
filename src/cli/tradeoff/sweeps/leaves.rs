//! Leaf sweeps: the kept fraction λ at four distances, with and without area compensation,
//! and with contrast correction.

use super::super::measure::{Scene, camera_for, diff};
use super::super::plot::Series;
use super::{Plan, Row, Sweep, pick};
use crate::model::growth::grow;
use crate::model::mesh::plant::build_plant_mesh;
use crate::model::preset::Preset;
use crate::model::seed::Seed;
use crate::render::RenderSettings;

/// Stochastic pruning: the kept fraction λ at several distances, with and without area
/// compensation and with contrast correction, against every leaf drawn at that distance.
pub(crate) fn leaves(scene: &Scene, preset: &Preset, plan: Plan) -> Result<Vec<Sweep>, String> {
    let grown = grow(preset, Seed(preset.seed)).map_err(|e| e.to_string())?;
    let mesh = build_plant_mesh(&grown.skeleton, preset, Seed(preset.seed), None);
    let draw = scene.upload(&mesh, preset, None);
    let framing = camera_for(&draw);
    let distances = pick(plan, &[1.0f32, 2.5, 6.0, 15.0], &[0, 3]);
    let lambdas = pick(plan, &[1.0f32, 0.5, 0.25, 0.12, 0.06, 0.03], &[0, 2, 5]);
    let mut out = Vec::new();
    // Per distance, the camera and what every variant is measured against: every leaf drawn (at
    // λ = 1 neither compensation nor contrast correction changes anything).
    let mut baselines = Vec::new();
    for &f in &distances {
        let camera = crate::render::OrbitCamera {
            distance_m: framing.distance_m * f,
            ..framing
        };
        let every_leaf = RenderSettings {
            lod_distance_m: Some(camera.distance_m),
            kept_fraction_override: Some(1.0),
            ..RenderSettings::default()
        };
        let (background, reference) = scene.baseline(&draw, &mesh, preset, &camera, &every_leaf)?;
        baselines.push((camera, background, reference));
    }
    for (compensate, contrast) in [(true, false), (false, false), (true, true)] {
        let mut rows = Vec::new();
        let mut series = Vec::new();
        for (camera, background, reference) in &baselines {
            let settings = |lambda: Option<f32>| RenderSettings {
                lod_distance_m: Some(camera.distance_m),
                kept_fraction_override: lambda,
                leaf_area_compensation: compensate,
                leaf_contrast_correction: contrast,
                ..RenderSettings::default()
            };
            let mut points = Vec::new();
            for lambda in lambdas.iter().copied().map(Some).chain([None]) {
                let s = scene
                    .shot(&draw, camera, &settings(lambda), 3)
                    .map_err(|e| e.to_string())?;
                let d = diff(&s.image, reference, background);
                let label = match lambda {
                    Some(l) => format!("{:.0} m, λ {l}", camera.distance_m),
                    None => format!(
                        "{:.0} m, automatic λ {:.3}",
                        camera.distance_m, s.frame.lod.kept_fraction
                    ),
                };
                if lambda.is_some() {
                    points.push((s.frame.leaves_drawn as f64, d.block_delta_e as f64));
                }
                rows.push(Row {
                    setting: label,
                    costs: vec![s.frame.leaves_drawn as f64, s.ms],
                    errors: vec![
                        d.block_delta_e as f64,
                        d.mean_delta_e as f64,
                        (d.coverage - d.coverage_reference) as f64 / (d.coverage_reference as f64).max(1e-9),
                        d.silhouette_difference as f64,
                    ],
                });
            }
            series.push(Series {
                label: format!("{:.0} m", camera.distance_m),
                points,
            });
        }
        let (title, about, id) = if contrast {
            (
                "Stochastic pruning with area compensation and contrast correction",
                "The same with area compensation, and each survivor's shading pulled toward the plant's mean leaf shading by α = √λ (Cook et al. 2007; `RenderSettings::leaf_contrast_correction`). The mean replaces only the orientation terms (sun cosine on the seen side and through it, the sky's share of the ambient) by their area-weighted means over every leaf; texture and shadow stay each leaf's.",
                "lambda_contrast",
            )
        } else if compensate {
            (
                "Stochastic pruning with area compensation",
                "Leaves kept λ at four camera distances (the tree about 90%, 36%, 15% and 6% of the image height), survivors grown so the leaf area stays (Cook et al. 2007); the reference at each distance draws every leaf. *ΔE 4×4 blocks* is the appearance measure (single leaves moving below what the eye resolves do not count); per-pixel ΔE counts every leaf that moved. The last row of each distance is the λ the renderer picks by itself for that size.",
                "lambda_compensated",
            )
        } else {
            (
                "Stochastic pruning without area compensation",
                "The same, survivors left at their own size: the crown thins and lightens.",
                "lambda_uncompensated",
            )
        };
        out.push(Sweep {
            title: title.into(),
            about: about.into(),
            cost_names: vec!["leaves drawn", "render ms"],
            error_names: vec!["ΔE 4×4 blocks", "ΔE per pixel", "coverage change", "silhouette diff"],
            rows,
            series,
            log_x: true,
            id,
        });
    }
    Ok(out)
}
