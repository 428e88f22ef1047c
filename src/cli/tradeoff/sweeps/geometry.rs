//! Geometry sweeps (bark only): chord tolerance, sides per ring, curve samples per internode,
//! twig cut-off. Cost: triangles, bytes, mesh time; error: image and surface distance.

use std::time::Instant;

use super::super::measure::{Scene, camera_for, diff, mesh_bytes};
use super::{Plan, Row, SURFACE_ERROR_NAMES, Sweep, first_columns, pick, surface_errors, vary};
use crate::model::growth::grow;
use crate::model::mesh::distance::surface_distance;
use crate::model::mesh::plant::build_plant_mesh;
use crate::model::preset::Preset;
use crate::model::seed::Seed;
use crate::render::RenderSettings;

/// A geometry knob: title, description, plot id and its (label, preset) variants, finest first.
type Knob = (&'static str, &'static str, &'static str, Vec<(String, Preset)>);

/// Chord tolerance, sides per ring, samples per internode and twig cut-off on one grown
/// `preset`, bark only (leaves hide what geometry changes). Errors are image differences and the
/// sampled Hausdorff and mean distance of the bark surface from the finest one's.
pub(crate) fn geometry(scene: &Scene, preset: &Preset, plan: Plan) -> Result<Vec<Sweep>, String> {
    let mut bare = preset.clone();
    bare.leaves.enabled = false;
    bare.lod.levels = 1;
    let grown = grow(&bare, Seed(bare.seed)).map_err(|e| e.to_string())?;
    let mut out = Vec::new();
    let knobs: Vec<Knob> = vec![
        (
            "Tubes: chord tolerance",
            "`geometry.chord_tolerance_m` (sets sides per ring and ring spacing); the reference is 0.25 mm. Bark only, full detail, camera framing the tree.",
            "tolerance",
            vary(
                &bare,
                pick(
                    plan,
                    &[0.00025f32, 0.0005, 0.001, 0.002, 0.004, 0.008, 0.016, 0.032],
                    &[0, 3, 7],
                ),
                |p, t| p.geometry.chord_tolerance_m = t,
                |p| format!("{:.2} mm", p.geometry.chord_tolerance_m * 1e3),
            ),
        ),
        (
            "Tubes: sides per ring",
            "`geometry.max_sides` (the most sides a ring of the thickest trunk gets; thinner axes take fewer, down to `geometry.min_sides`, as the chord tolerance asks); the reference is 64. Bark only, full detail.",
            "sides",
            vary(
                &bare,
                pick(plan, &[64u32, 32, 16, 12, 8, 6, 4], &[0, 2, 6]),
                |p, n| {
                    p.geometry.max_sides = n;
                    p.geometry.min_sides = p.geometry.min_sides.min(n);
                },
                |p| format!("{} sides", p.geometry.max_sides),
            ),
        ),
        (
            "Tubes: curve samples per internode",
            "`geometry.samples_per_internode` (where rings may go along the smoothed axis); the reference is 16.",
            "samples",
            vary(
                &bare,
                pick(plan, &[16u32, 8, 4, 2, 1], &[0, 2, 4]),
                |p, n| p.geometry.samples_per_internode = n,
                |p| format!("{} samples", p.geometry.samples_per_internode),
            ),
        ),
        (
            "Twig cut-off radius",
            "`geometry.min_radius_m`: axes thinner than this are left out; the reference keeps all.",
            "twig_cut",
            vary(
                &bare,
                pick(plan, &[0.0f32, 0.002, 0.004, 0.006, 0.01, 0.02, 0.04], &[0, 3, 6]),
                |p, r| p.geometry.min_radius_m = r,
                |p| format!("{:.1} mm", p.geometry.min_radius_m * 1e3),
            ),
        ),
    ];
    for (title, about, id, variants) in knobs {
        let mut meshes = Vec::new();
        for (label, p) in &variants {
            let t0 = Instant::now();
            let mesh = build_plant_mesh(&grown.skeleton, p, Seed(p.seed), None);
            meshes.push((label.clone(), p.clone(), mesh, t0.elapsed().as_secs_f64()));
        }
        let (_, p0, m0, _) = &meshes[0];
        let ref_draw = scene.upload(m0, p0, None);
        let camera = camera_for(&ref_draw);
        let full = RenderSettings::default();
        let (background, reference) = scene.baseline(&ref_draw, m0, p0, &camera, &full)?;
        let mut rows = Vec::new();
        for (label, p, mesh, secs) in &meshes {
            let draw = scene.upload(mesh, p, Some(&ref_draw));
            let img = scene.shot(&draw, &camera, &full, 1).map_err(|e| e.to_string())?.image;
            let d = diff(&img, &reference, &background);
            let bark = &mesh.lods[0].bark;
            let g = surface_distance(bark, &m0.lods[0].bark);
            rows.push(Row {
                setting: label.clone(),
                costs: vec![bark.triangle_count() as f64, mesh_bytes(bark) as f64 / 1e6, *secs],
                errors: surface_errors(&d, &g),
            });
        }
        out.push(Sweep {
            title: title.into(),
            about: about.into(),
            cost_names: vec!["triangles", "MB", "mesh s"],
            error_names: SURFACE_ERROR_NAMES.to_vec(),
            series: first_columns(id, &rows),
            rows,
            log_x: true,
            id,
        });
    }
    Ok(out)
}
