//! The sun's shadow map: one orthographic depth map fitted to the plant's bounding sphere
//! (better than cascades for a single plant), its projection snapped to whole texels.

use glam::{Mat4, Vec3, Vec4};

/// Depth format of the shadow map.
pub const SHADOW_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// The light's projection for a sphere of casters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LightFit {
    /// Shadow clip from world.
    pub clip_from_world: Mat4,
    /// Side of one texel in world units (m).
    pub texel_m: f32,
}

/// Fits an orthographic sun view around the sphere (`centre_m`, `radius_m`) for a square map
/// of `size_px` texels; `sun_dir` points toward the sun.
pub fn fit_light(sun_dir: Vec3, centre_m: Vec3, radius_m: f32, size_px: u32) -> LightFit {
    let dir = sun_dir.try_normalize().unwrap_or(Vec3::Y);
    let radius = radius_m.max(1e-3);
    let up = if dir.y.abs() > 0.99 { Vec3::NEG_Z } else { Vec3::Y };
    // Eye on the sun's side, outside the sphere; the map spans the sphere's diameter in x, y.
    let eye = centre_m + dir * (2.0 * radius);
    let view = glam::camera::rh::view::look_at_mat4(eye, centre_m, up);
    let texel_m = 2.0 * radius / size_px.max(1) as f32;
    // Snap the centre to whole texels so a plant that moves a little does not shimmer.
    let c = view * centre_m.extend(1.0);
    let snap = |v: f32| (v / texel_m).round() * texel_m;
    let (cx, cy) = (snap(c.x), snap(c.y));
    let proj = glam::camera::rh::proj::directx::orthographic(
        cx - radius,
        cx + radius,
        cy - radius,
        cy + radius,
        radius,
        3.0 * radius,
    );
    LightFit {
        clip_from_world: proj * view,
        texel_m,
    }
}

/// Shadow-map coordinates (u, v, depth) of a world point, as the shaders compute them.
pub fn shadow_coords(fit: &LightFit, world_m: Vec3) -> Vec3 {
    let c: Vec4 = fit.clip_from_world * world_m.extend(1.0);
    let ndc = c.truncate() / c.w;
    Vec3::new(0.5 * ndc.x + 0.5, 0.5 - 0.5 * ndc.y, ndc.z)
}

#[cfg(test)]
mod tests {
    use super::*;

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
