//! The preset's option structs. Every tunable lives here; each field's doc gives meaning, unit,
//! valid range and default. Ranges are enforced by [`super::validate`].
//!
//! Conventions: metres, radians, Y up, plant space (origin at the trunk base on the ground).

use serde::{Deserialize, Serialize};

use crate::model::environment::volume::GrowthVolume;

/// Version of the preset format written by this build.
pub const FORMAT_VERSION: u32 = 1;

/// A species: every option that shapes a grown plant.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Preset {
    /// Preset file format version. Range 1–1 (this build reads version 1 only), default 1.
    pub format_version: u32,
    /// Human-readable species name. Default "Untitled".
    pub name: String,
    /// Free-text description. Default empty.
    pub description: String,
    /// Seed used when none is given on the command line. Range 0–2⁶⁴−1, default 1.
    pub seed: u64,
    /// Iteration count, plant size, safety caps.
    pub growth: GrowthOptions,
    /// Which environment (shadow grid or markers) and its settings.
    pub environment: EnvironmentOptions,
    /// How light is turned into resource and shared among buds.
    pub allocation: AllocationOptions,
    /// Default directions, tropism and phyllotaxis.
    pub direction: DirectionOptions,
    /// Natural pruning of branches that gather too little light.
    pub shedding: SheddingOptions,
    /// Branch radii from the pipe model.
    pub pipe: PipeOptions,
    /// Where the plant may grow: shapes, obstacles and painted strokes. `None` = unbounded
    /// (shadow propagation only; space colonisation needs a volume to place markers in).
    pub volume: Option<GrowthVolume>,
}

impl Default for Preset {
    fn default() -> Self {
        Self {
            format_version: FORMAT_VERSION,
            name: "Untitled".into(),
            description: String::new(),
            seed: 1,
            growth: GrowthOptions::default(),
            environment: EnvironmentOptions::default(),
            allocation: AllocationOptions::default(),
            direction: DirectionOptions::default(),
            shedding: SheddingOptions::default(),
            pipe: PipeOptions::default(),
            volume: None,
        }
    }
}

/// Iteration count, plant size and safety caps.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GrowthOptions {
    /// Growth iterations (years, roughly). Range 0–10000, default 20.
    pub iterations: u32,
    /// Base internode length (m): a metamer grown from v = 1 has this length. Range 1e-4–100,
    /// default 0.1.
    pub internode_length_m: f32,
    /// Growth stops once the skeleton holds this many internodes. Range 1–50,000,000,
    /// default 2,000,000.
    pub max_internodes: u32,
    /// Most metamers one bud may add in one iteration (caps runaway resource, e.g. huge α).
    /// Range 1–1000, default 8.
    pub max_metamers_per_shoot: u32,
    /// World position of the plant's origin (m, f64). Default (0, 0, 0).
    pub origin_world_m: [f64; 3],
}

impl Default for GrowthOptions {
    fn default() -> Self {
        Self {
            iterations: 20,
            internode_length_m: 0.1,
            max_internodes: 2_000_000,
            max_metamers_per_shoot: 8,
            origin_world_m: [0.0; 3],
        }
    }
}

/// The two environments of Pałubicki et al. 2009.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum EnvironmentKind {
    /// Shadow propagation in a voxel grid: light exposure is continuous.
    ShadowPropagation,
    /// Space colonisation: buds compete for marker points; exposure is 0 or 1.
    SpaceColonisation,
}

/// Environment choice and settings for both kinds.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EnvironmentOptions {
    /// Which environment computes exposure `Q` and direction `V`. Default ShadowPropagation.
    pub kind: EnvironmentKind,
    /// Shadow propagation settings (used when `kind` is ShadowPropagation).
    pub shadow: ShadowOptions,
    /// Space colonisation settings (used when `kind` is SpaceColonisation).
    pub markers: MarkerOptions,
}

impl Default for EnvironmentOptions {
    fn default() -> Self {
        Self {
            kind: EnvironmentKind::ShadowPropagation,
            shadow: ShadowOptions::default(),
            markers: MarkerOptions::default(),
        }
    }
}

/// Shadow propagation (voxel grid) settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ShadowOptions {
    /// Voxel edge (m); about one internode. Range 1e-4–100, default 0.1.
    pub voxel_size_m: f32,
    /// Shadow `a` a node adds to its own voxel. Range 1e-4–100, default 0.5.
    pub shadow_a: f32,
    /// Falloff `b` > 1: layer `q` below receives `a·b^(−q)`. Range 1.0001–100, default 2.
    pub shadow_b: f32,
    /// Pyramid depth `q_max` (layers below the node). Range 0–32, default 6 (455 voxels).
    pub q_max: u32,
    /// Full light `C`: exposure is `max(C − s + a, 0)`. Range 0–100, default 1.
    pub full_light: f32,
    /// Neighbourhood searched for the least-shadowed direction, in voxels. Range 1–4, default 1.
    pub perception_radius_voxels: u32,
    /// Half-angle of the perception cone around the bud direction (rad). Range 0.01–π,
    /// default 0.8 (≈ 46°).
    pub perception_half_angle_rad: f32,
    /// Largest grid allowed, in voxels (4 bytes each); past it growth fails with a clear error.
    /// Range 1–1,000,000,000, default 100,000,000.
    pub max_grid_voxels: u64,
}

impl Default for ShadowOptions {
    fn default() -> Self {
        Self {
            voxel_size_m: 0.1,
            shadow_a: 0.5,
            shadow_b: 2.0,
            q_max: 6,
            full_light: 1.0,
            perception_radius_voxels: 1,
            perception_half_angle_rad: 0.8,
            max_grid_voxels: 100_000_000,
        }
    }
}

/// Space colonisation (marker) settings. Radii are in base internode lengths.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MarkerOptions {
    /// Markers per cubic metre of growth volume. Range 1e-3–1e9, default 2000.
    pub density_per_m3: f64,
    /// Occupancy radius ρ (internode lengths): markers this close to a bud are removed. At least
    /// half an internode, so a marker approached head-on always dies (Runions et al. 2007) and a
    /// volume can fill. Range 0.5–100, default 2.
    pub occupancy_radius_internodes: f32,
    /// Perception radius r (internode lengths). Range 0.01–100, default 4.
    pub perception_radius_internodes: f32,
    /// Perception cone half-angle θ (rad) around the bud direction (a half-angle, not the
    /// aperture). Range 0.01–π, default 0.8 (≈ 46°).
    pub perception_half_angle_rad: f32,
    /// Most markers allowed; more fails with a clear error. Range 1–200,000,000,
    /// default 20,000,000.
    pub max_markers: u64,
}

impl Default for MarkerOptions {
    fn default() -> Self {
        Self {
            density_per_m3: 2000.0,
            occupancy_radius_internodes: 2.0,
            perception_radius_internodes: 4.0,
            perception_half_angle_rad: 0.8,
            max_markers: 20_000_000,
        }
    }
}

/// How resource is shared among buds.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum AllocationModel {
    /// Extended Borchert–Honda: a split at every fork weighted by apical control λ.
    BorchertHonda,
    /// Priority model: buds on an axis ranked by light, weights falling from w_max to w_min.
    Priority,
}

/// Resource allocation settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct AllocationOptions {
    /// Allocation model. Default BorchertHonda.
    pub model: AllocationModel,
    /// α: resource at the base = α × total light. Range 0–1000, default 2.
    pub alpha: f32,
    /// Apical control λ at the first iteration (BH). Range 0–1, default 0.52.
    pub lambda_start: f32,
    /// Apical control λ at the last iteration; linear in between. Range 0–1, default 0.52.
    pub lambda_end: f32,
    /// Priority model: weight of the best-lit rank. Range 0–1000, default 1.
    pub priority_w_max: f32,
    /// Priority model: weight from rank κN on. Range 0–1000, default 0.006.
    pub priority_w_min: f32,
    /// Priority model: κ, the fraction of ranks over which the weight falls. Range 0–1,
    /// default 0.5.
    pub priority_kappa: f32,
}

impl Default for AllocationOptions {
    fn default() -> Self {
        Self {
            model: AllocationModel::BorchertHonda,
            alpha: 2.0,
            lambda_start: 0.52,
            lambda_end: 0.52,
            priority_w_max: 1.0,
            priority_w_min: 0.006,
            priority_kappa: 0.5,
        }
    }
}

/// Shoot directions: default direction + ξ·V + η·up, phyllotaxis and branching.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DirectionOptions {
    /// ξ: weight of the environment's optimal direction V. Range 0–100, default 0.2.
    pub environment_weight: f32,
    /// η for the trunk (axis order 0): weight of +Y; negative bends down. Range −100–100,
    /// default 0.1.
    pub trunk_tropism: f32,
    /// η for branches (order ≥ 1): weight of +Y; negative for weeping habits. Range −100–100,
    /// default 0.0.
    pub branch_tropism: f32,
    /// Added to `branch_tropism` per order above 1 (twigs droop or rise more). Range −100–100,
    /// default 0.0.
    pub branch_tropism_per_order: f32,
    /// Angle between a lateral bud and its parent internode (rad). Range 0–π, default 0.8.
    pub branching_angle_rad: f32,
    /// Roll between successive lateral buds on an axis (rad); 2.39996 is the golden angle.
    /// Range 0–2π, default 2.39996.
    pub divergence_angle_rad: f32,
    /// Random deviation of each new internode's direction (rad, roughly). Range 0–1, default 0.05.
    pub random_deviation_rad: f32,
}

impl Default for DirectionOptions {
    fn default() -> Self {
        Self {
            environment_weight: 0.2,
            trunk_tropism: 0.1,
            branch_tropism: 0.0,
            branch_tropism_per_order: 0.0,
            branching_angle_rad: 0.8,
            divergence_angle_rad: 2.39996,
            random_deviation_rad: 0.05,
        }
    }
}

/// Natural pruning (after Takenaka 1994).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SheddingOptions {
    /// Whether branches are shed at all. Default true.
    pub enabled: bool,
    /// A lateral branch whose light per internode falls below this is shed. Range 0–100,
    /// default 0.15.
    pub light_per_internode_threshold: f32,
    /// Branches younger than this many iterations are never shed. Range 0–10000, default 2.
    pub min_age_iterations: u32,
}

impl Default for SheddingOptions {
    fn default() -> Self {
        Self {
            enabled: true,
            light_per_internode_threshold: 0.15,
            min_age_iterations: 2,
        }
    }
}

/// Branch radii by the pipe model `r^n = Σ r_child^n`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PipeOptions {
    /// Exponent n. Range 1–4, default 2.5.
    pub exponent: f32,
    /// Radius of an internode with no children (m). Range 1e-6–10, default 0.004.
    pub tip_radius_m: f32,
}

impl Default for PipeOptions {
    fn default() -> Self {
        Self {
            exponent: 2.5,
            tip_radius_m: 0.004,
        }
    }
}
