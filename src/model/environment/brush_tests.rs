//! Tests of the brush (`brush.rs`): clamping, offsets, stamp spacing along drags, wild jumps,
//! obstacles, and bad numbers anywhere in rays, picks and strokes.

use super::*;
use crate::model::environment::ray::{MAX_TRACE_STEPS, PaintOn, Ray, pick, ray_ground, ray_plane, ray_volume, trace};
use crate::model::environment::test_support::{brush, hit, near, ray, unit_sphere};

fn centre(s: &Stamp) -> Vec3 {
    match *s {
        Stamp::Ball(BrushStamp { centre_m, .. })
        | Stamp::Obstacle(Shape::Sphere { centre_m, .. })
        | Stamp::EraseObstacles { centre_m, .. } => centre_m,
        Stamp::Obstacle(_) => panic!("brush made a non-sphere obstacle"),
    }
}

#[test]
fn bad_numbers_never_panic() {
    let v = unit_sphere();
    let nan = f32::NAN;
    let inf = f32::INFINITY;
    let bad_rays = [
        Ray {
            origin_m: Vec3::new(nan, 0.0, 0.0),
            dir: Vec3::Z,
        },
        Ray {
            origin_m: Vec3::ZERO,
            dir: Vec3::new(0.0, nan, 0.0),
        },
        Ray {
            origin_m: Vec3::splat(inf),
            dir: Vec3::Z,
        },
        Ray {
            origin_m: Vec3::ZERO,
            dir: Vec3::ZERO,
        },
        Ray {
            origin_m: Vec3::ZERO,
            dir: Vec3::new(-inf, 0.0, 0.0),
        },
    ];
    let planes = [
        PaintOn::CameraPlane {
            point_m: Vec3::Z,
            normal: Vec3::Z,
        },
        PaintOn::Surface,
    ];
    for r in &bad_rays {
        assert!(ray_plane(r, Vec3::Z, Vec3::Z).is_none(), "{r:?}");
        assert!(ray_ground(r).is_none(), "{r:?}");
        assert!(ray_volume(r, &v, 100.0).is_none(), "{r:?}");
        for on in &planes {
            assert!(pick(r, on, Some(&v), 100.0).is_none(), "{r:?}");
        }
    }
    let good = ray([0.0, 2.0, -5.0], [0.0, 0.0, 1.0]);
    for max in [nan, 0.0, -1.0, -inf] {
        assert!(ray_volume(&good, &v, max).is_none());
        assert!(pick(&good, &PaintOn::Surface, Some(&v), max).is_none());
    }
    let degenerate_planes = [
        PaintOn::CameraPlane {
            point_m: Vec3::Z,
            normal: Vec3::ZERO,
        },
        PaintOn::CameraPlane {
            point_m: Vec3::new(0.0, 0.0, nan),
            normal: Vec3::Z,
        },
        PaintOn::CameraPlane {
            point_m: Vec3::Z,
            normal: Vec3::new(inf, 0.0, 1.0),
        },
    ];
    for on in &degenerate_planes {
        assert!(pick(&good, on, None, 100.0).is_none(), "{on:?}");
    }
    // Odd volumes and far-away rays: any answer, but an answer.
    let odd = [
        GrowthVolume::sphere(Vec3::new(nan, 0.0, 0.0), 1.0),
        GrowthVolume::sphere(Vec3::ZERO, nan),
        GrowthVolume::sphere(Vec3::ZERO, inf),
        GrowthVolume::sphere(Vec3::ZERO, 0.0),
        GrowthVolume::sphere(Vec3::ZERO, -1.0),
        GrowthVolume::sphere(Vec3::splat(3e38), 3e38),
        GrowthVolume {
            shapes: vec![Shape::Box {
                centre_m: Vec3::ZERO,
                half_extents_m: Vec3::new(inf, 1.0, inf),
            }],
            ..Default::default()
        },
    ];
    let far_rays = [
        good,
        ray([1e30, 2.0, -1e30], [-1.0, 0.0, 1.0]),
        ray([3e38, -3e38, 3e38], [-1.0, 1.0, -1.0]),
        ray([0.0, 1e-40, 0.0], [1e-30, -1.0, 0.0]),
    ];
    for vol in odd.iter().chain([&v]) {
        for r in &far_rays {
            for max in [1.0, 1e30, inf] {
                let (_, steps) = trace(r, vol, max);
                assert!(steps <= MAX_TRACE_STEPS);
                if let Some(h) = pick(r, &PaintOn::Surface, Some(vol), max) {
                    assert!(h.point_m.is_finite() && h.normal.is_finite(), "{vol:?} {r:?} {h:?}");
                }
            }
        }
    }
    // A far ray at an ordinary scene still finds it (its hit is 1e6 m away).
    let h = ray_volume(&ray([0.0, 2.0, -1e6], [0.0, 0.0, 1.0]), &v, inf).unwrap();
    assert!(near(h.point_m, Vec3::new(0.0, 2.0, -1.0), 1e-3), "{h:?}");
    // Strokes ignore bad hits; apply skips bad stamps.
    let mut stroke = Stroke::new(brush(nan, nan, StrokeMode::Add, BrushTarget::Volume));
    for p in [nan, inf, -inf] {
        assert!(stroke.add(hit([p, 0.0, 0.0], [0.0, 1.0, 0.0])).is_empty());
        assert!(stroke.add(hit([0.0, 0.0, 0.0], [0.0, p, 0.0])).is_empty());
    }
    let mut vol = GrowthVolume::default();
    apply(
        &mut vol,
        &[
            Stamp::Ball(BrushStamp {
                centre_m: Vec3::splat(nan),
                radius_m: 1.0,
                mode: StrokeMode::Add,
            }),
            Stamp::Ball(BrushStamp {
                centre_m: Vec3::ZERO,
                radius_m: -1.0,
                mode: StrokeMode::Add,
            }),
            Stamp::Obstacle(Shape::Sphere {
                centre_m: Vec3::ZERO,
                radius_m: inf,
            }),
            Stamp::EraseObstacles {
                centre_m: Vec3::ZERO,
                radius_m: nan,
            },
        ],
    );
    assert_eq!(vol, GrowthVolume::default());
}

#[test]
fn brush_clamps_radius_and_strength() {
    let nan = f32::NAN;
    let cases = [
        (0.0, 0.5, MIN_RADIUS_M, 0.5),
        (-3.0, -1.0, MIN_RADIUS_M, 0.0),
        (nan, nan, MIN_RADIUS_M, 0.5),
        (1e9, 7.0, MAX_RADIUS_M, 1.0),
        (f32::INFINITY, f32::INFINITY, MAX_RADIUS_M, 1.0),
        (f32::NEG_INFINITY, f32::NEG_INFINITY, MIN_RADIUS_M, 0.0),
        (0.25, 0.75, 0.25, 0.75),
    ];
    for (r, s, want_r, want_s) in cases {
        let b = brush(r, s, StrokeMode::Add, BrushTarget::Volume).clamped();
        assert_eq!((b.radius_m, b.strength), (want_r, want_s), "{r} {s}");
    }
}

#[test]
fn strength_offsets_the_ball_along_the_normal() {
    // Surface point (0,1,0), normal +Y, radius 0.2.
    let h = hit([0.0, 1.0, 0.0], [0.0, 2.0, 0.0]);
    let cases = [
        (StrokeMode::Add, 0.0, 0.8),
        (StrokeMode::Add, 0.5, 1.0),
        (StrokeMode::Add, 1.0, 1.2),
        (StrokeMode::Erase, 0.0, 1.2),
        (StrokeMode::Erase, 0.5, 1.0),
        (StrokeMode::Erase, 1.0, 0.8),
    ];
    for (mode, s, want_y) in cases {
        let b = brush(0.2, s, mode, BrushTarget::Volume);
        let stamps = Stroke::new(b).add(h);
        assert_eq!(stamps.len(), 1);
        let Stamp::Ball(ball) = &stamps[0] else {
            panic!("{stamps:?}")
        };
        assert_eq!(ball.mode, mode);
        assert_eq!(ball.radius_m, 0.2);
        assert!(
            near(ball.centre_m, Vec3::new(0.0, want_y, 0.0), 1e-6),
            "{mode:?} {s}: {ball:?}"
        );
        // The same through Brush::stamp, and no offset on a camera plane.
        assert_eq!(b.stamp(&h, true).as_ref(), Some(&stamps[0]));
        let plane = PaintOn::CameraPlane {
            point_m: Vec3::ZERO,
            normal: Vec3::Y,
        };
        let flat = Stroke::painting_on(b, &plane).add(h);
        assert_eq!(centre(&flat[0]), Vec3::new(0.0, 1.0, 0.0));
        assert_eq!(Stroke::painting_on(b, &PaintOn::Surface).add(h), stamps);
    }
    // A zero normal means no offset.
    let stamps = Stroke::new(brush(0.2, 1.0, StrokeMode::Add, BrushTarget::Volume)).add(hit([0.0; 3], [0.0; 3]));
    assert_eq!(centre(&stamps[0]), Vec3::ZERO);
}

/// Stamp centres of a straight drag along +X with radius 0.4 (spacing 0.2), no offset.
fn straight_drag(points: &[f32]) -> Vec<Vec3> {
    let mut stroke = Stroke::new(brush(0.4, 0.5, StrokeMode::Add, BrushTarget::Volume));
    assert_eq!(stroke.spacing_m(), 0.2);
    points
        .iter()
        .flat_map(|&x| stroke.add(hit([x, 1.0, -2.0], [0.0, 1.0, 0.0])))
        .map(|s| centre(&s))
        .collect()
}

#[test]
fn stamps_are_evenly_spaced_along_a_drag() {
    let length_m = 2.3;
    let c = straight_drag(&[0.5, 0.5 + length_m]);
    // floor(2.3 / 0.2) + 1 = 12.
    assert_eq!(c.len(), 12);
    for (k, p) in c.iter().enumerate() {
        assert!(near(*p, Vec3::new(0.5 + 0.2 * k as f32, 1.0, -2.0), 1e-4), "{k}: {p}");
    }
    for w in c.windows(2) {
        assert!(((w[1] - w[0]).length() - 0.2).abs() < 1e-4);
    }
    // Exact multiples include the end stamp: 1.0 / 0.2 + 1 = 6.
    assert_eq!(straight_drag(&[0.0, 1.0]).len(), 6);
    // Standing still adds nothing after the first stamp.
    assert_eq!(straight_drag(&[0.0, 0.0, 0.0]).len(), 1);
}

#[test]
fn many_small_moves_match_one_move() {
    let one = straight_drag(&[0.5, 2.8]);
    let steps = 1000;
    let many: Vec<f32> = (0..=steps).map(|i| 0.5 + 2.3 * i as f32 / steps as f32).collect();
    let many = straight_drag(&many);
    assert_eq!(one.len(), many.len());
    for (a, b) in one.iter().zip(&many) {
        assert!(near(*a, *b, 1e-4), "{a} {b}");
    }
    // Uneven moves, some shorter and some longer than the spacing.
    let uneven = straight_drag(&[0.5, 0.51, 0.9, 0.95, 1.6, 1.61, 1.62, 2.8]);
    assert_eq!(one.len(), uneven.len());
    for (a, b) in one.iter().zip(&uneven) {
        assert!(near(*a, *b, 1e-4), "{a} {b}");
    }
}

#[test]
fn stroke_interpolates_around_corners_and_normals() {
    // An L: (0,0,0) → (0.3,0,0) → (0.3,0,0.3), spacing 0.2: stamps at arc length 0, 0.2, 0.4, 0.6.
    let mut stroke = Stroke::painting_on(
        brush(0.4, 1.0, StrokeMode::Add, BrushTarget::Volume),
        &PaintOn::CameraPlane {
            point_m: Vec3::ZERO,
            normal: Vec3::Y,
        },
    );
    let mut c = Vec::new();
    for p in [[0.0, 0.0, 0.0], [0.3, 0.0, 0.0], [0.3, 0.0, 0.3]] {
        c.extend(stroke.add(hit(p, [0.0, 1.0, 0.0])).iter().map(centre));
    }
    let want = [[0.0, 0.0, 0.0], [0.2, 0.0, 0.0], [0.3, 0.0, 0.1], [0.3, 0.0, 0.3]];
    assert_eq!(c.len(), want.len());
    for (a, b) in c.iter().zip(want) {
        assert!(near(*a, Vec3::from(b), 1e-5), "{a} {b:?}");
    }
    // Normals interpolate: halfway between +X and +Y hits, a strength-1 Add stamp (radius 0.4)
    // moves 0.4 along (1,1,0)/√2.
    let mut stroke = Stroke::new(brush(0.4, 1.0, StrokeMode::Add, BrushTarget::Volume));
    stroke.add(hit([0.0; 3], [1.0, 0.0, 0.0]));
    let s = stroke.add(hit([0.0, 0.0, 0.4], [0.0, 1.0, 0.0]));
    let k = 0.4 * std::f32::consts::FRAC_1_SQRT_2;
    assert!(near(centre(&s[0]), Vec3::new(k, k, 0.2), 1e-5), "{s:?}");
}

#[test]
fn wild_jump_is_capped() {
    let mut stroke = Stroke::new(brush(0.1, 0.5, StrokeMode::Add, BrushTarget::Volume));
    assert_eq!(stroke.add(hit([0.0; 3], [0.0, 1.0, 0.0])).len(), 1);
    let s = stroke.add(hit([1e6, 0.0, 0.0], [0.0, 1.0, 0.0]));
    assert_eq!(s.len(), MAX_STAMPS_PER_ADD);
    // The capped stamps are still evenly spaced from the start.
    assert!(near(centre(&s[1]), Vec3::new(0.1, 0.0, 0.0), 1e-6));
    // The next move resumes at the cursor: a stamp at 1e6 and then every 0.05 m.
    let s = stroke.add(hit([1e6 + 0.125, 0.0, 0.0], [0.0, 1.0, 0.0]));
    assert_eq!(s.len(), 3);
    assert!(near(centre(&s[0]), Vec3::new(1e6, 0.0, 0.0), 1e-6));
    // Across the whole f32 range.
    let mut stroke = Stroke::new(brush(MIN_RADIUS_M, 0.5, StrokeMode::Add, BrushTarget::Volume));
    stroke.add(hit([-f32::MAX, -f32::MAX, 0.0], [0.0, 1.0, 0.0]));
    let s = stroke.add(hit([f32::MAX, f32::MAX, 0.0], [0.0, -1.0, 0.0]));
    assert_eq!(s.len(), MAX_STAMPS_PER_ADD);
    assert!(s.iter().all(|s| centre(s).is_finite()));
}

#[test]
fn add_stroke_fills_every_stamp_centre() {
    let mut v = unit_sphere();
    let mut stroke = Stroke::new(brush(0.3, 1.0, StrokeMode::Add, BrushTarget::Volume));
    let mut stamps = Vec::new();
    // Drag across the sphere's front.
    for x in [-0.6, -0.3, 0.0, 0.3, 0.6] {
        let r = ray([x, 2.0, -5.0], [0.0, 0.0, 1.0]);
        if let Some(h) = pick(&r, &PaintOn::Surface, Some(&v), 100.0) {
            stamps.extend(stroke.add(h));
        }
    }
    assert!(stamps.len() > 5, "{}", stamps.len());
    let centres: Vec<Vec3> = stamps.iter().map(centre).collect();
    // Strength 1 Add puts each ball outside the surface it was painted on.
    assert!(centres.iter().all(|c| !v.contains(*c)));
    apply(&mut v, &stamps);
    assert_eq!(v.strokes.len(), stamps.len());
    for c in &centres {
        assert!(v.contains(*c), "{c}");
    }
}

#[test]
fn obstacle_brush_adds_and_erases_obstacle_spheres() {
    let mut v = GrowthVolume {
        shapes: vec![Shape::Box {
            centre_m: Vec3::new(0.0, 1.0, 0.0),
            half_extents_m: Vec3::ONE,
        }],
        obstacles: vec![Shape::Box {
            centre_m: Vec3::new(0.0, 2.0, 0.0),
            half_extents_m: Vec3::splat(0.1),
        }],
        ..Default::default()
    };
    let drag = [
        hit([-0.5, 2.0, 0.0], [0.0, 1.0, 0.0]),
        hit([0.5, 2.0, 0.0], [0.0, 1.0, 0.0]),
    ];
    let paint = |mode, v: &mut GrowthVolume| {
        let mut stroke = Stroke::new(brush(0.4, 0.5, mode, BrushTarget::Obstacle));
        let stamps: Vec<Stamp> = drag.iter().flat_map(|h| stroke.add(*h)).collect();
        apply(v, &stamps);
        stamps
    };
    let stamps = paint(StrokeMode::Add, &mut v);
    // 1 m at spacing 0.2: 6 spheres, centred on the surface (strength 0.5).
    assert_eq!(stamps.len(), 6);
    assert!(
        stamps
            .iter()
            .all(|s| matches!(s, Stamp::Obstacle(Shape::Sphere { radius_m: 0.4, .. })))
    );
    assert!(v.strokes.is_empty());
    assert_eq!(v.obstacles.len(), 7);
    assert_eq!(
        &v.obstacles[1..],
        stamps
            .iter()
            .map(|s| match s {
                Stamp::Obstacle(o) => o.clone(),
                _ => unreachable!(),
            })
            .collect::<Vec<_>>()
    );
    for s in &stamps {
        assert!(!v.contains(centre(s)));
    }
    assert!(!v.contains(Vec3::new(0.0, 1.7, 0.0)));
    // Erasing over the same drag removes the spheres, not the hand-placed box.
    let erased = paint(StrokeMode::Erase, &mut v);
    assert!(erased.iter().all(|s| matches!(s, Stamp::EraseObstacles { .. })));
    assert_eq!(
        v.obstacles,
        vec![Shape::Box {
            centre_m: Vec3::new(0.0, 2.0, 0.0),
            half_extents_m: Vec3::splat(0.1),
        }]
    );
    assert!(v.contains(Vec3::new(0.0, 1.7, 0.0)));
    // Obstacle erasing offsets outward like adding, reaching spheres placed at strength 1.
    let mut v = GrowthVolume::default();
    let h = hit([0.0; 3], [0.0, 1.0, 0.0]);
    let add = brush(0.4, 1.0, StrokeMode::Add, BrushTarget::Obstacle);
    apply(&mut v, &[add.stamp(&h, true).unwrap()]);
    assert_eq!(
        v.obstacles,
        vec![Shape::Sphere {
            centre_m: Vec3::new(0.0, 0.4, 0.0),
            radius_m: 0.4
        }]
    );
    // A small eraser far from the centre leaves it; one over the centre removes it.
    let small = Brush {
        radius_m: 0.1,
        mode: StrokeMode::Erase,
        ..add
    };
    apply(
        &mut v,
        &[small.stamp(&hit([0.3, 0.0, 0.0], [0.0, 1.0, 0.0]), true).unwrap()],
    );
    assert_eq!(v.obstacles.len(), 1);
    apply(
        &mut v,
        &[Brush {
            mode: StrokeMode::Erase,
            ..add
        }
        .stamp(&h, true)
        .unwrap()],
    );
    assert!(v.obstacles.is_empty());
}
