//! Painting growth volumes: a ball brush that adds or erases volume (or obstacles) by stamping
//! spheres along the stroke, on the surface under the cursor (ground, existing volume) or on a
//! plane through the orbit target facing the camera; and the growth-volume panel.

use glam::Vec3;

use super::state::{EditorState, Notice};
use super::viewport::Viewport;
use super::volume_display::{DisplayCache, VolumeDisplay};
use crate::model::environment::brush::{Brush, BrushTarget, Stamp, Stroke, apply};
use crate::model::environment::ray::{PaintOn, Ray, SurfaceHit, pick};
use crate::model::environment::volume::{GrowthVolume, StrokeMode};

/// What a left drag in the viewport does.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Tool {
    /// Orbit, pan, zoom.
    Navigate,
    /// Paint with the brush (its mode adds or erases).
    Brush,
}

/// The brush, its stroke in progress, and the volume display.
pub struct PaintTool {
    /// Current tool.
    pub tool: Tool,
    /// Brush settings.
    pub brush: Brush,
    /// Paint on the surface under the cursor (else on the camera-facing plane).
    pub on_surface: bool,
    /// How the volume is drawn.
    pub display: VolumeDisplay,
    stroke: Option<Stroke>,
    stroke_on: Option<PaintOn>,
    /// The volume as the stroke began: picking against it keeps an Add stroke from climbing its
    /// own fresh stamps toward the camera.
    stroke_volume: Option<GrowthVolume>,
    cache: DisplayCache,
    /// The shape whose fields are shown (index into shapes, then obstacles).
    pub selected: Option<usize>,
}

impl Default for PaintTool {
    fn default() -> Self {
        Self {
            tool: Tool::Navigate,
            brush: Brush {
                radius_m: 0.5,
                strength: 0.5,
                mode: StrokeMode::Add,
                target: BrushTarget::Volume,
            },
            on_surface: true,
            display: VolumeDisplay::Shell,
            stroke: None,
            stroke_on: None,
            stroke_volume: None,
            cache: DisplayCache::default(),
            selected: None,
        }
    }
}

impl PaintTool {
    /// Whether the brush is the current tool.
    pub fn active(&self) -> bool {
        self.tool == Tool::Brush
    }

    /// Whether a brush stroke is in progress.
    pub fn stroking(&self) -> bool {
        self.stroke.is_some()
    }

    /// Brush in `mode` (B: add, E: erase).
    pub fn select_brush(&mut self, mode: StrokeMode) {
        self.tool = Tool::Brush;
        self.brush.mode = mode;
    }

    /// Back to navigating (Esc), ending any stroke.
    pub fn select_navigate(&mut self) {
        self.tool = Tool::Navigate;
        self.end_stroke();
    }

    fn end_stroke(&mut self) {
        self.stroke = None;
        self.stroke_on = None;
        self.stroke_volume = None;
    }

    fn paint_on(&self, viewport: &Viewport) -> PaintOn {
        if self.on_surface {
            PaintOn::Surface
        } else {
            let c = &viewport.camera;
            PaintOn::CameraPlane {
                point_m: c.target_m,
                normal: (c.eye_m() - c.target_m).normalize_or(Vec3::Z),
            }
        }
    }

    /// Where a stamp under the screen point `pos` lands: during a stroke on the stroke's surface
    /// and against the volume as it began (so an Add stroke does not climb its own fresh stamps
    /// toward the camera), else on the current one. The cursor and the stamps use this alike.
    fn hit(&self, viewport: &Viewport, pos: egui::Pos2, state: &EditorState) -> Option<SurfaceHit> {
        let (origin, dir) = viewport.ray(pos)?;
        let ray = Ray::new(origin, dir)?;
        let on = self.stroke_on.unwrap_or_else(|| self.paint_on(viewport));
        let volume = match &self.stroke {
            Some(_) => self.stroke_volume.as_ref(),
            None => state.doc.preset.volume.as_ref(),
        };
        // The ground near the horizon is no place to paint: at most twice the camera distance.
        pick(&ray, &on, volume, 2.0 * viewport.camera.distance_m)
    }

    /// Turns brush drags (and clicks) into stamps; returns whether the pointer was the brush's.
    pub fn handle_input(
        &mut self,
        ui: &egui::Ui,
        response: &egui::Response,
        state: &mut EditorState,
        viewport: &Viewport,
    ) -> bool {
        let primary = egui::PointerButton::Primary;
        // A stroke ends when the button is up, whatever else happened meanwhile (Shift pressed,
        // the tool switched), so regrowth is never held by a stroke nobody is drawing.
        if self.stroke.is_some() && !ui.input(|i| i.pointer.button_down(primary)) && !response.clicked_by(primary) {
            self.end_stroke();
        }
        if self.tool != Tool::Brush || ui.input(|i| i.modifiers.shift) {
            return false;
        }
        let starts = response.drag_started_by(primary) || (response.clicked_by(primary) && self.stroke.is_none());
        if starts {
            // Erasing, or painting obstacles, needs a volume to act on: a fresh empty one would
            // hold nothing, and the plant could not grow at all.
            if state.doc.preset.volume.is_none()
                && !(self.brush.mode == StrokeMode::Add && self.brush.target == BrushTarget::Volume)
            {
                state.notice = Some(Notice::Error(
                    "no growth volume to erase from or to put obstacles in: add a volume first".into(),
                ));
                return true;
            }
            let on = self.paint_on(viewport);
            self.stroke = Some(Stroke::painting_on(self.brush, &on));
            self.stroke_on = Some(on);
            self.stroke_volume = state.doc.preset.volume.clone();
        }
        let pos = ui.input(|i| i.pointer.interact_pos());
        let moving = response.dragged_by(primary) || response.clicked_by(primary) || starts;
        if moving
            && let Some(pos) = pos
            && let Some(hit) = self.hit(viewport, pos, state)
            && let Some(stroke) = self.stroke.as_mut()
        {
            let stamps: Vec<Stamp> = stroke.add(hit);
            if !stamps.is_empty() {
                let volume = state.doc.preset.volume.get_or_insert_with(GrowthVolume::default);
                apply(volume, &stamps);
            }
        }
        if response.drag_stopped_by(primary) || response.clicked_by(primary) {
            self.end_stroke();
        }
        response.dragged_by(primary) || response.clicked_by(primary)
    }

    /// Draws the volume and the brush cursor over the view.
    pub fn overlay(&mut self, ui: &egui::Ui, state: &EditorState, viewport: &Viewport) {
        let painter = ui.painter_at(viewport.rect);
        if let Some(volume) = &state.doc.preset.volume {
            self.cache
                .draw(&painter, viewport, volume, self.display, self.stroke.is_some());
        }
        if self.tool == Tool::Brush
            && let Some(pos) = ui.input(|i| i.pointer.hover_pos())
            && viewport.rect.contains(pos)
            && let Some(hit) = self.hit(viewport, pos, state)
        {
            let clip = viewport.clip_from_world();
            let right = viewport.camera.view_from_world().row(0).truncate();
            let r = self.brush.clamped().radius_m;
            if let (Some(c), Some(e)) = (
                viewport.project(&clip, hit.point_m),
                viewport.project(&clip, hit.point_m + right * r),
            ) {
                let colour = match (self.brush.mode, self.brush.target) {
                    (_, BrushTarget::Obstacle) => egui::Color32::from_rgb(255, 110, 90),
                    (StrokeMode::Add, _) => egui::Color32::from_rgb(140, 220, 255),
                    (StrokeMode::Erase, _) => egui::Color32::from_rgb(255, 220, 120),
                };
                painter.circle_stroke(c, (e - c).length(), egui::Stroke::new(1.5, colour));
                painter.circle_filled(c, 2.0, colour);
            }
        }
    }

    /// The brush and volume panel.
    pub fn tools_ui(&mut self, ui: &mut egui::Ui, state: &mut EditorState) {
        ui.heading("Growth volume");
        ui.horizontal(|ui| {
            if ui
                .selectable_label(self.tool == Tool::Navigate, "Navigate")
                .on_hover_text("Left drag orbits, middle or Shift+drag pans, scroll zooms, F frames the plant (Esc).")
                .clicked()
            {
                self.select_navigate();
            }
            if ui
                .selectable_label(self.tool == Tool::Brush && self.brush.mode == StrokeMode::Add, "Brush")
                .on_hover_text("Paint volume (B). Right drag orbits while painting.")
                .clicked()
            {
                self.select_brush(StrokeMode::Add);
            }
            if ui
                .selectable_label(
                    self.tool == Tool::Brush && self.brush.mode == StrokeMode::Erase,
                    "Erase",
                )
                .on_hover_text("Erase volume (E).")
                .clicked()
            {
                self.select_brush(StrokeMode::Erase);
            }
        });
        ui.horizontal(|ui| {
            ui.radio_value(&mut self.brush.target, BrushTarget::Volume, "volume");
            ui.radio_value(&mut self.brush.target, BrushTarget::Obstacle, "obstacles")
                .on_hover_text("Paint spheres the plant must not grow into (walls, other plants).");
        });
        ui.horizontal(|ui| {
            ui.radio_value(&mut self.on_surface, true, "on surface")
                .on_hover_text("Stamps land on the ground or the volume under the cursor.");
            ui.radio_value(&mut self.on_surface, false, "on view plane")
                .on_hover_text("Stamps land on a plane through the orbit target, facing the camera.");
        });
        ui.add(
            egui::Slider::new(&mut self.brush.radius_m, 0.02..=10.0)
                .logarithmic(true)
                .text("brush radius")
                .suffix(" m"),
        );
        ui.add(egui::Slider::new(&mut self.brush.strength, 0.0..=1.0).text("brush strength"))
            .on_hover_text("How far each stamp builds out of (or digs into) the surface: 0.5 centres the ball on it, 1 puts it whole outside.");
        ui.horizontal(|ui| {
            ui.label("show");
            ui.selectable_value(&mut self.display, VolumeDisplay::Off, "off");
            ui.selectable_value(&mut self.display, VolumeDisplay::Shell, "shell");
            ui.selectable_value(&mut self.display, VolumeDisplay::Markers, "markers");
        });
        let preset = &mut state.doc.preset;
        match &mut preset.volume {
            None => {
                ui.label("No volume: the plant grows unbounded (shadow propagation).");
                if ui.button("Add a volume (sphere)").clicked() {
                    preset.volume = Some(GrowthVolume::sphere(Vec3::new(0.0, 2.5, 0.0), 3.0));
                }
            }
            Some(volume) => {
                ui.label(format!(
                    "{} shapes, {} painted stamps, {} obstacles",
                    volume.shapes.len(),
                    volume.strokes.len(),
                    volume.obstacles.len()
                ));
                super::shapes::shapes_ui(ui, volume, &mut self.selected);
                let mut drop_volume = false;
                ui.horizontal(|ui| {
                    if ui
                        .add_enabled(!volume.strokes.is_empty(), egui::Button::new("Clear strokes"))
                        .clicked()
                    {
                        volume.strokes.clear();
                    }
                    drop_volume = ui.button("Remove volume").clicked();
                });
                if drop_volume {
                    preset.volume = None;
                }
            }
        }
    }
}
