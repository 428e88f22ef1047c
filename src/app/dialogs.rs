//! File dialogs (open, save as, export, screenshot) as egui windows with a path field — the
//! editor's own, so the build needs no GTK or desktop portal — and the export options.

use std::path::{Path, PathBuf};

use super::browser::PresetBrowser;
use super::state::TriangleBudget;
use crate::model::export::{ExportOptions, LodLayout, VertexEncoding, WindData};
use crate::model::lod::ViewSpec;

/// Export options: levels, the view the export is for, and how attributes are stored.
#[derive(Clone, Debug, PartialEq)]
pub struct ExportSettings {
    /// Levels of detail, 1–8.
    pub levels: u32,
    /// Leave out what would not show at this view.
    pub for_view: bool,
    /// Closest view distance (m).
    pub distance_m: f32,
    /// Screen height (px).
    pub screen_height_px: f32,
    /// Vertical field of view (degrees).
    pub fov_deg: f32,
    /// Choose the cheapest settings within this ΔE at the view, by measuring renders.
    pub error_budget: Option<f32>,
    /// Write quantised attributes (KHR_mesh_quantization).
    pub quantize: bool,
    /// Where the levels of detail go.
    pub layout: LodLayout,
    /// At most this many triangles in the finest level, chosen by measuring renders.
    pub max_triangles: Option<u32>,
    /// Fit each level to its own budget ([`Self::lod_triangles`]) instead.
    pub per_level: bool,
    /// The per-level budgets as typed: comma-separated triangle counts, finest first.
    pub lod_triangles: String,
    /// The wind data written for engines' wind shaders (docs/wind.md).
    pub wind: WindData,
}

impl Default for ExportSettings {
    fn default() -> Self {
        Self {
            levels: 4,
            for_view: false,
            distance_m: 30.0,
            screen_height_px: 1080.0,
            fov_deg: 45.0,
            error_budget: None,
            quantize: false,
            layout: LodLayout::default(),
            max_triangles: None,
            per_level: false,
            lod_triangles: "15000,5000,1500".into(),
            wind: WindData::Off,
        }
    }
}

/// The per-level budgets field's name, as the dialog labels it and its messages name it.
pub(crate) const LOD_TRIANGLES_FIELD: &str = "triangles per level";

/// `text` as per-level triangle budgets ("8000, 3000, 1000": finest first, each at most the one
/// before), or a one-line message naming the field.
pub(crate) fn parse_lod_triangles(text: &str) -> Result<Vec<u32>, String> {
    let budgets = text
        .split(',')
        .map(|part| {
            let part = part.trim();
            part.parse::<u32>().map_err(|_| {
                format!(
                    "{LOD_TRIANGLES_FIELD}: {part:?} is not a triangle count: expected whole numbers separated by \
                     commas, finest level first (e.g. 8000,3000,1000)"
                )
            })
        })
        .collect::<Result<Vec<u32>, String>>()?;
    let check: Vec<usize> = budgets.iter().map(|&n| n as usize).collect();
    crate::render::triangle_budget::check_level_budgets(&check).map_err(|e| format!("{LOD_TRIANGLES_FIELD}: {e}"))?;
    Ok(budgets)
}

impl ExportSettings {
    /// The error budget, when a view is given.
    pub fn budget(&self) -> Option<f32> {
        self.error_budget.filter(|_| self.for_view)
    }

    /// How the export stores its vertex attributes.
    pub fn encoding(&self) -> VertexEncoding {
        if self.quantize {
            VertexEncoding::Quantized
        } else {
            VertexEncoding::Float
        }
    }

    /// The triangle budget asked for, if any: LOD0's, or each level's (a malformed list is a
    /// one-line message naming its field).
    pub fn triangle_budget(&self) -> Result<Option<TriangleBudget>, String> {
        match (self.max_triangles, self.per_level) {
            (Some(_), true) => Err(format!(
                "choose \"at most N triangles in LOD0\" or \"{LOD_TRIANGLES_FIELD}\", not both"
            )),
            (Some(max), false) => Ok(Some(TriangleBudget::Finest(max))),
            (None, true) => parse_lod_triangles(&self.lod_triangles).map(|b| Some(TriangleBudget::PerLevel(b))),
            (None, false) => Ok(None),
        }
    }

    /// The view, encoding and layout the export is for.
    pub fn options(&self) -> ExportOptions<'static> {
        ExportOptions {
            view: self.view(),
            encoding: self.encoding(),
            layout: self.layout,
            impostor: None,
            wind: self.wind,
        }
    }

    /// The view the export is for, if any.
    pub fn view(&self) -> Option<ViewSpec> {
        self.for_view.then(|| ViewSpec {
            distance_m: self.distance_m,
            screen_height_px: self.screen_height_px,
            fov_y_rad: self.fov_deg.to_radians(),
        })
    }
}

/// The export dialog's options.
pub(crate) fn export_options(ui: &mut egui::Ui, e: &mut ExportSettings) {
    ui.add_enabled(
        !e.per_level,
        egui::Slider::new(&mut e.levels, 1..=8).text("levels of detail"),
    )
    .on_hover_text("MSFT_lod levels, full detail first; each keeps about half the leaves of the one before.")
    .on_disabled_hover_text("One level per budget in \"triangles per level\".");
    egui::ComboBox::from_label("LOD layout")
        .selected_text(e.layout.name())
        .show_ui(ui, |ui| {
            for layout in LodLayout::ALL {
                ui.selectable_value(&mut e.layout, layout, layout.name())
                    .on_hover_text(layout.summary());
            }
        })
        .response
        .on_hover_text(e.layout.summary());
    let mut capped = e.max_triangles.is_some();
    ui.horizontal(|ui| {
        ui.checkbox(&mut capped, "at most").on_hover_text(
            "A game budget for the finest level: measure renders at the view (or with the plant filling the \
             screen) and choose the leaf pruning, twig cut-off and tube tolerance that meet it at the least \
             error. Uses the grown plant, not a scrubbed iteration.",
        );
        let mut n = e.max_triangles.unwrap_or(15_000);
        ui.add_enabled(capped, egui::DragValue::new(&mut n).range(1..=100_000_000).speed(100.0));
        ui.label("triangles in LOD0");
        if capped && e.max_triangles.is_none() {
            // One triangle budget at a time.
            e.per_level = false;
        }
        e.max_triangles = capped.then_some(n);
    });
    ui.horizontal(|ui| {
        let was = e.per_level;
        let check = ui.checkbox(&mut e.per_level, LOD_TRIANGLES_FIELD).on_hover_text(
            "A game budget for every level: at most a, b, c… triangles in LOD0, LOD1, LOD2… (one level per number, \
             each at most the one before), each fitted like \"at most N triangles in LOD0\" at its own size. \
             sylva grow's --lod-triangles.",
        );
        if e.per_level && !was {
            e.max_triangles = None;
        }
        ui.add_enabled(
            e.per_level,
            egui::TextEdit::singleline(&mut e.lod_triangles)
                .hint_text("8000,3000,1000")
                .desired_width(160.0)
                .id_salt("lod triangles"),
        )
        .labelled_by(check.id);
    });
    if e.per_level
        && let Err(problem) = parse_lod_triangles(&e.lod_triangles)
    {
        ui.colored_label(egui::Color32::from_rgb(255, 110, 90), problem);
    }
    ui.checkbox(&mut e.quantize, "quantise attributes").on_hover_text(
        "KHR_mesh_quantization: 16-bit positions and UVs, 8-bit normals; about 40 % smaller, every position within \
         the chord tolerance. Viewers must support the extension (three.js, Babylon.js and Blender do).",
    );
    egui::ComboBox::from_label("wind data")
        .selected_text(wind_data_name(e.wind))
        .show_ui(ui, |ui| {
            for wind in [WindData::Off, WindData::Attributes, WindData::Colour] {
                ui.selectable_value(&mut e.wind, wind, wind_data_name(wind));
            }
        })
        .response
        .on_hover_text(
            "What an engine's wind shader reads (docs/wind.md): _WIND_* attributes on every vertex (64 bytes each: \
             about twice the file), optionally packed into COLOR_0 too for engines that read only vertex colours.",
        );
    ui.checkbox(&mut e.for_view, "model only what this view requires")
        .on_hover_text("Leave out detail that would not show from this distance on this screen.");
    ui.add_enabled_ui(e.for_view, |ui| {
        ui.add(
            egui::Slider::new(&mut e.distance_m, 0.5..=5000.0)
                .logarithmic(true)
                .text("closest distance")
                .suffix(" m"),
        );
        ui.add(
            egui::Slider::new(&mut e.screen_height_px, 64.0..=8192.0)
                .logarithmic(true)
                .text("screen height")
                .suffix(" px"),
        );
        ui.add(
            egui::Slider::new(&mut e.fov_deg, 5.0..=120.0)
                .text("field of view")
                .suffix("°"),
        );
        let mut on = e.error_budget.is_some();
        ui.horizontal(|ui| {
            ui.checkbox(&mut on, "within an error budget").on_hover_text(
                "Measure renders at this view and choose the cheapest voxel size, tube tolerance, twig cut-off and \
                 leaf pruning whose image stays within this ΔE (4×4-pixel blocks) of full detail. Uses the grown \
                 plant, not a scrubbed iteration.",
            );
            let mut budget = e.error_budget.unwrap_or(3.0);
            ui.add_enabled(
                on,
                egui::Slider::new(&mut budget, 0.5..=20.0).logarithmic(true).text("ΔE"),
            );
            e.error_budget = on.then_some(budget);
        });
    });
}

/// What a dialog is for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum DialogKind {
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
pub(crate) enum DialogResult {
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
pub(crate) struct FileDialog {
    /// What it is for.
    pub kind: DialogKind,
    /// The path typed.
    pub path: String,
    /// Why the last try failed (shown in the dialog, which stays open).
    pub error: Option<String>,
    /// A file that exists and was confirmed to be replaced (a second click on the action).
    overwrite: Option<PathBuf>,
}

fn stem(current: Option<&Path>) -> String {
    current
        .and_then(Path::file_stem)
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "plant".into())
}

impl FileDialog {
    /// Open a preset.
    pub(crate) fn open(browser: &PresetBrowser) -> Self {
        Self {
            kind: DialogKind::Open,
            path: browser.dir.join("").display().to_string(),
            error: None,
            overwrite: None,
        }
    }

    /// Save as, starting from the current file's name.
    pub(crate) fn save_as(current: Option<&Path>, browser: &PresetBrowser) -> Self {
        Self {
            kind: DialogKind::SaveAs,
            path: match current {
                Some(p) => p.display().to_string(),
                None => browser.dir.join("untitled.ron").display().to_string(),
            },
            error: None,
            overwrite: None,
        }
    }

    /// Export glTF, named after the preset, in the working folder.
    pub(crate) fn export(current: Option<&Path>) -> Self {
        Self {
            kind: DialogKind::Export,
            path: format!("{}.glb", stem(current)),
            error: None,
            overwrite: None,
        }
    }

    /// Screenshot, named after the preset, in the working folder.
    pub(crate) fn screenshot(current: Option<&Path>) -> Self {
        Self {
            kind: DialogKind::Screenshot,
            path: format!("{}.png", stem(current)),
            error: None,
            overwrite: None,
        }
    }

    /// Shows the dialog window.
    pub(crate) fn show(
        &mut self,
        ctx: &egui::Context,
        browser: &mut PresetBrowser,
        export: &mut ExportSettings,
    ) -> DialogResult {
        let (title, action) = match self.kind {
            DialogKind::Open => ("Open preset or scene", "Open"),
            DialogKind::SaveAs => ("Save preset as", "Save"),
            DialogKind::Export => ("Export glTF", "Export"),
            DialogKind::Screenshot => ("Screenshot", "Save PNG"),
        };
        let mut result = DialogResult::Pending;
        let mut open = true;
        let mut submit = false;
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
                    export_options(ui, export);
                    ui.separator();
                }
                ui.horizontal(|ui| {
                    let label = ui.label("File:");
                    let field = ui
                        .add(
                            egui::TextEdit::singleline(&mut self.path)
                                .desired_width(320.0)
                                .id_salt("dialog path"),
                        )
                        .labelled_by(label.id);
                    if field.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter)) {
                        submit = true;
                    }
                    field.on_hover_text(match self.kind {
                        DialogKind::Export => "NAME.glb (one file) or NAME.gltf (with NAME.bin beside it)",
                        DialogKind::Screenshot => "NAME.png",
                        DialogKind::Open => "a .ron preset, or a scene file (scenes/*.ron)",
                        _ => "a .ron preset file",
                    });
                });
                if let Some(e) = &self.error {
                    ui.colored_label(egui::Color32::from_rgb(255, 110, 90), e);
                }
                ui.horizontal(|ui| {
                    submit |= ui.button(action).clicked();
                    if submit {
                        let p = PathBuf::from(self.path.trim());
                        // Replacing a file takes a second click (writes are atomic, but a good
                        // file should not go by accident).
                        if self.kind != DialogKind::Open && p.exists() && self.overwrite.as_ref() != Some(&p) {
                            self.error = Some(format!("{} exists: {action} again to replace it", p.display()));
                            self.overwrite = Some(p);
                            return;
                        }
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

/// A wind-data choice as the export dialog lists it.
fn wind_data_name(w: WindData) -> &'static str {
    match w {
        WindData::Off => "none",
        WindData::Attributes => "attributes",
        WindData::Colour => "attributes and COLOR_0",
    }
}
