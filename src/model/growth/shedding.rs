//! Natural pruning (after Takenaka 1994): a lateral branch whose gathered light per internode
//! falls below a threshold is shed, with its whole subtree. This is what clears the lower bole.

use super::allocation::LightSums;
use crate::model::environment::Environment;
use crate::model::skeleton::{BudState, NO_NODE, Skeleton};

/// Marks the internodes to shed: every lateral branch (an internode that is its parent's
/// `lateral_child`) older than `min_age` iterations with `light / internodes < threshold`, and
/// everything above it. Returns the number marked.
pub(crate) fn mark_shed(
    skel: &Skeleton,
    light: &LightSums,
    threshold: f32,
    min_age: u32,
    iteration: u32,
    shed: &mut Vec<bool>,
) -> usize {
    let n = skel.len();
    shed.clear();
    shed.resize(n, false);
    let mut marked = 0;
    for i in 1..n {
        let node = &skel.internodes[i];
        let parent = node.parent as usize;
        let mut s = shed[parent];
        if !s
            && skel.internodes[parent].lateral_child == i as u32
            && node.created_iteration as u32 + min_age <= iteration
        {
            s = light.total(i) / (light.count[i] as f32) < threshold;
        }
        shed[i] = s;
        marked += s as usize;
    }
    marked
}

/// Removes marked internodes, keeping parent-before-child order, and their shadow; the parent
/// of a shed branch loses its lateral bud for good.
pub(crate) fn remove_shed(skel: &mut Skeleton, shed: &[bool], env: &mut Environment) {
    if !shed.iter().any(|&s| s) {
        return;
    }
    let mut new_index = vec![NO_NODE; skel.len()];
    let mut next = 0u32;
    for (i, &s) in shed.iter().enumerate() {
        if s {
            env.node_removed(skel.internodes[i].tip_plant_m());
        } else {
            new_index[i] = next;
            next += 1;
        }
    }
    let remap = |i: u32| if i == NO_NODE { NO_NODE } else { new_index[i as usize] };
    let mut k = 0;
    skel.internodes.retain(|_| {
        let keep = !shed[k];
        k += 1;
        keep
    });
    for node in &mut skel.internodes {
        node.parent = remap(node.parent);
        if node.lateral_child != NO_NODE && remap(node.lateral_child) == NO_NODE {
            node.lateral_bud = BudState::Dead;
        }
        if node.main_child != NO_NODE && remap(node.main_child) == NO_NODE {
            node.terminal_bud = BudState::Dead;
        }
        node.main_child = remap(node.main_child);
        node.lateral_child = remap(node.lateral_child);
    }
}
