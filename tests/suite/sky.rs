//! Preetham sky: invariants and extremes (docs/algorithms.md §5).

use glam::DVec3;
use sylva::model::sky::{PreethamSky, SkyError, Xyy, direction_from_angles, zenith};

fn assert_sane(s: Xyy, what: &str) {
    for v in [s.x, s.y, s.luminance_kcd_m2] {
        assert!(v.is_finite() && v >= 0.0, "{what}: {s:?}");
    }
    for c in s.to_linear_srgb() {
        assert!(c.is_finite() && c >= 0.0, "{what}: rgb of {s:?}");
    }
}

#[test]
fn looking_at_the_zenith_returns_the_zenith_values() {
    for t in [2.0, 4.5, 10.0] {
        for deg in [0.0, 30.0, 75.0, 90.0] {
            let sky = PreethamSky::new(t, f64::to_radians(deg), 1.0).unwrap();
            let s = sky.sample(DVec3::Y);
            let z = zenith(t, f64::to_radians(deg));
            assert!(
                (s.luminance_kcd_m2 - z.luminance_kcd_m2).abs() <= 1e-12 * z.luminance_kcd_m2,
                "T={t} {deg}°"
            );
            assert!((s.x - z.x).abs() < 1e-14 && (s.y - z.y).abs() < 1e-14);
        }
    }
}

#[test]
fn symmetric_about_the_solar_meridian() {
    let sun_azimuth = 1.2;
    let sky = PreethamSky::new(3.0, 50f64.to_radians(), sun_azimuth).unwrap();
    for view_zenith_deg in [10.0, 45.0, 80.0, 89.9] {
        for offset in [0.1, 0.7, 2.0, 3.0] {
            let a = sky.sample_angles(f64::to_radians(view_zenith_deg), sun_azimuth + offset);
            let b = sky.sample_angles(f64::to_radians(view_zenith_deg), sun_azimuth - offset);
            for (p, q) in [(a.x, b.x), (a.y, b.y), (a.luminance_kcd_m2, b.luminance_kcd_m2)] {
                assert!((p - q).abs() <= 1e-12 * p.abs().max(1.0), "{a:?} vs {b:?}");
            }
        }
    }
}

#[test]
fn zenith_luminance_falls_as_the_sun_sinks() {
    for t in [2.0, 3.0, 6.0, 10.0] {
        let mut last = f64::INFINITY;
        for step in 0..=900 {
            let theta = f64::to_radians(step as f64 * 0.1);
            let y = zenith(t, theta).luminance_kcd_m2;
            assert!(
                y.is_finite() && y > 0.0 && y <= last,
                "T={t} θs={}°: {y}",
                step as f64 * 0.1
            );
            last = y;
        }
    }
}

#[test]
fn turbidity_outside_the_fit_is_rejected_with_the_range() {
    for t in [1.999, 1.643, 0.0, -3.0, 10.001, f64::NAN, f64::INFINITY] {
        let err = PreethamSky::new(t, 0.5, 0.0).unwrap_err();
        assert!(matches!(err, SkyError::Turbidity(_)));
        assert!(err.to_string().contains("2–10"), "{err}");
    }
    assert!(PreethamSky::new(2.0, 0.5, 0.0).is_ok() && PreethamSky::new(10.0, 0.5, 0.0).is_ok());
    assert!(matches!(
        PreethamSky::new(3.0, f64::NAN, 0.0),
        Err(SkyError::Angle { .. })
    ));
}

#[test]
fn extremes_are_finite_and_non_negative() {
    let suns_deg = [0.0, 45.0, 89.99, 90.0, 90.01, 95.0, 120.0, 180.0];
    for t in [2.0, 10.0] {
        for &sun_deg in &suns_deg {
            let sky = PreethamSky::new(t, f64::to_radians(sun_deg), 0.3).unwrap();
            let what = format!("T={t} sun {sun_deg}°");
            // View at the zenith, at the horizon, just below it, straight down, and at the sun.
            for view_deg in [0.0, 60.0, 89.999, 90.0, 90.001, 91.0, 180.0] {
                for azimuth in [0.0, 0.3, 3.4] {
                    assert_sane(sky.sample_angles(f64::to_radians(view_deg), azimuth), &what);
                }
            }
            assert_sane(sky.sample(sky.sun_direction()), &format!("{what}, at the sun"));
            assert_sane(sky.sample(DVec3::ZERO), &format!("{what}, zero vector"));
            assert!(
                sky.sun_illuminance_rgb_lux().iter().all(|c| c.is_finite() && *c >= 0.0),
                "{what}"
            );
            assert!(
                sky.sky_irradiance_rgb_lux(8).iter().all(|c| c.is_finite() && *c >= 0.0),
                "{what}"
            );
        }
    }
}

#[test]
fn a_sun_below_the_horizon_dims_the_sky_without_a_jump() {
    let at = |deg: f64| PreethamSky::new(6.0, f64::to_radians(deg), 0.0).unwrap();
    let horizon = at(90.0).sample(DVec3::Y).luminance_kcd_m2;
    let just_below = at(90.001).sample(DVec3::Y).luminance_kcd_m2;
    assert!(
        (horizon - just_below).abs() < 2e-3 * horizon,
        "{horizon} vs {just_below}"
    );
    let civil = at(96.0).sample(DVec3::Y).luminance_kcd_m2;
    assert!(civil < 1e-2 * horizon && civil > 0.0, "{civil}");
    // Chromaticity stays that of the horizon sun (no runaway cubic).
    let deep = at(150.0).sample(direction_from_angles(1.0, 0.0));
    let edge = at(90.0).sample(direction_from_angles(1.0, 0.0));
    assert!((deep.x - edge.x).abs() < 1e-12 && (deep.y - edge.y).abs() < 1e-12);
}

#[test]
fn the_sky_is_bluer_overhead_and_brighter_near_the_sun() {
    let sky = PreethamSky::new(2.5, 40f64.to_radians(), 0.0).unwrap();
    let rgb = |d: DVec3| sky.sample(d).to_linear_srgb();
    let up = rgb(DVec3::Y);
    let horizon_away = rgb(direction_from_angles(88f64.to_radians(), std::f64::consts::PI));
    let blueness = |c: [f64; 3]| c[2] / (c[0] + c[1] + c[2]);
    assert!(blueness(up) > blueness(horizon_away), "{up:?} {horizon_away:?}");
    let near_sun = sky
        .sample(direction_from_angles(45f64.to_radians(), 0.0))
        .luminance_kcd_m2;
    let far_from_sun = sky
        .sample(direction_from_angles(45f64.to_radians(), std::f64::consts::PI))
        .luminance_kcd_m2;
    assert!(near_sun > 2.0 * far_from_sun);
}
