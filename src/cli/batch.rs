//! `sylva batch`: every preset × seed, grown, meshed and exported in parallel, with a progress
//! line, a summary table and a JSON report. One failing item is reported and the rest complete.
//! `--shard I/N` takes items I, I+N, I+2N, … of the sorted list, so a scheduler (Slurm array
//! jobs, Kubernetes indexed jobs, GNU parallel) can spread a forest over many machines.

use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use clap::Args;
use rayon::prelude::*;
use serde::Serialize;

use super::Failure;
use super::export::{LodArgs, mesh_and_export};
use super::grow::load_with_overrides;
use crate::model::growth::grow;
use crate::model::seed::Seed;

/// Arguments of `sylva batch`.
#[derive(Debug, Args)]
pub struct BatchArgs {
    /// Preset files or folders (every `*.ron` inside, sorted).
    #[arg(long, num_args = 1.., required = true, value_name = "DIR|FILE")]
    pub presets: Vec<PathBuf>,
    /// Seeds: `A..B` (inclusive: `1..4` is 1, 2, 3, 4) or one seed.
    #[arg(long, value_name = "A..B", default_value = "1..1")]
    pub seeds: String,
    /// Folder for the exports and `batch.json` (created if missing).
    #[arg(long, value_name = "DIR")]
    pub out_dir: PathBuf,
    /// Items processed at once (default: all cores).
    #[arg(long, value_parser = clap::value_parser!(u16).range(1..=256))]
    pub jobs: Option<u16>,
    /// Take one share of the work: `I/N` runs items whose index mod N is I (0 ≤ I < N).
    #[arg(long, value_name = "I/N")]
    pub shard: Option<String>,
    /// Export format.
    #[arg(long, value_parser = ["glb", "gltf"], default_value = "glb")]
    pub format: String,
    /// Override a preset field in every preset (repeatable), as in `sylva grow`.
    #[arg(long = "set", value_name = "PATH=VALUE")]
    pub overrides: Vec<String>,
    /// Level-of-detail and view flags.
    #[command(flatten)]
    pub lod: LodArgs,
}

/// One row of the batch report.
#[derive(Clone, Debug, Serialize)]
pub struct BatchItem {
    /// Position in the full (unsharded) item list.
    pub index: usize,
    /// Preset file.
    pub preset: String,
    /// Seed.
    pub seed: u64,
    /// Output file (empty when the item failed before writing).
    pub file: String,
    /// Triangles per level of detail.
    pub triangles_per_lod: Vec<usize>,
    /// Leaves on the plant.
    pub leaves: usize,
    /// Wall-clock seconds for the item (grow, mesh, write).
    pub secs: f64,
    /// Skeleton hash (16 hex digits).
    pub hash: String,
    /// Bytes written.
    pub bytes: u64,
    /// Why the item failed, if it did.
    pub error: Option<String>,
}

/// The JSON written to the output folder.
#[derive(Debug, Serialize)]
pub struct BatchReport {
    /// Sylva version.
    pub sylva_version: &'static str,
    /// `I/N`, or `0/1` when unsharded.
    pub shard: String,
    /// Items in the full list (all shards).
    pub items_total: usize,
    /// Items this run processed.
    pub items: Vec<BatchItem>,
    /// How many failed.
    pub failed: usize,
    /// Wall-clock seconds for the whole run.
    pub secs: f64,
}

/// Parses `A..B` (inclusive) or `A`.
pub fn parse_seeds(text: &str) -> Result<Vec<u64>, Failure> {
    let bad = || {
        Failure::input(format!(
            "--seeds {text:?}: expected A..B (inclusive, A ≤ B) or one seed"
        ))
    };
    let (a, b) = match text.split_once("..") {
        Some((a, b)) => (
            a.trim().parse::<u64>().map_err(|_| bad())?,
            b.trim().parse::<u64>().map_err(|_| bad())?,
        ),
        None => {
            let a = text.trim().parse::<u64>().map_err(|_| bad())?;
            (a, a)
        }
    };
    if a > b || b - a >= 1_000_000 {
        return Err(bad());
    }
    Ok((a..=b).collect())
}

/// Parses `I/N` with 0 ≤ I < N.
pub fn parse_shard(text: &str) -> Result<(usize, usize), Failure> {
    let bad = || Failure::input(format!("--shard {text:?}: expected I/N with 0 ≤ I < N, e.g. 0/4"));
    let (i, n) = text.split_once('/').ok_or_else(bad)?;
    let (i, n) = (
        i.trim().parse::<usize>().map_err(|_| bad())?,
        n.trim().parse::<usize>().map_err(|_| bad())?,
    );
    if n == 0 || i >= n {
        return Err(bad());
    }
    Ok((i, n))
}

/// Preset files named by `paths`: files as given, folders expanded to their sorted `*.ron`.
pub fn expand_presets(paths: &[PathBuf]) -> Result<Vec<PathBuf>, Failure> {
    let mut out = Vec::new();
    for p in paths {
        if p.is_dir() {
            let entries =
                std::fs::read_dir(p).map_err(|e| Failure::input(format!("cannot list {}: {e}", p.display())))?;
            let mut found: Vec<PathBuf> = entries
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|f| f.extension().is_some_and(|x| x == "ron"))
                .collect();
            if found.is_empty() {
                return Err(Failure::input(format!("no *.ron presets in folder: {}", p.display())));
            }
            found.sort();
            out.extend(found);
        } else {
            out.push(p.clone());
        }
    }
    Ok(out)
}

/// Runs `sylva batch`.
pub fn run(a: &BatchArgs) -> Result<(), Failure> {
    let t0 = Instant::now();
    let seeds = parse_seeds(&a.seeds)?;
    let (shard, shards) = a.shard.as_deref().map(parse_shard).transpose()?.unwrap_or((0, 1));
    let view = a.lod.view()?;
    let presets = expand_presets(&a.presets)?;
    std::fs::create_dir_all(&a.out_dir)
        .map_err(|e| Failure::input(format!("cannot create the output folder: {e}: {}", a.out_dir.display())))?;
    let all: Vec<(usize, &PathBuf, u64)> = presets
        .iter()
        .flat_map(|p| seeds.iter().map(move |&s| (p, s)))
        .enumerate()
        .map(|(i, (p, s))| (i, p, s))
        .collect();
    let mine: Vec<_> = all.iter().filter(|(i, _, _)| i % shards == shard).collect();
    let done = AtomicUsize::new(0);
    let progress = Mutex::new(std::io::stderr());
    let tty = std::io::stderr().is_terminal();
    let work = || {
        mine.par_iter()
            .map(|&&(index, path, seed)| {
                let item = run_item(a, index, path, seed, view);
                let k = done.fetch_add(1, Ordering::Relaxed) + 1;
                if let Ok(mut err) = progress.lock() {
                    let status = item
                        .error
                        .as_deref()
                        .map_or("ok".to_string(), |e| format!("FAILED: {e}"));
                    if tty {
                        let width = 30;
                        let filled = k * width / mine.len().max(1);
                        let _ = write!(
                            err,
                            "\r[{}{}] {k}/{} {}",
                            "#".repeat(filled),
                            "-".repeat(width - filled),
                            mine.len(),
                            if item.error.is_some() {
                                "(a failure, see below)"
                            } else {
                                ""
                            }
                        );
                        if k == mine.len() {
                            let _ = writeln!(err);
                        }
                    } else {
                        let _ = writeln!(err, "[{k}/{}] {} seed {seed}: {status}", mine.len(), path.display());
                    }
                }
                item
            })
            .collect::<Vec<_>>()
    };
    let items = super::grow::with_threads(a.jobs, work)?;
    let failed = items.iter().filter(|i| i.error.is_some()).count();
    print_table(&items);
    let report = BatchReport {
        sylva_version: env!("CARGO_PKG_VERSION"),
        shard: format!("{shard}/{shards}"),
        items_total: all.len(),
        failed,
        items,
        secs: t0.elapsed().as_secs_f64(),
    };
    let name = if shards == 1 {
        "batch.json".to_string()
    } else {
        format!("batch-shard-{shard}-of-{shards}.json")
    };
    let json_path = a.out_dir.join(name);
    let json = serde_json::to_vec_pretty(&report).map_err(Failure::other)?;
    crate::model::atomic_write::write_atomically(&json_path, &json)
        .map_err(|(what, e)| Failure::other(format!("{what} failed: {e}: {}", json_path.display())))?;
    println!(
        "{} of {} items done in {:.2} s, {failed} failed; report: {}",
        report.items.len() - failed,
        report.items.len(),
        report.secs,
        json_path.display()
    );
    if failed > 0 {
        return Err(Failure::other(format!(
            "{failed} of {} items failed",
            report.items.len()
        )));
    }
    Ok(())
}

fn run_item(
    a: &BatchArgs,
    index: usize,
    path: &Path,
    seed: u64,
    view: Option<crate::model::lod::ViewSpec>,
) -> BatchItem {
    let t0 = Instant::now();
    let mut item = BatchItem {
        index,
        preset: path.display().to_string(),
        seed,
        file: String::new(),
        triangles_per_lod: Vec::new(),
        leaves: 0,
        secs: 0.0,
        hash: String::new(),
        bytes: 0,
        error: None,
    };
    let result = (|| -> Result<(), Failure> {
        let preset = a.lod.apply(&load_with_overrides(path, None, &a.overrides)?);
        let grown = grow(&preset, Seed(seed)).map_err(|e| Failure::input(format!("{e}: {}", path.display())))?;
        item.hash = format!("{:016x}", grown.skeleton.hash());
        let stem = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        let out = a.out_dir.join(format!("{stem}_seed{seed}.{}", a.format));
        let (_, export) = mesh_and_export(&grown.skeleton, &preset, path, Seed(seed), view, &out)?;
        item.file = export.out;
        item.triangles_per_lod = export.triangles_per_lod;
        item.leaves = export.leaves;
        item.bytes = export.bytes;
        Ok(())
    })();
    item.error = result.err().map(|f| f.message);
    item.secs = t0.elapsed().as_secs_f64();
    item
}

fn print_table(items: &[BatchItem]) {
    println!(
        "{:<36} {:>34} {:>8} {:>16}  status",
        "file", "triangles per LOD", "secs", "hash"
    );
    for i in items {
        let file = if i.file.is_empty() {
            format!("{} seed {}", i.preset, i.seed)
        } else {
            i.file.clone()
        };
        let tris = i
            .triangles_per_lod
            .iter()
            .map(|t| t.to_string())
            .collect::<Vec<_>>()
            .join("/");
        let status = i.error.as_deref().unwrap_or("ok");
        println!("{file:<36} {tris:>34} {:>8.3} {:>16}  {status}", i.secs, i.hash);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seeds_and_shards_parse() {
        assert_eq!(parse_seeds("1..4").unwrap(), vec![1, 2, 3, 4]);
        assert_eq!(parse_seeds("7").unwrap(), vec![7]);
        assert!(parse_seeds("4..1").is_err() && parse_seeds("a..b").is_err() && parse_seeds("").is_err());
        assert_eq!(parse_shard("1/4").unwrap(), (1, 4));
        assert!(parse_shard("4/4").is_err() && parse_shard("0/0").is_err() && parse_shard("x").is_err());
    }
}
