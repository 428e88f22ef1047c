//! Growing many plants together: one shadow grid spanning the stand, every plant stepped in
//! lockstep, each with its own preset (bud fate, allocation, shedding, its own shade pyramid
//! and perception), all reading the same shade.
//!
//! A stand iteration is the single plant's iteration for every plant at once: every plant whose
//! start has come reads the grid as of the last flush and queues what it grew and shed, then
//! one flush casts all of it. Reads never see a queued node, so plant order does not matter:
//! plants step in index order and each one's own work is parallel as before, so a stand is the
//! same bits for any thread count. A stand of one plant at the origin on its own preset's voxel
//! is that plant grown alone, bit for bit.
//!
//! Each plant casts and reads with its own preset's `environment.shadow` (in metres) on the
//! grid's one voxel: its own shade depth, falloff, full light and perception, so every species
//! keeps the form its preset was tuned for. Obstacles are solids no bud grows into; their
//! surface voxels cast the default shade ([`crate::model::preset::ShadowOptions`]' defaults),
//! so a wall darkens the air beside it and buds turn away from it.

use glam::{IVec3, Quat, Vec3};

use super::{Grown, GrowthError, Plant, Slot};
use crate::model::environment::markers::MarkerSet;
use crate::model::environment::shadow_grid::ShadowGrid;
use crate::model::environment::volume::{GrowthVolume, Shape};
use crate::model::environment::{CasterId, Environment, EnvironmentError, ShadowOptions};
use crate::model::preset::{EnvironmentKind, Preset};
use crate::model::seed::Seed;

/// Where a plant stands: plant space (origin at its trunk base) to scene space, a rotation
/// about +Y (yaw) then a translation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Placement {
    /// The trunk base in scene space (m).
    pub translation_m: Vec3,
    /// Rotation about +Y (rad, counter-clockwise seen from above: +X turns toward −Z).
    pub yaw_rad: f32,
    rotation: Quat,
}

impl Placement {
    /// At the origin, unturned.
    pub const IDENTITY: Placement = Placement {
        translation_m: Vec3::ZERO,
        yaw_rad: 0.0,
        rotation: Quat::IDENTITY,
    };

    /// A plant at `translation_m` turned by `yaw_rad` about +Y.
    pub fn new(translation_m: Vec3, yaw_rad: f32) -> Self {
        Self {
            translation_m,
            yaw_rad,
            rotation: Quat::from_rotation_y(yaw_rad),
        }
    }

    /// The rotation (glTF's node `rotation`).
    pub fn rotation(&self) -> Quat {
        self.rotation
    }

    /// True at the origin, unturned: plant space is scene space.
    pub fn is_identity(&self) -> bool {
        self.translation_m == Vec3::ZERO && self.yaw_rad == 0.0
    }

    /// A plant-space point in scene space.
    #[inline]
    pub fn point(&self, p: Vec3) -> Vec3 {
        if self.is_identity() {
            p
        } else {
            self.rotation * p + self.translation_m
        }
    }

    /// A plant-space direction in scene space.
    #[inline]
    pub fn direction(&self, d: Vec3) -> Vec3 {
        self.rotation * d
    }

    /// A scene-space direction in plant space.
    #[inline]
    pub fn direction_to_plant(&self, d: Vec3) -> Vec3 {
        self.rotation.inverse() * d
    }

    /// A scene-space point in plant space.
    #[inline]
    pub fn point_to_plant(&self, p: Vec3) -> Vec3 {
        self.rotation.inverse() * (p - self.translation_m)
    }
}

/// One plant of a stand.
#[derive(Clone, Debug)]
pub struct StandPlant {
    /// Its preset (validated), with the iterations it grows.
    pub preset: Preset,
    /// Its seed.
    pub seed: Seed,
    /// Where it stands.
    pub placement: Placement,
    /// Stand iteration at which its seedling appears.
    pub start_iteration: u32,
}

/// What the stand as a whole grows in.
#[derive(Clone, Debug)]
pub struct StandOptions {
    /// The shared grid's voxel edge (m).
    pub voxel_size_m: f32,
    /// The grid's voxel budget.
    pub max_grid_voxels: u64,
    /// The ground's corner of least `(x, z)` (m): the grid is laid out over the ground from the
    /// start (a tile of a scene lays it out over the tile and its margin).
    pub ground_min_m: [f32; 2],
    /// The ground's corner of greatest `(x, z)` (m).
    pub ground_max_m: [f32; 2],
    /// Solids no bud grows into, whose surfaces shade (scene space).
    pub obstacles: Vec<Shape>,
    /// Where every plant's buds may grow (scene space), on top of each preset's own volume;
    /// plants sharing markers take theirs from it in place of their own volumes.
    pub volume: Option<GrowthVolume>,
    /// Seed of the markers sampled in `volume`.
    pub marker_seed: Seed,
}

/// What every plant of a stand grows among: the obstacles and the stand's volume.
struct World {
    obstacles: Vec<Shape>,
    volume: Option<GrowthVolume>,
}

impl World {
    /// Where a plant with `caster` at `placement` grows.
    fn slot<'a>(&'a self, caster: CasterId, placement: &'a Placement) -> Slot<'a> {
        Slot {
            caster,
            placement,
            obstacles: &self.obstacles,
            volume: self.volume.as_ref(),
        }
    }
}

/// A plant of the stand and, once it has started, its growth.
struct Member {
    plan: StandPlant,
    caster: CasterId,
    plant: Option<Plant>,
}

/// Many plants in one environment, stepped one stand iteration at a time.
pub struct StandGrower {
    env: Environment,
    markers_initial: u64,
    world: World,
    members: Vec<Member>,
    iteration: u32,
    end: u32,
}

/// A grown stand: each plant as a single plant would be, in the order given.
#[derive(Clone, Debug)]
pub struct GrownStand {
    /// The plants' skeletons (plant space) and reports.
    pub plants: Vec<Grown>,
    /// Stand iterations run.
    pub iterations: u32,
    /// Voxels the shared grid allocated.
    pub grid_voxels: u64,
    /// Bytes the shared grid holds.
    pub grid_bytes: u64,
    /// Markers the shared set started with (space colonisation; 0 in a grid).
    pub markers_initial: u64,
    /// Markers left at the end.
    pub markers_left: u64,
}

impl StandGrower {
    /// Lays out the shared environment and plans every plant (none has started yet: the first
    /// [`Self::step`] plants those starting at 0). Shadow-propagation plants share a grid over
    /// the ground, with the obstacles' shade cast; space-colonisation plants share one marker
    /// set (sampled as `shared_markers` says). A stand holds plants of one kind.
    pub fn new(options: &StandOptions, plants: Vec<StandPlant>) -> Result<Self, GrowthError> {
        let markers = plants
            .iter()
            .filter(|p| p.preset.environment.kind == EnvironmentKind::SpaceColonisation)
            .count();
        if markers == 0 {
            return Self::in_shadow(options, plants);
        }
        if markers < plants.len() {
            return Err(GrowthError::MixedStand);
        }
        let env = Environment::Markers(shared_markers(&plants, options)?);
        let members = plants
            .into_iter()
            .map(|plan| Member {
                caster: 0,
                plan,
                plant: None,
            })
            .collect();
        Ok(Self::of(env, options, members))
    }

    /// The stand's end and state, all plants planned, none started.
    fn of(env: Environment, options: &StandOptions, members: Vec<Member>) -> Self {
        let end = members
            .iter()
            .map(|m| m.plan.start_iteration.saturating_add(m.plan.preset.growth.iterations))
            .max()
            .unwrap_or(0);
        Self {
            markers_initial: env.marker_count() as u64,
            env,
            world: World {
                obstacles: options.obstacles.clone(),
                volume: options.volume.clone(),
            },
            members,
            iteration: 0,
            end,
        }
    }

    /// [`Self::new`] for shadow-propagation plants: one grid, one caster per distinct shade.
    fn in_shadow(options: &StandOptions, plants: Vec<StandPlant>) -> Result<Self, GrowthError> {
        let mut grid = ShadowGrid::shared(options.voxel_size_m, options.max_grid_voxels);
        // One caster per distinct shade: a stand of one species holds one.
        let mut kinds: Vec<(ShadowOptions, CasterId)> = Vec::new();
        let mut caster_of = |grid: &mut ShadowGrid, o: &ShadowOptions| {
            let key = ShadowOptions {
                voxel_size_m: 0.0,
                max_grid_voxels: 0,
                ..o.clone()
            };
            if let Some(&(_, id)) = kinds.iter().find(|(k, _)| *k == key) {
                return id;
            }
            let id = grid.add_caster(o);
            kinds.push((key, id));
            id
        };
        let members: Vec<Member> = plants
            .into_iter()
            .map(|plan| Member {
                caster: caster_of(&mut grid, &plan.preset.environment.shadow),
                plan,
                plant: None,
            })
            .collect();
        let (lo, hi) = (options.ground_min_m, options.ground_max_m);
        grid.reserve(
            Vec3::new(lo[0], 0.0, lo[1]),
            Vec3::new(hi[0], options.voxel_size_m, hi[1]),
        )?;
        if !options.obstacles.is_empty() {
            let walls = caster_of(&mut grid, &ShadowOptions::default());
            for o in &options.obstacles {
                queue_surface(&mut grid, o, walls, options.max_grid_voxels)?;
            }
        }
        let mut env = Environment::Shadow(grid);
        env.flush()?;
        Ok(Self::of(env, options, members))
    }

    /// Stand iterations run so far.
    pub fn iteration(&self) -> u32 {
        self.iteration
    }

    /// Runs one stand iteration: plants starting now appear, then every plant grows one
    /// iteration; false (and nothing done) once every plant has had all its iterations.
    pub fn step(&mut self) -> Result<bool, GrowthError> {
        if self.iteration >= self.end {
            return Ok(false);
        }
        let t = self.iteration;
        for m in &mut self.members {
            if m.plant.is_none() && m.plan.start_iteration == t {
                let slot = self.world.slot(m.caster, &m.plan.placement);
                let plant = Plant::new(&m.plan.preset, m.plan.seed, &slot)?;
                plant.seedling_added(&mut self.env, &slot);
                m.plant = Some(plant);
            }
        }
        self.env.flush()?;
        if let Environment::Markers(_) = self.env {
            self.step_sharing_markers()?;
        } else {
            for m in &mut self.members {
                if let Some(plant) = &mut m.plant {
                    let slot = self.world.slot(m.caster, &m.plan.placement);
                    plant.step(&mut self.env, &slot)?;
                }
            }
        }
        self.env.flush()?;
        self.iteration += 1;
        Ok(true)
    }

    /// One iteration of space-colonisation plants sharing markers: every plant's buds are
    /// evaluated at once, so each marker goes to the nearest bud of any plant (ties to the lower
    /// plant, then the lower bud) and every occupancy sphere removes markers for all; then each
    /// plant grows from what its buds got. Plant order fixes the ties only, so the stand is the
    /// same bits for any thread count.
    fn step_sharing_markers(&mut self) -> Result<(), GrowthError> {
        let (mut pos, mut dir, mut fresh) = (Vec::new(), Vec::new(), Vec::new());
        let mut spans = Vec::new();
        for (k, m) in self.members.iter_mut().enumerate() {
            let Some(plant) = &mut m.plant else { continue };
            let slot = self.world.slot(m.caster, &m.plan.placement);
            if plant.begin_step(true, &slot) {
                let (p, d, f) = plant.perceived_buds(&slot);
                spans.push((k, pos.len(), p.len()));
                pos.extend_from_slice(p);
                dir.extend_from_slice(d);
                fresh.extend_from_slice(f);
            }
        }
        let (mut q, mut v) = (vec![0.0; pos.len()], vec![Vec3::ZERO; pos.len()]);
        let before = self.env.marker_count();
        self.env.evaluate((&pos, &dir), &fresh, 0, &mut q, &mut v);
        let consumed = before != self.env.marker_count();
        for (k, start, len) in spans {
            let m = &mut self.members[k];
            let Some(plant) = &mut m.plant else { continue };
            let (pq, pv) = plant.exposure_mut();
            pq.copy_from_slice(&q[start..start + len]);
            pv.copy_from_slice(&v[start..start + len]);
            let slot = self.world.slot(m.caster, &m.plan.placement);
            plant.end_step(&mut self.env, &slot, consumed)?;
        }
        Ok(())
    }

    /// The skeleton of plant `k` as grown so far (`None` before it starts).
    pub fn skeleton(&self, k: usize) -> Option<&crate::model::skeleton::Skeleton> {
        self.members.get(k)?.plant.as_ref().map(Plant::skeleton)
    }

    /// Ends growth where it stands; a plant that never started is its seedling.
    pub fn finish(self) -> Result<GrownStand, GrowthError> {
        let (grid_voxels, grid_bytes) = match &self.env {
            Environment::Shadow(g) => (g.voxel_count() as u64, g.bytes() as u64),
            Environment::Markers(_) => (0, 0),
        };
        let (markers_initial, markers_left) = (self.markers_initial, self.env.marker_count() as u64);
        let mut plants = Vec::with_capacity(self.members.len());
        for m in self.members {
            let plant = match m.plant {
                Some(p) => p,
                None => {
                    let slot = self.world.slot(m.caster, &m.plan.placement);
                    Plant::new(&m.plan.preset, m.plan.seed, &slot)?
                }
            };
            let mut grown = plant.finish(grid_bytes.max(self.env.bytes() as u64));
            grown.report.markers_initial = markers_initial;
            grown.report.markers_left = markers_left;
            plants.push(grown);
        }
        Ok(GrownStand {
            plants,
            iterations: self.iteration,
            grid_voxels,
            grid_bytes,
            markers_initial,
            markers_left,
        })
    }
}

/// The markers space-colonisation plants share: the stand's volume sampled at the first plant's
/// density from the stand's marker seed; or, without one, each plant's own growth volume,
/// placed, sampled from its own seed at its preset's density (a plant alone at the origin gets
/// exactly its own markers), where no plant before it (by place, then seed) has the point in its
/// volume (so overlapping crowns see one density, not the sum). None inside an obstacle. The radii are the
/// first plant's (a scene checks that every plant's are the same in metres).
fn shared_markers(plants: &[StandPlant], options: &StandOptions) -> Result<MarkerSet, GrowthError> {
    let first = plants.first().ok_or(GrowthError::NeedsVolume)?;
    let obstacles = &options.obstacles;
    let mut positions = Vec::new();
    if let Some(volume) = &options.volume {
        let m = &first.preset.environment.markers;
        positions = MarkerSet::sample_positions(volume, m.density_per_m3, m.max_markers, options.marker_seed)?;
        positions.retain(|&at| obstacles.iter().all(|o| o.signed_distance_m(at) > 0.0));
    }
    // Where volumes overlap, the plant first by place (then seed) samples the point: an order
    // of the plants themselves, not of the list, so a tile of a scene samples as the scene does.
    let key = |p: &StandPlant| (p.placement.translation_m.x, p.placement.translation_m.z, p.seed.0);
    let before = |a: &StandPlant, b: &StandPlant| {
        let (ka, kb) = (key(a), key(b));
        ka.0.total_cmp(&kb.0)
            .then(ka.1.total_cmp(&kb.1))
            .then(ka.2.cmp(&kb.2))
            .is_lt()
    };
    for p in plants.iter().filter(|_| options.volume.is_none()) {
        let m = &p.preset.environment.markers;
        let volume = p.preset.volume.as_ref().ok_or(GrowthError::NeedsVolume)?;
        let own = MarkerSet::sample_positions(volume, m.density_per_m3, m.max_markers, p.seed)?;
        positions.extend(own.into_iter().map(|q| p.placement.point(q)).filter(|&at| {
            let taken = plants.iter().any(|e| {
                before(e, p)
                    && e.preset
                        .volume
                        .as_ref()
                        .is_some_and(|v| v.contains(e.placement.point_to_plant(at)))
            });
            !taken && obstacles.iter().all(|o| o.signed_distance_m(at) > 0.0)
        }));
        if positions.len() as u64 > m.max_markers {
            return Err(EnvironmentError::TooManyMarkers {
                markers: positions.len() as f64,
                max: m.max_markers,
            }
            .into());
        }
    }
    if positions.is_empty() {
        return Err(GrowthError::EmptyVolume {
            density_per_m3: first.preset.environment.markers.density_per_m3,
        });
    }
    let (m, l) = (
        &first.preset.environment.markers,
        first.preset.growth.internode_length_m,
    );
    Ok(MarkerSet::new(
        positions,
        m.occupancy_radius_internodes * l,
        m.perception_radius_internodes * l,
        m.perception_half_angle_rad,
    ))
}

/// Queues the surface voxels of obstacle `o` (those whose centre lies inside, less than a voxel
/// from its boundary) as nodes of `caster`: a solid shades the air beside and below its walls.
/// Refused when its bounds hold more voxels than the grid may.
fn queue_surface(grid: &mut ShadowGrid, o: &Shape, caster: CasterId, max_voxels: u64) -> Result<(), GrowthError> {
    let voxel = grid.voxel_size_m();
    let (lo, hi) = o.bounds_m();
    let (lo, hi) = (grid.voxel_of(lo), grid.voxel_of(hi));
    let n = (hi - lo + IVec3::ONE).as_i64vec3().max(glam::I64Vec3::ZERO);
    let voxels = n.x as u64 * n.y as u64 * n.z as u64;
    if voxels > max_voxels {
        return Err(EnvironmentError::GridTooLarge {
            voxels,
            max: max_voxels,
            voxel_size_m: voxel,
        }
        .into());
    }
    for z in lo.z..=hi.z {
        for y in lo.y.max(0)..=hi.y {
            for x in lo.x..=hi.x {
                let centre = (IVec3::new(x, y, z).as_vec3() + 0.5) * voxel;
                let d = o.signed_distance_m(centre);
                if d <= 0.0 && d > -voxel {
                    grid.queue_node(centre, caster, true);
                }
            }
        }
    }
    Ok(())
}
