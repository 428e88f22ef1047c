//! A scene's camera and the view each plant is exported for: the plant's own [`ViewSpec`] at its
//! distance from the eye (to the centre of its bounds), as `sylva grow --view-distance D
//! --screen-height-px H` would export that plant alone. Plants behind the camera or outside its
//! frustum are not culled: each keeps the detail its distance needs (a camera that turns sees
//! them).

use glam::Vec3;

pub use super::file::SceneCamera;
use crate::model::growth::stand::Placement;
use crate::model::lod::ViewSpec;
use crate::model::skeleton::Skeleton;

/// Nearest distance a plant's view is taken at (m): a camera inside a crown sees it whole.
pub const MIN_VIEW_DISTANCE_M: f32 = 0.01;

/// A plant's view from a scene camera.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlantView {
    /// The view it is meshed for.
    pub view: ViewSpec,
    /// Distance from the eye to the centre of its bounds (m).
    pub distance_m: f32,
    /// Its on-screen height (px) at that distance: its extent (the larger of height and crown
    /// width, as the level chain measures it) over the visible height there.
    pub height_px: f32,
}

/// The centre of `skeleton`'s bounds (every internode's base and tip), in scene space.
pub fn plant_centre_m(skeleton: &Skeleton, placement: &Placement) -> Vec3 {
    let mut lo = Vec3::splat(f32::INFINITY);
    let mut hi = Vec3::splat(f32::NEG_INFINITY);
    for n in &skeleton.internodes {
        let (a, b) = (n.base_plant_m, n.tip_plant_m());
        lo = lo.min(a).min(b);
        hi = hi.max(a).max(b);
    }
    let centre = if lo.x.is_finite() { 0.5 * (lo + hi) } else { Vec3::ZERO };
    placement.point(centre)
}

impl SceneCamera {
    /// The view of a plant whose bounds are centred at `centre_m` (scene space), `extent_m`
    /// its size.
    pub fn view_of(&self, centre_m: Vec3, extent_m: f32) -> PlantView {
        let distance_m = Vec3::from(self.position_m).distance(centre_m);
        let view = ViewSpec {
            distance_m: distance_m.max(MIN_VIEW_DISTANCE_M),
            screen_height_px: self.screen_height_px,
            fov_y_rad: self.fov_deg.to_radians(),
        };
        PlantView {
            view,
            distance_m,
            height_px: view.height_px(extent_m),
        }
    }

    /// The view of `skeleton` placed at `placement`.
    pub fn view_of_plant(&self, skeleton: &Skeleton, placement: &Placement) -> PlantView {
        self.view_of(plant_centre_m(skeleton, placement), skeleton.stats().extent_m())
    }
}
