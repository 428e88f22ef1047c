//! Painting growth volumes: a ball brush that adds or erases volume (or obstacles) by stamping
//! spheres along the stroke, on the surface under the cursor (ground, existing volume) or on a
//! plane through the orbit target facing the camera; shape primitives added, moved and scaled;
//! and the volume drawn over the view as a shell or as markers.

use glam::Vec3;
use serde_json::Value;

use super::state::EditorState;
use super::viewport::Viewport;
use crate::model::environment::brush::{Brush, BrushTarget, PaintOn, Ray, Stamp, Stroke, apply, pick};
use crate::model::environment::volume::{GrowthVolume, Shape, StrokeMode};

/// What a left drag in the viewport does.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Tool {
    /// Orbit, pan, zoom.
    Navigate,
    /// Paint with the brush (its mode adds or erases).
    Brush,
}

/// How the volume is drawn over the view.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VolumeDisplay {
    /// Not drawn.
    Off,
    /// Points on its surface.
    Shell,
    /// Points filling it, like space colonisation's markers.
    Markers,
}

/// Lattice cells along a shape's or stamp's longest side when sampling it for display.
const DISPLAY_CELLS: f32 = 24.0;
/// Most points drawn per list.
const DISPLAY_MAX_POINTS: usize = 40_000;

/// Points sampled from a volume for display, and what they were sampled from.
struct DisplayCache {
    volume: GrowthVolume,
    display: VolumeDisplay,
    inside: Vec<Vec3>,
    obstacles: Vec<Vec3>,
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
    cache: Option<DisplayCache>,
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
            cache: None,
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

    /// Back to navigating (Esc).
    pub fn select_navigate(&mut self) {
        self.tool = Tool::Navigate;
        self.stroke = None;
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

    fn hit(
        &self,
        viewport: &Viewport,
        pos: egui::Pos2,
        on: &PaintOn,
        state: &EditorState,
    ) -> Option<crate::model::environment::brush::SurfaceHit> {
        let (origin, dir) = viewport.ray(pos)?;
        let ray = Ray::new(origin, dir)?;
        pick(&ray, on, state.doc.preset.volume.as_ref(), paint_reach_m(viewport))
    }

    /// Turns brush drags (and clicks) into stamps; returns whether the pointer was the brush's.
    pub fn handle_input(
        &mut self,
        ui: &egui::Ui,
        response: &egui::Response,
        state: &mut EditorState,
        viewport: &Viewport,
    ) -> bool {
        if self.tool != Tool::Brush || ui.input(|i| i.modifiers.shift) {
            return false;
        }
        let primary = egui::PointerButton::Primary;
        if response.drag_started_by(primary) || (response.clicked_by(primary) && self.stroke.is_none()) {
            let on = self.paint_on(viewport);
            self.stroke = Some(Stroke::painting_on(self.brush, &on));
            self.stroke_on = Some(on);
            self.stroke_volume = state.doc.preset.volume.clone();
        }
        let pos = ui.input(|i| i.pointer.interact_pos());
        if let (Some(stroke), Some(on), Some(pos)) = (self.stroke.as_mut(), self.stroke_on, pos)
            && (response.dragged_by(primary) || response.clicked_by(primary) || response.drag_started_by(primary))
        {
            let hit = {
                let (origin, dir) = viewport.ray(pos).unzip();
                origin.zip(dir).and_then(|(o, d)| Ray::new(o, d)).and_then(|ray| {
                    pick(
                        &ray,
                        &on,
                        self.stroke_volume.as_ref(),
                        4.0 * viewport.camera.distance_m + 100.0,
                    )
                })
            };
            if let Some(hit) = hit {
                let stamps: Vec<Stamp> = stroke.add(hit);
                if !stamps.is_empty() {
                    let volume = state.doc.preset.volume.get_or_insert_with(GrowthVolume::default);
                    apply(volume, &stamps);
                }
            }
        }
        if response.drag_stopped_by(primary) || response.clicked_by(primary) {
            self.stroke = None;
            self.stroke_on = None;
            self.stroke_volume = None;
        }
        response.dragged_by(primary) || response.clicked_by(primary)
    }

    /// Draws the volume and the brush cursor over the view.
    pub fn overlay(&mut self, ui: &egui::Ui, state: &EditorState, viewport: &Viewport) {
        let painter = ui.painter_at(viewport.rect);
        let clip = viewport.clip_from_world();
        if let Some(volume) = &state.doc.preset.volume
            && self.display != VolumeDisplay::Off
        {
            let stale = self
                .cache
                .as_ref()
                .is_none_or(|c| &c.volume != volume || c.display != self.display);
            if stale {
                self.cache = Some(sample_display(volume, self.display));
            }
            let c = self.cache.as_ref().expect("just filled");
            let mut mesh = egui::Mesh::default();
            let (inside, obstacle) = match self.display {
                VolumeDisplay::Shell => (
                    egui::Color32::from_rgba_unmultiplied(120, 200, 255, 70),
                    egui::Color32::from_rgba_unmultiplied(255, 90, 70, 90),
                ),
                _ => (
                    egui::Color32::from_rgba_unmultiplied(200, 255, 160, 90),
                    egui::Color32::from_rgba_unmultiplied(255, 90, 70, 90),
                ),
            };
            for (points, colour) in [(&c.inside, inside), (&c.obstacles, obstacle)] {
                for &p in points {
                    if let Some(s) = viewport.project(&clip, p) {
                        mesh.add_colored_rect(egui::Rect::from_center_size(s, egui::vec2(2.5, 2.5)), colour);
                    }
                }
            }
            painter.add(egui::Shape::mesh(mesh));
        }
        if self.tool == Tool::Brush
            && let Some(pos) = ui.input(|i| i.pointer.hover_pos())
            && viewport.rect.contains(pos)
        {
            let on = self.stroke_on.unwrap_or_else(|| self.paint_on(viewport));
            if let Some(hit) = self.hit(viewport, pos, &on, state) {
                let view = viewport.camera.view_from_world();
                let right = view.row(0).truncate();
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
    }

    /// The brush and volume panel.
    pub fn tools_ui(&mut self, ui: &mut egui::Ui, state: &mut EditorState) {
        ui.heading("Growth volume");
        ui.horizontal(|ui| {
            ui.selectable_value(&mut self.tool, Tool::Navigate, "Navigate")
                .on_hover_text("Left drag orbits, middle or Shift+drag pans, scroll zooms, F frames the plant (Esc).");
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
                ui.horizontal_wrapped(|ui| {
                    ui.label("add");
                    for (name, shape) in new_shapes() {
                        if ui.button(name).clicked() {
                            volume.shapes.push(shape);
                            self.selected = Some(volume.shapes.len() - 1);
                        }
                    }
                    if ui.button("obstacle box").clicked() {
                        volume.obstacles.push(Shape::Box {
                            centre_m: Vec3::new(2.0, 1.5, 0.0),
                            half_extents_m: Vec3::new(0.25, 1.5, 2.0),
                        });
                        self.selected = Some(volume.shapes.len() + volume.obstacles.len() - 1);
                    }
                });
                let n_shapes = volume.shapes.len();
                let mut remove = None;
                let all = volume.shapes.iter_mut().chain(volume.obstacles.iter_mut());
                for (k, shape) in all.enumerate() {
                    let name = format!("{}{}", if k >= n_shapes { "obstacle " } else { "" }, shape_name(shape));
                    let open = self.selected == Some(k);
                    ui.horizontal(|ui| {
                        if ui.selectable_label(open, format!("{k}: {name}")).clicked() {
                            self.selected = if open { None } else { Some(k) };
                        }
                        if ui.small_button("remove").clicked() {
                            remove = Some(k);
                        }
                    });
                    if open {
                        ui.indent(k, |ui| edit_shape(ui, shape));
                    }
                }
                if let Some(k) = remove {
                    if k < n_shapes {
                        volume.shapes.remove(k);
                    } else {
                        volume.obstacles.remove(k - n_shapes);
                    }
                    self.selected = None;
                }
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

/// How far from the camera a stamp may land: the ground near the horizon is not a place to paint.
fn paint_reach_m(viewport: &Viewport) -> f32 {
    2.0 * viewport.camera.distance_m
}

fn new_shapes() -> [(&'static str, Shape); 5] {
    let c = Vec3::new(0.0, 2.5, 0.0);
    [
        (
            "sphere",
            Shape::Sphere {
                centre_m: c,
                radius_m: 2.0,
            },
        ),
        (
            "ellipsoid",
            Shape::Ellipsoid {
                centre_m: c,
                radii_m: Vec3::new(2.5, 2.0, 2.5),
            },
        ),
        (
            "box",
            Shape::Box {
                centre_m: c,
                half_extents_m: Vec3::splat(1.5),
            },
        ),
        (
            "cylinder",
            Shape::Cylinder {
                base_centre_m: Vec3::ZERO,
                radius_m: 1.5,
                height_m: 5.0,
            },
        ),
        (
            "cone",
            Shape::Cone {
                base_centre_m: Vec3::ZERO,
                radius_m: 2.0,
                height_m: 6.0,
            },
        ),
    ]
}

fn shape_name(s: &Shape) -> &'static str {
    match s {
        Shape::Sphere { .. } => "sphere",
        Shape::Ellipsoid { .. } => "ellipsoid",
        Shape::Box { .. } => "box",
        Shape::Cylinder { .. } => "cylinder",
        Shape::Cone { .. } => "cone",
    }
}

/// Moves and scales a shape: its position and size fields as drag values, plus ×/÷ 1.25.
fn edit_shape(ui: &mut egui::Ui, shape: &mut Shape) {
    let Ok(Value::Object(mut outer)) = serde_json::to_value(&*shape) else {
        return;
    };
    let Some((variant, Value::Object(fields))) = outer.iter_mut().next() else {
        return;
    };
    let variant = variant.clone();
    let mut changed = false;
    let mut scale = 1.0;
    for (name, v) in fields.iter_mut() {
        let moves = name.contains("centre");
        match v {
            Value::Array(a) => {
                ui.horizontal(|ui| {
                    ui.label(super::panels::label_of(name));
                    for x in a.iter_mut() {
                        let mut f = x.as_f64().unwrap_or(0.0);
                        let mut d = egui::DragValue::new(&mut f).speed(0.02).suffix(" m");
                        if !moves {
                            d = d.range(0.001..=1000.0);
                        }
                        if ui.add(d).changed() {
                            *x = Value::from(f);
                            changed = true;
                        }
                    }
                });
            }
            Value::Number(n) => {
                let mut f = n.as_f64().unwrap_or(0.0);
                ui.horizontal(|ui| {
                    if ui
                        .add(
                            egui::DragValue::new(&mut f)
                                .speed(0.02)
                                .range(0.001..=1000.0)
                                .suffix(" m"),
                        )
                        .changed()
                    {
                        *v = Value::from(f);
                        changed = true;
                    }
                    ui.label(super::panels::label_of(name));
                });
            }
            _ => {}
        }
    }
    ui.horizontal(|ui| {
        if ui.button("scale ×1.25").clicked() {
            scale = 1.25;
        }
        if ui.button("scale ÷1.25").clicked() {
            scale = 0.8;
        }
    });
    if scale != 1.0 {
        for (name, v) in fields.iter_mut() {
            if name.contains("centre") {
                continue;
            }
            match v {
                Value::Array(a) => a
                    .iter_mut()
                    .for_each(|x| *x = Value::from(x.as_f64().unwrap_or(0.0) * scale)),
                Value::Number(n) => *v = Value::from(n.as_f64().unwrap_or(0.0) * scale),
                _ => {}
            }
        }
        changed = true;
    }
    if changed {
        let rebuilt = serde_json::json!({ variant: Value::Object(fields.clone()) });
        if let Ok(s) = serde_json::from_value(rebuilt) {
            *shape = s;
        }
    }
}

/// Samples the volume for display: surface cells (Shell) or all inside cells (Markers, jittered
/// like markers), and the obstacles' surfaces. Each shape and stamp is sampled on a lattice of
/// its own size, so a small stamp far from the rest still shows and a big volume stays cheap.
fn sample_display(volume: &GrowthVolume, display: VolumeDisplay) -> DisplayCache {
    let mut inside = Vec::new();
    let mut obstacles = Vec::new();
    let parts = volume.shapes.iter().map(Shape::bounds_m).chain(
        volume
            .strokes
            .iter()
            .filter(|s| s.mode == StrokeMode::Add)
            .map(|s| (s.centre_m - s.radius_m, s.centre_m + s.radius_m)),
    );
    // Cells no smaller than 1/80 of the whole: overlapping stamps do not pile up points.
    let min_cell = |b: Option<(Vec3, Vec3)>| b.map_or(0.0, |(lo, hi)| (hi - lo).max_element() / 80.0);
    let volume_cell = min_cell(volume.bounds_m());
    for (lo, hi) in parts {
        sample_grid(lo, hi, volume_cell, &mut inside, |p, cell| {
            let d = volume.signed_distance_m(p);
            match display {
                VolumeDisplay::Shell => d <= 0.0 && d > -cell,
                _ => d <= 0.0,
            }
        });
    }
    let obstacle_volume = GrowthVolume {
        shapes: volume.obstacles.clone(),
        ..Default::default()
    };
    let obstacle_cell = min_cell(obstacle_volume.bounds_m());
    for (lo, hi) in volume.obstacles.iter().map(Shape::bounds_m) {
        sample_grid(lo, hi, obstacle_cell, &mut obstacles, |p, cell| {
            let d = obstacle_volume.signed_distance_m(p);
            d <= 0.0 && d > -cell
        });
    }
    DisplayCache {
        volume: volume.clone(),
        display,
        inside,
        obstacles,
    }
}

fn sample_grid(lo: Vec3, hi: Vec3, min_cell_m: f32, out: &mut Vec<Vec3>, keep: impl Fn(Vec3, f32) -> bool) {
    let size = (hi - lo).max(Vec3::splat(1e-3));
    if !size.is_finite() {
        return;
    }
    let cell = (size.max_element() / DISPLAY_CELLS).max(min_cell_m);
    if out.len() >= DISPLAY_MAX_POINTS {
        return;
    }
    let n = (size / cell).ceil().as_uvec3() + 1;
    let mut k = 0u32;
    for ix in 0..n.x {
        for iy in 0..n.y {
            for iz in 0..n.z {
                k = k.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
                let jitter = Vec3::new(
                    (k & 0xff) as f32 / 255.0 - 0.5,
                    ((k >> 8) & 0xff) as f32 / 255.0 - 0.5,
                    ((k >> 16) & 0xff) as f32 / 255.0 - 0.5,
                ) * 0.6;
                let p = lo + (Vec3::new(ix as f32, iy as f32, iz as f32) + jitter) * cell;
                if keep(p, cell) {
                    out.push(p);
                    if out.len() >= DISPLAY_MAX_POINTS {
                        return;
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_display_samples_the_shell_and_the_inside() {
        let mut v = GrowthVolume::sphere(Vec3::new(0.0, 2.5, 0.0), 3.0);
        v.obstacles.push(Shape::Box {
            centre_m: Vec3::new(3.0, 1.0, 0.0),
            half_extents_m: Vec3::splat(0.5),
        });
        let shell = sample_display(&v, VolumeDisplay::Shell);
        let inside = sample_display(&v, VolumeDisplay::Markers);
        assert!(shell.inside.len() > 1000, "{}", shell.inside.len());
        assert!(inside.inside.len() > 3 * shell.inside.len());
        assert!(!shell.obstacles.is_empty());
        for p in &shell.inside {
            let d = v.signed_distance_m(*p);
            assert!(d <= 0.0 && d > -6.0 / DISPLAY_CELLS, "{p} at {d}");
        }
    }
}
