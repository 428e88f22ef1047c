//! Twig area compensation: a level that cuts twigs, with its kept tubes thickened to carry the
//! cut twigs' bark area or not, at several on-screen sizes, measured as the error-budget fit
//! measures.

use super::super::measure::{Scene, diff};
use super::super::plot::Series;
use super::{Plan, Row, Sweep, pick};
use crate::model::growth::grow;
use crate::model::lod::ViewSpec;
use crate::model::lod::twigs::compensate_twigs;
use crate::model::mesh::axes::decompose;
use crate::model::mesh::plant::build_plant_mesh;
use crate::model::preset::Preset;
use crate::model::seed::Seed;
use crate::render::budget::{as_exported, measuring_camera};

/// `lod.full_detail_height_px` of every variant, as a multiple of the plant's height at the view:
/// the fit's first step below full detail but one (λ 0.85), so nearly every leaf is there and
/// the bark is what differs.
const LEAF_MULTIPLE: f32 = 1.25;

/// Compensation off, and on with three thickening limits (`lod.twig_max_thickening`; the
/// default first).
const VARIANTS: [(bool, f32); 4] = [(false, 1.0), (true, 3.0), (true, 2.0), (true, 100.0)];

/// Twig area compensation off and on (three thickening limits) for twig cuts of a fraction of a
/// pixel and more, the plant 150, 60 and 30 px tall on a 720 px screen: the level the export
/// writes for the view, as written, against every leaf and twig (the error-budget fit's
/// measure and camera).
pub(crate) fn twig_compensation(scene: &Scene, preset: &Preset, plan: Plan) -> Result<Vec<Sweep>, String> {
    let off = &scene.offscreen;
    let seed = Seed(preset.seed);
    let grown = grow(preset, seed).map_err(|e| e.to_string())?;
    let full = build_plant_mesh(&grown.skeleton, preset, seed, None);
    let reference_draw = off.upload(&full, preset);
    let axes = decompose(&grown.skeleton);
    let chains: Vec<&[u32]> = axes.iter().map(|a| a.internodes.as_slice()).collect();
    let full_bark = full.lods.first().map_or(0, |l| l.bark.triangle_count()) as f64;
    let full_triangles = full.lods.first().map_or(0, |l| l.triangle_count()) as f64;
    let extent_m = grown.skeleton.stats().extent_m();
    let fov = 45f32.to_radians();
    let screen_px = 720.0;
    let sizes = pick(plan, &[150.0f32, 60.0, 30.0], &[0, 2]);
    let cuts = pick(plan, &[0.05f32, 0.1, 0.25, 1.0], &[2]);
    let variants = pick(plan, &VARIANTS, &[0, 1]);
    let mut rows = Vec::new();
    let mut series: Vec<Series> = variants
        .iter()
        .map(|&(on, limit)| Series {
            label: label(on, limit),
            points: Vec::new(),
        })
        .collect();
    for &px in &sizes {
        let view = ViewSpec {
            distance_m: extent_m / (2.0 * (0.5 * fov).tan()) * screen_px / px,
            screen_height_px: screen_px,
            fov_y_rad: fov,
        };
        let (camera, size) = measuring_camera(reference_draw.centre_m, &view);
        let (reference, _) = off
            .render(&reference_draw, &camera, size, size, &as_exported())
            .map_err(|e| e.to_string())?;
        let background = off
            .render_without_plant(&full, preset, &reference_draw, &camera, size, size)
            .map_err(|e| e.to_string())?;
        rows.push(Row {
            setting: format!("{px:.0} px ({:.0} m): full detail, the reference", view.distance_m),
            costs: vec![full_bark, full_triangles],
            errors: vec![0.0; 4],
        });
        for &cut in &cuts {
            for (k, &(on, limit)) in variants.iter().enumerate() {
                let mut p = preset.clone();
                p.lod.levels = 1;
                p.lod.full_detail_height_px = (LEAF_MULTIPLE * px).clamp(1.0, 100_000.0);
                p.lod.twig_cut_px = cut;
                p.lod.twig_area_compensation = on;
                p.lod.twig_max_thickening = limit;
                let level = build_plant_mesh(&grown.skeleton, &p, seed, Some(view)).level_as_exported(0);
                let draw = off.upload(&level, &p).with_bounds_of(&reference_draw);
                let (img, _) = off
                    .render(&draw, &camera, size, size, &as_exported())
                    .map_err(|e| e.to_string())?;
                let d = diff(&img, &reference, &background);
                let lod = &level.lods[0];
                // Without compensation all the cut twigs' area is lost (a limit of 1 keeps radii).
                let areas = lod.twig_areas.unwrap_or_else(|| {
                    let limit = if on { limit } else { 1.0 };
                    let cut_m = lod.level.cut_radius_m;
                    compensate_twigs(&grown.skeleton, &chains, p.geometry.min_radius_m, cut_m, limit).areas
                });
                let lost = 100.0 * (areas.full_m2 - areas.level_m2) / areas.full_m2.max(1e-12);
                rows.push(Row {
                    setting: format!(
                        "{px:.0} px ({:.0} m), twig cut {cut} px: {}",
                        view.distance_m,
                        label(on, limit)
                    ),
                    costs: vec![lod.bark.triangle_count() as f64, lod.triangle_count() as f64],
                    errors: vec![
                        d.block_delta_e as f64,
                        d.mean_delta_e as f64,
                        (d.coverage - d.coverage_reference) as f64 / (d.coverage_reference as f64).max(1e-9),
                        lost,
                    ],
                });
                series[k]
                    .points
                    .push((lod.bark.triangle_count().max(1) as f64, d.block_delta_e as f64));
            }
        }
    }
    Ok(vec![Sweep {
        title: "Twig area compensation".into(),
        about: format!(
            "A level that leaves out the twigs thinner than `lod.twig_cut_px` pixels, with `lod.twig_area_compensation` off or on: on, each kept internode thickens to carry the projected bark area (2·r·length) of the twigs it lost, radii pooled so they never grow toward a tip, a lateral no thicker than its parent and no tube past `lod.twig_max_thickening` times its own radius (the area those caps cut off is *bark area lost*, against full detail's; off, all of the cut twigs' area is lost; the first row of each size is full detail, the reference). The plant 150, 60 and 30 px tall on a 720 px screen, leaves pruned as for {LEAF_MULTIPLE}× that size (λ 0.85); the level is rendered exactly as the export writes it against every leaf and twig, with the error-budget fit's camera and measure."
        ),
        cost_names: vec!["bark triangles", "triangles"],
        error_names: vec!["ΔE 4×4 blocks", "ΔE per pixel", "coverage change", "bark area lost %"],
        rows,
        series,
        log_x: true,
        id: "twig_compensation",
    }])
}

/// A variant's name.
fn label(on: bool, limit: f32) -> String {
    if on {
        format!("compensated, at most {limit}×")
    } else {
        "not compensated".into()
    }
}
