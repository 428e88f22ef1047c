//! The editor's background products: a grown plant with a skeleton for every iteration (the
//! scrubber shows any of them without regrowing), a meshed plant for the viewport, and glTF
//! export. Pure model calls run on worker threads; nothing here names egui or wgpu.

use std::path::Path;
use std::sync::Arc;
use std::time::Instant;

use super::jobs::{JobContext, JobResult};
use crate::model::export::{ExportReport, Origin, export_plant};
use crate::model::growth::{Grower, GrowthReport};
use crate::model::lod::ViewSpec;
use crate::model::mesh::plant::{PlantMesh, build_plant_mesh};
use crate::model::preset::Preset;
use crate::model::seed::Seed;
use crate::model::skeleton::{Internode, Skeleton, SkeletonStats};

/// Memory the per-iteration skeletons may take before every other one is dropped (bytes).
pub const SNAPSHOT_BUDGET_BYTES: usize = 512 << 20;

/// Skeletons after each iteration (every `stride`-th once the budget is reached; the last is
/// always kept).
#[derive(Clone, Debug, Default)]
pub struct Snapshots {
    items: Vec<(u32, Arc<Skeleton>)>,
    stride: u32,
    bytes: usize,
    budget_bytes: usize,
}

impl Snapshots {
    /// Empty, with a memory budget (bytes).
    pub fn with_budget(budget_bytes: usize) -> Self {
        Self {
            items: Vec::new(),
            stride: 1,
            bytes: 0,
            budget_bytes,
        }
    }

    /// Keeps the skeleton after `iteration`; past the budget, thins the older ones to every
    /// other kept iteration (the newest stays, so the grown plant is always there).
    pub fn push(&mut self, iteration: u32, skeleton: Arc<Skeleton>) {
        // The previous newest was kept unconditionally; drop it now if it is off the stride.
        if let Some(&(last, _)) = self.items.last()
            && self.items.len() > 1
            && !last.is_multiple_of(self.stride)
        {
            let (_, s) = self.items.pop().expect("checked non-empty");
            self.bytes -= skeleton_bytes(&s);
        }
        self.bytes += skeleton_bytes(&skeleton);
        self.items.push((iteration, skeleton));
        while self.bytes > self.budget_bytes && self.items.len() > 2 {
            self.stride = self.stride.saturating_mul(2);
            let newest = self.items.len() - 1;
            let stride = self.stride;
            let mut bytes = 0;
            let mut k = 0;
            self.items.retain(|(it, s)| {
                let keep = k == newest || it.is_multiple_of(stride);
                k += 1;
                if keep {
                    bytes += skeleton_bytes(s);
                }
                keep
            });
            self.bytes = bytes;
        }
    }

    /// The kept skeleton at or before `iteration` (the first one if none is): (its iteration, it).
    pub fn at(&self, iteration: u32) -> Option<(u32, Arc<Skeleton>)> {
        let k = self.items.partition_point(|(it, _)| *it <= iteration);
        let (it, s) = self.items.get(k.saturating_sub(1))?;
        Some((*it, s.clone()))
    }

    /// The newest (the grown plant).
    pub fn last(&self) -> Option<(u32, Arc<Skeleton>)> {
        self.items.last().map(|(it, s)| (*it, s.clone()))
    }

    /// Iterations kept, oldest first.
    pub fn iterations(&self) -> Vec<u32> {
        self.items.iter().map(|(it, _)| *it).collect()
    }

    /// Memory held (bytes).
    pub fn bytes(&self) -> usize {
        self.bytes
    }
}

fn skeleton_bytes(s: &Skeleton) -> usize {
    s.internodes.len() * size_of::<Internode>()
}

/// A finished growth run.
#[derive(Debug)]
pub struct GrownPlant {
    /// The preset it was grown from.
    pub preset: Preset,
    /// Skeletons per iteration.
    pub snapshots: Snapshots,
    /// What the run did.
    pub report: GrowthReport,
    /// Growth wall time (s).
    pub grow_secs: f64,
}

/// A skeleton meshed for display, with what the stats panel shows.
#[derive(Clone, Debug)]
pub struct MeshedPlant {
    /// The level chain and leaves.
    pub mesh: Arc<PlantMesh>,
    /// The preset whose geometry, leaf and LOD options made it.
    pub preset: Preset,
    /// Iteration of the skeleton meshed.
    pub iteration: u32,
    /// Skeleton figures.
    pub stats: SkeletonStats,
    /// Meshing wall time (s).
    pub mesh_secs: f64,
}

/// What a growth job returns: the run and its last iteration meshed.
#[derive(Debug)]
pub struct GrowOutput {
    /// The run.
    pub grown: Arc<GrownPlant>,
    /// Its final skeleton, meshed.
    pub meshed: MeshedPlant,
}

/// Grows `preset` one iteration at a time, checking for cancellation between iterations, then
/// meshes the result. Progress: iterations run over requested (growth takes most of the time).
pub fn grow_job(preset: Preset, ctx: &JobContext) -> Option<JobResult<GrowOutput>> {
    let t0 = Instant::now();
    let seed = Seed(preset.seed);
    let mut grower = match Grower::new(&preset, seed) {
        Ok(g) => g,
        Err(e) => return Some(Err(e.to_string())),
    };
    let mut snapshots = Snapshots::with_budget(SNAPSHOT_BUDGET_BYTES);
    snapshots.push(0, Arc::new(grower.skeleton().clone()));
    let total = preset.growth.iterations.max(1) as f32;
    let mut failure = None;
    loop {
        if ctx.is_cancelled() {
            return None;
        }
        match grower.step() {
            Ok(true) => {
                snapshots.push(grower.iteration(), Arc::new(grower.skeleton().clone()));
                ctx.set_progress(0.9 * grower.iteration() as f32 / total);
            }
            Ok(false) => break,
            Err(e) => {
                failure = Some(e.to_string());
                break;
            }
        }
    }
    let grow_secs = t0.elapsed().as_secs_f64();
    let grown = grower.finish();
    if let Some(e) = failure {
        return Some(Err(format!(
            "growth stopped at iteration {}: {e}",
            grown.report.iterations_run
        )));
    }
    // The last snapshot is the finished skeleton (radii are final after every step).
    let (iteration, skeleton) = snapshots.last().expect("the seedling is always kept");
    if ctx.is_cancelled() {
        return None;
    }
    let meshed = match mesh_skeleton(&skeleton, iteration, &preset) {
        Ok(m) => m,
        Err(e) => return Some(Err(e)),
    };
    ctx.set_progress(1.0);
    Some(Ok(GrowOutput {
        grown: Arc::new(GrownPlant {
            preset,
            snapshots,
            report: grown.report,
            grow_secs,
        }),
        meshed,
    }))
}

/// Meshes one skeleton at full detail with the preset's LOD chain.
pub fn mesh_skeleton(skeleton: &Skeleton, iteration: u32, preset: &Preset) -> JobResult<MeshedPlant> {
    let t0 = Instant::now();
    let mesh = build_plant_mesh(skeleton, preset, Seed(preset.seed), None);
    mesh.sanity_check()
        .map_err(|e| format!("internal error meshing the plant (please report): {e}"))?;
    Ok(MeshedPlant {
        mesh: Arc::new(mesh),
        preset: preset.clone(),
        iteration,
        stats: skeleton.stats(),
        mesh_secs: t0.elapsed().as_secs_f64(),
    })
}

/// Meshes `skeleton` for `view` (detail that would not show there is left out) and writes glTF
/// to `path` atomically ([`export_plant`]): a failure leaves any file already there untouched.
pub fn export_job(
    skeleton: &Skeleton,
    preset: &Preset,
    preset_file: Option<&Path>,
    view: Option<ViewSpec>,
    path: &Path,
) -> JobResult<ExportReport> {
    let origin = Origin {
        preset_file,
        seed: Seed(preset.seed),
    };
    export_plant(skeleton, preset, origin, view, path)
        .map(|(_, report)| report)
        .map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn skeleton_of(n: usize) -> Arc<Skeleton> {
        Arc::new(Skeleton {
            internodes: vec![Internode::seedling(0.1, 0.01); n],
            ..Default::default()
        })
    }

    #[test]
    fn snapshots_keep_every_iteration_under_budget_and_thin_past_it() {
        let mut s = Snapshots::with_budget(usize::MAX);
        for it in 0..10 {
            s.push(it, skeleton_of(1));
        }
        assert_eq!(s.iterations(), (0..10).collect::<Vec<_>>());
        assert_eq!(s.at(4).unwrap().0, 4);
        assert_eq!(s.at(99).unwrap().0, 9);

        let one = size_of::<Internode>();
        let mut s = Snapshots::with_budget(10 * one);
        for it in 0..20 {
            s.push(it, skeleton_of(1));
            assert!(s.bytes() <= 10 * one, "over budget at {it}");
            assert_eq!(s.last().unwrap().0, it, "the newest is always kept");
        }
        let kept = s.iterations();
        assert!(kept.len() >= 5, "{kept:?}");
        // Asking for a dropped iteration gives the nearest earlier one.
        let gap = (1..19).find(|it| !kept.contains(it)).unwrap();
        assert!(s.at(gap).unwrap().0 < gap);
    }
}
