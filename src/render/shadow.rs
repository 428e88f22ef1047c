//! The sun's shadow map: one orthographic depth map fitted to the plant's bounding sphere
//! (better than cascades for a single plant), its projection snapped to whole texels.

use glam::{Mat4, Vec3};

/// Depth format of the shadow map.
pub(crate) const SHADOW_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// The light's projection for a sphere of casters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LightFit {
    /// Shadow clip from world.
    pub clip_from_world: Mat4,
    /// Side of one texel in world units (m).
    pub texel_m: f32,
}

/// What the shadow map's texels depend on. Orbiting moves only the camera, so while a frame's key
/// equals the one last drawn the map already holds its shadows and the shadow pass (every caster
/// rasterised into a 2048² map) is skipped.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct ShadowKey {
    /// The plant's buffers ([`super::PlantDrawData`]'s upload id).
    pub draw_id: u64,
    /// The sun's projection (sun direction and the plant's bounds).
    pub light_clip_from_world: Mat4,
    /// Bark level drawn.
    pub bark_level: usize,
    /// Leaf cards drawn.
    pub leaves_drawn: u32,
    /// Kept leaf fraction λ and the area factor: they scale each card.
    pub kept_fraction: f32,
    /// Factor on the kept cards' area.
    pub leaf_area_factor: f32,
    /// The impostor is drawn instead of bark and leaves.
    pub impostor: bool,
    /// The wind's uniform: moving casters need the map drawn again.
    pub wind: [[f32; 4]; 2],
}

/// Radii are rounded up to steps of 2^(1/4) (about 19 %): the texel size then stays the same while
/// a plant grows a little, and a fixed texel grid is what keeps shadow edges from crawling.
const RADIUS_STEPS_PER_OCTAVE: f32 = 4.0;

/// Fits an orthographic sun view around the sphere (`centre_m`, `radius_m`) for a square map
/// of `size_px` texels; `sun_dir` points toward the sun. The view is anchored at the world origin
/// and the map's window is moved in whole texels, so a caster that stays put lands on the same
/// texels however the plant's bounds change within a radius step.
pub(crate) fn fit_light(sun_dir: Vec3, centre_m: Vec3, radius_m: f32, size_px: u32) -> LightFit {
    let dir = sun_dir.try_normalize().unwrap_or(Vec3::Y);
    // Two texels of margin: snapping moves the window by up to half a texel.
    let padded = radius_m.max(1e-3) * (1.0 + 2.0 / size_px.max(1) as f32);
    let radius = 2f32.powf((padded.log2() * RADIUS_STEPS_PER_OCTAVE).ceil() / RADIUS_STEPS_PER_OCTAVE);
    let up = if dir.y.abs() > 0.99 { Vec3::NEG_Z } else { Vec3::Y };
    let view = glam::camera::rh::view::look_to_mat4(Vec3::ZERO, -dir, up);
    let texel_m = 2.0 * radius / size_px.max(1) as f32;
    let c = view * centre_m.extend(1.0);
    let snap = |v: f32| (v / texel_m).round() * texel_m;
    let (cx, cy) = (snap(c.x), snap(c.y));
    // View space looks down −z: the sphere spans distances −c.z ± radius from the anchor.
    let proj = glam::camera::rh::proj::directx::orthographic(
        cx - radius,
        cx + radius,
        cy - radius,
        cy + radius,
        -c.z - radius,
        -c.z + radius,
    );
    LightFit {
        clip_from_world: proj * view,
        texel_m,
    }
}

#[cfg(test)]
/// Shadow-map coordinates (u, v, depth) of a world point, as the shaders compute them.
pub(crate) fn shadow_coords(fit: &LightFit, world_m: Vec3) -> Vec3 {
    let c: glam::Vec4 = fit.clip_from_world * world_m.extend(1.0);
    let ndc = c.truncate() / c.w;
    Vec3::new(0.5 * ndc.x + 0.5, 0.5 - 0.5 * ndc.y, ndc.z)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sub_texel_move_of_the_bounds_keeps_casters_on_their_texels() {
        let sun = Vec3::new(0.4, 0.8, -0.3);
        let size = 2048;
        let point = Vec3::new(1.3, 4.7, -0.9);
        let base = fit_light(sun, Vec3::new(0.2, 5.0, 0.1), 6.0, size);
        let texel = |fit: &LightFit| {
            let p = shadow_coords(fit, point);
            glam::Vec2::new(p.x, p.y) * size as f32
        };
        for (dc, dr) in [
            (Vec3::new(0.001, 0.0, 0.0), 0.0),
            (Vec3::new(0.0, 0.004, 0.002), 0.01),
            (Vec3::splat(-0.003), -0.02),
        ] {
            let moved = fit_light(sun, Vec3::new(0.2, 5.0, 0.1) + dc, 6.0 + dr, size);
            assert_eq!(moved.texel_m, base.texel_m);
            let shift = texel(&moved) - texel(&base);
            assert!(
                (shift - shift.round()).abs().max_element() < 1e-2,
                "{dc} {dr}: shifted {shift} texels"
            );
        }
    }

    #[test]
    fn the_sphere_fits_inside_the_map() {
        for sun in [
            Vec3::Y,
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::new(-0.3, 0.1, 0.9),
            Vec3::new(0.0, -1.0, 0.0),
        ] {
            let centre = Vec3::new(0.5, 6.0, -1.0);
            let fit = fit_light(sun, centre, 5.0, 2048);
            for d in [Vec3::X, Vec3::Y, Vec3::Z, -Vec3::X, -Vec3::Y, -Vec3::Z] {
                let p = shadow_coords(&fit, centre + 4.99 * d);
                assert!(p.x > 0.0 && p.x < 1.0 && p.y > 0.0 && p.y < 1.0, "{sun} {d}: {p}");
                assert!(p.z >= 0.0 && p.z <= 1.0, "{sun} {d}: {p}");
            }
            // Nearer the sun is shallower.
            let near = shadow_coords(&fit, centre + sun.normalize() * 2.0).z;
            let far = shadow_coords(&fit, centre - sun.normalize() * 2.0).z;
            assert!(near < far);
        }
    }
}
