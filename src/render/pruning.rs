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

/// Side scale of the leaf of `rank` out of `count` at kept fraction `lambda`: the CPU twin of
/// `pruned_side_scale` in shaders/plant.wgsl (same window, same narrowing), used by tests and
/// reports. Ranks below λ − t keep `√(1/λ)`, above λ + t vanish, and between they shrink
/// linearly in area; t is narrowed to stay inside [0, 1] so the mean weight is exactly λ.
pub fn side_scale(rank: usize, count: usize, lambda: f32, transition: f32) -> f32 {
    if lambda >= 1.0 {
        return 1.0;
    }
    let u = (rank as f32 + 0.5) / count.max(1) as f32;
    let t = transition.min(lambda).min(1.0 - lambda);
    let weight = if t > 0.0 {
        ((lambda + t - u) / (2.0 * t)).clamp(0.0, 1.0)
    } else if u < lambda {
        1.0
    } else {
        0.0
    };
    (weight / lambda).sqrt()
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pruning_keeps_the_total_leaf_area() {
        let n = 10_000;
        for lambda in [0.02, 0.05, 0.1, 0.15, 0.3, 0.5, 0.85, 0.95, 0.999, 1.0] {
            let area: f64 = (0..n)
                .map(|i| (side_scale(i, n, lambda, TRANSITION) as f64).powi(2))
                .sum();
            assert!(
                (area / n as f64 - 1.0).abs() < 2e-3,
                "λ {lambda}: area ratio {}",
                area / n as f64
            );
            // Everything the window can reach is drawn, nothing beyond it.
            let lod = ViewLod {
                kept_fraction: lambda,
                ..ViewLod::FULL
            };
            let drawn = lod.leaves_drawn(n);
            assert!(
                (drawn..n).all(|i| side_scale(i, n, lambda, TRANSITION) == 0.0),
                "λ {lambda}"
            );
            assert!(drawn == n || side_scale(drawn - 1, n, lambda, TRANSITION) >= 0.0);
        }
    }

    #[test]
    fn the_shrink_is_continuous_in_lambda() {
        // A leaf near the cut changes area smoothly as λ moves (linearly across the window):
        // no pop. Area steps stay within the window's slope, dλ / (2 t λ).
        let n = 1000;
        let rank = 300;
        let area = |lambda: f32| side_scale(rank, n, lambda, TRANSITION).powi(2);
        let mut last = area(0.2);
        for step in 1..=400 {
            let lambda = 0.2 + step as f32 * 0.0005;
            let a = area(lambda);
            assert!(
                (a - last).abs() < 0.0005 / (2.0 * TRANSITION * 0.2) * 1.01,
                "λ {lambda}: {last} → {a}"
            );
            last = a;
        }
    }
}
