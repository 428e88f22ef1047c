//! Natural pruning (after Takenaka 1994): a lateral branch whose gathered light per internode
//! falls below a threshold is shed, with its whole subtree. This is what clears the lower bole
//! under a closed crown. An open-grown tree is lit from the side too, which the shadow grid's
//! downward cone does not see, so a species' live crown ratio (crown length / height, the
//! forester's figure) can also be stated: branches leaving the trunk below `(1 − c)·height` are
//! shed.

use glam::Vec3;
use rayon::prelude::*;

use super::allocation::LightSums;
use crate::model::skeleton::{BudState, NO_NODE, Skeleton};

/// What decides which branches are shed.
#[derive(Clone, Copy, Debug)]
pub(crate) struct ShedRule {
    /// Light per internode below which a lateral branch is shed.
    pub(crate) threshold: f32,
    /// Branches younger than this many iterations are kept.
    pub(crate) min_age: u32,
    /// The current iteration.
    pub(crate) iteration: u32,
    /// Laterals leaving the trunk (axis order 0) below this height (m) are shed; 0 keeps them.
    pub(crate) crown_base_m: f32,
}

impl ShedRule {
    /// The rule for this iteration: the crown base is `(1 − live_crown_ratio)` of the plant's
    /// current height, scaled down below `live_crown_full_height_m`.
    pub(crate) fn new(o: &crate::model::preset::SheddingOptions, iteration: u32, skel: &Skeleton) -> Self {
        let crown_base_m = if o.live_crown_ratio < 1.0 {
            let height = skel
                .internodes
                .par_iter()
                .with_min_len(8192)
                .map(|n| n.tip_plant_m().y)
                .reduce(|| 0.0, f32::max);
            crown_base_for(o.live_crown_ratio, o.live_crown_full_height_m, height)
        } else {
            0.0
        };
        Self {
            threshold: o.light_per_internode_threshold,
            min_age: o.min_age_iterations,
            iteration,
            crown_base_m,
        }
    }
}

/// The crown base (m) of a tree `height_m` tall: `(1 − ratio) × height`, times `height /
/// full_height_m` while the tree is shorter than that (a young tree keeps more of its crown).
fn crown_base_for(ratio: f32, full_height_m: f32, height_m: f32) -> f32 {
    let youth = if full_height_m > 0.0 {
        (height_m / full_height_m).clamp(0.0, 1.0)
    } else {
        1.0
    };
    (1.0 - ratio) * height_m * youth
}

/// Marks the internodes to shed: every lateral branch (an internode that is its parent's
/// `lateral_child`) older than `min_age` iterations with `light / internodes < threshold`, or
/// leaving the trunk below the crown base, and everything above it. Returns the number marked.
pub(crate) fn mark_shed(skel: &Skeleton, light: &LightSums, rule: ShedRule, shed: &mut Vec<bool>) -> usize {
    let n = skel.len();
    // Each lateral's own verdict in parallel, then one pass in index order (parents first)
    // carries a shed parent's verdict up to its subtree.
    shed.clear();
    shed.par_extend((0..n).into_par_iter().with_min_len(8192).map(|i| {
        if i == 0 {
            return false;
        }
        let node = &skel.internodes[i];
        let parent = &skel.internodes[node.parent as usize];
        if parent.lateral_child != i as u32 || node.created_iteration as u32 + rule.min_age > rule.iteration {
            return false;
        }
        let below_crown = parent.axis_order == 0 && node.base_plant_m.y < rule.crown_base_m;
        below_crown || light.total(i) / (light.count[i] as f32) < rule.threshold
    }));
    let mut marked = 0;
    for i in 1..n {
        let s = shed[i] || shed[skel.internodes[i].parent as usize];
        shed[i] = s;
        marked += s as usize;
    }
    marked
}

/// Removes marked internodes, keeping parent-before-child order, and their shadow; the parent
/// of a shed branch loses its lateral bud for good.
pub(crate) fn remove_shed(skel: &mut Skeleton, shed: &[bool], mut removed: impl FnMut(Vec3)) {
    if !shed.iter().any(|&s| s) {
        return;
    }
    let mut new_index = vec![NO_NODE; skel.len()];
    let mut next = 0u32;
    for (i, &s) in shed.iter().enumerate() {
        if s {
            removed(skel.internodes[i].tip_plant_m());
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
    skel.internodes.par_iter_mut().with_min_len(8192).for_each(|node| {
        node.parent = remap(node.parent);
        if node.lateral_child != NO_NODE && remap(node.lateral_child) == NO_NODE {
            node.lateral_bud = BudState::Dead;
        }
        if node.main_child != NO_NODE && remap(node.main_child) == NO_NODE {
            node.terminal_bud = BudState::Dead;
        }
        node.main_child = remap(node.main_child);
        node.lateral_child = remap(node.lateral_child);
    });
}

#[cfg(test)]
mod tests {
    use super::crown_base_for;

    #[test]
    fn a_young_tree_keeps_more_of_its_crown() {
        let close = |a: f32, b: f32| (a - b).abs() < 1e-5;
        // Scots pine's ratio 0.55: the full rule from 15 m up.
        assert!(close(crown_base_for(0.55, 15.0, 20.0), 9.0), "mature: (1 − 0.55) × 20");
        assert!(close(crown_base_for(0.55, 15.0, 15.0), 6.75), "at the full height");
        assert!(
            close(crown_base_for(0.55, 15.0, 7.5), 0.45 * 7.5 * 0.5),
            "half as tall: half the rule"
        );
        assert!(
            close(crown_base_for(0.55, 0.0, 8.0), 3.6),
            "0: the ratio at every height"
        );
        assert_eq!(crown_base_for(0.55, 15.0, 0.0), 0.0);
        // The crown base never falls as the tree grows (shedding cannot be undone).
        let mut last = 0.0;
        for k in 0..=300 {
            let base = crown_base_for(0.55, 15.0, 0.1 * k as f32);
            assert!(base >= last);
            last = base;
        }
    }
}
