//! The preset's own sections: growth, allocation, direction, shedding, pipe model, geometry,
//! leaves and levels of detail, declared once with [`options!`] (the environments' sections
//! live in `model::environment`). Metres, radians, Y up, plant space (origin at the trunk base
//! on the ground).

use crate::model::environment::EnvironmentOptions;
use crate::model::environment::volume::GrowthVolume;
use crate::model::options::{choice, options};

/// Version of the preset format written by this build.
pub const FORMAT_VERSION: u32 = 2;

options! {
    /// A species: every option that shapes a grown plant.
    pub struct Preset {
        /// Preset file format version (this build reads version 2 only; 1 had per-voxel shadow).
        #[range(FORMAT_VERSION, FORMAT_VERSION)]
        #[stage(Label)]
        format_version: u32 = FORMAT_VERSION,
        /// Human-readable species name.
        #[stage(Label)]
        name: String = "Untitled".into(),
        /// Free-text description.
        #[stage(Label)]
        description: String = String::new(),
        /// Seed used when none is given on the command line.
        #[range(0, u64::MAX)]
        seed: u64 = 1,
        /// Iteration count, plant size, safety caps.
        growth: GrowthOptions = GrowthOptions::default(),
        /// Which environment (shadow grid or markers) and its settings.
        environment: EnvironmentOptions = EnvironmentOptions::default(),
        /// How light is turned into resource and shared among buds.
        allocation: AllocationOptions = AllocationOptions::default(),
        /// Default directions, tropism and phyllotaxis.
        direction: DirectionOptions = DirectionOptions::default(),
        /// Natural pruning of branches that gather too little light.
        shedding: SheddingOptions = SheddingOptions::default(),
        /// Branch radii from the pipe model.
        pipe: PipeOptions = PipeOptions::default(),
        /// Branch tubes: tolerance, sides, rings, bark texture scale.
        #[stage(Mesh)]
        geometry: GeometryOptions = GeometryOptions::default(),
        /// Leaf placement, orientation, size and material.
        #[stage(Mesh)]
        leaves: LeafOptions = LeafOptions::default(),
        /// The level-of-detail chain: screen sizes, pruning and coarsening per level.
        #[stage(Mesh)]
        lod: LodOptions = LodOptions::default(),
        /// Where the plant may grow: shapes, obstacles and painted strokes. `None` = unbounded
        /// (shadow propagation only; space colonisation needs a volume to place markers in).
        volume: Option<GrowthVolume> = None,
    }
}

options! {
    /// Iteration count, plant size and safety caps.
    pub struct GrowthOptions {
        /// Growth iterations (years, roughly).
        #[range(0, 10_000)]
        iterations: u32 = 20,
        /// Base internode length (m): a metamer grown from v = 1 has this length.
        #[range(1e-4, 100.0)]
        internode_length_m: f32 = 0.1,
        /// Growth stops once the skeleton holds this many internodes.
        #[range(1, 50_000_000)]
        max_internodes: u32 = 2_000_000,
        /// Most metamers one bud may add in one iteration (caps runaway resource, e.g. huge α).
        #[range(1, 1000)]
        max_metamers_per_shoot: u32 = 8,
        /// World position of the plant's origin (m, f64).
        #[range(-1e9, 1e9)]
        origin_world_m: [f64; 3] = [0.0; 3],
    }
}

choice! {
    /// How resource is shared among buds.
    pub enum AllocationModel {
        /// Extended Borchert–Honda: a split at every fork weighted by apical control λ.
        BorchertHonda,
        /// Priority model: buds on an axis ranked by light, weights falling from w_max to w_min.
        Priority,
    }
}

options! {
    /// Resource allocation settings.
    pub struct AllocationOptions {
        /// Allocation model.
        model: AllocationModel = AllocationModel::BorchertHonda,
        /// α: resource at the base = α × total light.
        #[range(0.0, 1000.0)]
        alpha: f32 = 2.0,
        /// Apical control λ at the first iteration (BH).
        #[range(0.0, 1.0)]
        lambda_start: f32 = 0.52,
        /// Apical control λ at the last iteration; linear in between.
        #[range(0.0, 1.0)]
        lambda_end: f32 = 0.52,
        /// Priority model: weight of the best-lit rank.
        #[range(0.0, 1000.0)]
        priority_w_max: f32 = 1.0,
        /// Priority model: weight from rank κN on.
        #[range(0.0, 1000.0)]
        priority_w_min: f32 = 0.006,
        /// Priority model: κ, the fraction of ranks over which the weight falls.
        #[range(0.0, 1.0)]
        priority_kappa: f32 = 0.5,
    }
}

options! {
    /// Shoot directions: default direction + ξ·V + η·up, phyllotaxis and branching.
    pub struct DirectionOptions {
        /// ξ: weight of the environment's optimal direction V.
        #[range(0.0, 100.0)]
        environment_weight: f32 = 0.2,
        /// η for the trunk (axis order 0): weight of +Y; negative bends down.
        #[range(-100.0, 100.0)]
        trunk_tropism: f32 = 0.1,
        /// η for branches (order ≥ 1): weight of +Y; negative for weeping habits.
        #[range(-100.0, 100.0)]
        branch_tropism: f32 = 0.0,
        /// Added to `branch_tropism` per order above 1 (twigs droop or rise more).
        #[range(-100.0, 100.0)]
        branch_tropism_per_order: f32 = 0.0,
        /// Angle between a lateral bud and its parent internode (rad).
        #[range(0.0, std::f64::consts::PI)]
        branching_angle_rad: f32 = 0.8,
        /// Roll between successive lateral buds on an axis (rad); 2.39996 is the golden angle.
        #[range(0.0, std::f64::consts::TAU)]
        divergence_angle_rad: f32 = 2.39996,
        /// Random deviation of each new internode's direction (rad, roughly).
        #[range(0.0, 1.0)]
        random_deviation_rad: f32 = 0.05,
    }
}

options! {
    /// Natural pruning (after Takenaka 1994).
    pub struct SheddingOptions {
        /// Whether branches are shed at all.
        enabled: bool = true,
        /// A lateral branch whose light per internode falls below this is shed.
        #[range(0.0, 100.0)]
        light_per_internode_threshold: f32 = 0.15,
        /// Branches younger than this many iterations are never shed.
        #[range(0, 10_000)]
        min_age_iterations: u32 = 2,
        /// Live crown ratio: crown length / plant height of an open-grown tree of the species.
        /// Branches leaving the trunk below `(1 − ratio) × height` are shed (1 keeps them all).
        #[range(0.05, 1.0)]
        live_crown_ratio: f32 = 1.0,
        /// Height (m) from which `live_crown_ratio` holds in full. A shorter tree's crown base is
        /// lower in proportion, `(1 − ratio) × height × height / this`, so a sapling keeps its
        /// lower branches as open-grown young trees do (0: the ratio holds at every height).
        #[range(0.0, 1000.0)]
        live_crown_full_height_m: f32 = 0.0,
    }
}

options! {
    /// Branch radii by the pipe model `r^n = Σ r_child^n`.
    pub struct PipeOptions {
        /// Exponent n.
        #[range(1.0, 4.0)]
        exponent: f32 = 2.5,
        /// Radius of an internode with no children (m).
        #[range(1e-6, 10.0)]
        tip_radius_m: f32 = 0.004,
    }
}

choice! {
    /// Which bark texture the branch tubes carry.
    pub enum BarkKind {
        /// Plates split by shallow vertical furrows (the original texture).
        Generic,
        /// Deep vertical furrows with blocky ridges (oak).
        Fissured,
        /// Smooth grey with faint mottling (beech).
        Smooth,
        /// White with dark horizontal lenticels and dark patches (birch).
        Birch,
        /// Interlacing shallow ridges (lime, willow, maple).
        Ridged,
        /// Large reddish-brown plates split by dark cracks (pine).
        Plated,
        /// Small flaking scales (spruce, apple).
        Scaly,
    }
}

options! {
    /// Branch tubes (generalised cylinders) swept along each axis.
    pub struct GeometryOptions {
        /// Largest distance (m) the full-detail tube may stray from the smooth branch surface: it
        /// sets the sides per ring (polygon sagitta) and the ring spacing (centre-line and radius
        /// deviation between rings). Coarser levels use the larger of this and the level's pixel
        /// size times `lod.tolerance_px`.
        #[range(1e-5, 1.0)]
        chord_tolerance_m: f32 = 0.002,
        /// Fewest sides per ring (twigs).
        #[range(3, 64)]
        min_sides: u32 = 3,
        /// Most sides per ring (thick trunks); at least `min_sides`.
        #[range(3, 256)]
        max_sides: u32 = 32,
        /// Curve samples per internode that ring placement chooses from (the smoothed axis is a
        /// Catmull–Rom spline through the nodes).
        #[range(1, 16)]
        samples_per_internode: u32 = 4,
        /// Width (m) of one bark texture tile at an axis's base: sets the texture repeats around
        /// each axis (u) and along it (v, by arc length).
        #[range(1e-3, 100.0)]
        bark_tile_m: f32 = 0.25,
        /// Axes thinner than this radius (m) are left out at every level (0 keeps all).
        #[range(0.0, 10.0)]
        min_radius_m: f32 = 0.0,
        /// Close the tip of every axis with a small cone.
        cap_tips: bool = true,
        /// Bark texture (albedo and normal map): the species' bark pattern.
        bark: BarkKind = BarkKind::Generic,
        /// Linear RGB multiplier of the bark texture (glTF baseColorFactor).
        #[range(0.0, 1.0)]
        bark_colour: [f32; 3] = [1.0, 1.0, 1.0],
        /// Linear RGB multiplier, on top of `bark_colour`, of the bark of thick axes (the
        /// vertex colour COLOR_0): in full from `thick_bark_radius_m` up, fading to none at half
        /// that radius, such as Scots pine's grey-brown base under its orange upper trunk.
        #[range(0.0, 1.0)]
        thick_bark_colour: [f32; 3] = [1.0, 1.0, 1.0],
        /// Radius (m) from which an axis wears `thick_bark_colour` in full (0: nowhere).
        #[range(0.0, 10.0)]
        thick_bark_radius_m: f32 = 0.0,
    }
    check = check_geometry;
}

/// `max_sides` may not be below `min_sides`.
fn check_geometry(g: &GeometryOptions, prefix: &str, out: &mut Vec<crate::model::options::FieldProblem>) {
    if g.max_sides < g.min_sides {
        out.push(crate::model::options::FieldProblem {
            path: format!("{prefix}max_sides"),
            value: g.max_sides.to_string(),
            expected: format!("at least {prefix}min_sides = {}", g.min_sides),
        });
    }
}

choice! {
    /// Where leaves sit on the skeleton.
    pub enum LeafPlacement {
        /// `per_node` leaves at every young node, rolled by phyllotaxis (broadleaves).
        PerNode,
        /// `cluster_size` leaves in a rosette at every shoot tip (an internode with no child).
        TipClusters,
    }
}

choice! {
    /// Which leaf texture the cards carry: a species' blade, or a conifer's needle shoot.
    pub enum LeafShape {
        /// A pointed oval blade (the original texture).
        Generic,
        /// Lobed, 4–6 rounded lobes per side, auricles at the base (Quercus robur).
        Oak,
        /// Oval, wavy entire margin, parallel veins (Fagus sylvatica).
        Beech,
        /// Palmate, five pointed lobes with a few long teeth (Acer platanoides).
        Maple,
        /// Triangular-ovate, long-pointed, doubly serrate (Betula pendula).
        Birch,
        /// Deltoid, finely toothed (Populus nigra).
        Poplar,
        /// Narrow lanceolate, about seven times as long as wide, finely toothed (Salix alba).
        Willow,
        /// Heart-shaped, asymmetric base, pointed tip, serrate (Tilia).
        Lime,
        /// Ovate, serrate (Malus domestica).
        Apple,
        /// Round, cordate base, abruptly pointed, doubly serrate (Corylus avellana).
        Hazel,
        /// Small elliptic, entire, glossy (Buxus sempervirens).
        Box,
        /// A spruce twig with dense short needles all round it, seen as a spray.
        SpruceShoot,
        /// A pine shoot with long paired needles, brush-like.
        PineShoot,
    }
}

options! {
    /// Leaf cards: one quad per leaf, textured with the leaf albedo (alpha-tested).
    pub struct LeafOptions {
        /// Whether the plant carries leaves at all.
        enabled: bool = true,
        /// The leaf texture: the species' blade (drawn at its own proportions in the square
        /// card) or a conifer's needle shoot.
        shape: LeafShape = LeafShape::Generic,
        /// Per node or clustered at shoot tips.
        placement: LeafPlacement = LeafPlacement::PerNode,
        /// Leaves at each node (PerNode), spread evenly around the twig from the lateral bud's
        /// direction.
        #[range(1, 16)]
        per_node: u32 = 1,
        /// Leaves in each tip rosette (TipClusters), rolled by the golden angle.
        #[range(1, 256)]
        cluster_size: u32 = 8,
        /// Only internodes created in the last this-many iterations carry leaves (the young
        /// shoots).
        #[range(1, 10_000)]
        max_age_iterations: u32 = 3,
        /// Only internodes at most this thick (m) carry leaves.
        #[range(0.0, 10.0)]
        max_branch_radius_m: f32 = 0.02,
        /// Blade length (m), from petiole to tip.
        #[range(1e-4, 10.0)]
        length_m: f32 = 0.08,
        /// Blade width as a fraction of its length.
        #[range(0.01, 4.0)]
        width_ratio: f32 = 0.6,
        /// Relative size variation: each leaf's size is scaled by 1 ± this (uniform).
        #[range(0.0, 0.9)]
        size_variation: f32 = 0.25,
        /// Petiole length (m): the blade starts this far from the node.
        #[range(0.0, 10.0)]
        petiole_length_m: f32 = 0.01,
        /// Angle between the twig and the leaf (rad).
        #[range(0.0, std::f64::consts::PI)]
        petiole_angle_rad: f32 = 0.9,
        /// How far each blade turns to face the sky (0 = in the phyllotactic plane, 1 = normal
        /// straight up as far as its direction allows).
        #[range(0.0, 1.0)]
        light_bend: f32 = 0.6,
        /// Random roll of each blade about its own axis (rad).
        #[range(0.0, std::f64::consts::PI)]
        roll_jitter_rad: f32 = 0.3,
        /// Shading normals bent outward from the crown centre (0 = flat cards, 1 = a sphere's
        /// normals) so the crown shades as a volume.
        #[range(0.0, 1.0)]
        outward_normals: f32 = 0.3,
        /// Alpha below which the leaf texture is cut away (glTF alphaCutoff).
        #[range(0.01, 0.99)]
        alpha_cutoff: f32 = 0.5,
        /// Linear RGB multiplier of the leaf texture (glTF baseColorFactor).
        #[range(0.0, 1.0)]
        colour: [f32; 3] = [0.9, 1.0, 0.8],
        /// Per-leaf colour variation: each leaf is independently up to this much darker and up
        /// to this much yellower (0 = every leaf the same; exported as COLOR_0 when above 0).
        #[range(0.0, 1.0)]
        colour_variation: f32 = 0.0,
        /// Fraction of light diffusely transmitted through the blade
        /// (KHR_materials_diffuse_transmission diffuseTransmissionFactor).
        #[range(0.0, 1.0)]
        transmission: f32 = 0.35,
        /// Tint of transmitted light (diffuseTransmissionColorFactor; backlit leaves turn
        /// yellow).
        #[range(0.0, 1.0)]
        transmission_colour: [f32; 3] = [0.9, 1.0, 0.3],
    }
}

options! {
    /// The level-of-detail chain (Cook et al. 2007 for leaves; twig cut and tolerance for
    /// branches). Level k is for the plant at `full_detail_height_px · h^k` pixels tall on
    /// screen, with h = `half_leaves_size_ratio`: leaves are pruned to
    /// λ = (size / full size)^(log ½ / log h), so each level keeps about half the leaves of the
    /// one before; tolerance and twig cut follow the level's pixel size.
    pub struct LodOptions {
        /// Levels in the chain, full detail first; a level that would repeat the one before (a
        /// far view, the kept-fraction floor) is merged into it.
        #[range(1, 8)]
        levels: u32 = 4,
        /// On-screen plant height (px) at and above which full detail is shown.
        #[range(1.0, 1_000_000.0)]
        full_detail_height_px: f32 = 2000.0,
        /// h: screen size ratio at which half the leaves are kept; also the size ratio between
        /// successive levels (Cook et al. 2007 use 0.4).
        #[range(0.05, 0.9)]
        half_leaves_size_ratio: f32 = 0.4,
        /// Tube tolerance at coarser levels, in pixels of that level.
        #[range(0.01, 100.0)]
        tolerance_px: f32 = 0.5,
        /// Twigs thinner (in diameter) than this many pixels of the level are left out.
        #[range(0.0, 100.0)]
        twig_cut_px: f32 = 0.5,
        /// Thicken the tubes a coarser level keeps so every kept branch carries the projected
        /// bark area (2·radius·length) of the twigs it leaves out, as the kept leaves grow to
        /// carry the pruned ones' area: sub-pixel twigs darken a crown together. Radii never
        /// shrink, never grow toward an axis's tip, and a lateral stops at the radius of the
        /// internode it grows from (the area these caps cut off is lost).
        twig_area_compensation: bool = true,
        /// Most a compensated tube may thicken, as a multiple of its own radius (the area past
        /// it is lost): a branch kept to carry a whole cut crown would otherwise turn into a
        /// club.
        #[range(1.0, 100.0)]
        twig_max_thickening: f32 = 3.0,
        /// Fewest leaves a level keeps, as a fraction of all (clamps λ; survivors grow so the
        /// kept leaf area equals the whole plant's).
        #[range(0.001, 1.0)]
        min_kept_fraction: f32 = 0.02,
        /// Screen height (px) the coverage hints (MSFT_screencoverage) assume when no view is
        /// given.
        #[range(1.0, 100_000.0)]
        reference_screen_height_px: f32 = 1080.0,
        /// The coarsest level: `Off`, or an impostor the renderer bakes from the plant (crossed
        /// billboards carrying an atlas of albedo and normals), drawn below
        /// `impostor_height_px`. Baking needs the `render` feature.
        impostor: ImpostorKind = ImpostorKind::Off,
        /// Plant height on screen (px) below which the impostor replaces the mesh levels; mesh
        /// levels built for this size or smaller are left out (the first is always kept).
        #[range(1.0, 100_000.0)]
        impostor_height_px: f32 = 64.0,
        /// Side of the impostor's square atlas (px): one PNG of albedo with alpha, one of normals.
        /// 512 gives four views 248 px cells, about four texels per screen pixel at the default
        /// `impostor_height_px` (the bake's time and the texture bytes grow with its square).
        #[range(64, 4096)]
        impostor_atlas_px: u32 = 512,
        /// Billboards: vertical quads through the trunk axis at evenly spaced yaws (an odd count
        /// is rounded up to even).
        #[range(2, 8)]
        impostor_views: u32 = 4,
    }
}

choice! {
    /// What stands in for the plant below `impostor_height_px`.
    pub enum ImpostorKind {
        /// No impostor: the coarsest mesh level is drawn at every smaller size.
        Off,
        /// Crossed vertical billboards, one atlas cell each, baked orthographically.
        Billboards,
    }
}
