//! Shared fixtures for the integration tests.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::Value;

use sylva::model::export::Provenance;
use sylva::model::growth::{Grown, grow};
use sylva::model::mesh::plant::{PlantMesh, build_plant_mesh};
use sylva::model::preset::Preset;
use sylva::model::seed::Seed;
use sylva::model::skeleton::{NO_NODE, Skeleton};

/// An empty folder of this name under the test target's scratch space (emptied if it exists).
pub(crate) fn fresh_dir(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The test presets: small plants of each habit (excurrent, decurrent, columnar, weeping, shrub,
/// topiary) that grow in milliseconds, for tests that grow, mesh and render many times. The
/// species library in `presets/` has its own tests (`species.rs`).
pub(crate) fn presets_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/presets")
}

/// The species library: the mature presets shipped in `presets/`.
pub(crate) fn species_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("presets")
}

/// Every test preset, sorted by file name.
pub(crate) fn all_presets() -> Vec<(PathBuf, Preset)> {
    presets_in(&presets_dir())
}

/// Every `*.ron` preset in `dir`, sorted by file name.
pub(crate) fn presets_in(dir: &Path) -> Vec<(PathBuf, Preset)> {
    let mut paths: Vec<PathBuf> = std::fs::read_dir(dir)
        .expect("presets folder")
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "ron"))
        .collect();
    paths.sort();
    paths
        .into_iter()
        .map(|p| {
            let preset = Preset::load(&p).unwrap_or_else(|e| panic!("{e}"));
            (p, preset)
        })
        .collect()
}

/// Loads one shipped preset by file stem.
pub(crate) fn preset(stem: &str) -> Preset {
    Preset::load(&presets_dir().join(format!("{stem}.ron"))).unwrap_or_else(|e| panic!("{e}"))
}

/// Grows and unwraps.
pub(crate) fn grown(p: &Preset, seed: u64) -> Grown {
    grow(p, Seed(seed)).unwrap_or_else(|e| panic!("{}: {e}", p.name))
}

/// `p` grown from `seed` and meshed at every size.
pub(crate) fn plant_of(p: &Preset, seed: u64) -> PlantMesh {
    build_plant_mesh(&grown(p, seed).skeleton, p, Seed(seed), None)
}

/// Where an exported `p` says it came from (no file).
pub(crate) fn provenance(p: &Preset, seed: u64) -> Provenance {
    Provenance {
        preset_name: p.name.clone(),
        preset_file: String::new(),
        seed,
    }
}

/// A leafless plant seen from so far that every tube is under the cut: nothing left to draw.
pub(crate) fn nothing_to_draw() -> (Preset, PlantMesh) {
    let mut empty = small_preset(6);
    empty.leaves.enabled = false;
    let view = sylva::model::lod::ViewSpec {
        distance_m: 1e7,
        screen_height_px: 100.0,
        fov_y_rad: 0.8,
    };
    let nothing = build_plant_mesh(&grown(&empty, 1).skeleton, &empty, Seed(1), Some(view));
    (empty, nothing)
}

/// A small, quick shadow-propagation preset.
pub(crate) fn small_preset(iterations: u32) -> Preset {
    let mut p = Preset {
        name: "small".into(),
        ..Default::default()
    };
    p.growth.iterations = iterations;
    p
}

/// Asserts the skeleton's structure, finiteness and pipe-model radii.
pub(crate) fn assert_sane(skel: &Skeleton, exponent: f32, context: &str) {
    assert!(!skel.is_empty(), "{context}: empty skeleton");
    let errors = skel.structure_errors();
    assert!(errors.is_empty(), "{context}: {:?}", &errors[..errors.len().min(5)]);
    for (i, n) in skel.internodes.iter().enumerate() {
        let mut sum = 0.0f64;
        for c in [n.main_child, n.lateral_child] {
            if c != NO_NODE {
                let rc = skel.internodes[c as usize].radius_m;
                assert!(
                    rc <= n.radius_m * (1.0 + 1e-5),
                    "{context}: internode {i} thinner than child {c}"
                );
                sum += (rc as f64).powf(exponent as f64);
            }
        }
        let own = (n.radius_m as f64).powf(exponent as f64);
        assert!(
            own >= sum * (1.0 - 1e-4),
            "{context}: internode {i} r^n {own} < Σ children {sum}"
        );
    }
}

/// Runs the Khronos validator (tools/gltf-validate) on `files`; one JSON report per file.
pub(crate) fn validate(files: &[PathBuf]) -> Vec<Value> {
    node_tool(
        "gltf-validate",
        "gltf-validator",
        "validate.mjs",
        "the glTF validator",
        files,
    )
}

/// Loads `files` with three.js's GLTFLoader under Node (tools/threejs-load); one JSON report per
/// file (triangles and bounds per node, parse times, the loader's warnings).
pub(crate) fn threejs_load(files: &[PathBuf]) -> Vec<Value> {
    node_tool("threejs-load", "three", "load.mjs", "three.js", files)
}

/// Runs `tools/<tool>/<script>` under Node on `files` (its npm `package` installed by `npm ci
/// --prefix tools/<tool>`); one JSON line of output per file. `what` names it in failures.
fn node_tool(tool: &str, package: &str, script: &str, what: &str, files: &[PathBuf]) -> Vec<Value> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tools").join(tool);
    assert!(
        dir.join("node_modules").join(package).exists(),
        "{what} is not installed: run `npm ci --prefix tools/{tool}`"
    );
    let out = Command::new("node")
        .arg(dir.join(script))
        .args(files)
        .output()
        .unwrap_or_else(|e| panic!("node (Node.js) must be installed to run {what}: {e}"));
    let text = String::from_utf8_lossy(&out.stdout);
    let reports: Vec<Value> = text.lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    assert_eq!(
        reports.len(),
        files.len(),
        "{what} output: {text} {}",
        String::from_utf8_lossy(&out.stderr)
    );
    reports
}

/// Asserts a validator report has no fatal error, no error and no warning.
pub(crate) fn assert_clean(report: &Value) {
    assert!(report.get("fatal").is_none(), "{report}");
    assert_eq!(report["errors"], 0, "{report}");
    assert_eq!(report["warnings"], 0, "{report}");
}
