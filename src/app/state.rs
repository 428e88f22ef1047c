//! The editor's state without any UI: the document being edited, its undo history, whether it
//! is saved, and the background growth, meshing and export that follow it. The egui layer only
//! reads this and calls its methods, so everything here is unit-tested without a window.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use super::history::Edits;
use super::jobs::Worker;
use super::plant::{
    GrowOutput, GrowSettings, GrownPlant, ImpostorBakerSlot, MeshedPlant, export_job, export_meshed_job, grow_job,
    mesh_skeleton,
};
use super::preview::{PREVIEW_INTERVAL, PreviewSlot};
use super::snapshots::SNAPSHOT_BUDGET_BYTES;
use crate::model::export::{ExportOptions, ExportReport};
use crate::model::options::{OptionSection, Stage};
use crate::model::preset::{Preset, validate};
use crate::model::seed::mix64;
use crate::model::sky::SkyParams;

/// Sky and light of the preview: part of the undo history, not of the preset file.
#[derive(Clone, Debug, PartialEq)]
pub struct SkySettings {
    /// Sky and sun.
    pub sky: SkyParams,
    /// Exposure compensation on the metered exposure (EV).
    pub exposure_compensation_ev: f32,
    /// Draw the leaves' diffuse transmission.
    pub leaf_transmission: bool,
    /// Draw the sun disc.
    pub sun_disc: bool,
}

impl Default for SkySettings {
    fn default() -> Self {
        Self {
            sky: SkyParams::default(),
            exposure_compensation_ev: 0.0,
            leaf_transmission: true,
            sun_disc: true,
        }
    }
}

/// Everything an undo step restores.
#[derive(Clone, Debug, PartialEq)]
pub struct Document {
    /// The preset (with its growth volume and strokes).
    pub preset: Preset,
    /// The preview's sky and light.
    pub sky: SkySettings,
}

/// A line for the status bar: what happened last.
#[derive(Clone, Debug, PartialEq)]
pub enum Notice {
    /// Something worked (saved, exported).
    Info(String),
    /// Something failed; the document is unchanged.
    Error(String),
}

/// A triangle budget for an export, fitted by measuring renders
/// ([`crate::render::triangle_budget`]).
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum TriangleBudget {
    /// At most this many triangles in the finest level (the coarser levels follow from there).
    Finest(u32),
    /// At most this many in each level, finest first: as many levels as budgets, each fitted at
    /// its own size.
    PerLevel(Vec<u32>),
}

/// Growth threads (running or winding down after a cancel) before a new growth waits.
const MAX_LIVE_GROWTHS: usize = 2;

/// The editor's state.
pub struct EditorState {
    /// The document as the UI edits it (may be ahead of the last undo step while a slider drags).
    pub doc: Document,
    /// Committed state and undo history of `doc`.
    edits: Edits<Document>,
    saved: Preset,
    /// The file the preset was opened from or saved to.
    pub path: Option<PathBuf>,
    grow_worker: Worker<GrowOutput>,
    mesh_worker: Worker<MeshedPlant>,
    export_worker: Worker<ExportReport>,
    /// Growth key of the running or finished growth, and of a cancelled one (not restarted).
    growth_requested: Option<Preset>,
    growth_cancelled: Option<Preset>,
    mesh_requested: Option<(u32, Preset)>,
    /// The latest finished growth.
    pub grown: Option<Arc<GrownPlant>>,
    /// The plant on screen.
    pub shown: Option<MeshedPlant>,
    /// Bumped whenever `shown` changes (the viewport re-uploads).
    pub shown_version: u64,
    /// Iteration the scrubber shows; `None` = the grown plant.
    pub scrub_iteration: Option<u32>,
    /// Validation problems that keep the plant from regrowing.
    pub problems: Vec<String>,
    /// The last growth error (the previous plant stays on screen).
    pub growth_error: Option<String>,
    /// Status bar message.
    pub notice: Option<Notice>,
    /// While true (a brush stroke in progress) edits do not start growth: the plant regrows once,
    /// for the whole stroke, when it ends.
    pub hold_regrowth: bool,
    /// Memory the scrubber's per-iteration skeletons of the next growth may take (bytes).
    pub snapshot_budget_bytes: usize,
    /// Least time between growing previews of the next growth (`None`: only the finished plant).
    pub preview_interval: Option<std::time::Duration>,
    /// Where the running growth leaves its previews.
    previews: PreviewSlot<MeshedPlant>,
    /// Bakes impostors for the mesh jobs (opened on the first preset that asks for one).
    impostor_baker: ImpostorBakerSlot,
}

impl EditorState {
    /// Starts editing `preset` (from `path`, if any). Growth starts on the first [`Self::update`].
    pub fn new(preset: Preset, path: Option<PathBuf>) -> Self {
        let doc = Document {
            preset: preset.clone(),
            sky: SkySettings::default(),
        };
        Self {
            edits: Edits::new(&doc),
            doc,
            saved: preset,
            path,
            grow_worker: Worker::new("sylva-regrow"),
            mesh_worker: Worker::new("sylva-mesh"),
            export_worker: Worker::new("sylva-export"),
            growth_requested: None,
            growth_cancelled: None,
            mesh_requested: None,
            grown: None,
            shown: None,
            shown_version: 0,
            scrub_iteration: None,
            problems: Vec::new(),
            growth_error: None,
            notice: None,
            hold_regrowth: false,
            snapshot_budget_bytes: SNAPSHOT_BUDGET_BYTES,
            preview_interval: Some(PREVIEW_INTERVAL),
            previews: PreviewSlot::default(),
            impostor_baker: ImpostorBakerSlot::default(),
        }
    }

    /// Opens a preset file; on failure the document is untouched and the error returned.
    pub fn open(path: &Path) -> Result<Self, String> {
        let preset = Preset::load(path).map_err(|e| e.to_string())?;
        Ok(Self::new(preset, Some(path.to_path_buf())))
    }

    /// Wakes the UI from the worker threads (progress and results).
    pub fn set_notify(&mut self, notify: Arc<dyn Fn() + Send + Sync>) {
        self.grow_worker.set_notify(notify.clone());
        self.mesh_worker.set_notify(notify.clone());
        self.export_worker.set_notify(notify);
    }

    /// Replaces this document with another file's, keeping workers' notify hooks; on failure
    /// nothing changes.
    pub fn open_in_place(&mut self, path: &Path, notify: Arc<dyn Fn() + Send + Sync>) -> Result<(), String> {
        let mut fresh = Self::open(path)?;
        fresh.set_notify(notify);
        fresh.snapshot_budget_bytes = self.snapshot_budget_bytes;
        fresh.preview_interval = self.preview_interval;
        fresh.doc.sky = self.doc.sky.clone();
        fresh.edits.committed_mut().sky = self.doc.sky.clone();
        // Versions keep counting up, so the viewport never mistakes the new plant for the old.
        fresh.shown_version = self.shown_version;
        // The baker's device outlives the document.
        fresh.impostor_baker = self.impostor_baker.clone();
        *self = fresh;
        Ok(())
    }

    /// Records the edits made to `doc` since the last call as one undo step; returns whether
    /// there were any. The UI calls it when no drag is in progress, so a slider drag is one step.
    pub fn commit(&mut self) -> bool {
        self.edits.commit(&self.doc)
    }

    /// Undoes the last edit (committing any pending one first).
    pub fn undo(&mut self) -> bool {
        self.edits.undo(&mut self.doc)
    }

    /// Redoes the last undone edit.
    pub fn redo(&mut self) -> bool {
        self.edits.redo(&mut self.doc)
    }

    /// Whether undo / redo would do anything.
    pub fn can_undo_redo(&self) -> (bool, bool) {
        self.edits.can_undo_redo(&self.doc)
    }

    /// True when the preset differs from the file it was opened from or last saved to (sky
    /// settings are not saved in presets, so they never make the document dirty).
    pub fn is_dirty(&self) -> bool {
        self.doc.preset != self.saved
    }

    /// Saves the preset to `path` (atomically) and makes it the document's file.
    pub fn save_as(&mut self, path: &Path) -> Result<(), String> {
        let problems = validate(&self.doc.preset);
        if !problems.is_empty() {
            let list: Vec<String> = problems.iter().map(|p| p.to_string()).collect();
            return Err(format!("not saved, fix first: {}", list.join("; ")));
        }
        self.doc.preset.save(path).map_err(|e| e.to_string())?;
        self.saved = self.doc.preset.clone();
        self.path = Some(path.to_path_buf());
        self.notice = Some(Notice::Info(format!("saved {}", path.display())));
        Ok(())
    }

    /// Saves to the document's file; `Err` asks for a path when there is none.
    pub fn save(&mut self) -> Result<(), String> {
        match self.path.clone() {
            Some(p) => self.save_as(&p),
            None => Err("no file yet: use Save as".into()),
        }
    }

    /// A new seed (a step of the seed's hash), as an undoable edit.
    pub fn new_seed(&mut self) {
        self.commit();
        self.doc.preset.seed = mix64(self.doc.preset.seed.wrapping_add(1)) % 1_000_000;
        self.commit();
    }

    /// Polls the workers and starts growth or meshing when the document asks for a plant that
    /// is not there yet. Call once per frame.
    pub fn update(&mut self) {
        if let Some(result) = self.grow_worker.poll() {
            match result {
                Ok(out) => {
                    self.grown = Some(out.grown);
                    self.growth_error = None;
                    // A new growth has a history of its own: show it grown.
                    self.scrub_iteration = None;
                    self.mesh_requested = Some((out.meshed.iteration, out.meshed.preset.stage_key(Stage::Mesh)));
                    self.set_shown(out.meshed);
                }
                Err(e) => {
                    self.growth_error = Some(e);
                    // The tree as far as it grew stays on screen beside the error.
                    if let Some(shown) = self.shown.as_mut() {
                        shown.preview = false;
                    }
                }
            }
        }
        if self.grow_worker.is_running()
            && let Some(m) = self.previews.take()
        {
            self.set_shown(m);
        }
        if let Some(result) = self.mesh_worker.poll() {
            match result {
                Ok(m) => {
                    self.growth_error = None;
                    self.set_shown(m);
                }
                Err(e) => self.growth_error = Some(e),
            }
        }
        if let Some(result) = self.export_worker.poll() {
            self.notice = Some(match result {
                Ok(done) => Notice::Info(format!(
                    "exported {} ({} bytes; triangles per LOD {:?})",
                    done.out, done.bytes, done.triangles_per_lod
                )),
                Err(e) => Notice::Error(format!("export failed: {e}")),
            });
        }
        self.problems = validate(&self.doc.preset).iter().map(|p| p.to_string()).collect();
        if !self.problems.is_empty() || self.hold_regrowth {
            return;
        }
        // Compared section by section, not by building keys: this runs every frame.
        let doc = &self.doc.preset;
        let grows = |key: &Option<Preset>| key.as_ref().is_some_and(|k| k.same_stage(doc, Stage::Growth));
        if !grows(&self.growth_requested) && !grows(&self.growth_cancelled) {
            // A slider drag changes the preset every frame: cancel the old growth at once, but
            // start the next only when the cancelled ones have wound down (setting up a shadow
            // grid or sampling markers cannot be interrupted), so a drag cannot pile up threads.
            self.grow_worker.cancel();
            if self.grow_worker.live_threads() < MAX_LIVE_GROWTHS {
                self.start_growth(self.doc.preset.stage_key(Stage::Growth));
            }
            return;
        }
        if self.grow_worker.is_running() {
            return;
        }
        // Growth is current: re-mesh if the shown iteration or the mesh options changed.
        let Some(grown) = &self.grown else { return };
        let wanted = self.scrub_iteration.unwrap_or(u32::MAX);
        let Some((iteration, skeleton)) = grown.snapshots.at(wanted) else {
            return;
        };
        let meshed = self
            .mesh_requested
            .as_ref()
            .is_some_and(|(it, key)| *it == iteration && key.same_stage(&self.doc.preset, Stage::Mesh));
        if !meshed {
            self.mesh_requested = Some((iteration, self.doc.preset.stage_key(Stage::Mesh)));
            let preset = grown.preset.with_mesh_sections_of(&self.doc.preset);
            let baker = self.impostor_baker.clone();
            let started = self.mesh_worker.start(move |ctx| {
                if ctx.is_cancelled() {
                    return None;
                }
                mesh_skeleton(&skeleton, iteration, &preset, &baker, ctx)
            });
            if let Err(e) = started {
                self.growth_error = Some(e);
            }
        }
    }

    fn start_growth(&mut self, key: Preset) {
        self.mesh_worker.cancel();
        self.growth_requested = Some(key);
        self.growth_cancelled = None;
        let preset = self.doc.preset.clone();
        // A slot per growth: a superseded growth's late previews land where nobody looks.
        self.previews = PreviewSlot::default();
        let settings = GrowSettings {
            snapshot_budget_bytes: self.snapshot_budget_bytes,
            preview_interval: self.preview_interval,
            previews: self.previews.clone(),
            impostor: self.impostor_baker.clone(),
        };
        if let Err(e) = self.grow_worker.start(move |ctx| grow_job(preset, settings, ctx)) {
            self.growth_error = Some(e);
        }
    }

    /// After a cancelled growth: a preview of it on screen is replaced by the last grown plant,
    /// meshed again.
    fn drop_preview(&mut self) {
        if self.growing_preview() {
            self.mesh_requested = None;
        }
    }

    /// Whether the plant on screen is a coarse preview of a growth still running.
    pub fn growing_preview(&self) -> bool {
        self.shown.as_ref().is_some_and(|s| s.preview)
    }

    fn set_shown(&mut self, m: MeshedPlant) {
        if let Some(e) = &m.impostor_error {
            self.notice = Some(Notice::Error(e.clone()));
        }
        self.shown = Some(m);
        self.shown_version += 1;
    }

    /// Stops the running growth; the plant on screen stays, and growth restarts on the next edit.
    pub fn cancel_growth(&mut self) {
        if self.grow_worker.is_running() {
            self.grow_worker.cancel();
            self.growth_cancelled = self.growth_requested.take();
            self.drop_preview();
            self.notice = Some(Notice::Info("growth cancelled".into()));
        }
    }

    /// Growth progress (0–1) while a growth runs.
    pub fn growth_progress(&self) -> Option<f32> {
        self.grow_worker.progress()
    }

    /// Whether meshing (after a scrub or a mesh option change) is running.
    pub fn meshing(&self) -> bool {
        self.mesh_worker.is_running()
    }

    /// Whether an export is running.
    pub fn exporting(&self) -> bool {
        self.export_worker.is_running()
    }

    /// Exports the plant on screen (the scrubbed iteration) to `path` in the background, with
    /// `levels` levels of detail (default: the preset's) for `view` (detail that would not show
    /// there is left out).
    ///
    /// With `budget` (a ΔE, needs `view`) the settings are fitted to it by measuring renders on a
    /// device of the export thread's own ([`crate::render::budget::fit_grown`]), from the grown
    /// plant on screen; with `triangles` the levels are fitted to a triangle budget the same way
    /// (per-level budgets set the number of levels). `options` choose f32 or quantised
    /// attributes and the LOD layout.
    pub fn export(
        &mut self,
        path: &Path,
        levels: Option<u32>,
        budget: Option<f32>,
        triangles: Option<TriangleBudget>,
        options: ExportOptions<'static>,
    ) -> Result<(), String> {
        let view = options.view;
        if let Some(TriangleBudget::PerLevel(b)) = &triangles {
            let b: Vec<usize> = b.iter().map(|&n| n as usize).collect();
            crate::render::triangle_budget::check_level_budgets(&b).map_err(|e| format!("triangles per level: {e}"))?;
        }
        if budget.is_some() && triangles.is_some() {
            return Err("choose an error budget or a triangle budget, not both".into());
        }
        if self.export_worker.is_running() {
            return Err("an export is still running".into());
        }
        if !self.problems.is_empty() {
            return Err(format!("not exported, fix first: {}", self.problems.join("; ")));
        }
        crate::model::export::check_destination(path).map_err(|e| e.to_string())?;
        let grown = self.grown.as_ref().ok_or("nothing grown yet")?;
        if self.grow_worker.is_running()
            || !self
                .growth_requested
                .as_ref()
                .is_some_and(|k| k.same_stage(&grown.preset, Stage::Growth))
        {
            return Err("the plant on screen is not grown from the current options yet: let growth finish".into());
        }
        if (budget.is_some() || triangles.is_some()) && self.scrub_iteration.is_some() {
            return Err("a budgeted export fits the grown plant: move the scrubber to the end".into());
        }
        let wanted = self.scrub_iteration.unwrap_or(u32::MAX);
        let (_, skeleton) = grown.snapshots.at(wanted).ok_or("nothing grown yet")?;
        let mut preset = grown.preset.with_mesh_sections_of(&self.doc.preset);
        if let Some(n) = levels {
            preset.lod.levels = n.clamp(1, 8);
        }
        // The fit starts from the plant on screen rather than growing it again.
        let on_screen = crate::model::growth::Grown {
            skeleton: (*skeleton).clone(),
            report: grown.report.clone(),
        };
        let grow_secs = grown.grow_secs;
        let file = self.path.clone();
        let out = path.to_path_buf();
        self.export_worker.start(move |_| {
            if let Some(triangles) = &triangles {
                return Some(triangle_budget_export(
                    &preset,
                    &on_screen,
                    triangles,
                    options,
                    file.as_deref(),
                    &out,
                ));
            }
            Some(match (budget, view) {
                (Some(max_delta_e), Some(view)) => crate::render::offscreen::Offscreen::new()
                    .map_err(|e| e.to_string())
                    .and_then(|off| {
                        crate::render::budget::fit_grown(
                            &off,
                            &preset,
                            on_screen,
                            grow_secs,
                            crate::render::budget::SceneBudget { view, max_delta_e },
                        )
                    })
                    .and_then(|f| {
                        let fitted = ExportOptions {
                            view: f.view,
                            ..options
                        };
                        export_job(&f.grown.skeleton, &f.preset, file.as_deref(), &fitted, &out)
                    }),
                _ => export_job(&skeleton, &preset, file.as_deref(), &options, &out),
            })
        })?;
        self.notice = Some(Notice::Info(format!("exporting {}…", path.display())));
        Ok(())
    }

    /// Blocks until no growth, meshing or export runs (tests).
    pub fn wait_idle(&mut self, timeout: std::time::Duration) -> bool {
        let t0 = std::time::Instant::now();
        loop {
            self.update();
            if !self.grow_worker.is_running() && !self.mesh_worker.is_running() && !self.export_worker.is_running() {
                return true;
            }
            if t0.elapsed() > timeout {
                return false;
            }
            std::thread::sleep(std::time::Duration::from_millis(5));
        }
    }
}

/// Fits `grown`'s levels to `triangles` at `options.view` (or with the plant filling the screen)
/// by measuring renders ([`crate::render::triangle_budget`], the code `--max-triangles` and
/// `--lod-triangles` run), then exports them.
fn triangle_budget_export(
    preset: &Preset,
    grown: &crate::model::growth::Grown,
    triangles: &TriangleBudget,
    options: ExportOptions,
    file: Option<&Path>,
    out: &Path,
) -> Result<ExportReport, String> {
    use crate::render::triangle_budget::{filling_view, fit_level_triangles, fit_triangles};
    let off = crate::render::offscreen::Offscreen::new().map_err(|e| e.to_string())?;
    let view = options
        .view
        .unwrap_or_else(|| filling_view(preset, grown.skeleton.stats().extent_m()));
    match triangles {
        TriangleBudget::Finest(max) => {
            let fit = fit_triangles(&off, preset, grown, view, *max as usize)?;
            let fitted = ExportOptions {
                view: fit.view.or(options.view),
                ..options
            };
            export_job(&grown.skeleton, &fit.preset, file, &fitted, out)
        }
        TriangleBudget::PerLevel(budgets) => {
            let budgets: Vec<usize> = budgets.iter().map(|&n| n as usize).collect();
            let plant = fit_level_triangles(&off, preset, grown, view, &budgets, |_, _| {})?;
            let mut levels = preset.clone();
            levels.lod.levels = budgets.len() as u32;
            export_meshed_job(plant, &levels, file, &options, out)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;

    const WAIT: Duration = Duration::from_secs(120);

    fn small() -> Preset {
        let mut p = Preset::default();
        p.growth.iterations = 6;
        p
    }

    #[test]
    fn edits_commit_as_undo_steps_and_dirty_follows_the_saved_preset() {
        let mut s = EditorState::new(small(), None);
        assert!(!s.is_dirty());
        assert!(!s.commit(), "no edit, no step");
        // A slider drag: many changes, one step.
        for k in 1..=5 {
            s.doc.preset.allocation.alpha = 2.0 + k as f32 * 0.1;
        }
        assert!(s.is_dirty());
        assert!(s.commit());
        s.doc.preset.growth.iterations = 7;
        s.commit();
        assert!(s.undo());
        assert_eq!(s.doc.preset.growth.iterations, 6);
        assert!(s.is_dirty(), "alpha is still changed");
        assert!(s.undo());
        assert_eq!(s.doc.preset, small());
        assert!(!s.is_dirty(), "undone back to the saved preset");
        assert!(!s.undo(), "nothing left to undo");
        assert!(s.redo());
        assert!((s.doc.preset.allocation.alpha - 2.5).abs() < 1e-6);
        // An uncommitted edit is committed by undo, then undone.
        s.doc.preset.seed = 99;
        assert!(s.undo());
        assert_eq!(s.doc.preset.seed, small().seed);
        // Sky changes are undoable but do not dirty the preset.
        let mut s = EditorState::new(small(), None);
        s.doc.sky.sky.turbidity = 7.0;
        s.commit();
        assert!(!s.is_dirty());
        assert!(s.undo());
        assert_eq!(s.doc.sky.sky.turbidity, 3.0);
    }

    #[test]
    fn save_clears_dirty_and_open_round_trips_with_strokes() {
        let dir = std::env::temp_dir().join(format!("sylva-state-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("painted.ron");
        let mut s = EditorState::new(small(), None);
        assert!(s.save().is_err(), "no file yet");
        s.doc.preset.volume = Some(crate::model::environment::volume::GrowthVolume::sphere(
            glam::Vec3::Y,
            1.5,
        ));
        s.doc
            .preset
            .volume
            .as_mut()
            .unwrap()
            .add_stamp(crate::model::environment::volume::BrushStamp {
                centre_m: glam::Vec3::new(0.5, 2.0, 0.0),
                radius_m: 0.4,
                mode: crate::model::environment::volume::StrokeMode::Erase,
            });
        assert!(s.is_dirty());
        s.save_as(&path).unwrap();
        assert!(!s.is_dirty());
        let reopened = EditorState::open(&path).unwrap();
        assert_eq!(reopened.doc.preset, s.doc.preset);
        // A bad value is refused and the good file stays.
        s.doc.preset.growth.internode_length_m = -1.0;
        assert!(s.save_as(&path).unwrap_err().contains("growth.internode_length_m"));
        assert_eq!(
            EditorState::open(&path).unwrap().doc.preset.growth.internode_length_m,
            0.1
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn regrowth_follows_edits_drops_stale_results_and_cancels() {
        let mut s = EditorState::new(small(), None);
        s.update();
        // Edit again before the first growth ends: the first result must never be shown.
        s.doc.preset.growth.iterations = 8;
        s.update();
        assert!(s.wait_idle(WAIT));
        let grown = s.grown.clone().unwrap();
        assert_eq!(grown.preset.growth.iterations, 8, "only the newest growth is shown");
        assert_eq!(grown.report.iterations_run, 8);
        let shown = s.shown.clone().unwrap();
        assert_eq!(shown.iteration, 8);
        // Every iteration can be shown again without regrowing.
        assert_eq!(grown.snapshots.iterations(), (0..=8).collect::<Vec<_>>());
        s.scrub_iteration = Some(3);
        assert!(s.wait_idle(WAIT));
        assert_eq!(s.shown.as_ref().unwrap().iteration, 3);
        assert!(
            Arc::ptr_eq(s.grown.as_ref().unwrap(), &grown),
            "scrubbing does not regrow"
        );
        assert!(s.shown.as_ref().unwrap().stats.internodes < shown.stats.internodes);
        // A leaf option re-meshes without regrowing.
        s.doc.preset.leaves.length_m = 0.2;
        s.update();
        assert!(s.wait_idle(WAIT));
        assert!(Arc::ptr_eq(s.grown.as_ref().unwrap(), &grown));
        assert_eq!(s.shown.as_ref().unwrap().preset.leaves.length_m, 0.2);
        // Cancel: the old plant stays, nothing restarts until the next edit.
        s.doc.preset.growth.iterations = 400;
        s.update();
        assert!(s.growth_progress().is_some());
        s.cancel_growth();
        assert!(s.growth_progress().is_none());
        assert!(s.wait_idle(WAIT));
        assert!(
            Arc::ptr_eq(s.grown.as_ref().unwrap(), &grown),
            "cancelled growth never lands"
        );
        s.update();
        assert!(s.growth_progress().is_none(), "a cancelled growth is not restarted");
        s.doc.preset.growth.iterations = 5;
        s.update();
        assert!(s.growth_progress().is_some(), "the next edit regrows");
        assert!(s.wait_idle(WAIT));
        assert_eq!(s.grown.as_ref().unwrap().report.iterations_run, 5);
    }

    #[test]
    fn a_held_stroke_regrows_once_when_released() {
        let mut s = EditorState::new(small(), None);
        assert!(s.wait_idle(WAIT));
        s.hold_regrowth = true;
        s.doc.preset.growth.iterations = 7;
        s.update();
        assert!(s.growth_progress().is_none(), "no growth while the stroke is held");
        s.hold_regrowth = false;
        s.update();
        assert!(s.growth_progress().is_some());
        assert!(s.wait_idle(WAIT));
        assert_eq!(s.grown.as_ref().unwrap().report.iterations_run, 7);
        assert!(
            !s.impostor_baker.opened(),
            "a preset without an impostor opens no device to bake one"
        );
    }

    #[test]
    fn invalid_values_do_not_regrow_and_growth_errors_keep_the_plant() {
        let mut s = EditorState::new(small(), None);
        assert!(s.wait_idle(WAIT));
        let before = s.shown_version;
        s.doc.preset.environment.shadow.voxel_size_m = 0.0;
        s.update();
        assert!(s.problems.iter().any(|p| p.contains("environment.shadow.voxel_size_m")));
        assert!(s.growth_progress().is_none());
        s.doc.preset.environment.shadow.voxel_size_m = 0.1;
        s.doc.preset.environment.kind = crate::model::preset::EnvironmentKind::SpaceColonisation;
        s.update();
        assert!(s.wait_idle(WAIT));
        assert!(
            s.growth_error.as_ref().unwrap().contains("volume"),
            "{:?}",
            s.growth_error
        );
        assert_eq!(s.shown_version, before, "the old plant stays on screen");
        // Nothing current to export: refused, with the reason.
        let out = std::env::temp_dir().join(format!("sylva-state-export-{}.glb", std::process::id()));
        assert!(
            s.export(&out, None, None, None, ExportOptions::default())
                .unwrap_err()
                .contains("not grown from the current options")
        );
        s.doc.preset.geometry.min_sides = 40;
        s.update();
        assert!(
            s.export(&out, None, None, None, ExportOptions::default())
                .unwrap_err()
                .contains("geometry.max_sides")
        );
        assert!(!out.exists());
    }
}
