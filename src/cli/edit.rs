//! `sylva edit` (and `sylva` with no subcommand): the editor window.

use std::path::PathBuf;

use clap::Args;

use super::Failure;

/// Arguments of `sylva edit`.
#[derive(Debug, Args)]
pub struct EditArgs {
    /// Preset or scene file to open (a scene names its ground: `ground_half_size_m`).
    #[arg(conflicts_with_all = ["preset", "scene"])]
    pub file: Option<PathBuf>,
    /// Preset to open (default: presets/english_oak.ron when present, else the built-in default).
    #[arg(long, conflicts_with = "scene")]
    pub preset: Option<PathBuf>,
    /// Scene file to open instead of a preset (scenes/*.ron).
    #[arg(long)]
    pub scene: Option<PathBuf>,
    /// Folder the preset browser lists.
    #[arg(long, default_value = DEFAULT_PRESETS_DIR)]
    pub presets_dir: PathBuf,
    /// Measure frame times for N frames idle, N orbiting, then orbiting while the tree regrows
    /// (to 2.5× its iterations, at most 10 more, at least 90); print the report and quit.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(10..=100_000))]
    pub bench_frames: Option<u32>,
    /// Iterations the benchmark's regrowth grows to (with --bench-frames).
    #[arg(long, value_name = "N", requires = "bench_frames", value_parser = clap::value_parser!(u32).range(1..=100_000))]
    pub bench_regrow_iterations: Option<u32>,
    /// Fraction of the viewport's pixels rendered, 0.25–1 (default 1, or 0.5 on a software
    /// adapter such as lavapipe).
    #[arg(long, value_name = "SCALE")]
    pub resolution: Option<f32>,
}

/// The folder the preset browser lists unless `--presets-dir` says otherwise.
pub(crate) const DEFAULT_PRESETS_DIR: &str = "presets";

impl Default for EditArgs {
    fn default() -> Self {
        Self {
            file: None,
            preset: None,
            scene: None,
            presets_dir: DEFAULT_PRESETS_DIR.into(),
            bench_frames: None,
            bench_regrow_iterations: None,
            resolution: None,
        }
    }
}

/// Runs the editor until its window closes.
pub(crate) fn run(a: &EditArgs) -> Result<(), Failure> {
    if let Some(r) = a.resolution {
        super::check_range("--resolution", r as f64, 0.25, 1.0)?;
    }
    let (mut preset, mut scene) = (a.preset.clone(), a.scene.clone());
    if let Some(f) = &a.file {
        if crate::app::scene_doc::is_scene_file(f) {
            scene = Some(f.clone());
        } else {
            preset = Some(f.clone());
        }
    }
    if let Some(p) = &preset {
        // Fail on the command line, before a window opens, for a file that cannot be read.
        crate::model::preset::Preset::load(p).map_err(Failure::input)?;
    }
    if let Some(s) = &scene {
        crate::model::scene::Scene::load(s).map_err(Failure::input)?;
    }
    crate::app::run(crate::app::EditorOptions {
        preset,
        scene,
        presets_dir: a.presets_dir.clone(),
        bench_frames: a.bench_frames,
        bench_regrow_iterations: a.bench_regrow_iterations,
        resolution_scale: a.resolution,
    })
    .map_err(Failure::other)
}
