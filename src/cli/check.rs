//! `sylva check`: validate preset files and report every problem.

use std::path::PathBuf;

use clap::Args;

use super::Failure;
use crate::model::preset::Preset;

/// Arguments of `sylva check`.
#[derive(Debug, Args)]
pub struct CheckArgs {
    /// Preset files, or folders (every `*.ron` inside), to check.
    #[arg(required = true, value_name = "PRESET|DIR")]
    pub presets: Vec<PathBuf>,
}

/// Runs `sylva check`: one line per file; exit code 2 if any is invalid.
pub(crate) fn run(a: &CheckArgs) -> Result<(), Failure> {
    let mut bad = 0;
    // Folders expand to their presets; files are kept as given, so a missing one is reported
    // among the rest rather than stopping the check.
    let mut presets = Vec::new();
    for p in &a.presets {
        if p.is_dir() {
            presets.extend(super::batch::expand_presets(std::slice::from_ref(p))?);
        } else {
            presets.push(p.clone());
        }
    }
    for path in &presets {
        match Preset::load(path) {
            Ok(p) => println!("ok: {} ({})", path.display(), p.name),
            Err(e) => {
                bad += 1;
                println!("error: {e}");
            }
        }
    }
    if bad > 0 {
        let verb = if bad == 1 { "has" } else { "have" };
        Err(Failure::input(format!(
            "{bad} of {} presets {verb} problems",
            presets.len()
        )))
    } else {
        Ok(())
    }
}
