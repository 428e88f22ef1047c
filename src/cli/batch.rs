//! `sylva batch`: every preset × seed, grown, meshed and exported in parallel, with a progress
//! line, a summary table and a JSON report. One failing item is reported and the rest complete.
//! `--shard I/N` takes items I, I+N, I+2N, … of the sorted list, so a scheduler (Slurm array
//! jobs, Kubernetes indexed jobs, GNU parallel) can spread a forest over many machines.
//! `--scene FILE` batches a scene instead ([`scene`]): whole, or tile by tile.

mod scene;

use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use clap::Args;
use serde::Serialize;

use super::Failure;
use super::export::LodArgs;
use super::preset_input::with_overrides;
use crate::model::export::Origin;
use crate::model::growth::grow;
use crate::model::mesh::plant::ImpostorBake;
use crate::model::preset::Preset;
use crate::model::seed::Seed;

/// Arguments of `sylva batch`.
#[derive(Debug, Args)]
pub struct BatchArgs {
    /// Preset files or folders (every `*.ron` inside, sorted).
    #[arg(long, num_args = 1.., required_unless_present = "scene", value_name = "DIR|FILE")]
    pub presets: Vec<PathBuf>,
    /// A scene file to grow and export in place of presets: as one item (one `.glb`), or with
    /// --tiles tile by tile.
    #[arg(long, value_name = "FILE", conflicts_with_all = ["presets", "seeds", "jobs"])]
    pub scene: Option<PathBuf>,
    /// With --scene: one item per tile of the scene's `tiles` (each grown with the plants
    /// within its margin, written as `<scene>_tile_<column>_<row>.glb`).
    #[arg(long, requires = "scene")]
    pub tiles: bool,
    /// With --tiles: the tiles' side (m), in place of the scene file's `tiles.size_m`.
    #[arg(long, requires = "tiles", value_name = "M", allow_hyphen_values = true)]
    pub tile_size_m: Option<f32>,
    /// With --tiles: how far beyond its edges (m) a tile grows its neighbours' plants, in place
    /// of the scene file's `tiles.margin_m`.
    #[arg(long, requires = "tiles", value_name = "M", allow_hyphen_values = true)]
    pub tile_margin_m: Option<f32>,
    /// With --scene: worker threads for growth and meshing (default: one per core); the files
    /// are the same bytes for any count.
    #[arg(long, requires = "scene")]
    pub threads: Option<u16>,
    /// Seeds: `A..B` (inclusive: `1..4` is 1, 2, 3, 4) or one seed.
    #[arg(long, value_name = "A..B", default_value = "1..1", allow_hyphen_values = true)]
    pub seeds: String,
    /// Folder for the exports and `batch.json` (created if missing).
    #[arg(long, value_name = "DIR")]
    pub out_dir: PathBuf,
    /// Items in progress at once (default: the number of cores); each item's growth and meshing
    /// use every core regardless.
    #[arg(long, value_parser = clap::value_parser!(u16).range(1..=256))]
    pub jobs: Option<u16>,
    /// Take one share of the work: `I/N` runs items whose index mod N is I (0 ≤ I < N).
    #[arg(long, value_name = "I/N", allow_hyphen_values = true)]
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
pub(crate) struct BatchItem {
    /// Position in the full (unsharded) item list.
    pub index: usize,
    /// Preset file.
    pub preset: String,
    /// The seed it was grown with.
    pub seed: u64,
    /// Output file (empty when the item failed before writing; the manifest for
    /// `--lod-layout files`).
    pub file: String,
    /// Every file written (one, or one per level and the manifest).
    pub files: Vec<String>,
    /// Triangles per level of detail.
    pub triangles_per_lod: Vec<usize>,
    /// Leaves on the plant.
    pub leaves: usize,
    /// Wall-clock seconds for the item (grow, mesh, write).
    pub secs: f64,
    /// Skeleton hash (16 hex digits).
    pub hash: String,
    /// Bytes written (all files together).
    pub bytes: u64,
    /// What each level leaves out against full detail.
    pub left_out: Vec<String>,
    /// Why the item failed, if it did.
    pub error: Option<String>,
}

impl BatchItem {
    /// An item that has not run yet.
    fn empty(index: usize, path: &Path, seed: u64) -> Self {
        Self {
            index,
            preset: path.display().to_string(),
            seed,
            file: String::new(),
            files: Vec::new(),
            triangles_per_lod: Vec::new(),
            leaves: 0,
            secs: 0.0,
            hash: String::new(),
            bytes: 0,
            left_out: Vec::new(),
            error: None,
        }
    }
}

/// The JSON written to the output folder.
#[derive(Debug, Serialize)]
pub(crate) struct BatchReport {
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
pub(crate) fn parse_seeds(text: &str) -> Result<Vec<u64>, Failure> {
    let bad = || {
        Failure::input(format!(
            "--seeds {text:?}: expected A..B (inclusive, A ≤ B, at most 1,000,000 seeds) or one seed"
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
pub(crate) fn parse_shard(text: &str) -> Result<(usize, usize), Failure> {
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
pub(crate) fn expand_presets(paths: &[PathBuf]) -> Result<Vec<PathBuf>, Failure> {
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
        } else if p.is_file() {
            out.push(p.clone());
        } else {
            return Err(Failure::input(format!(
                "no such preset file or folder: {}",
                p.display()
            )));
        }
    }
    Ok(out)
}

/// Runs `sylva batch`.
pub(crate) fn run(a: &BatchArgs) -> Result<(), Failure> {
    if let Some(scene) = &a.scene {
        return scene::run(a, scene);
    }
    let t0 = Instant::now();
    let seeds = parse_seeds(&a.seeds)?;
    let (shard, shards) = a.shard.as_deref().map(parse_shard).transpose()?.unwrap_or((0, 1));
    let view = a.lod.view()?;
    let presets = expand_presets(&a.presets)?;
    check_distinct_names(&presets)?;
    let loaded = load_presets(a, &presets)?;
    // One device bakes every item's impostor (one bake at a time), opened only when asked for.
    let wants_impostor = loaded.iter().any(|p| {
        p.as_ref()
            .is_ok_and(|p| p.lod.impostor != crate::model::preset::ImpostorKind::Off)
    });
    let baker = super::export::impostor_baker(wants_impostor)?;
    let baker = baker.as_deref();
    std::fs::create_dir_all(&a.out_dir)
        .map_err(|e| Failure::input(format!("cannot create the output folder: {e}: {}", a.out_dir.display())))?;
    let all: Vec<Item> = presets
        .iter()
        .zip(&loaded)
        .flat_map(|(path, preset)| seeds.iter().map(move |&seed| (path, preset, seed)))
        .enumerate()
        .map(|(index, (path, preset, seed))| Item {
            index,
            path,
            preset,
            seed,
        })
        .collect();
    let mine: Vec<&Item> = all.iter().filter(|item| item.index % shards == shard).collect();
    // `--jobs` workers take items in order, so at most that many plants are in memory at once;
    // each item's own growth and meshing still use every core (the global rayon pool).
    let jobs = a
        .jobs
        .map(usize::from)
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
        .clamp(1, mine.len().max(1));
    let next = AtomicUsize::new(0);
    let done = AtomicUsize::new(0);
    let results: Mutex<Vec<Option<BatchItem>>> = Mutex::new(vec![None; mine.len()]);
    let progress = Progress::new(mine.len());
    std::thread::scope(|scope| {
        for w in 0..jobs {
            let (next, done, results, progress, mine) = (&next, &done, &results, &progress, &mine);
            let worker = move || {
                loop {
                    let k = next.fetch_add(1, Ordering::Relaxed);
                    let Some(&job) = mine.get(k) else {
                        break;
                    };
                    let item = run_item_guarded(a, job, view, baker);
                    progress.report(done.fetch_add(1, Ordering::Relaxed) + 1, job.path, job.seed, &item);
                    if let Ok(mut r) = results.lock() {
                        r[k] = Some(item);
                    }
                }
            };
            let spawned = std::thread::Builder::new()
                .name(format!("sylva-batch-{w}"))
                .spawn_scoped(scope, worker);
            // Workers already running drain the queue; only having none at all is fatal.
            if let Err(e) = spawned {
                if w == 0 {
                    return Err(Failure::other(format!("cannot start a batch worker: {e}")));
                }
                break;
            }
        }
        Ok::<(), Failure>(())
    })?;
    progress.finish();
    let items: Vec<BatchItem> = results
        .into_inner()
        .map_err(|_| Failure::other("a batch worker failed"))?
        .into_iter()
        .flatten()
        .collect();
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
    finish(
        &a.out_dir,
        (shard, shards),
        &report,
        "items",
        report.items.len(),
        failed,
        report.secs,
    )
}

/// Writes a batch's `report` ([`write_report`]), prints its one-line outcome (`done` `what` in
/// `secs`, `failed` of them failed) and fails the run when any did.
pub(super) fn finish<R: Serialize>(
    out_dir: &Path,
    shard: (usize, usize),
    report: &R,
    what: &str,
    done: usize,
    failed: usize,
    secs: f64,
) -> Result<(), Failure> {
    let json_path = write_report(out_dir, shard, report)?;
    println!(
        "{} of {done} {what} done in {secs:.2} s, {failed} failed; report: {}",
        done - failed,
        json_path.display()
    );
    if failed > 0 {
        return Err(Failure::other(format!("{failed} of {done} {what} failed")));
    }
    Ok(())
}

/// Writes `report` as `batch.json` in `out_dir` (`batch-shard-I-of-N.json` for shard I of N),
/// atomically; returns its path.
fn write_report(out_dir: &Path, (shard, shards): (usize, usize), report: &impl Serialize) -> Result<PathBuf, Failure> {
    let name = if shards == 1 {
        "batch.json".to_string()
    } else {
        format!("batch-shard-{shard}-of-{shards}.json")
    };
    let json_path = out_dir.join(name);
    let json = serde_json::to_vec_pretty(report).map_err(Failure::other)?;
    crate::model::atomic_write::write_atomically(&json_path, &json)
        .map_err(|(what, e)| Failure::other(format!("{what} failed: {e}: {}", json_path.display())))?;
    Ok(json_path)
}

/// Progress on stderr: indicatif's bar on a terminal, one line per finished item otherwise (logs
/// and pipes keep a record of every item; a bar would only print control characters there).
enum Progress {
    /// A bar, with the item that finished last as its message.
    Bar(indicatif::ProgressBar),
    /// `[k/n] file seed S: ok` lines.
    Lines {
        total: usize,
        stderr: Mutex<std::io::Stderr>,
    },
}

impl Progress {
    fn new(total: usize) -> Self {
        if std::io::stderr().is_terminal() {
            let style = indicatif::ProgressStyle::with_template("[{bar:30}] {pos}/{len} {msg} (ETA {eta})")
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
                .progress_chars("#>-");
            let bar = indicatif::ProgressBar::new(total as u64).with_style(style);
            Progress::Bar(bar)
        } else {
            Progress::Lines {
                total,
                stderr: Mutex::new(std::io::stderr()),
            }
        }
    }

    fn report(&self, k: usize, path: &Path, seed: u64, item: &BatchItem) {
        match self {
            Progress::Bar(bar) => {
                let status = if item.error.is_some() {
                    "FAILED (see the table)"
                } else {
                    "ok"
                };
                bar.set_message(format!("{} seed {seed}: {status}", path.display()));
                bar.inc(1);
            }
            Progress::Lines { total, stderr } => {
                let Ok(mut err) = stderr.lock() else { return };
                let status = item
                    .error
                    .as_deref()
                    .map_or("ok".to_string(), |e| format!("FAILED: {e}"));
                let _ = writeln!(err, "[{k}/{total}] {} seed {seed}: {status}", path.display());
            }
        }
    }

    /// Clears the bar: the table that follows lists every item.
    fn finish(&self) {
        if let Progress::Bar(bar) = self {
            bar.finish_and_clear();
        }
    }
}

/// Every preset read once, with `--set` and `--lods` applied: the preset, or the message its
/// items report when the file does not load. A bad `--set` on a preset that loads stops the run
/// (exit code 2) instead of failing item after item.
fn load_presets(a: &BatchArgs, presets: &[PathBuf]) -> Result<Vec<Result<Preset, String>>, Failure> {
    presets
        .iter()
        .map(|path| match Preset::load(path) {
            Err(e) => Ok(Err(e.to_string())),
            Ok(p) => with_overrides(p, path, None, &a.overrides).map(|p| Ok(a.lod.apply(&p))),
        })
        .collect()
}

/// Output files are named by preset file stem: two presets with the same stem would overwrite
/// each other's files.
fn check_distinct_names(presets: &[PathBuf]) -> Result<(), Failure> {
    let mut seen: std::collections::BTreeMap<String, &PathBuf> = std::collections::BTreeMap::new();
    for p in presets {
        let stem = p
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        if let Some(first) = seen.insert(stem.clone(), p) {
            let clash = if first == p {
                format!("preset {} is listed twice", p.display())
            } else {
                format!("presets {} and {} share a file name", first.display(), p.display())
            };
            return Err(Failure::input(format!(
                "{clash}, so their exports ({stem}_seedN) would overwrite each other: give each preset once, \
                 with distinct file names"
            )));
        }
    }
    Ok(())
}

/// One preset × seed of the run.
#[derive(Clone, Copy)]
struct Item<'a> {
    /// Position in the full (unsharded) list.
    index: usize,
    path: &'a PathBuf,
    /// The preset as loaded once for all its seeds, or why it did not load.
    preset: &'a Result<Preset, String>,
    seed: u64,
}

/// [`run_item`], with a panic (a bug) reported as that item's failure instead of ending the run.
fn run_item_guarded(
    a: &BatchArgs,
    job: &Item,
    view: Option<crate::model::lod::ViewSpec>,
    baker: Option<&dyn ImpostorBake>,
) -> BatchItem {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| run_item(a, job, view, baker))).unwrap_or_else(|panic| {
        let what = panic
            .downcast_ref::<String>()
            .cloned()
            .or_else(|| panic.downcast_ref::<&str>().map(|s| s.to_string()))
            .unwrap_or_default();
        BatchItem {
            error: Some(format!("internal error (please report): {what}")),
            ..BatchItem::empty(job.index, job.path, job.seed)
        }
    })
}

fn run_item(
    a: &BatchArgs,
    job: &Item,
    view: Option<crate::model::lod::ViewSpec>,
    baker: Option<&dyn ImpostorBake>,
) -> BatchItem {
    let t0 = Instant::now();
    let (path, seed) = (job.path, job.seed);
    let mut item = BatchItem::empty(job.index, path, seed);
    let result = (|| -> Result<(), Failure> {
        let preset = job.preset.as_ref().map_err(Failure::input)?;
        let grown = grow(preset, Seed(seed)).map_err(|e| Failure::input(format!("{e}: {}", path.display())))?;
        item.hash = format!("{:016x}", grown.skeleton.hash());
        let stem = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        let out = a.out_dir.join(format!("{stem}_seed{seed}.{}", a.format));
        let origin = Origin {
            preset_file: Some(path),
            seed: Seed(seed),
        };
        // A triangle budget is fitted per item: each plant has its own size and detail.
        let seeded = Preset { seed, ..preset.clone() };
        let budgeted = super::export::fit_triangle_budget(&a.lod, seeded, &grown, view, path)?;
        let (_, export) = super::export::export_budgeted(&grown.skeleton, budgeted, origin, &a.lod, baker, &out)?;
        item.file = export.out;
        item.files = export.files;
        item.triangles_per_lod = export.triangles_per_lod;
        item.leaves = export.leaves;
        item.bytes = export.bytes;
        item.left_out = export.left_out;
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
