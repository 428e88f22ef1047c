//! The growth loop of Pałubicki et al. 2009. One iteration:
//!
//! 1. environment: `Q` and `V` for every bud, all computed before any fate (order-independent);
//! 2. bud fate: basipetal light pass, acropetal resource pass (Borchert–Honda or priority);
//! 3. shoot extension: `⌊v⌋` metamers of `v/⌊v⌋` base lengths per bud;
//! 4. shedding of branches with too little light per internode;
//! 5. radii by the pipe model.
//!
//! Shedding is decided on this iteration's light (step 2) and the doomed branches get no new
//! shoots: the same result as the paper's append-then-shed without growing wood that is dropped.

pub(crate) mod allocation;
mod bench_tree;
pub(crate) mod buds;
pub(crate) mod extension;
pub(crate) mod pipe;
pub(crate) mod shedding;
pub mod stand;

use glam::{DVec3, Vec3};
use serde::Serialize;
use thiserror::Error;

use crate::model::environment::markers::MarkerSet;
use crate::model::environment::shadow_grid::ShadowGrid;
use crate::model::environment::volume::{GrowthVolume, Shape};
use crate::model::environment::{CasterId, Environment, EnvironmentError};
use crate::model::preset::{AllocationModel, EnvironmentKind, Preset};
use crate::model::seed::Seed;
use crate::model::skeleton::{Internode, Skeleton};
use allocation::{LightSums, PriorityParams};
pub use bench_tree::bench_preset;
use buds::BudList;
use extension::{BranchingAngle, ShootContext, ShootStart, grow_shoots};

/// Why growth cannot proceed.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum GrowthError {
    /// The environment ran out of its budget.
    #[error(transparent)]
    Environment(#[from] EnvironmentError),
    /// Space colonisation without a volume to place markers in.
    #[error("environment.kind = SpaceColonisation needs a growth volume (set `volume`)")]
    NeedsVolume,
    /// Space colonisation in a volume that got no markers.
    #[error(
        "the growth volume holds no markers: it is empty or fully erased, or \
         environment.markers.density_per_m3 ({density_per_m3}) is too low for its size"
    )]
    EmptyVolume {
        /// The density used.
        density_per_m3: f64,
    },
    /// Shadow propagation in a volume that excludes the seedling: nothing could ever grow.
    #[error(
        "the growth volume does not contain the seedling's buds at (0, {tip_height_m}, 0) m: plants start \
         at the plant-space origin, so the volume must include the base of the trunk"
    )]
    SeedlingOutsideVolume {
        /// Height of the seedling's tip (m).
        tip_height_m: f32,
    },
    /// A stand of shadow-propagation and space-colonisation plants: they share one environment.
    #[error("a stand grows plants of one environment.kind: shadow propagation or space colonisation, not both")]
    MixedStand,
}

/// Why the loop ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum StopReason {
    /// All requested iterations ran.
    Completed,
    /// `growth.max_internodes` was reached.
    MaxInternodes,
    /// Space colonisation: every marker was consumed (the volume is full).
    VolumeFilled,
    /// Space colonisation: no bud perceives any remaining marker.
    NoMarkersPerceived,
    /// An iteration grew, shed and consumed nothing with a fixed allocation schedule: the plant
    /// has reached a fixed point.
    NoGrowth,
    /// An error (returned by [`Grower::step`]) stopped growth part-way; radii are still brought
    /// up to date, so the skeleton stays usable.
    Failed,
}

/// What a growth run did, beyond the skeleton.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GrowthReport {
    /// Iterations actually run (written as `iterations`).
    #[serde(rename = "iterations")]
    pub iterations_run: u32,
    /// Why the loop ended.
    pub stop_reason: StopReason,
    /// Internodes removed by shedding over the whole run.
    pub shed_internodes: u64,
    /// Markers at the start (space colonisation; 0 otherwise).
    pub markers_initial: u64,
    /// Markers left at the end.
    pub markers_left: u64,
    /// Bytes held by the environment at the end (grid or markers).
    pub environment_bytes: u64,
}

/// A grown plant and its report.
#[derive(Clone, Debug)]
pub struct Grown {
    /// The skeleton.
    pub skeleton: Skeleton,
    /// What happened.
    pub report: GrowthReport,
}

/// Growth state, stepped one iteration at a time (the editor's regrow job drives `step`).
pub struct Grower {
    plant: Plant,
    env: Environment,
    markers_initial: u64,
}

/// One plant's own growth state, apart from the environment it grows in: a [`Grower`] owns its
/// environment, a stand's plants share one ([`stand::StandGrower`]).
pub(crate) struct Plant {
    preset: Preset,
    seed: Seed,
    skeleton: Skeleton,
    iteration: u32,
    stop: Option<StopReason>,
    shed_total: u64,
    scratch: Scratch,
}

/// Where a plant grows in an environment it may share: which caster it casts and reads shade
/// as, where it stands, and the solids around it (scene space).
#[derive(Clone, Copy)]
pub(crate) struct Slot<'a> {
    /// Its caster in the shadow grid.
    pub(crate) caster: CasterId,
    /// Plant space to the environment's space.
    pub(crate) placement: &'a stand::Placement,
    /// Solids no bud may grow into (environment space).
    pub(crate) obstacles: &'a [Shape],
    /// Where buds may grow (environment space; `None`: anywhere), on top of the preset's own.
    pub(crate) volume: Option<&'a GrowthVolume>,
}

impl Slot<'_> {
    /// A plant alone: caster 0, at the origin, nothing around it.
    const ALONE: Slot<'static> = Slot {
        caster: 0,
        placement: &stand::Placement::IDENTITY,
        obstacles: &[],
        volume: None,
    };

    /// True unless `tip` (plant space) lies inside an obstacle or outside the slot's volume.
    fn clear_of_obstacles(&self, tip: Vec3) -> bool {
        if self.obstacles.is_empty() && self.volume.is_none() {
            return true;
        }
        let at = self.placement.point(tip);
        self.obstacles.iter().all(|o| o.signed_distance_m(at) > 0.0) && self.volume.is_none_or(|v| v.contains(at))
    }
}

/// Per-iteration buffers, kept to avoid reallocating.
#[derive(Default)]
struct Scratch {
    buds: BudList,
    q: Vec<f32>,
    v: Vec<Vec3>,
    light: LightSums,
    resource: allocation::BudResource,
    shed: Vec<bool>,
    growing: Vec<u32>,
    fresh: Vec<bool>,
    pipe_pow: Vec<f32>,
    dirty: Vec<bool>,
    /// Bud positions and directions in the environment's space (placed plants only).
    placed_pos: Vec<Vec3>,
    placed_dir: Vec<Vec3>,
}

impl Scratch {
    /// The buds' positions and directions in the environment's space (`placed`: the plant is
    /// not at the origin, so its buds were moved there by [`Plant::begin_step`]).
    fn perceived_at(&self, placed: bool) -> (&[Vec3], &[Vec3]) {
        if placed {
            (&self.placed_pos, &self.placed_dir)
        } else {
            (&self.buds.pos, &self.buds.dir)
        }
    }

    /// Step 5: radii by the pipe model, reusing the cached `r^n`.
    fn update_radii(&mut self, skel: &mut Skeleton, p: &Preset) {
        pipe::update_radii(
            skel,
            p.pipe.exponent,
            p.pipe.tip_radius_m,
            &mut self.pipe_pow,
            &mut self.dirty,
        );
    }
}

impl Grower {
    /// Starts a plant: the seedling (one internode, iteration 0) and its environment.
    ///
    /// The preset must already be valid ([`crate::model::preset::validate`]).
    pub fn new(preset: &Preset, seed: Seed) -> Result<Self, GrowthError> {
        let g = &preset.growth;
        let l = g.internode_length_m;
        let mut env = match preset.environment.kind {
            EnvironmentKind::ShadowPropagation => Environment::Shadow(ShadowGrid::new(&preset.environment.shadow)),
            EnvironmentKind::SpaceColonisation => {
                let m = &preset.environment.markers;
                let volume = preset.volume.as_ref().ok_or(GrowthError::NeedsVolume)?;
                let positions = MarkerSet::sample_positions(volume, m.density_per_m3, m.max_markers, seed)?;
                if positions.is_empty() {
                    return Err(GrowthError::EmptyVolume {
                        density_per_m3: m.density_per_m3,
                    });
                }
                Environment::Markers(MarkerSet::new(
                    positions,
                    m.occupancy_radius_internodes * l,
                    m.perception_radius_internodes * l,
                    m.perception_half_angle_rad,
                ))
            }
        };
        let markers_initial = env.marker_count() as u64;
        let plant = Plant::new(preset, seed, &Slot::ALONE)?;
        plant.seedling_added(&mut env, &Slot::ALONE);
        env.flush()?;
        Ok(Self {
            plant,
            env,
            markers_initial,
        })
    }

    /// Pre-allocates the shadow grid to cover `lo_m..hi_m` (plant space). Growth results never
    /// depend on it (voxels sit on a lattice fixed in plant space); it only saves regrowing the
    /// grid when the final size is known. No effect for space colonisation.
    pub fn reserve_shadow_grid(&mut self, lo_m: Vec3, hi_m: Vec3) -> Result<(), GrowthError> {
        if let Environment::Shadow(g) = &mut self.env {
            g.reserve(lo_m, hi_m)?;
        }
        Ok(())
    }

    /// Voxels allocated by the shadow grid (0 for space colonisation).
    pub fn shadow_grid_voxels(&self) -> usize {
        match &self.env {
            Environment::Shadow(g) => g.voxel_count(),
            Environment::Markers(_) => 0,
        }
    }

    /// Iterations run so far.
    pub fn iteration(&self) -> u32 {
        self.plant.iteration
    }

    /// Why growth stopped, once it has.
    pub fn stopped(&self) -> Option<StopReason> {
        self.plant.stop
    }

    /// The skeleton as grown so far.
    pub fn skeleton(&self) -> &Skeleton {
        &self.plant.skeleton
    }

    /// Runs one iteration; returns false (and does nothing) once growth has stopped.
    ///
    /// After an error the grower is stopped ([`StopReason::Failed`]) and further steps do nothing.
    pub fn step(&mut self) -> Result<bool, GrowthError> {
        let result = self.plant.step(&mut self.env, &Slot::ALONE);
        // The grid takes this iteration's new and shed nodes at once (next iteration reads it).
        let result = result.and_then(|grew| Ok(self.env.flush().map(|()| grew)?));
        if result.is_err() {
            self.plant.fail();
        }
        result
    }

    /// Runs to the end and returns the plant.
    pub fn run(mut self) -> Result<Grown, GrowthError> {
        while self.step()? {}

        Ok(self.finish())
    }

    /// Ends growth where it stands.
    pub fn finish(self) -> Grown {
        let markers_left = self.env.marker_count() as u64;
        let mut grown = self.plant.finish(self.env.bytes() as u64);
        grown.report.markers_initial = self.markers_initial;
        grown.report.markers_left = markers_left;
        grown
    }
}

impl Plant {
    /// The seedling of `preset` (one internode, iteration 0), not yet in any environment.
    pub(crate) fn new(preset: &Preset, seed: Seed, slot: &Slot<'_>) -> Result<Self, GrowthError> {
        let l = preset.growth.internode_length_m;
        let seedling = Internode::seedling(l, preset.pipe.tip_radius_m);
        if !(bud_site_ok(preset, seedling.tip_plant_m()) && slot.clear_of_obstacles(seedling.tip_plant_m())) {
            return Err(GrowthError::SeedlingOutsideVolume { tip_height_m: l });
        }
        Ok(Self {
            preset: preset.clone(),
            seed,
            skeleton: Skeleton {
                internodes: vec![seedling],
                origin_world_m: DVec3::from_array(preset.growth.origin_world_m),
            },
            iteration: 0,
            stop: None,
            shed_total: 0,
            scratch: Scratch::default(),
        })
    }

    /// Queues the seedling's node in `env` (the caller flushes).
    pub(crate) fn seedling_added(&self, env: &mut Environment, slot: &Slot<'_>) {
        env.node_added(
            slot.placement.point(self.skeleton.internodes[0].tip_plant_m()),
            slot.caster,
        );
    }

    /// The skeleton as grown so far.
    pub(crate) fn skeleton(&self) -> &Skeleton {
        &self.skeleton
    }

    /// Stops growth after an error; radii are brought up to date, so the skeleton stays usable.
    pub(crate) fn fail(&mut self) {
        self.stop = Some(StopReason::Failed);
        self.scratch.update_radii(&mut self.skeleton, &self.preset);
    }

    /// The grown plant, its environment holding `environment_bytes` (markers not counted).
    pub(crate) fn finish(self, environment_bytes: u64) -> Grown {
        Grown {
            report: GrowthReport {
                iterations_run: self.iteration,
                stop_reason: self.stop.unwrap_or(StopReason::Completed),
                shed_internodes: self.shed_total,
                markers_initial: 0,
                markers_left: 0,
                environment_bytes,
            },
            skeleton: self.skeleton,
        }
    }

    /// Runs one iteration in `env` as `slot` says, queuing its new and shed nodes there without
    /// flushing them (the caller flushes once every plant sharing `env` has stepped); returns
    /// false (and does nothing) once growth has stopped.
    pub(crate) fn step(&mut self, env: &mut Environment, slot: &Slot<'_>) -> Result<bool, GrowthError> {
        if !self.begin_step(matches!(env, Environment::Markers(_)), slot) {
            return Ok(false);
        }
        let markers_before = env.marker_count();
        let s = &mut self.scratch;
        // Field by field: the buds are read while `q` and `v` are written.
        let at = if slot.placement.is_identity() {
            (&s.buds.pos[..], &s.buds.dir[..])
        } else {
            (&s.placed_pos[..], &s.placed_dir[..])
        };
        env.evaluate(at, &s.fresh, slot.caster, &mut s.q, &mut s.v);
        let markers_consumed = markers_before != env.marker_count();
        self.end_step(env, slot, markers_consumed)
    }

    /// The first part of [`Self::step`]: collects the buds and where the environment sees them
    /// (`markers`: which buds are fresh, for space colonisation); false (and nothing done) once
    /// growth has stopped. A stand sharing markers evaluates every plant's buds at once between
    /// this and [`Self::end_step`] ([`Self::perceived_buds`], [`Self::exposure_mut`]).
    pub(crate) fn begin_step(&mut self, markers: bool, slot: &Slot<'_>) -> bool {
        if self.stop.is_none() && self.iteration >= self.preset.growth.iterations {
            self.stop = Some(StopReason::Completed);
        }
        if self.stop.is_some() {
            return false;
        }
        self.iteration += 1;
        let iter = self.iteration;
        let p = &self.preset;
        let s = &mut self.scratch;
        let skel = &self.skeleton;
        let placement = slot.placement;

        // 1. Environment, for all buds at once.
        s.buds
            .collect(skel, BranchingAngle::new(p.direction.branching_angle_rad));
        let buds = &s.buds;
        s.q.clear();
        s.q.resize(buds.len(), 0.0);
        s.v.clear();
        s.v.resize(buds.len(), Vec3::ZERO);
        s.fresh.clear();
        if markers {
            let fresh = buds
                .ids
                .iter()
                .map(|b| skel.internodes[b.internode()].created_iteration as u32 + 1 >= iter);
            s.fresh.extend(fresh);
        }
        // A placed plant's buds, in the environment's space (a plant alone is already there).
        if !placement.is_identity() {
            s.placed_pos.clear();
            s.placed_pos.extend(buds.pos.iter().map(|&b| placement.point(b)));
            s.placed_dir.clear();
            s.placed_dir.extend(buds.dir.iter().map(|&d| placement.direction(d)));
        }
        true
    }

    /// The buds [`Self::begin_step`] collected as the environment sees them: positions,
    /// directions (`slot`'s space) and which are fresh (space colonisation only).
    pub(crate) fn perceived_buds(&self, slot: &Slot<'_>) -> (&[Vec3], &[Vec3], &[bool]) {
        let (pos, dir) = self.scratch.perceived_at(!slot.placement.is_identity());
        (pos, dir, &self.scratch.fresh)
    }

    /// Each bud's exposure `Q` and direction `V`, for the environment to fill between
    /// [`Self::begin_step`] and [`Self::end_step`].
    pub(crate) fn exposure_mut(&mut self) -> (&mut [f32], &mut [Vec3]) {
        (&mut self.scratch.q, &mut self.scratch.v)
    }

    /// The rest of [`Self::step`], once the environment has filled each bud's `Q` and `V`:
    /// bud fate, shoots, shedding, radii (`markers_consumed`: whether this iteration's evaluation
    /// removed any marker).
    pub(crate) fn end_step(
        &mut self,
        env: &mut Environment,
        slot: &Slot<'_>,
        markers_consumed: bool,
    ) -> Result<bool, GrowthError> {
        let iter = self.iteration;
        let p = &self.preset;
        let s = &mut self.scratch;
        let skel = &mut self.skeleton;
        let placement = slot.placement;
        let buds = &s.buds;
        let placed = !placement.is_identity();
        let at = if placed {
            (&s.placed_pos[..], &s.placed_dir[..])
        } else {
            (&buds.pos[..], &buds.dir[..])
        };
        // Space colonisation stops once no bud perceives a marker: the volume is full.
        if let Environment::Markers(m) = &*env
            && s.q.iter().all(|&q| q == 0.0)
        {
            self.stop = Some(if m.is_empty() {
                StopReason::VolumeFilled
            } else {
                StopReason::NoMarkersPerceived
            });
            self.iteration -= 1;
            return Ok(false);
        }

        // 2. Bud fate.
        allocation::gather_light(skel, &buds.ids, &s.q, &mut s.light);
        let a = &p.allocation;
        match a.model {
            AllocationModel::BorchertHonda => {
                let lambda = allocation::apical_control_at(a, iter, p.growth.iterations);
                allocation::allocate_borchert_honda(skel, &s.light, a.alpha, lambda, &mut s.resource);
            }
            AllocationModel::Priority => {
                let params = PriorityParams {
                    w_max: a.priority_w_max,
                    w_min: a.priority_w_min,
                    kappa: a.priority_kappa,
                };
                allocation::allocate_priority(skel, &s.light, a.alpha, params, &mut s.resource);
            }
        }
        let shedding = &p.shedding;
        let marked = if shedding.enabled {
            shedding::mark_shed(
                skel,
                &s.light,
                shedding::ShedRule::new(shedding, iter, skel),
                &mut s.shed,
            )
        } else {
            0
        };

        // 3. Shoot extension, buds in index order (terminal before lateral). Directions are
        // computed first, for the growing buds only, from the grid as it stands.
        s.growing.clear();
        for (k, &b) in buds.ids.iter().enumerate() {
            if s.resource.of(b) >= 1.0 && !(marked > 0 && s.shed[b.internode()]) {
                s.growing.push(k as u32);
            }
        }
        env.fill_directions(at, &s.growing, slot.caster, &mut s.v);
        if placed {
            for &k in &s.growing {
                s.v[k as usize] = placement.direction_to_plant(s.v[k as usize]);
            }
        }
        let angle = BranchingAngle::new(p.direction.branching_angle_rad);
        let bud_site_ok = |tip: Vec3| bud_site_ok(p, tip) && slot.clear_of_obstacles(tip);
        let ctx = ShootContext {
            direction: &p.direction,
            internode_length_m: p.growth.internode_length_m,
            max_metamers: p.growth.max_metamers_per_shoot,
            iteration: iter,
            seed: self.seed,
            bud_site_ok: &bud_site_ok,
        };
        let max_n = p.growth.max_internodes as usize;
        let grown_from = skel.len();
        let starts: Vec<ShootStart> = s
            .growing
            .iter()
            .map(|&k| {
                let k = k as usize;
                let b = buds.ids[k];
                let node = &skel.internodes[b.internode()];
                ShootStart {
                    parent: b.internode() as u32,
                    lateral: b.is_lateral(),
                    base: buds.pos[k],
                    heading: buds.dir[k],
                    reference: if b.is_lateral() {
                        angle.lateral_frame(node).1
                    } else {
                        node.frame_ref
                    },
                    order: node.axis_order + b.is_lateral() as u16,
                    optimal: s.v[k],
                    v: s.resource.of(b),
                }
            })
            .collect();
        grow_shoots(&mut skel.internodes, &starts, &ctx, max_n.saturating_sub(grown_from));
        for node in &skel.internodes[grown_from..] {
            env.node_added(placement.point(node.tip_plant_m()), slot.caster);
        }
        if skel.len() >= max_n && self.stop.is_none() {
            self.stop = Some(StopReason::MaxInternodes);
        }

        // 4. Shedding (new shoots are never marked: their parents were not).
        if marked > 0 {
            s.shed.resize(skel.len(), false);
            shedding::remove_shed(skel, &s.shed, |tip| env.node_removed(placement.point(tip), slot.caster));
            // Keep the cached r^n of the survivors: compaction keeps their order, and this
            // iteration's shoots lie beyond the cache and are never shed. Recomputing the whole
            // tree after every shed would make each iteration cost the whole tree.
            let shed = &s.shed;
            let mut k = 0;
            s.pipe_pow.retain(|_| {
                k += 1;
                !shed[k - 1]
            });
            self.shed_total += marked as u64;
        }

        // 5. Pipe model.
        s.update_radii(skel, p);

        // Nothing grew, was shed or consumed, and allocation will not change: every later
        // iteration would repeat this one, so stop (e.g. buds circling the last few markers with
        // too little resource to reach them).
        let schedule_fixed = a.model == AllocationModel::Priority || a.lambda_start == a.lambda_end;
        if self.stop.is_none() && skel.len() == grown_from && marked == 0 && !markers_consumed && schedule_fixed {
            self.stop = Some(StopReason::NoGrowth);
        }
        Ok(true)
    }
}

/// Grows `preset` from `seed` to the end.
pub fn grow(preset: &Preset, seed: Seed) -> Result<Grown, GrowthError> {
    Grower::new(preset, seed)?.run()
}

/// True when a bud at `tip` could ever get light: above ground and, in shadow mode, inside the
/// volume (space colonisation's markers already lie inside it). A bud anywhere else is dead from
/// the start, decided once at creation rather than every iteration.
fn bud_site_ok(p: &Preset, tip: Vec3) -> bool {
    let gate = match p.environment.kind {
        EnvironmentKind::ShadowPropagation => p.volume.as_ref(),
        EnvironmentKind::SpaceColonisation => None,
    };
    tip.y >= 0.0 && gate.is_none_or(|vol| vol.contains(tip))
}
