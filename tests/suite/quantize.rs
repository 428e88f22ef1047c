//! `--quantize` (KHR_mesh_quantization): quantised files pass the Khronos validator, read back
//! within their stated error bounds, are smaller, keep their bytes for any thread count, load in
//! three.js like the float file, and both `sylva grow` and `sylva batch` take the flag.

use crate::support;

use std::path::Path;
use std::process::Command;

use serde_json::Value;
use support::{assert_clean, fresh_dir, plant_of, preset, provenance, small_preset, threejs_load, validate};
use sylva::model::export::{VertexEncoding, build_document, build_encoded_document, to_glb, write_document};
use sylva::model::mesh::CpuMesh;
use sylva::model::mesh::plant::PlantMesh;
use sylva::model::preset::Preset;

fn quantized_glb(plant: &PlantMesh, p: &Preset, seed: u64) -> Vec<u8> {
    to_glb(&build_encoded_document(
        plant,
        p,
        &provenance(p, seed),
        VertexEncoding::Quantized,
    ))
}

/// A GLB's JSON and BIN chunk.
fn glb_parts(glb: &[u8]) -> (Value, &[u8]) {
    let json_len = u32::from_le_bytes(glb[12..16].try_into().unwrap()) as usize;
    let json = serde_json::from_slice(&glb[20..20 + json_len]).unwrap();
    (json, glb.get(20 + json_len + 8..).unwrap_or_default())
}

fn strings(list: &Value) -> Vec<&str> {
    list.as_array()
        .map_or(Vec::new(), |l| l.iter().map(|v| v.as_str().unwrap()).collect())
}

/// Accessor `index` decoded as glTF defines it (normalised integers to [−1, 1] or [0, 1],
/// others as they are), one `Vec` per element; also checks glTF's 4-byte vertex alignment.
fn read_accessor(json: &Value, bin: &[u8], index: &Value) -> Vec<Vec<f64>> {
    let a = &json["accessors"][index.as_u64().unwrap() as usize];
    let view = &json["bufferViews"][a["bufferView"].as_u64().unwrap() as usize];
    let components = match a["type"].as_str().unwrap() {
        "SCALAR" => 1,
        "VEC2" => 2,
        "VEC3" => 3,
        "VEC4" => 4,
        t => panic!("type {t}"),
    };
    let component_type = a["componentType"].as_u64().unwrap();
    let size = match component_type {
        5120 | 5121 => 1,
        5122 | 5123 => 2,
        5125 | 5126 => 4,
        c => panic!("componentType {c}"),
    };
    let normalized = a["normalized"].as_bool().unwrap_or(false);
    let stride = view["byteStride"].as_u64().map_or(components * size, |s| s as usize);
    let start = view["byteOffset"].as_u64().unwrap_or(0) as usize + a["byteOffset"].as_u64().unwrap_or(0) as usize;
    if view["target"] == 34962 {
        assert!(
            start.is_multiple_of(4) && stride.is_multiple_of(4) && stride >= components * size,
            "{a} {view}"
        );
    }
    let count = a["count"].as_u64().unwrap() as usize;
    assert!(start + stride * count.saturating_sub(1) + components * size <= bin.len());
    (0..count)
        .map(|i| {
            (0..components)
                .map(|k| {
                    let b = &bin[start + i * stride + k * size..][..size];
                    match (component_type, normalized) {
                        (5120, false) => b[0] as i8 as f64,
                        (5120, true) => (b[0] as i8 as f64 / 127.0).max(-1.0),
                        (5121, false) => b[0] as f64,
                        (5121, true) => b[0] as f64 / 255.0,
                        (5122, false) => i16::from_le_bytes([b[0], b[1]]) as f64,
                        (5122, true) => (i16::from_le_bytes([b[0], b[1]]) as f64 / 32767.0).max(-1.0),
                        (5123, false) => u16::from_le_bytes([b[0], b[1]]) as f64,
                        (5123, true) => u16::from_le_bytes([b[0], b[1]]) as f64 / 65535.0,
                        (5125, _) => u32::from_le_bytes(b.try_into().unwrap()) as f64,
                        _ => f32::from_le_bytes(b.try_into().unwrap()) as f64,
                    }
                })
                .collect()
        })
        .collect()
}

fn length(v: &[f64]) -> f64 {
    v.iter().map(|c| c * c).sum::<f64>().sqrt()
}

/// The worst errors of a quantised file against the plant it was made from.
#[derive(Debug, Default)]
struct Worst {
    /// Per axis (m).
    position_axis_m: f64,
    /// Distance (m).
    position_m: f64,
    /// |renormalised − original| of normals and tangents.
    direction: f64,
    /// Per axis, in texture repeats, after the texture transform.
    uv: f64,
}

/// Reads every level of quantised `glb` back, dequantises it with the node transforms and
/// texture transforms, and compares it with `plant` (which the float export writes exactly,
/// `export.rs` checks). Asserts the bounds; returns the worst errors.
fn compare_with_plant(glb: &[u8], plant: &PlantMesh) -> Worst {
    let (json, bin) = glb_parts(glb);
    let required = strings(&json["extensionsRequired"]);
    assert!(required.contains(&"KHR_mesh_quantization"), "{required:?}");
    assert!(strings(&json["extensionsUsed"]).contains(&"KHR_mesh_quantization"));
    let mut worst = Worst::default();
    for (k, lod) in plant.lods.iter().enumerate() {
        let node = &json["nodes"][k];
        let step = node["scale"][0].as_f64().unwrap();
        assert_eq!(node["scale"], serde_json::json!([step, step, step]), "uniform scale");
        assert_eq!(step.log2().fract(), 0.0, "a power of two: {step}");
        assert_eq!(
            node["translation"], json["nodes"][0]["translation"],
            "one grid for every level"
        );
        let offset: Vec<f64> = (0..3).map(|i| node["translation"][i].as_f64().unwrap()).collect();
        let mesh = &json["meshes"][node["mesh"].as_u64().unwrap() as usize];
        let ours: Vec<&CpuMesh> = [&lod.bark, &lod.leaves]
            .into_iter()
            .filter(|m| !m.indices.is_empty())
            .collect();
        let primitives = mesh["primitives"].as_array().unwrap();
        assert_eq!(primitives.len(), ours.len());
        for (primitive, m) in primitives.iter().zip(ours) {
            let attributes = &primitive["attributes"];
            let accessor = |name: &str| read_accessor(&json, bin, &attributes[name]);
            // Positions: the grid's integers, within half a step per axis.
            let position = &json["accessors"][attributes["POSITION"].as_u64().unwrap() as usize];
            assert_eq!(
                (position["componentType"].as_u64(), position.get("normalized")),
                (Some(5122), None)
            );
            let q = accessor("POSITION");
            for (key, pick) in [("min", f64::min as fn(f64, f64) -> f64), ("max", f64::max)] {
                let written: Vec<f64> = (0..3).map(|i| position[key][i].as_f64().unwrap()).collect();
                let data: Vec<f64> = (0..3).map(|i| q.iter().map(|v| v[i]).reduce(pick).unwrap()).collect();
                assert_eq!(written, data, "POSITION {key}: the integers written");
            }
            for (q, p) in q.iter().zip(&m.positions) {
                let back: Vec<f64> = (0..3).map(|i| offset[i] + step * q[i]).collect();
                let d: Vec<f64> = (0..3).map(|i| back[i] - p[i] as f64).collect();
                worst.position_axis_m = worst.position_axis_m.max(d.iter().fold(0.0, |w, c| w.max(c.abs())));
                worst.position_m = worst.position_m.max(length(&d));
            }
            assert!(worst.position_axis_m <= step / 2.0, "{worst:?}, step {step}");
            // Normals and tangents: normalised bytes, within 1/127 once renormalised.
            let mut directions = vec![(
                accessor("NORMAL"),
                m.normals.iter().map(|n| n.to_vec()).collect::<Vec<_>>(),
            )];
            if !m.tangents.is_empty() {
                let t = accessor("TANGENT");
                for (t, ours) in t.iter().zip(&m.tangents) {
                    assert_eq!(t[3], ours[3] as f64, "tangent w");
                }
                directions.push((t, m.tangents.iter().map(|t| t[..3].to_vec()).collect()));
            }
            for (read, ours) in directions {
                assert_eq!(read.len(), m.vertex_count());
                for (r, o) in read.iter().zip(ours) {
                    let len = length(&r[..3]);
                    assert!((len - 1.0).abs() <= 0.00674, "unit to the validator: {r:?}");
                    let d: Vec<f64> = (0..3).map(|i| r[i] / len - o[i] as f64).collect();
                    worst.direction = worst.direction.max(length(&d));
                }
            }
            // UVs through the material's texture transform (the same on every texture of it).
            let material = &json["materials"][primitive["material"].as_u64().unwrap() as usize];
            let base = &material["pbrMetallicRoughness"]["baseColorTexture"];
            if let Some(normal) = material.get("normalTexture") {
                assert_eq!(normal["extensions"], base["extensions"]);
            }
            let transform = &base["extensions"]["KHR_texture_transform"];
            let (uv_offset, uv_scale) = if transform.is_null() {
                ([0.0; 2], [1.0; 2])
            } else {
                let at = |key: &str, i: usize| transform[key][i].as_f64().unwrap();
                ([at("offset", 0), at("offset", 1)], [at("scale", 0), at("scale", 1)])
            };
            let uv_accessor = &json["accessors"][attributes["TEXCOORD_0"].as_u64().unwrap() as usize];
            assert_eq!(uv_accessor["componentType"], 5123);
            let uv_step = if transform.is_null() {
                1.0 / 65535.0
            } else {
                uv_scale[0].max(uv_scale[1])
            };
            for (r, o) in accessor("TEXCOORD_0").iter().zip(&m.uvs) {
                for i in 0..2 {
                    let d = (uv_offset[i] + uv_scale[i] * r[i] - o[i] as f64).abs();
                    assert!(d <= uv_step / 2.0, "uv {r:?} {o:?} {uv_offset:?} {uv_scale:?}");
                    worst.uv = worst.uv.max(d);
                }
            }
            // Colours and indices exactly as in the float file.
            if !m.colours.is_empty() {
                let c = accessor("COLOR_0");
                assert!(
                    c.iter()
                        .zip(&m.colours)
                        .all(|(r, o)| (0..4).all(|i| r[i] == o[i] as f64 / 255.0))
                );
            }
            let indices = read_accessor(&json, bin, &primitive["indices"]);
            assert!(indices.iter().zip(&m.indices).all(|(r, &o)| r[0] == o as f64));
        }
    }
    // The grid meets the finest level's chord tolerance (the mesher's own error).
    assert!(
        worst.position_m <= plant.lods[0].level.chord_tolerance_m as f64,
        "{worst:?}"
    );
    assert!(worst.direction <= 1.0 / 127.0, "{worst:?}");
    worst
}

#[test]
fn quantized_exports_pass_the_khronos_validator() {
    let dir = fresh_dir("quantize_validator");
    let mut cases = vec![
        ("oak", preset("oak")),
        ("conifer", preset("conifer")),
        ("topiary", preset("topiary")),
    ];
    // COLOR_0 on both primitives: per-leaf colours and thick-bark tints.
    let mut coloured = preset("birch");
    coloured.leaves.colour_variation = 0.15;
    coloured.geometry.thick_bark_colour = [0.4, 0.4, 0.5];
    coloured.geometry.thick_bark_radius_m = 0.02;
    cases.push(("birch-colours", coloured));
    // No leaves at all (no leaf material), and the bare seedling (no bark UVs past 1).
    let mut bare = small_preset(6);
    bare.leaves.enabled = false;
    let mut seedling = small_preset(0);
    seedling.lod.levels = 2;
    // A tolerance 16 bits cannot meet across the plant: f32 positions, the rest quantised.
    let mut fine = small_preset(6);
    fine.geometry.chord_tolerance_m = 1e-5;
    cases.extend([("leafless", bare), ("seedling", seedling), ("fine-tolerance", fine)]);
    let mut files = Vec::new();
    for (name, p) in &cases {
        let plant = plant_of(p, 3);
        let doc = build_encoded_document(&plant, p, &provenance(p, 3), VertexEncoding::Quantized);
        for ext in ["glb", "gltf"] {
            let file = dir.join(format!("{name}.{ext}"));
            write_document(&doc, &file).unwrap();
            files.push(file);
        }
    }
    // Nothing left to draw: nothing to quantise, so no extension either.
    let (empty, nothing) = support::nothing_to_draw();
    let doc = build_encoded_document(&nothing, &empty, &provenance(&empty, 1), VertexEncoding::Quantized);
    assert!(doc.json.get("extensionsRequired").is_none() && doc.quantization.is_none());
    let file = dir.join("nothing.glb");
    write_document(&doc, &file).unwrap();
    files.push(file);
    for report in validate(&files) {
        assert_clean(&report);
        // The validator checks both extensions itself: what it cannot check is only ours.
        for code in report["info_codes"].as_array().unwrap() {
            assert!(
                ["UNSUPPORTED_EXTENSION", "UNUSED_OBJECT", "NODE_EMPTY"].contains(&code.as_str().unwrap()),
                "{report}"
            );
        }
    }
    // The leafless file has bark only, with UVs past 1: the texture transform, required.
    let (leafless, _) = glb_parts(&std::fs::read(dir.join("leafless.glb")).unwrap());
    assert_eq!(
        strings(&leafless["extensionsRequired"]),
        ["KHR_mesh_quantization", "KHR_texture_transform"]
    );
    let (fine, _) = glb_parts(&std::fs::read(dir.join("fine-tolerance.glb")).unwrap());
    for primitive in fine["meshes"][0]["primitives"].as_array().unwrap() {
        let accessor = |name: &str| &fine["accessors"][primitive["attributes"][name].as_u64().unwrap() as usize];
        assert_eq!(accessor("POSITION")["componentType"], 5126);
        assert_eq!(accessor("NORMAL")["componentType"], 5120);
    }
    assert!(
        fine["nodes"]
            .as_array()
            .unwrap()
            .iter()
            .all(|n| n.get("scale").is_none())
    );
    assert!(strings(&fine["extensionsRequired"]).contains(&"KHR_mesh_quantization"));
    // Every file requires the texture transform exactly when a material uses it.
    for file in files.iter().filter(|f| f.extension().is_some_and(|e| e == "glb")) {
        let (json, _) = glb_parts(&std::fs::read(file).unwrap());
        let transformed = json["materials"].to_string().contains("KHR_texture_transform");
        let required = strings(&json["extensionsRequired"]).contains(&"KHR_texture_transform");
        assert_eq!(transformed, required, "{}", file.display());
    }
}

#[test]
fn dequantised_attributes_are_within_their_bounds() {
    // The fixture oak (bark UVs up to 21 repeats along) and the coloured birch (up to 89).
    let oak = preset("oak");
    let mut birch = preset("birch");
    birch.leaves.colour_variation = 0.15;
    birch.geometry.thick_bark_colour = [0.4, 0.4, 0.5];
    birch.geometry.thick_bark_radius_m = 0.02;
    for p in [oak, birch] {
        let plant = plant_of(&p, p.seed);
        let doc = build_encoded_document(&plant, &p, &provenance(&p, p.seed), VertexEncoding::Quantized);
        let report = doc.quantization.clone().expect("quantised");
        let worst = compare_with_plant(&to_glb(&doc), &plant);
        eprintln!("{}: {report:?}, worst {worst:?}", p.name);
        let step = report.position_step_m.unwrap() as f64;
        assert!(worst.position_m <= report.position_error_max_m.unwrap() as f64);
        assert!(worst.position_axis_m > step / 4.0, "the bound is tight, not vacuous");
        let [u, v] = report.bark_uv_step.unwrap();
        // Within half a texel of the 256 × 512 bark image.
        assert!(u <= 1.0 / 256.0 && v <= 1.0 / 512.0, "{report:?}");
    }
}

/// Measured on the fixture oak (seed 1, four levels) without wind data: 21,561,300 bytes plain,
/// 12,428,100 quantised, a ratio of 0.576 (the three embedded PNGs, about 0.5 MB, are in both).
/// The `_WIND_*` attributes (64 bytes a vertex) stay f32 in both, so with them (`--wind-data
/// attributes`) the ratio is about 0.81.
#[test]
fn quantized_files_are_smaller() {
    let p = preset("oak");
    let with_wind = plant_of(&p, p.seed);
    for (plant, most) in [(with_wind.clone().without_wind(), 0.65), (with_wind, 0.85)] {
        let plain = to_glb(&build_document(&plant, &p, &provenance(&p, p.seed))).len();
        let quantized = quantized_glb(&plant, &p, p.seed).len();
        let ratio = quantized as f64 / plain as f64;
        eprintln!("plain {plain} B, quantised {quantized} B, ratio {ratio:.3}");
        assert!(ratio < most, "{ratio}");
    }
}

#[test]
fn quantized_bytes_do_not_depend_on_the_thread_count() {
    let p = preset("weeping");
    let glb = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| quantized_glb(&plant_of(&p, 2), &p, 2))
    };
    assert!(glb(1) == glb(2));
}

#[test]
fn three_js_loads_the_quantized_file_like_the_float_one() {
    let dir = fresh_dir("quantize_threejs");
    let p = preset("oak");
    let plant = plant_of(&p, p.seed);
    let (plain, quantized) = (dir.join("plain.glb"), dir.join("quantized.glb"));
    std::fs::write(&plain, to_glb(&build_document(&plant, &p, &provenance(&p, p.seed)))).unwrap();
    let doc = build_encoded_document(&plant, &p, &provenance(&p, p.seed), VertexEncoding::Quantized);
    let step = doc.quantization.as_ref().unwrap().position_step_m.unwrap() as f64;
    std::fs::write(&quantized, to_glb(&doc)).unwrap();
    let reports = threejs_load(&[plain, quantized]);
    for r in &reports {
        assert!(r.get("error").is_none(), "{r}");
        assert_eq!(r["warnings"], serde_json::json!([]), "{r}");
    }
    let (a, b) = (&reports[0], &reports[1]);
    let per_level: Vec<u64> = plant.triangles_per_lod().iter().map(|&t| t as u64).collect();
    for r in [a, b] {
        let got: Vec<u64> = r["nodes"]
            .as_array()
            .unwrap()
            .iter()
            .map(|n| n["triangles"].as_u64().unwrap())
            .collect();
        assert_eq!(got, per_level, "{r}");
    }
    for (na, nb) in a["nodes"]
        .as_array()
        .unwrap()
        .iter()
        .zip(b["nodes"].as_array().unwrap())
    {
        assert_eq!(na["name"], nb["name"]);
        assert_eq!(
            (na["position_array"].as_str(), nb["position_array"].as_str()),
            (Some("Float32Array"), Some("Int16Array"))
        );
        // Drawn in the same place: bounds within half a step (and f32 rounding).
        for key in ["bbox_min", "bbox_max"] {
            for i in 0..3 {
                let d = (na[key][i].as_f64().unwrap() - nb[key][i].as_f64().unwrap()).abs();
                assert!(d <= step / 2.0 + 1e-5, "{key} {na} {nb}");
            }
        }
    }
}

#[test]
fn grow_and_batch_take_quantize() {
    let dir = fresh_dir("quantize_cli");
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let sylva = |args: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_sylva"))
            .args(args)
            .current_dir(root)
            .output()
            .unwrap()
    };
    let required = |file: &Path| {
        let (json, _) = glb_parts(&std::fs::read(file).unwrap());
        strings(&json["extensionsRequired"]).contains(&"KHR_mesh_quantization")
    };
    let oak = "tests/fixtures/presets/oak.ron";
    let out = dir.join("oak.glb");
    let grow = ["grow", "--preset", oak, "--iterations", "10", "--json"];
    let o = sylva(&[&grow[..], &["--out", out.to_str().unwrap(), "--quantize"]].concat());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let summary: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(
        summary["quantization"]["position_step_m"].as_f64().unwrap() > 0.0,
        "{summary}"
    );
    assert!(required(&out));
    // Without --quantize the summary has no such key and the file no such extension.
    let plain = dir.join("plain.glb");
    let o = sylva(&[&grow[..], &["--out", plain.to_str().unwrap()]].concat());
    let summary: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(summary.get("quantization").is_none() && !required(&plain));
    // --quantize shapes an export: without --out it is refused.
    let o = sylva(&["grow", "--preset", oak, "--iterations", "3", "--quantize"]);
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(e.contains("--quantize") && e.contains("add --out"), "{e}");
    // batch, in both formats.
    let mut files = Vec::new();
    for format in ["glb", "gltf"] {
        let out_dir = dir.join(format!("batch-{format}"));
        let o = sylva(&[
            "batch",
            "--presets",
            "tests/fixtures/presets/shrub.ron",
            "tests/fixtures/presets/columnar.ron",
            "--seeds",
            "1..2",
            "--set",
            "growth.iterations=10",
            "--format",
            format,
            "--out-dir",
            out_dir.to_str().unwrap(),
            "--quantize",
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let report: Value = serde_json::from_slice(&std::fs::read(out_dir.join("batch.json")).unwrap()).unwrap();
        for item in report["items"].as_array().unwrap() {
            files.push(Path::new(item["file"].as_str().unwrap()).to_path_buf());
        }
    }
    assert_eq!(files.len(), 8);
    for file in files.iter().filter(|f| f.extension().is_some_and(|e| e == "glb")) {
        assert!(required(file), "{}", file.display());
    }
    for report in validate(&files) {
        assert_clean(&report);
    }
}
