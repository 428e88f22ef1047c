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
    /// Branch tubes: tolerance, sides, rings, bark texture scale.
    pub geometry: GeometryOptions,
    /// Leaf placement, orientation, size and material.
    pub leaves: LeafOptions,
    /// The level-of-detail chain: screen sizes, pruning and coarsening per level.
    pub lod: LodOptions,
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
            geometry: GeometryOptions::default(),
            leaves: LeafOptions::default(),
            lod: LodOptions::default(),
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

/// Branch tubes (generalised cylinders) swept along each axis.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GeometryOptions {
    /// Largest distance (m) the full-detail tube may stray from the smooth branch surface: it
    /// sets the sides per ring (polygon sagitta) and the ring spacing (centre-line and radius
    /// deviation between rings). Coarser levels use the larger of this and the level's pixel size
    /// times `lod.tolerance_px`. Range 1e-5–1, default 0.002.
    pub chord_tolerance_m: f32,
    /// Fewest sides per ring (twigs). Range 3–64, default 3.
    pub min_sides: u32,
    /// Most sides per ring (thick trunks). Range 3–256, default 32.
    pub max_sides: u32,
    /// Curve samples per internode that ring placement chooses from (the smoothed axis is a
    /// Catmull–Rom spline through the nodes). Range 1–16, default 4.
    pub samples_per_internode: u32,
    /// Width (m) of one bark texture tile at an axis's base: sets the texture repeats around each
    /// axis (u) and along it (v, by arc length). Range 1e-3–100, default 0.25.
    pub bark_tile_m: f32,
    /// Axes thinner than this radius (m) are left out at every level (0 keeps all). Range 0–10,
    /// default 0.
    pub min_radius_m: f32,
    /// Close the tip of every axis with a small cone. Default true.
    pub cap_tips: bool,
}

impl Default for GeometryOptions {
    fn default() -> Self {
        Self {
            chord_tolerance_m: 0.002,
            min_sides: 3,
            max_sides: 32,
            samples_per_internode: 4,
            bark_tile_m: 0.25,
            min_radius_m: 0.0,
            cap_tips: true,
        }
    }
}

/// Where leaves sit on the skeleton.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum LeafPlacement {
    /// `per_node` leaves at every young node, rolled by phyllotaxis (broadleaves).
    PerNode,
    /// `cluster_size` leaves in a rosette at every shoot tip (an internode with no child).
    TipClusters,
}

/// Leaf cards: one quad per leaf, textured with the leaf albedo (alpha-tested).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LeafOptions {
    /// Whether the plant carries leaves at all. Default true.
    pub enabled: bool,
    /// Per node or clustered at shoot tips. Default PerNode.
    pub placement: LeafPlacement,
    /// Leaves at each node (PerNode), spread evenly around the twig from the lateral bud's
    /// direction. Range 1–16, default 1.
    pub per_node: u32,
    /// Leaves in each tip rosette (TipClusters), rolled by the golden angle. Range 1–256,
    /// default 8.
    pub cluster_size: u32,
    /// Only internodes created in the last this-many iterations carry leaves (the young shoots).
    /// Range 1–10000, default 3.
    pub max_age_iterations: u32,
    /// Only internodes at most this thick (m) carry leaves. Range 0–10, default 0.02.
    pub max_branch_radius_m: f32,
    /// Blade length (m), from petiole to tip. Range 1e-4–10, default 0.08.
    pub length_m: f32,
    /// Blade width as a fraction of its length. Range 0.01–4, default 0.6.
    pub width_ratio: f32,
    /// Relative size variation: each leaf's size is scaled by 1 ± this (uniform). Range 0–0.9,
    /// default 0.25.
    pub size_variation: f32,
    /// Petiole length (m): the blade starts this far from the node. Range 0–10, default 0.01.
    pub petiole_length_m: f32,
    /// Angle between the twig and the leaf (rad). Range 0–π, default 0.9.
    pub petiole_angle_rad: f32,
    /// How far each blade turns to face the sky (0 = in the phyllotactic plane, 1 = normal
    /// straight up as far as its direction allows). Range 0–1, default 0.6.
    pub light_bend: f32,
    /// Random roll of each blade about its own axis (rad). Range 0–π, default 0.3.
    pub roll_jitter_rad: f32,
    /// Shading normals bent outward from the crown centre (0 = flat cards, 1 = a sphere's
    /// normals) so the crown shades as a volume. Range 0–1, default 0.3.
    pub outward_normals: f32,
    /// Alpha below which the leaf texture is cut away (glTF alphaCutoff). Range 0.01–0.99,
    /// default 0.5.
    pub alpha_cutoff: f32,
    /// Linear RGB multiplier of the leaf texture (glTF baseColorFactor). Range 0–1 each,
    /// default (0.9, 1.0, 0.8).
    pub colour: [f32; 3],
    /// Fraction of light diffusely transmitted through the blade (KHR_materials_diffuse_
    /// transmission diffuseTransmissionFactor). Range 0–1, default 0.35.
    pub transmission: f32,
    /// Tint of transmitted light (diffuseTransmissionColorFactor; backlit leaves turn yellow).
    /// Range 0–1 each, default (0.9, 1.0, 0.3).
    pub transmission_colour: [f32; 3],
}

impl Default for LeafOptions {
    fn default() -> Self {
        Self {
            enabled: true,
            placement: LeafPlacement::PerNode,
            per_node: 1,
            cluster_size: 8,
            max_age_iterations: 3,
            max_branch_radius_m: 0.02,
            length_m: 0.08,
            width_ratio: 0.6,
            size_variation: 0.25,
            petiole_length_m: 0.01,
            petiole_angle_rad: 0.9,
            light_bend: 0.6,
            roll_jitter_rad: 0.3,
            outward_normals: 0.3,
            alpha_cutoff: 0.5,
            colour: [0.9, 1.0, 0.8],
            transmission: 0.35,
            transmission_colour: [0.9, 1.0, 0.3],
        }
    }
}

/// The level-of-detail chain (Cook et al. 2007 for leaves; twig cut and tolerance for branches).
///
/// Level k is for the plant at `full_detail_height_px · h^k` pixels tall on screen, with h =
/// `half_leaves_size_ratio`: leaves are pruned to λ = (size / full size)^(log ½ / log h), so each
/// level keeps about half the leaves of the one before; tolerance and twig cut follow the
/// level's pixel size.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LodOptions {
    /// Levels in the chain, full detail first; a level that would repeat the one before (a far
    /// view, the kept-fraction floor) is merged into it. Range 1–8, default 4.
    pub levels: u32,
    /// On-screen plant height (px) at and above which full detail is shown. Range 1–100000,
    /// default 2000.
    pub full_detail_height_px: f32,
    /// h: screen size ratio at which half the leaves are kept; also the size ratio between
    /// successive levels. Range 0.05–0.9, default 0.4 (Cook et al. 2007).
    pub half_leaves_size_ratio: f32,
    /// Tube tolerance at coarser levels, in pixels of that level. Range 0.01–100, default 0.5.
    pub tolerance_px: f32,
    /// Twigs thinner (in diameter) than this many pixels of the level are left out. Range 0–100,
    /// default 0.5.
    pub twig_cut_px: f32,
    /// Fewest leaves a level keeps, as a fraction of all (clamps λ; survivors grow so the kept
    /// leaf area equals the whole plant's). Range 0.001–1, default 0.02.
    pub min_kept_fraction: f32,
    /// Screen height (px) the coverage hints (MSFT_screencoverage) assume when no view is given.
    /// Range 1–100000, default 1080.
    pub reference_screen_height_px: f32,
}

impl Default for LodOptions {
    fn default() -> Self {
        Self {
            levels: 4,
            full_detail_height_px: 2000.0,
            half_leaves_size_ratio: 0.4,
            tolerance_px: 0.5,
            twig_cut_px: 0.5,
            min_kept_fraction: 0.02,
            reference_screen_height_px: 1080.0,
        }
    }
}
