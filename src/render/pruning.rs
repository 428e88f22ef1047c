//! Level of detail for a view: the kept leaf fraction λ and the bark level, chosen exactly as
//! the export's LOD chain chooses them for a plant of that size on screen.

use crate::model::lod::{ViewSpec, kept_fraction};
use crate::model::preset::LodOptions;

/// Half-width of the leaf shrink window around λ (REFERENCE §3: t = 0.1).
pub const TRANSITION: f32 = 0.1;

/// What one view draws.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ViewLod {
    /// Plant height on screen (px) at the LOD distance.
    pub plant_height_px: f32,
    /// Kept leaf fraction λ (1 = every leaf).
    pub kept_fraction: f32,
    /// Index into `PlantMesh::lods` of the bark drawn.
    pub bark_level: usize,
}

impl ViewLod {
    /// Everything: every leaf and the finest bark.
    pub const FULL: ViewLod = ViewLod {
        plant_height_px: f32::INFINITY,
        kept_fraction: 1.0,
        bark_level: 0,
    };

    /// Leaves actually drawn out of `total`: those whose rank lies below λ + t.
    pub fn leaves_drawn(&self, total: usize) -> usize {
        if self.kept_fraction >= 1.0 {
            return total;
        }
        let t = TRANSITION.min(self.kept_fraction).min(1.0 - self.kept_fraction);
        (((self.kept_fraction + t) as f64 * total as f64).ceil() as usize).min(total)
    }
}

/// λ and bark level for a plant `extent_m` across whose levels are for `level_heights_px`
/// (`PlantMesh::lods[k].level.plant_height_px`), seen as `view` describes (its distance is the
/// LOD distance).
pub fn view_lod(extent_m: f32, level_heights_px: &[f32], lod: &LodOptions, view: ViewSpec) -> ViewLod {
    let height_px = view.height_px(extent_m);
    let lambda = kept_fraction(
        height_px / lod.full_detail_height_px,
        lod.half_leaves_size_ratio,
        lod.min_kept_fraction,
    );
    // Level k serves sizes up to its plant_height_px: take the coarsest that still covers this one.
    let bark_level = level_heights_px.iter().rposition(|&h| h >= height_px).unwrap_or(0);
    ViewLod {
        plant_height_px: height_px,
        kept_fraction: lambda,
        bark_level,
    }
}
