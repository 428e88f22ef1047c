//! The crown of a plant in a stand, measured on its leaves (the mesh's own, placed once) in
//! scene space, so that a stand tree and the same tree grown alone compare directly:
//!
//! - **height**: the highest node above the ground;
//! - **crown base** (forester's): the lowest branch of substance ([`crate::model::allometry`]:
//!   the lowest branch off the stem carrying at least 0.1 % of the leaves);
//! - **leaf base**: the 5th percentile of the leaves' heights — where the foliage really starts,
//!   robust to a stray low twig;
//! - **crown radius**: the 90th percentile of the leaves' horizontal distances from the trunk's
//!   axis (the crown width is twice it);
//! - **crown offset**: the mean of the leaves' horizontal offsets from the trunk base, scene space
//!   `(x, z)`: zero for a symmetric crown, pointing to where the crown leans.

use serde::Serialize;

use crate::model::allometry::measure;
use crate::model::growth::stand::Placement;
use crate::model::mesh::plant::plant_leaves;
use crate::model::preset::Preset;
use crate::model::seed::Seed;
use crate::model::skeleton::Skeleton;

/// Share of the leaves below the leaf base.
pub const LEAF_BASE_PERCENTILE: f32 = 0.05;

/// Share of the leaves within the crown radius.
pub const CROWN_RADIUS_PERCENTILE: f32 = 0.9;

/// A crown's figures (m, scene space).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Crown {
    /// Highest node above the ground.
    pub height_m: f32,
    /// Forester's crown base: the lowest branch of substance.
    pub crown_base_m: f32,
    /// 5th percentile of the leaves' heights.
    pub leaf_base_m: f32,
    /// 90th percentile of the leaves' distances from the trunk axis.
    pub crown_radius_m: f32,
    /// Twice the crown radius.
    pub crown_width_m: f32,
    /// Mean horizontal offset `(x, z)` of the leaves from the trunk base, scene space.
    pub crown_offset_m: [f32; 2],
    /// Leaves on the plant.
    pub leaves: usize,
}

/// The `share` quantile of `values` (sorted in place); 0 when empty.
fn quantile(values: &mut [f32], share: f32) -> f32 {
    if values.is_empty() {
        return 0.0;
    }
    values.sort_by(f32::total_cmp);
    let k = ((values.len() - 1) as f32 * share).round() as usize;
    values[k]
}

/// Measures the crown of `skeleton` (grown from `preset` and `seed`) standing at `placement`.
pub fn measure_crown(skeleton: &Skeleton, preset: &Preset, seed: Seed, placement: &Placement) -> Crown {
    let leaves = plant_leaves(skeleton, &preset.leaves, seed);
    let opaque = crate::model::textures::leaf_opaque_fraction(preset.leaves.shape, preset.leaves.alpha_cutoff);
    let crown_base_m = measure(skeleton, &leaves, opaque).crown_base_m;
    let height_m = skeleton.stats().height_m;
    let mut heights: Vec<f32> = leaves.iter().map(|l| l.centre_m.y).collect();
    // Plant space is scene space turned about the trunk: distances from the axis and heights
    // are the same in both, offsets turn with the plant.
    let mut radii: Vec<f32> = leaves
        .iter()
        .map(|l| glam::Vec2::new(l.centre_m.x, l.centre_m.z).length())
        .collect();
    let sum = leaves.iter().fold(glam::DVec3::ZERO, |a, l| {
        a + glam::DVec3::new(l.centre_m.x as f64, 0.0, l.centre_m.z as f64)
    });
    let mean = if leaves.is_empty() {
        glam::Vec3::ZERO
    } else {
        (sum / leaves.len() as f64).as_vec3()
    };
    let offset = placement.direction(mean);
    let crown_radius_m = quantile(&mut radii, CROWN_RADIUS_PERCENTILE);
    Crown {
        height_m,
        crown_base_m,
        leaf_base_m: quantile(&mut heights, LEAF_BASE_PERCENTILE),
        crown_radius_m,
        crown_width_m: 2.0 * crown_radius_m,
        crown_offset_m: [offset.x, offset.z],
        leaves: leaves.len(),
    }
}
