//! PlantRenderer: the long-lived pipelines, material textures, shadow map and frame uniform.

use super::bindings::Bindings;
use super::camera::OrbitCamera;
use super::draw_data::PlantDrawData;
use super::frame::FrameUniform;
use super::lighting::{Exposure, Lighting};
use super::pipelines::Pipelines;
use super::shadow::{LightFit, ShadowKey, fit_light};
use super::target::{MSAA_SAMPLES, RenderTarget};
use crate::model::lod::ViewSpec;
use crate::model::lod::pruning::{TRANSITION, ViewLod, area_factor, contrast_factor, mean_leaf_orientation, view_lod};
use crate::model::sky::{SkyError, SkyParams};
use crate::model::wind::WindSettings;
use std::sync::Mutex;

/// What a frame shows besides the plant and camera: sky, exposure, level of detail, material
/// switches for comparisons.
#[derive(Clone, Debug, PartialEq)]
pub struct RenderSettings {
    /// Sky and sun.
    pub sky: SkyParams,
    /// How the exposure is set: metered (with compensation) or fixed.
    pub exposure: Exposure,
    /// Camera distance (m) the level of detail is chosen for; `None` draws full detail.
    pub lod_distance_m: Option<f32>,
    /// Draw the leaves' diffuse transmission (off only to see what it adds).
    pub leaf_transmission: bool,
    /// Draw the sun's disc in the sky.
    pub sun_disc: bool,
    /// Ground albedo (linear RGB).
    pub ground_albedo: [f32; 3],
    /// Spacing (m) of grid lines drawn on the ground (the editor's); `None` draws no grid.
    pub ground_grid_m: Option<f32>,
    /// Draw this kept leaf fraction λ instead of the one the view asks for (the trade-off
    /// report's sweeps); the bark level still follows the view. Clamped to 0–1.
    pub kept_fraction_override: Option<f32>,
    /// Grow the kept leaves so the plant keeps its leaf area (Cook et al. 2007); off only to
    /// measure what that compensation buys.
    pub leaf_area_compensation: bool,
    /// Pull each kept leaf's shading toward the plant's mean by √λ (Cook et al. 2007's contrast
    /// correction); off by default (the trade-off report measures what it does).
    pub leaf_contrast_correction: bool,
    /// Share (0–1] of the leaves the view asks for that are drawn: below 1 while the editor's
    /// camera moves, so orbiting a mature crown stays interactive on a software driver; the
    /// kept leaves grow to keep the crown's leaf area, as for any pruning.
    pub moving_leaf_share: f32,
    /// The wind moving bark and leaves (strength 0, the default, draws the still plant); the
    /// shadows move with it. docs/wind.md.
    pub wind: WindSettings,
}

impl Default for RenderSettings {
    fn default() -> Self {
        Self {
            sky: SkyParams::default(),
            exposure: Exposure::Metered { compensation_ev: 0.0 },
            lod_distance_m: None,
            leaf_transmission: true,
            sun_disc: true,
            // Grass and soil (a typical field albedo of about 0.2).
            ground_albedo: [0.14, 0.18, 0.08],
            ground_grid_m: None,
            kept_fraction_override: None,
            leaf_area_compensation: true,
            leaf_contrast_correction: false,
            moving_leaf_share: 1.0,
            wind: WindSettings::default(),
        }
    }
}

/// What `prepare` decided for a frame, for reports and the encoder.
#[derive(Clone, Debug, PartialEq)]
pub struct PreparedFrame {
    /// Sun, sky ambient and exposure.
    pub lighting: Lighting,
    /// The level of detail drawn.
    pub lod: ViewLod,
    /// Leaf cards drawn (kept plus those shrinking in the transition window).
    pub leaves_drawn: u32,
    /// Factor on the drawn leaves' weighted area that keeps the plant's total leaf area.
    pub leaf_area_factor: f32,
    /// The shadow map's fit.
    pub light: LightFit,
    /// The plant is drawn as its impostor (it is smaller on screen than the impostor's size).
    pub impostor: bool,
    /// The wind's uniform ([`WindSettings::uniform`]): the shadow map is drawn again when it
    /// changes.
    pub wind: [[f32; 4]; 2],
}

impl PreparedFrame {
    /// Triangles this frame draws of `draw`: the impostor's quads when it stands in for the
    /// plant, else the bark level's and two per leaf card drawn.
    pub fn triangles(&self, draw: &PlantDrawData) -> u64 {
        match &draw.impostor {
            Some(i) if self.impostor => (i.quads.index_count / 3) as u64,
            _ => {
                let bark = draw
                    .bark
                    .get(self.lod.bark_level)
                    .and_then(Option::as_ref)
                    .map_or(0, |b| b.index_count / 3);
                bark as u64 + 2 * self.leaves_drawn.min(draw.leaf_count) as u64
            }
        }
    }
}

/// What a stand's frame decided: each plant's level and leaves, the one shadow fit and the
/// ground square (see [`PlantRenderer::prepare_stand`]).
#[derive(Clone, Debug)]
pub struct StandFrame {
    /// Each plant's decisions, in the order of the draws.
    pub plants: Vec<PreparedFrame>,
    /// Each plant's uniform.
    uniforms: Vec<FrameUniform>,
    /// The shadow map's fit around every plant's box.
    pub light: LightFit,
    /// Half the ground square's side (m).
    pub ground_half_m: f32,
    /// The camera's clip from world.
    pub clip_from_world: glam::Mat4,
    /// Sun, sky ambient and exposure.
    pub lighting: Lighting,
}

/// What every plant of a frame shares.
struct SharedView {
    clip_from_world: glam::Mat4,
    light: LightFit,
    ground_half_m: f32,
    target_height_px: u32,
}

/// Texels per shadow-map side unless the caller asks otherwise.
pub const DEFAULT_SHADOW_MAP_PX: u32 = 2048;
/// Normal offset of shadow receivers (texels), with the casters' slope-scaled bias.
pub(crate) const SHADOW_NORMAL_OFFSET_TEXELS: f32 = 1.5;
/// The ground square reaches this many plant radii from the trunk (shadows fall inside it; the
/// sky pass continues the ground beyond it).
pub(crate) const GROUND_RADII: f32 = 12.0;

/// The camera's clip-from-world matrix for `draw` as the renderer uses it (near and far planes
/// around the plant and its ground square).
pub fn scene_clip_from_world(camera: &OrbitCamera, draw: &PlantDrawData, aspect: f32) -> glam::Mat4 {
    camera.clip_from_world(aspect, draw.radius_m, 2.0 * GROUND_RADII * draw.radius_m)
}

/// Pipelines and shared resources; one per device and colour format.
pub struct PlantRenderer {
    format: wgpu::TextureFormat,
    samples: u32,
    bindings: Bindings,
    pipelines: Pipelines,
    /// The last frame's lighting and what it was made from: orbiting the camera or moving the
    /// LOD does not change the sky, so its hemisphere integral (about 0.3 ms) is not redone.
    lighting: Mutex<Option<(LightingKey, Lighting)>>,
    /// What the shadow map holds (`None`: nothing known, draw it).
    shadow: Mutex<Option<ShadowKey>>,
}

/// The settings lighting depends on.
type LightingKey = (SkyParams, Exposure);

/// Draws a mesh in the bark's streams with the pipeline and groups already set.
fn draw_bark_streams(pass: &mut wgpu::RenderPass<'_>, mesh: &super::draw_data::BarkBuffers) {
    for (slot, s) in mesh.streams.iter().enumerate() {
        pass.set_vertex_buffer(slot as u32, s.slice(..));
    }
    pass.set_index_buffer(mesh.indices.slice(..), wgpu::IndexFormat::Uint32);
    pass.draw_indexed(0..mesh.index_count, 0, 0..1);
}

/// A depth attachment cleared to the far plane (or keeping what an earlier pass drew), its
/// result stored or discarded.
fn depth_attachment(view: &wgpu::TextureView, clear: bool, store: bool) -> wgpu::RenderPassDepthStencilAttachment<'_> {
    wgpu::RenderPassDepthStencilAttachment {
        view,
        depth_ops: Some(wgpu::Operations {
            load: if clear {
                wgpu::LoadOp::Clear(1.0)
            } else {
                wgpu::LoadOp::Load
            },
            store: if store {
                wgpu::StoreOp::Store
            } else {
                wgpu::StoreOp::Discard
            },
        }),
        stencil_ops: None,
    }
}

impl PlantRenderer {
    /// Builds every pipeline for colour targets of `format` and a shadow map of
    /// `shadow_map_px`² texels.
    pub fn new(device: &wgpu::Device, queue: &wgpu::Queue, format: wgpu::TextureFormat, shadow_map_px: u32) -> Self {
        Self::with_samples(device, queue, format, shadow_map_px, MSAA_SAMPLES)
    }

    /// The same drawing `samples` per pixel (1, or a count the device supports for `format`;
    /// [`super::offscreen::SUPPORTED_SAMPLES`] are safe everywhere). With one sample leaves are
    /// alpha-tested instead of alpha to coverage.
    pub fn with_samples(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        format: wgpu::TextureFormat,
        shadow_map_px: u32,
        samples: u32,
    ) -> Self {
        let samples = samples.max(1);
        let bindings = Bindings::new(device, queue, shadow_map_px);
        Self {
            format,
            pipelines: Pipelines::new(device, &bindings.layouts, format, samples),
            bindings,
            samples,
            lighting: Mutex::new(None),
            shadow: Mutex::new(None),
        }
    }

    /// Lighting for `settings`, from the cache when the sky and exposure are unchanged.
    fn lighting(&self, settings: &RenderSettings) -> Result<Lighting, SkyError> {
        let key = (settings.sky, settings.exposure);
        let mut cache = self.lighting.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
        if let Some((cached_key, lighting)) = cache.as_ref()
            && *cached_key == key
        {
            return Ok(lighting.clone());
        }
        let lighting = Lighting::new(&key.0, key.1)?;
        *cache = Some((key, lighting.clone()));
        Ok(lighting)
    }

    /// Colour format the pipelines draw into.
    pub fn format(&self) -> wgpu::TextureFormat {
        self.format
    }

    /// Samples per pixel the pipelines draw.
    pub fn samples(&self) -> u32 {
        self.samples
    }

    /// Uploads `draw`'s impostor atlas (its mips are made on the CPU) unless it is there already:
    /// the first frame that draws the impostor does it otherwise. Any thread may call it, so a
    /// caller uploading a plant in the background can take this off its frames.
    pub fn upload_impostor(&self, draw: &PlantDrawData) {
        if let Some(i) = &draw.impostor {
            i.group
                .get_or_init(|| self.bindings.impostor_group(&i.atlas[0], &i.atlas[1]));
        }
    }

    /// Computes lighting, level of detail and the shadow fit for a frame and uploads the uniform.
    pub fn prepare(
        &self,
        queue: &wgpu::Queue,
        draw: &PlantDrawData,
        camera: &OrbitCamera,
        target_aspect: f32,
        target_height_px: u32,
        settings: &RenderSettings,
    ) -> Result<PreparedFrame, SkyError> {
        let lighting = self.lighting(settings)?;
        let light = fit_light(
            lighting.sun_dir,
            draw.centre_m,
            draw.radius_m,
            self.bindings.shadow_map_px,
        );
        let view = SharedView {
            clip_from_world: scene_clip_from_world(camera, draw, target_aspect),
            light,
            ground_half_m: GROUND_RADII * draw.radius_m,
            target_height_px,
        };
        let (uniform, frame) = self.plant_uniform(draw, camera, &view, lighting, settings.lod_distance_m, settings);
        queue.write_buffer(&self.bindings.frame_buffer, 0, bytemuck::bytes_of(&uniform));
        Ok(frame)
    }

    /// Lighting, the union of the plants' boxes for the shadow map and the planes, and each
    /// plant's own level of detail for a stand drawn in one frame: `draws` are already in scene
    /// space (each uploaded from [`crate::model::mesh::plant::PlantMesh::transformed`]), the
    /// ground square reaches at least `ground_half_m` from the origin (further where the plants
    /// stand further out, and as far as one plant's square for the stand's bounding sphere). With `settings.lod_distance_m` set (any value), each plant's level and leaf
    /// fraction follow its own distance from the eye to its box's centre; `None` draws every
    /// plant at full detail. Nothing is uploaded: [`Self::submit_stand`] uploads each plant's
    /// uniform before its passes.
    pub fn prepare_stand(
        &self,
        draws: &[PlantDrawData],
        camera: &OrbitCamera,
        target_aspect: f32,
        target_height_px: u32,
        ground_half_m: f32,
        settings: &RenderSettings,
    ) -> Result<StandFrame, SkyError> {
        let lighting = self.lighting(settings)?;
        let (mut lo, mut hi) = (glam::Vec3::splat(f32::INFINITY), glam::Vec3::splat(f32::NEG_INFINITY));
        for d in draws {
            lo = lo.min(d.lo_m);
            hi = hi.max(d.hi_m);
        }
        if !(lo.x <= hi.x) {
            (lo, hi) = (glam::Vec3::splat(-0.5), glam::Vec3::splat(0.5));
        }
        let (centre_m, radius_m) = ((lo + hi) * 0.5, ((hi - lo) * 0.5).length().max(1e-3));
        let light = fit_light(lighting.sun_dir, centre_m, radius_m, self.bindings.shadow_map_px);
        // As for one plant, the square reaches far enough that the shadows fall on it.
        let ground_half_m = ground_half_m
            .max(lo.x.abs())
            .max(hi.x.abs())
            .max(lo.z.abs())
            .max(hi.z.abs())
            .max(GROUND_RADII * radius_m);
        // The far plane reaches the ground square's far corner from wherever the camera looks.
        let reach_m = (camera.target_m - centre_m).length() + radius_m + std::f32::consts::SQRT_2 * ground_half_m;
        let clip_from_world =
            camera.clip_from_world(target_aspect, radius_m + (camera.target_m - centre_m).length(), reach_m);
        let view = SharedView {
            clip_from_world,
            light,
            ground_half_m,
            target_height_px,
        };
        let eye = camera.eye_m();
        let (uniforms, plants) = draws
            .iter()
            .map(|d| {
                let distance = settings.lod_distance_m.map(|_| (d.centre_m - eye).length().max(1e-3));
                self.plant_uniform(d, camera, &view, lighting.clone(), distance, settings)
            })
            .unzip();
        Ok(StandFrame {
            plants,
            uniforms,
            light,
            ground_half_m,
            clip_from_world,
            lighting,
        })
    }

    /// One plant's uniform and decisions in a view shared by everything in the frame.
    fn plant_uniform(
        &self,
        draw: &PlantDrawData,
        camera: &OrbitCamera,
        view: &SharedView,
        lighting: Lighting,
        lod_distance_m: Option<f32>,
        settings: &RenderSettings,
    ) -> (FrameUniform, PreparedFrame) {
        let lod = match lod_distance_m {
            None => ViewLod::FULL,
            Some(distance_m) => view_lod(
                draw.extent_m,
                &draw.level_heights_px,
                &draw.lod,
                ViewSpec {
                    distance_m,
                    screen_height_px: view.target_height_px as f32,
                    fov_y_rad: camera.fov_y_rad,
                },
            ),
        };
        let mut lod = lod;
        if let Some(lambda) = settings.kept_fraction_override.filter(|l| l.is_finite()) {
            lod.kept_fraction = lambda.clamp(0.0, 1.0);
        } else if settings.moving_leaf_share < 1.0 {
            lod.kept_fraction *= settings.moving_leaf_share.clamp(0.01, 1.0);
        }
        // Below the impostor's size (a view that chooses a level), it stands in for the plant.
        let impostor =
            lod_distance_m.is_some() && draw.impostor.as_ref().is_some_and(|i| lod.plant_height_px < i.below_px);
        if impostor {
            self.upload_impostor(draw);
        }
        let leaves_drawn = if impostor {
            0
        } else {
            lod.leaves_drawn(draw.leaf_count as usize) as u32
        };
        let leaf_area_factor = if settings.leaf_area_compensation {
            area_factor(&draw.leaf_areas_m2, lod.kept_fraction, TRANSITION)
        } else {
            1.0
        };
        let leaf_contrast = if settings.leaf_contrast_correction && lod.kept_fraction < 1.0 {
            let [lit, through, up] = mean_leaf_orientation(
                &draw.leaf_centres_normals,
                &draw.leaf_areas_m2,
                camera.eye_m(),
                lighting.sun_dir,
            );
            [contrast_factor(lod.kept_fraction), lit, through, up]
        } else {
            [1.0, 0.0, 0.0, 0.0]
        };
        let light = view.light;
        let clip_from_world = view.clip_from_world;
        let leaves = &draw.leaf_material;
        let transmission = if settings.leaf_transmission {
            leaves.transmission
        } else {
            0.0
        };
        let v4 = |c: [f32; 3], w: f32| [c[0], c[1], c[2], w];
        let wind = settings.wind.uniform();
        let uniform = FrameUniform {
            clip_from_world: clip_from_world.to_cols_array_2d(),
            world_from_clip: clip_from_world.inverse().to_cols_array_2d(),
            light_clip_from_world: light.clip_from_world.to_cols_array_2d(),
            camera_pos_m: camera.eye_m().extend(lighting.exposure()).to_array(),
            sun_dir: lighting.sun_dir.extend(light.texel_m).to_array(),
            // w: 1 when leaves must be alpha-tested (one sample, no alpha to coverage).
            sun_lux: v4(lighting.sun_lux, if self.samples == 1 { 1.0 } else { 0.0 }),
            sky_lux: v4(lighting.sky_lux, if self.format.is_srgb() { 0.0 } else { 1.0 }),
            ground: v4(settings.ground_albedo, view.ground_half_m),
            leaf_colour: v4(leaves.colour, leaves.alpha_cutoff),
            leaf_transmission: v4(leaves.transmission_colour, transmission),
            bark_colour: v4(draw.bark_colour, SHADOW_NORMAL_OFFSET_TEXELS),
            pruning: [
                lod.kept_fraction,
                TRANSITION,
                draw.leaf_count.max(1) as f32,
                leaf_area_factor,
            ],
            sky: [
                settings.sky.turbidity as f32,
                lighting.sky.twilight() as f32,
                if settings.sun_disc { 1.0 } else { 0.0 },
                settings
                    .ground_grid_m
                    .filter(|g| g.is_finite() && *g > 0.0)
                    .unwrap_or(0.0),
            ],
            leaf_contrast,
            impostor: [
                draw.impostor
                    .as_ref()
                    .filter(|_| impostor)
                    .map_or(0.0, |i| i.views as f32),
                0.0,
                0.0,
                0.0,
            ],
            wind: wind[0],
            wind_direction: wind[1],
            wind_origin: draw.trunk_base_m.extend(0.0).to_array(),
        };
        (
            uniform,
            PreparedFrame {
                lighting,
                lod,
                leaves_drawn,
                leaf_area_factor,
                light,
                impostor,
                wind,
            },
        )
    }

    /// Records the shadow pass (skipped when the map already holds this frame's shadows) and the
    /// main pass (ground, bark, leaves, then the sky behind them) into `target`, for the frame
    /// `prepare` last uploaded: there is one frame uniform, so submit
    /// this frame's commands before preparing the next view. `target` must have the renderer's
    /// colour format.
    pub fn encode(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        draw: &PlantDrawData,
        frame: &PreparedFrame,
        target: &RenderTarget,
    ) {
        self.check_target(target);
        let leaves_drawn = frame.leaves_drawn.min(draw.leaf_count);
        let shadow_key = ShadowKey {
            draw_id: draw.id,
            light_clip_from_world: frame.light.clip_from_world,
            bark_level: frame.lod.bark_level,
            leaves_drawn,
            kept_fraction: frame.lod.kept_fraction,
            leaf_area_factor: frame.leaf_area_factor,
            impostor: frame.impostor,
            wind: frame.wind,
        };
        let shadow_current = {
            let mut held = self.shadow.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
            let current = *held == Some(shadow_key);
            *held = Some(shadow_key);
            current
        };
        if !shadow_current {
            self.encode_shadow(encoder, draw, frame, true);
        }
        self.encode_main(encoder, draw, frame, target, true, true);
    }

    /// Draws a stand prepared by [`Self::prepare_stand`] into `target`: every plant's casters
    /// into the one shadow map, then the ground, every plant and the sky, each plant's passes
    /// submitted after its own uniform is written (queue writes land before the next submit).
    /// The shadow map is left marked unknown.
    pub fn submit_stand(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        draws: &[PlantDrawData],
        frame: &StandFrame,
        target: &RenderTarget,
    ) {
        self.check_target(target);
        self.invalidate_shadow();
        let plants = || draws.iter().zip(&frame.plants).zip(&frame.uniforms).enumerate();
        let n = plants().count();
        for (i, ((draw, prepared), uniform)) in plants() {
            queue.write_buffer(&self.bindings.frame_buffer, 0, bytemuck::bytes_of(uniform));
            let mut encoder = device.create_command_encoder(&Default::default());
            self.encode_shadow(&mut encoder, draw, prepared, i == 0);
            queue.submit([encoder.finish()]);
        }
        for (i, ((draw, prepared), uniform)) in plants() {
            queue.write_buffer(&self.bindings.frame_buffer, 0, bytemuck::bytes_of(uniform));
            let mut encoder = device.create_command_encoder(&Default::default());
            self.encode_main(&mut encoder, draw, prepared, target, i == 0, i + 1 == n);
            queue.submit([encoder.finish()]);
        }
    }

    fn check_target(&self, target: &RenderTarget) {
        assert_eq!(
            target.format, self.format,
            "render target format differs from the renderer's"
        );
        assert_eq!(
            target.samples, self.samples,
            "render target sample count differs from the renderer's"
        );
    }

    /// What `frame` draws of `draw`: the impostor with its group, or the bark level.
    fn drawn<'a>(
        draw: &'a PlantDrawData,
        frame: &PreparedFrame,
    ) -> (
        Option<(&'a super::draw_data::BarkBuffers, &'a wgpu::BindGroup)>,
        Option<&'a super::draw_data::BarkBuffers>,
    ) {
        let impostor = draw
            .impostor
            .as_ref()
            .filter(|_| frame.impostor)
            .and_then(|i| Some((&i.quads, i.group.get()?)));
        let bark = draw
            .bark
            .get(frame.lod.bark_level)
            .and_then(Option::as_ref)
            .filter(|_| !frame.impostor);
        (impostor, bark)
    }

    /// The shadow pass of one plant, clearing the map first or adding to it.
    fn encode_shadow(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        draw: &PlantDrawData,
        frame: &PreparedFrame,
        clear: bool,
    ) {
        let (impostor, bark) = Self::drawn(draw, frame);
        let material = self.bindings.material_group(
            draw.leaf_material.shape,
            draw.leaf_material.alpha_cutoff,
            draw.bark_kind,
        );
        let leaves_drawn = frame.leaves_drawn.min(draw.leaf_count);
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("sun shadow"),
            color_attachments: &[],
            depth_stencil_attachment: Some(depth_attachment(&self.bindings.shadow_view, clear, true)),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_bind_group(0, &self.bindings.frame_group, &[]);
        pass.set_bind_group(1, &material, &[]);
        if let Some(b) = bark {
            pass.set_pipeline(&self.pipelines.bark_shadow);
            draw_bark_streams(&mut pass, b);
        }
        if let Some(leaves) = &draw.leaves {
            pass.set_pipeline(&self.pipelines.leaf_shadow);
            pass.set_vertex_buffer(0, leaves.slice(..));
            pass.draw(0..6, 0..leaves_drawn);
        }
        if let Some((quads, group)) = impostor {
            pass.set_pipeline(&self.pipelines.impostor_shadow);
            pass.set_bind_group(1, group, &[]);
            draw_bark_streams(&mut pass, quads);
        }
    }

    /// The main pass of one plant: the first clears the target and draws the ground, the last
    /// draws the sky and resolves; those between add to what is there.
    fn encode_main(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        draw: &PlantDrawData,
        frame: &PreparedFrame,
        target: &RenderTarget,
        first: bool,
        last: bool,
    ) {
        let (impostor, bark) = Self::drawn(draw, frame);
        let material = self.bindings.material_group(
            draw.leaf_material.shape,
            draw.leaf_material.alpha_cutoff,
            draw.bark_kind,
        );
        let leaves_drawn = frame.leaves_drawn.min(draw.leaf_count);
        let resolve = last && target.samples > 1;
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("main"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: &target.msaa_view,
                depth_slice: None,
                // One sample draws into the resolved texture itself: keep what is drawn.
                resolve_target: resolve.then_some(&target.resolved_view),
                ops: wgpu::Operations {
                    load: if first {
                        wgpu::LoadOp::Clear(wgpu::Color::BLACK)
                    } else {
                        wgpu::LoadOp::Load
                    },
                    store: if resolve {
                        wgpu::StoreOp::Discard
                    } else {
                        wgpu::StoreOp::Store
                    },
                },
            })],
            depth_stencil_attachment: Some(depth_attachment(&target.depth_view, first, !last)),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_bind_group(0, &self.bindings.frame_group, &[]);
        pass.set_bind_group(1, &material, &[]);
        pass.set_bind_group(2, &self.bindings.shadow_group, &[]);
        if first {
            pass.set_pipeline(&self.pipelines.ground);
            pass.draw(0..6, 0..1);
        }
        if let Some(b) = bark {
            pass.set_pipeline(&self.pipelines.bark);
            for (slot, s) in b.streams.iter().enumerate() {
                pass.set_vertex_buffer(slot as u32, s.slice(..));
            }
            pass.set_index_buffer(b.indices.slice(..), wgpu::IndexFormat::Uint32);
            pass.draw_indexed(0..b.index_count, 0, 0..1);
        }
        if let Some(leaves) = &draw.leaves {
            pass.set_pipeline(&self.pipelines.leaves);
            pass.set_vertex_buffer(0, leaves.slice(..));
            pass.draw(0..6, 0..leaves_drawn);
        }
        if let Some((quads, group)) = impostor {
            pass.set_pipeline(&self.pipelines.impostor);
            pass.set_bind_group(1, group, &[]);
            draw_bark_streams(&mut pass, quads);
        }
        if last {
            // Last, at the far plane with a less-or-equal test: only pixels nothing else covered
            // pay for the sky model.
            pass.set_pipeline(&self.pipelines.sky);
            pass.draw(0..3, 0..1);
        }
    }

    /// Forgets what the shadow map holds, so the next frame draws it again (after commands
    /// encoded with [`Self::encode`] were dropped rather than submitted).
    pub fn invalidate_shadow(&self) {
        *self.shadow.lock().unwrap_or_else(|poisoned| poisoned.into_inner()) = None;
    }

    /// Records the raw sky model (x, y, Y kcd/m² per pixel, no disc or ground) into a
    /// single-sampled `Rgba32Float` view, for comparing the WGSL port with the CPU model. Call
    /// `prepare` first: the sky and camera come from the frame uniform.
    pub fn encode_sky_xyy(&self, encoder: &mut wgpu::CommandEncoder, view: &wgpu::TextureView) {
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("sky xyY"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: None,
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_bind_group(0, &self.bindings.frame_group, &[]);
        pass.set_pipeline(&self.pipelines.sky_xyy);
        pass.draw(0..3, 0..1);
    }
}
