//! The editor driven through its real UI with egui_kittest on a wgpu device (lavapipe in CI):
//! a slider regrows the plant, a painted stroke changes the volume, the regrown tree and the
//! saved preset, save then open round-trips, and export writes a valid .glb.
#![cfg(feature = "gui")]

use crate::support;

use std::path::Path;
use std::time::{Duration, Instant};

use egui::accesskit::Role;
use egui_kittest::Harness;
use egui_kittest::kittest::{NodeT, Queryable};
use glam::Vec3;
use support::{assert_clean, fresh_dir, small_preset, validate};
use sylva::app::state::EditorState;
use sylva::app::{EditorApp, EditorOptions};
use sylva::model::environment::volume::GrowthVolume;
use sylva::model::preset::Preset;

const WAIT: Duration = Duration::from_secs(180);

fn harness(preset: Preset, path: Option<&Path>) -> Harness<'static, EditorApp> {
    let mut h = harness_of(EditorState::new(preset, path.map(Path::to_path_buf)));
    settle(&mut h);
    h
}

/// The editor on `state`, its first growth started but not waited for.
fn harness_of(state: EditorState) -> Harness<'static, EditorApp> {
    let render_state = egui_kittest::wgpu::create_render_state(
        egui_kittest::wgpu::default_wgpu_setup(),
        egui_wgpu::RendererOptions::PREDICTABLE,
    );
    let app = EditorApp::new(
        Some(&render_state),
        state,
        &EditorOptions {
            presets_dir: support::presets_dir(),
            ..Default::default()
        },
    );
    Harness::builder()
        .with_size(egui::vec2(1400.0, 900.0))
        .renderer(egui_kittest::wgpu::WgpuTestRenderer::from_render_state(render_state))
        .build_ui_state(|ui, app: &mut EditorApp| app.ui(ui), app)
}

/// Steps the UI until no growth, meshing, export or upload runs.
fn settle(h: &mut Harness<'static, EditorApp>) {
    let idle = |app: &EditorApp| {
        let s = &app.state;
        s.growth_progress().is_none()
            && !s.meshing()
            && !s.exporting()
            && !app.viewport.uploading()
            && app.viewport.uploaded_version() == s.shown_version
    };
    let t0 = Instant::now();
    loop {
        h.step();
        if idle(h.state()) {
            h.step();
            if idle(h.state()) {
                return;
            }
        }
        assert!(t0.elapsed() < WAIT, "the editor did not settle");
        std::thread::sleep(Duration::from_millis(10));
    }
}

/// The slider labelled `label` (its value box has the same label).
fn slider<'h>(h: &'h Harness<'static, EditorApp>, label: &'h str) -> egui_kittest::Node<'h> {
    h.get_by_role_and_label(Role::Slider, label)
}

/// The path field of the open file dialog.
fn path_field<'h>(h: &'h Harness<'static, EditorApp>) -> egui_kittest::Node<'h> {
    h.get_by_role_and_label(Role::TextInput, "File:")
}

fn internodes(h: &Harness<'static, EditorApp>) -> usize {
    h.state()
        .state
        .shown
        .as_ref()
        .expect("a plant is shown")
        .stats
        .internodes
}

/// A preset growing inside a sphere volume, small enough for tests.
/// A primary-button drag from `from` to `to` in ten steps, then one more frame.
fn drag(h: &mut Harness<'static, EditorApp>, from: egui::Pos2, to: egui::Pos2) {
    h.drag_at(from);
    for k in 1..=10 {
        h.hover_at(from + (to - from) * (k as f32 / 10.0));
        h.step();
    }
    h.drop_at(to);
    h.step();
}

fn volume_preset() -> Preset {
    let mut p = small_preset(10);
    p.volume = Some(GrowthVolume::sphere(Vec3::new(0.0, 1.0, 0.0), 1.2));
    p
}

#[test]
fn a_slider_change_regrows_the_plant_and_undo_restores_it() {
    let mut h = harness(small_preset(6), None);
    let before = internodes(&h);
    assert_eq!(h.state().state.grown.as_ref().unwrap().report.iterations_run, 6);
    slider(&h, "iterations").set_value_accesskit(9.0);
    h.step();
    assert_eq!(h.state().state.doc.preset.growth.iterations, 9);
    settle(&mut h);
    assert_eq!(h.state().state.grown.as_ref().unwrap().report.iterations_run, 9);
    assert!(internodes(&h) > before, "nine iterations grow more than six");
    assert!(h.state().state.is_dirty());
    // Ctrl+Z undoes the slider change, and the plant follows.
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    h.step();
    assert_eq!(h.state().state.doc.preset.growth.iterations, 6);
    settle(&mut h);
    assert_eq!(internodes(&h), before);
    assert!(!h.state().state.is_dirty());
}

#[test]
fn orbiting_and_framing_never_take_the_camera_under_the_ground() {
    let mut h = harness(small_preset(6), None);
    let rect = h.state().viewport.rect;
    assert!(rect.is_positive(), "the viewport was laid out");
    // Drag up from the bottom to the top: the orbit tips the camera down as far as it goes.
    let from = rect.center() + egui::vec2(0.0, 0.4 * rect.height());
    let to = rect.center() - egui::vec2(0.0, 0.4 * rect.height());
    drag(&mut h, from, to);
    let eye = h.state().viewport.camera.eye_m();
    assert!(eye.y >= 0.049, "orbited under the ground: eye {eye}");
    // F frames the plant from where the camera is: still above the ground.
    h.hover_at(rect.center());
    h.key_press(egui::Key::F);
    h.step();
    let camera = h.state().viewport.camera;
    assert!(
        camera.eye_m().y >= 0.049,
        "framed under the ground: eye {}",
        camera.eye_m()
    );
    // Zooming all the way in keeps it there too.
    h.state_mut().viewport.zoom(-1e5);
    h.state_mut().viewport.zoom(1e5);
    assert!(h.state().viewport.camera.eye_m().y >= 0.0);
}

#[test]
fn a_painted_stroke_changes_the_volume_the_tree_and_the_saved_preset() {
    let dir = fresh_dir("editor-paint");
    let path = dir.join("painted.ron");
    volume_preset().save(&path).unwrap();
    let mut h = harness(volume_preset(), Some(&path));
    let before_hash = {
        let g = h.state().state.grown.as_ref().unwrap();
        g.snapshots.last().unwrap().1.hash()
    };
    // Brush tool, painting on the view plane through the orbit target (the sphere's middle).
    h.get_by_label("Brush").click();
    h.get_by_label("on view plane").click();
    h.run_steps(3);
    let app = h.state_mut();
    app.paint.brush.radius_m = 0.6;
    app.viewport.camera.target_m = Vec3::new(0.0, 1.0, 0.0);
    let rect = app.viewport.rect;
    assert!(rect.is_positive(), "the viewport was laid out");
    // Drag from the centre to the right edge of the sphere and beyond.
    let from = rect.center();
    let to = from + egui::vec2(rect.width() * 0.3, -rect.height() * 0.2);
    drag(&mut h, from, to);
    let strokes = h.state().state.doc.preset.volume.as_ref().unwrap().strokes.len();
    assert!(strokes >= 3, "the drag stamped along its path: {strokes}");
    let painted = h.state().state.doc.preset.volume.clone().unwrap();
    let far = painted.strokes.last().unwrap().centre_m;
    assert!(painted.contains(far), "the volume now reaches the stroke's end");
    assert!(
        !volume_preset().volume.unwrap().contains(far),
        "which the sphere alone did not"
    );
    settle(&mut h);
    let after_hash = h
        .state()
        .state
        .grown
        .as_ref()
        .unwrap()
        .snapshots
        .last()
        .unwrap()
        .1
        .hash();
    assert_ne!(before_hash, after_hash, "the tree regrew into the painted volume");
    // One stroke is one undo step.
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Z);
    h.step();
    assert!(h.state().state.doc.preset.volume.as_ref().unwrap().strokes.is_empty());
    h.key_press_modifiers(egui::Modifiers::COMMAND | egui::Modifiers::SHIFT, egui::Key::Z);
    h.step();
    assert_eq!(
        h.state().state.doc.preset.volume.as_ref().unwrap().strokes.len(),
        strokes
    );
    // Ctrl+S saves the strokes in the preset file.
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::S);
    h.step();
    let saved = Preset::load(&path).unwrap();
    assert_eq!(saved.volume.unwrap(), painted);
    assert!(!h.state().state.is_dirty());
}

#[test]
fn save_as_then_open_round_trips_and_the_guard_keeps_unsaved_work() {
    let dir = fresh_dir("editor-save-open");
    let path = dir.join("mine.ron");
    let mut h = harness(small_preset(5), None);
    h.state_mut().state.doc.preset.allocation.alpha = 2.5;
    h.state_mut().state.doc.preset.name = "Mine".into();
    h.step();
    // File → Save as…, type the path, Save.
    h.get_by_label("File").click();
    h.run_steps(3);
    h.get_by_label("Save as…").click();
    h.run_steps(3);
    let field = path_field(&h);
    field.focus();
    field.set_text_value_accesskit(path.to_str().unwrap());
    h.step();
    h.get_by_label("Save").click();
    h.run_steps(3);
    assert!(path.is_file(), "saved");
    assert!(!h.state().state.is_dirty());
    let written = h.state().state.doc.preset.clone();
    assert_eq!(Preset::load(&path).unwrap(), written);
    // An unsaved edit, then Open: the guard asks first; Cancel keeps the edit.
    h.state_mut().state.doc.preset.allocation.alpha = 3.0;
    h.step();
    h.state_mut().request_open(path.clone());
    h.run_steps(3);
    h.get_by_label("Cancel").click();
    h.run_steps(3);
    assert_eq!(
        h.state().state.doc.preset.allocation.alpha,
        3.0,
        "cancel keeps the edit"
    );
    // Open again and discard: the file's preset comes back exactly.
    h.state_mut().request_open(path.clone());
    h.run_steps(3);
    h.get_by_label("Discard").click();
    h.run_steps(3);
    assert_eq!(h.state().state.doc.preset, written);
    assert_eq!(h.state().state.path.as_deref(), Some(path.as_path()));
    assert!(!h.state().state.is_dirty());
    // A broken file is reported and loses nothing.
    let broken = dir.join("broken.ron");
    std::fs::write(&broken, "(growth: (iterations: \"many\"))").unwrap();
    h.state_mut().state.doc.preset.seed = 77;
    h.step();
    h.state_mut().request_open(broken.clone());
    h.run_steps(3);
    h.get_by_label("Discard").click();
    h.run_steps(3);
    assert_eq!(h.state().state.doc.preset.seed, 77, "the document is untouched");
    match &h.state().state.notice {
        Some(sylva::app::state::Notice::Error(e)) => assert!(e.contains("growth.iterations"), "{e}"),
        other => panic!("expected an error notice, got {other:?}"),
    }
}

#[test]
fn saving_an_untitled_preset_from_the_guard_asks_for_a_name_then_opens() {
    let dir = fresh_dir("editor-guard-save");
    let other = dir.join("other.ron");
    small_preset(3).save(&other).unwrap();
    let named = dir.join("named.ron");
    let mut h = harness(small_preset(4), None);
    h.state_mut().state.doc.preset.seed = 42;
    h.step();
    h.state_mut().request_open(other.clone());
    h.run_steps(3);
    h.get_by_label("Save").click();
    h.run_steps(3);
    // The guard gave way to Save as; naming the file saves the edit, then Open goes on.
    path_field(&h).set_text_value_accesskit(named.to_str().unwrap());
    h.step();
    h.get_by_label("Save").click();
    h.run_steps(3);
    assert_eq!(Preset::load(&named).unwrap().seed, 42, "the edit was saved first");
    assert_eq!(
        h.state().state.path.as_deref(),
        Some(other.as_path()),
        "then the other file opened"
    );
    assert_eq!(h.state().state.doc.preset.growth.iterations, 3);
}

#[test]
fn export_writes_a_valid_glb_and_a_screenshot() {
    let dir = fresh_dir("editor-export");
    let glb = dir.join("plant.glb");
    let mut h = harness(small_preset(7), None);
    h.get_by_label("File").click();
    h.run_steps(3);
    h.get_by_label("Export glTF…").click();
    h.run_steps(3);
    path_field(&h).set_text_value_accesskit(glb.to_str().unwrap());
    h.step();
    h.get_by_label("Export").click();
    h.run_steps(3);
    settle(&mut h);
    assert!(glb.is_file(), "{:?}", h.state().state.notice);
    assert_clean(&validate(std::slice::from_ref(&glb))[0]);
    // The dialog's "quantise attributes": KHR_mesh_quantization, required, and a smaller file.
    let quantized = dir.join("quantized.glb");
    h.get_by_label("File").click();
    h.run_steps(3);
    h.get_by_label("Export glTF…").click();
    h.run_steps(3);
    h.get_by_label("quantise attributes").click();
    path_field(&h).set_text_value_accesskit(quantized.to_str().unwrap());
    h.step();
    h.get_by_label("Export").click();
    h.run_steps(3);
    settle(&mut h);
    assert!(quantized.is_file(), "{:?}", h.state().state.notice);
    assert_clean(&validate(std::slice::from_ref(&quantized))[0]);
    let required = gltf::Gltf::from_slice_without_validation(&std::fs::read(&quantized).unwrap()).unwrap();
    assert!(required.extensions_required().any(|e| e == "KHR_mesh_quantization"));
    assert!(std::fs::metadata(&quantized).unwrap().len() < std::fs::metadata(&glb).unwrap().len());
    h.state_mut().export.quantize = false;
    // The dialog's "LOD layout": `files` writes a file per level beside the path and a manifest.
    let split = dir.join("split.glb");
    h.get_by_label("File").click();
    h.run_steps(3);
    h.get_by_label("Export glTF…").click();
    h.run_steps(3);
    h.get_by_label("LOD layout").click();
    h.run_steps(3);
    h.get_by_label("files").click();
    h.run_steps(3);
    assert_eq!(h.state().export.layout, sylva::model::export::LodLayout::Files);
    path_field(&h).set_text_value_accesskit(split.to_str().unwrap());
    h.step();
    h.get_by_label("Export").click();
    h.run_steps(3);
    settle(&mut h);
    let manifest = dir.join("split_lods.json");
    assert!(manifest.is_file() && !split.exists(), "{:?}", h.state().state.notice);
    let levels: Vec<_> = (0..4).map(|k| dir.join(format!("split_LOD{k}.glb"))).collect();
    assert!(
        levels.iter().all(|f| f.is_file()),
        "{:?}",
        std::fs::read_dir(&dir).unwrap().collect::<Vec<_>>()
    );
    for report in validate(&levels) {
        assert_clean(&report);
    }
    h.state_mut().export.layout = sylva::model::export::LodLayout::Msft;
    // "Model only what this view requires" within an error budget: fitted by measuring, then
    // written, valid, and smaller than the full-detail file.
    let fitted = dir.join("fitted.glb");
    let app = h.state_mut();
    (app.export.for_view, app.export.distance_m, app.export.error_budget) = (true, 60.0, Some(5.0));
    let (levels, budget, options) = (Some(app.export.levels), app.export.budget(), app.export.options());
    app.state.export(&fitted, levels, budget, None, options).unwrap();
    settle(&mut h);
    assert!(fitted.is_file(), "{:?}", h.state().state.notice);
    assert_clean(&validate(std::slice::from_ref(&fitted))[0]);
    assert!(std::fs::metadata(&fitted).unwrap().len() < std::fs::metadata(&glb).unwrap().len());
    // "at most N triangles in LOD0": a triangle budget, met by the finest level written.
    let full_lod0 = gltf::Gltf::open(&glb).unwrap().meshes().next().map_or(0, |m| {
        m.primitives()
            .map(|p| p.indices().map_or(0, |i| i.count() / 3))
            .sum::<usize>()
    });
    let capped = dir.join("capped.glb");
    let app = h.state_mut();
    app.export.error_budget = None;
    app.export.for_view = false;
    app.export.max_triangles = Some((full_lod0 / 4) as u32);
    let (levels, budget, options) = (Some(app.export.levels), app.export.budget(), app.export.options());
    let triangles = app.export.triangle_budget().unwrap();
    app.state.export(&capped, levels, budget, triangles, options).unwrap();
    settle(&mut h);
    assert!(capped.is_file(), "{:?}", h.state().state.notice);
    let lod0 = gltf::Gltf::open(&capped).unwrap().meshes().next().map_or(0, |m| {
        m.primitives()
            .map(|p| p.indices().map_or(0, |i| i.count() / 3))
            .sum::<usize>()
    });
    assert!(lod0 > 0 && lod0 <= full_lod0 / 4, "{lod0} of {full_lod0}");
    h.state_mut().export.max_triangles = None;
    let gltf = gltf::Gltf::from_slice(&std::fs::read(&glb).unwrap()).unwrap();
    assert!(gltf.meshes().count() >= 1);
    assert!(gltf.document.nodes().count() >= 1);
    // The viewport renders through the renderer on this device; its screenshot is the plant.
    let window = h.render().expect("render");
    let png = dir.join("shot.png");
    h.get_by_label("File").click();
    h.run_steps(3);
    h.get_by_label("Screenshot PNG…").click();
    h.run_steps(3);
    path_field(&h).set_text_value_accesskit(png.to_str().unwrap());
    h.step();
    h.get_by_label("Save PNG").click();
    h.run_steps(3);
    let img = image::open(&png).expect("screenshot written").to_rgba8();
    assert!(img.width() > 100 && img.height() > 100);
    // Sky above, ground below, something else in the middle: a rendered scene, not a clear colour.
    let top = img.get_pixel(img.width() / 2, 2).0;
    let bottom = img.get_pixel(img.width() / 2, img.height() - 3).0;
    assert!(top[2] > top[0], "blue sky at the top: {top:?}");
    assert_ne!(top, bottom);
    // What the window shows in the viewport is the screenshot's pixels, not darker or lighter
    // (egui samples textures as gamma-encoded: an sRGB texture would be decoded twice).
    let rect = h.state().viewport.rect;
    let (sx, sy) = (img.width() as f32 / rect.width(), img.height() as f32 / rect.height());
    let mut worst = 0i32;
    for (fx, fy) in [(0.5, 0.05), (0.5, 0.95), (0.1, 0.9), (0.9, 0.5)] {
        let p = rect.min + egui::vec2(rect.width() * fx, rect.height() * fy);
        let shown = window.get_pixel(p.x as u32, p.y as u32).0;
        let shot = img
            .get_pixel(((p.x - rect.min.x) * sx) as u32, ((p.y - rect.min.y) * sy) as u32)
            .0;
        for c in 0..3 {
            worst = worst.max((shown[c] as i32 - shot[c] as i32).abs());
        }
    }
    assert!(worst <= 6, "window and screenshot differ by {worst} levels");
}

#[test]
fn the_preset_browser_lists_presets_with_thumbnails_and_opens_one() {
    let mut h = harness(small_preset(4), None);
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::O);
    h.run_steps(3);
    let names: Vec<String> = h
        .state()
        .browser
        .entries
        .iter()
        .map(|e| e.name.clone().unwrap())
        .collect();
    assert!(names.contains(&"Oak".to_string()) && names.len() >= 7, "{names:?}");
    // Thumbnails are grown in the background and arrive while the dialog is open. Wait for all
    // of them: one arriving between locating the row and clicking it moves the rows.
    let t0 = Instant::now();
    while !h
        .state()
        .browser
        .entries
        .iter()
        .filter(|e| e.name.is_ok())
        .all(|e| e.has_thumbnail())
    {
        assert!(t0.elapsed() < WAIT, "no thumbnail arrived");
        h.step();
        std::thread::sleep(Duration::from_millis(20));
    }
    h.get_by_label_contains("oak.ron").scroll_to_me();
    h.run_steps(3);
    h.get_by_label_contains("oak.ron").click();
    h.run_steps(3);
    assert_eq!(h.state().state.doc.preset.name, "Oak");
    assert!(h.state().state.path.as_ref().unwrap().ends_with("presets/oak.ron"));
    // The viewport draws the new plant, not the old one.
    let before = h.state().viewport.plant_bounds_m().unwrap();
    settle(&mut h);
    let app = h.state();
    assert_eq!(app.viewport.uploaded_version(), app.state.shown_version);
    assert_ne!(
        app.viewport.plant_bounds_m().unwrap(),
        before,
        "the oak is not the small plant"
    );
}

#[test]
fn the_viewport_shows_the_tree_while_it_grows_then_the_finished_plant() {
    // A preview after every iteration, so a short growth shows several.
    let mut state = EditorState::new(small_preset(24), None);
    state.preview_interval = Some(Duration::ZERO);
    let mut h = harness_of(state);
    let t0 = Instant::now();
    let mut growing_iterations = Vec::new();
    loop {
        h.step();
        let app = h.state();
        let s = &app.state;
        if s.growth_progress().is_some() && app.viewport.showing_preview() {
            assert!(s.growing_preview());
            growing_iterations.push(s.shown.as_ref().expect("a preview is shown").iteration);
            if h.query_by_label_contains("(growing)").is_none() {
                panic!("the stats panel does not say the plant is a growing preview");
            }
        }
        if s.growth_progress().is_none() && !s.meshing() && !app.viewport.uploading() {
            break;
        }
        assert!(t0.elapsed() < WAIT, "growth did not end");
        std::thread::sleep(Duration::from_millis(2));
    }
    h.step();
    let app = h.state();
    let shown = app.state.shown.as_ref().expect("the finished plant is shown");
    assert!(
        !growing_iterations.is_empty(),
        "no plant was on screen before growth ended"
    );
    // The last iteration's preview may show while the finished plant is meshed.
    assert!(growing_iterations.iter().any(|&it| it < 24), "{growing_iterations:?}");
    assert_eq!(shown.iteration, 24);
    assert!(
        !shown.preview && !app.viewport.showing_preview(),
        "the finished plant replaced the preview"
    );
    assert_eq!(app.viewport.uploaded_version(), app.state.shown_version);
}

#[test]
fn the_stats_panel_reports_snapshots_thinned_to_the_budget() {
    let iterations = 24;
    let h = harness(small_preset(iterations), None);
    let everything = h.state().state.grown.clone().expect("grown");
    assert_eq!(everything.snapshots.stride(), 1);
    h.get_by_label("every iteration");
    // A budget of a third of what every iteration takes: the scrubber keeps fewer, within it.
    let budget = everything.snapshots.bytes() / 3;
    let mut state = EditorState::new(small_preset(iterations), None);
    state.snapshot_budget_bytes = budget;
    let mut h = harness_of(state);
    settle(&mut h);
    let grown = h.state().state.grown.clone().expect("grown");
    let snapshots = &grown.snapshots;
    assert!(snapshots.stride() > 1, "thinned");
    assert!(snapshots.bytes() <= budget, "{} > {budget}", snapshots.bytes());
    assert_eq!(snapshots.last().unwrap().0, iterations, "the grown plant is kept");
    assert_eq!(
        snapshots.last().unwrap().1.hash(),
        everything.snapshots.last().unwrap().1.hash(),
        "copying only kept iterations grows the same tree"
    );
    let report = snapshots.stride_report();
    assert!(report.starts_with(&format!("every {}", snapshots.stride())), "{report}");
    h.get_by_label(&report);
    h.get_by_label(&snapshots.memory_report());
}

#[test]
fn the_viewport_draws_the_impostor_far_away_and_the_mesh_near() {
    let mut p = small_preset(8);
    p.lod.impostor = sylva::model::preset::ImpostorKind::Billboards;
    p.lod.impostor_atlas_px = 256;
    let mut h = harness(p, None);
    let shown = h.state().state.shown.clone().expect("a plant is shown");
    let imp = shown
        .mesh
        .impostor
        .as_ref()
        .expect("the impostor was baked with the mesh");
    assert_eq!(imp.mesh.triangle_count(), 8);
    let bake_secs = shown.impostor_secs.expect("the bake is timed");
    eprintln!("impostor bake in the editor: {:.0} ms", bake_secs * 1e3);
    assert!(shown.impostor_error.is_none());
    // Renders the view as it is now and lets the stats panel show the frame's report (the
    // callback writes it when the frame is painted; the next frame takes it, the one after shows it).
    let frame = |h: &mut Harness<'static, EditorApp>| {
        h.step();
        let t0 = Instant::now();
        h.render().expect("render");
        let ms = t0.elapsed().as_secs_f64() * 1e3;
        h.run_steps(2);
        let r = h.state().viewport.report.clone().expect("a frame was rendered");
        eprintln!(
            "{}: window render {ms:.0} ms (scene prepare + encode {:.1} ms, {}×{} px)",
            r.level_drawn(),
            r.encode_ms,
            r.size_px[0],
            r.size_px[1]
        );
        r
    };
    // Framed, the plant fills the view: the mesh is drawn.
    let near = frame(&mut h);
    assert!(!near.frame.impostor, "near: {}", near.level_drawn());
    assert!(near.frame.lod.plant_height_px > imp.below_px);
    h.get_by_label(&near.level_drawn());
    assert!(near.level_drawn().starts_with("LOD"), "{}", near.level_drawn());
    // Zoomed far out, the plant is a few pixels tall: the impostor stands in for it.
    let extent = shown.mesh.extent_m;
    h.state_mut().viewport.camera.distance_m = 80.0 * extent;
    let far = frame(&mut h);
    assert!(far.frame.impostor, "far: {}", far.level_drawn());
    assert!(far.frame.lod.plant_height_px < imp.below_px);
    assert_eq!(far.triangles, 8);
    h.get_by_label("impostor (8 triangles)");
    // Full detail never draws it, whatever the distance.
    h.state_mut().viewport.full_detail = true;
    let full = frame(&mut h);
    assert!(!full.frame.impostor);
    assert!(h.query_by_label_contains("impostor (").is_none());
    h.state_mut().viewport.full_detail = false;
    // A preset without an impostor bakes none.
    let mut h = harness(small_preset(8), None);
    let plain = h.state().state.shown.clone().unwrap();
    assert!(plain.mesh.impostor.is_none() && plain.impostor_secs.is_none());
    h.state_mut().viewport.camera.distance_m = 80.0 * plain.mesh.extent_m;
    assert!(!frame(&mut h).frame.impostor);
}

/// Triangles of each level's mesh in a one-file export, finest first.
fn triangles_per_level(file: &Path) -> Vec<usize> {
    let gltf = gltf::Gltf::open(file).unwrap();
    gltf.meshes()
        .map(|m| {
            m.primitives()
                .map(|p| p.indices().map_or(0, |i| i.count() / 3))
                .sum::<usize>()
        })
        .collect()
}

/// Opens File → Export glTF…, types `budgets` into "triangles per level" (ticked) and `out` into
/// the path, and clicks Export.
fn export_per_level(h: &mut Harness<'static, EditorApp>, budgets: &str, out: &Path) {
    h.get_by_label("File").click();
    h.run_steps(3);
    h.get_by_label("Export glTF…").click();
    h.run_steps(3);
    if !h.state().export.per_level {
        h.get_by_role_and_label(Role::CheckBox, "triangles per level").click();
        h.run_steps(2);
    }
    h.get_by_role_and_label(Role::TextInput, "triangles per level")
        .set_text_value_accesskit(budgets);
    h.step();
    path_field(h).set_text_value_accesskit(out.to_str().unwrap());
    h.step();
    h.get_by_label("Export").click();
    h.run_steps(3);
}

#[test]
fn export_fits_each_level_to_its_own_triangle_budget() {
    let dir = fresh_dir("editor-lod-triangles");
    let out = dir.join("per-level.glb");
    let mut h = harness(small_preset(7), None);
    let full = h.state().state.shown.as_ref().unwrap().mesh.lods[0].triangle_count();
    // Malformed budgets: refused in one line naming the field, nothing written, the dialog open.
    for (typed, says) in [
        ("4000, lots", "\"lots\" is not a triangle count"),
        (
            "1000,2000",
            "2000 after 1000: expected each level's budget at most the one before",
        ),
        ("", "\"\" is not a triangle count"),
    ] {
        export_per_level(&mut h, typed, &out);
        // The dialog says it under the field as it is typed, and again for the refused export.
        let lines: Vec<String> = h
            .query_all_by_label_contains("triangles per level: ")
            .filter(|n| n.accesskit_node().role() == Role::Label)
            .filter_map(|n| n.accesskit_node().value())
            .collect();
        assert!(!lines.is_empty(), "{typed:?}: no message naming the field");
        for line in &lines {
            assert!(line.contains(says) && !line.contains('\n'), "{typed:?}: {line:?}");
        }
        assert!(
            !h.state().state.exporting() && !out.exists(),
            "{typed:?} started an export"
        );
        h.get_by_label("Cancel").click();
        h.run_steps(2);
    }
    // Three budgets, each a share of full detail: three levels, each within its own.
    let budgets = [full / 2, full / 5, full / 12];
    eprintln!("full detail {full} triangles, budgets {budgets:?}");
    let typed = budgets.map(|b| b.to_string()).join(", ");
    export_per_level(&mut h, &typed, &out);
    settle(&mut h);
    assert!(out.is_file(), "{:?}", h.state().state.notice);
    assert_clean(&validate(std::slice::from_ref(&out))[0]);
    let levels = triangles_per_level(&out);
    eprintln!("written {levels:?}");
    assert_eq!(levels.len(), budgets.len(), "{levels:?}");
    for (n, max) in levels.iter().zip(budgets) {
        assert!(*n > 0 && *n <= max, "{levels:?} against {budgets:?}");
    }
}

#[test]
fn wind_in_the_view_panel_animates_the_view_only_while_on() {
    let mut h = harness(small_preset(14), None);
    assert!(!h.state().viewport.wind_on, "the view starts still");
    // The 3D view's pixels (the panels' figures, e.g. frame times, change on their own).
    let frame = |h: &mut Harness<'static, EditorApp>| {
        std::thread::sleep(Duration::from_millis(300));
        h.step();
        h.step();
        let image = h.render().expect("the UI renders");
        let r = h.state().viewport.rect;
        let (x, y) = (r.min.x.max(0.0) as u32, r.min.y.max(0.0) as u32);
        let (w, hgt) = (r.width() as u32, r.height() as u32);
        image::imageops::crop_imm(&image, x, y, w.min(image.width() - x), hgt.min(image.height() - y)).to_image()
    };
    let still = frame(&mut h);
    assert!(still == frame(&mut h), "nothing moves without wind");
    h.get_by_label("wind").click();
    let a = frame(&mut h);
    let b = frame(&mut h);
    assert!(h.state().viewport.wind_on);
    assert!(a != b, "the plant moves in the wind");
    h.get_by_label("wind").click();
    let c = frame(&mut h);
    assert!(!h.state().viewport.wind_on);
    assert!(c == frame(&mut h), "time stops with the wind");
    assert!(c == still, "and the plant stands as it did");
}
