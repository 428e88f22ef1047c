//! Rendering sweeps: shadow-map size and MSAA samples.

use super::super::measure::{Scene, camera_for, diff};
use super::{Plan, Row, Sweep, first_columns, pick};
use crate::model::growth::grow;
use crate::model::mesh::plant::{PlantMesh, build_plant_mesh};
use crate::model::preset::Preset;
use crate::model::seed::Seed;
use crate::render::RenderSettings;
use crate::render::renderer::DEFAULT_SHADOW_MAP_PX;
use crate::render::target::MSAA_SAMPLES;

/// One rendering knob: each of `scenes` (label, scene) renders the same full-detail plant; the
/// first is the reference.
fn render_sweep(
    scenes: Vec<(String, Scene)>,
    mesh: &PlantMesh,
    preset: &Preset,
) -> Result<Vec<(String, f64, crate::model::image_diff::ImageDiff)>, String> {
    let mut shots = Vec::new();
    let mut background = None;
    for (label, scene) in &scenes {
        let draw = scene.upload(mesh, preset, None);
        let camera = camera_for(&draw);
        if background.is_none() {
            background = Some(
                scene
                    .background(&draw, mesh, preset, &camera)
                    .map_err(|e| e.to_string())?,
            );
        }
        let s = scene
            .shot(&draw, &camera, &RenderSettings::default(), 3)
            .map_err(|e| e.to_string())?;
        shots.push((label.clone(), s));
    }
    let background = background.ok_or("no settings to sweep")?;
    let reference = shots[0].1.image.clone();
    Ok(shots
        .into_iter()
        .map(|(label, s)| {
            let d = diff(&s.image, &reference, &background);
            (label, s.ms, d)
        })
        .collect())
}

/// Shadow-map resolution and MSAA samples against the highest setting of each.
pub(crate) fn rendering(size_px: u32, preset: &Preset, plan: Plan) -> Result<Vec<Sweep>, String> {
    let grown = grow(preset, Seed(preset.seed)).map_err(|e| e.to_string())?;
    let mesh = build_plant_mesh(&grown.skeleton, preset, Seed(preset.seed), None);
    let scene = |shadow: u32, samples: u32| Scene::with_samples(size_px, shadow, samples).map_err(|e| e.to_string());
    let mut shadow_scenes = Vec::new();
    for px in pick(plan, &[4096u32, 2048, 1024, 512, 256], &[0, 2, 4]) {
        shadow_scenes.push((format!("{px}² shadow map"), scene(px, MSAA_SAMPLES)?));
    }
    let mut msaa_scenes = Vec::new();
    for n in crate::render::offscreen::SUPPORTED_SAMPLES.iter().rev() {
        msaa_scenes.push((format!("{n}× MSAA"), scene(DEFAULT_SHADOW_MAP_PX, *n)?));
    }
    let knobs = [
        (
            "Shadow map size",
            "The sun's shadow map (`PlantRenderer::new`'s `shadow_map_px`); the reference is 4096². Full detail, one frame including read-back, fastest of 3.",
            "shadow_map",
            shadow_scenes,
        ),
        (
            "MSAA samples",
            "Samples per pixel of the main pass (`PlantRenderer::with_samples`; the renderer's default is 4, with alpha to coverage on the leaf cut-outs; one sample alpha-tests them). The reference is 4× — every WebGPU device supports 1 and 4. Full detail, one frame including read-back, fastest of 3.",
            "msaa",
            msaa_scenes,
        ),
    ];
    let mut out = Vec::new();
    for (title, about, id, scenes) in knobs {
        let rows: Vec<Row> = render_sweep(scenes, &mesh, preset)?
            .into_iter()
            .map(|(setting, ms, d)| Row {
                setting,
                costs: vec![ms],
                errors: vec![d.mean_delta_e as f64, d.p95_delta_e as f64, d.block_delta_e as f64],
            })
            .collect();
        out.push(Sweep {
            title: title.into(),
            about: about.into(),
            cost_names: vec!["render ms"],
            error_names: vec!["ΔE mean", "ΔE p95", "ΔE 4×4 blocks"],
            series: first_columns(id, &rows),
            rows,
            log_x: false,
            id,
        });
    }
    Ok(out)
}
