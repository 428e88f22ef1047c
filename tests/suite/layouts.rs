//! LOD layouts (`--lod-layout msft|nodes|files`) from `sylva grow` and `sylva batch`: each file
//! passes the Khronos validator, three.js draws what the layout promises, and the `files`
//! manifest describes the files beside it.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use serde_json::Value;

use crate::support::{assert_clean, fresh_dir, threejs_load, validate};

const OAK: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/presets/oak.ron");

fn sylva(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_sylva"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap()
}

/// `sylva grow` of the fixture oak (fewer iterations, so it is quick) to `out` with `extra`
/// flags; returns the JSON summary and what it printed on stderr.
fn grow_oak(out: &Path, extra: &[&str]) -> (Value, String) {
    let mut args = vec![
        "grow",
        "--preset",
        OAK,
        "--set",
        "growth.iterations=16",
        "--out",
        out.to_str().unwrap(),
        "--json",
    ];
    args.extend_from_slice(extra);
    let o = sylva(&args);
    let stderr = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(o.status.success(), "{extra:?}: {stderr}");
    (serde_json::from_slice(&o.stdout).unwrap(), stderr)
}

/// [`grow_oak`] in `layout`.
fn grow(out: &Path, layout: &str) -> Value {
    grow_oak(out, &["--lod-layout", layout]).0
}

/// `sylva batch` of one young fixture shrub (seed 1) into `out_dir` with `extra` flags; returns
/// its `batch.json`.
fn batch_shrub(out_dir: &Path, extra: &[&str]) -> Value {
    let mut args = vec![
        "batch",
        "--presets",
        "tests/fixtures/presets/shrub.ron",
        "--seeds",
        "1..1",
        "--set",
        "growth.iterations=10",
        "--out-dir",
        out_dir.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let o = sylva(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&std::fs::read(out_dir.join("batch.json")).unwrap()).unwrap()
}

fn triangles_per_lod(summary: &Value) -> Vec<u64> {
    summary["triangles_per_lod"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| t.as_u64().unwrap())
        .collect()
}

#[test]
fn each_layout_is_valid_and_three_js_draws_what_it_promises() {
    let dir = fresh_dir("lod-layouts");
    let (msft, nodes) = (dir.join("msft.glb"), dir.join("nodes.glb"));
    let msft_summary = grow(&msft, "msft");
    let nodes_summary = grow(&nodes, "nodes");
    let files_summary = grow(&dir.join("split.glb"), "files");
    let levels = triangles_per_lod(&msft_summary);
    assert!(levels.len() >= 2, "{levels:?}");
    for s in [&nodes_summary, &files_summary] {
        assert_eq!(triangles_per_lod(s), levels, "the layout does not change the levels");
    }
    assert_eq!(msft_summary["lod_layout"], "msft");
    assert_eq!(msft_summary["files"], serde_json::json!([msft.to_str().unwrap()]));
    // `files`: a file per level and the manifest, nothing at the path asked for.
    let level_files: Vec<PathBuf> = (0..levels.len())
        .map(|k| dir.join(format!("split_LOD{k}.glb")))
        .collect();
    let manifest_path = dir.join("split_lods.json");
    assert!(!dir.join("split.glb").exists());
    assert_eq!(files_summary["out"], manifest_path.to_str().unwrap());
    let mut listed: Vec<String> = level_files.iter().map(|f| f.to_str().unwrap().to_string()).collect();
    listed.push(manifest_path.to_str().unwrap().to_string());
    assert_eq!(files_summary["files"], serde_json::json!(listed));
    let mut all = vec![msft.clone(), nodes.clone()];
    all.extend(level_files.iter().cloned());
    for report in validate(&all) {
        assert_clean(&report);
    }
    let loaded = threejs_load(&all);
    let shown = |i: usize| loaded[i]["scene_triangles"].as_u64().unwrap();
    // three.js ignores MSFT_lod: the finest level. `nodes`: every level. `files`: its level.
    assert_eq!(shown(0), levels[0]);
    assert_eq!(shown(1), levels.iter().sum::<u64>());
    for (k, &n) in levels.iter().enumerate() {
        assert_eq!(shown(2 + k), n, "level {k}");
    }
    let names: Vec<&str> = loaded[1]["nodes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|n| n["name"].as_str().unwrap())
        .collect();
    for k in 0..levels.len() {
        assert!(names.contains(&format!("Oak_LOD{k}").as_str()), "{names:?}");
    }
    // The `nodes` file names no MSFT_lod; every level carries its switch coverage.
    let gltf = gltf::Gltf::open(&nodes).unwrap();
    assert!(!gltf.extensions_used().any(|e| e == "MSFT_lod"));
    let scene = gltf.default_scene().unwrap();
    let roots: Vec<_> = scene.nodes().collect();
    assert_eq!(roots.len(), 1);
    assert_eq!(roots[0].children().count(), levels.len());
    // The manifest: one entry per file, coverage falling, the last level never culled, and the
    // distances those coverages give at 45°.
    let manifest: Value = serde_json::from_slice(&std::fs::read(&manifest_path).unwrap()).unwrap();
    let entries = manifest["levels"].as_array().unwrap();
    assert_eq!(entries.len(), levels.len());
    let extent = manifest["extent_m"].as_f64().unwrap();
    let mut last_coverage = f64::INFINITY;
    for (k, e) in entries.iter().enumerate() {
        assert_eq!(e["file"], format!("split_LOD{k}.glb"));
        assert_eq!(e["triangles"].as_u64().unwrap(), levels[k]);
        let coverage = e["screen_coverage"].as_f64().unwrap();
        assert!(coverage < last_coverage, "{manifest}");
        last_coverage = coverage;
        if k + 1 == entries.len() {
            assert_eq!(coverage, 0.0);
            assert!(e["switch_distance_m"].is_null());
        } else {
            let d = e["switch_distance_m"].as_f64().unwrap();
            let covered = extent / (2.0 * d * (22.5f64).to_radians().tan());
            assert!((covered - coverage).abs() < 1e-4 * coverage, "{e}");
        }
    }
}

#[test]
fn batch_takes_the_layout_and_a_bad_name_is_refused() {
    let dir = fresh_dir("lod-layouts-batch");
    let report = batch_shrub(&dir.join("out"), &["--lod-layout", "files"]);
    let item = &report["items"][0];
    assert!(
        item["file"].as_str().unwrap().ends_with("shrub_seed1_lods.json"),
        "{item}"
    );
    let files: Vec<PathBuf> = item["files"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| PathBuf::from(f.as_str().unwrap()))
        .collect();
    let total: u64 = files.iter().map(|f| std::fs::metadata(f).unwrap().len()).sum();
    assert_eq!(total, item["bytes"].as_u64().unwrap());
    let glbs: Vec<PathBuf> = files
        .into_iter()
        .filter(|f| f.extension().is_some_and(|e| e == "glb"))
        .collect();
    assert_eq!(glbs.len(), item["triangles_per_lod"].as_array().unwrap().len());
    for report in validate(&glbs) {
        assert_clean(&report);
    }
    let bad = sylva(&["grow", "--preset", OAK, "--lod-layout", "unity", "--out", "x.glb"]);
    assert_eq!(bad.status.code(), Some(2));
    let e = String::from_utf8_lossy(&bad.stderr);
    assert!(e.contains("--lod-layout") && e.contains("msft, nodes, files"), "{e}");
}

#[cfg(feature = "render")]
#[test]
fn grow_and_batch_meet_a_triangle_budget() {
    let dir = fresh_dir("lod-layouts-budget");
    let out = dir.join("budget.glb");
    let budget = 6000;
    let (summary, stderr) = grow_oak(&out, &["--max-triangles", &budget.to_string()]);
    assert!(stderr.contains("triangle budget 6000"), "{stderr}");
    let levels = triangles_per_lod(&summary);
    assert!(levels[0] <= budget && levels[0] > 0, "{levels:?}");
    // One budget per level: as many levels, each within its own.
    let per_level = dir.join("per-level.glb");
    let per = triangles_per_lod(&grow_oak(&per_level, &["--lod-triangles", "8000,3000,1000"]).0);
    assert_eq!(per.len(), 3, "{per:?}");
    for (n, max) in per.iter().zip([8000, 3000, 1000]) {
        assert!(*n > 0 && *n <= max, "{per:?}");
    }
    for report in validate(&[out, per_level]) {
        assert_clean(&report);
    }
    let rising = sylva(&[
        "grow",
        "--preset",
        OAK,
        "--lod-triangles",
        "1000,2000",
        "--out",
        dir.join("r.glb").to_str().unwrap(),
    ]);
    assert_eq!(rising.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&rising.stderr).contains("at most the one before"));
    let report = batch_shrub(&dir.join("batch"), &["--max-triangles", "3000"]);
    assert!(
        report["items"][0]["triangles_per_lod"][0].as_u64().unwrap() <= 3000,
        "{report}"
    );
    let never = sylva(&[
        "grow",
        "--preset",
        OAK,
        "--set",
        "growth.iterations=10",
        "--max-triangles",
        "5",
        "--out",
        dir.join("x.glb").to_str().unwrap(),
    ]);
    assert_eq!(never.status.code(), Some(2));
    let e = String::from_utf8_lossy(&never.stderr);
    assert!(e.contains("cannot be met") && e.contains("the least"), "{e}");
    assert!(!dir.join("x.glb").exists());
}
