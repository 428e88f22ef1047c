//! File dialogs (open, save as, export, screenshot) as egui windows with a path field, and the
//! preset browser: the .ron files of the presets folder with thumbnails grown in the background.

use std::path::{Path, PathBuf};
use std::sync::mpsc::{Receiver, channel};

use super::panels::ExportSettings;
use crate::model::growth::grow;
use crate::model::preset::Preset;
use crate::model::seed::Seed;

/// Thumbnail height (px); the sketch is front and side views, twice as wide.
const THUMB_PX: u32 = 72;
/// Thumbnails are grown with at most this many internodes (they are 72 px tall).
const THUMB_MAX_INTERNODES: u32 = 150_000;

/// One preset file in the browser.
pub struct BrowserEntry {
    /// The file.
    pub path: PathBuf,
    /// Its preset name, or the load error.
    pub name: Result<String, String>,
    thumb: Option<egui::TextureHandle>,
}

/// The presets folder's files, with thumbnails.
pub struct PresetBrowser {
    /// The folder listed.
    pub dir: PathBuf,
    /// Its .ron files, by name.
    pub entries: Vec<BrowserEntry>,
    thumbs: Option<Receiver<(PathBuf, image::RgbImage)>>,
    listed: bool,
}

impl PresetBrowser {
    /// A browser over `dir` (listed when first shown).
    pub fn new(dir: PathBuf) -> Self {
        Self {
            dir,
            entries: Vec::new(),
            thumbs: None,
            listed: false,
        }
    }

    /// Lists the folder again (after a save) and regrows the thumbnails.
    pub fn refresh(&mut self) {
        self.listed = false;
    }

    fn list(&mut self) {
        self.listed = true;
        let mut paths: Vec<PathBuf> = std::fs::read_dir(&self.dir)
            .map(|rd| {
                rd.filter_map(|e| e.ok().map(|e| e.path()))
                    .filter(|p| p.extension().is_some_and(|e| e == "ron"))
                    .collect()
            })
            .unwrap_or_default();
        paths.sort();
        self.entries = paths
            .iter()
            .map(|p| BrowserEntry {
                path: p.clone(),
                name: Preset::load(p).map(|pr| pr.name).map_err(|e| e.to_string()),
                thumb: None,
            })
            .collect();
        let (tx, rx) = channel();
        self.thumbs = Some(rx);
        let jobs = paths.clone();
        // One named thread grows them in turn; dropping the receiver ends it at the next send.
        let _ = std::thread::Builder::new()
            .name("sylva-thumbnails".into())
            .spawn(move || {
                for p in jobs {
                    let Ok(mut preset) = Preset::load(&p) else { continue };
                    preset.growth.max_internodes = preset.growth.max_internodes.min(THUMB_MAX_INTERNODES);
                    let Ok(grown) = grow(&preset, Seed(preset.seed)) else {
                        continue;
                    };
                    let img = crate::cli::sketch::draw(&grown.skeleton, THUMB_PX);
                    if tx.send((p, img)).is_err() {
                        return;
                    }
                }
            });
    }

    fn receive(&mut self, ctx: &egui::Context) {
        let Some(rx) = &self.thumbs else { return };
        while let Ok((path, img)) = rx.try_recv() {
            if let Some(e) = self.entries.iter_mut().find(|e| e.path == path) {
                let size = [img.width() as usize, img.height() as usize];
                let color = egui::ColorImage::from_rgb(size, img.as_raw());
                e.thumb = Some(ctx.load_texture(path.display().to_string(), color, egui::TextureOptions::LINEAR));
            }
        }
    }

    /// Shows the list; returns the file clicked.
    pub fn ui(&mut self, ui: &mut egui::Ui) -> Option<PathBuf> {
        if !self.listed {
            self.list();
        }
        self.receive(ui.ctx());
        let mut picked = None;
        if self.entries.is_empty() {
            ui.label(format!("no .ron presets in {}", self.dir.display()));
        }
        egui::Grid::new("preset browser").num_columns(2).show(ui, |ui| {
            for e in &self.entries {
                match &e.thumb {
                    Some(t) => {
                        ui.image((t.id(), t.size_vec2()));
                    }
                    None => {
                        ui.spinner();
                    }
                }
                let file = e
                    .path
                    .file_name()
                    .map(|n| n.to_string_lossy().into_owned())
                    .unwrap_or_default();
                let label = match &e.name {
                    Ok(name) => format!("{name}\n{file}"),
                    Err(err) => format!("{file}\n(cannot open: {err})"),
                };
                if ui.add_enabled(e.name.is_ok(), egui::Button::new(label)).clicked() {
                    picked = Some(e.path.clone());
                }
                ui.end_row();
            }
        });
        picked
    }
}

/// What a dialog is for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DialogKind {
    /// Open a preset.
    Open,
    /// Save the preset under a new name.
    SaveAs,
    /// Export glTF.
    Export,
    /// Save the viewport as PNG.
    Screenshot,
}

/// What the user chose this frame.
#[derive(Clone, Debug, PartialEq)]
pub enum DialogResult {
    /// Still open.
    Pending,
    /// Closed without a choice.
    Cancel,
    /// Open this preset.
    Open(PathBuf),
    /// Save the preset here.
    SaveAs(PathBuf),
    /// Export glTF here.
    Export(PathBuf),
    /// Write the screenshot here.
    Screenshot(PathBuf),
}

/// A file dialog: a path field (and, to open, the preset browser).
pub struct FileDialog {
    /// What it is for.
    pub kind: DialogKind,
    /// The path typed.
    pub path: String,
    /// Why the last try failed (shown in the dialog, which stays open).
    pub error: Option<String>,
}

fn beside(current: Option<&Path>, file: &str) -> String {
    current
        .and_then(Path::parent)
        .map(|d| d.join(file))
        .unwrap_or_else(|| PathBuf::from(file))
        .display()
        .to_string()
}

fn stem(current: Option<&Path>) -> String {
    current
        .and_then(Path::file_stem)
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "plant".into())
}

impl FileDialog {
    /// Open a preset.
    pub fn open(browser: &PresetBrowser) -> Self {
        Self {
            kind: DialogKind::Open,
            path: browser.dir.join("").display().to_string(),
            error: None,
        }
    }

    /// Save as, starting from the current file's name.
    pub fn save_as(current: Option<&Path>, browser: &PresetBrowser) -> Self {
        Self {
            kind: DialogKind::SaveAs,
            path: match current {
                Some(p) => p.display().to_string(),
                None => browser.dir.join("untitled.ron").display().to_string(),
            },
            error: None,
        }
    }

    /// Export glTF next to the preset.
    pub fn export(current: Option<&Path>) -> Self {
        Self {
            kind: DialogKind::Export,
            path: format!("{}.glb", stem(current)),
            error: None,
        }
    }

    /// Screenshot next to the working folder.
    pub fn screenshot(current: Option<&Path>) -> Self {
        Self {
            kind: DialogKind::Screenshot,
            path: beside(None, &format!("{}.png", stem(current))),
            error: None,
        }
    }

    /// Shows the dialog window.
    pub fn show(
        &mut self,
        ctx: &egui::Context,
        browser: &mut PresetBrowser,
        export: &mut ExportSettings,
    ) -> DialogResult {
        let (title, action) = match self.kind {
            DialogKind::Open => ("Open preset", "Open"),
            DialogKind::SaveAs => ("Save preset as", "Save"),
            DialogKind::Export => ("Export glTF", "Export"),
            DialogKind::Screenshot => ("Screenshot", "Save PNG"),
        };
        let mut result = DialogResult::Pending;
        let mut open = true;
        egui::Window::new(title)
            .collapsible(false)
            .open(&mut open)
            .default_width(460.0)
            .show(ctx, |ui| {
                if self.kind == DialogKind::Open {
                    ui.label(format!("Presets in {}:", browser.dir.display()));
                    egui::ScrollArea::vertical().max_height(360.0).show(ui, |ui| {
                        if let Some(p) = browser.ui(ui) {
                            result = DialogResult::Open(p);
                        }
                    });
                    ui.separator();
                }
                if self.kind == DialogKind::Export {
                    super::panels::export_options(ui, export);
                    ui.separator();
                }
                ui.horizontal(|ui| {
                    let label = ui.label("File:");
                    ui.add(
                        egui::TextEdit::singleline(&mut self.path)
                            .desired_width(320.0)
                            .id_salt("dialog path"),
                    )
                    .labelled_by(label.id)
                    .on_hover_text(match self.kind {
                        DialogKind::Export => "NAME.glb (one file) or NAME.gltf (with NAME.bin beside it)",
                        DialogKind::Screenshot => "NAME.png",
                        _ => "a .ron preset file",
                    });
                });
                if let Some(e) = &self.error {
                    ui.colored_label(egui::Color32::from_rgb(255, 110, 90), e);
                }
                ui.horizontal(|ui| {
                    if ui.button(action).clicked() {
                        let p = PathBuf::from(self.path.trim());
                        result = match self.kind {
                            DialogKind::Open => DialogResult::Open(p),
                            DialogKind::SaveAs => DialogResult::SaveAs(p),
                            DialogKind::Export => DialogResult::Export(p),
                            DialogKind::Screenshot => DialogResult::Screenshot(p),
                        };
                    }
                    if ui.button("Cancel").clicked() {
                        result = DialogResult::Cancel;
                    }
                });
            });
        if !open {
            return DialogResult::Cancel;
        }
        result
    }
}
