//! The editor window: menu, panels, viewport, status bar, dialogs and shortcuts, on top of
//! [`EditorState`] (all document logic) and [`Viewport`] (all drawing).

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::{Duration, Instant};

use egui::{Key, KeyboardShortcut, Modifiers};

use super::bench::FrameBench;
use super::browser::PresetBrowser;
use super::dialogs::{DialogResult, ExportSettings, FileDialog};
use super::paint::PaintTool;
use super::panels;
use super::scene_doc::{SceneState, is_scene_file};
use super::scene_panel::{self, SceneTool, SceneTools};
use super::state::{EditorState, Notice};
use super::viewport::{RESOLUTION_SCALE, Viewport};
use crate::model::preset::Preset;
use crate::render::{Exposure, RenderSettings};

/// How the editor was started.
#[derive(Clone, Debug, Default)]
pub struct EditorOptions {
    /// Preset to open (`None`: presets/english_oak.ron when present, else the built-in default).
    pub preset: Option<PathBuf>,
    /// Scene file to open instead of a preset (`scenes/*.ron`).
    pub scene: Option<PathBuf>,
    /// Folder the preset browser lists.
    pub presets_dir: PathBuf,
    /// Measure frame times (idle, orbiting, orbiting during a regrowth) and quit, printing a report.
    pub bench_frames: Option<u32>,
    /// Iterations the benchmark's regrowth grows to (`None`: its default).
    pub bench_regrow_iterations: Option<u32>,
    /// Fraction of the viewport's pixels rendered (`None`: 1, or 0.5 on a software adapter).
    pub resolution_scale: Option<f32>,
}

/// A request that must pass the unsaved-changes guard.
#[derive(Clone, Debug, PartialEq)]
enum Guarded {
    Open(PathBuf),
    Quit,
}

/// Frame times of the last frames (ms), for the stats panel.
#[derive(Default)]
struct FrameTimes {
    last: Option<Instant>,
    ms: std::collections::VecDeque<f64>,
}

impl FrameTimes {
    fn tick(&mut self) {
        let now = Instant::now();
        if let Some(t) = self.last.replace(now) {
            self.ms.push_back(now.duration_since(t).as_secs_f64() * 1e3);
            if self.ms.len() > 120 {
                self.ms.pop_front();
            }
        }
    }

    /// Median frame interval while frames follow each other (an idle editor draws nothing, so
    /// gaps of a second or more are waiting, not drawing).
    fn median_ms(&self) -> Option<f64> {
        let recent: Vec<f64> = self.ms.iter().copied().filter(|&ms| ms < 1000.0).collect();
        super::bench::quantile(&recent, 0.5)
    }
}

/// The editor application.
pub struct EditorApp {
    /// Document, history and background jobs.
    pub state: EditorState,
    /// Camera and renderer.
    pub viewport: Viewport,
    /// Brush and volume tools.
    pub paint: PaintTool,
    file_dialog: Option<FileDialog>,
    /// The preset browser of the Open dialog.
    pub browser: PresetBrowser,
    guard: Option<Guarded>,
    /// What the guard's Save was for, when it needed Save as first (an untitled preset).
    after_save_as: Option<Guarded>,
    allow_close: bool,
    notify: Arc<dyn Fn() + Send + Sync>,
    notify_installed: bool,
    frame_times: FrameTimes,
    bench: Option<FrameBench>,
    /// The export dialog's settings.
    pub export: ExportSettings,
    /// The scene being edited, when a scene file is open (the preset document waits behind it).
    pub scene: Option<SceneState>,
    /// The scene tools (select, place, move).
    pub scene_tools: SceneTools,
}

impl EditorApp {
    /// The editor on `state`, drawing with `render_state` when there is one. Workers wake the UI
    /// once the first frame has given the app its egui context.
    pub fn new(render_state: Option<&egui_wgpu::RenderState>, state: EditorState, options: &EditorOptions) -> Self {
        let notify: Arc<dyn Fn() + Send + Sync> = Arc::new(|| {});
        let mut viewport = Viewport::new(render_state);
        if let Some(scale) = options.resolution_scale {
            viewport.resolution_scale = scale.clamp(*RESOLUTION_SCALE.start(), *RESOLUTION_SCALE.end());
        }
        let mut app = Self {
            state,
            viewport,
            paint: PaintTool::default(),
            file_dialog: None,
            browser: PresetBrowser::new(options.presets_dir.clone()),
            guard: None,
            after_save_as: None,
            allow_close: false,
            notify,
            notify_installed: false,
            frame_times: FrameTimes::default(),
            bench: options
                .bench_frames
                .map(|n| FrameBench::new(n, options.bench_regrow_iterations)),
            export: ExportSettings::default(),
            scene: None,
            scene_tools: SceneTools::new(options.presets_dir.clone()),
        };
        if let Some(scene) = &options.scene {
            let _ = app.open_now(scene);
        }
        app
    }

    /// Whether the open document (the scene when one is open, else the preset) has unsaved
    /// changes.
    pub fn is_dirty(&self) -> bool {
        match &self.scene {
            Some(s) => s.is_dirty(),
            None => self.state.is_dirty(),
        }
    }

    /// Opens `path` (a preset or a scene file) if nothing unsaved would be lost, else asks first.
    pub fn request_open(&mut self, path: PathBuf) {
        if self.is_dirty() {
            self.guard = Some(Guarded::Open(path));
        } else {
            let _ = self.open_now(&path);
        }
    }

    /// Opens a scene file in place of the document; on failure nothing changes.
    fn open_scene(&mut self, path: &Path) -> Result<(), String> {
        let mut scene = SceneState::open(path)?;
        scene.set_notify(self.notify.clone());
        scene.set_device(self.viewport.device());
        // The preset behind the scene need not grow while it is not shown.
        self.state.cancel_growth();
        self.viewport.set_stand(None, 0, 0.0);
        self.viewport.clear_plant();
        self.viewport.reset_framing();
        let h = scene.doc.ground_half_size_m;
        self.viewport
            .frame_box(glam::Vec3::new(-h, 0.0, -h), glam::Vec3::new(h, 0.5 * h, h));
        self.scene = Some(scene);
        self.scene_tools.tool = SceneTool::Select;
        Ok(())
    }

    fn open_now(&mut self, path: &Path) -> Result<(), String> {
        let opened = if is_scene_file(path) {
            self.open_scene(path)
        } else {
            self.state.open_in_place(path, self.notify.clone()).map(|()| {
                self.scene = None;
                self.viewport.set_stand(None, 0, 0.0);
            })
        };
        match &opened {
            Ok(()) => {
                self.viewport.reset_framing();
                self.state.notice = Some(Notice::Info(format!("opened {}", path.display())));
            }
            Err(e) => self.state.notice = Some(Notice::Error(e.clone())),
        }
        opened
    }

    /// The sky and light settings of the document as the renderer takes them.
    fn render_settings(&self) -> RenderSettings {
        let sky = &self.state.doc.sky;
        self.viewport.settings(RenderSettings {
            sky: sky.sky,
            exposure: Exposure::Metered {
                compensation_ev: sky.exposure_compensation_ev,
            },
            leaf_transmission: sky.leaf_transmission,
            sun_disc: sky.sun_disc,
            ..RenderSettings::default()
        })
    }

    /// One frame of the whole UI.
    pub fn ui(&mut self, ui: &mut egui::Ui) {
        let started = Instant::now();
        let ctx = ui.ctx().clone();
        if !self.notify_installed {
            let repaint = ctx.clone();
            self.notify = Arc::new(move || repaint.request_repaint());
            self.state.set_notify(self.notify.clone());
            if let Some(s) = self.scene.as_mut() {
                s.set_notify(self.notify.clone());
            }
            self.notify_installed = true;
        }
        self.frame_times.tick();
        self.shortcuts(&ctx);
        self.close_guard(&ctx);
        if let Some(scene) = self.scene.as_mut() {
            // A drag (a field's value or the Move tool) regrows once, when it ends.
            let held = std::mem::replace(&mut scene.hold_regrowth, ctx.input(|i| i.pointer.any_down()));
            if held && !scene.hold_regrowth {
                ctx.request_repaint();
            }
            scene.update();
            if let Some(done) = scene.export_done.take() {
                self.state.notice = Some(match done {
                    Ok(t) => Notice::Info(t),
                    Err(e) => Notice::Error(format!("export failed: {e}")),
                });
            }
            let version = scene.grown_version;
            if let Some(draws) = &scene.draws {
                self.viewport
                    .set_stand(Some(draws), version, scene.doc.ground_half_size_m);
            }
        } else {
            self.state.update();
        }
        if self.scene.is_none()
            && let Some(shown) = &self.state.shown
        {
            let version = self.state.shown_version;
            self.viewport
                .set_plant(&shown.mesh, &shown.preset, version, shown.preview, &self.notify);
        }

        egui::Panel::top("menu").show(ui, |ui| self.menu_bar(ui));
        egui::Panel::bottom("status").show(ui, |ui| self.status_bar(ui));
        egui::Panel::left("parameters")
            .resizable(true)
            .default_size(340.0)
            .show(ui, |ui| {
                egui::ScrollArea::vertical().show(ui, |ui| match self.scene.as_mut() {
                    Some(scene) => {
                        if let Some(e) = scene_panel::scene_panel(ui, scene, &mut self.scene_tools, &self.viewport) {
                            self.state.notice = Some(Notice::Error(e));
                        }
                    }
                    None => panels::parameters(ui, &mut self.state),
                });
            });
        egui::Panel::right("tools")
            .resizable(true)
            .default_size(300.0)
            .show(ui, |ui| {
                egui::ScrollArea::vertical().show(ui, |ui| {
                    if self.scene.is_none() {
                        self.paint.tools_ui(ui, &mut self.state);
                        ui.separator();
                    }
                    panels::view_panel(ui, &mut self.viewport);
                    if self.scene.is_none() {
                        ui.separator();
                        panels::stats(ui, &self.state, &self.viewport, self.frame_times.median_ms());
                    }
                });
            });
        egui::CentralPanel::default()
            .frame(egui::Frame::NONE)
            .show(ui, |ui| self.central(ui));
        self.dialogs(&ctx);
        let held = std::mem::replace(&mut self.state.hold_regrowth, self.paint.stroking());
        if held && !self.state.hold_regrowth {
            // The stroke ended in this frame: regrow on the next one without waiting for input.
            ctx.request_repaint();
        }

        // Edits become one undo step once no drag is in progress and no text field is being
        // typed in (a slider drag, a stroke or a typed value is one step).
        let busy = ctx.input(|i| i.pointer.any_down()) || ctx.egui_wants_keyboard_input();
        if !busy {
            match self.scene.as_mut() {
                Some(s) => {
                    s.commit();
                }
                None => {
                    self.state.commit();
                }
            }
        }
        if self
            .scene
            .as_ref()
            .is_some_and(|s| s.growth_progress().is_some() || s.exporting())
            || self.state.growth_progress().is_some()
            || self.state.meshing()
            || self.state.exporting()
            || self.viewport.uploading()
        {
            ctx.request_repaint_after(Duration::from_millis(100));
        }
        let ui_ms = started.elapsed().as_secs_f64() * 1e3;
        self.run_bench(&ctx, ui_ms);
    }

    fn central(&mut self, ui: &mut egui::Ui) {
        let rect = ui.available_rect_before_wrap();
        let response = ui.allocate_rect(rect, egui::Sense::click_and_drag());
        if let Some(scene) = self.scene.as_mut() {
            let outcome = scene_panel::handle_input(&response, scene, &self.scene_tools, &self.viewport);
            match outcome.said {
                Some(Ok(t)) => self.state.notice = Some(Notice::Info(t)),
                Some(Err(e)) => self.state.notice = Some(Notice::Error(e)),
                None => {}
            }
            navigate(ui, &response, &mut self.viewport, outcome.drags);
            let settings = self.render_settings();
            self.viewport.show(ui, rect, settings);
            if let Some(scene) = &self.scene {
                scene_panel::overlay(ui, scene, &self.viewport);
                if let (Some(p), Some(t)) = (scene.growth_progress(), scene.progress_text()) {
                    let bar =
                        egui::Rect::from_min_size(rect.left_top() + egui::vec2(12.0, 12.0), egui::vec2(300.0, 22.0));
                    ui.put(
                        bar,
                        egui::ProgressBar::new(p)
                            .text(format!("growing the stand… {t}"))
                            .animate(true),
                    );
                }
            }
            return;
        }
        let painting = self.paint.handle_input(ui, &response, &mut self.state, &self.viewport);
        if !painting {
            navigate(ui, &response, &mut self.viewport, self.paint.active());
        }
        let settings = self.render_settings();
        self.viewport.show(ui, rect, settings);
        self.paint.overlay(ui, &self.state, &self.viewport);
        if let Some(p) = self.state.growth_progress() {
            let bar = egui::Rect::from_min_size(rect.left_top() + egui::vec2(12.0, 12.0), egui::vec2(260.0, 22.0));
            ui.put(
                bar,
                egui::ProgressBar::new(p)
                    .text(format!("growing… {:.0}%", 100.0 * p))
                    .animate(true),
            );
        }
    }

    fn menu_bar(&mut self, ui: &mut egui::Ui) {
        egui::MenuBar::new().ui(ui, |ui| {
            ui.menu_button("File", |ui| {
                if ui.button("Open…  (Ctrl+O)").clicked() {
                    self.file_dialog = Some(FileDialog::open(&self.browser));
                }
                if ui.button("Save  (Ctrl+S)").clicked() {
                    self.save();
                }
                if ui.button("Save as…").clicked() {
                    let current = self.scene.as_ref().map(|s| s.path.clone()).or(self.state.path.clone());
                    self.file_dialog = Some(FileDialog::save_as(current.as_deref(), &self.browser));
                }
                ui.separator();
                if ui.button("Export glTF…").clicked() {
                    self.file_dialog = Some(FileDialog::export(self.state.path.as_deref()));
                }
                if ui.button("Screenshot PNG…").clicked() {
                    self.file_dialog = Some(FileDialog::screenshot(self.state.path.as_deref()));
                }
                ui.separator();
                if ui.button("Quit").clicked() {
                    self.request_quit(ui.ctx());
                }
            });
            ui.menu_button("Edit", |ui| {
                let (can_undo, can_redo) = match &self.scene {
                    Some(s) => s.can_undo_redo(),
                    None => self.state.can_undo_redo(),
                };
                if ui.add_enabled(can_undo, egui::Button::new("Undo  (Ctrl+Z)")).clicked() {
                    self.undo();
                }
                if ui
                    .add_enabled(can_redo, egui::Button::new("Redo  (Ctrl+Shift+Z / Ctrl+Y)"))
                    .clicked()
                {
                    self.redo();
                }
            });
            ui.menu_button("View", |ui| {
                if ui.button("Frame plant  (F)").clicked() {
                    self.viewport.frame_plant();
                }
            });
            ui.separator();
            let name = match &self.scene {
                Some(s) => format!("scene {}", s.path.display()),
                None => self
                    .state
                    .path
                    .as_ref()
                    .map(|p| p.display().to_string())
                    .unwrap_or_else(|| "unsaved preset".into()),
            };
            let dirty = if self.is_dirty() { " •" } else { "" };
            ui.label(format!("{}{dirty}", name));
        });
    }

    fn status_bar(&mut self, ui: &mut egui::Ui) {
        ui.horizontal(|ui| {
            if let Some(scene) = self.scene.as_mut() {
                if let (Some(p), Some(t)) = (scene.growth_progress(), scene.progress_text()) {
                    ui.add(egui::ProgressBar::new(p).desired_width(160.0).text(t));
                    if ui.button("Cancel growth").clicked() {
                        scene.cancel_growth();
                    }
                }
                if let Some(e) = &scene.growth_error {
                    ui.colored_label(egui::Color32::from_rgb(255, 110, 90), format!("growth: {e}"));
                }
                if !scene.problems.is_empty() {
                    ui.colored_label(egui::Color32::from_rgb(255, 180, 80), scene.problems.join("; "));
                }
            } else if let Some(p) = self.state.growth_progress() {
                ui.add(egui::ProgressBar::new(p).desired_width(160.0).show_percentage());
                if ui.button("Cancel growth").clicked() {
                    self.state.cancel_growth();
                }
            } else if self.state.meshing() {
                ui.spinner();
                ui.label("meshing…");
            }
            if let Some(e) = &self.state.growth_error {
                ui.colored_label(egui::Color32::from_rgb(255, 110, 90), format!("growth: {e}"));
            }
            if self.scene.is_none() && !self.state.problems.is_empty() {
                ui.colored_label(egui::Color32::from_rgb(255, 180, 80), self.state.problems.join("; "));
            }
            match &self.state.notice {
                Some(Notice::Info(t)) => {
                    ui.label(t);
                }
                Some(Notice::Error(t)) => {
                    ui.colored_label(egui::Color32::from_rgb(255, 110, 90), t);
                }
                None => {}
            }
            if let Some(e) = &self.viewport.gpu_error {
                ui.colored_label(egui::Color32::from_rgb(255, 110, 90), e);
            }
        });
    }

    fn undo(&mut self) {
        match self.scene.as_mut() {
            Some(s) => {
                s.undo();
            }
            None => {
                self.state.undo();
            }
        }
    }

    fn redo(&mut self) {
        match self.scene.as_mut() {
            Some(s) => {
                s.redo();
            }
            None => {
                self.state.redo();
            }
        }
    }

    /// Saves the document to `path`: the scene when one is open, else the preset.
    fn save_document(scene: &mut Option<SceneState>, state: &mut EditorState, path: &Path) -> Result<(), String> {
        match scene.as_mut() {
            Some(s) => {
                s.save_as(path)?;
                state.notice = Some(Notice::Info(format!("saved {}", path.display())));
                Ok(())
            }
            None => state.save_as(path),
        }
    }

    fn save(&mut self) {
        if let Some(s) = self.scene.as_ref() {
            let path = s.path.clone();
            if let Err(e) = Self::save_document(&mut self.scene, &mut self.state, &path) {
                self.state.notice = Some(Notice::Error(e));
            }
            return;
        }
        if self.state.path.is_none() {
            self.file_dialog = Some(FileDialog::save_as(None, &self.browser));
            return;
        }
        if let Err(e) = self.state.save() {
            self.state.notice = Some(Notice::Error(e));
        }
    }

    fn request_quit(&mut self, ctx: &egui::Context) {
        if self.is_dirty() {
            self.guard = Some(Guarded::Quit);
        } else {
            self.allow_close = true;
            ctx.send_viewport_cmd(egui::ViewportCommand::Close);
        }
    }

    fn close_guard(&mut self, ctx: &egui::Context) {
        if ctx.input(|i| i.viewport().close_requested()) && !self.allow_close && self.is_dirty() {
            ctx.send_viewport_cmd(egui::ViewportCommand::CancelClose);
            self.guard = Some(Guarded::Quit);
        }
    }

    fn shortcuts(&mut self, ctx: &egui::Context) {
        // A dialog or the unsaved-changes question has the keyboard.
        if self.file_dialog.is_some() || self.guard.is_some() {
            return;
        }
        let cmd = |m: Modifiers, k: Key| KeyboardShortcut::new(m, k);
        let shift_cmd = Modifiers::COMMAND | Modifiers::SHIFT;
        // In a text field, Ctrl+Z is the field's own undo.
        let typing = ctx.egui_wants_keyboard_input();
        // Shift first: Ctrl+Z also matches Ctrl+Shift+Z logically.
        if !typing
            && ctx.input_mut(|i| {
                i.consume_shortcut(&cmd(shift_cmd, Key::Z)) || i.consume_shortcut(&cmd(Modifiers::COMMAND, Key::Y))
            })
        {
            self.redo();
        }
        if !typing && ctx.input_mut(|i| i.consume_shortcut(&cmd(Modifiers::COMMAND, Key::Z))) {
            self.undo();
        }
        if ctx.input_mut(|i| i.consume_shortcut(&cmd(Modifiers::COMMAND, Key::S))) {
            self.save();
        }
        if ctx.input_mut(|i| i.consume_shortcut(&cmd(Modifiers::COMMAND, Key::O))) {
            self.file_dialog = Some(FileDialog::open(&self.browser));
        }
        // Plain letters only when no text field has the keyboard.
        if ctx.egui_wants_keyboard_input() {
            return;
        }
        let pressed = |k: Key| ctx.input_mut(|i| i.consume_key(Modifiers::NONE, k));
        if pressed(Key::F) {
            self.viewport.frame_plant();
        }
        if let Some(scene) = self.scene.as_mut() {
            if (pressed(Key::Delete) || pressed(Key::Backspace))
                && scene.selected.is_some()
                && let Err(e) = scene.delete_selected()
            {
                self.state.notice = Some(Notice::Error(e));
            }
            // The brush paints a preset's volume: not a scene's.
            return;
        }
        if pressed(Key::B) {
            self.paint
                .select_brush(crate::model::environment::volume::StrokeMode::Add);
        }
        if pressed(Key::E) {
            self.paint
                .select_brush(crate::model::environment::volume::StrokeMode::Erase);
        }
        // Esc leaves the brush; otherwise it stays egui's (closing menus and popups).
        if self.paint.active() && pressed(Key::Escape) {
            self.paint.select_navigate();
        }
    }

    fn dialogs(&mut self, ctx: &egui::Context) {
        let dirty = self.is_dirty();
        if let Some(dialog) = self.file_dialog.as_mut() {
            match dialog.show(ctx, &mut self.browser, &mut self.export) {
                DialogResult::Open(p) if dirty => {
                    self.file_dialog = None;
                    self.guard = Some(Guarded::Open(p));
                }
                DialogResult::Open(p) => {
                    if self.open_now(&p).is_ok() {
                        self.file_dialog = None;
                    }
                }
                DialogResult::SaveAs(p) => match Self::save_document(&mut self.scene, &mut self.state, &p) {
                    Ok(()) => {
                        self.file_dialog = None;
                        self.browser.refresh();
                        if let Some(then) = self.after_save_as.take() {
                            self.proceed(then, ctx);
                        }
                    }
                    Err(e) => dialog.error = Some(e),
                },
                DialogResult::Export(p) if self.scene.is_some() => {
                    let budgeted =
                        self.export.budget().is_some() || self.export.max_triangles.is_some() || self.export.per_level;
                    let started = match self.scene.as_mut() {
                        // Each plant's detail comes from the scene's camera, as `grow --scene` does.
                        Some(_) if budgeted => {
                            Err("a scene is exported without an error or triangle budget: clear them".to_string())
                        }
                        Some(scene) => scene.export(&p, self.export.options()),
                        None => Ok(()),
                    };
                    match started {
                        Ok(()) => {
                            self.file_dialog = None;
                            self.state.notice = Some(Notice::Info(format!("exporting {}…", p.display())));
                        }
                        Err(e) => dialog.error = Some(e),
                    }
                }
                DialogResult::Export(p) => {
                    let started = self.export.triangle_budget().and_then(|triangles| {
                        self.state.export(
                            &p,
                            Some(self.export.levels),
                            self.export.budget(),
                            triangles,
                            self.export.options(),
                        )
                    });
                    match started {
                        Ok(()) => self.file_dialog = None,
                        Err(e) => dialog.error = Some(e),
                    }
                }
                DialogResult::Screenshot(p) => match save_screenshot(&self.viewport, &p) {
                    Ok(()) => {
                        self.file_dialog = None;
                        self.state.notice = Some(Notice::Info(format!("wrote {}", p.display())));
                    }
                    Err(e) => dialog.error = Some(e),
                },
                DialogResult::Cancel => {
                    self.file_dialog = None;
                    self.after_save_as = None;
                }
                DialogResult::Pending => {}
            }
        }
        if let Some(guard) = self.guard.clone() {
            let what = match &guard {
                Guarded::Open(p) => format!("Open {} and lose the unsaved changes?", p.display()),
                Guarded::Quit => "Quit and lose the unsaved changes?".to_string(),
            };
            let modal = egui::Modal::new(egui::Id::unique("unsaved")).show(ctx, |ui| {
                ui.heading("Unsaved changes");
                ui.label(what);
                let mut choice = None;
                ui.horizontal(|ui| {
                    if ui.button("Save").clicked() {
                        choice = Some(0);
                    }
                    if ui.button("Discard").clicked() {
                        choice = Some(1);
                    }
                    if ui.button("Cancel").clicked() {
                        choice = Some(2);
                    }
                });
                choice
            });
            match modal.inner {
                Some(0) => {
                    let untitled = self.scene.is_none() && self.state.path.is_none();
                    self.save();
                    self.guard = None;
                    if untitled {
                        // Save opened Save as: carry on once the preset has a name.
                        self.after_save_as = Some(guard);
                    } else if !self.is_dirty() {
                        self.proceed(guard, ctx);
                    }
                }
                Some(1) => {
                    self.guard = None;
                    self.proceed(guard, ctx);
                }
                Some(_) => self.guard = None,
                None => {}
            }
        }
    }

    fn proceed(&mut self, guard: Guarded, ctx: &egui::Context) {
        match guard {
            Guarded::Open(p) => {
                let _ = self.open_now(&p);
            }
            Guarded::Quit => {
                self.allow_close = true;
                ctx.send_viewport_cmd(egui::ViewportCommand::Close);
            }
        }
    }

    fn run_bench(&mut self, ctx: &egui::Context, ui_ms: f64) {
        let Some(b) = self.bench.as_mut() else { return };
        ctx.request_repaint();
        if let Some(report) = b.frame(&mut self.state, &mut self.viewport, ui_ms) {
            println!("{report}");
            self.allow_close = true;
            ctx.send_viewport_cmd(egui::ViewportCommand::Close);
        }
    }
}

/// Orbit (left drag, or right drag while a brush is active), pan (middle drag or Shift+drag),
/// zoom (scroll).
fn navigate(ui: &egui::Ui, response: &egui::Response, viewport: &mut Viewport, brush_active: bool) {
    let shift = ui.input(|i| i.modifiers.shift);
    let orbit_button = if brush_active {
        egui::PointerButton::Secondary
    } else {
        egui::PointerButton::Primary
    };
    let any_drag =
        response.dragged_by(egui::PointerButton::Primary) || response.dragged_by(egui::PointerButton::Secondary);
    if response.dragged_by(egui::PointerButton::Middle) || (shift && any_drag) {
        viewport.pan(response.drag_delta());
    } else if response.dragged_by(orbit_button)
        || (!brush_active && response.dragged_by(egui::PointerButton::Secondary))
    {
        viewport.orbit(response.drag_delta());
    }
    if response.hovered() {
        let scroll = ui.input(|i| i.smooth_scroll_delta.y);
        if scroll != 0.0 {
            viewport.zoom(scroll);
        }
    }
}

fn save_screenshot(viewport: &Viewport, path: &Path) -> Result<(), String> {
    if path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .as_deref()
        != Some("png")
    {
        return Err(format!("a screenshot is a .png file: {}", path.display()));
    }
    let img = viewport.screenshot()?;
    let mut bytes = Vec::new();
    img.write_to(&mut std::io::Cursor::new(&mut bytes), image::ImageFormat::Png)
        .map_err(|e| e.to_string())?;
    crate::model::atomic_write::write_atomically(path, &bytes)
        .map_err(|(action, e)| format!("{action} failed: {e}: {}", path.display()))
}

impl eframe::App for EditorApp {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        EditorApp::ui(self, ui);
    }
}

/// The preset the editor opens with no file named: presets/english_oak.ron when it is there.
pub(crate) fn default_preset(options: &EditorOptions) -> Result<(Preset, Option<PathBuf>), String> {
    let path = options
        .preset
        .clone()
        .or_else(|| Some(options.presets_dir.join("english_oak.ron")).filter(|p| p.is_file()));
    match path {
        Some(p) => Preset::load(&p)
            .map(|preset| (preset, Some(p)))
            .map_err(|e| e.to_string()),
        None => Ok((Preset::default(), None)),
    }
}

/// Opens the editor window and runs until it is closed.
pub fn run(options: EditorOptions) -> Result<(), String> {
    let (preset, path) = default_preset(&options)?;
    let native = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_title("Sylva")
            .with_inner_size([1440.0, 900.0]),
        renderer: eframe::Renderer::Wgpu,
        wgpu_options: vulkan_only(),
        ..Default::default()
    };
    eframe::run_native(
        "Sylva",
        native,
        Box::new(move |cc| {
            let state = EditorState::new(preset, path);
            Ok(Box::new(EditorApp::new(cc.wgpu_render_state.as_ref(), state, &options)))
        }),
    )
    .map_err(|e| format!("the editor window could not start: {e}"))
}

/// The window's wgpu setup: the renderer's back ends ([`crate::render::gpu::backends`]), not
/// egui's default of every back end compiled in.
fn vulkan_only() -> egui_wgpu::WgpuConfiguration {
    let mut setup = egui_wgpu::WgpuSetupCreateNew::without_display_handle();
    setup.instance_descriptor.backends = crate::render::gpu::backends();
    egui_wgpu::WgpuConfiguration {
        wgpu_setup: egui_wgpu::WgpuSetup::CreateNew(setup),
        ..Default::default()
    }
}
