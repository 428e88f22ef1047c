//! The Scene panel and the viewport's scene tools: the plant list (click to select), the
//! selected plant's preset, seed, place and yaw, the scatter entries, and the tools that select,
//! place and move plants by clicking the ground (a ray from the eye through the cursor to
//! y = 0). Edits go to [`SceneState::doc`]; the state regrows the stand once no drag holds it.

use std::path::{Path, PathBuf};

use glam::Vec3;

use super::scene_doc::{Pick, SCATTERED_READ_ONLY, SceneState};
use super::viewport::Viewport;
use crate::model::environment::volume::Shape;
use crate::model::scene::{Scatter, Species};

/// What a left click (or drag) on the ground does in a scene.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SceneTool {
    /// Click a plant to select it; drag to orbit.
    Select,
    /// Click the ground to plant the chosen preset there; drag to orbit.
    Place,
    /// Click or drag on the ground to move the selected plant there; right drag orbits.
    Move,
}

/// The scene tools' settings.
pub struct SceneTools {
    /// Current tool.
    pub tool: SceneTool,
    /// The presets folder (the editor's browser folder) whose files the preset lists offer.
    presets_dir: PathBuf,
    presets: Option<Vec<PathBuf>>,
}

/// Least distance (m) a click selects a plant from (the crown's half-width when it is more).
const PICK_MIN_M: f32 = 1.5;

/// Hover text of the plant list: what can be edited, and how scattered plants are.
const LIST_HELP: &str = "plants[i] are placed one by one in the file: select to edit their preset, seed, \
    place and yaw, move them (Move tool) or delete them (Delete). scatter[i] #k are generated \
    from their scatter entry (seed, density, spacing, species): edit the entry, or press Bake \
    scatter to plants to turn them into plants[] entries that can be edited one by one. A scatter \
    keeps its spacing from the plants[] entries, so placing, moving or deleting one samples the \
    scatter again around it: bake first to keep every scattered plant where it is.";

impl SceneTools {
    /// Tools over the presets in `presets_dir`.
    pub fn new(presets_dir: PathBuf) -> Self {
        Self {
            tool: SceneTool::Select,
            presets_dir,
            presets: None,
        }
    }

    /// The .ron files of the presets folder, read once.
    fn presets(&mut self) -> &[PathBuf] {
        self.presets.get_or_insert_with(|| {
            let mut v: Vec<PathBuf> = std::fs::read_dir(&self.presets_dir)
                .map(|rd| {
                    rd.filter_map(|e| e.ok().map(|e| e.path()))
                        .filter(|p| p.extension().is_some_and(|e| e == "ron"))
                        .collect()
                })
                .unwrap_or_default();
            v.sort();
            v
        })
    }
}

/// A preset path's short name for lists: its file stem.
fn short(p: &Path) -> String {
    p.file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| p.display().to_string())
}

/// A combo box choosing a preset file (relative to the scene's folder) among the presets
/// folder's and those the scene names; true when it changed.
fn preset_combo(ui: &mut egui::Ui, label: &str, id: &str, value: &mut PathBuf, choices: &[PathBuf]) -> bool {
    let mut changed = false;
    egui::ComboBox::new(id, label)
        .selected_text(short(value))
        .show_ui(ui, |ui| {
            for c in choices {
                let r = ui
                    .selectable_label(c == value, short(c))
                    .on_hover_text(c.display().to_string());
                if r.clicked() && c != value {
                    *value = c.clone();
                    changed = true;
                }
            }
        });
    changed
}

/// The Scene panel. Returns a message for the status bar when an action was refused.
pub(crate) fn scene_panel(
    ui: &mut egui::Ui,
    scene: &mut SceneState,
    tools: &mut SceneTools,
    viewport: &Viewport,
) -> Option<String> {
    let mut refused = None;
    // Presets offered: the folder's, then any the scene names that it lacks.
    let mut choices: Vec<PathBuf> = tools.presets().iter().map(|p| scene.preset_path_of(p)).collect();
    let named = scene.doc.plants.iter().map(|p| p.preset.clone()).chain(
        scene
            .doc
            .scatter
            .iter()
            .flat_map(|s| s.species.iter().map(|sp| sp.preset.clone())),
    );
    for p in named {
        if !choices.contains(&p) {
            choices.push(p);
        }
    }

    ui.heading("Scene");
    ui.horizontal(|ui| {
        let l = ui.label("name");
        ui.text_edit_singleline(&mut scene.doc.name).labelled_by(l.id);
    });
    ui.add(
        egui::DragValue::new(&mut scene.doc.ground_half_size_m)
            .range(1.0..=5000.0)
            .speed(0.5)
            .prefix("ground half-size ")
            .suffix(" m"),
    );
    let mut aged = scene.doc.iterations.is_some();
    ui.horizontal(|ui| {
        if ui
            .checkbox(&mut aged, "stand age")
            .on_hover_text("every plant grows to this stand iteration (else each its preset's iterations)")
            .changed()
        {
            scene.doc.iterations = aged.then_some(scene.doc.iterations.unwrap_or(50));
        }
        if let Some(n) = scene.doc.iterations.as_mut() {
            ui.add(egui::DragValue::new(n).range(0..=10_000).suffix(" iterations"));
        }
    });
    match scene.progress_text() {
        Some(t) => {
            ui.label(format!("growing: {t}"));
        }
        None => {
            if let Some(g) = &scene.grown {
                ui.label(format!(
                    "{} plants, {} iterations; grown in {:.1} s, meshed in {:.1} s",
                    g.plants.len(),
                    g.iterations,
                    g.grow_secs,
                    g.mesh_secs
                ));
            }
        }
    }
    if let Some(r) = &viewport.stand_report {
        ui.label(format!(
            "drawn: {} triangles, {} leaves ({:.0} ms)",
            r.triangles, r.leaves_drawn, r.encode_ms
        ));
    }
    if let Some(e) = &scene.layout_error {
        ui.colored_label(egui::Color32::from_rgb(255, 110, 90), e);
    }

    ui.separator();
    ui.horizontal(|ui| {
        ui.selectable_value(&mut tools.tool, SceneTool::Select, "Select")
            .on_hover_text("click a plant (or its trunk's place on the ground) to select it; drag to orbit");
        ui.selectable_value(&mut tools.tool, SceneTool::Place, "Place")
            .on_hover_text(
                "click the ground to plant the preset below there (a scatter is sampled again around it: \
                 bake it first to keep its plants where they are)",
            );
        ui.selectable_value(&mut tools.tool, SceneTool::Move, "Move")
            .on_hover_text("click or drag on the ground to move the selected plant; right drag orbits");
    });
    let mut place = scene.place_preset.clone().unwrap_or_default();
    if preset_combo(ui, "preset to place", "place preset", &mut place, &choices) {
        scene.place_preset = Some(place);
    }

    ui.separator();
    ui.label("Plants").on_hover_text(LIST_HELP);
    let rows = scene.rows();
    egui::ScrollArea::vertical()
        .id_salt("scene plants")
        .max_height(220.0)
        .show(ui, |ui| {
            for r in &rows {
                let text = format!(
                    "{}  {}  seed {}  ({:.1}, {:.1})  {:.0}°",
                    r.label,
                    short(&r.preset),
                    r.seed,
                    r.position_m[0],
                    r.position_m[1],
                    r.yaw_deg
                );
                let selected = scene.selected == Some(r.pick);
                if ui.selectable_label(selected, text).on_hover_text(LIST_HELP).clicked() {
                    scene.selected = Some(r.pick);
                }
            }
        });

    ui.separator();
    match scene.selected {
        Some(Pick::Plant(i)) if i < scene.doc.plants.len() => {
            ui.label(format!("plants[{i}]"));
            let p = &mut scene.doc.plants[i];
            preset_combo(ui, "preset", "plant preset", &mut p.preset, &choices);
            ui.horizontal(|ui| {
                ui.add(egui::DragValue::new(&mut p.seed).prefix("seed "));
                if ui.button("New seed").clicked() {
                    p.seed = crate::model::seed::mix64(p.seed.wrapping_add(1)) % 1_000_000;
                }
            });
            let h = scene.doc.ground_half_size_m;
            ui.horizontal(|ui| {
                ui.add(
                    egui::DragValue::new(&mut p.position_m[0])
                        .range(-h..=h)
                        .speed(0.1)
                        .prefix("x ")
                        .suffix(" m"),
                );
                ui.add(
                    egui::DragValue::new(&mut p.position_m[1])
                        .range(-h..=h)
                        .speed(0.1)
                        .prefix("z ")
                        .suffix(" m"),
                );
            });
            ui.horizontal(|ui| {
                ui.add(
                    egui::DragValue::new(&mut p.yaw_deg)
                        .range(-360.0..=360.0)
                        .prefix("yaw ")
                        .suffix("°"),
                );
                ui.add(
                    egui::DragValue::new(&mut p.start_iteration)
                        .range(0..=10_000)
                        .prefix("starts at "),
                );
            });
            if ui.button("Delete plant  (Del)").clicked() {
                refused = scene.delete_selected().err();
            }
        }
        Some(Pick::Scattered(k)) => {
            if let Some(r) = scene.row(Pick::Scattered(k)) {
                ui.label(format!("{} ({}, seed {})", r.label, short(&r.preset), r.seed))
                    .on_hover_text(SCATTERED_READ_ONLY);
                ui.label("generated by its scatter entry")
                    .on_hover_text(SCATTERED_READ_ONLY);
            }
        }
        _ => {
            ui.label("no plant selected");
        }
    }

    ui.separator();
    egui::CollapsingHeader::new("Scatter")
        .default_open(true)
        .show(ui, |ui| {
            let mut remove = None;
            for (i, s) in scene.doc.scatter.iter_mut().enumerate() {
                ui.push_id(("scatter", i), |ui| {
                    ui.label(format!("scatter[{i}]"));
                    ui.horizontal(|ui| {
                        ui.add(egui::DragValue::new(&mut s.seed).prefix("seed "));
                        ui.add(
                            egui::DragValue::new(&mut s.density_per_ha)
                                .range(0.0..=10_000.0)
                                .suffix(" per ha"),
                        );
                    });
                    ui.horizontal(|ui| {
                        ui.add(
                            egui::DragValue::new(&mut s.min_spacing_m)
                                .range(0.1..=1000.0)
                                .speed(0.1)
                                .prefix("spacing ")
                                .suffix(" m"),
                        );
                        ui.add(
                            egui::DragValue::new(&mut s.margin_m)
                                .range(0.0..=1000.0)
                                .speed(0.1)
                                .prefix("margin ")
                                .suffix(" m"),
                        );
                    });
                    let mut drop_species = None;
                    for (k, sp) in s.species.iter_mut().enumerate() {
                        ui.horizontal(|ui| {
                            preset_combo(ui, "", &format!("species {i} {k}"), &mut sp.preset, &choices);
                            ui.add(
                                egui::DragValue::new(&mut sp.weight)
                                    .range(0.001..=1000.0)
                                    .speed(0.05)
                                    .prefix("weight "),
                            );
                            if ui.small_button("remove").on_hover_text("remove this species").clicked() {
                                drop_species = Some(k);
                            }
                        });
                    }
                    if let Some(k) = drop_species {
                        s.species.remove(k);
                    }
                    ui.horizontal(|ui| {
                        if ui.button("Add species").clicked()
                            && let Some(p) = s
                                .species
                                .last()
                                .map(|sp| sp.preset.clone())
                                .or(choices.first().cloned())
                        {
                            s.species.push(Species { preset: p, weight: 1.0 });
                        }
                        if ui.button("Remove scatter").clicked() {
                            remove = Some(i);
                        }
                    });
                });
            }
            if let Some(i) = remove {
                scene.doc.scatter.remove(i);
                scene.selected = None;
            }
            ui.horizontal(|ui| {
                if ui.button("Add scatter").clicked()
                    && let Some(p) = scene.place_preset.clone().or(choices.first().cloned())
                {
                    scene.doc.scatter.push(Scatter {
                        seed: scene.doc.scatter.len() as u64 + 1,
                        density_per_ha: 50.0,
                        min_spacing_m: 4.0,
                        species: vec![Species { preset: p, weight: 1.0 }],
                        start_iteration: 0,
                        margin_m: 1.0,
                    });
                }
                if ui
                    .add_enabled(
                        !scene.doc.scatter.is_empty(),
                        egui::Button::new("Bake scatter to plants"),
                    )
                    .on_hover_text(
                        "turn every scattered plant into a plants[] entry (same preset, seed, place and yaw) \
                         and remove the scatter entries: the stand grows the same, and each plant can then \
                         be moved, reseeded or deleted",
                    )
                    .clicked()
                {
                    refused = scene.bake_scatter().err();
                }
            });
        });
    refused
}

/// Where the ray through screen point `pos` meets the ground (y = 0), as `(x, z)` (m).
pub(crate) fn ground_point(viewport: &Viewport, pos: egui::Pos2) -> Option<[f32; 2]> {
    let (origin, dir) = viewport.ray(pos)?;
    if dir.y >= -1e-6 {
        return None;
    }
    let t = -origin.y / dir.y;
    let p = origin + t * dir;
    p.is_finite().then_some([p.x, p.z])
}

/// What a scene tool did with this frame's input.
pub(crate) struct ToolOutcome {
    /// The primary drag was the tool's (the Move tool): the caller orbits with the right button.
    pub drags: bool,
    /// A line for the status bar: what was done, or (`Err`) why it was refused.
    pub said: Option<Result<String, String>>,
}

/// The scene tools' clicks and drags in the viewport.
pub(crate) fn handle_input(
    response: &egui::Response,
    scene: &mut SceneState,
    tools: &SceneTools,
    viewport: &Viewport,
) -> ToolOutcome {
    let at = response.interact_pointer_pos().and_then(|p| ground_point(viewport, p));
    let mut said = None;
    let drags = tools.tool == SceneTool::Move;
    match tools.tool {
        SceneTool::Select => {
            if response.clicked()
                && let Some(at) = at
            {
                scene.selected = scene.pick_at(at, PICK_MIN_M);
            }
        }
        SceneTool::Place => {
            if response.clicked() {
                said = Some(match at {
                    None => Err("click the ground to place a plant".to_string()),
                    Some(at) => scene.place(at).map(|()| {
                        format!(
                            "placed plants[{}] at ({:.2}, {:.2}) m",
                            scene.doc.plants.len() - 1,
                            at[0],
                            at[1]
                        )
                    }),
                });
            }
        }
        SceneTool::Move => {
            let moving = response.clicked() || response.dragged_by(egui::PointerButton::Primary);
            if moving
                && let Some(at) = at
                && let Err(e) = scene.move_selected(at)
            {
                said = Some(Err(e));
            }
        }
    }
    ToolOutcome { drags, said }
}

/// A ring on the ground at every plant's trunk (the selected one filled), so placements show
/// at once, before the stand has regrown.
pub(crate) fn overlay(ui: &egui::Ui, scene: &SceneState, viewport: &Viewport) {
    let clip = viewport.clip_from_world();
    let painter = ui.painter().with_clip_rect(viewport.rect);
    // The scene's ground square (the renderer's ground reaches further, for shadows and the
    // horizon): plants are placed inside it.
    let h = scene.doc.ground_half_size_m;
    let corners = [(-h, -h), (h, -h), (h, h), (-h, h)];
    let edge = egui::Stroke::new(1.0, egui::Color32::from_rgba_unmultiplied(255, 255, 255, 120));
    for k in 0..4 {
        let (a, b) = (corners[k], corners[(k + 1) % 4]);
        // Each edge in pieces, so a camera inside the square still draws the parts before it.
        for j in 0..16 {
            let at = |t: f32| Vec3::new(a.0 + (b.0 - a.0) * t, 0.0, a.1 + (b.1 - a.1) * t);
            let (t0, t1) = (j as f32 / 16.0, (j + 1) as f32 / 16.0);
            if let (Some(p), Some(q)) = (viewport.project(&clip, at(t0)), viewport.project(&clip, at(t1))) {
                painter.line_segment([p, q], edge);
            }
        }
    }
    // Obstacles as wireframes: the stand renderer draws plants and ground only, and a wall's
    // place is what a user places trees beside.
    let wire = egui::Stroke::new(1.5, egui::Color32::from_rgb(235, 150, 90));
    for o in &scene.doc.obstacles {
        for (a, b) in shape_edges(o) {
            if let (Some(p), Some(q)) = (viewport.project(&clip, a), viewport.project(&clip, b)) {
                painter.line_segment([p, q], wire);
            }
        }
    }
    for r in scene.rows() {
        let Some(p) = viewport.project(&clip, Vec3::new(r.position_m[0], 0.0, r.position_m[1])) else {
            continue;
        };
        let selected = scene.selected == Some(r.pick);
        let colour = match (selected, r.pick) {
            (true, _) => egui::Color32::from_rgb(255, 210, 60),
            (false, Pick::Plant(_)) => egui::Color32::WHITE,
            (false, Pick::Scattered(_)) => egui::Color32::from_gray(170),
        };
        if selected {
            painter.circle_filled(p, 6.0, colour);
        }
        painter.circle_stroke(p, 8.0, egui::Stroke::new(1.5, colour));
    }
}

/// Line segments outlining `shape` (m): a box's twelve edges; a cylinder's or cone's rims and
/// sides; a ball's or ellipsoid's three axis circles.
fn shape_edges(shape: &Shape) -> Vec<(Vec3, Vec3)> {
    const N: usize = 32;
    // A closed ring of N segments: centre plus `u` cos t plus `v` sin t.
    let ring = |c: Vec3, u: Vec3, v: Vec3| -> Vec<(Vec3, Vec3)> {
        let at = |k: usize| {
            let t = k as f32 / N as f32 * std::f32::consts::TAU;
            c + u * t.cos() + v * t.sin()
        };
        (0..N).map(|k| (at(k), at(k + 1))).collect()
    };
    match *shape {
        Shape::Box {
            centre_m,
            half_extents_m: h,
        } => {
            let corner = |k: usize| {
                centre_m
                    + Vec3::new(
                        if k & 1 == 0 { -h.x } else { h.x },
                        if k & 2 == 0 { -h.y } else { h.y },
                        if k & 4 == 0 { -h.z } else { h.z },
                    )
            };
            // Corners differing in one bit share an edge.
            (0..8)
                .flat_map(|a| [1, 2, 4].map(move |bit| (a, a | bit)))
                .filter(|&(a, b)| a != b)
                .map(|(a, b)| (corner(a), corner(b)))
                .collect()
        }
        Shape::Cylinder {
            base_centre_m: c,
            radius_m: r,
            height_m: ht,
        } => {
            let up = Vec3::Y * ht;
            let mut e = ring(c, Vec3::X * r, Vec3::Z * r);
            e.extend(ring(c + up, Vec3::X * r, Vec3::Z * r));
            e.extend([Vec3::X, Vec3::Z, -Vec3::X, -Vec3::Z].map(|d| (c + d * r, c + d * r + up)));
            e
        }
        Shape::Cone {
            base_centre_m: c,
            radius_m: r,
            height_m: ht,
        } => {
            let apex = c + Vec3::Y * ht;
            let mut e = ring(c, Vec3::X * r, Vec3::Z * r);
            e.extend([Vec3::X, Vec3::Z, -Vec3::X, -Vec3::Z].map(|d| (c + d * r, apex)));
            e
        }
        Shape::Sphere { centre_m, radius_m } => ellipsoid_edges(centre_m, Vec3::splat(radius_m), ring),
        Shape::Ellipsoid { centre_m, radii_m } => ellipsoid_edges(centre_m, radii_m, ring),
    }
}

/// An ellipsoid's three axis circles, drawn by `ring`.
fn ellipsoid_edges(c: Vec3, r: Vec3, ring: impl Fn(Vec3, Vec3, Vec3) -> Vec<(Vec3, Vec3)>) -> Vec<(Vec3, Vec3)> {
    let (x, y, z) = (Vec3::X * r.x, Vec3::Y * r.y, Vec3::Z * r.z);
    let mut e = ring(c, x, z);
    e.extend(ring(c, x, y));
    e.extend(ring(c, y, z));
    e
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_box_has_twelve_edges_each_along_one_axis() {
        let edges = shape_edges(&Shape::Box {
            centre_m: Vec3::new(0.0, 5.0, 0.0),
            half_extents_m: Vec3::new(6.0, 5.0, 4.0),
        });
        assert_eq!(edges.len(), 12);
        for (a, b) in edges {
            let d = (b - a).abs();
            assert_eq!([d.x > 0.0, d.y > 0.0, d.z > 0.0].iter().filter(|&&m| m).count(), 1);
        }
    }
}
