//! `sylva render --scene`: a small stand drawn in one frame shows every plant where it stands,
//! nearer plants drawn with more triangles than farther ones, the same bytes every time.
#![cfg(feature = "render")]

use std::path::Path;
use std::process::Command;

use crate::support;

use glam::{Vec3, Vec4};
use serde_json::Value;
use sylva::render::OrbitCamera;

const WIDTH: u32 = 480;
const HEIGHT: u32 = 270;

/// Four young beeches, nearer and farther from the default camera (south-south-west), each a
/// little to the side of the one in front so that none hides another's crown.
fn scene_text() -> String {
    let beech = support::species_dir().join("european_beech.ron");
    let plants = [
        (1, -2.0, 11.0, 0.0),
        (2, 5.0, 4.0, 90.0),
        (3, -5.0, -3.0, 45.0),
        (4, 3.0, -11.0, 200.0),
    ];
    let rows: Vec<String> = plants
        .iter()
        .map(|(seed, x, z, yaw)| format!("(preset: {beech:?}, seed: {seed}, position_m: ({x}, {z}), yaw_deg: {yaw}),"))
        .collect();
    format!(
        "(format_version: 1, ground_half_size_m: 14, iterations: Some(20),\n plants: [\n{}\n])",
        rows.join("\n")
    )
}

fn render(scene: &Path, out: &Path) -> Value {
    render_with(scene, out, &[])
}

fn render_with(scene: &Path, out: &Path, extra: &[&str]) -> Value {
    let o = Command::new(env!("CARGO_BIN_EXE_sylva"))
        .args(["render", "--scene"])
        .arg(scene)
        .arg("--out")
        .arg(out)
        .args(["--width", &WIDTH.to_string(), "--height", &HEIGHT.to_string(), "--json"])
        .args(extra)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap()
}

fn f32_of(v: &Value) -> f32 {
    v.as_f64().unwrap() as f32
}

fn vec3_of(v: &Value) -> Vec3 {
    Vec3::new(f32_of(&v[0]), f32_of(&v[1]), f32_of(&v[2]))
}

#[test]
fn a_rendered_stand_shows_every_plant_nearer_ones_in_more_detail() {
    let dir = support::fresh_dir("stands-render");
    let scene = dir.join("four.ron");
    std::fs::write(&scene, scene_text()).unwrap();
    let (a, b) = (dir.join("a.png"), dir.join("b.png"));
    let summary = render(&scene, &a);
    render(&scene, &b);
    assert!(
        std::fs::read(&a).unwrap() == std::fs::read(&b).unwrap(),
        "the same scene renders the same bytes"
    );
    let img = image::open(&a).unwrap().to_rgb8();
    assert_eq!(img.dimensions(), (WIDTH, HEIGHT));

    // The camera as reported: where each plant's box centre lands on screen.
    let camera = OrbitCamera {
        target_m: vec3_of(&summary["camera_target_m"]),
        distance_m: f32_of(&summary["camera_distance_m"]),
        azimuth_rad: f32_of(&summary["camera_azimuth_deg"]).to_radians(),
        elevation_rad: f32_of(&summary["camera_elevation_deg"]).to_radians(),
        fov_y_rad: f32_of(&summary["fov_deg"]).to_radians(),
    };
    let clip_from_world = camera.clip_from_world(WIDTH as f32 / HEIGHT as f32, 1.0, 100.0);
    // The open ground: the median pixel of the bottom row (nothing stands in front of the stand).
    let mut bottom: Vec<[u8; 3]> = (0..WIDTH).map(|x| img.get_pixel(x, HEIGHT - 1).0).collect();
    bottom.sort_by_key(|p| p.iter().map(|&c| c as u32).sum::<u32>());
    let ground = bottom[bottom.len() / 2];
    let differs = |p: [u8; 3]| {
        p.iter()
            .zip(ground)
            .map(|(&a, b)| (a as i32 - b as i32).abs())
            .sum::<i32>()
            > 30
    };
    let varied = img.pixels().filter(|p| differs(p.0)).count();
    assert!(
        varied > (WIDTH * HEIGHT / 100) as usize,
        "the image is not blank: {varied} pixels differ from the ground"
    );

    let plants = summary["plants"].as_array().unwrap();
    assert_eq!(plants.len(), 4);
    for p in plants {
        let bounds = &p["bounds_m"];
        let (lo, hi) = (vec3_of(&bounds[0]), vec3_of(&bounds[1]));
        // Its box is where the scene puts it.
        let base = Vec3::new(f32_of(&p["position_m"][0]), 0.0, f32_of(&p["position_m"][1]));
        assert!(
            lo.x < base.x && base.x < hi.x && lo.z < base.z && base.z < hi.z,
            "{p}: the box holds the trunk base"
        );
        let c: Vec4 = clip_from_world * ((lo + hi) * 0.5).extend(1.0);
        let ndc = c.truncate() / c.w;
        let (x, y) = (
            ((ndc.x * 0.5 + 0.5) * WIDTH as f32) as i64,
            ((0.5 - ndc.y * 0.5) * HEIGHT as f32) as i64,
        );
        let r = 4;
        let mut plant_px = 0;
        for yy in y - r..=y + r {
            for xx in x - r..=x + r {
                assert!(
                    (0..WIDTH as i64).contains(&xx) && (0..HEIGHT as i64).contains(&yy),
                    "{p}: on screen"
                );
                let px = img.get_pixel(xx as u32, yy as u32).0;
                // Lit leaves are brighter and yellower than the ground, bark and shade darker.
                if differs(px) {
                    plant_px += 1;
                }
            }
        }
        assert!(
            plant_px * 4 >= (2 * r + 1) * (2 * r + 1),
            "{p}: only {plant_px} plant pixels around its crown at ({x}, {y})"
        );
        assert!(p["triangles"].as_u64().unwrap() > 0);
    }
    let total: u64 = plants.iter().map(|p| p["triangles"].as_u64().unwrap()).sum();
    assert_eq!(summary["triangles"].as_u64().unwrap(), total);
    // Nearer draws more, wherever the distances differ enough for the level to (pruning is
    // per plant, and each plant is a little different).
    for p in plants {
        for q in plants {
            let (dp, dq) = (f32_of(&p["distance_m"]), f32_of(&q["distance_m"]));
            if dq > 1.15 * dp {
                assert!(
                    p["triangles"].as_u64() > q["triangles"].as_u64(),
                    "nearer {p} draws more than farther {q}"
                );
            }
        }
    }
}

#[test]
fn a_scene_camera_is_the_render_camera_unless_a_flag_places_one() {
    let dir = support::fresh_dir("stands-render-camera");
    let scene = dir.join("seen.ron");
    let text = scene_text().replacen(
        "iterations: Some(20),",
        "iterations: Some(8), camera: Some((position_m: (3, 2, -20), target_m: (0, 1.5, 0), fov_deg: 30, \
         screen_height_px: 270)),",
        1,
    );
    std::fs::write(&scene, text).unwrap();
    let seen = render(&scene, &dir.join("seen.png"));
    assert_eq!(seen["camera_source"], "scene file");
    let camera = OrbitCamera {
        target_m: vec3_of(&seen["camera_target_m"]),
        distance_m: f32_of(&seen["camera_distance_m"]),
        azimuth_rad: f32_of(&seen["camera_azimuth_deg"]).to_radians(),
        elevation_rad: f32_of(&seen["camera_elevation_deg"]).to_radians(),
        fov_y_rad: f32_of(&seen["fov_deg"]).to_radians(),
    };
    assert!(
        camera.eye_m().distance(Vec3::new(3.0, 2.0, -20.0)) < 1e-3,
        "{}",
        camera.eye_m()
    );
    assert!(camera.target_m.distance(Vec3::new(0.0, 1.5, 0.0)) < 1e-4);
    assert!((f32_of(&seen["fov_deg"]) - 30.0).abs() < 1e-4);
    let framed = render_with(&scene, &dir.join("framed.png"), &["--camera-elevation-deg", "30"]);
    assert_eq!(framed["camera_source"], "framed");
    assert!((f32_of(&framed["camera_elevation_deg"]) - 30.0).abs() < 1e-4);
}

/// In wind, a stand's plant bends about its own trunk base: the oak drawn 150 m from the origin
/// in a stand of one, seen from the same place relative to it, is the picture of the oak at the
/// origin in the same wind (same pixels but for rounding), and the wind does move it.
#[test]
fn in_wind_a_stand_plant_bends_about_its_own_trunk_base() {
    use sylva::model::mesh::plant::build_plant_mesh;
    use sylva::model::seed::Seed;
    use sylva::model::wind::WindSettings;
    use sylva::render::RenderSettings;
    use sylva::render::offscreen::Offscreen;
    let p = support::preset("oak");
    let mesh = build_plant_mesh(&support::grown(&p, p.seed).skeleton, &p, Seed(p.seed), None);
    let off = Offscreen::new().unwrap();
    let place = Vec3::new(120.0, 0.0, -90.0);
    let home = off.upload(&mesh, &p);
    let moved = off.upload(&mesh.clone().transformed(glam::Quat::IDENTITY, place), &p);
    let camera = |target: Vec3| OrbitCamera {
        target_m: target + Vec3::new(0.0, 0.5 * (home.lo_m.y + home.hi_m.y), 0.0),
        distance_m: 3.0 * home.radius_m,
        azimuth_rad: 200f32.to_radians(),
        elevation_rad: 10f32.to_radians(),
        fov_y_rad: 40f32.to_radians(),
    };
    let settings = |strength: f32| RenderSettings {
        wind: WindSettings {
            strength,
            time_s: 1.3,
            direction_rad: 0.3,
            gust_frequency_hz: 0.2,
        },
        ..RenderSettings::default()
    };
    let shot = |draw: &sylva::render::PlantDrawData, target: Vec3, strength: f32| {
        // The ground reaches as far either way, so only the plant's place differs.
        off.render_stand(
            std::slice::from_ref(draw),
            &camera(target),
            WIDTH,
            HEIGHT,
            60.0,
            &settings(strength),
        )
        .unwrap()
        .0
    };
    let mean_difference = |a: &image::RgbaImage, b: &image::RgbaImage| {
        let sum: u64 = a
            .as_raw()
            .iter()
            .zip(b.as_raw())
            .map(|(x, y)| x.abs_diff(*y) as u64)
            .sum();
        sum as f64 / a.as_raw().len() as f64
    };
    let at_home = shot(&home, Vec3::ZERO, 1.0);
    let there = shot(&moved, place, 1.0);
    let still = shot(&home, Vec3::ZERO, 0.0);
    let still_there = shot(&moved, place, 0.0);
    let moved_by_wind = mean_difference(&at_home, &still);
    // Still, the two differ by rounding alone (the shadow map is fitted round each); in wind no
    // more than that. Bent about the scene's origin instead, the placed oak differed by 0.08
    // more, 6 % of what the wind moves.
    let rounding = mean_difference(&still, &still_there);
    let in_wind = mean_difference(&at_home, &there);
    assert!(moved_by_wind > 1.0, "the wind barely moved the oak: {moved_by_wind}");
    assert!(
        in_wind - rounding < 0.01 * moved_by_wind,
        "the placed oak bends differently: {in_wind} against {rounding} still (the wind moves {moved_by_wind})"
    );
}

/// `sylva render --scene --wind --frames` writes the stand's frames, moving, the same bytes for
/// the same arguments.
#[test]
fn a_stand_renders_frames_in_wind() {
    let dir = support::fresh_dir("stands-wind");
    let scene = dir.join("four.ron");
    std::fs::write(&scene, scene_text()).unwrap();
    let args = ["--wind", "0.8", "--frames", "2", "--fps", "2"];
    let (a, b) = (dir.join("a"), dir.join("b"));
    let summary = render_with(&scene, &a, &args);
    render_with(&scene, &b, &args);
    assert_eq!(summary["frames"], 2, "{summary}");
    let frame = |d: &Path, k: u32| std::fs::read(d.join(format!("frame_{k:04}.png"))).unwrap();
    assert!(
        frame(&a, 0) == frame(&b, 0) && frame(&a, 1) == frame(&b, 1),
        "frames differ between runs"
    );
    assert!(frame(&a, 0) != frame(&a, 1), "the stand does not move in wind");
}

/// The scene's obstacles are drawn with the plants: a building's block shows where the scene puts
/// it (grey, not the ground's green), and the per-plant figures still list only the plants.
#[test]
fn a_rendered_scene_shows_its_obstacles() {
    let dir = support::fresh_dir("stands-obstacles");
    let beech = support::species_dir().join("european_beech.ron");
    let with = |obstacles: &str| {
        format!(
            "(format_version: 1, ground_half_size_m: 14, iterations: Some(12),\n plants: [(preset: {beech:?}, seed: 1, position_m: (-6, 0))],\n obstacles: [{obstacles}])"
        )
    };
    let block = "Box(centre_m: (4, 2.5, 0), half_extents_m: (2, 2.5, 2))";
    let (scene, bare) = (dir.join("block.ron"), dir.join("bare.ron"));
    std::fs::write(&scene, with(block)).unwrap();
    std::fs::write(&bare, with("")).unwrap();
    // The same camera for both (the framing follows the bounds, which the block widens).
    let camera = [
        "--camera-distance",
        "30",
        "--camera-target-height",
        "2",
        "--camera-azimuth-deg",
        "180",
        "--camera-elevation-deg",
        "15",
    ];
    let (a, b) = (dir.join("block.png"), dir.join("bare.png"));
    let summary = render_with(&scene, &a, &camera);
    render_with(&bare, &b, &camera);
    assert_eq!(summary["plants"].as_array().unwrap().len(), 1, "{summary}");
    let view = OrbitCamera {
        target_m: vec3_of(&summary["camera_target_m"]),
        distance_m: f32_of(&summary["camera_distance_m"]),
        azimuth_rad: f32_of(&summary["camera_azimuth_deg"]).to_radians(),
        elevation_rad: f32_of(&summary["camera_elevation_deg"]).to_radians(),
        fov_y_rad: f32_of(&summary["fov_deg"]).to_radians(),
    };
    let c: Vec4 = view.clip_from_world(WIDTH as f32 / HEIGHT as f32, 1.0, 100.0) * Vec3::new(4.0, 2.5, 0.0).extend(1.0);
    let ndc = c.truncate() / c.w;
    let (x, y) = (
        ((ndc.x * 0.5 + 0.5) * WIDTH as f32) as u32,
        ((0.5 - ndc.y * 0.5) * HEIGHT as f32) as u32,
    );
    let (img, bare_img) = (image::open(&a).unwrap().to_rgb8(), image::open(&b).unwrap().to_rgb8());
    let [r, g, bl] = img.get_pixel(x, y).0.map(|c| c as i32);
    let [_, g0, _] = bare_img.get_pixel(x, y).0.map(|c| c as i32);
    // The ground is clearly green; the block a near-neutral grey.
    assert!(
        g0 > bare_img.get_pixel(x, y).0[0] as i32 + 10,
        "the bare scene shows ground there"
    );
    assert!(
        (g - r).abs() <= 8 && (g - bl).abs() <= 12,
        "no grey block at ({x}, {y}): {:?}",
        img.get_pixel(x, y).0
    );
}
