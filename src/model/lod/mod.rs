//! Levels of detail: how much of the plant each screen size needs, all of it here, for the
//! export's chain and the renderer's continuous pruning alike.
//!
//! Leaves follow stochastic pruning (Cook et al. 2007; docs/algorithms.md §3): with `b` the
//! plant's screen size relative to the size that needs full detail, the kept fraction is
//! `λ = b^(log ½ / log h)` (h = the `b` at which half are kept), the kept leaves are a prefix of
//! the shuffled order, and they grow so the total leaf area stays the same.
//!
//! - [`chain`]: the export's levels (what each level keeps, its coverage hint);
//! - [`pruning`]: λ, the kept prefix and its area factor, the shrink window around the cut, the
//!   level a view draws, contrast correction;
//! - [`twigs`]: the tubes a level keeps thickened to carry the bark area of the twigs it leaves
//!   out.

pub mod chain;
pub mod pruning;
pub mod twigs;

pub use chain::{LodLevel, lod_chain};
pub use pruning::{ViewLod, kept_count, kept_fraction, view_lod};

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
