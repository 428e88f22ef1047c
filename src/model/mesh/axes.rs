//! Axis decomposition: the skeleton as a set of tubes.
//!
//! At every fork the dominant child (the thicker one; the terminal child on a tie) continues the
//! parent's tube, so a trunk is one tube from the ground to the leader's tip even where the
//! terminal bud died and a lateral took over (sympodial growth). Every other child starts a new
//! axis whose first point lies on the parent's centre line, inside the parent tube.

use crate::model::skeleton::{NO_NODE, Skeleton};

/// One tube: a chain of internodes, base first.
#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    /// Internode indices along the axis, base first.
    pub internodes: Vec<u32>,
    /// Index (into the axis list) of the axis this one branches from, or `None` for the trunk.
    pub parent_axis: Option<u32>,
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

/// Every axis of the skeleton, parents before children (an axis's parent has a smaller index).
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
        });
    }
    axes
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
