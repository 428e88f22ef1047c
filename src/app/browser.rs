//! The preset browser of the Open dialog: the .ron files of the presets folder, each with a
//! thumbnail (front and side sketch) grown on a background thread.

use std::path::PathBuf;
use std::sync::mpsc::{Receiver, channel};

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

impl BrowserEntry {
    /// Whether its thumbnail has arrived.
    pub fn has_thumbnail(&self) -> bool {
        self.thumb.is_some()
    }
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
                    let img = crate::model::sketch::draw(&grown.skeleton, THUMB_PX);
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
