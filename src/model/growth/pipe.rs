//! Branch radii by the pipe model: `r^n = Σ r_child^n`, tips at a fixed radius.
//!
//! Radii only ever grow: each internode keeps the largest radius it has had, so shedding a
//! branch leaves the wood that carried it (the memory of shed children).

use crate::model::skeleton::{NO_NODE, Skeleton};

/// Recomputes every radius in one basipetal pass.
pub fn update_radii(skel: &mut Skeleton, exponent: f32, tip_radius_m: f32) {
    let n = skel.len();
    // Σ r^n of the children, accumulated into each parent as we walk down.
    let mut sum_pow = vec![0.0f64; n];
    let e = exponent as f64;
    for i in (0..n).rev() {
        let node = &skel.internodes[i];
        let has_children = node.main_child != NO_NODE || node.lateral_child != NO_NODE;
        let r_new = if has_children { sum_pow[i].powf(1.0 / e) as f32 } else { tip_radius_m };
        let r = skel.internodes[i].radius_m.max(r_new);
        skel.internodes[i].radius_m = r;
        let parent = skel.internodes[i].parent;
        if parent != NO_NODE {
            sum_pow[parent as usize] += (r as f64).powf(e);
        }
    }
}
