//! Headless rendering: a device, a renderer and a target, and an image back in memory.

use super::camera::OrbitCamera;
use super::draw_data::PlantDrawData;
use super::renderer::{DEFAULT_SHADOW_MAP_PX, PlantRenderer, PreparedFrame, RenderSettings, StandFrame};
use super::target::{MSAA_SAMPLES, RenderTarget, check_size, read_texture, readback_target};
use super::{GpuContext, RenderError};
use crate::model::mesh::plant::PlantMesh;
use crate::model::preset::Preset;
use image::RgbaImage;

/// Colour format of offscreen images (the GPU encodes sRGB on write).
pub const OFFSCREEN_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;

/// Samples per pixel an offscreen renderer may draw.
pub const SUPPORTED_SAMPLES: [u32; 2] = [1, 4];

/// A GPU device with a renderer for offscreen images.
pub struct Offscreen {
    /// The device.
    pub gpu: GpuContext,
    /// The renderer.
    pub renderer: PlantRenderer,
    format: wgpu::TextureFormat,
}

impl Offscreen {
    /// Opens a device (a software one is fine) and builds the pipelines for sRGB images.
    pub fn new() -> Result<Self, RenderError> {
        Self::with_format(OFFSCREEN_FORMAT)
    }

    /// The same for another 8-bit RGBA format: `Rgba8Unorm` exercises the shaders' own sRGB
    /// encoding, which a window surface without an sRGB format needs.
    pub fn with_format(format: wgpu::TextureFormat) -> Result<Self, RenderError> {
        Self::with_shadow_map(format, DEFAULT_SHADOW_MAP_PX)
    }

    /// The same with a shadow map of `shadow_map_px`² texels (64 to the device's texture limit).
    pub fn with_shadow_map(format: wgpu::TextureFormat, shadow_map_px: u32) -> Result<Self, RenderError> {
        Self::with_options(format, shadow_map_px, MSAA_SAMPLES)
    }

    /// The same drawing `samples` per pixel: 1 or 4, the counts every WebGPU device supports
    /// for colour targets.
    pub fn with_options(format: wgpu::TextureFormat, shadow_map_px: u32, samples: u32) -> Result<Self, RenderError> {
        if !SUPPORTED_SAMPLES.contains(&samples) {
            return Err(RenderError::Setting(format!(
                "MSAA samples = {samples}: expected one of {SUPPORTED_SAMPLES:?}"
            )));
        }
        let gpu = GpuContext::headless()?;
        check_size(&gpu.device, shadow_map_px.max(64), shadow_map_px.max(64), 4)?;
        let renderer = checked(&gpu, |gpu| {
            Ok(PlantRenderer::with_samples(
                &gpu.device,
                &gpu.queue,
                format,
                shadow_map_px.max(64),
                samples,
            ))
        })?;
        Ok(Self { gpu, renderer, format })
    }

    /// An impostor baker on this renderer's device.
    pub fn impostor_baker(&self) -> super::impostor::ImpostorBaker {
        super::impostor::ImpostorBaker::with_gpu(GpuContext {
            adapter_info: self.gpu.adapter_info.clone(),
            device: self.gpu.device.clone(),
            queue: self.gpu.queue.clone(),
        })
    }

    /// Uploads a meshed plant grown from `preset`.
    pub fn upload(&self, plant: &PlantMesh, preset: &Preset) -> PlantDrawData {
        PlantDrawData::new(&self.gpu.device, plant, preset)
    }

    /// Renders one frame of `width × height` px.
    pub fn render(
        &self,
        draw: &PlantDrawData,
        camera: &OrbitCamera,
        width: u32,
        height: u32,
        settings: &RenderSettings,
    ) -> Result<(RgbaImage, PreparedFrame), RenderError> {
        checked(&self.gpu, |gpu| {
            let target = RenderTarget::with_samples(&gpu.device, width, height, self.format, self.renderer.samples())?;
            let frame = self.prepare(draw, camera, width, height, settings)?;
            let mut encoder = gpu.device.create_command_encoder(&Default::default());
            self.renderer.encode(&mut encoder, draw, &frame, &target);
            gpu.queue.submit([encoder.finish()]);
            let pixels = read_texture(gpu, &target.resolved, 4)?;
            let image = RgbaImage::from_raw(width, height, pixels)
                .ok_or_else(|| RenderError::Readback("short image".into()))?;
            Ok((image, frame))
        })
    }

    /// Renders a stand in one frame of `width × height` px: `draws` in scene space, one shadow
    /// map around all of them, the ground square reaching `ground_half_m` from the origin, each
    /// plant's level of detail from its own distance (see [`PlantRenderer::prepare_stand`]).
    pub fn render_stand(
        &self,
        draws: &[PlantDrawData],
        camera: &OrbitCamera,
        width: u32,
        height: u32,
        ground_half_m: f32,
        settings: &RenderSettings,
    ) -> Result<(RgbaImage, StandFrame), RenderError> {
        if draws.is_empty() {
            return Err(RenderError::Setting("a stand needs at least one plant".into()));
        }
        checked(&self.gpu, |gpu| {
            let target = RenderTarget::with_samples(&gpu.device, width, height, self.format, self.renderer.samples())?;
            let frame = self.renderer.prepare_stand(
                draws,
                camera,
                width as f32 / height as f32,
                height,
                ground_half_m,
                settings,
            )?;
            self.renderer
                .submit_stand(&gpu.device, &gpu.queue, draws, &frame, &target);
            let pixels = read_texture(gpu, &target.resolved, 4)?;
            let image = RgbaImage::from_raw(width, height, pixels)
                .ok_or_else(|| RenderError::Readback("short image".into()))?;
            Ok((image, frame))
        })
    }

    /// The same view as `plant` drawn with `draw` (its bounds, so the same near and far planes,
    /// ground square and shadow fit) with the plant left out: sky and ground, no shadow. Image
    /// comparisons take the pixels that differ from it as the plant's.
    pub fn render_without_plant(
        &self,
        plant: &PlantMesh,
        preset: &Preset,
        draw: &PlantDrawData,
        camera: &OrbitCamera,
        width: u32,
        height: u32,
    ) -> Result<RgbaImage, RenderError> {
        let empty = self.upload(&plant.without_plant(), preset).with_bounds_of(draw);
        let all = RenderSettings {
            lod_distance_m: None,
            ..RenderSettings::default()
        };
        Ok(self.render(&empty, camera, width, height, &all)?.0)
    }

    /// The raw sky model per pixel, `[x, y, Y kcd/m², 1]` row by row, for the camera and sky of
    /// `settings`.
    pub fn render_sky_xyy(
        &self,
        draw: &PlantDrawData,
        camera: &OrbitCamera,
        width: u32,
        height: u32,
        settings: &RenderSettings,
    ) -> Result<Vec<[f32; 4]>, RenderError> {
        checked(&self.gpu, |gpu| {
            check_size(&gpu.device, width, height, 16)?;
            self.prepare(draw, camera, width, height, settings)?;
            let texture = readback_target(&gpu.device, "sky xyY", width, height, wgpu::TextureFormat::Rgba32Float);
            let mut encoder = gpu.device.create_command_encoder(&Default::default());
            self.renderer
                .encode_sky_xyy(&mut encoder, &texture.create_view(&Default::default()));
            gpu.queue.submit([encoder.finish()]);
            let bytes = read_texture(gpu, &texture, 16)?;
            Ok(bytemuck::pod_collect_to_vec::<u8, f32>(&bytes)
                .chunks_exact(4)
                .map(|c| [c[0], c[1], c[2], c[3]])
                .collect())
        })
    }

    fn prepare(
        &self,
        draw: &PlantDrawData,
        camera: &OrbitCamera,
        width: u32,
        height: u32,
        settings: &RenderSettings,
    ) -> Result<PreparedFrame, RenderError> {
        self.renderer
            .prepare(
                &self.gpu.queue,
                draw,
                camera,
                width as f32 / height as f32,
                height,
                settings,
            )
            .map_err(RenderError::from)
    }
}

/// Runs `f` with wgpu's validation and out-of-memory errors captured and returned, not panicked.
fn checked<T>(gpu: &GpuContext, f: impl FnOnce(&GpuContext) -> Result<T, RenderError>) -> Result<T, RenderError> {
    let oom = gpu.device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
    let validation = gpu.device.push_error_scope(wgpu::ErrorFilter::Validation);
    let result = f(gpu);
    let errors = [pollster::block_on(validation.pop()), pollster::block_on(oom.pop())];
    match errors.into_iter().flatten().next() {
        // wgpu's reports span several indented lines; errors here are one line.
        Some(e) => Err(RenderError::Gpu(
            e.to_string()
                .lines()
                .map(str::trim)
                .filter(|l| !l.is_empty())
                .collect::<Vec<_>>()
                .join("; "),
        )),
        None => result,
    }
}
