//! A scene being edited, without any UI: the scene file as the user changes it, its undo
//! history, whether it is saved, the plants placed from it (presets loaded, scatter sampled),
//! the selection, and the stand's regrowth on a worker. The Scene panel and the viewport's
//! scene tools only read this and call its methods.
//!
//! Explicit plants (`plants` of the file) are edited one by one; scattered ones are the
//! scatter's result, regenerated from its entry, and become editable only when baked into
//! explicit plants ([`SceneState::bake_scatter`]).

use std::path::{Path, PathBuf};
use std::sync::Arc;

use super::history::Edits;
use super::jobs::Worker;
use super::scene_grow::{GrownScene, StandProgress, grow_stand_job, stand_end};
use crate::model::export::{ExportOptions, PlacedExport, SceneExportReport, export_scene};
use crate::model::scene::{PlacedPlant, Scene, SceneFile, relative_path};
use crate::model::seed::mix64;
use crate::render::PlantDrawData;

/// Stand growths (running or winding down after a cancel) before a new one waits.
const MAX_LIVE_GROWTHS: usize = 2;

/// A plant of the scene as the panel and the viewport pick it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Pick {
    /// `plants[i]` of the file: editable.
    Plant(usize),
    /// The k-th scattered plant (in the scatters' order): the scatter's result, read-only.
    Scattered(usize),
}

/// One row of the plant list: where the file declares it and where it stands.
#[derive(Clone, Debug, PartialEq)]
pub struct PlantRow {
    /// Which plant.
    pub pick: Pick,
    /// `plants[3]` or `scatter[0] #12`.
    pub label: String,
    /// The preset file as the scene names it (relative to its folder).
    pub preset: PathBuf,
    /// Seed.
    pub seed: u64,
    /// Trunk base `(x, z)` (m).
    pub position_m: [f32; 2],
    /// Yaw (degrees).
    pub yaw_deg: f32,
}

/// The editor's scene document and its stand.
pub struct SceneState {
    /// The scene file as the UI edits it (ahead of the last undo step while a drag runs).
    pub doc: SceneFile,
    /// Committed state and undo history of `doc`.
    edits: Edits<SceneFile>,
    saved: SceneFile,
    /// The file it was opened from or last saved to.
    pub path: PathBuf,
    /// The document's plants placed (presets loaded, scatter sampled), when it loads.
    pub layout: Option<Scene>,
    layout_of: Option<SceneFile>,
    /// Why the document does not load (a preset missing, too dense a scatter): one line.
    pub layout_error: Option<String>,
    /// Out-of-range values of the document (it is not regrown until they are fixed).
    pub problems: Vec<String>,
    /// The selected plant.
    pub selected: Option<Pick>,
    /// The preset a Place click plants (relative to the scene's folder).
    pub place_preset: Option<PathBuf>,
    /// While true (a drag in progress) edits neither reload the layout nor regrow.
    pub hold_regrowth: bool,
    worker: Worker<GrownScene>,
    requested: Option<SceneFile>,
    cancelled: Option<SceneFile>,
    progress: Arc<StandProgress>,
    /// The stand iteration the running growth ends at.
    growing_to: u32,
    /// The last grown stand (its draws moved to [`Self::draws`]).
    pub grown: Option<Arc<GrownScene>>,
    /// The last grown stand's plants uploaded, in scene space (then its obstacles, as one).
    pub draws: Option<Arc<Vec<PlantDrawData>>>,
    /// Bumped whenever `draws` changes (the viewport re-binds).
    pub grown_version: u64,
    /// The last growth's error (the stand before stays on screen).
    pub growth_error: Option<String>,
    device: Option<wgpu::Device>,
    export_worker: Worker<SceneExportReport>,
    /// The last export's outcome (a line for the status bar), taken by the UI.
    pub export_done: Option<Result<String, String>>,
}

/// What of a scene file its growth depends on: everything but its name, description and camera.
fn growth_key(doc: &SceneFile) -> SceneFile {
    SceneFile {
        name: String::new(),
        description: String::new(),
        camera: None,
        ..doc.clone()
    }
}

impl SceneState {
    /// Opens a scene file: read, checked and its presets loaded as `sylva grow --scene` loads
    /// it (the same one-line errors). Growth starts on the first [`Self::update`].
    pub fn open(path: &Path) -> Result<Self, String> {
        let scene = Scene::load(path).map_err(|e| e.to_string())?;
        let text = std::fs::read_to_string(path).map_err(|e| format!("read failed: {e}: {}", path.display()))?;
        let doc = Scene::parse(&text, path).map_err(|e| e.to_string())?;
        let place_preset = doc.plants.first().map(|p| p.preset.clone()).or_else(|| {
            doc.scatter
                .iter()
                .flat_map(|s| &s.species)
                .map(|s| s.preset.clone())
                .next()
        });
        Ok(Self {
            edits: Edits::new(&doc),
            saved: doc.clone(),
            path: path.to_path_buf(),
            layout: Some(scene),
            layout_of: Some(growth_key(&doc)),
            layout_error: None,
            problems: Vec::new(),
            selected: None,
            place_preset,
            hold_regrowth: false,
            worker: Worker::new("sylva-stand"),
            requested: None,
            cancelled: None,
            progress: Arc::default(),
            growing_to: 0,
            grown: None,
            draws: None,
            grown_version: 0,
            growth_error: None,
            device: None,
            export_worker: Worker::new("sylva-export"),
            export_done: None,
            doc,
        })
    }

    /// Uploads grown plants to `device` (the viewport's); without one they are only meshed.
    pub fn set_device(&mut self, device: Option<wgpu::Device>) {
        self.device = device;
    }

    /// Wakes the UI from the worker thread.
    pub fn set_notify(&mut self, notify: Arc<dyn Fn() + Send + Sync>) {
        self.worker.set_notify(notify.clone());
        self.export_worker.set_notify(notify);
    }

    /// The scene file's folder (preset paths are relative to it).
    pub fn dir(&self) -> PathBuf {
        folder_of(&self.path)
    }

    /// Records the edits since the last call as one undo step; returns whether there were any.
    pub fn commit(&mut self) -> bool {
        self.edits.commit(&self.doc)
    }

    /// Undoes the last edit (committing any pending one first).
    pub fn undo(&mut self) -> bool {
        let undone = self.edits.undo(&mut self.doc);
        if undone {
            self.keep_selection();
        }
        undone
    }

    /// Redoes the last undone edit.
    pub fn redo(&mut self) -> bool {
        let redone = self.edits.redo(&mut self.doc);
        if redone {
            self.keep_selection();
        }
        redone
    }

    /// Whether undo / redo would do anything.
    pub fn can_undo_redo(&self) -> (bool, bool) {
        self.edits.can_undo_redo(&self.doc)
    }

    /// True when the scene differs from its file.
    pub fn is_dirty(&self) -> bool {
        self.doc != self.saved
    }

    /// Saves the scene to `path` (atomically) and makes it the document's file. Preset paths
    /// are rewritten relative to the new folder when it is another one (the undo history, whose
    /// paths are relative to the old folder, is then cleared).
    pub fn save_as(&mut self, path: &Path) -> Result<(), String> {
        if !self.problems.is_empty() {
            return Err(format!("not saved, fix first: {}", self.problems.join("; ")));
        }
        let problems: Vec<String> = self.doc.check().iter().map(|p| p.to_string()).collect();
        if !problems.is_empty() {
            return Err(format!("not saved, fix first: {}", problems.join("; ")));
        }
        let to_dir = folder_of(path);
        let from_dir = self.dir();
        let same_dir = relative_path(&to_dir, &from_dir).as_os_str().is_empty();
        let doc = if same_dir {
            self.doc.clone()
        } else {
            self.doc.rebased(&from_dir, &to_dir)
        };
        doc.save(path).map_err(|e| e.to_string())?;
        if !same_dir {
            self.place_preset = self
                .place_preset
                .as_ref()
                .map(|p| relative_path(&from_dir.join(p), &to_dir));
            self.edits = Edits::new(&doc);
            self.doc = doc.clone();
            // The same plants, named from the new folder: no regrowth.
            for key in [&mut self.layout_of, &mut self.requested] {
                if key.is_some() {
                    *key = Some(growth_key(&doc));
                }
            }
        }
        self.saved = doc;
        self.path = path.to_path_buf();
        Ok(())
    }

    /// Saves to the document's file.
    pub fn save(&mut self) -> Result<(), String> {
        let path = self.path.clone();
        self.save_as(&path)
    }

    /// Every plant: the file's own, then the scattered ones of the last layout.
    pub fn rows(&self) -> Vec<PlantRow> {
        let mut rows: Vec<PlantRow> = self
            .doc
            .plants
            .iter()
            .enumerate()
            .map(|(i, p)| PlantRow {
                pick: Pick::Plant(i),
                label: format!("plants[{i}]"),
                preset: p.preset.clone(),
                seed: p.seed,
                position_m: p.position_m,
                yaw_deg: p.yaw_deg,
            })
            .collect();
        let dir = self.dir();
        if let Some(scene) = &self.layout {
            let scattered = scene.plants.iter().filter(|p| p.label.starts_with("scatter"));
            rows.extend(scattered.enumerate().map(|(k, p)| PlantRow {
                pick: Pick::Scattered(k),
                label: p.label.clone(),
                preset: relative_path(&p.preset_file, &dir),
                seed: p.seed.0,
                position_m: p.position_m,
                yaw_deg: p.yaw_deg,
            }));
        }
        rows
    }

    /// The row of `pick`, if it is there.
    pub fn row(&self, pick: Pick) -> Option<PlantRow> {
        self.rows().into_iter().find(|r| r.pick == pick)
    }

    /// Drops a selection that no longer names a plant.
    fn keep_selection(&mut self) {
        if let Some(p) = self.selected
            && self.row(p).is_none()
        {
            self.selected = None;
        }
    }

    /// The plant whose trunk is nearest `at` (m), within its crown's reach (at least `min_m`).
    pub fn pick_at(&self, at: [f32; 2], min_m: f32) -> Option<Pick> {
        let reach = |i: usize| -> f32 {
            let b = self.grown.as_ref().and_then(|g| g.plants.get(i)).map(|p| p.bounds_m);
            b.map_or(min_m, |[lo, hi]| {
                (0.5 * (hi.x - lo.x).max(hi.z - lo.z)).clamp(min_m, 4.0 * min_m)
            })
        };
        self.rows()
            .iter()
            .enumerate()
            .map(|(i, r)| {
                let d = ((r.position_m[0] - at[0]).powi(2) + (r.position_m[1] - at[1]).powi(2)).sqrt();
                (r.pick, d, reach(i))
            })
            .filter(|(_, d, reach)| d <= reach)
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(p, _, _)| p)
    }

    /// A seed no explicit plant has yet.
    fn fresh_seed(&self) -> u64 {
        self.doc
            .plants
            .iter()
            .map(|p| p.seed)
            .max()
            .map_or(1, |s| s.saturating_add(1))
    }

    /// Plants the Place preset at `at` (m, on the ground) and selects it.
    pub fn place(&mut self, at: [f32; 2]) -> Result<(), String> {
        let preset = self.place_preset.clone().ok_or("choose the preset to place first")?;
        let h = self.doc.ground_half_size_m;
        if at[0].abs() > h || at[1].abs() > h {
            return Err(format!("({:.1}, {:.1}) is off the ground (±{h} m)", at[0], at[1]));
        }
        self.doc.plants.push(PlacedPlant {
            preset,
            seed: self.fresh_seed(),
            position_m: at,
            yaw_deg: 0.0,
            start_iteration: 0,
        });
        self.selected = Some(Pick::Plant(self.doc.plants.len() - 1));
        Ok(())
    }

    /// Moves the selected explicit plant to `at` (m), kept on the ground.
    pub fn move_selected(&mut self, at: [f32; 2]) -> Result<(), String> {
        let h = self.doc.ground_half_size_m;
        match self.selected {
            Some(Pick::Plant(i)) if i < self.doc.plants.len() => {
                self.doc.plants[i].position_m = [at[0].clamp(-h, h), at[1].clamp(-h, h)];
                Ok(())
            }
            Some(Pick::Scattered(_)) => Err(SCATTERED_READ_ONLY.into()),
            _ => Err("select a plant to move first".into()),
        }
    }

    /// Removes the selected explicit plant.
    pub fn delete_selected(&mut self) -> Result<(), String> {
        match self.selected {
            Some(Pick::Plant(i)) if i < self.doc.plants.len() => {
                self.doc.plants.remove(i);
                self.selected = None;
                Ok(())
            }
            Some(Pick::Scattered(_)) => Err(SCATTERED_READ_ONLY.into()),
            _ => Err("select a plant to delete first".into()),
        }
    }

    /// A new seed for the selected explicit plant.
    pub fn reseed_selected(&mut self) -> Result<(), String> {
        match self.selected {
            Some(Pick::Plant(i)) if i < self.doc.plants.len() => {
                let p = &mut self.doc.plants[i];
                p.seed = mix64(p.seed.wrapping_add(1)) % 1_000_000;
                Ok(())
            }
            Some(Pick::Scattered(_)) => Err(SCATTERED_READ_ONLY.into()),
            _ => Err("select a plant first".into()),
        }
    }

    /// Turns every scattered plant of the current layout into an explicit plant (same preset,
    /// seed, place, yaw and start) and removes the scatter entries: the stand grows the same,
    /// and each plant can then be moved, reseeded or deleted.
    pub fn bake_scatter(&mut self) -> Result<usize, String> {
        if self.doc.scatter.is_empty() {
            return Err("no scatter to bake".into());
        }
        let current = self.layout_of.as_ref() == Some(&growth_key(&self.doc)) && self.layout_error.is_none();
        let scene = self
            .layout
            .as_ref()
            .filter(|_| current)
            .ok_or("the scene does not load as it is: fix it before baking")?;
        let dir = self.dir();
        let mut baked = Vec::new();
        for p in scene.plants.iter().filter(|p| p.label.starts_with("scatter")) {
            // The species' path as the file names it, so the baked file reads as written.
            let preset = self
                .doc
                .scatter
                .iter()
                .flat_map(|s| &s.species)
                .map(|sp| &sp.preset)
                .find(|rel| dir.join(rel) == p.preset_file)
                .cloned()
                .unwrap_or_else(|| relative_path(&p.preset_file, &dir));
            baked.push(PlacedPlant {
                preset,
                seed: p.seed.0,
                position_m: p.position_m,
                yaw_deg: p.yaw_deg,
                start_iteration: p.start_iteration,
            });
        }
        let n = baked.len();
        self.doc.plants.extend(baked);
        self.doc.scatter.clear();
        self.selected = None;
        Ok(n)
    }

    /// A preset file (as the browser lists it) named relative to the scene's folder.
    pub fn preset_path_of(&self, file: &Path) -> PathBuf {
        relative_path(file, &self.dir())
    }

    /// Polls the worker; reloads the layout and regrows the stand when the document changed
    /// (not while a drag holds it). Call once per frame.
    pub fn update(&mut self) {
        if let Some(result) = self.export_worker.poll() {
            self.export_done = Some(result.map(|r| {
                format!(
                    "exported {} ({} plants, {} bytes, {} triangles in the finest levels)",
                    r.out,
                    r.triangles_per_plant.len(),
                    r.bytes,
                    r.triangles_per_plant
                        .iter()
                        .map(|t| t.first().copied().unwrap_or(0))
                        .sum::<usize>()
                )
            }));
        }
        if let Some(result) = self.worker.poll() {
            match result {
                Ok(mut out) => {
                    let draws = std::mem::take(&mut out.draws);
                    self.draws = (!draws.is_empty()).then(|| Arc::new(draws));
                    self.grown = Some(Arc::new(out));
                    self.grown_version += 1;
                    self.growth_error = None;
                }
                Err(e) => self.growth_error = Some(e),
            }
        }
        self.problems = self.doc.check().iter().map(|p| p.to_string()).collect();
        if self.hold_regrowth || !self.problems.is_empty() {
            return;
        }
        let key = growth_key(&self.doc);
        if self.layout_of.as_ref() != Some(&key) {
            match Scene::from_file(&self.doc, &self.dir(), &self.path) {
                Ok(scene) => {
                    self.layout = Some(scene);
                    self.layout_error = None;
                }
                Err(e) => self.layout_error = Some(e.to_string()),
            }
            self.layout_of = Some(key.clone());
            self.keep_selection();
        }
        if self.layout_error.is_some() {
            return;
        }
        if self.requested.as_ref() == Some(&key) || self.cancelled.as_ref() == Some(&key) {
            return;
        }
        // A cancelled growth winds down at its next iteration; wait for it rather than pile
        // up threads on a burst of edits.
        self.worker.cancel();
        if self.worker.live_threads() >= MAX_LIVE_GROWTHS {
            return;
        }
        let Some(scene) = self.layout.clone() else { return };
        self.requested = Some(key);
        self.cancelled = None;
        self.growing_to = stand_end(&scene);
        self.progress = Arc::default();
        let (device, progress) = (self.device.clone(), self.progress.clone());
        if let Err(e) = self
            .worker
            .start(move |ctx| grow_stand_job(scene, device, progress, ctx))
        {
            self.growth_error = Some(e);
        }
    }

    /// Stops the running growth; the stand on screen stays, and growth restarts on the next edit.
    pub fn cancel_growth(&mut self) {
        if self.worker.is_running() {
            self.worker.cancel();
            self.cancelled = self.requested.take();
        }
    }

    /// Growth progress (0–1) while a growth runs.
    pub fn growth_progress(&self) -> Option<f32> {
        self.worker.progress()
    }

    /// While a growth runs: "iteration 12 / 50", or "meshing 3 / 31" once it is grown.
    pub fn progress_text(&self) -> Option<String> {
        self.worker.progress()?;
        let it = self.progress.iteration.load(std::sync::atomic::Ordering::Relaxed);
        let meshed = self.progress.meshed.load(std::sync::atomic::Ordering::Relaxed);
        let n = self.layout.as_ref().map_or(0, |s| s.plants.len());
        Some(if it >= self.growing_to && self.growing_to > 0 {
            format!("meshing {meshed} / {n}")
        } else {
            format!("iteration {it} / {}", self.growing_to)
        })
    }

    /// Whether an export is running.
    pub fn exporting(&self) -> bool {
        self.export_worker.is_running()
    }

    /// Writes the grown stand as one glTF (`.glb` or `.gltf`) in the background, as `sylva
    /// grow --scene --out` writes it: a node per plant at its place, each with its levels of
    /// detail (`options`: encoding and layout), for the scene camera's view of it when the
    /// scene has one (else `options.view`).
    pub fn export(&mut self, path: &Path, options: ExportOptions<'static>) -> Result<(), String> {
        if self.export_worker.is_running() {
            return Err("an export is still running".into());
        }
        if !self.is_current() {
            return Err("the stand on screen is not grown from the scene as it is yet: let growth finish".into());
        }
        crate::model::export::check_destination(path).map_err(|e| e.to_string())?;
        let grown = self.grown.clone().ok_or("nothing grown yet")?;
        let out = path.to_path_buf();
        self.export_worker.start(move |_| {
            let scene = &grown.scene;
            let placed: Vec<PlacedExport<'_>> = scene
                .plants
                .iter()
                .zip(&grown.plants)
                .map(|(p, g)| {
                    let view = scene
                        .camera
                        .map(|c| c.view_of_plant(&g.grown.skeleton, &p.placement()).view);
                    PlacedExport::of_scene_plant(p, &g.grown.skeleton, g.seed, view)
                })
                .collect();
            Some(export_scene(&scene.name, &placed, &scene.obstacles, &options, &out).map_err(|e| e.to_string()))
        })?;
        Ok(())
    }

    /// Whether the stand on screen is grown from the document as it is.
    pub fn is_current(&self) -> bool {
        !self.worker.is_running() && self.grown.is_some() && self.requested.as_ref() == Some(&growth_key(&self.doc))
    }
}

/// Why a scattered plant cannot be edited one by one.
pub(crate) const SCATTERED_READ_ONLY: &str =
    "a scattered plant comes from its scatter entry: edit the scatter, or Bake scatter to plants first";

/// Whether `path` reads as a scene file rather than a preset: a scene names its ground
/// (`ground_half_size_m`, which no preset has). Unreadable files are not scenes (opening them as
/// a preset says why).
pub fn is_scene_file(path: &Path) -> bool {
    std::fs::read_to_string(path).is_ok_and(|t| t.contains("ground_half_size_m"))
}

/// The folder a file is in (`.` for a bare file name).
fn folder_of(path: &Path) -> PathBuf {
    match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    }
}
