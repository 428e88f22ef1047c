//! Offscreen renders through wgpu on whatever adapter the machine has (lavapipe in CI): the GPU
//! sky against the CPU model, and pictures checked for what they must show.
#![cfg(feature = "render")]

use crate::support;

use glam::{DVec3, Vec3, Vec4};
use image::RgbaImage;
use support::{grown, preset};
use sylva::model::mesh::plant::{PlantMesh, build_plant_mesh};
use sylva::model::seed::Seed;
use sylva::model::sky::{PreethamSky, SkyParams};
use sylva::render::offscreen::Offscreen;
use sylva::render::renderer::scene_clip_from_world;
use sylva::render::{OrbitCamera, PlantDrawData, RenderSettings};

fn offscreen() -> Offscreen {
    // Tests run in parallel threads; the XDG warning is harmless, but keep the log clean.
    Offscreen::new().unwrap_or_else(|e| panic!("{e}"))
}

fn plant(gpu: &Offscreen, stem: &str, seed: u64) -> PlantDrawData {
    let p = preset(stem);
    let mesh = build_plant_mesh(&grown(&p, seed).skeleton, &p, Seed(seed), None);
    gpu.upload(&mesh, &p)
}

fn settings(sun_elevation_deg: f64, sun_azimuth_deg: f64) -> RenderSettings {
    RenderSettings {
        sky: SkyParams {
            sun_elevation_rad: sun_elevation_deg.to_radians(),
            sun_azimuth_rad: sun_azimuth_deg.to_radians(),
            ..SkyParams::default()
        },
        ..RenderSettings::default()
    }
}

fn camera(draw: &PlantDrawData, azimuth_deg: f32, elevation_deg: f32, aspect: f32) -> OrbitCamera {
    OrbitCamera::framing_box(
        draw.lo_m,
        draw.hi_m,
        azimuth_deg.to_radians(),
        elevation_deg.to_radians(),
        40f32.to_radians(),
        aspect,
    )
}

/// Linear-light luminance of an sRGB pixel.
fn luminance(p: &image::Rgba<u8>) -> f64 {
    let lin = |c: u8| {
        let c = c as f64 / 255.0;
        if c <= 0.04045 {
            c / 12.92
        } else {
            ((c + 0.055) / 1.055).powf(2.4)
        }
    };
    0.2126 * lin(p[0]) + 0.7152 * lin(p[1]) + 0.0722 * lin(p[2])
}

/// Mean luminance and mean colour of a (2r+1)² window.
fn window(img: &RgbaImage, x: i64, y: i64, r: i64) -> (f64, [f64; 3]) {
    let (mut sum, mut rgb, mut n) = (0.0, [0.0; 3], 0.0);
    for yy in y - r..=y + r {
        for xx in x - r..=x + r {
            let p = img.get_pixel(
                xx.clamp(0, img.width() as i64 - 1) as u32,
                yy.clamp(0, img.height() as i64 - 1) as u32,
            );
            sum += luminance(p);
            for c in 0..3 {
                rgb[c] += p[c] as f64;
            }
            n += 1.0;
        }
    }
    (sum / n, rgb.map(|c| c / n))
}

/// Pixel of a world point.
fn project(clip_from_world: glam::Mat4, p: Vec3, w: u32, h: u32) -> (i64, i64) {
    let c: Vec4 = clip_from_world * p.extend(1.0);
    let ndc = c.truncate() / c.w;
    (
        ((ndc.x * 0.5 + 0.5) * w as f32) as i64,
        ((0.5 - ndc.y * 0.5) * h as f32) as i64,
    )
}

#[test]
fn gpu_sky_matches_the_cpu_model() {
    let gpu = offscreen();
    let draw = plant(&gpu, "birch", 9);
    let (w, h) = (48u32, 32u32);
    // Clear to hazy, high sun to one below the horizon; views up, across and into the sun.
    let cases = [
        (2.0, 75.0, 0.0, 200.0, -60.0),
        (3.0, 40.0, 135.0, 135.0, -30.0),
        (6.0, 10.0, 250.0, 250.0, -5.0),
        (10.0, 2.0, 90.0, 300.0, -20.0),
        (6.0, -4.0, 300.0, 300.0, -10.0),
    ];
    let mut worst = 0.0f64;
    for (turbidity, sun_elev, sun_az, cam_az, cam_elev) in cases {
        let mut s = settings(sun_elev, sun_az);
        s.sky.turbidity = turbidity;
        let mut cam = camera(&draw, cam_az, cam_elev, w as f32 / h as f32);
        cam.fov_y_rad = 70f32.to_radians();
        let pixels = gpu.render_sky_xyy(&draw, &cam, w, h, &s).unwrap();
        let world_from_clip = scene_clip_from_world(&cam, &draw, w as f32 / h as f32)
            .as_dmat4()
            .inverse();
        let sky = PreethamSky::new(turbidity, (90.0 - sun_elev).to_radians(), sun_az.to_radians()).unwrap();
        for (i, px) in pixels.iter().enumerate() {
            let (x, y) = ((i as u32 % w) as f64 + 0.5, (i as u32 / w) as f64 + 0.5);
            let ndc = (2.0 * x / w as f64 - 1.0, 1.0 - 2.0 * y / h as f64);
            let far = world_from_clip.project_point3(DVec3::new(ndc.0, ndc.1, 1.0));
            let near = world_from_clip.project_point3(DVec3::new(ndc.0, ndc.1, 0.0));
            let cpu = sky.sample(far - near);
            for (g, c) in [
                (px[0] as f64, cpu.x),
                (px[1] as f64, cpu.y),
                (px[2] as f64, cpu.luminance_kcd_m2),
            ] {
                let rel = (g - c).abs() / c.abs().max(1e-9);
                worst = worst.max(rel);
                assert!(
                    rel < 1e-3,
                    "T={turbidity} sun {sun_elev}°/{sun_az}°, pixel {x},{y}: GPU {px:?} CPU {cpu:?}"
                );
            }
        }
    }
    eprintln!("GPU sky vs CPU model: worst relative difference {worst:.2e}");
}

#[test]
fn the_sky_is_bluer_at_the_zenith_than_at_the_horizon() {
    let gpu = offscreen();
    let draw = plant(&gpu, "birch", 9);
    let (w, h) = (160u32, 90u32);
    let blueness = |rgb: [f64; 3]| rgb[2] / (rgb[0] + rgb[1] + rgb[2]);
    // Straight up from under the crown's side: the centre pixel is the zenith.
    let mut up = camera(&draw, 200.0, 0.0, w as f32 / h as f32);
    up.target_m = Vec3::new(0.0, draw.hi_m.y + 50.0, 0.0);
    up.elevation_rad = -89.5f32.to_radians();
    up.distance_m = 10.0;
    let (zenith_img, _) = gpu.render(&draw, &up, w, h, &settings(40.0, 135.0)).unwrap();
    let (_, zenith) = window(&zenith_img, w as i64 / 2, h as i64 / 2, 3);
    // Level view: just above the horizon at the image's edge, away from the tree.
    let level = camera(&draw, 200.0, 0.0, w as f32 / h as f32);
    let (img, _) = gpu.render(&draw, &level, w, h, &settings(40.0, 135.0)).unwrap();
    let clip = scene_clip_from_world(&level, &draw, w as f32 / h as f32);
    let far_ahead = level.target_m + (level.target_m - level.eye_m()).normalize() * 1e4 + Vec3::Y * 1e4 * 0.03;
    let (_, hy) = project(clip, far_ahead, w, h);
    let (_, horizon) = window(&img, 4, hy, 1);
    eprintln!(
        "zenith {zenith:?} (blueness {:.3}), horizon {horizon:?} (blueness {:.3})",
        blueness(zenith),
        blueness(horizon)
    );
    assert!(
        blueness(zenith) > blueness(horizon) + 0.03,
        "zenith {zenith:?} horizon {horizon:?}"
    );
}

#[test]
fn the_ground_under_the_tree_is_in_shadow() {
    let gpu = offscreen();
    let draw = plant(&gpu, "oak", 3);
    let (w, h) = (480u32, 270u32);
    let cam = camera(&draw, 180.0, 30.0, w as f32 / h as f32);
    let clip = scene_clip_from_world(&cam, &draw, w as f32 / h as f32);
    // With the sun in the east the crown's shadow falls west of the trunk; mirrored, that spot
    // is open ground. Compare the same pixel under both suns.
    let elevation = 35f32.to_radians();
    let sun_east = Vec3::new(elevation.cos(), elevation.sin(), 0.0);
    let c = draw.centre_m;
    let shadow_spot = c - sun_east * (c.y / sun_east.y);
    let (sx, sy) = project(clip, shadow_spot, w, h);
    let (east, _) = gpu.render(&draw, &cam, w, h, &settings(35.0, 90.0)).unwrap();
    let (west, _) = gpu.render(&draw, &cam, w, h, &settings(35.0, 270.0)).unwrap();
    let (shadowed, _) = window(&east, sx, sy, 4);
    let (lit, _) = window(&west, sx, sy, 4);
    // The same spot lit must look like plain open ground far from the tree (so it is ground).
    let open_spot = Vec3::new(shadow_spot.x, 0.0, shadow_spot.z - 3.0 * draw.radius_m);
    let (ox, oy) = project(clip, open_spot, w, h);
    let (open, _) = window(&west, ox, oy, 4);
    eprintln!("ground at {sx},{sy}: {shadowed:.4} in shadow, {lit:.4} lit; open ground {open:.4}");
    assert!(
        (lit - open).abs() < 0.15 * open,
        "the probe is not on open ground: {lit} vs {open}"
    );
    assert!(shadowed < 0.6 * lit, "shadow {shadowed} vs lit {lit}");
}

/// Mean luminance and red-to-green ratio (of sums, linear light) over the pixels where two
/// renders differ (the leaves), and how many there are.
fn changed_pixels(a: &RgbaImage, b: &RgbaImage) -> ((f64, f64), (f64, f64), usize) {
    let lin = |c: u8| ((c as f64 / 255.0 + 0.055) / 1.055).powf(2.4);
    let (mut la, mut lb, mut n) = (0.0, 0.0, 0usize);
    let (mut rga, mut rgb) = ([0.0; 2], [0.0; 2]);
    for (pa, pb) in a.pixels().zip(b.pixels()) {
        if pa != pb {
            la += luminance(pa);
            lb += luminance(pb);
            rga = [rga[0] + lin(pa[0]), rga[1] + lin(pa[1])];
            rgb = [rgb[0] + lin(pb[0]), rgb[1] + lin(pb[1])];
            n += 1;
        }
    }
    let m = n.max(1) as f64;
    (
        (la / m, rga[0] / rga[1].max(1e-9)),
        (lb / m, rgb[0] / rgb[1].max(1e-9)),
        n,
    )
}

#[test]
fn backlit_leaves_glow_with_transmission() {
    let gpu = offscreen();
    let mut draw = plant(&gpu, "oak", 3);
    let dt = draw.leaf_material.transmission as f64;
    let (w, h) = (320u32, 180u32);
    // Camera south of the tree looking north into a low sun.
    let cam = camera(&draw, 180.0, 5.0, w as f32 / h as f32);
    let mut s = settings(25.0, 0.0);
    let (with, _) = gpu.render(&draw, &cam, w, h, &s).unwrap();
    s.leaf_transmission = false;
    let (without, _) = gpu.render(&draw, &cam, w, h, &s).unwrap();
    let ((lum_with, red_green_with), (lum_without, red_green_without), n) = changed_pixels(&with, &without);
    assert!(n > 500, "only {n} pixels changed");
    let ratio = lum_with / lum_without;
    eprintln!(
        "backlit leaves over {n} px: {ratio:.2}× brighter with transmission; red/green {red_green_with:.3} against {red_green_without:.3}"
    );
    assert!(ratio > 1.3, "{ratio}");
    // The light through the blade takes the transmission colour: swap the preset's yellow
    // (0.9, 1.0, 0.3) for a cyan (0.3, 1.0, 0.9) and the leaves' red falls against their green.
    let yellow = draw.leaf_material.transmission_colour;
    draw.leaf_material.transmission_colour = [0.3, 1.0, 0.9];
    let (cyan_img, _) = gpu.render(&draw, &cam, w, h, &settings(25.0, 0.0)).unwrap();
    draw.leaf_material.transmission_colour = yellow;
    let ((_, rg_yellow), (_, rg_cyan), _) = changed_pixels(&with, &cyan_img);
    eprintln!(
        "red/green of the changed pixels: {rg_yellow:.3} with a yellow transmission colour, {rg_cyan:.3} with cyan"
    );
    assert!(rg_cyan < 0.7 * rg_yellow, "{rg_cyan} vs {rg_yellow}");

    // Lit from the front, the sun shines on the side the camera sees: transmission then adds
    // only the sky's light through the blades (and takes (1 − dt) off the reflection), so it
    // must gain far less than against the light. Lit from the wrong side, this would invert.
    let front = settings(25.0, 180.0);
    let (with, _) = gpu.render(&draw, &cam, w, h, &front).unwrap();
    let no_transmission = RenderSettings {
        leaf_transmission: false,
        ..front.clone()
    };
    let (without, _) = gpu.render(&draw, &cam, w, h, &no_transmission).unwrap();
    let ((front_with, _), (front_without, _), n) = changed_pixels(&with, &without);
    let front_ratio = front_with / front_without;
    eprintln!("front-lit leaves over {n} px: {front_ratio:.2}× with transmission (dt = {dt:.2})");
    assert!(ratio > front_ratio + 0.5, "backlit {ratio} vs front-lit {front_ratio}");
}

/// Renders seed 3 of the fixture oak (without its leaves for `bark_only`) from one camera three
/// times: as is, with its material tinted by `tint_material`, and with its vertex colours set by
/// `tint_vertices`. Returns the largest channel difference between the two tinted images and
/// how many pixels the vertex tint changed.
fn material_and_vertex_tints(
    bark_only: bool,
    tint_material: impl FnOnce(&mut PlantDrawData),
    tint_vertices: impl FnOnce(&mut PlantMesh),
) -> (u8, usize) {
    let gpu = offscreen();
    let p = preset("oak");
    let mut mesh = build_plant_mesh(&grown(&p, 3).skeleton, &p, Seed(3), None);
    if bark_only {
        mesh.leaves.clear();
    }
    let (w, h) = (320u32, 180u32);
    let s = settings(40.0, 135.0);
    let plain_draw = gpu.upload(&mesh, &p);
    let cam = camera(&plain_draw, 200.0, 8.0, w as f32 / h as f32);
    let (plain, _) = gpu.render(&plain_draw, &cam, w, h, &s).unwrap();
    let mut by_material = gpu.upload(&mesh, &p);
    tint_material(&mut by_material);
    let (a, _) = gpu.render(&by_material, &cam, w, h, &s).unwrap();
    tint_vertices(&mut mesh);
    let (b, _) = gpu.render(&gpu.upload(&mesh, &p), &cam, w, h, &s).unwrap();
    let worst = a
        .pixels()
        .zip(b.pixels())
        .flat_map(|(x, y)| (0..3).map(move |k| x[k].abs_diff(y[k])))
        .max()
        .unwrap();
    let changed = plain.pixels().zip(b.pixels()).filter(|(x, y)| x != y).count();
    (worst, changed)
}

/// The preview applies the bark's vertex colours (the export's COLOR_0) as glTF does: as a
/// factor of the base colour. Tinting every bark vertex draws the same picture as tinting the
/// bark material.
#[test]
fn bark_colours_multiply_the_base_colour_as_the_export_says() {
    let tint = [102u8, 115, 153, 255];
    let (worst, changed) = material_and_vertex_tints(
        true,
        |draw| draw.bark_colour = [tint[0], tint[1], tint[2]].map(|t| t as f32 / 255.0),
        |mesh| {
            for lod in &mut mesh.lods {
                lod.bark.colours = vec![tint; lod.bark.vertex_count()];
            }
        },
    );
    assert!(worst <= 1, "COLOR_0 and the bark colour differ by {worst} levels");
    assert!(changed > 1000, "the tint changed only {changed} pixels");
}

/// The preview applies a leaf's colour (the export's COLOR_0) as glTF does: as a factor of the
/// base colour. Tinting every card by COLOR_0 draws the same picture as tinting the material.
#[test]
fn leaf_colours_multiply_the_base_colour_as_the_export_says() {
    let tint = [204u8, 230, 128, 255];
    let (worst, changed) = material_and_vertex_tints(
        false,
        |draw| {
            for (c, t) in draw.leaf_material.colour.iter_mut().zip(tint) {
                *c *= t as f32 / 255.0;
            }
        },
        |mesh| {
            for leaf in &mut mesh.leaves {
                leaf.colour = tint;
            }
        },
    );
    assert!(
        worst <= 1,
        "COLOR_0 and the base colour factor differ by {worst} levels"
    );
    assert!(changed > 2000, "the tint changed only {changed} pixels");
}

/// The shaders' own sRGB encoding (for targets that do not encode) matches the hardware's.
#[test]
fn a_plain_unorm_target_looks_the_same_as_an_srgb_one() {
    let srgb = offscreen();
    let unorm = Offscreen::with_format(wgpu::TextureFormat::Rgba8Unorm).unwrap();
    let (w, h) = (240u32, 135u32);
    // One plant, uploaded to each device.
    let p = preset("birch");
    let mesh = build_plant_mesh(&grown(&p, 9).skeleton, &p, Seed(9), None);
    let (draw_a, draw_b) = (srgb.upload(&mesh, &p), unorm.upload(&mesh, &p));
    let cam = camera(&draw_a, 200.0, 8.0, w as f32 / h as f32);
    let (a, _) = srgb.render(&draw_a, &cam, w, h, &settings(40.0, 135.0)).unwrap();
    let (b, _) = unorm.render(&draw_b, &cam, w, h, &settings(40.0, 135.0)).unwrap();
    // RGB only (alpha never differs). Edges differ a little: MSAA resolves in linear light for
    // sRGB targets, in encoded values here; a wrong curve (gamma 2.2) moves a third of all values.
    let diffs: Vec<i32> = a
        .pixels()
        .zip(b.pixels())
        .flat_map(|(x, y)| (0..3).map(move |c| (x[c] as i32 - y[c] as i32).abs()))
        .collect();
    let mean = diffs.iter().sum::<i32>() as f64 / diffs.len() as f64;
    let off = diffs.iter().filter(|&&d| d > 1).count() as f64 / diffs.len() as f64;
    eprintln!(
        "unorm against sRGB target: mean difference {mean:.3} levels, {:.1} % more than one level apart",
        100.0 * off
    );
    assert!(mean < 1.0 && off < 0.08, "{mean} {off}");
}

#[test]
fn the_pruned_render_at_distance_stays_close_to_the_full_one() {
    let gpu = offscreen();
    let p = preset("oak");
    let skeleton = grown(&p, 3).skeleton;
    let draw = gpu.upload(&build_plant_mesh(&skeleton, &p, Seed(3), None), &p);
    let mut plain = p.clone();
    plain.lod.twig_area_compensation = false;
    let draw_plain = gpu.upload(&build_plant_mesh(&skeleton, &plain, Seed(3), None), &plain);
    for distance_factor in [2.0, 4.0] {
        let (compensated, _) = pruned_against_full(&gpu, &draw, distance_factor, 0.02);
        let (uncompensated, _) = pruned_against_full(&gpu, &draw_plain, distance_factor, 0.1);
        // Without compensation the sub-pixel twigs the bark level leaves out no longer darken
        // the crown: the tree is brighter, by far more than with it.
        assert!(
            uncompensated > 2.0 * compensated.abs() && uncompensated > 0.03,
            "{distance_factor}×: {uncompensated} without compensation, {compensated} with it"
        );
    }
}

/// Measured on lavapipe (oak seed 3, 480×270): at 2× and 4× the framing distance, the pruned
/// tree's mean luminance over its box is 1.4 % and 1.3 % above the full render's, and the mean
/// 4×4 block difference 0.007 and 0.005 on a mean of 0.12 (twig area compensation on, the
/// default, tubes at most 3× thicker; with no limit 0.6 % and 0.5 %, at most 2× 3.3 %). Without
/// it the bark level drops sub-pixel twigs whose area nothing carries, and the tree is 7 %
/// brighter (block difference 0.009); with the finest bark kept the pruned leaves alone differ
/// by 0.5 %. Returns the relative difference in mean (pruned over full, minus 1) and
/// the block difference over the mean; fails past `max_mean` and 0.15.
fn pruned_against_full(gpu: &Offscreen, draw: &PlantDrawData, distance_factor: f32, max_mean: f64) -> (f64, f64) {
    let (w, h) = (480u32, 270u32);
    let mut cam = camera(draw, 200.0, 8.0, w as f32 / h as f32);
    cam.distance_m *= distance_factor;
    let mut s = settings(40.0, 135.0);
    let (full, full_frame) = gpu.render(draw, &cam, w, h, &s).unwrap();
    s.lod_distance_m = Some(cam.distance_m);
    let (pruned, frame) = gpu.render(draw, &cam, w, h, &s).unwrap();
    assert_eq!(full_frame.leaves_drawn, draw.leaf_count);
    assert!(
        frame.leaves_drawn < draw.leaf_count / 2,
        "{} of {}",
        frame.leaves_drawn,
        draw.leaf_count
    );
    // Compare at the scale the eye reads the tree: 4×4 px blocks over the tree's box.
    let clip = scene_clip_from_world(&cam, draw, w as f32 / h as f32);
    let corners = [
        draw.lo_m,
        draw.hi_m,
        Vec3::new(draw.lo_m.x, draw.hi_m.y, draw.lo_m.z),
        Vec3::new(draw.hi_m.x, draw.lo_m.y, draw.hi_m.z),
    ];
    let pts: Vec<(i64, i64)> = corners.iter().map(|&p| project(clip, p, w, h)).collect();
    let (x0, x1) = (
        pts.iter().map(|p| p.0).min().unwrap().max(0),
        pts.iter().map(|p| p.0).max().unwrap().min(w as i64 - 1),
    );
    let (y0, y1) = (
        pts.iter().map(|p| p.1).min().unwrap().max(0),
        pts.iter().map(|p| p.1).max().unwrap().min(h as i64 - 1),
    );
    let (mut diff, mut mean_full, mut mean_pruned, mut blocks) = (0.0, 0.0, 0.0, 0.0);
    for by in (y0..=y1 - 3).step_by(4) {
        for bx in (x0..=x1 - 3).step_by(4) {
            let (a, _) = window(&full, bx + 2, by + 2, 2);
            let (b, _) = window(&pruned, bx + 2, by + 2, 2);
            diff += (a - b).abs();
            mean_full += a;
            mean_pruned += b;
            blocks += 1.0;
        }
    }
    let (diff, mean_full, mean_pruned) = (diff / blocks, mean_full / blocks, mean_pruned / blocks);
    eprintln!(
        "{distance_factor}× the framing distance, λ {:.3}, bark level {}: {} of {} leaves; tree box {}×{} px; mean block difference {diff:.4} on mean {mean_full:.4} (pruned {mean_pruned:.4})",
        frame.lod.kept_fraction,
        frame.lod.bark_level,
        frame.leaves_drawn,
        draw.leaf_count,
        x1 - x0,
        y1 - y0
    );
    assert!(diff < 0.15 * mean_full, "{diff} vs {mean_full}");
    let mean = mean_pruned / mean_full - 1.0;
    assert!(mean.abs() < max_mean, "{mean_full} vs {mean_pruned}");
    (mean, diff / mean_full)
}

/// The shader applies the CPU's area factor k: make the undrawn leaves ten times larger on paper
/// and the drawn ones must grow to carry the plant's (now larger) leaf area.
#[test]
fn the_gpu_keeps_the_leaf_area_the_cpu_asks_for() {
    let gpu = offscreen();
    let (w, h) = (320u32, 180u32);
    let mut draw = plant(&gpu, "oak", 3);
    let mut cam = camera(&draw, 200.0, 8.0, w as f32 / h as f32);
    cam.distance_m *= 2.0;
    let mut s = settings(40.0, 135.0);
    s.lod_distance_m = Some(cam.distance_m);
    let (normal, frame) = gpu.render(&draw, &cam, w, h, &s).unwrap();
    let drawn = frame.leaves_drawn as usize;
    for a in &mut draw.leaf_areas_m2[drawn..] {
        *a *= 10.0;
    }
    let (grown, grown_frame) = gpu.render(&draw, &cam, w, h, &s).unwrap();
    assert!(grown_frame.leaf_area_factor > 5.0 * frame.leaf_area_factor);
    let leaves = draw.leaf_count;
    draw.leaf_count = 0;
    let (bare, _) = gpu.render(&draw, &cam, w, h, &s).unwrap();
    draw.leaf_count = leaves;
    let covered = |img: &RgbaImage| img.pixels().zip(bare.pixels()).filter(|(a, b)| a != b).count();
    let (before, after) = (covered(&normal), covered(&grown));
    eprintln!(
        "k {:.2} → {:.2}: leaf pixels {before} → {after}",
        frame.leaf_area_factor, grown_frame.leaf_area_factor
    );
    assert!(after as f64 > 1.2 * before as f64, "{before} → {after}");
}

/// Mean linear luminance over the pixels where two renders differ, and how many there are.
fn changed_luminance(a: &RgbaImage, b: &RgbaImage) -> (f64, f64, usize) {
    let ((la, _), (lb, _), n) = changed_pixels(a, b);
    (la, lb, n)
}

#[test]
fn each_plant_draws_with_its_presets_bark_and_leaf_textures() {
    use sylva::model::preset::{BarkKind, LeafShape};
    let gpu = offscreen();
    let mut draw = plant(&gpu, "oak", 3);
    let (w, h) = (240u32, 160u32);
    let cam = camera(&draw, 200.0, 8.0, w as f32 / h as f32);
    let s = settings(40.0, 135.0);
    let (generic, _) = gpu.render(&draw, &cam, w, h, &s).unwrap();
    // White birch bark, on the same renderer: the trunk and branches turn much brighter.
    draw.bark_kind = BarkKind::Birch;
    let (birch, _) = gpu.render(&draw, &cam, w, h, &s).unwrap();
    let (dark, light, n) = changed_luminance(&generic, &birch);
    eprintln!(
        "birch bark over {n} px: {:.2}× the generic bark's luminance",
        light / dark
    );
    assert!(n > 300 && light > 2.0 * dark, "{n} px, {dark} → {light}");
    // The tint multiplies it: a dark tint takes most of that back.
    draw.bark_colour = [0.2, 0.2, 0.2];
    let (tinted, _) = gpu.render(&draw, &cam, w, h, &s).unwrap();
    let (white, grey, _) = changed_luminance(&birch, &tinted);
    assert!(grey < 0.5 * white, "{white} → {grey}");
    // Narrow willow blades on the same cards leave far more of the sky and ground showing:
    // the leaves drawn change, and the image gets no darker where they went.
    draw.leaf_material.shape = LeafShape::Willow;
    let (willow, _) = gpu.render(&draw, &cam, w, h, &s).unwrap();
    let (_, _, n_leaves) = changed_luminance(&tinted, &willow);
    assert!(n_leaves > 1000, "only {n_leaves} px changed with willow leaves");
    // Back to the first materials: the first image again, from the cached textures.
    draw.bark_kind = BarkKind::Generic;
    draw.bark_colour = [1.0; 3];
    draw.leaf_material.shape = LeafShape::Generic;
    let (again, _) = gpu.render(&draw, &cam, w, h, &s).unwrap();
    assert!(again == generic, "the cached generic materials render as before");
}
