//! The editor on scene files, driven through its real UI with egui_kittest on a wgpu device
//! (lavapipe in CI): the shipped scenes open and grow, plants are placed, moved and deleted by
//! clicking the ground, a new seed regrows the stand, and save then reopen round-trips.
#![cfg(feature = "gui")]

use crate::support;

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use glam::Vec3;
use support::{fresh_dir, small_preset};
use sylva::app::scene_doc::Pick;
use sylva::app::state::{EditorState, Notice};
use sylva::app::{EditorApp, EditorOptions};
use sylva::model::scene::{Scene, SceneFile};

const WAIT: Duration = Duration::from_secs(600);

/// The editor with its default small preset, no growth waited for.
fn editor() -> Harness<'static, EditorApp> {
    let render_state = egui_kittest::wgpu::create_render_state(
        egui_kittest::wgpu::default_wgpu_setup(),
        egui_wgpu::RendererOptions::PREDICTABLE,
    );
    let app = EditorApp::new(
        Some(&render_state),
        EditorState::new(small_preset(3), None),
        &EditorOptions {
            presets_dir: support::presets_dir(),
            ..Default::default()
        },
    );
    let mut h = Harness::builder()
        .with_size(egui::vec2(1400.0, 900.0))
        .renderer(egui_kittest::wgpu::WgpuTestRenderer::from_render_state(render_state))
        .build_ui_state(|ui, app: &mut EditorApp| app.ui(ui), app);
    h.run_steps(2);
    h
}

/// The scene open in the editor.
fn scene<'a>(h: &'a Harness<'static, EditorApp>) -> &'a sylva::app::scene_doc::SceneState {
    h.state().scene.as_ref().expect("a scene is open")
}

/// Steps the UI until the stand on screen is grown from the scene as it is, and drawn.
fn settle(h: &mut Harness<'static, EditorApp>) {
    let t0 = Instant::now();
    loop {
        h.step();
        let app = h.state();
        let s = scene(h);
        if s.is_current() && app.viewport.stand_version() == Some(s.grown_version) {
            h.step();
            return;
        }
        assert!(
            t0.elapsed() < WAIT,
            "the stand did not grow: {:?} {:?} {:?}",
            s.growth_error,
            s.layout_error,
            s.problems
        );
        std::thread::sleep(Duration::from_millis(10));
    }
}

/// File → Open…, the path typed, Open.
fn open_through_the_dialog(h: &mut Harness<'static, EditorApp>, path: &Path) {
    h.get_by_label("File").click();
    h.run_steps(3);
    h.get_by_label("Open…  (Ctrl+O)").click();
    h.run_steps(3);
    h.get_by_role_and_label(egui::accesskit::Role::TextInput, "File:")
        .set_text_value_accesskit(path.to_str().unwrap());
    h.step();
    h.get_by_label("Open").click();
    h.run_steps(3);
}

/// A click of the primary button at `pos` (press and release in place).
fn click_at(h: &mut Harness<'static, EditorApp>, pos: egui::Pos2) {
    h.hover_at(pos);
    h.step();
    h.drag_at(pos);
    h.step();
    h.drop_at(pos);
    h.run_steps(2);
}

/// Where the ground point `(x, z)` is on screen.
fn on_screen(h: &Harness<'static, EditorApp>, x: f32, z: f32) -> egui::Pos2 {
    let v = &h.state().viewport;
    let p = v
        .project(&v.clip_from_world(), Vec3::new(x, 0.0, z))
        .expect("in front of the camera");
    assert!(v.rect.contains(p), "({x}, {z}) is off the view at {p:?}");
    p
}

/// A scene of small test presets in a fresh folder: `scenes/test.ron` naming
/// `../presets/{a,b}.ron`, two plants placed and a scatter of a few more.
fn test_scene(name: &str) -> PathBuf {
    let dir = fresh_dir(name);
    std::fs::create_dir_all(dir.join("presets")).unwrap();
    std::fs::create_dir_all(dir.join("scenes")).unwrap();
    let mut a = small_preset(8);
    a.name = "A".into();
    a.save(&dir.join("presets/a.ron")).unwrap();
    let mut b = small_preset(8);
    b.name = "B".into();
    b.allocation.alpha = 2.5;
    b.save(&dir.join("presets/b.ron")).unwrap();
    let path = dir.join("scenes/test.ron");
    std::fs::write(
        &path,
        r#"// A small scene for the editor's tests.
(
    format_version: 1,
    name: "Test stand",
    ground_half_size_m: 6,
    iterations: Some(8),
    plants: [
        (preset: "../presets/a.ron", seed: 1, position_m: (-2, -2)),
        (preset: "../presets/b.ron", seed: 2, position_m: (2, -2), yaw_deg: 30),
    ],
    scatter: [(seed: 5, density_per_ha: 300, min_spacing_m: 2, margin_m: 1,
               species: [(preset: "../presets/a.ron", weight: 1), (preset: "../presets/b.ron", weight: 1)])],
)
"#,
    )
    .unwrap();
    path
}

/// Opens `path` through the dialog and waits for its stand; checks every plant was grown and
/// drawn, and returns the seconds it took.
fn opens_and_grows(h: &mut Harness<'static, EditorApp>, path: &Path) -> f64 {
    let t0 = Instant::now();
    open_through_the_dialog(h, path);
    assert!(
        h.state().scene.is_some(),
        "{} did not open: {:?}",
        path.display(),
        h.state().state.notice
    );
    // Progress shows while it grows.
    let mut saw_progress = false;
    while scene(h).growth_progress().is_some() || !scene(h).is_current() {
        if let Some(t) = scene(h).progress_text() {
            assert!(t.starts_with("iteration ") || t.starts_with("meshing "), "{t}");
            saw_progress = true;
        }
        h.step();
        std::thread::sleep(Duration::from_millis(20));
        assert!(t0.elapsed() < WAIT, "{}: {:?}", path.display(), scene(h).growth_error);
    }
    settle(h);
    let secs = t0.elapsed().as_secs_f64();
    let expected = Scene::load(path).unwrap().plants.len();
    let s = scene(h);
    let grown = s.grown.as_ref().unwrap();
    assert!(saw_progress, "no progress was shown");
    assert_eq!(grown.plants.len(), expected);
    // Each plant, then the obstacles (one draw) when the scene has any.
    let obstacles = !Scene::load(path).unwrap().obstacles.is_empty();
    assert_eq!(s.draws.as_ref().unwrap().len(), expected + obstacles as usize);
    assert!(grown.plants.iter().all(|p| p.grown.skeleton.len() > 10));
    let (grow_secs, mesh_secs) = (grown.grow_secs, grown.mesh_secs);
    // One frame of the whole stand, each plant at its distance's level.
    h.render().expect("render");
    h.run_steps(2);
    let r = h.state().viewport.stand_report.clone().expect("the stand was drawn");
    assert!(r.triangles > 0 && r.leaves_drawn > 0, "{r:?}");
    eprintln!(
        "{}: {expected} plants, open to drawn {secs:.1} s (grow {:.1} s, mesh and upload {:.1} s), frame {} triangles in {:.0} ms",
        path.display(),
        grow_secs,
        mesh_secs,
        r.triangles,
        r.encode_ms
    );
    secs
}

fn shipped(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes").join(name)
}

#[test]
fn the_building_and_plantation_scenes_open_and_grow_in_the_editor() {
    let mut h = editor();
    for name in ["beside_a_building.ron", "conifer_plantation.ron"] {
        opens_and_grows(&mut h, &shipped(name));
        assert_eq!(scene(&h).path, shipped(name));
        assert!(!h.state().is_dirty());
    }
    // Orbiting draws a share of the stand's leaves; the still view after it draws them all.
    let still = h.state().viewport.stand_report.clone().unwrap();
    h.state_mut().viewport.orbit(egui::vec2(40.0, 0.0));
    h.step();
    h.render().expect("render");
    h.run_steps(2);
    let moving = h.state().viewport.stand_report.clone().unwrap();
    assert!(
        moving.leaves_drawn < still.leaves_drawn / 2,
        "moving {moving:?}, still {still:?}"
    );
    eprintln!(
        "orbiting the plantation: {} leaves in {:.0} ms (still: {} in {:.0} ms)",
        moving.leaves_drawn, moving.encode_ms, still.leaves_drawn, still.encode_ms
    );
    // Wind blows through a stand too (each plant bends about its own trunk base).
    let frame = |h: &mut Harness<'static, EditorApp>| {
        std::thread::sleep(Duration::from_millis(300));
        h.run_steps(2);
        let image = h.render().expect("the UI renders");
        let r = h.state().viewport.rect;
        let (x, y) = (r.min.x.max(0.0) as u32, r.min.y.max(0.0) as u32);
        let (w, hgt) = (r.width() as u32, r.height() as u32);
        image::imageops::crop_imm(&image, x, y, w.min(image.width() - x), hgt.min(image.height() - y)).to_image()
    };
    h.get_by_label("wind").click();
    let (a, b) = (frame(&mut h), frame(&mut h));
    assert!(h.state().viewport.wind_on);
    assert!(a != b, "the stand moves in the wind");
    // While the wind blows, a stand draws the moving share of its leaves; all once it stops.
    // (A frame's report reaches the viewport at the next step.)
    h.step();
    let windy = h.state().viewport.stand_report.clone().unwrap();
    h.get_by_label("wind").click();
    frame(&mut h);
    h.step();
    let calm = h.state().viewport.stand_report.clone().unwrap();
    assert!(
        windy.leaves_drawn < calm.leaves_drawn / 2,
        "in wind {windy:?}, calm {calm:?}"
    );
}

#[test]
fn the_mixed_broadleaf_stand_opens_and_grows_in_the_editor() {
    let mut h = editor();
    opens_and_grows(&mut h, &shipped("mixed_broadleaf_stand.ron"));
}

#[test]
fn placing_moving_and_deleting_plants_by_clicking_the_ground() {
    let path = test_scene("editor-scene-place");
    let mut h = editor();
    h.state_mut().request_open(path.clone());
    h.run_steps(2);
    settle(&mut h);
    // From above, a little tilted: the whole ground in view.
    let app = h.state_mut();
    app.viewport.camera.target_m = Vec3::ZERO;
    app.viewport.camera.elevation_rad = 1.2;
    app.viewport.camera.distance_m = 20.0;
    h.run_steps(2);
    let explicit = scene(&h).doc.plants.len();
    let voxel = scene(&h).layout.as_ref().unwrap().voxel_size_m;
    // Place: a click on the ground plants the chosen preset there.
    h.get_by_label("Place").click();
    h.run_steps(2);
    let target = [3.0, 3.5];
    let at = on_screen(&h, target[0], target[1]);
    click_at(&mut h, at);
    let s = scene(&h);
    assert_eq!(s.doc.plants.len(), explicit + 1, "{:?}", h.state().state.notice);
    let placed = s.doc.plants.last().unwrap().clone();
    let off = ((placed.position_m[0] - target[0]).powi(2) + (placed.position_m[1] - target[1]).powi(2)).sqrt();
    assert!(
        off <= voxel,
        "placed at {:?}, clicked {target:?} ({off} m off)",
        placed.position_m
    );
    assert_eq!(placed.preset, PathBuf::from("../presets/a.ron"), "the preset to place");
    assert_eq!(s.selected, Some(Pick::Plant(explicit)));
    assert!(h.state().is_dirty());
    settle(&mut h);
    let grown = scene(&h).grown.clone().unwrap();
    assert_eq!(grown.plants.len(), scene(&h).layout.as_ref().unwrap().plants.len());
    let new = &grown.plants[explicit];
    let centre = 0.5 * (new.bounds_m[0] + new.bounds_m[1]);
    assert!(
        (centre.x - target[0]).abs() < 1.0 && (centre.z - target[1]).abs() < 1.0,
        "the new plant grew where it was placed: {centre}"
    );
    // Select another plant by clicking its place on the ground, then Move drags it.
    h.get_by_label("Select").click();
    h.run_steps(2);
    let at = on_screen(&h, -2.0, -2.0);
    click_at(&mut h, at);
    assert_eq!(scene(&h).selected, Some(Pick::Plant(0)));
    h.get_by_label("Move").click();
    h.run_steps(2);
    let (from, to) = (on_screen(&h, -2.0, -2.0), on_screen(&h, -3.0, 2.5));
    h.drag_at(from);
    for k in 1..=8 {
        h.hover_at(from + (to - from) * (k as f32 / 8.0));
        h.step();
        assert!(scene(&h).hold_regrowth, "no regrowth while the drag runs");
    }
    h.drop_at(to);
    h.run_steps(2);
    let moved = scene(&h).doc.plants[0].position_m;
    assert!(
        (moved[0] + 3.0).abs() <= voxel && (moved[1] - 2.5).abs() <= voxel,
        "moved to {moved:?}"
    );
    settle(&mut h);
    // Delete removes it; undo brings it back where it was moved to, one step per edit.
    h.key_press(egui::Key::Delete);
    h.run_steps(2);
    assert_eq!(scene(&h).doc.plants.len(), explicit);
    assert_eq!(
        scene(&h).doc.plants[0].position_m,
        [2.0, -2.0],
        "plants[1] became plants[0]"
    );
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    h.run_steps(2);
    assert_eq!(scene(&h).doc.plants.len(), explicit + 1);
    assert_eq!(scene(&h).doc.plants[0].position_m, moved);
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    h.run_steps(2);
    assert_eq!(scene(&h).doc.plants[0].position_m, [-2.0, -2.0], "the move undone");
    settle(&mut h);
    // A scattered plant is the scatter's: not moved, and the status bar says why.
    let scattered = scene(&h)
        .rows()
        .into_iter()
        .find(|r| matches!(r.pick, Pick::Scattered(_)))
        .expect("the scatter placed plants");
    h.state_mut().scene.as_mut().unwrap().selected = Some(scattered.pick);
    let at = on_screen(&h, 0.0, 0.0);
    click_at(&mut h, at);
    assert!(matches!(&h.state().state.notice, Some(Notice::Error(e)) if e.contains("Bake scatter")));
    // Bake: every scattered plant becomes an explicit one, the stand the same.
    let before: Vec<_> = scene(&h)
        .grown
        .as_ref()
        .unwrap()
        .plants
        .iter()
        .map(|p| p.grown.skeleton.hash())
        .collect();
    let total = scene(&h).rows().len();
    h.get_by_label("Bake scatter to plants").click();
    h.run_steps(2);
    let s = scene(&h);
    assert!(s.doc.scatter.is_empty());
    assert_eq!(s.doc.plants.len(), total);
    assert!(s.rows().iter().all(|r| matches!(r.pick, Pick::Plant(_))));
    settle(&mut h);
    let after: Vec<_> = scene(&h)
        .grown
        .as_ref()
        .unwrap()
        .plants
        .iter()
        .map(|p| p.grown.skeleton.hash())
        .collect();
    assert_eq!(after, before, "baked plants grow the same stand");
}

#[test]
fn a_new_seed_regrows_the_stand_and_undo_restores_it() {
    let path = test_scene("editor-scene-seed");
    let mut h = editor();
    h.state_mut().request_open(path);
    h.run_steps(2);
    settle(&mut h);
    let hash = |h: &Harness<'static, EditorApp>| scene(h).grown.as_ref().unwrap().plants[1].grown.skeleton.hash();
    let before = hash(&h);
    h.get_by_label_contains("plants[1]  b").click();
    h.run_steps(2);
    assert_eq!(scene(&h).selected, Some(Pick::Plant(1)));
    h.get_by_label("New seed").click();
    h.run_steps(2);
    assert_ne!(scene(&h).doc.plants[1].seed, 2);
    settle(&mut h);
    assert_ne!(hash(&h), before, "a new seed grows another tree");
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    h.run_steps(2);
    assert_eq!(scene(&h).doc.plants[1].seed, 2);
    settle(&mut h);
    assert_eq!(hash(&h), before, "undo grows the first tree again");
    assert!(!h.state().is_dirty());
}

#[test]
fn save_as_then_reopen_round_trips_the_scene_and_the_guard_keeps_unsaved_work() {
    let path = test_scene("editor-scene-save");
    let mut h = editor();
    h.state_mut().request_open(path.clone());
    h.run_steps(2);
    settle(&mut h);
    h.state_mut().scene.as_mut().unwrap().doc.plants[0].yaw_deg = 45.0;
    h.run_steps(2);
    assert!(h.state().is_dirty());
    settle(&mut h);
    let version = scene(&h).grown_version;
    // File → Save as… into another folder: the preset paths follow the move.
    let other = path
        .parent()
        .unwrap()
        .parent()
        .unwrap()
        .join("elsewhere/deeper/mine.ron");
    std::fs::create_dir_all(other.parent().unwrap()).unwrap();
    h.get_by_label("File").click();
    h.run_steps(3);
    h.get_by_label("Save as…").click();
    h.run_steps(3);
    h.get_by_role_and_label(egui::accesskit::Role::TextInput, "File:")
        .set_text_value_accesskit(other.to_str().unwrap());
    h.step();
    h.get_by_label("Save").click();
    h.run_steps(3);
    assert!(other.is_file(), "{:?}", h.state().state.notice);
    assert!(!h.state().is_dirty());
    let written = scene(&h).doc.clone();
    assert_eq!(written.plants[0].preset, PathBuf::from("../../presets/a.ron"));
    let text = std::fs::read_to_string(&other).unwrap();
    assert!(text.contains("format_version: 1"), "{text}");
    let read: SceneFile = Scene::parse(&text, &other).unwrap();
    assert_eq!(read, written, "the file reads back as the document");
    let loaded = Scene::load(&other).unwrap();
    assert_eq!(loaded.plants.len(), scene(&h).layout.as_ref().unwrap().plants.len());
    assert_eq!(loaded.plants[0].yaw_deg, 45.0);
    // Saving moved no plant: the stand is not regrown.
    h.run_steps(2);
    assert!(scene(&h).is_current() && scene(&h).growth_progress().is_none());
    assert_eq!(scene(&h).grown_version, version);
    // An unsaved edit, then Open: the guard asks; Cancel keeps the edit.
    h.state_mut().scene.as_mut().unwrap().doc.plants[0].seed = 99;
    h.run_steps(2);
    h.state_mut().request_open(other.clone());
    h.run_steps(3);
    h.get_by_label("Cancel").click();
    h.run_steps(3);
    assert_eq!(scene(&h).doc.plants[0].seed, 99, "cancel keeps the edit");
    // Discard reopens the file as saved.
    h.state_mut().request_open(other.clone());
    h.run_steps(3);
    h.get_by_label("Discard").click();
    h.run_steps(3);
    assert_eq!(scene(&h).doc, written);
    assert_eq!(scene(&h).path, other);
    assert!(!h.state().is_dirty());
    // Ctrl+S after an edit writes it in place.
    h.state_mut().scene.as_mut().unwrap().doc.name = "Renamed".into();
    h.run_steps(2);
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::S);
    h.run_steps(2);
    assert_eq!(
        Scene::parse(&std::fs::read_to_string(&other).unwrap(), &other)
            .unwrap()
            .name,
        "Renamed"
    );
    assert!(!h.state().is_dirty());
}

#[test]
fn a_broken_scene_file_is_reported_in_one_line_and_loses_nothing() {
    let path = test_scene("editor-scene-broken");
    let dir = path.parent().unwrap();
    let broken = dir.join("broken.ron");
    std::fs::write(
        &broken,
        "(format_version: 1, ground_half_size_m: 5, plants: [(preset: \"nowhere.ron\", seed: 1, position_m: (0, 0))])",
    )
    .unwrap();
    let mut h = editor();
    h.state_mut().request_open(path.clone());
    h.run_steps(2);
    settle(&mut h);
    h.state_mut().request_open(broken.clone());
    h.run_steps(3);
    assert_eq!(scene(&h).path, path, "the open scene stays");
    match &h.state().state.notice {
        Some(Notice::Error(e)) => {
            assert!(e.contains("plants[0].preset") && !e.contains('\n'), "{e}");
            assert_eq!(e, &Scene::load(&broken).unwrap_err().to_string(), "the CLI's message");
        }
        other => panic!("expected an error, got {other:?}"),
    }
    // A scatter denser than its spacing allows is refused in one line, the stand kept; fixing
    // it regrows.
    let version = scene(&h).grown_version;
    h.state_mut().scene.as_mut().unwrap().doc.scatter[0].density_per_ha = 9000.0;
    h.run_steps(2);
    let e = scene(&h).layout_error.clone().expect("refused");
    assert!(e.contains("scatter[0].density_per_ha") && !e.contains('\n'), "{e}");
    assert!(scene(&h).growth_progress().is_none());
    assert_eq!(
        h.state().viewport.stand_version(),
        Some(version),
        "the stand stays on screen"
    );
    h.get_by_label_contains("scatter[0].density_per_ha");
    h.state_mut().scene.as_mut().unwrap().doc.scatter[0].density_per_ha = 300.0;
    settle(&mut h);
    assert!(scene(&h).layout_error.is_none());
}

#[test]
fn export_writes_the_stand_as_one_valid_gltf_with_a_node_per_plant() {
    let path = test_scene("editor-scene-export");
    let glb = path.parent().unwrap().join("stand.glb");
    let mut h = editor();
    h.state_mut().request_open(path);
    h.run_steps(2);
    settle(&mut h);
    h.get_by_label("File").click();
    h.run_steps(3);
    h.get_by_label("Export glTF…").click();
    h.run_steps(3);
    h.get_by_role_and_label(egui::accesskit::Role::TextInput, "File:")
        .set_text_value_accesskit(glb.to_str().unwrap());
    h.step();
    h.get_by_label("Export").click();
    h.run_steps(3);
    let t0 = Instant::now();
    while scene(&h).exporting() {
        assert!(t0.elapsed() < WAIT, "the export did not end");
        h.step();
        std::thread::sleep(Duration::from_millis(10));
    }
    h.run_steps(2);
    assert!(glb.is_file(), "{:?}", h.state().state.notice);
    assert!(
        matches!(&h.state().state.notice, Some(Notice::Info(t)) if t.starts_with("exported")),
        "{:?}",
        h.state().state.notice
    );
    support::assert_clean(&support::validate(std::slice::from_ref(&glb))[0]);
    let plants = scene(&h).layout.as_ref().unwrap().plants.len();
    // The GLB's JSON chunk: its length at byte 12, its text from byte 20.
    let bytes = std::fs::read(&glb).unwrap();
    let len = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
    let json: serde_json::Value = serde_json::from_slice(&bytes[20..20 + len]).unwrap();
    let named: Vec<String> = json["nodes"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|n| n["name"].as_str().map(str::to_string))
        .collect();
    assert!(named.iter().any(|n| n == "plants[0]"), "{named:?}");
    assert_eq!(
        named
            .iter()
            .filter(|n| n.starts_with("plants[") || n.starts_with("scatter["))
            .count(),
        plants,
        "{named:?}"
    );
}

#[test]
fn sylva_edit_refuses_a_bad_scene_in_one_line_before_a_window_opens() {
    let dir = fresh_dir("editor-scene-cli");
    let broken = dir.join("broken.ron");
    std::fs::write(&broken, "(format_version: 1, ground_half_size_m: -5)").unwrap();
    for args in [
        vec!["edit", "--scene", broken.to_str().unwrap()],
        // A file named alone is routed by what it holds: this one names a ground, so a scene.
        vec!["edit", broken.to_str().unwrap()],
    ] {
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_sylva"))
            .args(&args)
            .env_remove("DISPLAY")
            .env_remove("WAYLAND_DISPLAY")
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(
            err.contains("ground_half_size_m") && err.trim().lines().count() == 1,
            "{err}"
        );
    }
}
