//! The branch skeleton: an arena of internodes, parent before child.
//!
//! Every internode's parent has a smaller index, so a reverse pass is basipetal (tips to base) and
//! a forward pass acropetal. Each internode ends in a node carrying two buds: the terminal bud
//! (continuing the axis, becomes `main_child`) and one lateral bud (becomes `lateral_child`).
//! All positions are in plant space (metres, Y up, origin at the trunk base on the ground); the
//! plant's place in the world is an f64 offset, so a plant 10 km from the origin keeps full
//! precision.

use glam::{DVec3, Vec3};

/// Index value meaning "no internode".
pub const NO_NODE: u32 = u32::MAX;

/// State of a bud that has not grown into a shoot.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum BudState {
    /// Alive: may grow when it receives resource.
    Alive = 0,
    /// Dead: its branch was shed, or it never existed; never grows.
    Dead = 1,
}

/// One internode (with the node, leaf and buds at its distal end).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Internode {
    /// Start of the internode in plant space (m).
    pub base_plant_m: Vec3,
    /// Unit growth direction (plant space).
    pub direction: Vec3,
    /// Unit vector perpendicular to `direction`: the axis frame, carried by parallel transport
    /// and rolled by the divergence angle at each node; the lateral bud leans toward it.
    pub frame_ref: Vec3,
    /// Length (m).
    pub length_m: f32,
    /// Radius from the pipe model (m).
    pub radius_m: f32,
    /// Light (exposure `Q`) gathered by the subtree from this internode up, last iteration.
    pub light: f32,
    /// Parent index, or [`NO_NODE`] for the root.
    pub parent: u32,
    /// Child continuing this axis (grown from the terminal bud), or [`NO_NODE`].
    pub main_child: u32,
    /// First internode of the lateral branch (grown from the lateral bud), or [`NO_NODE`].
    pub lateral_child: u32,
    /// Iteration in which this internode was created (0 = the seedling).
    pub created_iteration: u16,
    /// Branch order: 0 for the trunk, parent's + 1 for a lateral axis.
    pub axis_order: u16,
    /// Terminal bud state (meaningful while `main_child == NO_NODE`).
    pub terminal_bud: BudState,
    /// Lateral bud state (meaningful while `lateral_child == NO_NODE`).
    pub lateral_bud: BudState,
}

impl Internode {
    /// The first internode of a plant: from the origin straight up, both buds alive.
    pub fn seedling(length_m: f32, radius_m: f32) -> Self {
        Self {
            base_plant_m: Vec3::ZERO,
            direction: Vec3::Y,
            frame_ref: Vec3::X,
            length_m,
            radius_m,
            light: 0.0,
            parent: NO_NODE,
            main_child: NO_NODE,
            lateral_child: NO_NODE,
            created_iteration: 0,
            axis_order: 0,
            terminal_bud: BudState::Alive,
            lateral_bud: BudState::Alive,
        }
    }

    /// Distal end (the node) in plant space (m).
    #[inline]
    pub fn tip_plant_m(&self) -> Vec3 {
        self.base_plant_m + self.direction * self.length_m
    }

    /// True if the terminal bud can still grow.
    #[inline]
    pub fn has_terminal_bud(&self) -> bool {
        self.main_child == NO_NODE && self.terminal_bud == BudState::Alive
    }

    /// True if the lateral bud can still grow.
    #[inline]
    pub fn has_lateral_bud(&self) -> bool {
        self.lateral_child == NO_NODE && self.lateral_bud == BudState::Alive
    }
}

/// A grown plant: internodes in parent-before-child order plus its place in the world.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Skeleton {
    /// The arena; index 0 is the seedling (root) when non-empty.
    pub internodes: Vec<Internode>,
    /// World position of the plant-space origin (m, f64 so far-away plants keep precision).
    pub origin_world_m: DVec3,
}

/// Summary measures of a skeleton.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct SkeletonStats {
    /// Internode count.
    pub internodes: usize,
    /// Live buds (terminal and lateral).
    pub buds: usize,
    /// Highest node above the ground (m).
    pub height_m: f32,
    /// Larger of the x and z extents of all nodes (m).
    pub crown_width_m: f32,
    /// Radius of the root internode (m).
    pub trunk_radius_m: f32,
}

impl SkeletonStats {
    /// The plant's larger on-screen dimension (m), height or crown width: what level-of-detail
    /// sizes refer to.
    pub fn extent_m(&self) -> f32 {
        self.height_m.max(self.crown_width_m)
    }
}

impl Skeleton {
    /// Number of internodes.
    pub fn len(&self) -> usize {
        self.internodes.len()
    }

    /// True when there are no internodes.
    pub fn is_empty(&self) -> bool {
        self.internodes.is_empty()
    }

    /// A node's world position (m, f64).
    pub fn tip_world_m(&self, index: usize) -> DVec3 {
        self.origin_world_m + self.internodes[index].tip_plant_m().as_dvec3()
    }

    /// Height, crown width, bud and internode counts, trunk radius.
    pub fn stats(&self) -> SkeletonStats {
        let mut lo = Vec3::splat(f32::INFINITY);
        let mut hi = Vec3::splat(f32::NEG_INFINITY);
        let mut buds = 0;
        for n in &self.internodes {
            let p = n.tip_plant_m();
            lo = lo.min(p).min(n.base_plant_m);
            hi = hi.max(p).max(n.base_plant_m);
            buds += n.has_terminal_bud() as usize + n.has_lateral_bud() as usize;
        }
        if self.internodes.is_empty() {
            return SkeletonStats::default();
        }
        SkeletonStats {
            internodes: self.internodes.len(),
            buds,
            height_m: hi.y.max(0.0),
            crown_width_m: (hi.x - lo.x).max(hi.z - lo.z),
            trunk_radius_m: self.internodes[0].radius_m,
        }
    }

    /// A stable 64-bit hash (FNV-1a) of every field of every internode, in order.
    ///
    /// Independent of platform and thread count; pinned by tests so unintended changes show.
    pub fn hash(&self) -> u64 {
        let mut h = Fnv::new();
        h.u64(self.internodes.len() as u64);
        for n in &self.internodes {
            for v in [n.base_plant_m, n.direction, n.frame_ref] {
                h.f32(v.x);
                h.f32(v.y);
                h.f32(v.z);
            }
            h.f32(n.length_m);
            h.f32(n.radius_m);
            h.f32(n.light);
            h.u64(n.parent as u64);
            h.u64(n.main_child as u64);
            h.u64(n.lateral_child as u64);
            h.u64(n.created_iteration as u64);
            h.u64(n.axis_order as u64);
            h.u64(n.terminal_bud as u64 | (n.lateral_bud as u64) << 8);
        }
        h.0
    }

    /// Structural problems, if any: parent order, child links, finiteness, unit directions.
    pub fn structure_errors(&self) -> Vec<String> {
        let mut errors = Vec::new();
        let n = self.internodes.len();
        for (i, node) in self.internodes.iter().enumerate() {
            if i == 0 {
                if node.parent != NO_NODE {
                    errors.push("root has a parent".into());
                }
            } else if node.parent as usize >= i {
                errors.push(format!("internode {i}: parent {} not before it", node.parent));
                continue;
            }
            for (what, c) in [("main", node.main_child), ("lateral", node.lateral_child)] {
                if c != NO_NODE
                    && (c as usize >= n || c as usize <= i || self.internodes[c as usize].parent != i as u32)
                {
                    errors.push(format!("internode {i}: bad {what} child {c}"));
                }
            }
            let finite = node.base_plant_m.is_finite()
                && node.direction.is_finite()
                && node.frame_ref.is_finite()
                && node.length_m.is_finite()
                && node.radius_m.is_finite()
                && node.light.is_finite();
            if !finite {
                errors.push(format!("internode {i}: non-finite field"));
            }
            if (node.direction.length() - 1.0).abs() > 1e-3 || (node.frame_ref.length() - 1.0).abs() > 1e-3 {
                errors.push(format!("internode {i}: direction or frame not unit length"));
            }
            if node.direction.dot(node.frame_ref).abs() > 1e-3 {
                errors.push(format!("internode {i}: frame not perpendicular to direction"));
            }
            if !(node.length_m > 0.0) || !(node.radius_m > 0.0) {
                errors.push(format!("internode {i}: non-positive length or radius"));
            }
            if i > 0 {
                let parent = &self.internodes[node.parent as usize];
                if parent.tip_plant_m().distance(node.base_plant_m) > 1e-4 * (1.0 + parent.tip_plant_m().length()) {
                    errors.push(format!("internode {i}: does not start at its parent's tip"));
                }
            }
        }
        errors
    }
}

/// FNV-1a, 64-bit.
struct Fnv(u64);

impl Fnv {
    fn new() -> Self {
        Self(0xcbf2_9ce4_8422_2325)
    }
    fn u64(&mut self, v: u64) {
        for b in v.to_le_bytes() {
            self.0 ^= b as u64;
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    fn f32(&mut self, v: f32) {
        self.u64(v.to_bits() as u64);
    }
}
