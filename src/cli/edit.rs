//! `sylva edit` (and `sylva` with no subcommand): the editor window.

use std::path::PathBuf;

use clap::Args;

use super::Failure;

/// Arguments of `sylva edit`.
#[derive(Debug, Default, Args)]
pub struct EditArgs {
    /// Preset to open (default: presets/oak.ron when present, else the built-in default).
    #[arg(long)]
    pub preset: Option<PathBuf>,
    /// Folder the preset browser lists.
    #[arg(long, default_value = "presets")]
    pub presets_dir: PathBuf,
    /// Measure frame times for N frames orbiting idle, then while a tree twice as old regrows;
    /// print the report and quit.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(10..=100_000))]
    pub bench_frames: Option<u32>,
    /// Fraction of the viewport's pixels rendered, 0.25–1 (default 1, or 0.5 on a software
    /// adapter such as lavapipe).
    #[arg(long, value_name = "SCALE")]
    pub resolution: Option<f32>,
}

/// Runs the editor until its window closes.
pub fn run(a: &EditArgs) -> Result<(), Failure> {
    if let Some(r) = a.resolution {
        super::check_range("--resolution", r as f64, 0.25, 1.0)?;
    }
    if let Some(p) = &a.preset {
        // Fail on the command line, before a window opens, for a file that cannot be read.
        crate::model::preset::Preset::load(p).map_err(Failure::input)?;
    }
    crate::app::run(crate::app::EditorOptions {
        preset: a.preset.clone(),
        presets_dir: if a.presets_dir.as_os_str().is_empty() {
            PathBuf::from("presets")
        } else {
            a.presets_dir.clone()
        },
        bench_frames: a.bench_frames,
        resolution_scale: a.resolution,
    })
    .map_err(Failure::other)
}
