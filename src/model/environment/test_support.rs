//! Fixtures shared by the painting tests (`ray_tests.rs`, `brush_tests.rs`).

use glam::Vec3;

use super::brush::{Brush, BrushTarget};
use super::ray::{Ray, SurfaceHit};
use super::volume::{GrowthVolume, StrokeMode};

pub(crate) fn ray(o: [f32; 3], d: [f32; 3]) -> Ray {
    Ray::new(Vec3::from(o), Vec3::from(d)).expect("valid ray")
}

pub(crate) fn near(a: Vec3, b: Vec3, tol: f32) -> bool {
    (a - b).abs().max_element() <= tol
}

pub(crate) fn brush(radius_m: f32, strength: f32, mode: StrokeMode, target: BrushTarget) -> Brush {
    Brush {
        radius_m,
        strength,
        mode,
        target,
    }
}

pub(crate) fn hit(p: [f32; 3], n: [f32; 3]) -> SurfaceHit {
    SurfaceHit {
        point_m: Vec3::from(p),
        normal: Vec3::from(n),
    }
}

/// Unit sphere at (0, 2, 0).
pub(crate) fn unit_sphere() -> GrowthVolume {
    GrowthVolume::sphere(Vec3::new(0.0, 2.0, 0.0), 1.0)
}
