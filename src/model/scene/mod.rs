//! Scenes: many plants on one ground, grown together in one environment (stands, rows, a tree
//! beside a building). A scene file ([`mod@file`]) places plants by hand and scatters more
//! (Poisson-disk sampling); [`Scene::load`] reads it, loads every preset it names once, applies its
//! overrides and checks everything, so that growing it ([`grow_scene`]) cannot fail on the
//! file's values.

pub mod camera;
pub mod file;
pub mod measure;
mod save;
mod scatter;
pub mod tiles;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use glam::Vec3;
use thiserror::Error;

pub use camera::PlantView;
pub use file::{PlacedPlant, SCENE_FORMAT_VERSION, Scatter, SceneCamera, SceneFile, SceneShadow, SceneTiles, Species};
pub use save::relative_path;

use crate::model::environment::volume::{GrowthVolume, Shape};
use crate::model::growth::stand::{GrownStand, Placement, StandGrower, StandOptions, StandPlant};
use crate::model::growth::{Grown, GrowthError};
use crate::model::options::FieldProblem;
use crate::model::preset::{EnvironmentKind, Preset, PresetError, apply_override, validate};
use crate::model::seed::{Seed, mix64};

/// Why a scene could not be loaded. File paths come last in messages.
#[derive(Debug, Error)]
pub enum SceneError {
    /// The file could not be read.
    #[error("{action} failed: {source}: {path}")]
    Io {
        /// What was being done.
        action: &'static str,
        /// The OS error.
        source: std::io::Error,
        /// The file.
        path: PathBuf,
    },
    /// The path names a folder or nothing.
    #[error("no scene file there: {0}")]
    NotAFile(PathBuf),
    /// Malformed RON, an unknown field or a wrong type.
    #[error("{location}: {field}{message}: {path}")]
    Parse {
        /// `line:column` in the file.
        location: String,
        /// Field path (`"plants[2].yaw_deg: "`), or empty when unknown.
        field: String,
        /// What was wrong.
        message: String,
        /// The file.
        path: PathBuf,
    },
    /// Values out of range (every one found).
    #[error("{}: {path}", problems.iter().map(|p| p.to_string()).collect::<Vec<_>>().join("; "))]
    Invalid {
        /// Every problem found, named by field path.
        problems: Vec<FieldProblem>,
        /// The scene file.
        path: PathBuf,
    },
    /// The scene could not be written as RON (an internal error).
    #[error("internal error writing the scene as RON (please report): {0}")]
    Serialise(String),
    /// A preset the scene names failed to load, or does not suit a scene.
    #[error("{field}: {message}: {path}")]
    Preset {
        /// Where the scene names it (`plants[3].preset`, `scatter[0].species[1].preset`, `set[0]`).
        field: String,
        /// What was wrong (a preset error ends with the preset's own path).
        message: String,
        /// The scene file.
        path: PathBuf,
    },
}

/// One plant of a loaded scene: its preset (overrides applied, iterations set), seed and place.
#[derive(Clone, Debug)]
pub struct ScenePlant {
    /// Where the scene file declares it: `plants[3]`, or `scatter[0] #12`.
    pub label: String,
    /// The preset file, as resolved from the scene's folder.
    pub preset_file: PathBuf,
    /// The preset, ready to grow.
    pub preset: Preset,
    /// Its seed.
    pub seed: Seed,
    /// Trunk base `(x, z)` (m, scene space).
    pub position_m: [f32; 2],
    /// Rotation about +Y (degrees).
    pub yaw_deg: f32,
    /// Stand iteration at which it appears.
    pub start_iteration: u32,
}

impl ScenePlant {
    /// Where the plant stands: its trunk base and yaw.
    pub fn placement(&self) -> Placement {
        Placement::new(
            Vec3::new(self.position_m[0], 0.0, self.position_m[1]),
            self.yaw_deg.to_radians(),
        )
    }
}

/// A loaded, checked scene.
#[derive(Clone, Debug)]
pub struct Scene {
    /// Name from the file.
    pub name: String,
    /// Half the ground's side (m).
    pub ground_half_size_m: f32,
    /// The shared shadow grid's voxel edge (m).
    pub voxel_size_m: f32,
    /// The grid's voxel budget.
    pub max_grid_voxels: u64,
    /// Obstacles (scene space).
    pub obstacles: Vec<Shape>,
    /// Every plant, placed ones first, then each scatter's in order.
    pub plants: Vec<ScenePlant>,
    /// Whether the plants grow together ([`grow_scene`]) or as variants ([`grow_variants`]).
    pub competition: bool,
    /// Variants per species without competition.
    pub variants: u32,
    /// The scene's seed (the variants' seeds, each plant's variant).
    pub seed: Seed,
    /// The camera each plant's detail is chosen for (`None`: whole chains).
    pub camera: Option<SceneCamera>,
    /// How the scene is cut into tiles grown apart.
    pub tiles: SceneTiles,
    /// Where every plant may grow (scene space; space-colonisation plants share its markers).
    pub volume: Option<GrowthVolume>,
}

/// One variant of a species, grown alone.
#[derive(Clone, Debug)]
pub struct SceneVariant {
    /// Its name: the preset's, its start iteration when not 0, and its number.
    pub name: String,
    /// The preset file.
    pub preset_file: PathBuf,
    /// The preset it grew with (that of its species' plants).
    pub preset: Preset,
    /// Its seed.
    pub seed: Seed,
    /// The grown plant.
    pub grown: Grown,
}

/// A scene grown without competition: every species' variants, and which one each plant is.
#[derive(Clone, Debug)]
pub struct GrownVariants {
    /// Species by species (in the order their first plant appears), each one's variants in
    /// order.
    pub variants: Vec<SceneVariant>,
    /// For each plant of the scene, its variant (an index into `variants`).
    pub plant_variant: Vec<usize>,
}

/// The species of `scene` as variants group them: a preset file with a start iteration (plants
/// of one file starting later are younger, so a species of their own), in the order each first
/// appears; and each plant's species.
fn species_of(scene: &Scene) -> (Vec<usize>, Vec<usize>) {
    let mut firsts: Vec<usize> = Vec::new();
    let mut of_plant = Vec::with_capacity(scene.plants.len());
    for (i, p) in scene.plants.iter().enumerate() {
        let same = |&&f: &&usize| {
            let q = &scene.plants[f];
            q.preset_file == p.preset_file && q.start_iteration == p.start_iteration
        };
        match firsts.iter().position(|f| same(&f)) {
            Some(k) => of_plant.push(k),
            None => {
                firsts.push(i);
                of_plant.push(firsts.len() - 1);
            }
        }
    }
    (firsts, of_plant)
}

/// Grows `scene` without competition: `scene.variants` plants per species, each alone (its
/// preset's own environment, at the origin), their seeds from the scene's seed; every plant
/// of the scene is one of its species' variants, chosen from the scene's seed and its index.
pub fn grow_variants(scene: &Scene) -> Result<GrownVariants, GrowthError> {
    let (firsts, of_plant) = species_of(scene);
    let k = scene.variants.max(1) as usize;
    let mut variants = Vec::with_capacity(firsts.len() * k);
    for (s, &first) in firsts.iter().enumerate() {
        let p = &scene.plants[first];
        for v in 0..k {
            let seed = Seed(mix64(mix64(scene.seed.0 ^ 0x7A21_A470) ^ ((s as u64) << 32 | v as u64)) >> 1);
            let grown = crate::model::growth::grow(&p.preset, seed)?;
            let mut name = p.preset.name.clone();
            if p.start_iteration > 0 {
                name.push_str(&format!(" from {}", p.start_iteration));
            }
            variants.push(SceneVariant {
                name: format!("{name} variant {}", v + 1),
                preset_file: p.preset_file.clone(),
                preset: p.preset.clone(),
                seed,
                grown,
            });
        }
    }
    let plant_variant = of_plant
        .iter()
        .enumerate()
        .map(|(i, &s)| s * k + (mix64(mix64(scene.seed.0 ^ 0x0C40_1CE5) ^ i as u64) % k as u64) as usize)
        .collect();
    Ok(GrownVariants {
        variants,
        plant_variant,
    })
}

/// Grows every plant of `scene` together, in one shadow grid.
pub fn grow_scene(scene: &Scene) -> Result<GrownStand, GrowthError> {
    let mut stand = StandGrower::new(&scene.stand_options(), scene.stand_plants())?;
    while stand.step()? {}
    stand.finish()
}

impl Scene {
    /// What the stand grower needs of the scene as a whole.
    pub fn stand_options(&self) -> StandOptions {
        StandOptions {
            voxel_size_m: self.voxel_size_m,
            max_grid_voxels: self.max_grid_voxels,
            ground_min_m: [-self.ground_half_size_m; 2],
            ground_max_m: [self.ground_half_size_m; 2],
            obstacles: self.obstacles.clone(),
            volume: self.volume.clone(),
            marker_seed: Seed(mix64(self.seed.0 ^ 0x3A2C_E125)),
        }
    }

    /// The plants as the stand grower takes them.
    pub fn stand_plants(&self) -> Vec<StandPlant> {
        self.plants
            .iter()
            .map(|p| StandPlant {
                preset: p.preset.clone(),
                seed: p.seed,
                placement: p.placement(),
                start_iteration: p.start_iteration,
            })
            .collect()
    }

    /// Reads, parses and checks a scene file and loads its presets.
    pub fn load(path: &Path) -> Result<Self, SceneError> {
        if !path.is_file() {
            return Err(SceneError::NotAFile(path.to_path_buf()));
        }
        let text = std::fs::read_to_string(path).map_err(|source| SceneError::Io {
            action: "read",
            source,
            path: path.to_path_buf(),
        })?;
        let file = Self::parse(&text, path)?;
        let dir = path.parent().unwrap_or(Path::new("."));
        Self::from_file(&file, dir, path)
    }

    /// Parses scene RON text; `path` is only used in messages. Does not check ranges.
    pub fn parse(text: &str, path: &Path) -> Result<SceneFile, SceneError> {
        crate::model::preset::parse_ron::<SceneFile>(text).map_err(|(location, field, message)| SceneError::Parse {
            location,
            field,
            message,
            path: path.to_path_buf(),
        })
    }

    /// Checks `file`, loads its presets (relative to `dir`) and places its plants; `path` names
    /// the scene in messages.
    pub fn from_file(file: &SceneFile, dir: &Path, path: &Path) -> Result<Self, SceneError> {
        let invalid = |problems: Vec<FieldProblem>| SceneError::Invalid {
            problems,
            path: path.to_path_buf(),
        };
        let problems = file.check();
        if !problems.is_empty() {
            return Err(invalid(problems));
        }
        let preset_error = |field: String, message: String| SceneError::Preset {
            field,
            message,
            path: path.to_path_buf(),
        };
        // Each preset file loads once, however many plants use it.
        let mut presets: BTreeMap<PathBuf, Preset> = BTreeMap::new();
        let mut load = |field: &str, rel: &Path| -> Result<(PathBuf, Preset), SceneError> {
            let full = dir.join(rel);
            if let Some(p) = presets.get(&full) {
                return Ok((full, p.clone()));
            }
            let mut p = Preset::load(&full).map_err(|e| preset_error(field.into(), e.to_string()))?;
            for (i, o) in file.set.iter().enumerate() {
                p = apply_override(&p, o).map_err(|e| preset_error(format!("set[{i}]"), override_message(e)))?;
            }
            presets.insert(full.clone(), p.clone());
            Ok((full, p))
        };
        let mut plants = Vec::new();
        for (i, pp) in file.plants.iter().enumerate() {
            let (full, preset) = load(&format!("plants[{i}].preset"), &pp.preset)?;
            plants.push(ScenePlant {
                label: format!("plants[{i}]"),
                preset_file: full,
                seed: Seed(pp.seed),
                preset,
                position_m: pp.position_m,
                yaw_deg: pp.yaw_deg,
                start_iteration: pp.start_iteration,
            });
        }
        let blocked = |p: [f32; 2]| {
            let at = Vec3::new(p[0], 0.01, p[1]);
            file.obstacles.iter().position(|o| o.signed_distance_m(at) <= 0.0)
        };
        let mut problems = Vec::new();
        for (i, p) in plants.iter().enumerate() {
            if let Some(k) = blocked(p.position_m) {
                problems.push(FieldProblem {
                    path: format!("plants[{i}].position_m"),
                    value: format!("{:?}", p.position_m),
                    expected: format!("a place outside obstacles[{k}]"),
                });
            }
        }
        if !problems.is_empty() {
            return Err(invalid(problems));
        }
        for (i, s) in file.scatter.iter().enumerate() {
            let species = s
                .species
                .iter()
                .enumerate()
                .map(|(k, sp)| load(&format!("scatter[{i}].species[{k}].preset"), &sp.preset))
                .collect::<Result<Vec<_>, _>>()?;
            let taken: Vec<[f32; 2]> = plants.iter().map(|p| p.position_m).collect();
            let half = file.ground_half_size_m - s.margin_m;
            let packed = scatter::poisson_disk(half, s.min_spacing_m, Seed(s.seed), &taken, &|p| blocked(p).is_some());
            let count = file.scatter_count(s) as usize;
            let Some(points) = scatter::thin(&packed, count, Seed(s.seed)) else {
                return Err(invalid(vec![FieldProblem {
                    path: format!("scatter[{i}].density_per_ha"),
                    value: s.density_per_ha.to_string(),
                    expected: format!(
                        "at most what min_spacing_m = {} leaves room for on this ground: {} plants \
                         ({:.0} per ha), not {count}",
                        s.min_spacing_m,
                        packed.len(),
                        packed.len() as f64 * 10_000.0 / (2.0 * half as f64).powi(2)
                    ),
                }]));
            };
            let weights: f64 = s.species.iter().map(|sp| sp.weight as f64).sum();
            for (k, at) in points.into_iter().enumerate() {
                let draw = |j: u64| mix64(mix64(s.seed ^ 0x5CA7_7E12) ^ (k as u64 * 4 + j));
                let pick = crate::model::seed::unit_f32(draw(0)) as f64 * weights;
                let mut acc = 0.0;
                let which = s
                    .species
                    .iter()
                    .position(|sp| {
                        acc += sp.weight as f64;
                        pick < acc
                    })
                    .unwrap_or(s.species.len() - 1);
                let (full, preset) = species[which].clone();
                plants.push(ScenePlant {
                    label: format!("scatter[{i}] #{k}"),
                    preset_file: full,
                    preset,
                    seed: Seed(draw(1) >> 1),
                    position_m: at,
                    yaw_deg: crate::model::seed::unit_f32(draw(2)) * 360.0,
                    start_iteration: s.start_iteration,
                });
            }
        }
        // One environment for all: a grid, or one marker set whose radii every plant reads.
        if let Some(first) = plants.first() {
            let radii = |p: &Preset| {
                let (m, l) = (&p.environment.markers, p.growth.internode_length_m);
                [
                    m.occupancy_radius_internodes * l,
                    m.perception_radius_internodes * l,
                    m.perception_half_angle_rad,
                ]
            };
            for p in &plants {
                let kind = p.preset.environment.kind;
                let expected = if kind != first.preset.environment.kind {
                    Some(format!(
                        "the environment.kind of {} ({:?}): a scene's plants share one environment",
                        first.label, first.preset.environment.kind
                    ))
                } else if kind == EnvironmentKind::SpaceColonisation && radii(&p.preset) != radii(&first.preset) {
                    Some(format!(
                        "the marker radii of {} in metres (occupancy, perception: {:?} m and angle): plants \
                         sharing markers perceive and occupy them alike",
                        first.label,
                        &radii(&first.preset)[..2]
                    ))
                } else {
                    None
                };
                if let Some(expected) = expected {
                    return Err(preset_error(
                        format!("{} ({})", p.label, file_name(&p.preset_file)),
                        format!("environment.kind = {kind:?}: expected {expected}"),
                    ));
                }
            }
        }
        // Each plant's own length of growth, then the shared grid's voxel.
        let mut problems = Vec::new();
        for p in &mut plants {
            if let Some(n) = file.iterations {
                if p.start_iteration > n {
                    problems.push(FieldProblem {
                        path: format!("{}.start_iteration", p.label),
                        value: p.start_iteration.to_string(),
                        expected: format!("at most the scene's iterations ({n})"),
                    });
                }
                p.preset.growth.iterations = n.saturating_sub(p.start_iteration);
            }
        }
        let voxel_size_m = file.shadow.voxel_size_m.unwrap_or_else(|| {
            plants
                .iter()
                .map(|p| p.preset.environment.shadow.voxel_size_m)
                .fold(0.1_f32, f32::max)
        });
        // Every plant's shade must be affordable at the shared voxel: its depth and perception
        // in whole voxels within the grid's limits, as its own grid would check.
        let mut checked = std::collections::BTreeSet::new();
        for p in &plants {
            if !checked.insert(p.preset_file.clone()) {
                continue;
            }
            let mut at_voxel = p.preset.clone();
            at_voxel.environment.shadow.voxel_size_m = voxel_size_m;
            for mut problem in validate(&at_voxel) {
                problem.path = format!("{} ({}): {}", p.label, file_name(&p.preset_file), problem.path);
                problems.push(problem);
            }
        }
        if !problems.is_empty() {
            return Err(invalid(problems));
        }
        Ok(Scene {
            name: file.name.clone(),
            ground_half_size_m: file.ground_half_size_m,
            voxel_size_m,
            max_grid_voxels: file.shadow.max_grid_voxels,
            obstacles: file.obstacles.clone(),
            plants,
            competition: file.competition,
            variants: file.variants,
            seed: Seed(file.seed),
            camera: file.camera,
            tiles: file.tiles,
            volume: file.volume.clone(),
        })
    }
}

/// A path's last component, for messages.
fn file_name(p: &Path) -> String {
    p.file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default()
}

/// An override's complaint without the command line's `--set` framing.
fn override_message(e: PresetError) -> String {
    match e {
        PresetError::Override { assignment, message } => format!("{assignment:?}: {message}"),
        other => other.to_string(),
    }
}
