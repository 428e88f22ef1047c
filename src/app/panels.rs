//! The parameter panels: every preset option, grouped, with its unit and its doc comment as the
//! tooltip — all read from the option structs' doc comments ([`crate::model::preset::schema`]),
//! so a new option appears here with its range and help without UI code. Also the sky, view
//! and stats panels.

use serde_json::Value;

use super::state::EditorState;
use super::viewport::Viewport;
use crate::model::preset::Preset;
use crate::model::preset::schema::{self, FieldInfo, Unit};

/// The groups of the parameters panel: title and the preset sections in it.
pub const GROUPS: &[(&str, &[&str])] = &[
    ("Growth", &["growth"]),
    ("Environment", &["environment"]),
    ("Allocation", &["allocation"]),
    ("Direction", &["direction"]),
    ("Shedding and widths", &["shedding", "pipe"]),
    ("Geometry", &["geometry"]),
    ("Leaves", &["leaves"]),
    ("LOD", &["lod"]),
];

/// "voxel_size_m" → "voxel size" (the unit is shown beside the value).
pub fn label_of(name: &str) -> String {
    let unit = Unit::from_name(name);
    let trimmed = match unit {
        Unit::Metres => name.strip_suffix("_m"),
        Unit::Radians => name.strip_suffix("_rad"),
        Unit::Pixels => name.strip_suffix("_px"),
        Unit::PerCubicMetre => name.strip_suffix("_per_m3"),
        Unit::Iterations if name != "iterations" => name.strip_suffix("_iterations"),
        _ => None,
    }
    .unwrap_or(name);
    trimmed.replace('_', " ")
}

/// The whole parameters panel.
pub fn parameters(ui: &mut egui::Ui, state: &mut EditorState) {
    let preset = &mut state.doc.preset;
    ui.horizontal(|ui| {
        ui.label("name");
        ui.text_edit_singleline(&mut preset.name).on_hover_text(doc("name"));
    });
    ui.horizontal(|ui| {
        ui.add(egui::DragValue::new(&mut preset.seed).prefix("seed "))
            .on_hover_text(doc("seed"));
    });
    if ui
        .button("New seed")
        .on_hover_text("Another random seed: the same species, another individual.")
        .clicked()
    {
        state.new_seed();
    }
    scrubber(ui, state);
    // Everything else through the preset's JSON tree, typed by the schema.
    let volume = state.doc.preset.volume.take();
    let mut tree = serde_json::to_value(&state.doc.preset).unwrap_or(Value::Null);
    let mut changed = false;
    for (k, (title, sections)) in GROUPS.iter().enumerate() {
        egui::CollapsingHeader::new(*title).default_open(k < 2).show(ui, |ui| {
            for section in *sections {
                if let Some(sub) = tree.get_mut(*section) {
                    changed |= edit_struct(ui, section, sub);
                }
            }
        });
    }
    if changed {
        match serde_json::from_value::<Preset>(tree) {
            Ok(p) => state.doc.preset = p,
            Err(e) => state.notice = Some(super::state::Notice::Error(format!("edit refused: {e}"))),
        }
    }
    state.doc.preset.volume = volume;
    sky_panel(ui, state);
}

fn doc(path: &str) -> String {
    schema::field(path).map(|f| f.doc.clone()).unwrap_or_default()
}

/// The iteration scrubber: any earlier iteration of the grown plant, without regrowing.
fn scrubber(ui: &mut egui::Ui, state: &mut EditorState) {
    let Some(grown) = state.grown.clone() else { return };
    let last = grown.report.iterations_run;
    let mut it = state.scrub_iteration.unwrap_or(last).min(last);
    let r = ui
        .add(egui::Slider::new(&mut it, 0..=last.max(1)).text("show iteration"))
        .on_hover_text("Shows the plant as it was after this iteration, from the growth already run (no regrowth).");
    if r.changed() {
        state.scrub_iteration = (it < last).then_some(it);
    }
}

/// Edits one struct of the preset (a JSON object) field by field.
fn edit_struct(ui: &mut egui::Ui, path: &str, value: &mut Value) -> bool {
    let Value::Object(map) = value else { return false };
    let mut changed = false;
    // The environment shows only the chosen kind's settings.
    let kind = map.get("kind").and_then(Value::as_str).map(str::to_string);
    let keys: Vec<String> = map.keys().cloned().collect();
    let order: Vec<String> = field_order(path).unwrap_or(keys);
    for key in order {
        let Some(v) = map.get_mut(&key) else { continue };
        let sub = format!("{path}.{key}");
        let Some(info) = schema::field(&sub) else { continue };
        if path == "environment" {
            let hidden = match key.as_str() {
                "shadow" => kind.as_deref() != Some("ShadowPropagation"),
                "markers" => kind.as_deref() != Some("SpaceColonisation"),
                _ => false,
            };
            if hidden {
                continue;
            }
        }
        if schema::struct_info(&info.ty).is_some() {
            ui.label(egui::RichText::new(label_of(&key)).strong())
                .on_hover_text(&info.doc);
            ui.indent(&sub, |ui| changed |= edit_struct(ui, &sub, v));
        } else {
            changed |= edit_field(ui, &sub, info, v);
        }
    }
    changed
}

/// Field names of the struct at `path` in source order.
fn field_order(path: &str) -> Option<Vec<String>> {
    let mut info = schema::struct_info("Preset")?;
    for seg in path.split('.') {
        let f = info.fields.iter().find(|f| f.name == seg)?;
        info = schema::struct_info(&f.ty)?;
    }
    Some(info.fields.iter().map(|f| f.name.clone()).collect())
}

/// One field's widget, chosen by its type; returns whether it changed.
fn edit_field(ui: &mut egui::Ui, path: &str, info: &FieldInfo, value: &mut Value) -> bool {
    let label = label_of(&info.name);
    let ty = info.ty.as_str();
    let response = match ty {
        "bool" => {
            let mut b = value.as_bool().unwrap_or(false);
            let r = ui.checkbox(&mut b, label);
            if r.changed() {
                *value = Value::Bool(b);
            }
            r
        }
        "f32" | "f64" | "u32" | "u64" | "u16" => {
            let integer = ty.starts_with('u');
            let mut v = value.as_f64().unwrap_or(0.0);
            let degrees = info.unit == Unit::Radians;
            let (lo, hi) = info.range.unwrap_or((f64::MIN, f64::MAX));
            let to_ui = |x: f64| if degrees { x.to_degrees() } else { x };
            let (lo_ui, hi_ui) = (to_ui(lo), to_ui(hi));
            let mut shown = to_ui(v);
            let suffix = if degrees {
                "°".to_string()
            } else if info.unit.suffix().is_empty() {
                String::new()
            } else {
                format!(" {}", info.unit.suffix())
            };
            let r = if hi_ui < 1e10 && lo_ui > -1e10 {
                let log = hi_ui / lo_ui.max(1e-9) > 1000.0 && lo_ui >= 0.0;
                let mut s = egui::Slider::new(&mut shown, lo_ui..=hi_ui)
                    .text(&label)
                    .logarithmic(log)
                    .suffix(suffix)
                    .clamping(egui::SliderClamping::Always);
                if integer {
                    s = s.integer();
                }
                ui.add(s)
            } else {
                ui.horizontal(|ui| {
                    let r = ui.add(
                        egui::DragValue::new(&mut shown)
                            .range(lo_ui..=hi_ui)
                            .suffix(suffix)
                            .speed(if integer { 1.0 } else { 0.01 }),
                    );
                    ui.label(&label);
                    r
                })
                .inner
            };
            if r.changed() {
                v = if degrees { shown.to_radians() } else { shown };
                *value = if integer {
                    Value::from(v.round().max(0.0) as u64)
                } else {
                    Value::from(v)
                };
            }
            r
        }
        "String" => {
            let mut s = value.as_str().unwrap_or("").to_string();
            let r = ui.horizontal(|ui| {
                ui.label(&label);
                ui.text_edit_singleline(&mut s)
            });
            if r.inner.changed() {
                *value = Value::String(s);
            }
            r.inner
        }
        "[f32; 3]" if info.name.contains("colour") => {
            let mut c = rgb_of(value);
            let r = ui.horizontal(|ui| {
                let r = ui.color_edit_button_rgb(&mut c);
                ui.label(&label);
                r
            });
            if r.inner.changed() {
                *value = Value::from(c.iter().map(|&x| x as f64).collect::<Vec<_>>());
            }
            r.inner
        }
        "[f32; 3]" | "[f64; 3]" => {
            // f64 straight from the tree: world offsets need more than f32.
            let mut c = [0.0f64; 3];
            for (k, x) in value.as_array().into_iter().flatten().enumerate().take(3) {
                c[k] = x.as_f64().unwrap_or(0.0);
            }
            let r = ui.horizontal(|ui| {
                let mut any = ui.label(&label);
                for x in &mut c {
                    any = any.union(ui.add(egui::DragValue::new(x).speed(0.05).suffix(" m")));
                }
                any
            });
            if r.inner.changed() {
                *value = Value::from(c.to_vec());
            }
            r.inner
        }
        _ => match schema::enum_info(ty) {
            Some(e) => {
                let mut current = value.as_str().unwrap_or("").to_string();
                let before = current.clone();
                let r = egui::ComboBox::from_label(&label)
                    .selected_text(&current)
                    .show_ui(ui, |ui| {
                        for (variant, vdoc) in &e.variants {
                            ui.selectable_value(&mut current, variant.clone(), variant)
                                .on_hover_text(vdoc);
                        }
                    })
                    .response;
                if current != before {
                    *value = Value::String(current);
                    return true;
                }
                r
            }
            None => return false,
        },
    };
    let changed = response.changed();
    response.on_hover_text(format!("{}\n\n{path}", info.doc));
    changed
}

fn rgb_of(value: &Value) -> [f32; 3] {
    let mut c = [0.0; 3];
    for (k, x) in value.as_array().into_iter().flatten().enumerate().take(3) {
        c[k] = x.as_f64().unwrap_or(0.0) as f32;
    }
    c
}

/// Sky and light: turbidity, sun, exposure, transmission.
fn sky_panel(ui: &mut egui::Ui, state: &mut EditorState) {
    egui::CollapsingHeader::new("Sky and light").show(ui, |ui| {
        let sky = &mut state.doc.sky;
        ui.add(egui::Slider::new(&mut sky.turbidity, 2.0..=10.0).text("turbidity"))
            .on_hover_text("Haze of the Preetham sky: 2 very clear, 3 clear, 6 hazy, 10 very hazy.");
        let mut elev = sky.sun_elevation_rad.to_degrees();
        if ui
            .add(
                egui::Slider::new(&mut elev, -18.0..=90.0)
                    .text("sun elevation")
                    .suffix("°"),
            )
            .on_hover_text("Sun height above the horizon; below 0 the sky dims through twilight.")
            .changed()
        {
            sky.sun_elevation_rad = elev.to_radians();
        }
        let mut az = sky.sun_azimuth_rad.to_degrees();
        if ui
            .add(egui::Slider::new(&mut az, 0.0..=360.0).text("sun azimuth").suffix("°"))
            .on_hover_text("Sun direction clockwise from north (−Z): 90° east (+X), 180° south (+Z).")
            .changed()
        {
            sky.sun_azimuth_rad = az.to_radians();
        }
        ui.add(
            egui::Slider::new(&mut sky.exposure_compensation_ev, -4.0..=4.0)
                .text("exposure")
                .suffix(" EV"),
        )
        .on_hover_text("Compensation on the metered exposure (+1 EV is twice as bright).");
        ui.checkbox(&mut sky.leaf_transmission, "leaf transmission")
            .on_hover_text("Light through the leaves (KHR_materials_diffuse_transmission); off to see what it adds.");
        ui.checkbox(&mut sky.sun_disc, "sun disc");
    });
}

/// View options: level of detail distance, grid, resolution.
pub fn view_panel(ui: &mut egui::Ui, viewport: &mut Viewport) {
    ui.heading("View");
    ui.checkbox(&mut viewport.full_detail, "full detail")
        .on_hover_text("Every leaf and the finest bark, whatever the distance.");
    ui.add_enabled_ui(!viewport.full_detail, |ui| {
        ui.checkbox(&mut viewport.lod_from_camera, "detail from camera distance")
            .on_hover_text("Stochastic pruning follows the camera: zoom out and leaves thin out, the survivors grow.");
        ui.add_enabled(
            !viewport.lod_from_camera,
            egui::Slider::new(&mut viewport.lod_distance_m, 1.0..=2000.0)
                .logarithmic(true)
                .text("LOD distance")
                .suffix(" m"),
        )
        .on_hover_text("Distance the level of detail is chosen for (the camera stays where it is).");
    });
    ui.add_enabled(
        !viewport.full_detail,
        egui::Checkbox::new(&mut viewport.contrast_correction, "contrast correction"),
    )
    .on_hover_text(
        "Pull each kept leaf's shading toward the plant's mean by √λ (Cook et al. 2007): fewer leaves behind a \
         pixel vary more. docs/tradeoff measures what it buys (little, on the oak).",
    );
    let mut grid = viewport.grid_m.is_some();
    ui.horizontal(|ui| {
        ui.checkbox(&mut grid, "ground grid");
        let mut spacing = viewport.grid_m.unwrap_or(1.0);
        ui.add_enabled(
            grid,
            egui::DragValue::new(&mut spacing).range(0.01..=100.0).suffix(" m"),
        );
        viewport.grid_m = grid.then_some(spacing);
    });
    ui.add(egui::Slider::new(&mut viewport.resolution_scale, super::viewport::RESOLUTION_SCALE).text("resolution"))
        .on_hover_text("Fraction of the window's pixels rendered; lower is faster on software drivers.");
    ui.label(format!("camera distance {:.1} m", viewport.camera.distance_m));
}

/// Stats: skeleton, leaves, triangles per level, timings.
pub fn stats(ui: &mut egui::Ui, state: &EditorState, viewport: &Viewport, frame_ms: Option<f64>) {
    ui.heading("Stats");
    egui::Grid::new("stats").num_columns(2).show(ui, |ui| {
        let row = |ui: &mut egui::Ui, k: &str, v: String| {
            ui.label(k);
            ui.label(v);
            ui.end_row();
        };
        if let Some(s) = &state.shown {
            row(ui, "iteration", s.iteration.to_string());
            row(ui, "internodes", s.stats.internodes.to_string());
            row(ui, "leaves", s.mesh.leaves.len().to_string());
            row(ui, "height", format!("{:.2} m", s.stats.height_m));
            row(ui, "triangles per LOD", format!("{:?}", s.mesh.triangles_per_lod()));
            row(ui, "mesh", format!("{:.0} ms", s.mesh_secs * 1e3));
        }
        if let Some(g) = &state.grown {
            row(
                ui,
                "growth",
                format!("{:.0} ms ({:?})", g.grow_secs * 1e3, g.report.stop_reason),
            );
            row(
                ui,
                "snapshots",
                format!(
                    "{} kept, {:.1} MB",
                    g.snapshots.iterations().len(),
                    g.snapshots.bytes() as f64 / 1e6
                ),
            );
        }
        if let Some(r) = &viewport.report {
            row(
                ui,
                "leaves drawn",
                format!("{} (λ {:.3})", r.frame.leaves_drawn, r.frame.lod.kept_fraction),
            );
            row(ui, "bark level", r.frame.lod.bark_level.to_string());
            row(ui, "render size", format!("{}×{} px", r.size_px[0], r.size_px[1]));
            row(ui, "encode", format!("{:.1} ms", r.encode_ms));
        }
        if let Some(ms) = frame_ms {
            row(ui, "frame", format!("{ms:.1} ms"));
        }
    });
}
