//! `sylva bench`: growth speed (internodes per second) and peak memory, growing a tree until it
//! holds a target number of internodes: the benchmark tree of either environment, or a preset
//! grown on past its own age (`--preset`); or what tiling costs a scene in accuracy
//! (`--scene`, [`tiles`]).

mod tiles;

use std::path::PathBuf;
use std::time::Instant;

use clap::{Args, ValueEnum};
use serde::Serialize;

use super::Failure;
use super::preset_input::{with_overrides, with_threads};
use crate::model::environment::EnvironmentKind;
use crate::model::growth::{Grower, Grown, GrowthError, StopReason, bench_preset};
use crate::model::preset::Preset;
use crate::model::seed::Seed;

/// Which environment to measure.
#[derive(Debug, Clone, Copy, ValueEnum, PartialEq, Eq)]
pub enum BenchEnv {
    /// Shadow propagation.
    Shadow,
    /// Space colonisation.
    Space,
}

/// Arguments of `sylva bench`.
#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Environment of the benchmark tree (ignored with --preset, which names its own).
    #[arg(long, value_enum, default_value = "shadow")]
    pub env: BenchEnv,
    /// Grow this preset instead of the benchmark tree, for as many iterations as it takes to
    /// reach --internodes (shedding and all: a mature species grown on past its age).
    #[arg(long)]
    pub preset: Option<PathBuf>,
    /// Override a field of --preset, e.g. `--set environment.shadow.max_grid_voxels=400000000`
    /// (repeatable).
    #[arg(long = "set", value_name = "PATH=VALUE", requires = "preset")]
    pub overrides: Vec<String>,
    /// Seed for --preset (default: the preset's).
    #[arg(long, requires = "preset")]
    pub seed: Option<u64>,
    /// growth.iterations for --preset: growth stops at the end of the first iteration that holds
    /// --internodes, but the apical-control schedule runs over this many (default 10,000, so λ
    /// stays near lambda_start; `sylva grow --iterations K` grows the same tree for the same K).
    #[arg(long, requires = "preset", value_parser = clap::value_parser!(u32).range(1..=10_000))]
    pub iterations: Option<u32>,
    /// Worker threads (default: one per core); the skeleton is the same for any count.
    #[arg(long)]
    pub threads: Option<u16>,
    /// Internodes to grow to (1–50,000,000; default 100,000 for the benchmark tree, and for
    /// --preset the preset at its own age).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=50_000_000))]
    pub internodes: Option<u32>,
    /// Also mesh and export the grown plant to this file (.glb or .gltf) --runs times, timing
    /// the whole export as `sylva grow --out` runs it: mesh, check, document, write and sync.
    #[arg(long, value_name = "FILE")]
    pub export: Option<PathBuf>,
    /// Export with KHR_mesh_quantization (as `sylva grow --quantize`).
    #[arg(long, requires = "export")]
    pub quantize: bool,
    /// Times to grow it (1–20); the time reported is the median, with the range.
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u32).range(1..=20))]
    pub runs: u32,
    /// Print one JSON object.
    #[arg(long)]
    pub json: bool,
    /// Measure what tiling costs a scene in accuracy: grow this scene whole, then tile by tile
    /// at each --tile-margins, and compare every plant with its whole-scene self.
    #[arg(long, value_name = "FILE", conflicts_with_all = ["preset", "internodes", "export"])]
    pub scene: Option<PathBuf>,
    /// With --scene: the tile margins to measure (m, comma-separated).
    #[arg(
        long,
        requires = "scene",
        value_delimiter = ',',
        default_value = "0,5,10,20",
        value_name = "M,M,…",
        allow_hyphen_values = true
    )]
    pub tile_margins: Vec<f32>,
    /// With --scene: the tiles' side (m; default: the scene file's `tiles.size_m`).
    #[arg(long, requires = "scene", value_name = "M", allow_hyphen_values = true)]
    pub tile_size_m: Option<f32>,
}

/// One measurement.
#[derive(Debug, Serialize)]
pub(crate) struct BenchResult {
    /// "shadow" or "space".
    pub env: String,
    /// The preset grown ("bench-shadow" or "bench-space" for the benchmark tree).
    pub preset: String,
    /// Internodes grown.
    pub internodes: usize,
    /// Iterations it took.
    pub iterations: u32,
    /// Why growth stopped: "reached" (the internodes asked for), "plateau" (no new largest
    /// skeleton for 40 iterations: shedding keeps pace with growth), or the growth's own reason.
    pub stopped: String,
    /// Wall-clock growth time, median of the runs (s).
    pub grow_secs: f64,
    /// Fastest run (s).
    pub grow_secs_min: f64,
    /// Slowest run (s).
    pub grow_secs_max: f64,
    /// Runs timed.
    pub runs: u32,
    /// Internodes per second, at the median time.
    pub internodes_per_sec: f64,
    /// Internodes shed on the way (each was grown, cast shade and was taken out again).
    pub shed_internodes: u64,
    /// Internodes grown per second, shed ones included: the work done, at the median time.
    pub grown_per_sec: f64,
    /// Peak resident memory of the process during the first run (bytes, VmHWM).
    pub peak_rss_bytes: u64,
    /// Resident memory before growth (bytes).
    pub baseline_rss_bytes: u64,
    /// (peak − baseline − environment) / internodes.
    pub bytes_per_internode: f64,
    /// Bytes held by the grid or markers at the end.
    pub environment_bytes: u64,
    /// Skeleton hash, so runs can be compared.
    pub skeleton_hash: String,
    /// Export figures, with --export.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub export: Option<ExportBench>,
}

/// Reads a `Vm…:` line of /proc/self/status in bytes (0 where unavailable).
fn proc_status_bytes(key: &str) -> u64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with(key))
                .and_then(|l| l.split_whitespace().nth(1)?.parse::<u64>().ok())
        })
        .map_or(0, |kb| kb * 1024)
}

/// Runs `sylva bench`.
pub(crate) fn run(a: &BenchArgs) -> Result<(), Failure> {
    if let Some(scene) = &a.scene {
        return with_threads(a.threads, || tiles::run(a, scene))?;
    }
    let (preset, seed, target) = match &a.preset {
        None => {
            let kind = match a.env {
                BenchEnv::Shadow => EnvironmentKind::ShadowPropagation,
                BenchEnv::Space => EnvironmentKind::SpaceColonisation,
            };
            let n = a.internodes.unwrap_or(DEFAULT_INTERNODES);
            (bench_preset(kind, n), Seed(1), n)
        }
        Some(path) => {
            let loaded = Preset::load(path).map_err(Failure::input)?;
            let (iterations, target) = match a.internodes {
                // Grown on until it holds the internodes asked for (or the iteration cap).
                Some(n) => (Some(a.iterations.unwrap_or(MAX_ITERATIONS)), n),
                None => (a.iterations, u32::MAX),
            };
            let mut p = with_overrides(loaded, path, iterations, &a.overrides)?;
            if let Some(n) = a.internodes {
                // The cap would cut an iteration short; the loop stops between iterations instead.
                p.growth.max_internodes = p.growth.max_internodes.max(n.saturating_mul(2));
            }
            let seed = Seed(a.seed.unwrap_or(p.seed));
            (p, seed, target)
        }
    };
    if let Some(out) = &a.export {
        super::export::check_out_path(out)?;
    }
    with_threads(a.threads, || measure(a, &preset, seed, target))?
}

/// Internodes the benchmark tree grows to by default.
const DEFAULT_INTERNODES: u32 = 100_000;

/// Most iterations `--preset` grows (the preset format's cap on growth.iterations).
const MAX_ITERATIONS: u32 = 10_000;

/// Grows `preset` until the end of the first iteration that holds `internodes`, its end, or a
/// plateau; returns the plant and why it stopped.
fn grow_to(preset: &Preset, seed: Seed, internodes: u32) -> Result<(Grown, String), GrowthError> {
    let mut g = Grower::new(preset, seed)?;
    let (mut most, mut most_at) = (0, 0);
    let why = loop {
        let n = g.skeleton().len();
        if n >= internodes as usize {
            break "reached".to_string();
        }
        if n > most {
            (most, most_at) = (n, g.iteration());
        } else if g.iteration() >= most_at + PLATEAU_ITERATIONS {
            // A preset whose shedding keeps pace with its growth never gets there.
            break "plateau".to_string();
        }
        if !g.step()? {
            break format!("{:?}", g.stopped().unwrap_or(StopReason::Completed));
        }
    };
    Ok((g.finish(), why))
}

/// Iterations without a new largest skeleton after which `--preset` growth counts as a plateau.
const PLATEAU_ITERATIONS: u32 = 40;

/// Grows `preset` `a.runs` times (to `target` internodes), exports it if asked, and prints the
/// figures.
fn measure(a: &BenchArgs, preset: &Preset, seed: Seed, target: u32) -> Result<(), Failure> {
    let baseline = proc_status_bytes("VmRSS:");
    let mut times = Vec::new();
    let mut peak = 0;
    let mut grown = None;
    let mut stopped = String::new();
    for _ in 0..a.runs {
        drop(grown.take());
        let t0 = Instant::now();
        let (g, why) = grow_to(preset, seed, target).map_err(|e| Failure::input(format!("{e}: {}", preset.name)))?;
        grown = Some(g);
        stopped = why;
        times.push(t0.elapsed().as_secs_f64());
        if peak == 0 {
            // Memory from the first run only: later runs reuse (and fragment) freed memory.
            peak = proc_status_bytes("VmHWM:");
        }
    }
    let grown = grown.expect("at least one run");
    times.sort_by(f64::total_cmp);
    let secs = times[times.len() / 2];
    let n = grown.skeleton.len();
    let env_bytes = grown.report.environment_bytes;
    let shed = grown.report.shed_internodes;
    let r = BenchResult {
        env: match preset.environment.kind {
            EnvironmentKind::ShadowPropagation => "shadow".into(),
            EnvironmentKind::SpaceColonisation => "space".into(),
        },
        preset: preset.name.clone(),
        internodes: n,
        iterations: grown.report.iterations_run,
        stopped,
        grow_secs: secs,
        grow_secs_min: times[0],
        grow_secs_max: times[times.len() - 1],
        runs: a.runs,
        internodes_per_sec: n as f64 / secs.max(1e-9),
        shed_internodes: shed,
        grown_per_sec: (n as u64 + shed) as f64 / secs.max(1e-9),
        peak_rss_bytes: peak,
        baseline_rss_bytes: baseline,
        bytes_per_internode: (peak.saturating_sub(baseline).saturating_sub(env_bytes)) as f64 / n.max(1) as f64,
        environment_bytes: env_bytes,
        skeleton_hash: format!("{:016x}", grown.skeleton.hash()),
        export: match &a.export {
            Some(out) => Some(time_export(a, preset, seed, &grown, out)?),
            None => None,
        },
    };
    if a.json {
        println!("{}", serde_json::to_string(&r).map_err(Failure::other)?);
    } else {
        println!(
            "{} ({}): {} internodes in {} iterations ({}), {:.3} s (median of {}; {:.3}–{:.3}), {:.0} internodes/s \
             ({} shed; {:.0} grown/s), peak RSS {:.1} MB, {:.0} B/internode + {:.1} MB environment",
            r.preset,
            r.env,
            r.internodes,
            r.iterations,
            r.stopped,
            r.grow_secs,
            r.runs,
            r.grow_secs_min,
            r.grow_secs_max,
            r.internodes_per_sec,
            r.shed_internodes,
            r.grown_per_sec,
            r.peak_rss_bytes as f64 / 1e6,
            r.bytes_per_internode,
            r.environment_bytes as f64 / 1e6
        );
        if let Some(e) = &r.export {
            println!(
                "export: {} triangles at the finest level ({} in all levels), {:.3} s (median of {}; {:.3}–{:.3}; \
                 mesh {:.3} s), {:.2} M finest-level triangles/s ({:.2} M in all), {:.1} MB",
                e.finest_triangles,
                e.triangles,
                e.secs,
                r.runs,
                e.secs_min,
                e.secs_max,
                e.mesh_secs,
                e.finest_triangles_per_sec / 1e6,
                e.triangles_per_sec / 1e6,
                e.bytes as f64 / 1e6
            );
        }
    }
    Ok(())
}

/// Export figures: the median of `--runs` exports of one grown plant.
#[derive(Debug, Serialize)]
pub(crate) struct ExportBench {
    /// Triangles of the finest level (LOD0).
    pub finest_triangles: usize,
    /// Triangles of every level together.
    pub triangles: usize,
    /// Wall time of the whole export (mesh, check, document, write, sync), median (s).
    pub secs: f64,
    /// Fastest export (s).
    pub secs_min: f64,
    /// Slowest export (s).
    pub secs_max: f64,
    /// Meshing part of the median run (s).
    pub mesh_secs: f64,
    /// Finest-level triangles per second of the whole export, at the median.
    pub finest_triangles_per_sec: f64,
    /// All levels' triangles per second, at the median.
    pub triangles_per_sec: f64,
    /// Bytes written.
    pub bytes: u64,
    /// "f32" or "quantized".
    pub encoding: String,
}

/// Exports `grown` to `out` `a.runs` times, timing each whole export.
fn time_export(
    a: &BenchArgs,
    preset: &Preset,
    seed: Seed,
    grown: &Grown,
    out: &std::path::Path,
) -> Result<ExportBench, Failure> {
    use crate::model::export::{ExportOptions, Origin, VertexEncoding, export_plant};
    let encoding = if a.quantize {
        VertexEncoding::Quantized
    } else {
        VertexEncoding::Float
    };
    let origin = Origin {
        preset_file: a.preset.as_deref(),
        seed,
    };
    let mut runs = Vec::new();
    for _ in 0..a.runs {
        let t0 = Instant::now();
        let (_, report) = export_plant(
            &grown.skeleton,
            preset,
            origin,
            &ExportOptions {
                encoding,
                ..ExportOptions::default()
            },
            out,
        )
        .map_err(super::export::export_failure)?;
        runs.push((t0.elapsed().as_secs_f64(), report));
    }
    runs.sort_by(|x, y| x.0.total_cmp(&y.0));
    let (secs, report) = &runs[runs.len() / 2];
    let finest = report.triangles_per_lod.first().copied().unwrap_or(0);
    let all: usize = report.triangles_per_lod.iter().sum();
    Ok(ExportBench {
        finest_triangles: finest,
        triangles: all,
        secs: *secs,
        secs_min: runs[0].0,
        secs_max: runs[runs.len() - 1].0,
        mesh_secs: report.mesh_secs,
        finest_triangles_per_sec: finest as f64 / secs.max(1e-9),
        triangles_per_sec: all as f64 / secs.max(1e-9),
        bytes: report.bytes,
        encoding: if a.quantize { "quantized" } else { "f32" }.into(),
    })
}
