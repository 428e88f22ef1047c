//! `sylva render --scene FILE`: grow a scene as `sylva grow --scene` does, mesh each plant, place
//! it in scene space and draw the whole stand in one frame (ground, sky, one sun shadow map
//! around every plant), each plant's level of detail chosen for its own distance.

use std::path::Path;
use std::time::Instant;

use glam::Vec3;
use serde::Serialize;

use super::render::{
    RenderArgs, check_common, check_eye_above_ground, compass_deg, frames_out, render_still_or_frames, sky_settings,
    wind_settings,
};
use super::{Failure, render_failure};
use crate::model::mesh::plant::build_plant_mesh;
use crate::model::mesh::solids::obstacles_as_plant;
use crate::model::scene::SceneCamera;
use crate::render::offscreen::Offscreen;
use crate::render::{OrbitCamera, PlantDrawData, RenderSettings};

/// Camera elevation over a scene unless given (degrees): raised, to see the stand as a whole.
const SCENE_ELEVATION_DEG: f32 = 22.0;

/// One plant of the summary.
#[derive(Debug, Serialize)]
struct PlantRender {
    /// Where the scene declares it.
    label: String,
    /// Preset name.
    name: String,
    /// Trunk base `(x, z)` (m).
    position_m: [f32; 2],
    /// Its bounding box in scene space (m): lower and upper corner.
    bounds_m: [[f32; 3]; 2],
    /// Distance from the eye to the centre of its box (m): what its level is chosen for.
    distance_m: f32,
    /// Its height on screen at that distance (px; absent with --full-detail).
    plant_height_px: Option<f32>,
    /// Kept leaf fraction λ.
    kept_fraction: f32,
    /// Bark level drawn (0 = finest).
    bark_level: usize,
    /// Leaf cards drawn out of `leaves`.
    leaves_drawn: u32,
    /// Leaves on the plant.
    leaves: u32,
    /// Triangles drawn.
    triangles: u64,
}

/// The whole frame.
#[derive(Debug, Serialize)]
struct SceneRenderSummary {
    out: String,
    scene: String,
    name: String,
    width: u32,
    height: u32,
    adapter: String,
    /// Where the camera came from: "scene file" (its `camera`) or "framed" (the stand framed
    /// whole from the --camera-* flags).
    camera_source: &'static str,
    camera_distance_m: f32,
    camera_target_m: [f32; 3],
    camera_azimuth_deg: f32,
    camera_elevation_deg: f32,
    fov_deg: f32,
    sun_elevation_deg: f64,
    sun_azimuth_deg: f64,
    turbidity: f64,
    metered_ev100: f32,
    ev100: f32,
    /// Half the ground square's side (m).
    ground_half_m: f32,
    /// Side of one shadow-map texel (m).
    shadow_texel_m: f32,
    plants: Vec<PlantRender>,
    /// Leaf cards drawn, all plants.
    leaves_drawn: u64,
    /// Leaves, all plants.
    leaves: u64,
    /// Triangles drawn, all plants.
    triangles: u64,
    /// Growth time (s).
    grow_secs: f64,
    /// Meshing and upload time (s).
    mesh_secs: f64,
    /// GPU setup, render and readback time (s).
    render_secs: f64,
    /// With --frames: the frames written and the mean time (s) of one (as for one plant).
    #[serde(skip_serializing_if = "Option::is_none")]
    frames: Option<u32>,
    /// See `frames`.
    #[serde(skip_serializing_if = "Option::is_none")]
    frame_secs: Option<f64>,
}

/// Runs `sylva render --scene`.
pub(super) fn run(a: &RenderArgs) -> Result<(), Failure> {
    let (sun_elevation_rad, sun_azimuth_rad) = check_common(a)?;
    let wind = wind_settings(a)?;
    let frames = frames_out(a)?;
    let path: &Path = a.scene.as_deref().expect("render --scene runs with a scene");
    // The device first: a machine without one fails at once, before any growing.
    let t1 = Instant::now();
    let offscreen = Offscreen::new().map_err(render_failure)?;
    let gpu_setup_secs = t1.elapsed().as_secs_f64();
    let grown = super::grow_scene::load_and_grow(path, None, |p| p.clone())?;
    let scene = &grown.scene;
    if scene.plants.is_empty() {
        return Err(Failure::input(format!(
            "the scene has no plants to render: {}",
            path.display()
        )));
    }
    // One plant's mesh in memory at a time: meshed, placed, uploaded, dropped. Impostors are not
    // baked: a stand framed whole draws its trees far above an impostor's size.
    let t0 = Instant::now();
    let draws: Vec<PlantDrawData> = scene
        .plants
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let (g, seed, _) = grown.grown.plant(i, p.seed);
            let placement = p.placement();
            let mesh = build_plant_mesh(&g.skeleton, &p.preset, seed, None)
                .transformed(placement.rotation(), placement.translation_m);
            offscreen.upload(&mesh, &p.preset)
        })
        .collect();
    // The obstacles the plants grew against, drawn and shadowed with them (after the plants, so
    // the per-plant figures below keep their order).
    let draws: Vec<PlantDrawData> = draws
        .into_iter()
        .chain(obstacles_as_plant(&scene.obstacles).map(|(mesh, preset)| offscreen.upload(&mesh, &preset)))
        .collect();
    let mesh_secs = t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
    for d in &draws {
        lo = lo.min(d.lo_m);
        hi = hi.max(d.hi_m);
    }
    // The scene file's camera unless a flag places one; else the stand framed whole.
    let (camera, camera_source) = match scene.camera.filter(|_| !a.places_camera()) {
        Some(c) => (from_scene_camera(&c, a.fov_deg, path)?, "scene file"),
        None => (frame_stand(a, lo, hi)?, "framed"),
    };
    let settings = RenderSettings {
        // Any value: each plant's own distance picks its level.
        lod_distance_m: (!a.full_detail).then_some(camera.distance_m),
        wind,
        ..sky_settings(a, sun_elevation_rad, sun_azimuth_rad)
    };
    let frame_count = frames.as_ref().map(|(n, _)| *n);
    let (frame, frame_secs) = render_still_or_frames(a, &settings, frames, |s| {
        offscreen
            .render_stand(&draws, &camera, a.width, a.height, scene.ground_half_size_m, s)
            .map_err(render_failure)
    })?;
    let render_secs = gpu_setup_secs + t1.elapsed().as_secs_f64();
    let eye = camera.eye_m();
    let plants: Vec<PlantRender> = scene
        .plants
        .iter()
        .zip(&draws)
        .zip(&frame.plants)
        .map(|((p, d), f)| PlantRender {
            label: p.label.clone(),
            name: p.preset.name.clone(),
            position_m: p.position_m,
            bounds_m: [d.lo_m.to_array(), d.hi_m.to_array()],
            distance_m: (d.centre_m - eye).length(),
            plant_height_px: f.lod.plant_height_px.is_finite().then_some(f.lod.plant_height_px),
            kept_fraction: f.lod.kept_fraction,
            bark_level: f.lod.bark_level,
            leaves_drawn: f.leaves_drawn.min(d.leaf_count),
            leaves: d.leaf_count,
            triangles: f.triangles(d),
        })
        .collect();
    let summary = SceneRenderSummary {
        out: a.out.display().to_string(),
        scene: path.display().to_string(),
        name: scene.name.clone(),
        width: a.width,
        height: a.height,
        adapter: offscreen.gpu.adapter_info.name.clone(),
        camera_distance_m: camera.distance_m,
        camera_target_m: camera.target_m.to_array(),
        camera_source,
        camera_azimuth_deg: compass_deg(camera.azimuth_rad.to_degrees() as f64) as f32,
        camera_elevation_deg: camera.elevation_rad.to_degrees(),
        fov_deg: camera.fov_y_rad.to_degrees(),
        sun_elevation_deg: sun_elevation_rad.to_degrees(),
        sun_azimuth_deg: compass_deg(sun_azimuth_rad.to_degrees()),
        turbidity: a.turbidity,
        metered_ev100: frame.lighting.metered_ev100,
        ev100: frame.lighting.ev100,
        ground_half_m: frame.ground_half_m,
        shadow_texel_m: frame.light.texel_m,
        leaves_drawn: plants.iter().map(|p| p.leaves_drawn as u64).sum(),
        leaves: plants.iter().map(|p| p.leaves as u64).sum(),
        triangles: plants.iter().map(|p| p.triangles).sum(),
        plants,
        grow_secs: grown.grow_secs,
        mesh_secs,
        render_secs,
        frames: frame_count,
        frame_secs,
    };
    if a.json {
        println!("{}", serde_json::to_string(&summary).map_err(Failure::other)?);
    } else {
        let s = &summary;
        println!(
            "{}: {} plants, {}×{} px on {}; camera {:.1} m at {:.0}°/{:.0}°; {} of {} leaves, {} triangles; \
             grow {:.2} s, mesh {:.2} s, render {:.2} s → {}",
            s.name,
            s.plants.len(),
            s.width,
            s.height,
            s.adapter,
            s.camera_distance_m,
            s.camera_azimuth_deg,
            s.camera_elevation_deg,
            s.leaves_drawn,
            s.leaves,
            s.triangles,
            s.grow_secs,
            s.mesh_secs,
            s.render_secs,
            s.out
        );
    }
    Ok(())
}

/// The camera of a scene file's `camera` (its eye and target; `fov_deg`: --fov-deg in place of
/// its field of view).
fn from_scene_camera(c: &SceneCamera, fov_deg: Option<f32>, path: &Path) -> Result<OrbitCamera, Failure> {
    let (eye, target) = (Vec3::from(c.position_m), Vec3::from(c.target_m));
    if eye.y <= 0.0 {
        return Err(Failure::input(format!(
            "camera.position_m = {:?}: the eye is not above the ground (y > 0 expected): {}",
            c.position_m,
            path.display()
        )));
    }
    let d = eye - target;
    let distance_m = d.length();
    Ok(OrbitCamera {
        target_m: target,
        distance_m,
        // OrbitCamera::eye_m: the direction to the eye is (cos e · sin a, sin e, −cos e · cos a).
        azimuth_rad: d.x.atan2(-d.z),
        elevation_rad: (d.y / distance_m).clamp(-1.0, 1.0).asin(),
        fov_y_rad: fov_deg.unwrap_or(c.fov_deg).to_radians(),
    })
}

/// A camera framing the stand's box `lo`–`hi` from the --camera-* flags (raised by default).
fn frame_stand(a: &RenderArgs, lo: Vec3, hi: Vec3) -> Result<OrbitCamera, Failure> {
    let elevation_deg = a.camera_elevation_deg.unwrap_or(SCENE_ELEVATION_DEG);
    let aspect = a.width as f32 / a.height as f32;
    let mut camera = OrbitCamera::framing_box(
        lo,
        hi,
        a.azimuth_deg().to_radians(),
        elevation_deg.to_radians(),
        a.fov_y_deg().to_radians(),
        aspect,
    );
    // Closer until the box's corners fill the frame (a raised view sees a flat stand smaller
    // than the box's side view that framing_box sizes for).
    let corners: Vec<Vec3> = (0..8)
        .map(|k| Vec3::new([lo.x, hi.x][k & 1], [lo.y, hi.y][(k >> 1) & 1], [lo.z, hi.z][k >> 2]))
        .collect();
    let fits = |c: &OrbitCamera| {
        let clip = c.clip_from_world(aspect, 1e-3, 1.0);
        corners.iter().all(|p| {
            let q = clip * p.extend(1.0);
            q.w > 1e-3 && q.x.abs() <= 0.92 * q.w && q.y.abs() <= 0.92 * q.w
        })
    };
    for _ in 0..100 {
        let closer = OrbitCamera {
            distance_m: camera.distance_m * 0.97,
            ..camera
        };
        if !fits(&closer) {
            break;
        }
        camera = closer;
    }
    if let Some(d) = a.camera_distance {
        camera.distance_m = d;
    }
    if let Some(h) = a.camera_target_height {
        camera.target_m.y = h;
    }
    check_eye_above_ground(&camera, elevation_deg)?;
    Ok(camera)
}
