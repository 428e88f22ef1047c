//! Scenes cut into tiles grown apart: every plant stands on one tile, a tile's margin holds the
//! plants within reach of its edges; a margin spanning the ground grows each plant bit for bit as
//! the whole scene does and no margin changes the plants at tile edges (`sylva bench --scene`
//! measures it); `sylva batch --scene --tiles --shard I/N` writes each tile as the same bytes for
//! any shard and thread count, validator-clean; bad tilings fail in one line naming the field.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use crate::support;

use serde_json::Value;
use sylva::model::scene::tiles::cut_into_tiles;
use sylva::model::scene::{Scene, SceneTiles};

/// A 4 × 4 stand of young beeches 2 m apart (crowns of 3–4 m overlap) on an 8 m square, cut by
/// the tests into 2 m tiles: one tree a tile, every tile edge between neighbours.
fn scene_file(dir: &Path, extra: &str) -> PathBuf {
    let beech = support::species_dir().join("european_beech.ron");
    let rows: Vec<String> = (0..16)
        .map(|k| {
            let (x, z) = ((k % 4) as f32 * 2.0 - 3.0, (k / 4) as f32 * 2.0 - 3.0);
            format!("(preset: {beech:?}, seed: {}, position_m: ({x}, {z})),", 10 + k)
        })
        .collect();
    let path = dir.join("tiled.ron");
    std::fs::write(
        &path,
        format!(
            "(format_version: 1, name: \"Tiled\", ground_half_size_m: 4, iterations: Some(18), {extra}\n plants: [\n{}\n])",
            rows.join("\n")
        ),
    )
    .unwrap();
    path
}

fn sylva(args: &[&str], paths: &[(&str, &Path)]) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_sylva"));
    c.args(args);
    for (flag, p) in paths {
        c.arg(flag).arg(p);
    }
    c.output().unwrap()
}

#[test]
fn every_plant_stands_on_one_tile_and_margins_hold_those_within_reach() {
    let dir = support::fresh_dir("tiles-cut");
    // Two posts, each written by the one tile its centre stands on.
    let posts = "obstacles: [Cylinder(base_centre_m: (-3.5, 0, -3.5), radius_m: 0.1, height_m: 2), \
                 Cylinder(base_centre_m: (1.2, 0, 3.1), radius_m: 0.1, height_m: 2)],";
    let scene = Scene::load(&scene_file(&dir, posts)).unwrap();
    let tiling = SceneTiles {
        size_m: 2.0,
        margin_m: 1.5,
    };
    let tiles = cut_into_tiles(&scene, &tiling);
    assert_eq!(tiles.len(), 16);
    for (k, t) in tiles.iter().enumerate() {
        assert_eq!(t.index, k);
        assert_eq!(t.index, (t.row * 4 + t.column) as usize);
    }
    let mut owners = vec![0; scene.plants.len()];
    for t in &tiles {
        for &i in &t.own {
            owners[i] += 1;
            let [x, z] = scene.plants[i].position_m;
            assert!(x >= t.min_m[0] && x <= t.max_m[0] && z >= t.min_m[1] && z <= t.max_m[1]);
        }
        for (i, p) in scene.plants.iter().enumerate() {
            let [x, z] = p.position_m;
            let dx = (t.min_m[0] - x).max(x - t.max_m[0]).max(0.0);
            let dz = (t.min_m[1] - z).max(z - t.max_m[1]).max(0.0);
            let within = dx.hypot(dz) <= tiling.margin_m;
            let in_margin = t.margin.contains(&i);
            assert_eq!(in_margin, within && !t.own.contains(&i), "{} plant {i}", t.name());
        }
    }
    assert!(owners.iter().all(|&n| n == 1), "{owners:?}");
    let with_posts: Vec<(usize, &Vec<usize>)> = tiles
        .iter()
        .filter(|t| !t.obstacles.is_empty())
        .map(|t| (t.index, &t.obstacles))
        .collect();
    assert_eq!(with_posts, vec![(0, &vec![0]), (14, &vec![1])]);
    // A corner tile's margin holds its three neighbours' trees (1 m, 1 m and 1.41 m off it).
    assert_eq!(tiles[0].own, vec![0]);
    assert_eq!(tiles[0].margin, vec![1, 4, 5]);
}

#[test]
fn a_margin_over_the_ground_grows_the_whole_scene_and_none_changes_edge_plants() {
    let dir = support::fresh_dir("tiles-bench");
    let scene = scene_file(&dir, "");
    let o = sylva(
        &["bench", "--tile-size-m", "2", "--tile-margins", "0,2,8", "--json"],
        &[("--scene", &scene)],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let b: Value = serde_json::from_slice(&o.stdout).unwrap();
    eprintln!("{b:#}");
    let at = |k: usize| &b["margins"][k];
    let plants = b["whole"]["plants"].as_u64().unwrap();
    assert_eq!(plants, 16);
    // Margin 8 m: every tile grows every plant, so every plant is the whole scene's, bit for bit.
    assert_eq!(at(2)["same_bits"].as_u64(), Some(plants));
    assert_eq!(at(2)["internodes_pct"].as_f64(), Some(0.0));
    // No margin: a tile's plants lose their neighbours across its edges and grow otherwise.
    let none = at(0)["same_bits"].as_u64().unwrap();
    assert!(none < plants / 2, "{none} of {plants} unchanged without a margin");
    let pct = |k: usize| at(k)["internodes_pct"].as_f64().unwrap();
    assert!(pct(0) > 1.0, "{}", pct(0));
    // One spacing of margin brings every plant's nearest neighbours back: closer to the whole.
    assert!(pct(1) < pct(0), "{} vs {}", pct(1), pct(0));
    assert!(
        at(1)["same_bits"].as_u64().unwrap() >= none,
        "{} vs {none}",
        at(1)["same_bits"]
    );
    assert!(at(0)["grown_per_plant"].as_f64() == Some(1.0));
    assert!(at(1)["grown_per_plant"].as_f64().unwrap() > 1.0);
}

/// Runs `sylva batch --scene … --tiles` into a fresh folder; returns it and the report.
fn batch(scene: &Path, name: &str, extra: &[&str]) -> (PathBuf, Value) {
    let out = support::fresh_dir(name);
    let mut args = vec!["batch", "--tiles", "--tile-size-m", "2", "--tile-margin-m", "2"];
    args.extend_from_slice(extra);
    let o = sylva(&args, &[("--scene", scene), ("--out-dir", &out)]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let report = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|p| p.extension().is_some_and(|x| x == "json"))
        .unwrap();
    (out, serde_json::from_slice(&std::fs::read(report).unwrap()).unwrap())
}

#[test]
fn batch_tiles_are_the_same_bytes_for_any_shard_and_thread_count() {
    let dir = support::fresh_dir("tiles-batch");
    let scene = scene_file(&dir, "");
    let (all_dir, all) = batch(&scene, "tiles-batch-all", &["--threads", "2", "--lods", "2"]);
    let (shard_dir, shard) = batch(
        &scene,
        "tiles-batch-shard",
        &["--threads", "1", "--lods", "2", "--shard", "1/3"],
    );
    assert_eq!(all["items_total"], 16);
    assert_eq!(shard["items_total"], 16);
    assert_eq!(shard["shard"], "1/3");
    let items = |r: &Value| r["items"].as_array().unwrap().clone();
    assert_eq!(items(&all).len(), 16);
    let mine = items(&shard);
    assert_eq!(mine.len(), 5, "tiles 1, 4, 7, 10, 13");
    let mut compared = 0;
    for t in &mine {
        let index = t["index"].as_u64().unwrap();
        assert_eq!(index % 3, 1);
        let same = &items(&all)[index as usize];
        assert_eq!(same["tile"], t["tile"]);
        assert_eq!(same["hash"], t["hash"]);
        let file = t["file"].as_str().unwrap();
        if file.is_empty() {
            continue;
        }
        let name = Path::new(file).file_name().unwrap();
        let (a, b) = (
            std::fs::read(all_dir.join(name)).unwrap(),
            std::fs::read(shard_dir.join(name)).unwrap(),
        );
        assert!(
            a == b,
            "{name:?}: the same bytes from shard 1/3 on 1 thread and all tiles on 2"
        );
        compared += 1;
    }
    assert_eq!(compared, 5, "every tile holds a plant");
    // Every plant written once, in the tile it stands on.
    let written: usize = items(&all).iter().map(|t| t["plants"].as_array().unwrap().len()).sum();
    assert_eq!(written, 16);
    let first = items(&all)
        .iter()
        .find(|t| !t["file"].as_str().unwrap().is_empty())
        .map(|t| PathBuf::from(t["file"].as_str().unwrap()))
        .unwrap();
    for report in support::validate(&[first]) {
        support::assert_clean(&report);
    }
}

#[test]
fn bad_tilings_fail_in_one_line_naming_the_field() {
    let dir = support::fresh_dir("tiles-bad");
    let out = dir.join("out");
    let scene = scene_file(&dir, "");
    let cases: Vec<(Vec<&str>, PathBuf, &str)> = vec![
        (vec!["--tiles", "--tile-size-m", "0"], scene.clone(), "--tile-size-m"),
        (
            vec!["--tiles", "--tile-margin-m", "-1"],
            scene.clone(),
            "--tile-margin-m",
        ),
        (
            vec!["--tiles"],
            {
                let d = dir.join("in-file");
                std::fs::create_dir_all(&d).unwrap();
                scene_file(&d, "tiles: (size_m: 0.5),")
            },
            "tiles.size_m",
        ),
        (
            vec!["--tiles"],
            {
                let d = dir.join("no-competition");
                std::fs::create_dir_all(&d).unwrap();
                scene_file(&d, "competition: false,")
            },
            "competition: false",
        ),
    ];
    for (args, file, needle) in cases {
        let mut all = vec!["batch"];
        all.extend(args.iter().copied());
        let o = sylva(&all, &[("--scene", &file), ("--out-dir", &out)]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{args:?}");
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{args:?}: {err}");
    }
    // --tiles needs a scene, a scene takes no presets.
    let o = sylva(&["batch", "--tiles"], &[("--out-dir", &out)]);
    assert!(!o.status.success());
    let o = sylva(
        &["batch", "--presets", "presets"],
        &[("--scene", &scene), ("--out-dir", &out)],
    );
    assert!(!o.status.success());
}
