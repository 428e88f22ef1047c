//! Each vertex's wind data from the skeleton: the branch (axis) it belongs to, that branch's and
//! its ancestors' anchors, lengths, stiffness and phases ([`crate::model::wind`]). Levels past 2
//! move with their level-2 ancestor (docs/wind.md): a shader bends a vertex about at most two
//! anchors besides the trunk's main bend.

use super::CpuMesh;
use super::axes::Axis;
use super::branches::RingSpan;
use crate::model::seed::{Seed, Stream, hash_draw, unit_f32};
use crate::model::skeleton::Skeleton;
use crate::model::wind::stiffness::branch_stiffness;
use crate::model::wind::{WindStreams, WindVertex};

/// The wind data of every axis of a decomposition, and which axis each internode is on.
#[derive(Clone, Debug)]
pub(crate) struct WindHierarchy {
    /// Per internode: its axis.
    axis_of: Vec<u32>,
    /// Per axis: the wind data its bark vertices carry.
    axes: Vec<WindVertex>,
    /// The seed, for leaf phases.
    seed: Seed,
}

impl WindHierarchy {
    /// The hierarchy of `axes` (from `decompose(skeleton)`, with their offsets), phases drawn
    /// from `seed`.
    pub(crate) fn new(skeleton: &Skeleton, axes: &[Axis], seed: Seed) -> Self {
        let nodes = &skeleton.internodes;
        let height_m = skeleton.stats().height_m;
        let mut axis_of = vec![0u32; nodes.len()];
        let mut data: Vec<WindVertex> = Vec::with_capacity(axes.len());
        for (id, axis) in axes.iter().enumerate() {
            for &i in &axis.internodes {
                axis_of[i as usize] = id as u32;
            }
            let first = axis.internodes[0];
            let node = &nodes[first as usize];
            let base = node.base_plant_m + axis.offset_m;
            let length_m: f32 = axis.internodes.iter().map(|&i| nodes[i as usize].length_m).sum();
            let own_anchor = [base.x, base.y, base.z, length_m];
            let own = [
                branch_stiffness(length_m, node.radius_m),
                unit_f32(hash_draw(seed, Stream::Wind, first as u64)),
            ];
            // Parents come before children, so the parent's data is there.
            let v = match axis.parent_axis.map(|p| data[p as usize]) {
                None => WindVertex {
                    params: [0.0, 0.0, 0.0, height_m],
                    ..Default::default()
                },
                Some(parent) => {
                    let level = parent.params[0] + 1.0;
                    let mut v = WindVertex {
                        params: [level, 0.0, 0.0, height_m],
                        ..parent
                    };
                    if level == 1.0 {
                        v.anchor_1 = own_anchor;
                        v.branch[0..2].copy_from_slice(&own);
                    } else if level == 2.0 {
                        v.anchor_2 = own_anchor;
                        v.branch[2..4].copy_from_slice(&own);
                    }
                    v
                }
            };
            data.push(v);
        }
        Self {
            axis_of,
            axes: data,
            seed,
        }
    }

    /// The wind data of leaf `rank` (its place in the pruning order) on `internode`: its axis's,
    /// with the leaf's own phase (the flutter reach is set per corner by the cards).
    pub(crate) fn leaf(&self, internode: u32, rank: usize) -> WindVertex {
        let mut v = self.of_internode(internode);
        v.params[2] = unit_f32(hash_draw(self.seed, Stream::LeafWind, rank as u64));
        v
    }

    fn of_internode(&self, internode: u32) -> WindVertex {
        let axis = self.axis_of.get(internode as usize).copied().unwrap_or(0);
        self.axes.get(axis as usize).copied().unwrap_or_default()
    }

    /// The wind data of every vertex of `mesh`, tubes swept along `level_axes` (the level's
    /// axes: each starts at the same internode as an axis of the decomposition) with rings
    /// `rings`: a ring's vertices, and a cap's after its last ring, belong to the ring's axis.
    pub(crate) fn bark(&self, mesh: &CpuMesh, rings: &[RingSpan], level_axes: &[Axis]) -> WindStreams {
        let mut out = WindStreams::default();
        let n = mesh.vertex_count();
        out.reserve(n);
        for (k, ring) in rings.iter().enumerate() {
            let end = rings.get(k + 1).map_or(n, |r| r.first_vertex as usize);
            let first = level_axes[ring.axis as usize].internodes[0];
            out.push_repeated(self.of_internode(first), end.saturating_sub(out.len()));
        }
        // Vertices before the first ring (none are made) would be the trunk's.
        debug_assert_eq!(out.len(), n);
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::mesh::axes::decompose;
    use crate::model::skeleton::{Internode, NO_NODE};
    use glam::Vec3;

    /// A trunk of two, a limb of two on its first node, a twig of two on the limb's first node,
    /// and a level-3 shoot on the twig's first node.
    fn tree() -> Skeleton {
        let mut nodes: Vec<Internode> = Vec::new();
        let mut push = |parent: u32, dir: Vec3, radius: f32, lateral: bool| {
            let mut n = Internode::seedling(1.0, radius);
            n.parent = parent;
            n.direction = dir;
            let id = nodes.len() as u32;
            if parent != NO_NODE {
                let p = &mut nodes[parent as usize];
                n.base_plant_m = p.tip_plant_m();
                if lateral {
                    p.lateral_child = id
                } else {
                    p.main_child = id
                }
            }
            nodes.push(n);
        };
        push(NO_NODE, Vec3::Y, 0.2, false); // 0 trunk
        push(0, Vec3::Y, 0.15, false); // 1 trunk
        push(0, Vec3::X, 0.05, true); // 2 limb
        push(2, Vec3::X, 0.04, false); // 3 limb
        push(2, Vec3::Z, 0.01, true); // 4 twig
        push(4, Vec3::Z, 0.008, false); // 5 twig
        push(4, Vec3::Y, 0.005, true); // 6 shoot
        Skeleton {
            internodes: nodes,
            ..Default::default()
        }
    }

    #[test]
    fn each_level_stores_its_ancestors_anchors() {
        let s = tree();
        let axes = decompose(&s);
        let h = WindHierarchy::new(&s, &axes, Seed(3));
        let trunk = h.of_internode(1);
        assert_eq!(trunk.params, [0.0, 0.0, 0.0, 2.0]);
        assert_eq!(trunk.anchor_1[3], 0.0);
        let limb = h.of_internode(2);
        assert_eq!(limb.params[0], 1.0);
        assert_eq!(limb.anchor_2[3], 0.0);
        let twig = h.of_internode(5);
        assert_eq!(twig.params[0], 2.0);
        assert_eq!(twig.anchor_1, limb.anchor_1);
        assert_eq!(twig.branch[0..2], limb.branch[0..2]);
        assert!(
            (twig.anchor_2[0] - 1.0).abs() < 0.2 && twig.anchor_2[3] == 2.0,
            "{:?}",
            twig.anchor_2
        );
        // The thin twig is softer than the limb.
        assert!(twig.branch[2] < limb.branch[0]);
        // Level 3 moves with its level-2 ancestor.
        let shoot = h.of_internode(6);
        assert_eq!(shoot.params[0], 3.0);
        assert_eq!(
            (shoot.anchor_1, shoot.anchor_2, shoot.branch),
            (twig.anchor_1, twig.anchor_2, twig.branch)
        );
        // Leaves have phases of their own.
        assert_ne!(h.leaf(5, 0).params[2], h.leaf(5, 1).params[2]);
    }
}
