//! The level-of-detail chain of an export: level k is for the plant `H₀·h^k` pixels tall, with
//! `H₀` the full-detail size (or the size at the closest view, when a view is given, so nothing
//! finer than that view shows is built). Leaves are pruned to λ per level (see
//! [`super::pruning`]); branches drop twigs thinner than the level's pixel and coarsen their
//! tolerance to a fraction of it.

use super::ViewSpec;
use super::pruning::kept_fraction;
use crate::model::preset::{GeometryOptions, LodOptions};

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

#[cfg(test)]
mod tests {
    use super::*;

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
}
