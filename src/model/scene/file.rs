//! The scene file as written: RON with `format_version`, every struct `deny_unknown_fields`, and
//! the checks that refuse out-of-range and memory-exhausting values before anything is sampled,
//! loaded or grown. Metres, degrees for yaw (the file is read by people), Y up, the ground the
//! plane y = 0, scene space centred on the ground.

use std::path::PathBuf;

use serde::{Deserialize, Serialize};

use crate::model::environment::volume::{GrowthVolume, Shape, check_shape};
use crate::model::options::FieldProblem;

/// Version of the scene format written by this build.
pub const SCENE_FORMAT_VERSION: u32 = 1;

/// Most plants a scene may hold (explicit and scattered together).
pub const MAX_SCENE_PLANTS: u64 = 5000;

/// Largest ground half-size (m): a 10 km square.
const MAX_GROUND_HALF_SIZE_M: f32 = 5000.0;

/// Most cells the scatter's background grid may have (Bridson's grid of cell `r/√2`).
pub(crate) const MAX_SCATTER_CELLS: f64 = 16.0e6;

/// A scene file: ground, plants placed and scattered, obstacles, and the shared shadow grid.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneFile {
    /// Scene file format version (this build reads version 1).
    pub format_version: u32,
    /// Human-readable name.
    #[serde(default)]
    pub name: String,
    /// Free-text description.
    #[serde(default)]
    pub description: String,
    /// Half the side of the square ground, centred on the origin (m).
    pub ground_half_size_m: f32,
    /// The stand's age in iterations: every plant grows from its `start_iteration` to this one
    /// (its preset's `growth.iterations` becomes the difference). `None`: each plant grows its
    /// preset's own `growth.iterations` from its start.
    #[serde(default)]
    pub iterations: Option<u32>,
    /// `path=value` overrides applied to every plant's preset (as `sylva grow --set`).
    #[serde(default)]
    pub set: Vec<String>,
    /// The shared shadow grid.
    #[serde(default)]
    pub shadow: SceneShadow,
    /// Whether the plants grow together in one shadow grid (shading and crowding each other).
    /// `false`: each species (a preset file with a start iteration) grows `variants` plants
    /// alone, and every plant of it is one of them, drawn as an instance (a game's forest).
    #[serde(default = "default_competition")]
    pub competition: bool,
    /// Variants grown per species without competition (game practice: 3 to 5).
    #[serde(default = "default_variants")]
    pub variants: u32,
    /// Seed of the variants' own seeds and of which variant each plant is.
    #[serde(default)]
    pub seed: u64,
    /// Plants placed one by one.
    #[serde(default)]
    pub plants: Vec<PlacedPlant>,
    /// Plants scattered by Poisson-disk sampling.
    #[serde(default)]
    pub scatter: Vec<Scatter>,
    /// Solids no plant grows into and whose walls shade (scene space): `Box` and `Cylinder` (as
    /// growth volumes write them) for walls and buildings; every volume shape is accepted.
    #[serde(default)]
    pub obstacles: Vec<Shape>,
    /// Where every plant may grow (scene space), on top of each preset's own volume: a hedge's
    /// clipped shape, an espalier's wall. Space-colonisation plants share markers sampled in it
    /// (at the first plant's density) in place of their own volumes'. `None`: anywhere.
    #[serde(default)]
    pub volume: Option<GrowthVolume>,
    /// Where the scene will be seen from: each plant is exported with the detail its distance
    /// to this camera needs (as `sylva grow --view-distance` would export it alone). `None`:
    /// every plant keeps its whole chain. `sylva grow --camera` overrides it.
    #[serde(default)]
    pub camera: Option<SceneCamera>,
    /// How `sylva batch --scene FILE --tiles` cuts the ground into tiles that grow apart.
    #[serde(default)]
    pub tiles: SceneTiles,
}

/// Tiles of a scene grown apart (a landscape spread over machines): square tiles laid from the
/// ground's corner of least `(x, z)`; each grows the plants whose trunk stands on it together
/// with those within `margin_m` of it (its neighbours' influence), and keeps only its own.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SceneTiles {
    /// A tile's side (m).
    pub size_m: f32,
    /// How far beyond its edges a tile grows its neighbours' plants too (m): the farther, the
    /// closer each plant is to the scene grown whole, and the more each tile grows.
    pub margin_m: f32,
}

impl Default for SceneTiles {
    fn default() -> Self {
        Self {
            size_m: 40.0,
            margin_m: 15.0,
        }
    }
}

/// Most tiles a scene may be cut into.
pub const MAX_SCENE_TILES: u64 = 100_000;

impl SceneTiles {
    /// Every problem of the tiling's values on ground of half-side `ground_half_size_m`,
    /// fields named under `at` (`tiles`, or a command line's flags).
    pub fn check(&self, at: &str, ground_half_size_m: f32) -> Vec<FieldProblem> {
        let mut out = Vec::new();
        in_range(&mut out, &format!("{at}.size_m"), self.size_m as f64, 1.0, 10_000.0);
        in_range(&mut out, &format!("{at}.margin_m"), self.margin_m as f64, 0.0, 10_000.0);
        if out.is_empty() {
            let per_side = (2.0 * ground_half_size_m as f64 / self.size_m as f64).ceil();
            if per_side * per_side > MAX_SCENE_TILES as f64 {
                out.push(FieldProblem {
                    path: format!("{at}.size_m"),
                    value: self.size_m.to_string(),
                    expected: format!(
                        "tiles large enough that at most {MAX_SCENE_TILES} cover the ground ({:.0} would)",
                        per_side * per_side
                    ),
                });
            }
        }
        out
    }
}

/// The camera a scene is seen from (scene space, metres, Y up).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneCamera {
    /// The eye (m).
    pub position_m: [f32; 3],
    /// The point it looks at (m).
    pub target_m: [f32; 3],
    /// Vertical field of view (degrees).
    #[serde(default = "default_fov_deg")]
    pub fov_deg: f32,
    /// Screen (image) height (px).
    pub screen_height_px: f32,
}

/// The field of view when a camera names none (degrees), as `sylva grow --fov-deg`'s default.
pub const DEFAULT_CAMERA_FOV_DEG: f32 = 45.0;

fn default_fov_deg() -> f32 {
    DEFAULT_CAMERA_FOV_DEG
}

/// Farthest a camera may stand from the scene's centre, per coordinate (m).
const MAX_CAMERA_COORD_M: f64 = 1.0e6;

impl SceneCamera {
    /// Every problem of the camera's values, fields named under `at` (`camera`).
    pub fn check(&self, at: &str) -> Vec<FieldProblem> {
        let mut out = Vec::new();
        let m = MAX_CAMERA_COORD_M;
        for (name, v) in [("position_m", self.position_m), ("target_m", self.target_m)] {
            for (k, x) in v.iter().enumerate() {
                in_range(&mut out, &format!("{at}.{name}[{k}]"), *x as f64, -m, m);
            }
        }
        let (eye, target) = (glam::Vec3::from(self.position_m), glam::Vec3::from(self.target_m));
        if eye.distance(target) < 1e-3 {
            out.push(FieldProblem {
                path: format!("{at}.target_m"),
                value: format!("{:?}", self.target_m),
                expected: "a point at least 1 mm from position_m (the camera looks at it)".into(),
            });
        }
        in_range(&mut out, &format!("{at}.fov_deg"), self.fov_deg as f64, 0.1, 179.0);
        in_range(
            &mut out,
            &format!("{at}.screen_height_px"),
            self.screen_height_px as f64,
            1.0,
            100_000.0,
        );
        out
    }
}

fn default_competition() -> bool {
    true
}

/// Variants per species when the plants do not compete.
pub const DEFAULT_VARIANTS: u32 = 3;

/// Most variants per species.
pub const MAX_VARIANTS: u32 = 64;

fn default_variants() -> u32 {
    DEFAULT_VARIANTS
}

/// The one shadow grid every plant of a scene casts into and reads.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SceneShadow {
    /// Voxel edge (m); `None`: the largest of the plants' presets' `environment.shadow.voxel_size_m`
    /// (each plant's shade is in metres, so it keeps its depth and falloff at any voxel).
    pub voxel_size_m: Option<f32>,
    /// Largest grid allowed, in voxels (4 bytes each, pages never shaded cost no memory).
    pub max_grid_voxels: u64,
}

impl Default for SceneShadow {
    fn default() -> Self {
        Self {
            voxel_size_m: None,
            max_grid_voxels: 400_000_000,
        }
    }
}

/// One plant placed by hand.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlacedPlant {
    /// Preset file, relative to the scene file's folder.
    pub preset: PathBuf,
    /// Seed.
    pub seed: u64,
    /// Trunk base on the ground, `(x, z)` (m).
    pub position_m: [f32; 2],
    /// Rotation about +Y (degrees, counter-clockwise seen from above).
    #[serde(default)]
    pub yaw_deg: f32,
    /// Stand iteration at which the seedling appears (0: at the start).
    #[serde(default)]
    pub start_iteration: u32,
}

/// Plants scattered over the ground at a density, no two nearer than a spacing (Bridson's
/// Poisson-disk sampling), each a species drawn by weight; all of it from `seed`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scatter {
    /// Seed of the positions, species, yaws and plant seeds.
    pub seed: u64,
    /// Plants per hectare (10,000 m²) of ground.
    pub density_per_ha: f32,
    /// Least distance between two trunks (m), also from plants placed by hand and earlier
    /// scatters.
    pub min_spacing_m: f32,
    /// The species mix.
    pub species: Vec<Species>,
    /// Stand iteration at which these seedlings appear.
    #[serde(default)]
    pub start_iteration: u32,
    /// Keep this far (m) inside the ground's edge.
    #[serde(default)]
    pub margin_m: f32,
}

/// One species of a scatter's mix.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Species {
    /// Preset file, relative to the scene file's folder.
    pub preset: PathBuf,
    /// Relative weight (the chance is weight / sum of weights).
    pub weight: f32,
}

/// Pushes a problem unless `lo ≤ v ≤ hi` (NaN fails).
fn in_range(out: &mut Vec<FieldProblem>, path: &str, v: f64, lo: f64, hi: f64) {
    if !(v >= lo && v <= hi) {
        out.push(FieldProblem {
            path: path.into(),
            value: v.to_string(),
            expected: format!("{lo} to {hi}"),
        });
    }
}

impl SceneFile {
    /// Expected number of plants scatter `s` places on this ground.
    pub(crate) fn scatter_count(&self, s: &Scatter) -> f64 {
        let side = 2.0 * (self.ground_half_size_m - s.margin_m).max(0.0) as f64;
        (s.density_per_ha as f64 * side * side / 10_000.0).round()
    }

    /// Every problem of the file's own values (the presets are checked when they load), all of
    /// them rather than the first, named by field path. Sizes that would exhaust memory (plant
    /// counts, the scatter's grid) are refused here, before anything is allocated.
    pub fn check(&self) -> Vec<FieldProblem> {
        let mut out = Vec::new();
        let v = SCENE_FORMAT_VERSION as f64;
        in_range(&mut out, "format_version", self.format_version as f64, v, v);
        let half = self.ground_half_size_m;
        in_range(
            &mut out,
            "ground_half_size_m",
            half as f64,
            0.1,
            MAX_GROUND_HALF_SIZE_M as f64,
        );
        if let Some(n) = self.iterations {
            in_range(&mut out, "iterations", n as f64, 0.0, 10_000.0);
        }
        in_range(&mut out, "variants", self.variants as f64, 1.0, MAX_VARIANTS as f64);
        if let Some(v) = self.shadow.voxel_size_m {
            in_range(&mut out, "shadow.voxel_size_m", v as f64, 0.01, 10.0);
        }
        in_range(
            &mut out,
            "shadow.max_grid_voxels",
            self.shadow.max_grid_voxels as f64,
            1.0,
            4e9,
        );
        let on_ground = half.clamp(0.1, MAX_GROUND_HALF_SIZE_M) as f64;
        for (i, p) in self.plants.iter().enumerate() {
            let at = format!("plants[{i}]");
            for (k, x) in p.position_m.iter().enumerate() {
                in_range(
                    &mut out,
                    &format!("{at}.position_m[{k}]"),
                    *x as f64,
                    -on_ground,
                    on_ground,
                );
            }
            in_range(&mut out, &format!("{at}.yaw_deg"), p.yaw_deg as f64, -3600.0, 3600.0);
            in_range(
                &mut out,
                &format!("{at}.start_iteration"),
                p.start_iteration as f64,
                0.0,
                10_000.0,
            );
        }
        let mut total = self.plants.len() as f64;
        for (i, s) in self.scatter.iter().enumerate() {
            let at = format!("scatter[{i}]");
            in_range(
                &mut out,
                &format!("{at}.density_per_ha"),
                s.density_per_ha as f64,
                0.0,
                10_000.0,
            );
            in_range(
                &mut out,
                &format!("{at}.min_spacing_m"),
                s.min_spacing_m as f64,
                0.1,
                1000.0,
            );
            in_range(&mut out, &format!("{at}.margin_m"), s.margin_m as f64, 0.0, on_ground);
            in_range(
                &mut out,
                &format!("{at}.start_iteration"),
                s.start_iteration as f64,
                0.0,
                10_000.0,
            );
            if s.species.is_empty() {
                out.push(FieldProblem {
                    path: format!("{at}.species"),
                    value: "[]".into(),
                    expected: "at least one species".into(),
                });
            }
            for (k, sp) in s.species.iter().enumerate() {
                in_range(
                    &mut out,
                    &format!("{at}.species[{k}].weight"),
                    sp.weight as f64,
                    1e-6,
                    1e6,
                );
            }
            if s.min_spacing_m >= 0.1 {
                let cell = s.min_spacing_m as f64 / std::f64::consts::SQRT_2;
                let cells = (2.0 * on_ground / cell).ceil().powi(2);
                if cells > MAX_SCATTER_CELLS {
                    out.push(FieldProblem {
                        path: format!("{at}.min_spacing_m"),
                        value: s.min_spacing_m.to_string(),
                        expected: format!(
                            "a spacing whose sampling grid fits {MAX_SCATTER_CELLS} cells on this ground \
                             ({cells:.0} needed): raise it or shrink ground_half_size_m"
                        ),
                    });
                }
            }
            if s.density_per_ha.is_finite() {
                total += self.scatter_count(s);
            }
        }
        if total > MAX_SCENE_PLANTS as f64 {
            out.push(FieldProblem {
                path: "scatter".into(),
                value: format!("{total:.0} plants"),
                expected: format!(
                    "at most {MAX_SCENE_PLANTS} plants in all: lower density_per_ha or shrink ground_half_size_m"
                ),
            });
        }
        for (i, o) in self.obstacles.iter().enumerate() {
            check_shape(&mut out, &format!("obstacles[{i}]"), o);
        }
        crate::model::options::OptionValue::check(&self.volume, "volume", None, &mut out);
        if let Some(c) = &self.camera {
            out.extend(c.check("camera"));
        }
        out.extend(self.tiles.check("tiles", on_ground as f32));
        out
    }
}
