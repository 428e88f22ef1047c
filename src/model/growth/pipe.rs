//! Branch radii by the pipe model: `r^n = Σ r_child^n`, tips at a fixed radius.
//!
//! Radii only ever grow: each internode keeps the largest `r^n` it has had, so shedding a branch
//! leaves the wood that carried it (the memory of shed children). Only internodes whose subtree
//! changed (new nodes and their ancestors) are recomputed; `r^n` is cached per internode.

use crate::model::skeleton::{NO_NODE, Skeleton};

/// Brings every radius up to date in one basipetal pass.
///
/// `pow` caches `r^n` per internode and `dirty` is scratch; the caller keeps both between calls
/// and clears `pow` whenever the arena is compacted (indices move). An internode is recomputed
/// when it is new (beyond the cache) or a child changed.
pub(crate) fn update_radii(
    skel: &mut Skeleton,
    exponent: f32,
    tip_radius_m: f32,
    pow: &mut Vec<f32>,
    dirty: &mut Vec<bool>,
) {
    let n = skel.len();
    let inv = 1.0 / exponent;
    let tip_pow = tip_radius_m.powf(exponent);
    if pow.len() > n {
        pow.clear();
    }
    let fresh_from = pow.len();
    pow.resize(n, 0.0);
    dirty.clear();
    dirty.resize(n, false);
    for i in (0..n).rev() {
        if i >= fresh_from {
            dirty[i] = true;
        }
        if !dirty[i] {
            continue;
        }
        let node = &skel.internodes[i];
        let has_children = node.main_child != NO_NODE || node.lateral_child != NO_NODE;
        let mut sum = 0.0f32;
        if has_children {
            for c in [node.main_child, node.lateral_child] {
                if c != NO_NODE {
                    sum += pow[c as usize];
                }
            }
        } else {
            sum = tip_pow;
        }
        // Never shrink: keep the largest r^n, including the stored radius after compaction.
        let kept = sum.max(pow[i]).max(if i >= fresh_from {
            node.radius_m.powf(exponent)
        } else {
            0.0
        });
        let changed = kept != pow[i] || i >= fresh_from;
        pow[i] = kept;
        if changed {
            skel.internodes[i].radius_m = kept.powf(inv);
            let parent = skel.internodes[i].parent;
            if parent != NO_NODE {
                dirty[parent as usize] = true;
            }
        }
    }
}
