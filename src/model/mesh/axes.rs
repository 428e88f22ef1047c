//! Axis decomposition: the skeleton as a set of tubes.
//!
//! At every fork the dominant child (the thicker one; the terminal child on a tie) continues the
//! parent's tube, so a trunk is one tube from the ground to the leader's tip even where the
//! terminal bud died and a lateral took over (sympodial growth). Every other child starts a new
//! axis; the mesher moves it (and all it carries) off the parent's centre line so that its first
//! ring touches the parent's wall from inside (`forks.rs`).

use glam::{DVec3, Vec3};

use super::centre_line::CentreLine;
use super::forks::base_offset_m;
use crate::model::skeleton::{NO_NODE, Skeleton};

/// One tube: a chain of internodes, base first.
#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    /// Internode indices along the axis, base first.
    pub internodes: Vec<u32>,
    /// Index (into the axis list) of the axis this one branches from, or `None` for the trunk.
    pub parent_axis: Option<u32>,
    /// How far (m) the mesher moves this axis, and everything that grows from it, off the
    /// skeleton: its parent's offset plus its own fork's, so it leaves its parent's surface.
    pub offset_m: Vec3,
}

/// The dominant child of internode `i`, if it has any child.
pub(crate) fn dominant_child(skeleton: &Skeleton, i: usize) -> Option<u32> {
    let n = &skeleton.internodes[i];
    match (n.main_child, n.lateral_child) {
        (NO_NODE, NO_NODE) => None,
        (m, NO_NODE) => Some(m),
        (NO_NODE, l) => Some(l),
        (m, l) => {
            let rm = skeleton.internodes[m as usize].radius_m;
            let rl = skeleton.internodes[l as usize].radius_m;
            Some(if rl > rm { l } else { m })
        }
    }
}

/// Every axis of the skeleton, parents before children (an axis's parent has a smaller index),
/// with the offsets that start each lateral on its parent's surface.
pub fn decompose(skeleton: &Skeleton) -> Vec<Axis> {
    let nodes = &skeleton.internodes;
    let dominant: Vec<u32> = (0..nodes.len())
        .map(|i| dominant_child(skeleton, i).unwrap_or(NO_NODE))
        .collect();
    // axis_of[i]: the axis internode i belongs to, filled as axes are walked.
    let mut axis_of = vec![u32::MAX; nodes.len()];
    let mut axes = Vec::new();
    for (start, node) in nodes.iter().enumerate() {
        let parent = node.parent;
        let starts_axis = parent == NO_NODE || dominant[parent as usize] != start as u32;
        if !starts_axis {
            continue;
        }
        let id = axes.len() as u32;
        let mut chain = Vec::new();
        let mut i = start as u32;
        while i != NO_NODE {
            axis_of[i as usize] = id;
            chain.push(i);
            i = dominant[i as usize];
        }
        axes.push(Axis {
            internodes: chain,
            parent_axis: (parent != NO_NODE).then(|| axis_of[parent as usize]),
            offset_m: Vec3::ZERO,
        });
    }
    add_fork_offsets(skeleton, &mut axes);
    axes
}

/// Fills every axis's offset, parents first: the parent's own plus the one that moves this
/// axis's first ring onto the parent's wall at the node it grows from (`forks::base_offset_m`).
fn add_fork_offsets(skeleton: &Skeleton, axes: &mut [Axis]) {
    let nodes = &skeleton.internodes;
    // Each internode's position along its axis.
    let mut position = vec![0u32; nodes.len()];
    for axis in axes.iter() {
        for (j, &i) in axis.internodes.iter().enumerate() {
            position[i as usize] = j as u32;
        }
    }
    for id in 0..axes.len() {
        let Some(p) = axes[id].parent_axis else {
            continue;
        };
        let first = &nodes[axes[id].internodes[0] as usize];
        let parent = &axes[p as usize];
        // Offsets move whole axes, so the parent's tangent and radius do not depend on its own.
        let line = CentreLine {
            nodes,
            internodes: &parent.internodes,
            offset_m: DVec3::ZERO,
        };
        // The lateral grows from the tip of `first.parent`: node `position + 1` of the parent.
        let j = position[first.parent as usize] as usize + 1;
        let fallback = nodes[first.parent as usize].direction.as_dvec3();
        let tangent = line.tangent(j).try_normalize().unwrap_or(fallback);
        let own = base_offset_m(
            tangent,
            line.radius_m(j),
            first.direction.as_dvec3(),
            first.radius_m as f64,
        );
        axes[id].offset_m = (parent.offset_m.as_dvec3() + own).as_vec3();
    }
}

/// The part of every axis that a level keeps (`kept`, per internode: an ancestor-closed set, so
/// each axis keeps a prefix), parents before children as in `axes`, with the fork offsets
/// computed again for `skeleton`'s radii (the level's, which may be thicker than the ones `axes`
/// were placed with), so every kept lateral still starts on its parent's wall. Also returns how
/// many axes keep nothing.
pub fn kept_axes(skeleton: &Skeleton, axes: &[Axis], kept: &[bool]) -> (Vec<Axis>, usize) {
    let mut new_index = vec![u32::MAX; axes.len()];
    let mut out = Vec::with_capacity(axes.len());
    for (id, axis) in axes.iter().enumerate() {
        let len = axis.internodes.iter().take_while(|&&i| kept[i as usize]).count();
        if len == 0 {
            continue;
        }
        // An ancestor-closed set keeps the node a kept lateral grows from, so its parent axis.
        let parent_axis = axis.parent_axis.map(|p| new_index[p as usize]);
        debug_assert!(parent_axis.is_none_or(|p| p != u32::MAX));
        new_index[id] = out.len() as u32;
        out.push(Axis {
            internodes: axis.internodes[..len].to_vec(),
            parent_axis,
            offset_m: Vec3::ZERO,
        });
    }
    add_fork_offsets(skeleton, &mut out);
    let dropped = axes.len() - out.len();
    (out, dropped)
}

/// Each internode's offset (m): its axis's (see [`Axis::offset_m`]); `internode_count` is the
/// skeleton's length. Leaves use it to stay on the tubes the mesher moved.
pub fn internode_offsets_m(axes: &[Axis], internode_count: usize) -> Vec<Vec3> {
    let mut out = vec![Vec3::ZERO; internode_count];
    for axis in axes {
        for &i in &axis.internodes {
            out[i as usize] = axis.offset_m;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::skeleton::Internode;
    use glam::Vec3;

    /// A trunk of three with one lateral on the first node; the lateral is thicker at node 2.
    fn forked() -> Skeleton {
        let mut a = Internode::seedling(1.0, 0.1);
        a.main_child = 1;
        a.lateral_child = 3;
        let mut b = Internode::seedling(1.0, 0.05);
        b.parent = 0;
        b.base_plant_m = Vec3::Y;
        b.main_child = 2;
        let mut c = b;
        c.parent = 1;
        c.main_child = NO_NODE;
        c.base_plant_m = Vec3::Y * 2.0;
        let mut d = b;
        d.parent = 0;
        d.main_child = NO_NODE;
        d.radius_m = 0.08;
        d.direction = Vec3::X;
        Skeleton {
            internodes: vec![a, b, c, d],
            ..Default::default()
        }
    }

    #[test]
    fn thicker_child_continues_the_tube() {
        let axes = decompose(&forked());
        assert_eq!(axes.len(), 2);
        assert_eq!(axes[0].internodes, vec![0, 3]);
        assert_eq!(axes[0].parent_axis, None);
        assert_eq!(axes[1].internodes, vec![1, 2]);
        assert_eq!(axes[1].parent_axis, Some(0));
    }

    #[test]
    fn a_lateral_is_moved_onto_its_parents_wall() {
        let axes = decompose(&forked());
        assert_eq!(axes[0].offset_m, Vec3::ZERO);
        // Parent tangent at node 1 of the trunk axis [0, 3]: (X + Y)/√2; its radius there
        // (0.1 + 0.08)/2 = 0.09. The lateral (up, r = 0.05) is 45° off it, its lower edge
        // touches: s = R − r·cos 45° = 0.054645, toward (−X + Y)/√2.
        let s = 0.09 - 0.05 * std::f32::consts::FRAC_1_SQRT_2;
        let expected = Vec3::new(-1.0, 1.0, 0.0) * (s * std::f32::consts::FRAC_1_SQRT_2);
        assert!((axes[1].offset_m - expected).length() < 1e-6, "{}", axes[1].offset_m);
        let per_internode = internode_offsets_m(&axes, 4);
        assert_eq!(per_internode[0], Vec3::ZERO);
        assert_eq!(per_internode[3], Vec3::ZERO);
        assert_eq!(per_internode[1], axes[1].offset_m);
        assert_eq!(per_internode[2], axes[1].offset_m);
    }

    #[test]
    fn every_internode_in_exactly_one_axis() {
        let s = forked();
        let mut seen = vec![0; s.internodes.len()];
        for a in decompose(&s) {
            for i in a.internodes {
                seen[i as usize] += 1;
            }
        }
        assert!(seen.iter().all(|&k| k == 1));
    }
}
