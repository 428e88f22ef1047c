//! The editor's stand growth job: a loaded [`Scene`] grown on a worker thread one stand
//! iteration at a time ([`StandGrower::step`], cancellable between iterations, the iteration
//! reported), then every plant meshed at its whole chain (the viewport chooses each one's level
//! for its own distance, as `sylva render --scene` does), moved into scene space and uploaded
//! on the viewport's device one plant at a time, so only one plant's mesh is in memory.

use std::sync::Arc;
use std::sync::atomic::{AtomicU32, Ordering};
use std::time::Instant;

use glam::Vec3;

use super::jobs::{JobContext, JobResult};
use crate::model::growth::Grown;
use crate::model::growth::stand::StandGrower;
use crate::model::mesh::plant::build_plant_mesh;
use crate::model::mesh::solids::obstacles_as_plant;
use crate::model::scene::{Scene, grow_variants};
use crate::model::seed::Seed;
use crate::render::PlantDrawData;

/// Where a running stand job says how far it is (read by the UI every frame).
#[derive(Debug, Default)]
pub struct StandProgress {
    /// Stand iterations run.
    pub iteration: AtomicU32,
    /// Plants meshed and uploaded.
    pub meshed: AtomicU32,
}

/// One plant of a grown stand, as drawn.
#[derive(Clone, Debug)]
pub struct GrownScenePlant {
    /// The plant's growth (plant space).
    pub grown: Grown,
    /// The seed it grew from (a variant's own without competition).
    pub seed: Seed,
    /// Its box in scene space (m): lower and upper corner.
    pub bounds_m: [Vec3; 2],
    /// Triangles of its finest level.
    pub triangles: usize,
    /// Its leaves.
    pub leaves: usize,
}

/// A stand grown and meshed.
pub struct GrownScene {
    /// The scene as it was grown (presets loaded, plants placed).
    pub scene: Scene,
    /// Each plant, in the scene's order.
    pub plants: Vec<GrownScenePlant>,
    /// Each plant uploaded, in scene space, then the obstacles as one draw when there are any
    /// (empty without a device).
    pub draws: Vec<PlantDrawData>,
    /// Stand iterations run.
    pub iterations: u32,
    /// Growth wall time (s).
    pub grow_secs: f64,
    /// Meshing and upload wall time (s).
    pub mesh_secs: f64,
}

/// The stand iteration growth of `scene` ends at: the latest start plus iterations.
pub fn stand_end(scene: &Scene) -> u32 {
    scene
        .plants
        .iter()
        .map(|p| p.start_iteration.saturating_add(p.preset.growth.iterations))
        .max()
        .unwrap_or(0)
}

/// Grows `scene` (together in one grid, or as variants without competition), then meshes and
/// uploads each plant to `device` (none: meshed for the figures only). `None` once cancelled.
pub(crate) fn grow_stand_job(
    scene: Scene,
    device: Option<wgpu::Device>,
    progress: Arc<StandProgress>,
    ctx: &JobContext,
) -> Option<JobResult<GrownScene>> {
    let t0 = Instant::now();
    let end = stand_end(&scene).max(1) as f32;
    let n = scene.plants.len().max(1) as f32;
    let (grown, iterations): (Vec<(Grown, Seed)>, u32) = if scene.competition {
        let mut stand = match StandGrower::new(&scene.stand_options(), scene.stand_plants()) {
            Ok(s) => s,
            Err(e) => return Some(Err(e.to_string())),
        };
        loop {
            if ctx.is_cancelled() {
                return None;
            }
            match stand.step() {
                Ok(true) => {
                    progress.iteration.store(stand.iteration(), Ordering::Relaxed);
                    // Growth takes most of the time; meshing the rest.
                    ctx.set_progress(0.8 * stand.iteration() as f32 / end);
                }
                Ok(false) => break,
                Err(e) => return Some(Err(format!("growth stopped at iteration {}: {e}", stand.iteration()))),
            }
        }
        let iterations = stand.iteration();
        match stand.finish() {
            Ok(g) => (
                g.plants.into_iter().zip(scene.plants.iter().map(|p| p.seed)).collect(),
                iterations,
            ),
            Err(e) => return Some(Err(e.to_string())),
        }
    } else {
        // Variants grow each alone, whole: no per-iteration progress to report.
        let v = match grow_variants(&scene) {
            Ok(v) => v,
            Err(e) => return Some(Err(e.to_string())),
        };
        let plants = v
            .plant_variant
            .iter()
            .map(|&k| (v.variants[k].grown.clone(), v.variants[k].seed))
            .collect();
        (plants, stand_end(&scene))
    };
    let grow_secs = t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    let mut plants = Vec::with_capacity(grown.len());
    let mut draws = Vec::with_capacity(grown.len());
    for (i, ((g, seed), p)) in grown.into_iter().zip(&scene.plants).enumerate() {
        if ctx.is_cancelled() {
            return None;
        }
        let placement = p.placement();
        let mesh = build_plant_mesh(&g.skeleton, &p.preset, seed, None)
            .transformed(placement.rotation(), placement.translation_m);
        if let Err(e) = mesh.sanity_check() {
            return Some(Err(format!("internal error meshing {} (please report): {e}", p.label)));
        }
        let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
        if let Some(level) = mesh.lods.first() {
            for m in [&level.bark, &level.leaves] {
                if let Some((a, b)) = m.bounds() {
                    lo = lo.min(Vec3::from(a));
                    hi = hi.max(Vec3::from(b));
                }
            }
        }
        if !(lo.x <= hi.x) {
            let at = placement.translation_m;
            (lo, hi) = (at - Vec3::splat(0.5), at + Vec3::splat(0.5));
        }
        plants.push(GrownScenePlant {
            grown: g,
            seed,
            bounds_m: [lo, hi],
            triangles: mesh.triangles_per_lod().first().copied().unwrap_or(0),
            leaves: mesh.leaves.len(),
        });
        if let Some(device) = &device {
            draws.push(PlantDrawData::new(device, &mesh, &p.preset));
        }
        progress.meshed.store(i as u32 + 1, Ordering::Relaxed);
        ctx.set_progress(0.8 + 0.2 * (i + 1) as f32 / n);
    }
    // The obstacles the plants grew against, drawn after them (the draws past the plants').
    if let (Some(device), Some((mesh, preset))) = (&device, obstacles_as_plant(&scene.obstacles)) {
        draws.push(PlantDrawData::new(device, &mesh, &preset));
    }
    Some(Ok(GrownScene {
        scene,
        plants,
        draws,
        iterations,
        grow_secs,
        mesh_secs: t1.elapsed().as_secs_f64(),
    }))
}
