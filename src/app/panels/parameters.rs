//! The parameters panel: every preset option, grouped, with its unit, range and doc as the
//! tooltip, all from the option schema ([`crate::model::preset::schema`]), so a new option
//! appears here with its range and help without UI code.

use serde_json::Value;

use crate::app::state::{EditorState, Notice};
use crate::model::options::{Field, Kind, Unit};
use crate::model::preset::{Preset, schema};

/// The groups of the parameters panel: title and the preset sections in it. Every section of
/// the preset is in one group (a test checks), except the volume, which the Volume panel paints.
pub(crate) const GROUPS: &[(&str, &[&str])] = &[
    ("Growth", &["growth"]),
    ("Environment", &["environment"]),
    ("Allocation", &["allocation"]),
    ("Direction", &["direction"]),
    ("Shedding and widths", &["shedding", "pipe"]),
    ("Geometry", &["geometry"]),
    ("Leaves", &["leaves"]),
    ("LOD", &["lod"]),
];

/// The whole parameters panel.
pub(crate) fn parameters(ui: &mut egui::Ui, state: &mut EditorState) {
    let preset = &mut state.doc.preset;
    ui.horizontal(|ui| {
        ui.label("name");
        ui.text_edit_singleline(&mut preset.name).on_hover_text(help("name"));
    });
    ui.horizontal(|ui| {
        ui.add(egui::DragValue::new(&mut preset.seed).prefix("seed "))
            .on_hover_text(help("seed"));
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
                    changed |= edit_section(ui, section, sub);
                }
            }
        });
    }
    if changed {
        match serde_json::from_value::<Preset>(tree) {
            Ok(p) => state.doc.preset = p,
            Err(e) => state.notice = Some(Notice::Error(format!("edit refused: {e}"))),
        }
    }
    state.doc.preset.volume = volume;
    super::sky::sky_panel(ui, state);
}

/// The tooltip of the option at `path`.
fn help(path: &str) -> String {
    schema().field(path).map(Field::help).unwrap_or_default()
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

/// Edits the section at `path` (a JSON object) field by field, in declaration order.
fn edit_section(ui: &mut egui::Ui, path: &str, value: &mut Value) -> bool {
    let Some(section) = schema().section_at(path) else {
        return false;
    };
    let Value::Object(map) = value else { return false };
    let mut changed = false;
    // The environment shows only the chosen kind's settings.
    let kind = map.get("kind").and_then(Value::as_str).map(str::to_string);
    for field in section.fields {
        let Some(v) = map.get_mut(field.name) else { continue };
        let sub = format!("{path}.{}", field.name);
        if path == "environment" {
            let hidden = match field.name {
                "shadow" => kind.as_deref() != Some("ShadowPropagation"),
                "markers" => kind.as_deref() != Some("SpaceColonisation"),
                _ => false,
            };
            if hidden {
                continue;
            }
        }
        if field.section().is_some() {
            ui.label(egui::RichText::new(field.label()).strong())
                .on_hover_text(field.doc());
            ui.indent(&sub, |ui| changed |= edit_section(ui, &sub, v));
        } else {
            changed |= edit_field(ui, &sub, field, v);
        }
    }
    changed
}

/// One field's widget, chosen by its kind; returns whether it changed.
fn edit_field(ui: &mut egui::Ui, path: &str, field: &Field, value: &mut Value) -> bool {
    let label = field.label();
    let response = match field.kind {
        Kind::Bool => {
            let mut b = value.as_bool().unwrap_or(false);
            let r = ui.checkbox(&mut b, label);
            if r.changed() {
                *value = Value::Bool(b);
            }
            r
        }
        Kind::F32 | Kind::F64 | Kind::U32 | Kind::U64 => number(ui, field, &label, value),
        Kind::Text => {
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
        Kind::F32x3 if field.name.contains("colour") => {
            let mut c = [0.0f32; 3];
            for (k, x) in value.as_array().into_iter().flatten().enumerate().take(3) {
                c[k] = x.as_f64().unwrap_or(0.0) as f32;
            }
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
        Kind::F32x3 | Kind::F64x3 => {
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
        Kind::Choice(choice) => {
            let mut current = value.as_str().unwrap_or("").to_string();
            let before = current.clone();
            let r = egui::ComboBox::from_label(&label)
                .selected_text(&current)
                .show_ui(ui, |ui| {
                    for (variant, vdoc) in choice.variants() {
                        ui.selectable_value(&mut current, variant.to_string(), variant)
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
        Kind::Section(_) | Kind::Volume => return false,
    };
    let changed = response.changed();
    response.on_hover_text(format!("{}\n\n{path}", field.help()));
    changed
}

/// A number's slider (a drag value where the range is too wide for one), in degrees for
/// radians, logarithmic over wide positive ranges.
fn number(ui: &mut egui::Ui, field: &Field, label: &str, value: &mut Value) -> egui::Response {
    let integer = field.kind.is_integer();
    let degrees = field.unit() == Unit::Radians;
    let (lo, hi) = field.range.unwrap_or((f64::MIN, f64::MAX));
    let to_ui = |x: f64| if degrees { x.to_degrees() } else { x };
    let (lo_ui, hi_ui) = (to_ui(lo), to_ui(hi));
    let mut shown = to_ui(value.as_f64().unwrap_or(0.0));
    let suffix = if degrees {
        "°".to_string()
    } else if field.unit().suffix().is_empty() {
        String::new()
    } else {
        format!(" {}", field.unit().suffix())
    };
    let r = if hi_ui < 1e10 && lo_ui > -1e10 {
        let log = hi_ui / lo_ui.max(1e-9) > 1000.0 && lo_ui >= 0.0;
        let mut s = egui::Slider::new(&mut shown, lo_ui..=hi_ui)
            .text(label)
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
            ui.label(label);
            r
        })
        .inner
    };
    if r.changed() {
        let v = if degrees { shown.to_radians() } else { shown };
        *value = if integer {
            Value::from(v.round().max(0.0) as u64)
        } else {
            Value::from(v)
        };
    }
    r
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_preset_section_has_an_editor_group() {
        let grouped: Vec<&str> = GROUPS.iter().flat_map(|(_, s)| s.iter().copied()).collect();
        for field in schema().fields {
            let painted_elsewhere = matches!(field.kind, Kind::Volume);
            if field.section().is_some() && !painted_elsewhere {
                assert!(
                    grouped.contains(&field.name),
                    "preset section `{}` is in no group of panels::GROUPS: the editor would not show it",
                    field.name
                );
            }
        }
        for name in &grouped {
            let field = schema().field(name);
            assert!(
                field.is_some_and(|f| f.section().is_some()),
                "GROUPS names `{name}`, which is no section of the preset"
            );
        }
        let mut sorted = grouped.clone();
        sorted.sort_unstable();
        sorted.dedup();
        assert_eq!(sorted.len(), grouped.len(), "a section is in two groups");
    }
}
