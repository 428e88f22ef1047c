//! The 3D viewport: the renderer of `sylva render` drawn into a texture of our own in an
//! egui_wgpu paint callback's `prepare` (egui's pass has no depth buffer), shown as an egui image,
//! with orbit, pan, zoom and framing. The scene is only re-rendered when something it shows
//! changed; an idle editor costs no GPU time.

use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use egui_wgpu::{CallbackTrait, RenderState};
use glam::{Mat4, Vec3};

use super::upload::{Upload, UploadPoll, uploads_in_background};
use crate::model::mesh::plant::PlantMesh;
use crate::model::preset::Preset;
use crate::model::wind::WindSettings;
use crate::render::renderer::{DEFAULT_SHADOW_MAP_PX, PreparedFrame, scene_clip_from_world};
use crate::render::target::read_texture;
use crate::render::{GpuContext, OrbitCamera, PlantDrawData, PlantRenderer, RenderSettings, RenderTarget};

/// Colour format of the viewport's texture: egui samples textures as gamma-encoded values, so
/// the scene is drawn into a plain `Rgba8Unorm` target and the shaders encode sRGB themselves (an
/// sRGB texture would be decoded to linear on sampling and shown too dark).
pub(crate) const VIEWPORT_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;

/// Default camera angles: from the south-west, a little above.
const DEFAULT_AZIMUTH_RAD: f32 = 200f32.to_radians();
const DEFAULT_ELEVATION_RAD: f32 = 12f32.to_radians();
const DEFAULT_FOV_Y_RAD: f32 = 45f32.to_radians();
/// Steepest the orbit goes (just short of straight down or up, rad).
const MAX_ELEVATION_RAD: f32 = 1.55;
/// Lowest the eye goes above the ground (m): the ground is opaque, so the orbit, pan, zoom and
/// framing never take the camera under it.
const MIN_EYE_HEIGHT_M: f32 = 0.05;

/// What a frame depends on: when it equals the last one, the texture already shows it.
#[derive(Clone, Debug, PartialEq)]
struct FrameKey {
    camera: OrbitCamera,
    settings: RenderSettings,
    draw_version: u64,
    /// The stand drawn instead of the plant (its version), if any.
    stand_version: Option<u64>,
    width: u32,
    height: u32,
}

/// A grown stand the viewport draws instead of the single plant: every plant in scene space.
#[derive(Clone)]
struct StandView {
    draws: Arc<Vec<PlantDrawData>>,
    version: u64,
    ground_half_m: f32,
}

/// Figures of the last stand frame drawn, for the Scene panel.
#[derive(Clone, Debug)]
pub struct StandReport {
    /// Triangles drawn, every plant's level for its distance.
    pub triangles: u64,
    /// Leaf cards drawn.
    pub leaves_drawn: u64,
    /// CPU time of prepare and submit (ms).
    pub encode_ms: f64,
}

/// Figures of the last rendered frame, for the stats panel.
#[derive(Clone, Debug)]
pub struct FrameReport {
    /// What `prepare` decided (λ, leaves drawn, bark level, exposure).
    pub frame: PreparedFrame,
    /// Triangles drawn: the impostor's quads, or the bark level's and two per leaf card.
    pub triangles: u64,
    /// CPU time of prepare and encode (ms).
    pub encode_ms: f64,
    /// Render size (px).
    pub size_px: [u32; 2],
}

/// GPU resources of the viewport.
struct ViewportGpu {
    gpu: GpuContext,
    renderer: Arc<PlantRenderer>,
    egui_renderer: Arc<egui::mutex::RwLock<egui_wgpu::Renderer>>,
    target: Option<Arc<RenderTarget>>,
    texture: Option<egui::TextureId>,
    draw: Option<Arc<PlantDrawData>>,
    draw_version: u64,
    /// The frame the texture holds, written by the callback once it really ran (a frame whose
    /// output is never rendered, as in UI tests, does not count).
    rendered: Arc<Mutex<Option<FrameKey>>>,
    report: Arc<Mutex<Option<Result<FrameReport, String>>>>,
    /// A big plant being uploaded in the background.
    upload: Option<Upload>,
    /// Whether the plant uploaded is a growing preview.
    draw_preview: bool,
    stand: Option<StandView>,
    stand_report: Arc<Mutex<Option<Result<StandReport, String>>>>,
}

/// The range of [`Viewport::resolution_scale`]: the flag, the slider and the renderer use it.
pub(crate) const RESOLUTION_SCALE: std::ops::RangeInclusive<f32> = 0.25..=1.0;

/// Camera, display options and (with a GPU) the renderer.
pub struct Viewport {
    /// The orbit camera.
    pub camera: OrbitCamera,
    /// Choose leaf pruning from the camera's real distance (else from `lod_distance_m`).
    pub lod_from_camera: bool,
    /// Distance (m) the level of detail is chosen for when not from the camera.
    pub lod_distance_m: f32,
    /// Show every leaf and the finest bark regardless of distance.
    pub full_detail: bool,
    /// Ground grid spacing (m), `None` = off.
    pub grid_m: Option<f32>,
    /// Pull pruned leaves' shading toward the mean (contrast correction, Cook et al. 2007).
    pub contrast_correction: bool,
    /// Fraction of the window's pixels rendered (software drivers: 0.5 is 4× faster).
    pub resolution_scale: f32,
    gpu: Option<ViewportGpu>,
    /// Why there is no 3D view, when there is none.
    pub gpu_error: Option<String>,
    framed_for: Option<u64>,
    /// The screen rect of the image last frame (for picking).
    pub rect: egui::Rect,
    /// Last frame's figures.
    pub report: Option<FrameReport>,
    /// Last stand frame's figures.
    pub stand_report: Option<StandReport>,
    /// The camera moved (orbit, pan, zoom) since the view was last shown: the frame drawn then
    /// has [`MOVING_LEAF_SHARE`] of its leaves.
    moved_since_shown: bool,
    /// The wind the view animates (its `time_s` unused: the clock gives it).
    pub wind: WindSettings,
    /// Whether the wind blows: time runs and frames are drawn only while it does.
    pub wind_on: bool,
    /// When the wind was turned on (the animation's time 0).
    wind_clock: Option<Instant>,
}

/// The wind the View panel starts with when turned on: a fresh breeze from the west.
pub(crate) const DEFAULT_WIND: WindSettings = WindSettings {
    strength: 0.4,
    direction_rad: std::f32::consts::FRAC_PI_2,
    gust_frequency_hz: 0.2,
    time_s: 0.0,
};

/// Share of the view's leaves drawn while the camera moves: on a software driver each leaf card
/// costs microseconds, and a mature crown draws ~10⁵ of them, so a moving view draws half (the
/// kept ones grow to keep the crown's leaf area) and the still view is drawn in full after it.
pub(crate) const MOVING_LEAF_SHARE: f32 = 0.5;

/// Share of a stand's leaves drawn while the camera moves: a stand's leaf cards are most of its
/// triangles (the mixed stand draws about 460k at its framing) and a software driver takes
/// seconds over them, so a moving stand draws a quarter.
pub(crate) const STAND_MOVING_LEAF_SHARE: f32 = 0.25;

/// How long after a moving frame the still one is drawn when nothing else asks for a frame (a
/// drag held still sends no events).
pub(crate) const MOVING_HOLD: Duration = Duration::from_millis(250);

impl Viewport {
    /// A viewport drawing with `render_state`'s device; without one, the UI works without a 3D view.
    pub fn new(render_state: Option<&RenderState>) -> Self {
        let mut v = Self {
            camera: OrbitCamera::framing(
                Vec3::new(0.0, 2.0, 0.0),
                3.0,
                DEFAULT_AZIMUTH_RAD,
                DEFAULT_ELEVATION_RAD,
                DEFAULT_FOV_Y_RAD,
            ),
            lod_from_camera: true,
            lod_distance_m: 20.0,
            full_detail: false,
            grid_m: Some(1.0),
            contrast_correction: false,
            resolution_scale: 1.0,
            gpu: None,
            gpu_error: None,
            framed_for: None,
            rect: egui::Rect::NOTHING,
            report: None,
            stand_report: None,
            moved_since_shown: false,
            wind: DEFAULT_WIND,
            wind_on: false,
            wind_clock: None,
        };
        match render_state {
            None => v.gpu_error = Some("no wgpu device: the 3D view is off".into()),
            Some(rs) => {
                let gpu = GpuContext {
                    adapter_info: rs.adapter.get_info(),
                    device: rs.device.clone(),
                    queue: rs.queue.clone(),
                };
                let renderer = PlantRenderer::new(&gpu.device, &gpu.queue, VIEWPORT_FORMAT, DEFAULT_SHADOW_MAP_PX);
                // A software rasteriser pays for every pixel on the CPU: start at half size.
                if gpu.adapter_info.device_type == wgpu::DeviceType::Cpu {
                    v.resolution_scale = 0.5;
                }
                v.gpu = Some(ViewportGpu {
                    gpu,
                    renderer: Arc::new(renderer),
                    egui_renderer: rs.renderer.clone(),
                    target: None,
                    texture: None,
                    draw: None,
                    draw_version: 0,
                    rendered: Arc::new(Mutex::new(None)),
                    report: Arc::new(Mutex::new(None)),
                    upload: None,
                    draw_preview: false,
                    stand: None,
                    stand_report: Arc::new(Mutex::new(None)),
                });
            }
        }
        v
    }

    /// The device the view draws with (a stand's plants are uploaded to it), if any.
    pub fn device(&self) -> Option<wgpu::Device> {
        self.gpu.as_ref().map(|g| g.gpu.device.clone())
    }

    /// The adapter drawing the view ("llvmpipe (LLVM …)" on lavapipe), if any.
    pub fn adapter_name(&self) -> Option<String> {
        self.gpu.as_ref().map(|g| g.gpu.adapter_info.name.clone())
    }

    /// Uploads a newly meshed plant (when `version` is new) and frames it the first time. A big
    /// one is uploaded on a thread ([`super::upload`]) while the plant before stays on screen;
    /// `notify` wakes the UI when it is there. Framing follows growing previews (`preview`) until
    /// the first finished plant, so a tree growing from nothing stays in view.
    pub fn set_plant(
        &mut self,
        mesh: &Arc<PlantMesh>,
        preset: &Preset,
        version: u64,
        preview: bool,
        notify: &Arc<dyn Fn() + Send + Sync>,
    ) {
        self.poll_upload();
        let Some(g) = self.gpu.as_mut() else { return };
        if g.draw_version == version || g.upload.as_ref().is_some_and(|u| u.version == version) {
            return;
        }
        if !uploads_in_background(mesh) {
            g.upload = None;
            let draw = PlantDrawData::new(&g.gpu.device, mesh, preset);
            self.uploaded(draw, version, preview);
            return;
        }
        // One upload at a time: the newest plant is asked for again next frame.
        if g.upload.is_some() {
            return;
        }
        match Upload::start(
            &g.gpu.device,
            g.renderer.clone(),
            mesh.clone(),
            preset.clone(),
            version,
            preview,
            notify.clone(),
        ) {
            Ok(u) => g.upload = Some(u),
            Err(e) => self.gpu_error = Some(e),
        }
    }

    /// Takes a finished background upload.
    fn poll_upload(&mut self) {
        let Some(g) = self.gpu.as_mut() else { return };
        let Some(u) = g.upload.as_ref() else { return };
        match u.poll() {
            UploadPoll::Running => {}
            UploadPoll::Done(draw) => {
                let (version, preview) = (u.version, u.preview);
                g.upload = None;
                self.uploaded(*draw, version, preview);
            }
            UploadPoll::Failed => {
                g.upload = None;
                self.gpu_error = Some("internal error uploading the plant (please report)".into());
            }
        }
    }

    fn uploaded(&mut self, draw: PlantDrawData, version: u64, preview: bool) {
        let Some(g) = self.gpu.as_mut() else { return };
        g.draw = Some(Arc::new(draw));
        g.draw_version = version;
        g.draw_preview = preview;
        if self.framed_for.is_none() {
            self.frame_plant();
            if !preview {
                self.framed_for = Some(version);
            }
        }
    }

    /// Whether the plant uploaded is a growing preview.
    pub fn showing_preview(&self) -> bool {
        self.gpu.as_ref().is_some_and(|g| g.draw_preview)
    }

    /// Whether a plant is being uploaded in the background.
    pub fn uploading(&self) -> bool {
        self.gpu.as_ref().is_some_and(|g| g.upload.is_some())
    }

    /// Version of the plant uploaded (the state's `shown_version` it came from; 0 before any).
    pub fn uploaded_version(&self) -> u64 {
        self.gpu.as_ref().map_or(0, |g| g.draw_version)
    }

    /// Frames the next plant uploaded (after opening another preset).
    pub fn reset_framing(&mut self) {
        self.framed_for = None;
    }

    /// The plant's bounding box (m), when one is uploaded; with a stand shown, the box of all
    /// its plants.
    pub fn plant_bounds_m(&self) -> Option<(Vec3, Vec3)> {
        let g = self.gpu.as_ref()?;
        if let Some(s) = &g.stand {
            let lo = s.draws.iter().fold(Vec3::splat(f32::INFINITY), |a, d| a.min(d.lo_m));
            let hi = s
                .draws
                .iter()
                .fold(Vec3::splat(f32::NEG_INFINITY), |a, d| a.max(d.hi_m));
            return (lo.x <= hi.x).then_some((lo, hi));
        }
        let d = g.draw.as_ref()?;
        Some((d.lo_m, d.hi_m))
    }

    /// Points the camera at the whole plant, or the whole stand (F).
    pub fn frame_plant(&mut self) {
        if let Some((lo, hi)) = self.plant_bounds_m() {
            self.frame_box(lo, hi);
        }
        self.keep_above_ground();
    }

    /// Points the camera at the box `lo`–`hi` (m) from where it looks now.
    pub fn frame_box(&mut self, lo: Vec3, hi: Vec3) {
        let aspect = if self.rect.is_positive() {
            self.rect.aspect_ratio()
        } else {
            16.0 / 9.0
        };
        let c = self.camera;
        self.camera = OrbitCamera::framing_box(lo, hi, c.azimuth_rad, c.elevation_rad, c.fov_y_rad, aspect);
        self.keep_above_ground();
    }

    /// Draws `draws` (a stand's plants in scene space, on a ground square reaching
    /// `ground_half_m`) instead of the single plant; `None` goes back to the plant. The first
    /// stand after [`Self::reset_framing`] is framed.
    pub fn set_stand(&mut self, draws: Option<&Arc<Vec<PlantDrawData>>>, version: u64, ground_half_m: f32) {
        let Some(g) = self.gpu.as_mut() else { return };
        match draws {
            None => {
                if g.stand.take().is_some() {
                    g.invalidate();
                }
            }
            Some(d) => {
                if g.stand.as_ref().is_some_and(|s| s.version == version) {
                    return;
                }
                g.stand = Some(StandView {
                    draws: d.clone(),
                    version,
                    ground_half_m,
                });
                if self.framed_for.is_none() {
                    self.frame_plant();
                    self.framed_for = Some(u64::MAX);
                }
            }
        }
    }

    /// Drops the plant on screen (a scene opens: nothing is drawn until its stand is grown).
    pub fn clear_plant(&mut self) {
        let Some(g) = self.gpu.as_mut() else { return };
        g.draw = None;
        g.draw_version = 0;
        g.upload = None;
        g.invalidate();
    }

    /// Whether a stand is drawn, and its version.
    pub fn stand_version(&self) -> Option<u64> {
        self.gpu.as_ref()?.stand.as_ref().map(|s| s.version)
    }

    /// The camera's eye kept above the ground after every move.
    fn keep_above_ground(&mut self) {
        self.camera.keep_above_ground(0.0, MIN_EYE_HEIGHT_M);
        self.camera.elevation_rad = self.camera.elevation_rad.min(MAX_ELEVATION_RAD);
    }

    /// Orbit by a pointer drag (points).
    pub fn orbit(&mut self, delta: egui::Vec2) {
        self.moved();
        self.camera.azimuth_rad = (self.camera.azimuth_rad - delta.x * 0.008).rem_euclid(std::f32::consts::TAU);
        self.camera.elevation_rad =
            (self.camera.elevation_rad + delta.y * 0.006).clamp(-MAX_ELEVATION_RAD, MAX_ELEVATION_RAD);
        self.keep_above_ground();
    }

    /// Pan the target in the view plane by a pointer drag (points), keeping the point under the
    /// cursor under it.
    pub fn pan(&mut self, delta: egui::Vec2) {
        self.moved();
        let view = self.camera.view_from_world();
        let right = view.row(0).truncate();
        let up = view.row(1).truncate();
        let m_per_point =
            2.0 * self.camera.distance_m * (0.5 * self.camera.fov_y_rad).tan() / self.rect.height().max(1.0);
        self.camera.target_m += (-delta.x * right + delta.y * up) * m_per_point;
        self.keep_above_ground();
    }

    /// Zoom by scroll steps (positive = nearer).
    pub fn zoom(&mut self, steps: f32) {
        self.moved();
        self.camera.distance_m = (self.camera.distance_m * (-steps * 0.0015).exp()).clamp(0.05, 5e4);
        self.keep_above_ground();
    }

    /// Notes a camera move (see [`MOVING_LEAF_SHARE`]). Counted in frames, not seconds: on a
    /// software driver a frame can take longer than any hold would.
    fn moved(&mut self) {
        self.moved_since_shown = true;
    }

    /// Clip from world as the renderer draws it for the current rect.
    pub fn clip_from_world(&self) -> Mat4 {
        let aspect = self.rect.aspect_ratio().max(1e-3);
        if self.gpu.as_ref().is_some_and(|g| g.stand.is_some()) {
            // Picking and overlays use x and y only: any near and far planes do.
            return self.camera.clip_from_world(aspect, 0.1, 1.0e4);
        }
        match self.gpu.as_ref().and_then(|g| g.draw.as_ref()) {
            Some(d) => scene_clip_from_world(&self.camera, d, aspect),
            None => self.camera.clip_from_world(aspect, 5.0, 100.0),
        }
    }

    /// The world-space ray through a screen point: (origin, unit direction).
    pub fn ray(&self, pos: egui::Pos2) -> Option<(Vec3, Vec3)> {
        if !self.rect.is_positive() {
            return None;
        }
        let ndc_x = (pos.x - self.rect.min.x) / self.rect.width() * 2.0 - 1.0;
        let ndc_y = 1.0 - (pos.y - self.rect.min.y) / self.rect.height() * 2.0;
        let inv = self.clip_from_world().inverse();
        let near = inv.project_point3(Vec3::new(ndc_x, ndc_y, 0.0));
        let far = inv.project_point3(Vec3::new(ndc_x, ndc_y, 1.0));
        let dir = (far - near).normalize_or_zero();
        (dir != Vec3::ZERO && near.is_finite()).then_some((self.camera.eye_m(), dir))
    }

    /// A world point on screen (points), `None` behind the camera.
    pub fn project(&self, clip_from_world: &Mat4, p: Vec3) -> Option<egui::Pos2> {
        let c = *clip_from_world * p.extend(1.0);
        if c.w <= 1e-6 {
            return None;
        }
        let ndc = c.truncate() / c.w;
        Some(egui::pos2(
            self.rect.min.x + (ndc.x + 1.0) * 0.5 * self.rect.width(),
            self.rect.min.y + (1.0 - ndc.y) * 0.5 * self.rect.height(),
        ))
    }

    /// The render settings of this view for `sky`-derived `base` settings.
    pub fn settings(&self, mut base: RenderSettings) -> RenderSettings {
        base.lod_distance_m = if self.full_detail {
            None
        } else if self.lod_from_camera {
            Some(self.camera.distance_m)
        } else {
            Some(self.lod_distance_m)
        };
        base.ground_grid_m = self.grid_m;
        // A stand's plants each bend about their own trunk base (the frame uniform's origin).
        base.wind = match self.wind_clock {
            Some(t0) if self.wind_on => WindSettings {
                time_s: t0.elapsed().as_secs_f32(),
                ..self.wind
            },
            _ => WindSettings::default(),
        };
        base.leaf_contrast_correction = self.contrast_correction;
        let stand = self.gpu.as_ref().is_some_and(|g| g.stand.is_some());
        // A stand in wind is a moving picture too, every frame: it draws the moving share of
        // its leaves for as long as the wind blows (a frame of a whole stand takes seconds on a
        // software driver), and all of them again once it stops.
        let stand_in_wind = stand && base.wind.is_on();
        if (self.moved_since_shown || stand_in_wind) && !self.full_detail {
            base.moving_leaf_share = if stand {
                STAND_MOVING_LEAF_SHARE
            } else {
                MOVING_LEAF_SHARE
            };
        }
        base
    }

    /// Lays out the viewport in `rect`: renders the scene when it changed and shows it.
    pub fn show(&mut self, ui: &mut egui::Ui, rect: egui::Rect, settings: RenderSettings) {
        self.rect = rect;
        // This frame, if the camera moved, draws fewer leaves: come back to draw them all once it
        // stops (the next frame without a move).
        if std::mem::take(&mut self.moved_since_shown) {
            ui.ctx().request_repaint_after(MOVING_HOLD);
        }
        // Time runs only while the wind blows: a still view asks for no frames.
        if self.wind_on && self.wind.is_on() {
            self.wind_clock.get_or_insert_with(Instant::now);
            ui.ctx().request_repaint();
        } else {
            self.wind_clock = None;
        }
        let ppp = ui.ctx().pixels_per_point();
        let Some(g) = self.gpu.as_mut() else {
            ui.painter().rect_filled(rect, 0.0, egui::Color32::from_gray(40));
            let text = self.gpu_error.clone().unwrap_or_default();
            ui.painter().text(
                rect.center(),
                egui::Align2::CENTER_CENTER,
                text,
                egui::FontId::proportional(14.0),
                egui::Color32::LIGHT_GRAY,
            );
            return;
        };
        if let Some(r) = g.stand_report.lock().ok().and_then(|mut r| r.take()) {
            match r {
                Ok(r) => {
                    self.stand_report = Some(r);
                    self.gpu_error = None;
                }
                Err(e) => self.gpu_error = Some(e),
            }
        }
        if let Some(r) = g.report.lock().ok().and_then(|mut r| r.take()) {
            match r {
                Ok(r) => {
                    self.report = Some(r);
                    self.gpu_error = None;
                }
                Err(e) => self.gpu_error = Some(e),
            }
        }
        let scale = self
            .resolution_scale
            .clamp(*RESOLUTION_SCALE.start(), *RESOLUTION_SCALE.end())
            * ppp;
        let width = ((rect.width() * scale).round() as u32).clamp(1, 8192);
        let height = ((rect.height() * scale).round() as u32).clamp(1, 8192);
        let resized = g.target.as_ref().is_none_or(|t| t.width != width || t.height != height);
        if resized {
            match RenderTarget::new(&g.gpu.device, width, height, VIEWPORT_FORMAT) {
                Ok(t) => {
                    let mut er = g.egui_renderer.write();
                    match g.texture {
                        Some(id) => er.update_egui_texture_from_wgpu_texture(
                            &g.gpu.device,
                            &t.resolved_view,
                            wgpu::FilterMode::Linear,
                            id,
                        ),
                        None => {
                            g.texture = Some(er.register_native_texture(
                                &g.gpu.device,
                                &t.resolved_view,
                                wgpu::FilterMode::Linear,
                            ))
                        }
                    }
                    g.target = Some(Arc::new(t));
                    g.invalidate();
                }
                Err(e) => self.gpu_error = Some(e.to_string()),
            }
        }
        let (Some(target), Some(texture)) = (g.target.clone(), g.texture) else {
            return;
        };
        if let Some(stand) = g.stand.clone() {
            let key = FrameKey {
                camera: self.camera,
                settings: settings.clone(),
                draw_version: 0,
                stand_version: Some(stand.version),
                width,
                height,
            };
            if !g.rendered.lock().is_ok_and(|r| r.as_ref() == Some(&key)) {
                ui.painter().add(egui_wgpu::Callback::new_paint_callback(
                    rect,
                    StandCallback {
                        key,
                        rendered: g.rendered.clone(),
                        renderer: g.renderer.clone(),
                        stand,
                        target: target.clone(),
                        camera: self.camera,
                        settings,
                        report: g.stand_report.clone(),
                    },
                ));
            }
            ui.painter().image(
                texture,
                rect,
                egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(1.0, 1.0)),
                egui::Color32::WHITE,
            );
            return;
        }
        let Some(draw) = g.draw.clone() else {
            ui.painter().rect_filled(rect, 0.0, egui::Color32::from_gray(40));
            return;
        };
        let key = FrameKey {
            camera: self.camera,
            settings: settings.clone(),
            draw_version: g.draw_version,
            stand_version: None,
            width,
            height,
        };
        let current = g.rendered.lock().is_ok_and(|r| r.as_ref() == Some(&key));
        if !current {
            ui.painter().add(egui_wgpu::Callback::new_paint_callback(
                rect,
                SceneCallback {
                    key,
                    rendered: g.rendered.clone(),
                    renderer: g.renderer.clone(),
                    draw,
                    target,
                    camera: self.camera,
                    settings,
                    report: g.report.clone(),
                },
            ));
        }
        ui.painter().image(
            texture,
            rect,
            egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(1.0, 1.0)),
            egui::Color32::WHITE,
        );
    }

    /// The last rendered image (what the viewport shows) as RGBA8 sRGB.
    pub fn screenshot(&self) -> Result<image::RgbaImage, String> {
        let g = self.gpu.as_ref().ok_or("no 3D view to capture")?;
        let t = g.target.as_ref().ok_or("nothing rendered yet")?;
        let pixels = read_texture(&g.gpu, &t.resolved, 4).map_err(|e| e.to_string())?;
        image::RgbaImage::from_raw(t.width, t.height, pixels).ok_or_else(|| "short screenshot read-back".into())
    }
}

impl FrameReport {
    /// The level drawn, for the stats panel: "impostor (8 triangles)" or "LOD1 (41250 triangles)".
    pub fn level_drawn(&self) -> String {
        if self.frame.impostor {
            format!("impostor ({} triangles)", self.triangles)
        } else {
            format!("LOD{} ({} triangles)", self.frame.lod.bark_level, self.triangles)
        }
    }
}

impl ViewportGpu {
    fn invalidate(&self) {
        if let Ok(mut r) = self.rendered.lock() {
            *r = None;
        }
    }
}

/// Renders the plant into the viewport's own target before egui's pass.
struct SceneCallback {
    key: FrameKey,
    rendered: Arc<Mutex<Option<FrameKey>>>,
    renderer: Arc<PlantRenderer>,
    draw: Arc<PlantDrawData>,
    target: Arc<RenderTarget>,
    camera: OrbitCamera,
    settings: RenderSettings,
    report: Arc<Mutex<Option<Result<FrameReport, String>>>>,
}

impl CallbackTrait for SceneCallback {
    fn prepare(
        &self,
        _device: &wgpu::Device,
        queue: &wgpu::Queue,
        _screen: &egui_wgpu::ScreenDescriptor,
        encoder: &mut wgpu::CommandEncoder,
        _resources: &mut egui_wgpu::CallbackResources,
    ) -> Vec<wgpu::CommandBuffer> {
        let t0 = Instant::now();
        let result = self
            .renderer
            .prepare(
                queue,
                &self.draw,
                &self.camera,
                self.target.aspect(),
                self.target.height,
                &self.settings,
            )
            .map(|frame| {
                self.renderer.encode(encoder, &self.draw, &frame, &self.target);
                FrameReport {
                    triangles: frame.triangles(&self.draw),
                    frame,
                    encode_ms: t0.elapsed().as_secs_f64() * 1e3,
                    size_px: [self.target.width, self.target.height],
                }
            })
            .map_err(|e| e.to_string());
        publish(&self.rendered, &self.key, &self.report, result);
        Vec::new()
    }

    fn paint(
        &self,
        _info: egui::PaintCallbackInfo,
        _pass: &mut wgpu::RenderPass<'static>,
        _resources: &egui_wgpu::CallbackResources,
    ) {
        // The image is drawn by egui's own textured quad right after this callback.
    }
}

/// Renders a stand into the viewport's own target before egui's pass: one shadow map around
/// every plant, each plant's level for its own distance ([`PlantRenderer::prepare_stand`]). Each
/// plant's passes are submitted after its own uniform is written, so this callback submits on
/// the queue itself rather than returning command buffers.
struct StandCallback {
    key: FrameKey,
    rendered: Arc<Mutex<Option<FrameKey>>>,
    renderer: Arc<PlantRenderer>,
    stand: StandView,
    target: Arc<RenderTarget>,
    camera: OrbitCamera,
    settings: RenderSettings,
    report: Arc<Mutex<Option<Result<StandReport, String>>>>,
}

impl CallbackTrait for StandCallback {
    fn prepare(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        _screen: &egui_wgpu::ScreenDescriptor,
        _encoder: &mut wgpu::CommandEncoder,
        _resources: &mut egui_wgpu::CallbackResources,
    ) -> Vec<wgpu::CommandBuffer> {
        let t0 = Instant::now();
        let draws = &self.stand.draws;
        let result = self
            .renderer
            .prepare_stand(
                draws,
                &self.camera,
                self.target.aspect(),
                self.target.height,
                self.stand.ground_half_m,
                &self.settings,
            )
            .map(|frame| {
                self.renderer.submit_stand(device, queue, draws, &frame, &self.target);
                StandReport {
                    triangles: draws.iter().zip(&frame.plants).map(|(d, f)| f.triangles(d)).sum(),
                    leaves_drawn: draws
                        .iter()
                        .zip(&frame.plants)
                        .map(|(d, f)| f.leaves_drawn.min(d.leaf_count) as u64)
                        .sum(),
                    encode_ms: t0.elapsed().as_secs_f64() * 1e3,
                }
            })
            .map_err(|e| e.to_string());
        publish(&self.rendered, &self.key, &self.report, result);
        Vec::new()
    }

    fn paint(
        &self,
        _info: egui::PaintCallbackInfo,
        _pass: &mut wgpu::RenderPass<'static>,
        _resources: &egui_wgpu::CallbackResources,
    ) {
        // The image is drawn by egui's own textured quad right after this callback.
    }
}

/// Records a frame's outcome for the UI thread: the key it was drawn for, once drawn (so it is
/// not drawn again), and its report or error.
fn publish<R>(
    rendered: &Mutex<Option<FrameKey>>,
    key: &FrameKey,
    report: &Mutex<Option<Result<R, String>>>,
    result: Result<R, String>,
) {
    if result.is_ok()
        && let Ok(mut r) = rendered.lock()
    {
        *r = Some(key.clone());
    }
    if let Ok(mut r) = report.lock() {
        *r = Some(result);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_moving_camera_draws_a_share_of_the_leaves_until_it_is_still() {
        let mut v = Viewport::new(None);
        assert_eq!(v.settings(RenderSettings::default()).moving_leaf_share, 1.0, "still");
        let moves: [fn(&mut Viewport); 3] = [
            |v| v.orbit(egui::vec2(3.0, 0.0)),
            |v| v.pan(egui::vec2(1.0, 0.0)),
            |v| v.zoom(1.0),
        ];
        for m in moves {
            m(&mut v);
            assert_eq!(
                v.settings(RenderSettings::default()).moving_leaf_share,
                MOVING_LEAF_SHARE
            );
            v.full_detail = true;
            assert_eq!(
                v.settings(RenderSettings::default()).moving_leaf_share,
                1.0,
                "full detail is every leaf, moving or not"
            );
            v.full_detail = false;
            // Shown once (the moving frame): the next frame without a move has every leaf.
            v.moved_since_shown = false;
            assert_eq!(v.settings(RenderSettings::default()).moving_leaf_share, 1.0);
        }
    }
}
