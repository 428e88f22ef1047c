//! What every command that grows a plant reads the same way: a preset file with `--iterations`
//! and `--set` applied and validated, and the `--threads` pool the work runs on.

use std::path::Path;

use super::Failure;
use crate::model::preset::{Preset, apply_override, validate};

/// Loads the preset and applies `--iterations` and `--set`, validating the result. Problems that
/// only the overrides introduced are blamed on the command line, not on the file.
pub(super) fn load_with_overrides(
    path: &Path,
    iterations: Option<u32>,
    overrides: &[String],
) -> Result<Preset, Failure> {
    with_overrides(Preset::load(path).map_err(Failure::input)?, path, iterations, overrides)
}

/// `preset` (loaded from `path`) with `--iterations` and `--set` applied and validated.
pub(super) fn with_overrides(
    mut preset: Preset,
    path: &Path,
    iterations: Option<u32>,
    overrides: &[String],
) -> Result<Preset, Failure> {
    for o in overrides {
        preset = apply_override(&preset, o).map_err(Failure::input)?;
    }
    if let Some(n) = iterations {
        preset.growth.iterations = n;
    }
    let problems = validate(&preset);
    if problems.is_empty() {
        return Ok(preset);
    }
    let list: Vec<String> = problems.iter().map(|p| p.to_string()).collect();
    Err(Failure::input(format!(
        "{} (set on the command line): {}",
        list.join("; "),
        path.display()
    )))
}

/// Runs `f` on a pool of `threads` workers (or the global pool).
pub(super) fn with_threads<T: Send>(threads: Option<u16>, f: impl FnOnce() -> T + Send) -> Result<T, Failure> {
    match threads {
        None => Ok(f()),
        Some(0) => Err(Failure::input("--threads must be at least 1")),
        Some(n) => {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(n as usize)
                .build()
                .map_err(Failure::other)?;
            Ok(pool.install(f))
        }
    }
}
