//! Shape primitives of a growth volume in the tools panel: added at the plant, moved and scaled
//! by their fields, removed.

use glam::Vec3;
use serde_json::Value;

use crate::model::environment::volume::{GrowthVolume, Shape};

/// The shapes and obstacles of `volume` as a list; `selected` is the one whose fields are open
/// (shapes first, then obstacles).
pub(crate) fn shapes_ui(ui: &mut egui::Ui, volume: &mut GrowthVolume, selected: &mut Option<usize>) {
    ui.horizontal_wrapped(|ui| {
        ui.label("add");
        for (name, shape) in new_shapes() {
            if ui.button(name).clicked() {
                volume.shapes.push(shape);
                *selected = Some(volume.shapes.len() - 1);
            }
        }
        if ui.button("obstacle box").clicked() {
            volume.obstacles.push(Shape::Box {
                centre_m: Vec3::new(2.0, 1.5, 0.0),
                half_extents_m: Vec3::new(0.25, 1.5, 2.0),
            });
            *selected = Some(volume.shapes.len() + volume.obstacles.len() - 1);
        }
    });
    let n_shapes = volume.shapes.len();
    let mut remove = None;
    // Painted obstacle balls are many and small: counted, not listed one by one.
    let balls = volume
        .obstacles
        .iter()
        .filter(|o| matches!(o, Shape::Sphere { .. }))
        .count();
    if balls > 0 {
        ui.horizontal(|ui| {
            ui.label(format!("{balls} painted obstacle balls"));
            if ui.small_button("clear").clicked() {
                volume.obstacles.retain(|o| !matches!(o, Shape::Sphere { .. }));
                *selected = None;
            }
        });
    }
    let all = volume.shapes.iter_mut().chain(volume.obstacles.iter_mut());
    for (k, shape) in all.enumerate() {
        if k >= n_shapes && matches!(shape, Shape::Sphere { .. }) {
            continue;
        }
        let name = format!("{}{}", if k >= n_shapes { "obstacle " } else { "" }, shape_name(shape));
        let open = *selected == Some(k);
        ui.horizontal(|ui| {
            if ui.selectable_label(open, format!("{k}: {name}")).clicked() {
                *selected = if open { None } else { Some(k) };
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
        *selected = None;
    }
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
                    ui.label(crate::model::options::label_of(name));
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
                    ui.label(crate::model::options::label_of(name));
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
