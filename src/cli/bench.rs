//! `sylva bench`: growth speed (internodes per second) and peak memory for both environments,
//! growing an unbounded tree until it holds a target number of internodes.

use std::time::Instant;

use clap::{Args, ValueEnum};
use serde::Serialize;

use super::Failure;
use crate::model::environment::EnvironmentKind;
use crate::model::growth::{bench_preset, grow};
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
    /// Environment to measure.
    #[arg(long, value_enum, default_value = "shadow")]
    pub env: BenchEnv,
    /// Internodes to grow to (1–50,000,000).
    #[arg(long, default_value_t = 100_000, value_parser = clap::value_parser!(u32).range(1..=50_000_000))]
    pub internodes: u32,
    /// Times to grow it (1–20); the time reported is the median, with the range.
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u32).range(1..=20))]
    pub runs: u32,
    /// Print one JSON object.
    #[arg(long)]
    pub json: bool,
}

/// One measurement.
#[derive(Debug, Serialize)]
pub(crate) struct BenchResult {
    /// "shadow" or "space".
    pub env: String,
    /// Internodes grown.
    pub internodes: usize,
    /// Iterations it took.
    pub iterations: u32,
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
    let kind = match a.env {
        BenchEnv::Shadow => EnvironmentKind::ShadowPropagation,
        BenchEnv::Space => EnvironmentKind::SpaceColonisation,
    };
    let preset = bench_preset(kind, a.internodes);
    let baseline = proc_status_bytes("VmRSS:");
    let mut times = Vec::new();
    let mut peak = 0;
    let mut grown = None;
    for _ in 0..a.runs {
        drop(grown.take());
        let t0 = Instant::now();
        grown = Some(grow(&preset, Seed(1)).map_err(Failure::input)?);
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
    let r = BenchResult {
        env: format!("{:?}", a.env).to_lowercase(),
        internodes: n,
        iterations: grown.report.iterations_run,
        grow_secs: secs,
        grow_secs_min: times[0],
        grow_secs_max: times[times.len() - 1],
        runs: a.runs,
        internodes_per_sec: n as f64 / secs.max(1e-9),
        peak_rss_bytes: peak,
        baseline_rss_bytes: baseline,
        bytes_per_internode: (peak.saturating_sub(baseline).saturating_sub(env_bytes)) as f64 / n.max(1) as f64,
        environment_bytes: env_bytes,
        skeleton_hash: format!("{:016x}", grown.skeleton.hash()),
    };
    if a.json {
        println!("{}", serde_json::to_string(&r).map_err(Failure::other)?);
    } else {
        println!(
            "{}: {} internodes in {} iterations, {:.3} s (median of {}; {:.3}–{:.3}), {:.0} internodes/s, peak RSS {:.1} MB, {:.0} B/internode + {:.1} MB environment",
            r.env,
            r.internodes,
            r.iterations,
            r.grow_secs,
            r.runs,
            r.grow_secs_min,
            r.grow_secs_max,
            r.internodes_per_sec,
            r.peak_rss_bytes as f64 / 1e6,
            r.bytes_per_internode,
            r.environment_bytes as f64 / 1e6
        );
    }
    Ok(())
}
