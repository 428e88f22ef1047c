//! "Model only what a scene requires": for a view and an error budget, the chosen settings stay
//! within the budget — measured here again, independently of the search — on every preset at
//! three distances, and are strictly cheaper than full detail far away. Plus the extremes of the
//! knobs the search and the report turn.
#![cfg(feature = "render")]

use crate::support;

use support::all_presets;
use sylva::model::image_diff::compare;
use sylva::model::lod::ViewSpec;
use sylva::model::mesh::plant::build_plant_mesh;
use sylva::model::seed::Seed;
use sylva::render::RenderSettings;
use sylva::render::budget::{SceneBudget, as_exported, fit, measuring_camera};
use sylva::render::offscreen::{OFFSCREEN_FORMAT, Offscreen};

const BUDGET: f32 = 3.0;
const SCREEN_PX: f32 = 720.0;

#[test]
fn the_automatic_choice_keeps_the_budget_on_every_preset_at_three_distances() {
    let off = Offscreen::new().expect("a Vulkan adapter (lavapipe is enough)");
    for (path, preset) in all_presets() {
        let seed = Seed(preset.seed);
        let full = sylva::model::growth::grow(&preset, seed).unwrap();
        let full_mesh = build_plant_mesh(&full.skeleton, &preset, seed, None);
        let reference_draw = off.upload(&full_mesh, &preset);
        let fov = 45f32.to_radians();
        // The plant 600, 150 and 30 px tall on a 720 px screen.
        for target_px in [600.0f32, 150.0, 30.0] {
            let distance_m = full_mesh.extent_m / (2.0 * (0.5 * fov).tan()) * SCREEN_PX / target_px;
            let view = ViewSpec {
                distance_m,
                screen_height_px: SCREEN_PX,
                fov_y_rad: fov,
            };
            let fitted = fit(
                &off,
                &preset,
                SceneBudget {
                    view,
                    max_delta_e: BUDGET,
                },
            )
            .unwrap();
            let context = format!("{} at {target_px} px ({distance_m:.1} m)", path.display());
            // Measure the choice again, independently: mesh the fitted plant as the export does
            // for the view (all its levels), take the finest level as written and render it
            // against every leaf and twig.
            let (camera, size) = measuring_camera(reference_draw.centre_m, &view);
            let all = as_exported();
            let (reference, _) = off.render(&reference_draw, &camera, size, size, &all).unwrap();
            let background = off
                .render_without_plant(&full_mesh, &preset, &reference_draw, &camera, size, size)
                .unwrap();
            let chosen = build_plant_mesh(
                &fitted.grown.skeleton,
                &fitted.preset,
                Seed(fitted.preset.seed),
                fitted.view,
            );
            assert_eq!(
                chosen.lods[0].triangle_count(),
                fitted.triangles,
                "{context}: the exported level is the one measured"
            );
            let draw = off
                .upload(&chosen.level_as_exported(0), &fitted.preset)
                .with_bounds_of(&reference_draw);
            let (image, _) = off.render(&draw, &camera, size, size, &all).unwrap();
            let d = compare(&image, &reference, &background).unwrap();
            assert!(
                d.block_delta_e <= BUDGET + 0.05,
                "{context}: ΔE {} over budget {BUDGET}",
                d.block_delta_e
            );
            assert!(d.block_delta_e.is_finite());
            if target_px == 30.0 {
                assert!(
                    fitted.triangles < fitted.triangles_full,
                    "{context}: far away the choice must be cheaper ({} vs {})",
                    fitted.triangles,
                    fitted.triangles_full
                );
            }
        }
    }
}

#[test]
fn knob_extremes_give_clear_errors_or_sane_results() {
    let off = Offscreen::new().unwrap();
    let preset = support::small_preset(8);
    let view = ViewSpec {
        distance_m: 20.0,
        screen_height_px: 720.0,
        fov_y_rad: 0.8,
    };
    // The budget itself: NaN, zero and huge are refused with the range.
    for bad in [f32::NAN, 0.0, 1000.0] {
        let e = fit(&off, &preset, SceneBudget { view, max_delta_e: bad }).unwrap_err();
        assert!(e.contains("0.1 to 100"), "{e}");
    }
    // A huge budget takes the coarsest of everything and stays finite.
    let f = fit(
        &off,
        &preset,
        SceneBudget {
            view,
            max_delta_e: 100.0,
        },
    )
    .unwrap();
    assert!(f.delta_e.is_finite() && f.triangles <= f.triangles_full);
    // Views at the extremes: a plant far below a pixel keeps next to nothing, one far larger
    // than the screen stays at full detail; both end, neither is NaN.
    for (distance_m, cheaper) in [(1e7f32, true), (1e-3, false)] {
        let v = ViewSpec { distance_m, ..view };
        let f = fit(
            &off,
            &preset,
            SceneBudget {
                view: v,
                max_delta_e: 3.0,
            },
        )
        .unwrap();
        assert!(
            f.delta_e.is_finite() && f.delta_e <= 3.0,
            "{distance_m} m: {}",
            f.summary()
        );
        assert_eq!(
            f.triangles < f.triangles_full,
            cheaper,
            "{distance_m} m: {}",
            f.summary()
        );
    }
    let e = fit(
        &off,
        &preset,
        SceneBudget {
            view: ViewSpec {
                distance_m: f32::NAN,
                ..view
            },
            max_delta_e: 3.0,
        },
    )
    .unwrap_err();
    assert!(e.contains("view distance"), "{e}");
    // λ → 0: one leaf survives (rank 0), nothing is NaN.
    let g = support::grown(&preset, 1);
    let mesh = build_plant_mesh(&g.skeleton, &preset, Seed(1), None);
    let draw = off.upload(&mesh, &preset);
    let camera = sylva::render::OrbitCamera::framing_box(draw.lo_m, draw.hi_m, 3.5, 0.2, 0.8, 1.0);
    for (lambda, contrast) in [
        (0.0, false),
        (1e-9, false),
        (f32::NAN, false),
        (0.0, true),
        (1e-9, true),
    ] {
        // With contrast correction too: α = √λ → 0 pulls every leaf to the mean, never NaN.
        let s = RenderSettings {
            kept_fraction_override: Some(lambda),
            lod_distance_m: Some(camera.distance_m),
            leaf_contrast_correction: contrast,
            ..RenderSettings::default()
        };
        let (img, frame) = off.render(&draw, &camera, 96, 96, &s).unwrap();
        assert!(
            frame.leaves_drawn >= 1 && frame.leaf_area_factor.is_finite(),
            "λ {lambda}: {frame:?}"
        );
        assert!(img.pixels().any(|p| p[3] == 255));
    }
    // MSAA: one sample works (leaves alpha-tested) and draws the plant; counts outside 1 and 4
    // are refused naming the setting.
    let single = Offscreen::with_options(OFFSCREEN_FORMAT, 512, 1).unwrap();
    let one_draw = single.upload(&mesh, &preset);
    let all = RenderSettings::default();
    let (img, _) = single.render(&one_draw, &camera, 96, 96, &all).unwrap();
    let bg = single
        .render_without_plant(&mesh, &preset, &one_draw, &camera, 96, 96)
        .unwrap();
    let plant_px = img.pixels().zip(bg.pixels()).filter(|(a, b)| a != b).count();
    assert!(
        plant_px > 300,
        "one sample draws the plant: {plant_px} px differ from the empty view"
    );
    for bad in [0, 2, 8, 64] {
        let e = Offscreen::with_options(OFFSCREEN_FORMAT, 512, bad)
            .err()
            .unwrap()
            .to_string();
        assert!(e.contains("MSAA samples") && e.contains("[1, 4]"), "{e}");
    }
    // Shadow maps: the smallest works, one past the device limit is a clear error.
    assert!(Offscreen::with_shadow_map(OFFSCREEN_FORMAT, 64).is_ok());
    let e = Offscreen::with_shadow_map(OFFSCREEN_FORMAT, 1 << 20)
        .err()
        .unwrap()
        .to_string();
    assert!(
        e.contains("65536") || e.contains("1048576") || e.to_lowercase().contains("size"),
        "{e}"
    );
}

#[test]
fn area_compensation_keeps_the_crown_where_plain_pruning_thins_it() {
    // Cook et al. 2007: pruned leaves grown to keep the total area keep the plant's look; left
    // at their size, the crown thins. Measured on the oak at a distance, λ = 0.1.
    let off = Offscreen::new().unwrap();
    let preset = support::preset("oak");
    let g = support::grown(&preset, preset.seed);
    let mesh = build_plant_mesh(&g.skeleton, &preset, Seed(preset.seed), None);
    let draw = off.upload(&mesh, &preset);
    let view = ViewSpec {
        distance_m: 4.0 * mesh.extent_m / (2.0 * (0.4f32).tan()),
        screen_height_px: 384.0,
        fov_y_rad: 0.8,
    };
    let (camera, size) = measuring_camera(draw.centre_m, &view);
    let render = |lambda: f32, compensate: bool| {
        let s = RenderSettings {
            lod_distance_m: Some(view.distance_m),
            kept_fraction_override: Some(lambda),
            leaf_area_compensation: compensate,
            ..RenderSettings::default()
        };
        off.render(&draw, &camera, size, size, &s).unwrap().0
    };
    let background = off
        .render_without_plant(&mesh, &preset, &draw, &camera, size, size)
        .unwrap();
    let reference = render(1.0, true);
    let kept = compare(&render(0.1, true), &reference, &background).unwrap();
    let thinned = compare(&render(0.1, false), &reference, &background).unwrap();
    let change = |d: &sylva::model::image_diff::ImageDiff| (d.coverage / d.coverage_reference - 1.0).abs();
    assert!(change(&kept) < 0.1, "compensated coverage change {}", change(&kept));
    assert!(
        change(&thinned) > 2.0 * change(&kept),
        "{} vs {}",
        change(&thinned),
        change(&kept)
    );
    assert!(thinned.block_delta_e > kept.block_delta_e, "{thinned:?} vs {kept:?}");
}

#[test]
fn a_triangle_budget_is_met_or_says_the_least_it_reaches() {
    use sylva::render::triangle_budget::{filling_view, fit_triangles};
    let off = Offscreen::new().expect("a Vulkan adapter (lavapipe is enough)");
    let mut preset = support::preset("oak");
    preset.growth.iterations = 20;
    let grown = sylva::model::growth::grow(&preset, Seed(preset.seed)).unwrap();
    let view = filling_view(&preset, grown.skeleton.stats().extent_m());
    let full = build_plant_mesh(&grown.skeleton, &preset, Seed(preset.seed), None).lods[0].triangle_count();
    // Above full detail: nothing to fit.
    let loose = fit_triangles(&off, &preset, &grown, view, full).unwrap();
    assert!(loose.view.is_none() && loose.triangles == full && loose.delta_e == 0.0);
    // A game budget: the finest level as exported for the chosen view keeps it.
    let budget = full / 8;
    let fit = fit_triangles(&off, &preset, &grown, view, budget).unwrap();
    assert!(fit.triangles <= budget, "{}", fit.summary());
    let exported = build_plant_mesh(&grown.skeleton, &fit.preset, Seed(fit.preset.seed), fit.view);
    assert_eq!(exported.lods[0].triangle_count(), fit.triangles);
    assert!(fit.delta_e.is_finite() && fit.delta_e > 0.0, "{}", fit.summary());
    assert!(fit.tried.iter().any(|t| t.taken));
    // A budget no setting reaches names itself and the least the plant reaches.
    let e = fit_triangles(&off, &preset, &grown, view, 10).unwrap_err();
    assert!(e.contains("--max-triangles 10") && e.contains("the least"), "{e}");
    assert!(
        fit_triangles(&off, &preset, &grown, view, 0)
            .unwrap_err()
            .contains("expected 1")
    );
}
