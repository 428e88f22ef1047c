//! `sylva tradeoff`: sweeps every knob that trades cost for accuracy — growth (voxel size,
//! shade depth, iterations, marker density, perception radius), geometry (chord tolerance, curve
//! samples, twig cut-off), leaves (kept fraction λ with and without area compensation, at four
//! distances), twig area compensation (off and on, at three sizes), the impostor against the mesh levels (three sizes, atlas sizes and views), rendering (shadow-map size) and the export's vertex encoding (f32 or
//! `--quantize`) — measures both sides against the finest setting, shows what the error-budget
//! fit chooses for a few views, and writes a markdown report with one cost-against-error plot
//! per knob.

mod measure;
mod plot;
mod report;
mod sweeps;

use std::path::PathBuf;
use std::time::Instant;

use clap::Args;

use super::Failure;
use crate::model::preset::Preset;

/// Arguments of `sylva tradeoff`.
#[derive(Debug, Args)]
pub struct TradeoffArgs {
    /// Preset for the shadow-propagation, geometry, leaf, rendering and vertex-encoding sweeps (default: the small
    /// test oak, which every sweep grows and renders many times; a mature species works too,
    /// only slower).
    #[arg(long, default_value = "tests/fixtures/presets/oak.ron")]
    pub preset: PathBuf,
    /// Space-colonisation preset for the marker sweeps.
    #[arg(long, default_value = "tests/fixtures/presets/topiary.ron")]
    pub markers_preset: PathBuf,
    /// Folder the report (README.md and the plots) is written to; created if missing.
    #[arg(long, default_value = "docs/tradeoff")]
    pub out_dir: PathBuf,
    /// Side of the square renders (px), 64–2048.
    #[arg(long, default_value_t = 320, value_parser = clap::value_parser!(u32).range(64..=2048))]
    pub size: u32,
    /// Error budget (ΔE) of the "model only what a scene requires" section, 0.1–100.
    #[arg(long, default_value_t = 3.0)]
    pub error_budget: f32,
    /// Three settings per knob and two distances (for tests and a first look).
    #[arg(long)]
    pub quick: bool,
    /// Run only these steps (comma-separated: growth, geometry, leaves, twigs, impostor,
    /// rendering, export, scene-fits); the report holds only their sweeps.
    #[arg(long, value_delimiter = ',', value_parser = STEPS)]
    pub only: Vec<String>,
}

/// The steps of the report, in its order.
const STEPS: [&str; 8] = [
    "growth",
    "geometry",
    "leaves",
    "twigs",
    "impostor",
    "rendering",
    "export",
    "scene-fits",
];

/// Runs `sylva tradeoff`.
pub(crate) fn run(a: &TradeoffArgs) -> Result<(), Failure> {
    super::check_range("--error-budget", a.error_budget as f64, 0.1, 100.0)?;
    let preset = Preset::load(&a.preset).map_err(Failure::input)?;
    let markers = Preset::load(&a.markers_preset).map_err(Failure::input)?;
    if markers.environment.kind != crate::model::preset::EnvironmentKind::SpaceColonisation {
        return Err(Failure::input(format!(
            "--markers-preset must use environment.kind = SpaceColonisation: {}",
            a.markers_preset.display()
        )));
    }
    if a.out_dir.exists() && !a.out_dir.is_dir() {
        return Err(Failure::input(format!(
            "--out-dir is a file, not a folder: {}",
            a.out_dir.display()
        )));
    }
    std::fs::create_dir_all(&a.out_dir)
        .map_err(|e| Failure::input(format!("cannot create --out-dir: {e}: {}", a.out_dir.display())))?;
    let t0 = Instant::now();
    let plan = sweeps::Plan { quick: a.quick };
    let scene = measure::Scene::new(a.size, crate::render::renderer::DEFAULT_SHADOW_MAP_PX)
        .map_err(|e| Failure::other(super::render_failure(e).message))?;
    let adapter = scene.offscreen.gpu.adapter_info.name.clone();
    let mut all = Vec::new();
    type Step<'a> = Box<dyn Fn() -> Result<Vec<sweeps::Sweep>, String> + 'a>;
    let fit_presets = [preset.clone(), markers.clone()];
    let steps: [(&str, Step); 8] = [
        ("growth", Box::new(|| sweeps::growth(&scene, &preset, &markers, plan))),
        ("geometry", Box::new(|| sweeps::geometry(&scene, &preset, plan))),
        ("leaves", Box::new(|| sweeps::leaves(&scene, &preset, plan))),
        ("twigs", Box::new(|| sweeps::twig_compensation(&scene, &preset, plan))),
        ("impostor", Box::new(|| sweeps::impostors(&scene, &preset, plan))),
        ("rendering", Box::new(|| sweeps::rendering(a.size, &preset, plan))),
        ("export", Box::new(|| sweeps::vertex_encoding(&scene, &preset, plan))),
        (
            "scene-fits",
            Box::new(|| sweeps::scene_fits(&scene, &fit_presets, a.error_budget, plan)),
        ),
    ];
    for (name, step) in steps {
        debug_assert!(STEPS.contains(&name));
        if !a.only.is_empty() && !a.only.iter().any(|o| o == name) {
            continue;
        }
        let ts = Instant::now();
        let done = step().map_err(Failure::other)?;
        eprintln!("{name}: {} sweeps in {:.1} s", done.len(), ts.elapsed().as_secs_f64());
        all.extend(done);
    }
    let context = report::Context {
        command: std::env::args().collect::<Vec<_>>().join(" "),
        preset: a.preset.display().to_string(),
        markers_preset: a.markers_preset.display().to_string(),
        adapter,
        size_px: a.size,
        total_secs: t0.elapsed().as_secs_f64(),
    };
    let written = report::write(&a.out_dir, &all, &context).map_err(Failure::other)?;
    println!(
        "wrote {} ({} sweeps, {:.0} s)",
        written.display(),
        all.len(),
        context.total_secs
    );
    Ok(())
}
