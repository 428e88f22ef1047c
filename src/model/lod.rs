//! Levels of detail: how much of the plant each screen size needs.
//!
//! Leaves follow stochastic pruning (Cook et al. 2007): with `b` the plant's screen size relative
//! to the size that needs full detail, the kept fraction is `λ = b^(log ½ / log h)` (h = the `b`
//! at which half are kept), the kept leaves are a prefix of the shuffled order, and they grow so
//! the total leaf area stays the same. Branches drop twigs thinner than the level's pixel and
//! coarsen their tolerance to a fraction of it. Level k is for the plant `H₀·h^k` pixels tall;
//! `H₀` is the full-detail size, or the size at the closest view when a view is given (then
//! nothing finer than that view shows is built).

use crate::model::preset::{GeometryOptions, LodOptions};

/// A viewing situation: how big the plant can get on screen.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ViewSpec {
    /// Closest camera distance to the plant (m).
    pub distance_m: f32,
    /// Screen (image) height (px).
    pub screen_height_px: f32,
    /// Vertical field of view (rad).
    pub fov_y_rad: f32,
}

impl ViewSpec {
    /// On-screen height (px) of an object `extent_m` tall seen from `distance_m`.
    pub fn height_px(&self, extent_m: f32) -> f32 {
        let visible_m = 2.0 * self.distance_m * (0.5 * self.fov_y_rad).tan();
        extent_m / visible_m * self.screen_height_px
    }
}

/// What one level of detail keeps.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LodLevel {
    /// Level index, 0 = finest.
    pub index: usize,
    /// On-screen plant size (px) this level is built for (the top of its range).
    pub plant_height_px: f32,
    /// True when nothing is pruned or coarsened (the preset's own tolerance, every twig and leaf).
    pub full_detail: bool,
    /// Kept leaf fraction λ (0–1].
    pub kept_fraction: f32,
    /// Tube tolerance (m).
    pub chord_tolerance_m: f32,
    /// Tubes thinner than this radius (m) are left out.
    pub cut_radius_m: f32,
    /// Lower bound of this level's range as a fraction of the screen height (MSFT_screencoverage);
    /// 0 for the last level (never culled).
    pub screen_coverage: f32,
}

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

/// The chain of levels for a plant `extent_m` across (its larger on-screen dimension).
pub fn lod_chain(extent_m: f32, geometry: &GeometryOptions, lod: &LodOptions, view: Option<ViewSpec>) -> Vec<LodLevel> {
    let levels = lod.levels.max(1) as usize;
    let h = lod.half_leaves_size_ratio;
    let top_px = match view {
        Some(v) => v.height_px(extent_m).min(lod.full_detail_height_px),
        None => lod.full_detail_height_px,
    };
    let screen_px = view.map_or(lod.reference_screen_height_px, |v| v.screen_height_px);
    let extent_m = extent_m.max(f32::MIN_POSITIVE);
    (0..levels)
        .map(|k| {
            let height_px = top_px * h.powi(k as i32);
            let full_detail = height_px >= lod.full_detail_height_px;
            let pixel_m = extent_m / height_px.max(f32::MIN_POSITIVE);
            let (tol, cut) = if full_detail {
                (geometry.chord_tolerance_m, geometry.min_radius_m)
            } else {
                (
                    geometry.chord_tolerance_m.max(lod.tolerance_px * pixel_m),
                    geometry.min_radius_m.max(0.5 * lod.twig_cut_px * pixel_m),
                )
            };
            let coverage = if k + 1 == levels {
                0.0
            } else {
                (height_px * h / screen_px).min(1.0)
            };
            LodLevel {
                index: k,
                plant_height_px: height_px,
                full_detail,
                kept_fraction: kept_fraction(height_px / lod.full_detail_height_px, h, lod.min_kept_fraction),
                chord_tolerance_m: tol,
                cut_radius_m: cut,
                screen_coverage: coverage,
            }
        })
        .collect()
}

/// Leaves a level keeps out of `total`: `round(λ·total)`, at least one when there are any.
pub fn kept_count(total: usize, kept_fraction: f32) -> usize {
    if total == 0 {
        return 0;
    }
    ((kept_fraction as f64 * total as f64).round() as usize).clamp(1, total)
}

#[cfg(test)]
mod tests {
    use super::*;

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
    fn chain_halves_leaves_and_coarsens() {
        let chain = lod_chain(10.0, &GeometryOptions::default(), &LodOptions::default(), None);
        assert_eq!(chain.len(), 4);
        assert!(chain[0].full_detail && chain[0].kept_fraction == 1.0);
        for w in chain.windows(2) {
            assert!((w[1].kept_fraction / w[0].kept_fraction - 0.5).abs() < 1e-4);
            assert!(w[1].chord_tolerance_m >= w[0].chord_tolerance_m);
            assert!(w[1].cut_radius_m >= w[0].cut_radius_m);
            assert!(w[1].screen_coverage < w[0].screen_coverage);
        }
        assert_eq!(chain[3].screen_coverage, 0.0);
    }

    #[test]
    fn a_far_view_starts_the_chain_coarse() {
        let lod = LodOptions::default();
        let view = ViewSpec {
            distance_m: 200.0,
            screen_height_px: 1080.0,
            fov_y_rad: 45f32.to_radians(),
        };
        let chain = lod_chain(10.0, &GeometryOptions::default(), &lod, Some(view));
        let px = view.height_px(10.0);
        assert!((px - 65.2).abs() < 0.1, "{px}");
        assert!(!chain[0].full_detail);
        assert!(chain[0].kept_fraction < 0.2);
        assert!(chain[0].cut_radius_m > 0.03);
        // A view closer than full detail needs builds full detail.
        let near = ViewSpec {
            distance_m: 1.0,
            ..view
        };
        assert!(lod_chain(10.0, &GeometryOptions::default(), &lod, Some(near))[0].full_detail);
    }

    #[test]
    fn kept_count_edges() {
        assert_eq!(kept_count(0, 0.5), 0);
        assert_eq!(kept_count(10, 0.0), 1);
        assert_eq!(kept_count(10, 1.0), 10);
        assert_eq!(kept_count(10, 0.44), 4);
    }
}
