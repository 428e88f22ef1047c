//! An orbit camera around a target point.

use glam::{Mat4, Vec3};

/// A perspective camera on a sphere around `target_m`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OrbitCamera {
    /// Point looked at (world, m).
    pub target_m: Vec3,
    /// Distance from the target (m).
    pub distance_m: f32,
    /// Direction from the target to the camera, clockwise from north (−Z) seen from above (rad).
    pub azimuth_rad: f32,
    /// Height of the camera above the target's horizon (rad; positive looks down).
    pub elevation_rad: f32,
    /// Vertical field of view (rad).
    pub fov_y_rad: f32,
}

impl OrbitCamera {
    /// A camera that frames a sphere (`centre_m`, `radius_m`) from the given angles.
    pub fn framing(centre_m: Vec3, radius_m: f32, azimuth_rad: f32, elevation_rad: f32, fov_y_rad: f32) -> Self {
        let distance_m = 1.08 * radius_m.max(1e-3) / (0.5 * fov_y_rad).sin();
        Self {
            target_m: centre_m,
            distance_m,
            azimuth_rad,
            elevation_rad,
            fov_y_rad,
        }
    }

    /// A camera that frames a box (`lo_m`–`hi_m`) in an image of `aspect` (width / height):
    /// its height and its wider horizontal side fill about 90% of the view.
    pub fn framing_box(
        lo_m: Vec3,
        hi_m: Vec3,
        azimuth_rad: f32,
        elevation_rad: f32,
        fov_y_rad: f32,
        aspect: f32,
    ) -> Self {
        let half = ((hi_m - lo_m) * 0.5).max(Vec3::splat(1e-3));
        let half_width = half.x.max(half.z);
        let tan = (0.5 * fov_y_rad).tan().max(1e-6);
        let fit = (half.y / tan).max(half_width / (tan * aspect.max(1e-6)));
        Self {
            target_m: (lo_m + hi_m) * 0.5,
            distance_m: 1.1 * fit + half_width,
            azimuth_rad,
            elevation_rad,
            fov_y_rad,
        }
    }

    /// Keeps the eye above the ground plane `y = ground_y_m` (the ground is opaque: seen from
    /// below it hides the plant): the target is lifted onto the ground if it is below, and the
    /// elevation raised just enough that the eye is at least `clearance_m` above the ground (at
    /// most half the distance, so a close camera can still look along the ground). The elevation
    /// is never lowered; non-finite values are left to the caller.
    pub fn keep_above_ground(&mut self, ground_y_m: f32, clearance_m: f32) {
        if self.target_m.y < ground_y_m {
            self.target_m.y = ground_y_m;
        }
        let distance = self.distance_m.max(1e-6);
        let floor = ground_y_m + clearance_m.clamp(0.0, 0.5 * distance);
        let lowest = ((floor - self.target_m.y) / distance).clamp(-1.0, 1.0).asin();
        if self.elevation_rad < lowest {
            self.elevation_rad = lowest;
        }
    }

    /// Camera position (world, m).
    pub fn eye_m(&self) -> Vec3 {
        let (sin_e, cos_e) = self.elevation_rad.sin_cos();
        let dir = Vec3::new(cos_e * self.azimuth_rad.sin(), sin_e, -cos_e * self.azimuth_rad.cos());
        self.target_m + self.distance_m * dir
    }

    /// View matrix (view from world). The up vector is the orbit's own (perpendicular to the view
    /// at every elevation), so the image turns smoothly over the top instead of flipping.
    pub fn view_from_world(&self) -> Mat4 {
        let (sin_e, cos_e) = self.elevation_rad.sin_cos();
        let (sin_a, cos_a) = self.azimuth_rad.sin_cos();
        let up = Vec3::new(-sin_e * sin_a, cos_e, sin_e * cos_a);
        glam::camera::rh::view::look_at_mat4(self.eye_m(), self.target_m, up)
    }

    /// Clip from world for an image of `aspect` (width / height). The near plane sits halfway
    /// to the plant's bounding sphere (`plant_radius_m` around the target), at least 1% of the
    /// distance away for depth precision; the far plane reaches `scene_reach_m` beyond the target.
    pub fn clip_from_world(&self, aspect: f32, plant_radius_m: f32, scene_reach_m: f32) -> Mat4 {
        let near = (0.5 * (self.distance_m - plant_radius_m))
            .max(0.01 * self.distance_m)
            .max(1e-3);
        let far = self.distance_m + scene_reach_m.max(plant_radius_m);
        glam::camera::rh::proj::directx::perspective(self.fov_y_rad, aspect.max(1e-6), near, far)
            * self.view_from_world()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_eye_stays_above_the_ground() {
        for (target_y, distance, elevation_deg) in [
            (3.0, 10.0, -80.0),
            (3.0, 10.0, -10.0),
            (0.0, 10.0, -45.0),
            (-2.0, 5.0, 0.0),
            (0.0, 0.05, -89.0),
            (40.0, 1e4, -60.0),
        ] {
            let mut cam = OrbitCamera {
                target_m: Vec3::new(0.0, target_y, 0.0),
                distance_m: distance,
                azimuth_rad: 1.0,
                elevation_rad: f32::to_radians(elevation_deg),
                fov_y_rad: 0.7,
            };
            cam.keep_above_ground(0.0, 0.1);
            let eye = cam.eye_m();
            assert!(cam.target_m.y >= 0.0, "{target_y} {distance} {elevation_deg}");
            let want = 0.1f32.min(0.5 * distance);
            assert!(
                eye.y >= want - 1e-6 * distance - 1e-5,
                "eye {eye} for {target_y} {distance} {elevation_deg}"
            );
        }
        // A camera already above keeps its angle.
        let mut cam = OrbitCamera {
            target_m: Vec3::new(0.0, 3.0, 0.0),
            distance_m: 10.0,
            azimuth_rad: 0.0,
            elevation_rad: 0.3,
            fov_y_rad: 0.7,
        };
        let before = cam;
        cam.keep_above_ground(0.0, 0.1);
        assert_eq!(cam, before);
    }

    #[test]
    fn the_image_turns_smoothly_over_the_top() {
        // Up to the pole the view's up row changes little per step: no flip near ±89°.
        for azimuth_deg in [0f32, 90.0, 200.0] {
            let mut last: Option<glam::Vec4> = None;
            for step in 0..=60 {
                let elevation = 1.45 + step as f32 * 0.002;
                let cam = OrbitCamera {
                    target_m: Vec3::new(0.0, 3.0, 0.0),
                    distance_m: 10.0,
                    azimuth_rad: azimuth_deg.to_radians(),
                    elevation_rad: elevation,
                    fov_y_rad: 0.7,
                };
                let up = cam.view_from_world().row(1);
                assert!(up.is_finite());
                if let Some(prev) = last {
                    assert!(
                        (up - prev).length() < 0.05,
                        "az {azimuth_deg}°, elevation {elevation}: {prev} → {up}"
                    );
                }
                last = Some(up);
            }
        }
    }
}
