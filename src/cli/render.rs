//! `sylva render`: grow, mesh and render a plant offscreen to PNG (any Vulkan adapter, the
//! lavapipe software driver included).

use std::path::PathBuf;
use std::time::Instant;

use clap::Args;
use serde::Serialize;

use super::Failure;
use super::grow::{load_with_overrides, with_threads};
use crate::model::growth::grow;
use crate::model::mesh::plant::build_plant_mesh;
use crate::model::seed::Seed;
use crate::render::offscreen::Offscreen;
use crate::render::{OrbitCamera, RenderError, RenderSettings};

/// Arguments of `sylva render`.
#[derive(Debug, Args)]
pub struct RenderArgs {
    /// Preset file (RON).
    #[arg(long)]
    pub preset: PathBuf,
    /// Seed (default: the preset's).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Override a preset field, e.g. `--set leaves.transmission=0.5` (repeatable).
    #[arg(long = "set", value_name = "PATH=VALUE")]
    pub overrides: Vec<String>,
    /// Output PNG.
    #[arg(long)]
    pub out: PathBuf,
    /// Image width (px), 16–8192 (4× multisampled: about 40 bytes of GPU memory per pixel).
    #[arg(long, default_value_t = 1280, value_parser = clap::value_parser!(u32).range(16..=8192))]
    pub width: u32,
    /// Image height (px), 16–8192.
    #[arg(long, default_value_t = 720, value_parser = clap::value_parser!(u32).range(16..=8192))]
    pub height: u32,
    /// Camera distance from the plant's centre (m; default: frames the whole plant).
    #[arg(long, allow_negative_numbers = true)]
    pub camera_distance: Option<f32>,
    /// Camera direction from the plant, clockwise from north (degrees).
    #[arg(long, default_value_t = 200.0, allow_negative_numbers = true)]
    pub camera_azimuth_deg: f32,
    /// Camera height above the plant centre's horizon (degrees, −89–89).
    #[arg(long, default_value_t = 8.0, allow_negative_numbers = true)]
    pub camera_elevation_deg: f32,
    /// Vertical field of view (degrees).
    #[arg(long, default_value_t = 40.0)]
    pub fov_deg: f32,
    /// Sun elevation above the horizon (degrees; negative = below it, twilight).
    #[arg(
        long,
        default_value_t = 40.0,
        allow_negative_numbers = true,
        conflicts_with = "latitude_deg"
    )]
    pub sun_elevation_deg: f64,
    /// Sun azimuth, clockwise from north (degrees).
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
    #[arg(long, default_value_t = 3.0)]
    pub turbidity: f64,
    /// Exposure compensation in stops on top of the metered exposure (positive = brighter).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub exposure_ev: f32,
    /// Distance (m) the level of detail is chosen for (default: the camera distance).
    #[arg(long, conflicts_with = "full_detail", allow_negative_numbers = true)]
    pub lod_distance: Option<f32>,
    /// Draw every leaf and the finest bark whatever the distance.
    #[arg(long)]
    pub full_detail: bool,
    /// Leave the leaves' diffuse transmission out (to see what it adds).
    #[arg(long)]
    pub no_transmission: bool,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
}

/// What `sylva render` reports.
#[derive(Debug, Serialize)]
pub struct RenderSummary {
    /// PNG written.
    pub out: String,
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
    /// Sun elevation (degrees), as given or from place, day and time.
    pub sun_elevation_deg: f64,
    /// Sun azimuth (degrees clockwise from north).
    pub sun_azimuth_deg: f64,
    /// Metered exposure value (ISO 100), compensation included.
    pub ev100: f32,
    /// Grow and mesh time (s).
    pub model_secs: f64,
    /// GPU setup, upload, render and readback time (s).
    pub render_secs: f64,
}

/// A renderer error as one line (wgpu's validation reports span several), exit code 2 for sizes
/// and sky settings the user chose, 1 otherwise.
fn render_failure(e: RenderError) -> Failure {
    let input = matches!(e, RenderError::Size { .. } | RenderError::Sky(_));
    let text = e.to_string();
    let line: Vec<&str> = text.lines().map(str::trim).filter(|l| !l.is_empty()).collect();
    let message = line.join("; ");
    if input {
        Failure::input(message)
    } else {
        Failure::other(message)
    }
}

fn check_range(flag: &str, value: f64, lo: f64, hi: f64) -> Result<(), Failure> {
    if !(value >= lo && value <= hi) {
        return Err(Failure::input(format!("{flag} = {value}: expected {lo} to {hi}")));
    }
    Ok(())
}

/// Runs `sylva render`.
pub fn run(a: &RenderArgs) -> Result<(), Failure> {
    super::sketch::check_png_path("--out", &a.out).map_err(Failure::input)?;
    check_range("--turbidity", a.turbidity, 2.0, 10.0)?;
    check_range("--sun-elevation-deg", a.sun_elevation_deg, -90.0, 90.0)?;
    check_range("--sun-azimuth-deg", a.sun_azimuth_deg, -360.0, 360.0)?;
    let (sun_elevation_rad, sun_azimuth_rad) = match a.solar_time.sun_angles()? {
        Some((zenith, azimuth)) => (std::f64::consts::FRAC_PI_2 - zenith, azimuth),
        None => (a.sun_elevation_deg.to_radians(), a.sun_azimuth_deg.to_radians()),
    };
    check_range("--camera-azimuth-deg", a.camera_azimuth_deg as f64, -360.0, 360.0)?;
    check_range("--camera-elevation-deg", a.camera_elevation_deg as f64, -89.0, 89.0)?;
    check_range("--fov-deg", a.fov_deg as f64, 1.0, 170.0)?;
    check_range("--exposure-ev", a.exposure_ev as f64, -20.0, 20.0)?;
    if let Some(d) = a.camera_distance {
        check_range("--camera-distance", d as f64, 1e-3, 1e6)?;
    }
    if let Some(d) = a.lod_distance {
        check_range("--lod-distance", d as f64, 1e-3, 1e7)?;
    }
    let preset = load_with_overrides(&a.preset, None, &a.overrides)?;
    let seed = Seed(a.seed.unwrap_or(preset.seed));
    // The device first: a machine without one fails at once, before any growing.
    let t1 = Instant::now();
    let offscreen = Offscreen::new().map_err(render_failure)?;
    let gpu_setup_secs = t1.elapsed().as_secs_f64();
    let t0 = Instant::now();
    let plant = with_threads(None, || {
        grow(&preset, seed).map(|g| build_plant_mesh(&g.skeleton, &preset, seed, None))
    })?
    .map_err(|e| Failure::input(format!("{e}: {}", a.preset.display())))?;
    let model_secs = t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    let draw = offscreen.upload(&plant, &preset);
    let mut camera = OrbitCamera::framing_box(
        draw.lo_m,
        draw.hi_m,
        a.camera_azimuth_deg.to_radians(),
        a.camera_elevation_deg.to_radians(),
        a.fov_deg.to_radians(),
        a.width as f32 / a.height as f32,
    );
    if let Some(d) = a.camera_distance {
        camera.distance_m = d;
    }
    let eye_height_m = camera.eye_m().y;
    if eye_height_m < 0.0 {
        let lowest_deg = (-camera.target_m.y / camera.distance_m)
            .clamp(-1.0, 1.0)
            .asin()
            .to_degrees();
        return Err(Failure::input(format!(
            "--camera-elevation-deg = {}: at {:.2} m from the plant's centre the camera would be {:.2} m below the ground; \
             the lowest elevation at this distance is {lowest_deg:.1}°",
            a.camera_elevation_deg, camera.distance_m, -eye_height_m
        )));
    }
    let settings = RenderSettings {
        turbidity: a.turbidity,
        sun_elevation_rad,
        sun_azimuth_rad,
        ev_compensation: a.exposure_ev,
        lod_distance_m: if a.full_detail {
            None
        } else {
            Some(a.lod_distance.unwrap_or(camera.distance_m))
        },
        leaf_transmission: !a.no_transmission,
        ..RenderSettings::default()
    };
    let (image, frame) = offscreen
        .render(&draw, &camera, a.width, a.height, &settings)
        .map_err(render_failure)?;
    let rgb = image::DynamicImage::ImageRgba8(image).to_rgb8();
    super::sketch::write_png(&rgb, &a.out).map_err(Failure::other)?;
    let summary = RenderSummary {
        out: a.out.display().to_string(),
        name: preset.name.clone(),
        seed: seed.0,
        width: a.width,
        height: a.height,
        adapter: offscreen.gpu.adapter_info.name.clone(),
        camera_distance_m: camera.distance_m,
        plant_height_px: frame
            .lod
            .plant_height_px
            .is_finite()
            .then_some(frame.lod.plant_height_px),
        kept_fraction: frame.lod.kept_fraction,
        leaves_drawn: frame.leaves_drawn,
        leaves: draw.leaf_count,
        bark_level: frame.lod.bark_level,
        sun_elevation_deg: sun_elevation_rad.to_degrees(),
        sun_azimuth_deg: sun_azimuth_rad.to_degrees(),
        ev100: frame.lighting.ev100,
        model_secs,
        render_secs: gpu_setup_secs + t1.elapsed().as_secs_f64(),
    };
    if a.json {
        println!("{}", serde_json::to_string(&summary).map_err(Failure::other)?);
    } else {
        println!(
            "{} seed {}: {}×{} px on {}, camera {:.1} m, λ {:.3} ({} of {} leaves drawn), bark level {}, EV₁₀₀ {:.1}; model {:.2} s, render {:.2} s → {}",
            summary.name,
            summary.seed,
            summary.width,
            summary.height,
            summary.adapter,
            summary.camera_distance_m,
            summary.kept_fraction,
            summary.leaves_drawn,
            summary.leaves,
            summary.bark_level,
            summary.ev100,
            summary.model_secs,
            summary.render_secs,
            summary.out
        );
    }
    Ok(())
}
