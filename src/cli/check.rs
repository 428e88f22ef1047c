//! `sylva check`: validate preset files and report every problem.

use std::path::PathBuf;

use clap::Args;

use super::Failure;
use crate::model::preset::Preset;

/// Arguments of `sylva check`.
#[derive(Debug, Args)]
pub struct CheckArgs {
    /// Preset files to check.
    #[arg(required = true)]
    pub presets: Vec<PathBuf>,
}

/// Runs `sylva check`: one line per file; exit code 2 if any is invalid.
pub fn run(a: &CheckArgs) -> Result<(), Failure> {
    let mut bad = 0;
    for path in &a.presets {
        match Preset::load(path) {
            Ok(p) => println!("ok: {} ({})", path.display(), p.name),
            Err(e) => {
                bad += 1;
                println!("error: {e}");
            }
        }
    }
    if bad > 0 {
        Err(Failure::input(format!(
            "{bad} of {} presets have problems",
            a.presets.len()
        )))
    } else {
        Ok(())
    }
}
