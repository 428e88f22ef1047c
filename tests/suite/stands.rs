//! Scenes and stands: scene files load or fail in one line naming file and field; plants grown
//! together respond to each other as trees do (a stand tree's crown lifts and narrows, an edge
//! tree leans to the open side, a tree beside a wall grows away from it); a stand of one is the
//! plant alone, bit for bit; the same scene gives the same bits and bytes on any thread count;
//! `sylva grow --scene` prints its summary and writes one valid glTF.

use std::path::{Path, PathBuf};

use glam::Vec3;
use std::process::Command;

use crate::support;

use sylva::model::export::{ExportOptions, Origin, PlacedExport, export_plant, export_scene};
use sylva::model::growth::grow;
use sylva::model::growth::stand::{GrownStand, Placement, StandGrower, StandOptions, StandPlant};
use sylva::model::scene::measure::{Crown, measure_crown};
use sylva::model::scene::{Scene, grow_scene};
use sylva::model::seed::Seed;

/// The preset the response tests grow: European beech at 25 iterations (about 6 m tall, a
/// second or so for a stand of nine).
const SPECIES: &str = "european_beech";
const ITERATIONS: u32 = 25;
const SEEDS: [u64; 3] = [1, 2, 3];
/// Trunk spacing of the 3 × 3 stand (m): crowns of 4–5 m overlap.
const SPACING_M: f32 = 2.5;

fn species_file(stem: &str) -> PathBuf {
    support::species_dir().join(format!("{stem}.ron"))
}

/// A scene file's text: `plants` as `(preset stem, seed, x, z, yaw_deg)`, `obstacles` as RON.
fn scene_text(plants: &[(&str, u64, f32, f32, f32)], iterations: u32, obstacles: &str) -> String {
    let rows: Vec<String> = plants
        .iter()
        .map(|(stem, seed, x, z, yaw)| {
            format!(
                "(preset: {:?}, seed: {seed}, position_m: ({x}, {z}), yaw_deg: {yaw}),",
                species_file(stem)
            )
        })
        .collect();
    format!(
        "(format_version: 1, ground_half_size_m: 12, iterations: Some({iterations}),\n plants: [\n{}\n],\n obstacles: [{obstacles}])",
        rows.join("\n")
    )
}

/// Writes `text` as `name` in a fresh folder and loads it.
fn scene_of(name: &str, text: &str) -> Result<Scene, String> {
    let dir = support::fresh_dir(&format!("stands-{name}"));
    let path = dir.join(format!("{name}.ron"));
    std::fs::write(&path, text).unwrap();
    Scene::load(&path).map_err(|e| e.to_string())
}

/// Grows `text` and measures every plant.
fn crowns(name: &str, text: &str) -> Vec<Crown> {
    let scene = scene_of(name, text).unwrap_or_else(|e| panic!("{e}"));
    let grown = grow_scene(&scene).unwrap();
    scene
        .plants
        .iter()
        .zip(&grown.plants)
        .map(|(p, g)| measure_crown(&g.skeleton, &p.preset, p.seed, &p.placement()))
        .collect()
}

/// A 3 × 3 stand (row-major from (−s, −s)), its centre plant seeded `seed`.
fn stand_of_nine(seed: u64) -> Vec<(&'static str, u64, f32, f32, f32)> {
    (0..9)
        .map(|k| {
            let (x, z) = ((k % 3) as f32 - 1.0, (k / 3) as f32 - 1.0);
            let s = if k == 4 { seed } else { seed * 100 + k as u64 };
            (SPECIES, s, x * SPACING_M, z * SPACING_M, 0.0)
        })
        .collect()
}

fn mean(v: impl Iterator<Item = f32>) -> f32 {
    let v: Vec<f32> = v.collect();
    v.iter().sum::<f32>() / v.len() as f32
}

#[test]
fn stand_trees_lift_and_narrow_edges_lean_out_and_walls_push_away() {
    let mut centre = Vec::new();
    let mut west_edge = Vec::new();
    let mut alone = Vec::new();
    let mut walled = Vec::new();
    for seed in SEEDS {
        let stand = crowns(
            &format!("stand{seed}"),
            &scene_text(&stand_of_nine(seed), ITERATIONS, ""),
        );
        centre.push(stand[4]);
        // The middle of the west row: neighbours east, north and south, open to −x.
        west_edge.push(stand[3]);
        let one = [(SPECIES, seed, 0.0, 0.0, 0.0)];
        alone.push(crowns(&format!("alone{seed}"), &scene_text(&one, ITERATIONS, ""))[0]);
        // A wall 1.3 m east of the trunk, 10 m tall and 12 m long.
        let wall = "Box(centre_m: (1.5, 5, 0), half_extents_m: (0.2, 5, 6))";
        walled.push(crowns(&format!("wall{seed}"), &scene_text(&one, ITERATIONS, wall))[0]);
    }
    let m = |v: &[Crown], f: fn(&Crown) -> f32| mean(v.iter().map(f));
    let (base_stand, base_alone) = (m(&centre, |c| c.crown_base_m), m(&alone, |c| c.crown_base_m));
    let (leaf_stand, leaf_alone) = (m(&centre, |c| c.leaf_base_m), m(&alone, |c| c.leaf_base_m));
    let (width_stand, width_alone) = (m(&centre, |c| c.crown_width_m), m(&alone, |c| c.crown_width_m));
    let edge_x = m(&west_edge, |c| c.crown_offset_m[0]);
    let alone_x = m(&alone, |c| c.crown_offset_m[0]);
    let wall_x = m(&walled, |c| c.crown_offset_m[0]);
    eprintln!(
        "{SPECIES} at {ITERATIONS} iterations, seeds {SEEDS:?}: crown base {base_stand:.2} m in the stand, \
         {base_alone:.2} m alone; leaf base {leaf_stand:.2} / {leaf_alone:.2} m; crown width {width_stand:.2} / \
         {width_alone:.2} m; crown offset x: west edge {edge_x:.2} m, alone {alone_x:.2} m, beside a wall to the \
         east {wall_x:.2} m"
    );
    // The leaf base is the robust figure (a percentile of every leaf); the forester's crown base
    // hangs on the single lowest branch of substance, so it only has to rise.
    assert!(leaf_stand > leaf_alone + 0.5, "leaf base {leaf_stand} vs {leaf_alone}");
    assert!(base_stand > base_alone, "crown base {base_stand} vs {base_alone}");
    assert!(
        width_stand < 0.8 * width_alone,
        "crown width {width_stand} vs {width_alone}"
    );
    assert!(
        edge_x < -0.15 && edge_x < alone_x - 0.3,
        "edge {edge_x} vs alone {alone_x}"
    );
    assert!(
        wall_x < -0.2 && wall_x < alone_x - 0.3,
        "wall {wall_x} vs alone {alone_x}"
    );
    assert!(walled.iter().all(|c| c.crown_offset_m[0] < 0.0), "{walled:?}");
}

#[test]
fn a_stand_of_one_at_the_origin_is_the_plant_alone() {
    // Shadow propagation in a grid, and space colonisation in a marker set of its own volume.
    for stem in ["oak", "birch", "topiary"] {
        let preset = support::preset(stem);
        let shadow = &preset.environment.shadow;
        let options = StandOptions {
            voxel_size_m: shadow.voxel_size_m,
            max_grid_voxels: shadow.max_grid_voxels,
            ground_min_m: [-5.0; 2],
            ground_max_m: [5.0; 2],
            obstacles: Vec::new(),
            volume: None,
            marker_seed: Seed(0),
        };
        let plant = StandPlant {
            preset: preset.clone(),
            seed: Seed(7),
            placement: Placement::IDENTITY,
            start_iteration: 0,
        };
        let mut stand = StandGrower::new(&options, vec![plant]).unwrap();
        while stand.step().unwrap() {}
        let together = stand.finish().unwrap();
        let alone = grow(&preset, Seed(7)).unwrap();
        assert_eq!(together.plants[0].skeleton.hash(), alone.skeleton.hash(), "{stem}");
        assert_eq!(together.plants[0].report.iterations_run, alone.report.iterations_run);
    }
}

/// A small scene with everything: yaws, a late starter, two species, an obstacle.
fn mixed_scene() -> Scene {
    let mut plants = stand_of_nine(5);
    for (k, p) in plants.iter_mut().enumerate() {
        p.4 = 37.0 * k as f32;
    }
    plants[2].0 = "small_leaved_lime";
    let mut text = scene_text(
        &plants,
        12,
        "Cylinder(base_centre_m: (4.5, 0, 4.5), radius_m: 0.6, height_m: 6)",
    );
    text = text.replacen("yaw_deg: 74),", "yaw_deg: 74, start_iteration: 4),", 1);
    let scene = scene_of("mixed", &text).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(scene.plants[2].start_iteration, 4);
    scene
}

fn grown_on(threads: usize, scene: &Scene) -> GrownStand {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
    pool.install(|| grow_scene(scene).unwrap())
}

fn export_on(threads: usize, scene: &Scene, grown: &GrownStand, out: &Path) -> Vec<u8> {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
    let placed: Vec<PlacedExport<'_>> = scene
        .plants
        .iter()
        .zip(&grown.plants)
        .map(|(p, g)| PlacedExport::of_scene_plant(p, &g.skeleton, p.seed, None))
        .collect();
    pool.install(|| export_scene("mixed", &placed, &[], &ExportOptions::default(), out).unwrap());
    std::fs::read(out).unwrap()
}

#[test]
fn same_scene_same_bits_and_bytes_for_one_and_two_threads() {
    let scene = mixed_scene();
    let one = grown_on(1, &scene);
    let two = grown_on(2, &scene);
    let hashes = |g: &GrownStand| g.plants.iter().map(|p| p.skeleton.hash()).collect::<Vec<_>>();
    assert_eq!(hashes(&one), hashes(&two));
    assert_eq!(
        one.plants[2].report.iterations_run,
        12 - 4,
        "the late starter grew from its start"
    );
    // Plants of one preset and place still differ by seed, and the yawed ones by their shade.
    let h = hashes(&one);
    assert!(h.windows(2).all(|w| w[0] != w[1]), "{h:?}");
    let dir = support::fresh_dir("stands-threads");
    let a = export_on(1, &scene, &one, &dir.join("one.glb"));
    let b = export_on(2, &scene, &two, &dir.join("two.glb"));
    assert!(a == b, "the same scene exports the same bytes on 1 and 2 threads");
}

#[test]
fn scene_files_fail_in_one_line_naming_the_file_and_field() {
    let ok = scene_text(&[(SPECIES, 1, 0.0, 0.0, 0.0)], 5, "");
    assert!(scene_of("ok", &ok).is_ok());
    let cases: [(&str, String, &[&str]); 9] = [
        (
            "camera",
            ok.replacen(
                "obstacles: []",
                "obstacles: [], camera: Some((position_m: (0, 2, -5), target_m: (0, 2, -5), screen_height_px: 0))",
                1,
            ),
            &["camera.target_m", "camera.screen_height_px = 0", "camera.ron"],
        ),
        (
            "camera_field",
            ok.replacen(
                "obstacles: []",
                "obstacles: [], camera: Some((position_m: (0, 2, -5), target: (0, 2, 0), screen_height_px: 720))",
                1,
            ),
            &["camera.target", "camera_field.ron"],
        ),
        ("unknown", ok.replacen("ground_half_size_m", "grund_half_size_m", 1), &["grund_half_size_m", "unknown.ron"]),
        ("typo", ok.replacen("yaw_deg", "yaw", 1), &["3:", "plants[0].yaw", "expected one of", "typo.ron"]),
        ("version", ok.replacen("format_version: 1", "format_version: 7", 1), &["format_version = 7", "version.ron"]),
        (
            "dense",
            ok.replacen(
                "obstacles",
                &format!(
                    "scatter: [(seed: 1, density_per_ha: 9000, min_spacing_m: 0.5, species: [(preset: {:?}, weight: 1)])], obstacles",
                    species_file(SPECIES)
                ),
                1,
            )
            .replacen("ground_half_size_m: 12", "ground_half_size_m: 4000", 1),
            &["at most 5000 plants", "scatter", "dense.ron"],
        ),
        (
            "spacing",
            ok.replacen(
                "obstacles",
                &format!(
                    "scatter: [(seed: 1, density_per_ha: 5000, min_spacing_m: 3, species: [(preset: {:?}, weight: 1)])], obstacles",
                    species_file(SPECIES)
                ),
                1,
            ),
            &["scatter[0].density_per_ha", "min_spacing_m = 3", "spacing.ron"],
        ),
        ("missing", ok.replacen("european_beech.ron", "no_such_tree.ron", 1), &["plants[0].preset", "no_such_tree.ron", "missing.ron"]),
        (
            "blocked",
            ok.replacen("obstacles: [", "obstacles: [Box(centre_m: (0, 1, 0), half_extents_m: (1, 1, 1))", 1),
            &["plants[0].position_m", "obstacles[0]", "blocked.ron"],
        ),
    ];
    for (name, text, wanted) in cases {
        let e = scene_of(name, &text).err().unwrap_or_else(|| panic!("{name} loaded"));
        assert!(!e.contains('\n'), "{name}: one line: {e}");
        for w in wanted {
            assert!(e.contains(w), "{name}: {w:?} in {e}");
        }
    }
}

#[test]
fn shipped_scenes_load() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes");
    for (file, at_least) in [
        ("mixed_broadleaf_stand.ron", 30),
        ("conifer_plantation.ron", 48),
        ("beside_a_building.ron", 4),
    ] {
        let scene = Scene::load(&dir.join(file)).unwrap_or_else(|e| panic!("{e}"));
        assert!(scene.plants.len() >= at_least, "{file}: {}", scene.plants.len());
        let names: std::collections::BTreeSet<&str> = scene.plants.iter().map(|p| p.preset.name.as_str()).collect();
        assert!(names.len() >= 2, "{file}: a mix of species: {names:?}");
    }
}

#[test]
fn grow_scene_prints_a_summary_and_writes_one_valid_gltf() {
    let dir = support::fresh_dir("stands-cli");
    let plants = [(SPECIES, 1, -1.5, 0.0, 0.0), ("small_leaved_lime", 2, 1.5, 0.5, 90.0)];
    let scene = dir.join("pair.ron");
    std::fs::write(
        &scene,
        scene_text(&plants, 10, "Box(centre_m: (0, 2, -3), half_extents_m: (3, 2, 0.3))"),
    )
    .unwrap();
    let out = dir.join("pair.glb");
    let o = Command::new(env!("CARGO_BIN_EXE_sylva"))
        .args(["grow", "--scene"])
        .arg(&scene)
        .arg("--out")
        .arg(&out)
        .args(["--lods", "2"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let summary: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let listed = summary["plants"].as_array().unwrap();
    assert_eq!(listed.len(), 2);
    for key in [
        "preset",
        "seed",
        "position_m",
        "internodes",
        "height_m",
        "crown_base_m",
        "crown_width_m",
    ] {
        assert!(listed[1].get(key).is_some(), "{key} in {}", listed[1]);
    }
    assert_eq!(summary["stand"]["plants"], 2);
    support::assert_clean(&support::validate(std::slice::from_ref(&out))[0]);
    let gltf = gltf::Gltf::open(&out).unwrap();
    let mut scene_nodes: Vec<_> = gltf.default_scene().unwrap().nodes().collect();
    // A node per plant, then the wall as one more: its box, in scene space.
    assert_eq!(scene_nodes.len(), 3, "a node per plant and one for the obstacles");
    let wall = scene_nodes.pop().unwrap();
    assert_eq!(
        glb_json(&std::fs::read(&out).unwrap())["nodes"][wall.index()]["name"],
        "obstacles"
    );
    let wall_mesh = wall.children().next().unwrap().mesh().unwrap();
    let bounds = wall_mesh.primitives().next().unwrap().bounding_box();
    for (got, want) in bounds
        .min
        .iter()
        .chain(&bounds.max)
        .zip([-3.0, 0.0, -3.3, 3.0, 4.0, -2.7])
    {
        assert!((got - want).abs() < 1e-4, "the wall's box: {bounds:?}");
    }
    let (t, r, _) = scene_nodes[1].transform().decomposed();
    assert_eq!(t, [1.5, 0.0, 0.5]);
    assert!(
        (r[1] - std::f32::consts::FRAC_1_SQRT_2).abs() < 1e-6,
        "a 90° yaw: {r:?}"
    );
    // Each plant holds its chain, as a single export does (MSFT_lod on its finest level).
    for n in &scene_nodes {
        let lod0 = n.children().next().unwrap();
        assert!(lod0.mesh().is_some(), "node {}", n.index());
    }
    // Bad input is one line and exit status 2.
    let bad = Command::new(env!("CARGO_BIN_EXE_sylva"))
        .args(["grow", "--scene"])
        .arg(dir.join("absent.ron"))
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(2));
    assert_eq!(String::from_utf8_lossy(&bad.stderr).trim().lines().count(), 1);
}

/// The JSON chunk of a GLB file.
fn glb_json(bytes: &[u8]) -> serde_json::Value {
    let len = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
    serde_json::from_slice(&bytes[20..20 + len]).unwrap()
}

#[test]
fn without_competition_variants_are_instanced_reused_and_small() {
    let dir = support::fresh_dir("stands-variants");
    // Twelve plants of two species on a 4 × 3 grid, yawed.
    let plants: Vec<(&str, u64, f32, f32, f32)> = (0..12)
        .map(|k| {
            let stem = if k % 3 == 2 { "small_leaved_lime" } else { SPECIES };
            let (x, z) = ((k % 4) as f32 * 3.0 - 4.5, (k / 4) as f32 * 3.0 - 3.0);
            (stem, k as u64 + 1, x, z, 29.0 * k as f32)
        })
        .collect();
    let competing = scene_text(&plants, 10, "");
    let apart = competing.replacen(
        "(format_version: 1,",
        "(format_version: 1, competition: false, variants: 2, seed: 9,",
        1,
    );
    std::fs::write(dir.join("competing.ron"), &competing).unwrap();
    std::fs::write(dir.join("apart.ron"), &apart).unwrap();
    let grow = |scene: &str, out: &str, extra: &[&str]| -> (serde_json::Value, Vec<u8>) {
        let o = Command::new(env!("CARGO_BIN_EXE_sylva"))
            .args(["grow", "--scene"])
            .arg(dir.join(scene))
            .arg("--out")
            .arg(dir.join(out))
            .args(["--lods", "2"])
            .args(extra)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        (
            serde_json::from_slice(&o.stdout).unwrap(),
            std::fs::read(dir.join(out)).unwrap(),
        )
    };
    let (_, together) = grow("competing.ron", "competing.glb", &[]);
    let (summary, one) = grow("apart.ron", "one.glb", &["--threads", "1"]);
    let (_, two) = grow("apart.ron", "two.glb", &["--threads", "2"]);
    let (plain_summary, plain) = grow("apart.ron", "plain.glb", &["--no-instancing"]);
    assert!(
        one == two,
        "the same variants scene exports the same bytes on 1 and 2 threads"
    );
    let files = [dir.join("one.glb"), dir.join("plain.glb"), dir.join("competing.glb")];
    for report in support::validate(&files) {
        support::assert_clean(&report);
    }
    // Which variant each plant is, from the summary: two species, two variants each.
    let listed = summary["plants"].as_array().unwrap();
    assert_eq!(listed.len(), 12);
    assert_eq!(summary["stand"]["competition"], false);
    assert_eq!(summary["stand"]["variants"], 4);
    let mut used: Vec<&str> = listed.iter().map(|p| p["variant"].as_str().unwrap()).collect();
    used.sort();
    used.dedup();
    assert!(used.len() >= 3, "the plants share out the variants: {used:?}");
    let export = &summary["stand"]["export"];
    let per_variant: Vec<u64> = export["instances_per_variant"]
        .as_array()
        .unwrap()
        .iter()
        .map(|n| n.as_u64().unwrap())
        .collect();
    assert_eq!(per_variant.iter().sum::<u64>(), 12);
    // Instanced: a root per variant used, its levels' meshes written once, every level node
    // drawing all of its instances.
    let json = glb_json(&one);
    assert!(
        json["extensionsRequired"]
            .as_array()
            .unwrap()
            .contains(&"EXT_mesh_gpu_instancing".into())
    );
    let roots = json["scenes"][0]["nodes"].as_array().unwrap();
    assert_eq!(roots.len(), used.len(), "a node per variant used");
    assert_eq!(
        json["meshes"].as_array().unwrap().len(),
        2 * used.len(),
        "2 levels per variant"
    );
    let nodes = json["nodes"].as_array().unwrap();
    let mut instanced = 0;
    for root in roots {
        let root = &nodes[root.as_u64().unwrap() as usize];
        let count = root["extras"]["instances"].as_u64().unwrap();
        let lod0 = &nodes[root["children"][0].as_u64().unwrap() as usize];
        let ids = lod0["extensions"]["MSFT_lod"]["ids"].as_array().unwrap();
        for n in std::iter::once(lod0).chain(ids.iter().map(|i| &nodes[i.as_u64().unwrap() as usize])) {
            let attributes = &n["extensions"]["EXT_mesh_gpu_instancing"]["attributes"];
            for key in ["TRANSLATION", "ROTATION", "SCALE"] {
                let a = &json["accessors"][attributes[key].as_u64().unwrap() as usize];
                assert_eq!(a["count"].as_u64().unwrap(), count, "{key} of {n}");
            }
        }
        instanced += count;
    }
    assert_eq!(instanced, 12);
    // Plain: a node per plant, placed, its level nodes naming the variants' meshes.
    let json = glb_json(&plain);
    assert_eq!(json["scenes"][0]["nodes"].as_array().unwrap().len(), 12);
    assert_eq!(
        json["meshes"].as_array().unwrap().len(),
        2 * used.len(),
        "meshes reused"
    );
    assert!(
        json.get("extensionsUsed")
            .unwrap()
            .as_array()
            .unwrap()
            .iter()
            .all(|e| e != "EXT_mesh_gpu_instancing")
    );
    assert_eq!(plain_summary["stand"]["export"]["instancing"], false);
    // Four variants' meshes instead of twelve plants'.
    eprintln!(
        "12 plants: grown together {} bytes, as variants {} bytes instanced, {} plain",
        together.len(),
        one.len(),
        plain.len()
    );
    assert!(one.len() * 2 < together.len(), "{} vs {}", one.len(), together.len());
    assert!(plain.len() * 2 < together.len());
    // three.js draws every instance of every variant's finest level.
    let loaded = support::threejs_load(&files[..2]);
    let (inst, plain3) = (&loaded[0], &loaded[1]);
    assert!(inst.get("error").is_none(), "{inst}");
    assert!(
        inst["scene_instanced_meshes"].as_u64().unwrap() > 0,
        "{}",
        inst["warnings"]
    );
    assert_eq!(
        inst["scene_drawn_triangles"], plain3["scene_drawn_triangles"],
        "instances × mesh triangles = the plain nodes' triangles"
    );
    let finest: u64 = listed.iter().map(|p| summary_triangles(export, p)).sum();
    assert_eq!(inst["scene_drawn_triangles"].as_u64().unwrap(), finest);
}

/// The finest level's triangles of a plant, as the export reports them.
fn summary_triangles(export: &serde_json::Value, plant: &serde_json::Value) -> u64 {
    let i = plant["label"].as_str().unwrap();
    let k: usize = i.trim_start_matches("plants[").trim_end_matches(']').parse().unwrap();
    export["triangles_per_plant"][k][0].as_u64().unwrap()
}

/// The summary's figure `key` of every plant.
fn per_plant(summary: &serde_json::Value, key: &str) -> Vec<f64> {
    summary["plants"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p[key].as_f64().unwrap_or_else(|| panic!("{key} in {p}")))
        .collect()
}

#[test]
fn a_scene_camera_exports_each_plant_for_its_own_distance() {
    let dir = support::fresh_dir("stands-camera");
    // One preset and seed, 60 m apart (no shade between them); the eye 8 m from the first.
    let plants = [(SPECIES, 4, 0.0, -30.0, 0.0), (SPECIES, 4, 0.0, 30.0, 0.0)];
    let text = scene_text(&plants, 15, "")
        .replacen("ground_half_size_m: 12", "ground_half_size_m: 40", 1)
        .replacen(
            "obstacles: []",
            "obstacles: [], camera: Some((position_m: (0, 2, -38), target_m: (0, 2, 0), fov_deg: 45, \
             screen_height_px: 1080))",
            1,
        );
    let file = dir.join("pair.ron");
    std::fs::write(&file, &text).unwrap();
    let grow = |extra: &[&str]| -> serde_json::Value {
        let o = Command::new(env!("CARGO_BIN_EXE_sylva"))
            .args(["grow", "--scene"])
            .arg(&file)
            .args(extra)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        serde_json::from_slice(&o.stdout).unwrap()
    };
    let (one, two) = (dir.join("one.glb"), dir.join("two.glb"));
    let summary = grow(&["--out", one.to_str().unwrap(), "--threads", "1"]);
    grow(&["--out", two.to_str().unwrap(), "--threads", "2"]);
    assert!(
        std::fs::read(&one).unwrap() == std::fs::read(&two).unwrap(),
        "the same camera scene exports the same bytes on 1 and 2 threads"
    );
    support::assert_clean(&support::validate(std::slice::from_ref(&one))[0]);
    let (distance, height_px, triangles) = (
        per_plant(&summary, "distance_m"),
        per_plant(&summary, "height_px"),
        per_plant(&summary, "triangles"),
    );
    eprintln!("camera: distances {distance:?} m, heights {height_px:?} px, triangles {triangles:?}");
    assert!(distance[0] < 10.0 && distance[1] > 60.0, "{distance:?}");
    assert!(height_px[0] > 5.0 * height_px[1], "{height_px:?}");
    assert!(
        triangles[1] * 5.0 < triangles[0],
        "the far plant is far cheaper: {triangles:?}"
    );
    let listed = summary["plants"].as_array().unwrap();
    for p in listed {
        assert!(p["left_out"].as_array().is_some_and(|l| !l.is_empty()), "{p}");
    }
    // The file holds what the summary says.
    let written: Vec<u64> = (0..2)
        .map(|k| {
            summary["stand"]["export"]["triangles_per_plant"][k][0]
                .as_u64()
                .unwrap()
        })
        .collect();
    assert_eq!(listed[0]["triangles_per_lod"][0].as_u64().unwrap(), written[0]);
    // The near plant is exactly the single-plant export at its distance.
    let scene = Scene::load(&file).unwrap();
    let stand = grow_scene(&scene).unwrap();
    let camera = scene.camera.unwrap();
    let (p, g) = (&scene.plants[0], &stand.plants[0]);
    let seen = camera.view_of_plant(&g.skeleton, &p.placement());
    assert!((seen.distance_m as f64 - distance[0]).abs() < 1e-4);
    let options = ExportOptions {
        view: Some(seen.view),
        ..ExportOptions::default()
    };
    let origin = Origin {
        preset_file: Some(&p.preset_file),
        seed: p.seed,
    };
    let (_, alone) = export_plant(&g.skeleton, &p.preset, origin, &options, &dir.join("alone.glb")).unwrap();
    let near: Vec<usize> = listed[0]["triangles_per_lod"]
        .as_array()
        .unwrap()
        .iter()
        .map(|n| n.as_u64().unwrap() as usize)
        .collect();
    assert_eq!(near, alone.triangles_per_lod);
    let left_out: Vec<&str> = listed[0]["left_out"]
        .as_array()
        .unwrap()
        .iter()
        .map(|l| l.as_str().unwrap())
        .collect();
    assert_eq!(left_out, alone.left_out);
    // --camera overrides the file's: from the other end the second plant is the near one.
    let turned = grow(&["--camera", "0,2,38:0,2,0:60:720"]);
    let d = per_plant(&turned, "distance_m");
    assert!(d[1] < 10.0 && d[0] > 60.0, "{d:?}");
    assert_eq!(turned["stand"]["camera"]["fov_deg"], 60.0);
    // A bad --camera is one line and exit status 2.
    let bad = Command::new(env!("CARGO_BIN_EXE_sylva"))
        .args(["grow", "--scene"])
        .arg(&file)
        .args(["--camera", "0,2,38:0,2"])
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(2));
    let err = String::from_utf8_lossy(&bad.stderr);
    assert!(err.contains("--camera"), "{err}");
}

#[test]
fn the_scene_docs_name_every_field_of_the_format() {
    // A file that sets every field, read and written back: every key the format has.
    let text = r#"(format_version: 1, name: "n", description: "d", ground_half_size_m: 10,
        iterations: Some(5), set: ["growth.iterations=5"],
        shadow: (voxel_size_m: Some(0.2), max_grid_voxels: 1000), competition: true, variants: 2, seed: 1,
        plants: [(preset: "p.ron", seed: 1, position_m: (0, 0), yaw_deg: 0, start_iteration: 0)],
        scatter: [(seed: 1, density_per_ha: 1, min_spacing_m: 1, start_iteration: 0, margin_m: 0,
                   species: [(preset: "p.ron", weight: 1)])],
        obstacles: [Box(centre_m: (0, 1, 0), half_extents_m: (1, 1, 1))],
        camera: Some((position_m: (0, 1, -5), target_m: (0, 1, 0), fov_deg: 45, screen_height_px: 720)),
        tiles: (size_m: 5, margin_m: 1))"#;
    let file = Scene::parse(text, Path::new("all.ron")).unwrap_or_else(|e| panic!("{e}"));
    let ron = ron::to_string(&file).unwrap();
    let docs = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/scenes.md")).unwrap();
    let mut keys = std::collections::BTreeSet::new();
    let bytes = ron.as_bytes();
    for (k, _) in ron.match_indices(':') {
        let start = ron[..k]
            .rfind(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
            .map_or(0, |s| s + 1);
        if start < k && bytes[start].is_ascii_lowercase() {
            keys.insert(&ron[start..k]);
        }
    }
    assert!(keys.len() >= 30, "{keys:?}");
    // Shapes are documented with the growth volumes, in presets.md.
    for shape_key in ["centre_m", "half_extents_m"] {
        keys.remove(shape_key);
    }
    let missing: Vec<&&str> = keys.iter().filter(|k| !docs.contains(&format!("`{k}`"))).collect();
    assert!(missing.is_empty(), "docs/scenes.md does not name {missing:?}");
}

/// A scene of box plants (space colonisation) from `presets/box_topiary.ron`: `(seed, x)` each.
fn box_scene(name: &str, plants: &[(u64, f32)], extra: &str) -> Result<Scene, String> {
    let rows: Vec<String> = plants
        .iter()
        .map(|(seed, x)| {
            format!(
                "(preset: {:?}, seed: {seed}, position_m: ({x}, 0)),",
                species_file("box_topiary")
            )
        })
        .collect();
    scene_of(
        name,
        &format!(
            "(format_version: 1, ground_half_size_m: 4, {extra}\n plants: [\n{}\n])",
            rows.join("\n")
        ),
    )
}

#[test]
fn space_colonisation_plants_share_their_markers() {
    // Two box balls (0.6 m radius) 0.9 m apart: their volumes overlap by 0.3 m, and each
    // marker there goes to the nearer bud of either plant.
    let (mut left, mut right, mut alone_x, mut fewer) = (Vec::new(), Vec::new(), Vec::new(), 0);
    for seed in SEEDS {
        let pair = box_scene(&format!("box-pair{seed}"), &[(seed, -0.45), (seed + 10, 0.45)], "").unwrap();
        let together = grow_scene(&pair).unwrap();
        let alone = box_scene(&format!("box-alone{seed}"), &[(seed, 0.0)], "").unwrap();
        let by_itself = grow_scene(&alone).unwrap();
        let crown = |s: &Scene, g: &GrownStand, k: usize| {
            let p = &s.plants[k];
            measure_crown(&g.plants[k].skeleton, &p.preset, p.seed, &p.placement())
        };
        left.push(crown(&pair, &together, 0).crown_offset_m[0]);
        right.push(crown(&pair, &together, 1).crown_offset_m[0]);
        alone_x.push(crown(&alone, &by_itself, 0).crown_offset_m[0]);
        fewer += usize::from(together.plants[0].skeleton.len() < by_itself.plants[0].skeleton.len());
        // Alone in a scene, a plant is the preset grown alone, bit for bit.
        let preset = &alone.plants[0].preset;
        assert_eq!(
            by_itself.plants[0].skeleton.hash(),
            grow(preset, Seed(seed)).unwrap().skeleton.hash()
        );
        assert!(together.markers_initial > 0 && together.markers_left < together.markers_initial);
    }
    let (l, r, a) = (
        mean(left.into_iter()),
        mean(right.into_iter()),
        mean(alone_x.into_iter()),
    );
    eprintln!("box balls 0.9 m apart, crown offset x: left {l:.3} m, right {r:.3} m, alone {a:.3} m");
    assert_eq!(fewer, SEEDS.len(), "a plant sharing its markers grows less than alone");
    assert!(
        l < a - 0.01 && r > a + 0.01,
        "each leans away from the other: {l} {r} vs {a}"
    );
}

#[test]
fn a_scene_volume_holds_every_plant_and_its_markers() {
    let scene = Scene::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/box_hedge.ron")).unwrap();
    let volume = scene.volume.clone().expect("the hedge's shape");
    let one = grown_on(1, &scene);
    let two = grown_on(2, &scene);
    let hashes = |g: &GrownStand| g.plants.iter().map(|p| p.skeleton.hash()).collect::<Vec<_>>();
    assert_eq!(hashes(&one), hashes(&two), "the same bits on 1 and 2 threads");
    let (lo, hi) = volume.bounds_m().unwrap();
    for (p, g) in scene.plants.iter().zip(&one.plants) {
        let placement = p.placement();
        // A bud outside the volume never grows, but the internode that carries it may end
        // there: within one internode (2.5 cm) of the hedge's faces.
        let slack = Vec3::splat(0.026);
        for n in &g.skeleton.internodes {
            let tip = placement.point(n.tip_plant_m());
            assert!(
                tip.cmpge(lo - slack).all() && tip.cmple(hi + slack).all(),
                "{}: a tip at {tip} outside the hedge",
                p.label
            );
        }
        assert!(g.skeleton.len() > 1000, "{}: {} internodes", p.label, g.skeleton.len());
    }
    // The row closes: every stretch of the hedge a plant stands in has branches of both sides'
    // neighbours, and the hedge is filled from end to end.
    let reach: Vec<(f32, f32)> = scene
        .plants
        .iter()
        .zip(&one.plants)
        .map(|(p, g)| {
            let xs = g
                .skeleton
                .internodes
                .iter()
                .map(|n| p.placement().point(n.tip_plant_m()).x);
            xs.fold((f32::MAX, f32::MIN), |(a, b), x| (a.min(x), b.max(x)))
        })
        .collect();
    for w in reach.windows(2) {
        assert!(w[0].1 > w[1].0, "neighbours' branches meet: {w:?}");
    }
    assert!(
        reach[0].0 < lo.x + 0.1 && reach[reach.len() - 1].1 > hi.x - 0.1,
        "{reach:?}"
    );
    assert!(
        one.markers_left * 5 < one.markers_initial,
        "{} of {}",
        one.markers_left,
        one.markers_initial
    );
}

#[test]
fn a_scene_mixing_environments_or_marker_radii_fails_naming_the_plant() {
    let dir = support::fresh_dir("stands-mixed-kinds");
    let text = format!(
        "(format_version: 1, ground_half_size_m: 4, plants: [\n(preset: {:?}, seed: 1, position_m: (0, 0)),\n(preset: {:?}, seed: 1, position_m: (2, 0)),\n])",
        species_file("box_topiary"),
        species_file(SPECIES)
    );
    let path = dir.join("mixed.ron");
    std::fs::write(&path, text).unwrap();
    let e = Scene::load(&path).unwrap_err().to_string();
    assert!(
        e.contains("plants[1]") && e.contains("environment.kind") && e.contains("mixed.ron"),
        "{e}"
    );
    assert_eq!(e.lines().count(), 1, "{e}");
    // Two space-colonisation presets whose markers' radii differ in metres.
    let text = format!(
        "(format_version: 1, ground_half_size_m: 4, plants: [\n(preset: {:?}, seed: 1, position_m: (0, 0)),\n(preset: {:?}, seed: 1, position_m: (2, 0)),\n])",
        species_file("box_topiary"),
        support::presets_dir().join("topiary.ron")
    );
    let path = dir.join("radii.ron");
    std::fs::write(&path, text).unwrap();
    let e = Scene::load(&path).unwrap_err().to_string();
    assert!(
        e.contains("plants[1]") && e.contains("marker radii") && e.contains("radii.ron"),
        "{e}"
    );
    assert_eq!(e.lines().count(), 1, "{e}");
}

#[test]
fn a_scene_volume_bounds_shadow_propagation_plants_too() {
    let one = [(SPECIES, 1, 0.0, 0.0, 0.0)];
    let free = crowns("volume-free", &scene_text(&one, ITERATIONS, ""));
    let capped = scene_text(&one, ITERATIONS, "").replacen(
        "obstacles: [])",
        "obstacles: [], volume: Some((shapes: [Box(centre_m: (0, 1.5, 0), half_extents_m: (3, 1.5, 3))])))",
        1,
    );
    let capped = crowns("volume-capped", &capped);
    eprintln!(
        "height alone {:.2} m, under a 3 m volume {:.2} m",
        free[0].height_m, capped[0].height_m
    );
    assert!(free[0].height_m > 4.0, "{}", free[0].height_m);
    // Buds above the volume never grow; the internode carrying one may end above it, by less
    // than its length (up to twice the base length: a shoot's resource stretches its metamers).
    let preset = sylva::model::preset::Preset::load(&species_file(SPECIES)).unwrap();
    let most_m = 3.0 + 2.0 * preset.growth.internode_length_m;
    assert!(capped[0].height_m < most_m, "{} vs {most_m}", capped[0].height_m);
}
