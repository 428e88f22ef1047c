//! The pruning maths (Cook et al. 2007; docs/algorithms.md §3): the kept fraction λ for a screen
//! size, the kept prefix and the area factor that keeps the total leaf area, the shrink window
//! that lets leaves crossing the cut fade instead of popping (the CPU twin of the shader's
//! `prune_weight`), the level a view draws (chosen exactly as the export's chain chooses it),
//! and the contrast correction.

use glam::Vec3;

use super::ViewSpec;
use crate::model::preset::LodOptions;

/// Kept fraction `λ = b^(log ½ / log h)` for screen size ratio `b`, clamped to [min, 1].
///
/// `b ≥ 1` keeps everything; `h` must lie in (0, 1). NaN or non-positive `b` gives `min`.
pub fn kept_fraction(size_ratio: f32, half_ratio: f32, min_fraction: f32) -> f32 {
    if !(size_ratio > 0.0) {
        return min_fraction;
    }
    if size_ratio >= 1.0 {
        return 1.0;
    }
    let exponent = 0.5f32.ln() / half_ratio.ln();
    size_ratio.powf(exponent).clamp(min_fraction, 1.0)
}

/// Leaves a level keeps out of `total`: `round(λ·total)`, at least one when there are any.
pub fn kept_count(total: usize, kept_fraction: f32) -> usize {
    if total == 0 {
        return 0;
    }
    ((kept_fraction as f64 * total as f64).round() as usize).clamp(1, total)
}

/// Side scale of each kept leaf that makes a kept prefix of `kept_area_m2` carry the whole
/// plant's `total_area_m2`: `√(total / kept)`, exact for the prefix actually kept (better than
/// `1/√λ` for small prefixes, whose mean leaf size wanders); 1 when nothing is kept.
pub fn prefix_side_scale(total_area_m2: f64, kept_area_m2: f64) -> f32 {
    if kept_area_m2 > 0.0 {
        (total_area_m2 / kept_area_m2).sqrt() as f32
    } else {
        1.0
    }
}

/// Half-width of the leaf shrink window around λ (docs/algorithms.md §3: t = 0.1).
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

    /// Leaves actually drawn out of `total`: the ranks whose weight is above zero, those with
    /// `(rank + ½) / total < λ + t`.
    pub fn leaves_drawn(&self, total: usize) -> usize {
        if self.kept_fraction >= 1.0 {
            return total;
        }
        let t = window(self.kept_fraction, TRANSITION);
        let reach = (self.kept_fraction + t) as f64 * total as f64 - 0.5;
        // The first leaf always stays, as the export's levels keep at least one.
        (reach.ceil().max(1.0) as usize).min(total)
    }
}

/// The shrink window's half-width at λ: `transition`, narrowed near 0 and 1 so the window stays
/// inside the order.
fn window(lambda: f32, transition: f32) -> f32 {
    transition.min(lambda).min(1.0 - lambda).max(0.0)
}

/// Area weight (0–1) of the leaf of `rank` out of `count` at kept fraction `lambda`: the CPU twin
/// of `prune_weight` in shaders/plant.wgsl. Ranks below λ − t weigh 1, above λ + t nothing, and
/// between the weight falls linearly, so a leaf crossing the cut shrinks instead of popping. The
/// first leaf (rank 0) always weighs 1, so even a plant of a few leaves far away keeps one.
pub fn prune_weight(rank: usize, count: usize, lambda: f32, transition: f32) -> f32 {
    if lambda >= 1.0 || rank == 0 {
        return 1.0;
    }
    let u = (rank as f32 + 0.5) / count.max(1) as f32;
    let t = window(lambda, transition);
    if t > 0.0 {
        ((lambda + t - u) / (2.0 * t)).clamp(0.0, 1.0)
    } else if u < lambda {
        1.0
    } else {
        0.0
    }
}

/// Factor on every drawn leaf's weighted area that makes the drawn area equal the whole plant's:
/// `Σ a / Σ w·a` over the leaves in rank order (`areas_m2`). This is the export's rule (the exact
/// ratio for the prefix kept, not 1/λ, which drifts for small prefixes); 1 with nothing drawn.
pub fn area_factor(areas_m2: &[f32], lambda: f32, transition: f32) -> f32 {
    let n = areas_m2.len();
    let (mut total, mut weighted) = (0.0f64, 0.0f64);
    for (rank, &a) in areas_m2.iter().enumerate() {
        total += a as f64;
        weighted += (prune_weight(rank, n, lambda, transition) * a) as f64;
    }
    if weighted > 0.0 { (total / weighted) as f32 } else { 1.0 }
}

/// The plant's mean leaf orientation terms for contrast correction, area-weighted over every
/// leaf (`centres_normals`: centre, shading normal, winding normal; `areas_m2`; rank order): the
/// mean of `max(n·l, 0)` and of `max(−n·l, 0)` and of the ambient sky weight `½ + ½ n_y`, with
/// `n` each card's shading normal flipped as the shader flips it, by the side of the card (its
/// winding) that faces `eye_m`. Zeros without leaves.
pub fn mean_leaf_orientation(centres_normals: &[[Vec3; 3]], areas_m2: &[f32], eye_m: Vec3, sun_dir: Vec3) -> [f32; 3] {
    let (mut lit, mut through, mut up, mut total) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for (&[c, n, winding], &a) in centres_normals.iter().zip(areas_m2) {
        let seen = if (eye_m - c).dot(winding) >= 0.0 { n } else { -n };
        let cos = seen.dot(sun_dir) as f64;
        let a = a as f64;
        lit += a * cos.max(0.0);
        through += a * (-cos).max(0.0);
        up += a * (0.5 + 0.5 * seen.y as f64);
        total += a;
    }
    if !(total > 0.0) {
        return [0.0; 3];
    }
    [(lit / total) as f32, (through / total) as f32, (up / total) as f32]
}

/// Contrast factor α = √λ on each survivor's departure from the mean shading (Cook et al.
/// 2007): a pixel behind λ as many leaves varies 1/√λ as much, so each leaf varies √λ as much.
pub fn contrast_factor(lambda: f32) -> f32 {
    if lambda.is_nan() {
        1.0
    } else {
        lambda.clamp(0.0, 1.0).sqrt()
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mean_orientation_of_known_crowns() {
        let sun = Vec3::new(0.0, 0.6, 0.8);
        let eye = Vec3::new(0.0, 0.0, 10.0);
        // Every card faces the sun: fully lit, nothing through, up weight ½ + ½·0.6.
        let facing = vec![[Vec3::ZERO, sun, sun]; 3];
        let [lit, through, up] = mean_leaf_orientation(&facing, &[1.0; 3], eye, sun);
        assert!((lit - 1.0).abs() < 1e-6 && through == 0.0 && (up - 0.8).abs() < 1e-6);
        // A card seen from behind is turned toward the viewer first; area weights count. The
        // side seen follows the winding, not the (bent) shading normal.
        let mixed = [[Vec3::ZERO, -Vec3::Z, -Vec3::Z], [Vec3::ZERO, Vec3::Y, Vec3::Y]];
        let [lit, through, _] = mean_leaf_orientation(&mixed, &[3.0, 1.0], eye, sun);
        assert!((lit - (3.0 * 0.8 + 0.6) / 4.0).abs() < 1e-6 && through == 0.0, "{lit}");
        assert_eq!(mean_leaf_orientation(&[], &[], eye, sun), [0.0; 3]);
        // A shading normal bent away from a card that faces the viewer is not flipped.
        let bent = [[Vec3::ZERO, -Vec3::Z, Vec3::Z]];
        let [lit, through, _] = mean_leaf_orientation(&bent, &[1.0], eye, sun);
        assert!(lit == 0.0 && (through - 0.8).abs() < 1e-6, "{lit} {through}");
        // α = √λ, clamped; NaN turns it off.
        assert_eq!(contrast_factor(0.25), 0.5);
        assert_eq!(contrast_factor(2.0), 1.0);
        assert_eq!(contrast_factor(-1.0), 0.0);
        assert_eq!(contrast_factor(f32::NAN), 1.0);
    }

    fn areas(n: usize) -> Vec<f32> {
        // Sizes that vary with rank, as a shuffled order leaves them: any prefix's mean differs.
        (0..n).map(|i| 0.5 + ((i * 7919) % 1000) as f32 / 1000.0).collect()
    }

    #[test]
    fn pruning_keeps_the_total_leaf_area_exactly() {
        let n = 10_000;
        let a = areas(n);
        let total: f64 = a.iter().map(|&x| x as f64).sum();
        for lambda in [0.0001, 0.02, 0.05, 0.1, 0.1263, 0.15, 0.3, 0.5, 0.85, 0.95, 0.999, 1.0] {
            let k = area_factor(&a, lambda, TRANSITION);
            let drawn: f64 = (0..n)
                .map(|i| (k * prune_weight(i, n, lambda, TRANSITION) * a[i]) as f64)
                .sum();
            assert!(
                (drawn / total - 1.0).abs() < 1e-5,
                "λ {lambda}: area ratio {}",
                drawn / total
            );
            // With equal leaves the factor is 1/λ (the mean weight is exactly λ), unless the
            // window is so small that the always-kept first leaf outweighs it.
            let k_equal = area_factor(&vec![1.0; n], lambda, TRANSITION);
            if lambda * n as f32 >= 10.0 {
                assert!((k_equal * lambda - 1.0).abs() < 2e-3, "λ {lambda}: {k_equal}");
            }
            // Exactly the ranks with a weight are drawn.
            let lod = ViewLod {
                kept_fraction: lambda,
                ..ViewLod::FULL
            };
            let count = lod.leaves_drawn(n);
            assert!(count >= 1, "λ {lambda}");
            assert!(
                (count..n).all(|i| prune_weight(i, n, lambda, TRANSITION) == 0.0),
                "λ {lambda}"
            );
            assert!(
                prune_weight(count - 1, n, lambda, TRANSITION) > 0.0,
                "λ {lambda}: rank {} drawn at zero area",
                count - 1
            );
        }
        assert_eq!(area_factor(&[], 0.3, TRANSITION), 1.0);
        // A plant of five leaves far away keeps one, whole and carrying all the area.
        let far = ViewLod {
            kept_fraction: 0.02,
            ..ViewLod::FULL
        };
        assert_eq!(far.leaves_drawn(5), 1);
        assert_eq!(far.leaves_drawn(0), 0);
        assert_eq!(prune_weight(0, 5, 0.02, TRANSITION), 1.0);
        assert!((area_factor(&[1.0; 5], 0.02, TRANSITION) - 5.0).abs() < 1e-6);
    }

    #[test]
    fn the_shrink_is_continuous_in_lambda() {
        // A leaf near the cut changes area smoothly as λ moves (linearly across the window):
        // no pop. Weight steps stay within the window's slope, dλ / (2t).
        let n = 1000;
        let rank = 300;
        let mut last = prune_weight(rank, n, 0.2, TRANSITION);
        for step in 1..=400 {
            let lambda = 0.2 + step as f32 * 0.0005;
            let w = prune_weight(rank, n, lambda, TRANSITION);
            assert!(
                (w - last).abs() <= 0.0005 / (2.0 * TRANSITION) * 1.01,
                "λ {lambda}: {last} → {w}"
            );
            last = w;
        }
    }

    #[test]
    fn kept_fraction_matches_the_paper() {
        // λ(h) = ½ by construction; λ(h²) = ¼; b ≥ 1 keeps all.
        assert!((kept_fraction(0.4, 0.4, 0.0) - 0.5).abs() < 1e-6);
        assert!((kept_fraction(0.16, 0.4, 0.0) - 0.25).abs() < 1e-6);
        assert_eq!(kept_fraction(1.5, 0.4, 0.0), 1.0);
        // Extremes: tiny, zero and NaN sizes clamp to the minimum.
        assert_eq!(kept_fraction(1e-30, 0.4, 0.02), 0.02);
        assert_eq!(kept_fraction(0.0, 0.4, 0.02), 0.02);
        assert_eq!(kept_fraction(f32::NAN, 0.4, 0.02), 0.02);
    }

    #[test]
    fn kept_count_edges() {
        assert_eq!(kept_count(0, 0.5), 0);
        assert_eq!(kept_count(10, 0.0), 1);
        assert_eq!(kept_count(10, 1.0), 10);
        assert_eq!(kept_count(10, 0.44), 4);
    }
}
