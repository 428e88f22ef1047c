//! `sylva render`: grow, mesh and render a plant offscreen to PNG (any Vulkan adapter, the
//! lavapipe software driver included).

use std::path::PathBuf;
use std::time::Instant;

use clap::Args;
use serde::Serialize;

use super::preset_input::{load_with_overrides, with_threads};
use super::{Failure, check_finite, check_range, render_failure};
use crate::model::growth::grow;
use crate::model::mesh::plant::build_plant_mesh;
use crate::model::seed::Seed;
use crate::model::sky::SkyParams;
use crate::render::offscreen::Offscreen;
use crate::render::{Exposure, OrbitCamera, RenderSettings};
use image::RgbaImage;

/// Arguments of `sylva render`.
#[derive(Debug, Args)]
pub struct RenderArgs {
    /// Preset file (RON).
    #[arg(long, required_unless_present = "scene")]
    pub preset: Option<PathBuf>,
    /// Render a scene file (RON) instead: its plants grown together as `sylva grow --scene`
    /// grows them, each at its place, in one frame with one sun shadow map; each plant's level
    /// of detail follows its own distance from the camera.
    #[arg(
        long,
        value_name = "FILE",
        conflicts_with_all = ["preset", "seed", "overrides", "error_budget", "lod_distance"]
    )]
    pub scene: Option<PathBuf>,
    /// Seed (default: the preset's).
    #[arg(long, allow_negative_numbers = true)]
    pub seed: Option<u64>,
    /// Override a preset field, e.g. `--set leaves.transmission=0.5` (repeatable).
    #[arg(long = "set", value_name = "PATH=VALUE")]
    pub overrides: Vec<String>,
    /// Output PNG; with --frames, a folder (DIR/) the numbered frames go into
    /// (frame_0000.png, …), or an animated GIF (`tree.gif`, looping).
    #[arg(long)]
    pub out: PathBuf,
    /// Wind strength, 0–1 (1 = a gale): bark and leaves move as the exported _WIND_*
    /// attributes say (docs/wind.md); 0 draws the still plant.
    #[arg(long, value_name = "STRENGTH", allow_negative_numbers = true)]
    pub wind: Option<f32>,
    /// Direction the wind blows toward, clockwise from north as the other azimuths (degrees;
    /// 90 = toward the east).
    #[arg(long, default_value_t = 90.0, allow_negative_numbers = true, requires = "wind")]
    pub wind_direction_deg: f32,
    /// Gusts per second (Hz), 0–5.
    #[arg(long, default_value_t = 0.2, allow_negative_numbers = true, requires = "wind")]
    pub gust_hz: f32,
    /// Time (s) of the first frame.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub time_s: f32,
    /// Render N frames, 1–3600, 1/--fps seconds apart, into the folder --out names (a numbered
    /// PNG sequence) or the GIF it names (looping); the same bytes for the same arguments.
    #[arg(long, value_name = "N", allow_negative_numbers = true,
          value_parser = clap::value_parser!(u32).range(1..=MAX_FRAMES as i64))]
    pub frames: Option<u32>,
    /// Frames per second of --frames, 1–240.
    #[arg(
        long,
        value_name = "F",
        default_value_t = 24.0,
        allow_negative_numbers = true,
        requires = "frames"
    )]
    pub fps: f32,
    /// Image width (px), 16–8192 (4× multisampled: about 40 bytes of GPU memory per pixel).
    #[arg(long, default_value_t = 1280, allow_negative_numbers = true,
          value_parser = clap::value_parser!(u32).range(16..=8192))]
    pub width: u32,
    /// Image height (px), 16–8192.
    #[arg(long, default_value_t = 720, allow_negative_numbers = true,
          value_parser = clap::value_parser!(u32).range(16..=8192))]
    pub height: u32,
    /// Camera distance from the point it looks at (m; default: frames the whole plant).
    #[arg(long, allow_negative_numbers = true)]
    pub camera_distance: Option<f32>,
    /// Height above the ground (m) the camera looks at and orbits, e.g. a fork for a close-up
    /// (default: the middle of the plant's bounds).
    #[arg(long, allow_negative_numbers = true)]
    pub camera_target_height: Option<f32>,
    /// Camera direction from the plant, clockwise from north (degrees; default 200, from the
    /// south-south-west).
    #[arg(long, allow_negative_numbers = true)]
    pub camera_azimuth_deg: Option<f32>,
    /// Camera height above the horizon of the point it looks at (degrees, −89–89; default 8,
    /// or 22 over a scene).
    #[arg(long, allow_negative_numbers = true)]
    pub camera_elevation_deg: Option<f32>,
    /// Vertical field of view (degrees, 1–170; default 40, or a scene camera's).
    #[arg(long, allow_negative_numbers = true)]
    pub fov_deg: Option<f32>,
    /// Sun elevation above the horizon (degrees, −90–90; negative = below it, twilight).
    #[arg(
        long,
        default_value_t = 40.0,
        allow_negative_numbers = true,
        conflicts_with = "latitude_deg"
    )]
    pub sun_elevation_deg: f64,
    /// Sun azimuth, clockwise from north (degrees; 135 = south-east).
    #[arg(
        long,
        default_value_t = 135.0,
        allow_negative_numbers = true,
        conflicts_with = "latitude_deg"
    )]
    pub sun_azimuth_deg: f64,
    /// Instead of the sun's angles: place, day and time.
    #[command(flatten)]
    pub solar_time: super::sky::SolarTimeArgs,
    /// Atmospheric turbidity, 2–10 (2 = very clear, 10 = hazy).
    #[arg(long, default_value_t = 3.0, allow_negative_numbers = true)]
    pub turbidity: f64,
    /// Exposure compensation in stops on top of the metered exposure (positive = brighter).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true, conflicts_with = "ev100")]
    pub exposure_ev: f32,
    /// A fixed exposure value at ISO 100 instead of metering (15 ≈ sunshine, 12 ≈ sunset,
    /// 5 ≈ dusk; higher is darker): the same for every sky, for time-of-day sequences.
    #[arg(long, allow_negative_numbers = true)]
    pub ev100: Option<f32>,
    /// Distance (m) the level of detail is chosen for (default: the camera distance).
    #[arg(long, conflicts_with = "full_detail", allow_negative_numbers = true)]
    pub lod_distance: Option<f32>,
    /// Draw every leaf and the finest bark whatever the distance.
    #[arg(long)]
    pub full_detail: bool,
    /// Error budget (mean ΔE of 4×4-pixel blocks against full detail, 0.1–100) at this view:
    /// renders are measured to choose the cheapest voxel size, tube tolerance, twig cut-off and
    /// leaf pruning that stay within it, and the level the export would write for this view is
    /// drawn exactly as written.
    #[arg(long, value_name = "DELTA_E", conflicts_with = "full_detail")]
    pub error_budget: Option<f32>,
    /// Leave the leaves' diffuse transmission out (to see what it adds).
    #[arg(long)]
    pub no_transmission: bool,
    /// Pull pruned leaves' shading toward the plant's mean by √λ (contrast correction, Cook et
    /// al. 2007); no effect at full detail or with --error-budget (which draws the fitted level
    /// whole).
    #[arg(long)]
    pub contrast_correction: bool,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
}

/// What `sylva render` reports: enough to render the same picture again.
#[derive(Debug, Serialize)]
pub(crate) struct RenderSummary {
    /// PNG written.
    pub out: String,
    /// Preset file as given.
    pub preset: String,
    /// Preset name.
    pub name: String,
    /// Seed used.
    pub seed: u64,
    /// Image size (px).
    pub width: u32,
    /// Image size (px).
    pub height: u32,
    /// GPU adapter (e.g. "llvmpipe (LLVM 15.0.6, 256 bits)").
    pub adapter: String,
    /// Camera distance (m).
    pub camera_distance_m: f32,
    /// Height the camera looks at (m).
    pub camera_target_height_m: f32,
    /// Camera azimuth (degrees clockwise from north, 0–360).
    pub camera_azimuth_deg: f32,
    /// Camera elevation (degrees).
    pub camera_elevation_deg: f32,
    /// Vertical field of view (degrees).
    pub fov_deg: f32,
    /// Sun elevation (degrees), as given or from place, day and time.
    pub sun_elevation_deg: f64,
    /// Sun azimuth (degrees clockwise from north, 0–360).
    pub sun_azimuth_deg: f64,
    /// Atmospheric turbidity used, 2–10.
    pub turbidity: f64,
    /// What the exposure meter read (EV₁₀₀).
    pub metered_ev100: f32,
    /// Exposure used (EV₁₀₀; higher is darker): metered, dark-adapted and compensated, or fixed.
    pub ev100: f32,
    /// Plant size on screen (px) at the LOD distance: what λ and the bark level are chosen for
    /// (absent with --full-detail).
    pub plant_height_px: Option<f32>,
    /// Kept leaf fraction λ.
    pub kept_fraction: f32,
    /// Leaf cards drawn out of `leaves`.
    pub leaves_drawn: u32,
    /// Leaves on the plant.
    pub leaves: u32,
    /// Bark level drawn (0 = finest).
    pub bark_level: usize,
    /// The impostor was drawn instead (the plant was smaller than `lod.impostor_height_px`).
    pub impostor: bool,
    /// Triangles drawn: the bark level's and two per leaf card (the impostor's quads instead).
    pub triangles: u64,
    /// Grow and mesh time (s).
    pub model_secs: f64,
    /// GPU setup, upload, render and readback time (s).
    pub render_secs: f64,
    /// With --frames: the frames written, and the mean time (s) of one frame's render and
    /// readback (PNG writing left out), what the wind's cost is measured by.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub frames: Option<u32>,
    /// See `frames`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub frame_secs: Option<f64>,
}

/// An angle in degrees as 0–360, with −0 and rounding dust read as 0.
pub(super) fn compass_deg(deg: f64) -> f64 {
    let d = deg.rem_euclid(360.0);
    if d.abs() < 1e-9 || (360.0 - d).abs() < 1e-9 {
        0.0
    } else {
        d
    }
}

/// Most frames one `sylva render --frames` writes.
const MAX_FRAMES: u32 = 3600;

/// The wind the flags ask for, checked (still without --wind).
pub(super) fn wind_settings(a: &RenderArgs) -> Result<crate::model::wind::WindSettings, Failure> {
    let Some(strength) = a.wind else {
        return Ok(Default::default());
    };
    check_range(
        "--wind",
        strength as f64,
        0.0,
        crate::model::wind::bend::MAX_STRENGTH as f64,
    )?;
    check_finite("--wind-direction-deg", a.wind_direction_deg as f64)?;
    check_range("--gust-hz", a.gust_hz as f64, 0.0, 5.0)?;
    check_range("--time-s", a.time_s as f64, -1e6, 1e6)?;
    Ok(crate::model::wind::WindSettings {
        strength,
        direction_rad: a.wind_direction_deg.to_radians(),
        gust_frequency_hz: a.gust_hz,
        time_s: a.time_s,
    })
}

/// Where --frames go.
pub(super) enum FramesOut {
    /// A folder of numbered PNGs.
    Folder(PathBuf),
    /// One looping animated GIF.
    Gif(PathBuf),
}

/// Most pixels of all a GIF's frames together: it is encoded in memory before it is written.
const MAX_GIF_PIXELS: u64 = 400_000_000;

/// With --frames: --fps checked and where the frames go (a folder, made if missing, or a GIF).
pub(super) fn frames_out(a: &RenderArgs) -> Result<Option<(u32, FramesOut)>, Failure> {
    let Some(frames) = a.frames else {
        return Ok(None);
    };
    check_range("--fps", a.fps as f64, 1.0, 240.0)?;
    let ext = a.out.extension().map(|e| e.to_string_lossy().to_ascii_lowercase());
    match ext.as_deref() {
        Some("gif") => {
            let pixels = frames as u64 * a.width as u64 * a.height as u64;
            if pixels > MAX_GIF_PIXELS {
                return Err(Failure::input(format!(
                    "--frames = {frames}: {pixels} pixels of GIF frames at {}×{}, expected at most {MAX_GIF_PIXELS} \
                     (fewer frames or a smaller image; or a folder for numbered PNGs)",
                    a.width, a.height
                )));
            }
            return Ok(Some((frames, FramesOut::Gif(a.out.clone()))));
        }
        Some("png") => {
            return Err(Failure::input(format!(
                "--out = {}: with --frames, expected a folder for the numbered PNGs or a .gif",
                a.out.display()
            )));
        }
        _ => {}
    }
    std::fs::create_dir_all(&a.out)
        .map_err(|e| Failure::input(format!("--out = {}: cannot make the folder: {e}", a.out.display())))?;
    Ok(Some((frames, FramesOut::Folder(a.out.clone()))))
}

/// Camera elevation of a single plant unless given (degrees).
const DEFAULT_ELEVATION_DEG: f32 = 8.0;

/// Camera azimuth unless given (degrees clockwise from north: from the south-south-west).
const DEFAULT_AZIMUTH_DEG: f32 = 200.0;

/// Vertical field of view unless given (degrees).
const DEFAULT_FOV_DEG: f32 = 40.0;

impl RenderArgs {
    /// `--camera-azimuth-deg`, or its default.
    pub(super) fn azimuth_deg(&self) -> f32 {
        self.camera_azimuth_deg.unwrap_or(DEFAULT_AZIMUTH_DEG)
    }

    /// `--fov-deg`, or its default.
    pub(super) fn fov_y_deg(&self) -> f32 {
        self.fov_deg.unwrap_or(DEFAULT_FOV_DEG)
    }

    /// True when any flag places the camera (distance, target, azimuth, elevation).
    pub(super) fn places_camera(&self) -> bool {
        self.camera_distance.is_some()
            || self.camera_target_height.is_some()
            || self.camera_azimuth_deg.is_some()
            || self.camera_elevation_deg.is_some()
    }
}

/// Checks the flags a plant and a scene share; returns the sun's elevation and azimuth (rad).
pub(super) fn check_common(a: &RenderArgs) -> Result<(f64, f64), Failure> {
    if a.frames.is_none() {
        crate::model::sketch::check_png_path("--out", &a.out).map_err(Failure::input)?;
    }
    check_range("--turbidity", a.turbidity, 2.0, 10.0)?;
    check_range("--sun-elevation-deg", a.sun_elevation_deg, -90.0, 90.0)?;
    check_finite("--sun-azimuth-deg", a.sun_azimuth_deg)?;
    let sun = match a.solar_time.sun_angles()? {
        Some((zenith, azimuth)) => (std::f64::consts::FRAC_PI_2 - zenith, azimuth),
        None => (a.sun_elevation_deg.to_radians(), a.sun_azimuth_deg.to_radians()),
    };
    if let Some(z) = a.camera_azimuth_deg {
        check_finite("--camera-azimuth-deg", z as f64)?;
    }
    if let Some(e) = a.camera_elevation_deg {
        check_range("--camera-elevation-deg", e as f64, -89.0, 89.0)?;
    }
    if let Some(f) = a.fov_deg {
        check_range("--fov-deg", f as f64, 1.0, 170.0)?;
    }
    check_range("--exposure-ev", a.exposure_ev as f64, -20.0, 20.0)?;
    if let Some(ev) = a.ev100 {
        check_range("--ev100", ev as f64, -10.0, 25.0)?;
    }
    if let Some(d) = a.camera_distance {
        check_range("--camera-distance", d as f64, 1e-3, 1e6)?;
    }
    if let Some(h) = a.camera_target_height {
        check_range("--camera-target-height", h as f64, 0.0, 1e6)?;
    }
    Ok(sun)
}

/// The camera's height below the ground as an error naming the lowest elevation, if it is.
pub(super) fn check_eye_above_ground(camera: &OrbitCamera, elevation_deg: f32) -> Result<(), Failure> {
    let eye_height_m = camera.eye_m().y;
    if eye_height_m < 0.0 {
        let lowest_deg = (-camera.target_m.y / camera.distance_m)
            .clamp(-1.0, 1.0)
            .asin()
            .to_degrees();
        return Err(Failure::input(format!(
            "--camera-elevation-deg = {elevation_deg}: at {:.2} m from the point it looks at the camera would be {:.2} m below the ground; \
             the lowest elevation at this distance is {lowest_deg:.1}°",
            camera.distance_m, -eye_height_m
        )));
    }
    Ok(())
}

/// Sky and exposure from the flags.
pub(super) fn sky_settings(a: &RenderArgs, sun_elevation_rad: f64, sun_azimuth_rad: f64) -> RenderSettings {
    RenderSettings {
        sky: SkyParams {
            turbidity: a.turbidity,
            sun_elevation_rad,
            sun_azimuth_rad,
        },
        exposure: match a.ev100 {
            Some(ev100) => Exposure::Fixed { ev100 },
            None => Exposure::Metered {
                compensation_ev: a.exposure_ev,
            },
        },
        leaf_transmission: !a.no_transmission,
        leaf_contrast_correction: a.contrast_correction,
        ..RenderSettings::default()
    }
}

/// The still image (`frames` None: one PNG at --out) or the frames `frames` asks for, each
/// drawn by `render_one` with the settings of its time; returns the last frame's decisions and,
/// for frames, the mean render time of one (s).
pub(super) fn render_still_or_frames<T>(
    a: &RenderArgs,
    settings: &RenderSettings,
    frames: Option<(u32, FramesOut)>,
    mut render_one: impl FnMut(&RenderSettings) -> Result<(RgbaImage, T), Failure>,
) -> Result<(T, Option<f64>), Failure> {
    match frames {
        None => {
            let (image, frame) = render_one(settings)?;
            let rgb = image::DynamicImage::ImageRgba8(image).to_rgb8();
            crate::model::sketch::write_png(&rgb, &a.out).map_err(Failure::other)?;
            Ok((frame, None))
        }
        Some((count, out)) => {
            let (frame, secs) = render_frames(a, settings, count, &out, render_one)?;
            Ok((frame, Some(secs)))
        }
    }
}

/// Renders `count` frames 1/--fps s apart from the settings' wind time into `out` (a folder's
/// frame_0000.png, …, or one GIF, written atomically once every frame is in); returns the last
/// frame's decisions and the mean render time (s).
fn render_frames<T>(
    a: &RenderArgs,
    settings: &RenderSettings,
    count: u32,
    out: &FramesOut,
    mut render_one: impl FnMut(&RenderSettings) -> Result<(RgbaImage, T), Failure>,
) -> Result<(T, f64), Failure> {
    let mut last = None;
    let mut render_secs = 0.0;
    let mut gif_bytes = Vec::new();
    let mut gif = match out {
        FramesOut::Gif(_) => {
            let mut encoder = image::codecs::gif::GifEncoder::new_with_speed(&mut gif_bytes, 10);
            encoder
                .set_repeat(image::codecs::gif::Repeat::Infinite)
                .map_err(Failure::other)?;
            Some(encoder)
        }
        FramesOut::Folder(_) => None,
    };
    // GIF keeps delays in whole hundredths of a second: the nearest to 1/--fps (at least one).
    let delay_cs = (100.0 / a.fps).round().max(1.0) as u32;
    let delay = image::Delay::from_numer_denom_ms(10 * delay_cs, 1);
    for k in 0..count {
        let mut s = settings.clone();
        // Times from the frame number (not accumulated), so every frame is the same bits again.
        s.wind.time_s = settings.wind.time_s + k as f32 / a.fps;
        let t = Instant::now();
        let (image, frame) = render_one(&s)?;
        render_secs += t.elapsed().as_secs_f64();
        match (gif.as_mut(), out) {
            (Some(encoder), _) => {
                // Opaque: the sky fills every pixel, and a GIF's one transparent index would cut holes.
                let mut image = image;
                image.pixels_mut().for_each(|p| p.0[3] = 255);
                let frame = image::Frame::from_parts(image, 0, 0, delay);
                encoder.encode_frame(frame).map_err(Failure::other)?;
            }
            (None, FramesOut::Folder(dir)) | (None, FramesOut::Gif(dir)) => {
                let rgb = image::DynamicImage::ImageRgba8(image).to_rgb8();
                crate::model::sketch::write_png(&rgb, &dir.join(format!("frame_{k:04}.png")))
                    .map_err(Failure::other)?;
            }
        }
        last = Some(frame);
    }
    drop(gif);
    if let FramesOut::Gif(path) = out {
        crate::model::atomic_write::write_atomically(path, &gif_bytes)
            .map_err(|(what, e)| Failure::other(format!("{what} failed: {e}: {}", path.display())))?;
    }
    let last = last.ok_or_else(|| Failure::input("--frames = 0: expected 1 to 3600"))?;
    Ok((last, render_secs / count as f64))
}

/// Runs `sylva render --preset` (`--scene` is [`super::render_scene::run`]).
pub(crate) fn run(a: &RenderArgs) -> Result<(), Failure> {
    let (sun_elevation_rad, sun_azimuth_rad) = check_common(a)?;
    let preset_path = a.preset.as_ref().expect("clap requires --preset or --scene");
    let camera_elevation_deg = a.camera_elevation_deg.unwrap_or(DEFAULT_ELEVATION_DEG);
    if let Some(d) = a.lod_distance {
        check_range("--lod-distance", d as f64, 1e-3, 1e7)?;
    }
    let wind = wind_settings(a)?;
    let frames = frames_out(a)?;
    let preset = load_with_overrides(preset_path, None, &a.overrides)?;
    let seed = Seed(a.seed.unwrap_or(preset.seed));
    // The device first: a machine without one fails at once, before any growing.
    let t1 = Instant::now();
    let offscreen = Offscreen::new().map_err(render_failure)?;
    let gpu_setup_secs = t1.elapsed().as_secs_f64();
    let t0 = Instant::now();
    let plant = with_threads(None, || {
        grow(&preset, seed).map(|g| build_plant_mesh(&g.skeleton, &preset, seed, None))
    })?
    .map_err(|e| Failure::input(format!("{e}: {}", preset_path.display())))?;
    let mut plant = plant;
    // The impostor the preset asks for, baked as the export would bake it (drawn below its size).
    crate::model::mesh::plant::add_impostor(&mut plant, &preset, None, &offscreen.impostor_baker())
        .map_err(|e| Failure::other(format!("baking the impostor failed: {e}: {}", preset_path.display())))?;
    let model_secs = t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    let draw = offscreen.upload(&plant, &preset);
    let mut camera = OrbitCamera::framing_box(
        draw.lo_m,
        draw.hi_m,
        a.azimuth_deg().to_radians(),
        camera_elevation_deg.to_radians(),
        a.fov_y_deg().to_radians(),
        a.width as f32 / a.height as f32,
    );
    if let Some(d) = a.camera_distance {
        camera.distance_m = d;
    }
    if let Some(h) = a.camera_target_height {
        camera.target_m.y = h;
    }
    check_eye_above_ground(&camera, camera_elevation_deg)?;
    // With a budget the fitted level is drawn as exported (every leaf of it, no pruning on top).
    let (draw, preset, as_exported) = match a.error_budget {
        None => (draw, preset, false),
        Some(max_delta_e) => {
            check_range("--error-budget", max_delta_e as f64, 0.1, 100.0)?;
            let view = crate::model::lod::ViewSpec {
                distance_m: a.lod_distance.unwrap_or(camera.distance_m),
                screen_height_px: a.height as f32,
                fov_y_rad: camera.fov_y_rad,
            };
            let seeded = crate::model::preset::Preset { seed: seed.0, ..preset };
            let fitted = crate::render::budget::fit(
                &offscreen,
                &seeded,
                crate::render::budget::SceneBudget { view, max_delta_e },
            )
            .map_err(|e| Failure::input(format!("{e}: {}", preset_path.display())))?;
            eprintln!("error budget ΔE {max_delta_e}: {}", fitted.summary());
            // Draw exactly what the export for this view holds: its finest level as written.
            let mesh = build_plant_mesh(&fitted.grown.skeleton, &fitted.preset, seed, fitted.view);
            let mesh = if fitted.view.is_some() {
                mesh.level_as_exported(0)
            } else {
                mesh
            };
            (offscreen.upload(&mesh, &fitted.preset), fitted.preset, true)
        }
    };
    let settings = RenderSettings {
        lod_distance_m: if a.full_detail || as_exported {
            None
        } else {
            Some(a.lod_distance.unwrap_or(camera.distance_m))
        },
        wind,
        ..sky_settings(a, sun_elevation_rad, sun_azimuth_rad)
    };
    let frame_count = frames.as_ref().map(|(n, _)| *n);
    let (frame, frame_secs) = render_still_or_frames(a, &settings, frames, |s| {
        offscreen
            .render(&draw, &camera, a.width, a.height, s)
            .map_err(render_failure)
    })?;
    let summary = RenderSummary {
        out: a.out.display().to_string(),
        preset: preset_path.display().to_string(),
        name: preset.name.clone(),
        seed: seed.0,
        width: a.width,
        height: a.height,
        adapter: offscreen.gpu.adapter_info.name.clone(),
        camera_distance_m: camera.distance_m,
        camera_target_height_m: camera.target_m.y,
        camera_azimuth_deg: compass_deg(a.azimuth_deg() as f64) as f32,
        camera_elevation_deg,
        fov_deg: a.fov_y_deg(),
        sun_elevation_deg: sun_elevation_rad.to_degrees(),
        sun_azimuth_deg: compass_deg(sun_azimuth_rad.to_degrees()),
        turbidity: a.turbidity,
        metered_ev100: frame.lighting.metered_ev100,
        ev100: frame.lighting.ev100,
        plant_height_px: frame
            .lod
            .plant_height_px
            .is_finite()
            .then_some(frame.lod.plant_height_px),
        kept_fraction: frame.lod.kept_fraction,
        leaves_drawn: frame.leaves_drawn,
        leaves: draw.leaf_count,
        bark_level: frame.lod.bark_level,
        impostor: frame.impostor,
        triangles: frame.triangles(&draw),
        model_secs,
        render_secs: gpu_setup_secs + t1.elapsed().as_secs_f64(),
        frames: frame_count,
        frame_secs,
    };
    if a.json {
        println!("{}", serde_json::to_string(&summary).map_err(Failure::other)?);
    } else {
        let s = &summary;
        println!(
            "{} seed {}: {}×{} px on {}; camera {:.1} m at {:.0}°/{:.0}°; sun {:.1}° up at {:.0}°, turbidity {}; \
             EV₁₀₀ {:.1} (metered {:.1}); λ {:.3}: {} of {} leaves, bark level {}, {} triangles; \
             model {:.2} s, render {:.2} s{} → {}",
            s.name,
            s.seed,
            s.width,
            s.height,
            s.adapter,
            s.camera_distance_m,
            s.camera_azimuth_deg,
            s.camera_elevation_deg,
            s.sun_elevation_deg,
            s.sun_azimuth_deg,
            s.turbidity,
            s.ev100,
            s.metered_ev100,
            s.kept_fraction,
            s.leaves_drawn,
            s.leaves,
            s.bark_level,
            s.triangles,
            s.model_secs,
            s.render_secs,
            match (s.frames, s.frame_secs) {
                (Some(n), Some(secs)) => format!(" ({n} frames, {:.1} ms each)", 1000.0 * secs),
                _ => String::new(),
            },
            s.out
        );
    }
    Ok(())
}
