//! Tests of the ray queries (`ray.rs`): hand values, every shape, erased dents, the step cap.

use super::*;
use crate::model::environment::brush::{BrushTarget, Stamp, Stroke, apply};
use crate::model::environment::test_support::{brush, hit, near, ray, unit_sphere};
use crate::model::environment::volume::{BrushStamp, Shape, StrokeMode};

#[test]
fn ray_new_normalises_and_rejects_bad_input() {
    let r = ray([1.0, 2.0, 3.0], [0.0, 3.0, 4.0]);
    assert!(near(r.dir, Vec3::new(0.0, 0.6, 0.8), 1e-6));
    assert!(near(r.at_m(5.0), Vec3::new(1.0, 5.0, 7.0), 1e-5));
    // Huge and tiny directions still normalise.
    let big = Ray::new(Vec3::ZERO, Vec3::splat(f32::MAX)).unwrap();
    assert!(near(big.dir, Vec3::splat(1.0 / 3f32.sqrt()), 1e-6));
    let tiny = Ray::new(Vec3::ZERO, Vec3::new(1e-44, 0.0, 0.0)).unwrap();
    assert_eq!(tiny.dir, Vec3::X);
    for (o, d) in [
        (Vec3::ZERO, Vec3::ZERO),
        (Vec3::ZERO, Vec3::new(f32::NAN, 0.0, 1.0)),
        (Vec3::ZERO, Vec3::new(f32::INFINITY, 0.0, 0.0)),
        (Vec3::new(f32::NAN, 0.0, 0.0), Vec3::X),
        (Vec3::new(0.0, f32::NEG_INFINITY, 0.0), Vec3::X),
    ] {
        assert!(Ray::new(o, d).is_none(), "{o} {d}");
    }
}

#[test]
fn ray_plane_hand_values() {
    // From (0,0,0) along (1,0,1)/√2 to the plane z = 10: (10, 0, 10).
    let r = ray([0.0; 3], [1.0, 0.0, 1.0]);
    let p = ray_plane(&r, Vec3::new(3.0, 7.0, 10.0), Vec3::new(0.0, 0.0, -2.0)).unwrap();
    assert!(near(p, Vec3::new(10.0, 0.0, 10.0), 1e-5), "{p}");
    // Tilted plane x + y = 2 (through (1,1,0), normal (1,1,0)), ray from (0,0,5) along +X: (2,0,5).
    let r = ray([0.0, 0.0, 5.0], [1.0, 0.0, 0.0]);
    let p = ray_plane(&r, Vec3::new(1.0, 1.0, 0.0), Vec3::new(1.0, 1.0, 0.0)).unwrap();
    assert!(near(p, Vec3::new(2.0, 0.0, 5.0), 1e-5), "{p}");
    // Parallel.
    assert!(ray_plane(&r, Vec3::ZERO, Vec3::Y).is_none());
    // Behind: the plane x = -1 is behind a ray going +X from x = 0.
    assert!(ray_plane(&r, Vec3::new(-1.0, 0.0, 0.0), Vec3::X).is_none());
    // Degenerate planes.
    assert!(ray_plane(&r, Vec3::new(2.0, 0.0, 0.0), Vec3::ZERO).is_none());
    assert!(ray_plane(&r, Vec3::new(f32::NAN, 0.0, 0.0), Vec3::X).is_none());
    assert!(ray_plane(&r, Vec3::new(2.0, 0.0, 0.0), Vec3::new(f32::INFINITY, 0.0, 0.0)).is_none());
}

#[test]
fn ray_ground_from_above() {
    // From (2,10,-3) along (1,-2,0)/√5: y reaches 0 after 5 steps of (1,-2,0): (7, 0, -3).
    let p = ray_ground(&ray([2.0, 10.0, -3.0], [1.0, -2.0, 0.0])).unwrap();
    assert!(near(p, Vec3::new(7.0, 0.0, -3.0), 1e-5), "{p}");
    let p = ray_ground(&ray([4.0, 3.0, 1.0], [0.0, -1.0, 0.0])).unwrap();
    assert!(near(p, Vec3::new(4.0, 0.0, 1.0), 1e-6), "{p}");
    // Looking up from above the ground, or level with it: no hit.
    assert!(ray_ground(&ray([0.0, 1.0, 0.0], [0.0, 1.0, 0.0])).is_none());
    assert!(ray_ground(&ray([0.0, 1.0, 0.0], [1.0, 0.0, 0.0])).is_none());
}

#[test]
fn traces_unit_sphere() {
    let v = unit_sphere();
    let h = ray_volume(&ray([0.0, 2.0, -5.0], [0.0, 0.0, 1.0]), &v, 100.0).unwrap();
    assert!(near(h.point_m, Vec3::new(0.0, 2.0, -1.0), 1e-3), "{h:?}");
    assert!(near(h.normal, Vec3::new(0.0, 0.0, -1.0), 1e-3), "{h:?}");
    // Unlimited distance works too; from above, the top (0,3,0) with normal +Y.
    let h = ray_volume(&ray([0.0, 9.0, 0.0], [0.0, -1.0, 0.0]), &v, f32::INFINITY).unwrap();
    assert!(near(h.point_m, Vec3::new(0.0, 3.0, 0.0), 1e-3), "{h:?}");
    assert!(near(h.normal, Vec3::Y, 1e-3), "{h:?}");
    // Oblique: from (3,2,-3) toward the centre, hit at distance 3√2 − 1 along the ray.
    let r = ray([3.0, 2.0, -3.0], [-1.0, 0.0, 1.0]);
    let h = ray_volume(&r, &v, 100.0).unwrap();
    let s = std::f32::consts::FRAC_1_SQRT_2;
    assert!(near(h.point_m, Vec3::new(s, 2.0, -s), 1e-3), "{h:?}");
    assert!(near(h.normal, Vec3::new(s, 0.0, -s), 1e-3), "{h:?}");
    // Too short a reach: the hit is 4 m away.
    assert!(ray_volume(&ray([0.0, 2.0, -5.0], [0.0, 0.0, 1.0]), &v, 3.9).is_none());
}

#[test]
fn traces_box_faces() {
    let v = GrowthVolume {
        shapes: vec![Shape::Box {
            centre_m: Vec3::new(0.0, 1.0, 0.0),
            half_extents_m: Vec3::ONE,
        }],
        ..Default::default()
    };
    let h = ray_volume(&ray([0.3, 1.2, -5.0], [0.0, 0.0, 1.0]), &v, 100.0).unwrap();
    assert!(near(h.point_m, Vec3::new(0.3, 1.2, -1.0), 1e-3), "{h:?}");
    assert!(near(h.normal, Vec3::new(0.0, 0.0, -1.0), 1e-3), "{h:?}");
    // From above, diagonally: from (3, 5, 0.5) along (-1,-1,0) meets the top y = 2 at x = 0.
    let h = ray_volume(&ray([3.0, 5.0, 0.5], [-1.0, -1.0, 0.0]), &v, 100.0).unwrap();
    assert!(near(h.point_m, Vec3::new(0.0, 2.0, 0.5), 1e-3), "{h:?}");
    assert!(near(h.normal, Vec3::Y, 1e-3), "{h:?}");
}

#[test]
fn traces_into_an_erased_dent() {
    let mut v = unit_sphere();
    let r = ray([0.0, 2.0, -5.0], [0.0, 0.0, 1.0]);
    let front = ray_volume(&r, &v, 100.0).unwrap();
    // Erase a ball of radius 0.5 centred on the surface where the ray hit it.
    let mut stroke = Stroke::new(brush(0.5, 0.5, StrokeMode::Erase, BrushTarget::Volume));
    let stamps = stroke.add(front);
    assert_eq!(stamps.len(), 1);
    apply(&mut v, &stamps);
    assert_eq!(v.strokes.len(), 1);
    // The ray now reaches the dent's bottom at z = -1 + 0.5, still facing the camera.
    let h = ray_volume(&r, &v, 100.0).unwrap();
    assert!(near(h.point_m, Vec3::new(0.0, 2.0, -0.5), 1e-3), "{h:?}");
    assert!(near(h.normal, Vec3::new(0.0, 0.0, -1.0), 1e-3), "{h:?}");
}

#[test]
fn misses_within_the_step_cap() {
    let v = unit_sphere();
    // Passes the sphere 0.06 m off its surface, inside its bounding box.
    let r = ray([-5.0, 2.75, 0.75], [1.0, 0.0, 0.0]);
    let (h, steps) = trace(&r, &v, f32::INFINITY);
    assert!(h.is_none());
    assert!(steps > 1 && steps < MAX_TRACE_STEPS, "{steps}");
    // Grazes it 1 mm off the surface.
    let y = 2.0 + 1.001 * std::f32::consts::FRAC_1_SQRT_2;
    let r = ray([-5.0, y, y - 2.0], [1.0, 0.0, 0.0]);
    let (h, steps) = trace(&r, &v, f32::INFINITY);
    assert!(h.is_none(), "{h:?}");
    assert!(steps < MAX_TRACE_STEPS, "{steps}");
    // Misses the bounding box: no distance evaluations at all.
    let (h, steps) = trace(&ray([0.0, 2.0, -5.0], [0.0, 1.0, 0.0]), &v, 100.0);
    assert!(h.is_none());
    assert_eq!(steps, 0);
    // Pointing away.
    assert!(ray_volume(&ray([0.0, 2.0, -5.0], [0.0, 0.0, -1.0]), &v, 100.0).is_none());
}

#[test]
fn inside_or_empty_gives_none() {
    let v = unit_sphere();
    assert!(ray_volume(&ray([0.0, 2.0, 0.0], [0.0, 0.0, 1.0]), &v, 100.0).is_none());
    assert!(ray_volume(&ray([0.0, 2.5, 0.2], [1.0, 0.0, 0.0]), &v, 100.0).is_none());
    let (h, steps) = trace(&ray([0.0, 2.0, -5.0], [0.0, 0.0, 1.0]), &GrowthVolume::default(), 100.0);
    assert!(h.is_none());
    assert_eq!(steps, 0);
    // Only erase strokes and obstacles: nothing can be inside.
    let mut only_erase = GrowthVolume::default();
    apply(
        &mut only_erase,
        &[Stamp::Ball(BrushStamp {
            centre_m: Vec3::ZERO,
            radius_m: 1.0,
            mode: StrokeMode::Erase,
        })],
    );
    assert!(ray_volume(&ray([0.0, 0.0, -5.0], [0.0, 0.0, 1.0]), &only_erase, 100.0).is_none());
}

#[test]
fn pick_camera_plane_faces_the_viewer() {
    let on = PaintOn::CameraPlane {
        point_m: Vec3::new(5.0, 5.0, 2.0),
        normal: Vec3::new(0.0, 0.0, 3.0),
    };
    let h = pick(&ray([0.0; 3], [0.0, 0.0, 1.0]), &on, None, 100.0).unwrap();
    assert!(near(h.point_m, Vec3::new(0.0, 0.0, 2.0), 1e-6), "{h:?}");
    assert_eq!(h.normal, Vec3::new(0.0, 0.0, -1.0));
    let h = pick(&ray([1.0, 0.0, 5.0], [0.0, 0.0, -1.0]), &on, None, 100.0).unwrap();
    assert!(near(h.point_m, Vec3::new(1.0, 0.0, 2.0), 1e-6), "{h:?}");
    assert_eq!(h.normal, Vec3::Z);
    // Reach is respected; the volume is ignored on a camera plane.
    assert!(pick(&ray([0.0; 3], [0.0, 0.0, 1.0]), &on, None, 1.5).is_none());
    let v = GrowthVolume::sphere(Vec3::new(0.0, 0.0, 1.0), 0.5);
    let h = pick(&ray([0.0, 0.0, -5.0], [0.0, 0.0, 1.0]), &on, Some(&v), 100.0).unwrap();
    assert!(near(h.point_m, Vec3::new(0.0, 0.0, 2.0), 1e-6), "{h:?}");
}

#[test]
fn pick_surface_takes_the_nearer_of_volume_and_ground() {
    let v = unit_sphere();
    // Straight down onto the sphere's top (2 m) before the ground (5 m).
    let h = pick(
        &ray([0.0, 5.0, 0.0], [0.0, -1.0, 0.0]),
        &PaintOn::Surface,
        Some(&v),
        100.0,
    )
    .unwrap();
    assert!(near(h.point_m, Vec3::new(0.0, 3.0, 0.0), 1e-3), "{h:?}");
    assert!(near(h.normal, Vec3::Y, 1e-3), "{h:?}");
    // Beside the sphere: the ground.
    let h = pick(
        &ray([3.0, 5.0, 0.0], [0.0, -1.0, 0.0]),
        &PaintOn::Surface,
        Some(&v),
        100.0,
    )
    .unwrap();
    assert_eq!(h, hit([3.0, 0.0, 0.0], [0.0, 1.0, 0.0]));
    // Level ray: no ground, the sphere.
    let h = pick(
        &ray([0.0, 2.0, -5.0], [0.0, 0.0, 1.0]),
        &PaintOn::Surface,
        Some(&v),
        100.0,
    )
    .unwrap();
    assert!(near(h.point_m, Vec3::new(0.0, 2.0, -1.0), 1e-3), "{h:?}");
    // A volume below the ground: the ground is nearer.
    let buried = GrowthVolume::sphere(Vec3::new(0.0, -5.0, 0.0), 1.0);
    let h = pick(
        &ray([0.0, 5.0, 0.0], [0.0, -1.0, 0.0]),
        &PaintOn::Surface,
        Some(&buried),
        100.0,
    )
    .unwrap();
    assert_eq!(h, hit([0.0, 0.0, 0.0], [0.0, 1.0, 0.0]));
    // No volume: the ground; out of reach: nothing.
    let h = pick(&ray([1.0, 2.0, 0.0], [0.0, -1.0, 0.0]), &PaintOn::Surface, None, 100.0).unwrap();
    assert_eq!(h, hit([1.0, 0.0, 0.0], [0.0, 1.0, 0.0]));
    assert!(pick(&ray([1.0, 2.0, 0.0], [0.0, -1.0, 0.0]), &PaintOn::Surface, None, 1.0).is_none());
}
