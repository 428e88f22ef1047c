//! What every sweep measures with: renders of a plant from a fixed camera, the same view without
//! the plant (which pixels the plant covers), and form figures of a skeleton.

use std::time::Instant;

use image::RgbaImage;

use crate::model::image_diff::{ImageDiff, compare};
use crate::model::mesh::CpuMesh;
use crate::model::mesh::plant::PlantMesh;
use crate::model::preset::Preset;
use crate::model::skeleton::Skeleton;
use crate::render::budget::{MEASURE_AZIMUTH_RAD, MEASURE_ELEVATION_RAD};
use crate::render::offscreen::{OFFSCREEN_FORMAT, Offscreen};
use crate::render::renderer::PreparedFrame;
use crate::render::target::MSAA_SAMPLES;
use crate::render::{OrbitCamera, PlantDrawData, RenderError, RenderSettings};

/// The camera every render of a sweep shares: the reference plant's box, from the south-west
/// (the error-budget fit's measuring direction).
pub(super) fn camera_for(draw: &PlantDrawData) -> OrbitCamera {
    OrbitCamera::framing_box(
        draw.lo_m,
        draw.hi_m,
        MEASURE_AZIMUTH_RAD,
        MEASURE_ELEVATION_RAD,
        45f32.to_radians(),
        1.0,
    )
}

/// A square render target and the device that draws it.
pub(super) struct Scene {
    /// The device and renderer.
    pub offscreen: Offscreen,
    /// Image side (px).
    pub size_px: u32,
}

/// A render and its cost.
pub(super) struct Shot {
    /// The image.
    pub image: RgbaImage,
    /// Wall time of the fastest of the timed renders (ms), readback included.
    pub ms: f64,
    /// What the renderer chose (λ, leaves drawn).
    pub frame: PreparedFrame,
}

impl Scene {
    /// A scene of `size_px`² renders with a `shadow_map_px` shadow map.
    pub(super) fn new(size_px: u32, shadow_map_px: u32) -> Result<Self, RenderError> {
        Self::with_samples(size_px, shadow_map_px, MSAA_SAMPLES)
    }

    /// The same drawing `samples` per pixel.
    pub(super) fn with_samples(size_px: u32, shadow_map_px: u32, samples: u32) -> Result<Self, RenderError> {
        Ok(Self {
            offscreen: Offscreen::with_options(OFFSCREEN_FORMAT, shadow_map_px, samples)?,
            size_px,
        })
    }

    /// Uploads `plant`; with `bounds_of`, the draw data takes that plant's box, so near and far
    /// planes, ground and shadow fit (and so the background) are the same for every variant.
    pub(super) fn upload(
        &self,
        plant: &PlantMesh,
        preset: &Preset,
        bounds_of: Option<&PlantDrawData>,
    ) -> PlantDrawData {
        let d = self.offscreen.upload(plant, preset);
        match bounds_of {
            Some(r) => d.with_bounds_of(r),
            None => d,
        }
    }

    /// The same view with nothing in it (sky, ground and no shadow).
    pub(super) fn background(
        &self,
        like: &PlantDrawData,
        plant: &PlantMesh,
        preset: &Preset,
        camera: &OrbitCamera,
    ) -> Result<RgbaImage, RenderError> {
        self.offscreen
            .render_without_plant(plant, preset, like, camera, self.size_px, self.size_px)
    }

    /// What a sweep's variants are measured against, seen from `camera`: the view without the
    /// reference plant (`draw` of `plant`), then the reference drawn with `settings`.
    pub(super) fn baseline(
        &self,
        draw: &PlantDrawData,
        plant: &PlantMesh,
        preset: &Preset,
        camera: &OrbitCamera,
        settings: &RenderSettings,
    ) -> Result<(RgbaImage, RgbaImage), String> {
        let background = self
            .background(draw, plant, preset, camera)
            .map_err(|e| e.to_string())?;
        let reference = self.shot(draw, camera, settings, 1).map_err(|e| e.to_string())?.image;
        Ok((background, reference))
    }

    /// Renders `runs` times (after one untimed warm-up when `runs > 1`) and keeps the fastest.
    pub(super) fn shot(
        &self,
        draw: &PlantDrawData,
        camera: &OrbitCamera,
        settings: &RenderSettings,
        runs: u32,
    ) -> Result<Shot, RenderError> {
        if runs > 1 {
            self.offscreen
                .render(draw, camera, self.size_px, self.size_px, settings)?;
        }
        let mut best: Option<Shot> = None;
        for _ in 0..runs.max(1) {
            let t0 = Instant::now();
            let (image, frame) = self
                .offscreen
                .render(draw, camera, self.size_px, self.size_px, settings)?;
            let ms = t0.elapsed().as_secs_f64() * 1e3;
            if best.as_ref().is_none_or(|b| ms < b.ms) {
                best = Some(Shot { image, ms, frame });
            }
        }
        Ok(best.expect("at least one run"))
    }
}

/// `image` against `reference`, both in front of `background`.
pub(super) fn diff(image: &RgbaImage, reference: &RgbaImage, background: &RgbaImage) -> ImageDiff {
    compare(image, reference, background).expect("renders of one scene share its size")
}

/// Form figures of a grown plant.
#[derive(Clone, Copy, Debug)]
pub(super) struct Form {
    /// Internodes grown.
    pub internodes: f64,
    /// Height (m).
    pub height_m: f64,
    /// Crown width (m).
    pub width_m: f64,
    /// Volume of the 0.25 m cells that hold a node (m³): the space the crown fills.
    pub crown_volume_m3: f64,
}

/// Cell edge of the crown volume (m).
const CROWN_CELL_M: f32 = 0.25;

impl Form {
    /// The figures of `skeleton`.
    pub(super) fn of(skeleton: &Skeleton) -> Self {
        let s = skeleton.stats();
        let mut cells: Vec<(i32, i32, i32)> = skeleton
            .internodes
            .iter()
            .map(|n| {
                let c = (n.tip_plant_m() / CROWN_CELL_M).floor();
                (c.x as i32, c.y as i32, c.z as i32)
            })
            .collect();
        cells.sort_unstable();
        cells.dedup();
        Self {
            internodes: s.internodes as f64,
            height_m: s.height_m as f64,
            width_m: s.crown_width_m as f64,
            crown_volume_m3: cells.len() as f64 * (CROWN_CELL_M as f64).powi(3),
        }
    }

    /// Signed relative differences from `reference`'s figures: height, crown width, crown
    /// volume, internodes (a figure whose reference is 0 counts 1 when it is not 0 itself).
    pub(super) fn relative_errors(&self, reference: &Form) -> [f64; 4] {
        let rel = |a: f64, b: f64| {
            if b == 0.0 { (a != 0.0) as u8 as f64 } else { (a - b) / b }
        };
        [
            rel(self.height_m, reference.height_m),
            rel(self.width_m, reference.width_m),
            rel(self.crown_volume_m3, reference.crown_volume_m3),
            rel(self.internodes, reference.internodes),
        ]
    }

    /// Largest of [`Self::relative_errors`] in size.
    pub(super) fn worst_relative_error(&self, reference: &Form) -> f64 {
        self.relative_errors(reference)
            .into_iter()
            .fold(0.0, |w, e| w.max(e.abs()))
    }
}

/// Bytes a mesh takes in the export's vertex layout (position, normal, tangent, uv: 48 B a
/// vertex) plus 4 B an index.
pub(super) fn mesh_bytes(m: &CpuMesh) -> usize {
    m.positions.len() * 48 + m.indices.len() * 4
}
