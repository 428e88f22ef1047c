//! glTF export: every preset passes the Khronos validator (zero errors, zero warnings,
//! degenerate triangles promoted to errors); what the validator cannot check (MSFT_lod,
//! diffuse transmission) is checked here; files read back through the `gltf` crate; writes are
//! atomic; the same preset and seed give the same bytes.

use crate::support;

use serde_json::Value;
use support::{all_presets, assert_clean, fresh_dir, plant_of, preset, provenance, small_preset, validate};
use sylva::model::export::{build_document, to_glb, write_document};
use sylva::model::mesh::plant::PlantMesh;
use sylva::model::preset::Preset;

#[test]
fn every_preset_passes_the_khronos_validator() {
    let dir = fresh_dir("validator");
    let mut files = Vec::new();
    for (path, p) in all_presets() {
        let plant = plant_of(&p, p.seed);
        let doc = build_document(&plant, &p, &provenance(&p, p.seed));
        let stem = path.file_stem().unwrap().to_string_lossy().into_owned();
        let file = dir.join(format!("{stem}.glb"));
        write_document(&doc, &file).unwrap();
        files.push(file);
    }
    // The .gltf + .bin form too, with a name that needs escaping in its uri.
    let p = preset("shrub");
    let plant = plant_of(&p, 2);
    let doc = build_document(&plant, &p, &provenance(&p, 2));
    let gltf = dir.join("shrub #2.gltf");
    write_document(&doc, &gltf).unwrap();
    assert!(dir.join("shrub #2.bin").exists());
    files.push(gltf);
    // Per-leaf colours (COLOR_0 on the leaf primitive).
    let mut varied = preset("birch");
    varied.leaves.colour_variation = 0.15;
    let file = dir.join("birch-colours.glb");
    write_document(
        &build_document(&plant_of(&varied, 4), &varied, &provenance(&varied, 4)),
        &file,
    )
    .unwrap();
    files.push(file);
    // Thick-bark vertex colours (COLOR_0 on the bark primitive).
    let mut thick = preset("birch");
    thick.geometry.thick_bark_colour = [0.4, 0.4, 0.5];
    thick.geometry.thick_bark_radius_m = 0.02;
    let file = dir.join("birch-thick-bark.glb");
    write_document(
        &build_document(&plant_of(&thick, 4), &thick, &provenance(&thick, 4)),
        &file,
    )
    .unwrap();
    files.push(file);
    // Edge cases: no leaves at all (no leaf primitive), and the bare seedling.
    let mut bare = small_preset(6);
    bare.leaves.enabled = false;
    let mut seedling = small_preset(0);
    seedling.lod.levels = 2;
    for (name, p) in [("leafless", bare), ("seedling", seedling)] {
        let plant = plant_of(&p, 3);
        let file = dir.join(format!("{name}.glb"));
        write_document(&build_document(&plant, &p, &provenance(&p, 3)), &file).unwrap();
        files.push(file);
    }
    // Nothing left to draw at all (no leaves, every tube under the cut): still a valid file.
    let (empty, nothing) = support::nothing_to_draw();
    assert!(nothing.triangles_per_lod().iter().all(|&t| t == 0));
    for name in ["nothing.glb", "nothing.gltf"] {
        let file = dir.join(name);
        write_document(&build_document(&nothing, &empty, &provenance(&empty, 1)), &file).unwrap();
        files.push(file);
    }
    assert!(!dir.join("nothing.bin").exists(), "no buffer, no .bin");
    // The leafless file carries no leaf material, texture or transmission extension.
    let leafless = std::fs::read(dir.join("leafless.glb")).unwrap();
    let json = json_chunk(&leafless);
    assert_eq!(json["materials"].as_array().unwrap().len(), 1);
    assert_eq!(json["images"].as_array().unwrap().len(), 2);
    assert!(!json["extensionsUsed"].to_string().contains("diffuse_transmission"));
    for report in validate(&files) {
        assert_clean(&report);
        // What the validator reports it could not check: only our extensions.
        for code in report["info_codes"].as_array().unwrap() {
            assert!(
                ["UNSUPPORTED_EXTENSION", "UNUSED_OBJECT", "NODE_EMPTY"].contains(&code.as_str().unwrap()),
                "{report}"
            );
        }
    }
}

#[test]
fn a_broken_file_fails_the_validator() {
    // The validator check is real: a GLB with an index past the end is caught.
    let p = small_preset(6);
    let mut plant = plant_of(&p, 1);
    let n = plant.lods[0].bark.vertex_count() as u32;
    plant.lods[0].bark.indices[0] = n + 5;
    let doc = build_document(&plant, &p, &provenance(&p, 1));
    let file = fresh_dir("broken").join("broken.glb");
    std::fs::write(&file, to_glb(&doc)).unwrap();
    let report = &validate(std::slice::from_ref(&file))[0];
    assert!(report["errors"].as_u64().unwrap() > 0, "{report}");
}

fn json_chunk(glb: &[u8]) -> Value {
    let len = u32::from_le_bytes(glb[12..16].try_into().unwrap()) as usize;
    serde_json::from_slice(&glb[20..20 + len]).unwrap()
}

#[test]
fn lod_chain_and_leaf_material_are_as_specified() {
    let p = preset("oak");
    let plant = plant_of(&p, p.seed);
    let doc = build_document(&plant, &p, &provenance(&p, p.seed));
    let json = json_chunk(&to_glb(&doc));
    // MSFT_lod on the one scene node, coarser levels by id in decreasing quality.
    assert_eq!(json["scenes"][0]["nodes"], serde_json::json!([0]));
    let node = &json["nodes"][0];
    assert_eq!(node["extensions"]["MSFT_lod"]["ids"], serde_json::json!([1, 2, 3]));
    let coverage: Vec<f64> = node["extras"]["MSFT_screencoverage"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    assert_eq!(coverage.len(), 4, "one hint per level");
    assert!(
        coverage.windows(2).all(|w| w[1] < w[0]) && coverage[3] == 0.0,
        "{coverage:?}"
    );
    assert!(coverage.iter().all(|c| (0.0..=1.0).contains(c)));
    for (k, lod) in plant.lods.iter().enumerate() {
        let mesh = &json["meshes"][json["nodes"][k]["mesh"].as_u64().unwrap() as usize];
        let tris: u64 = mesh["primitives"]
            .as_array()
            .unwrap()
            .iter()
            .map(|pr| {
                json["accessors"][pr["indices"].as_u64().unwrap() as usize]["count"]
                    .as_u64()
                    .unwrap()
                    / 3
            })
            .sum();
        assert_eq!(tris as usize, lod.triangle_count());
    }
    let used: Vec<&str> = json["extensionsUsed"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    assert!(used.contains(&"MSFT_lod") && used.contains(&"KHR_materials_diffuse_transmission"));
    assert!(
        json.get("extensionsRequired").is_none(),
        "viewers without the extensions must still load it"
    );
    // Leaf material: MASK, cutoff, double-sided, not metallic, diffuse transmission (not
    // KHR_materials_transmission, which is refractive glass).
    let leaf = &json["materials"][1];
    assert_eq!(leaf["alphaMode"], "MASK");
    assert!((leaf["alphaCutoff"].as_f64().unwrap() - p.leaves.alpha_cutoff as f64).abs() < 1e-6);
    assert_eq!(leaf["doubleSided"], true);
    assert_eq!(leaf["pbrMetallicRoughness"]["metallicFactor"], 0.0);
    let dt = &leaf["extensions"]["KHR_materials_diffuse_transmission"];
    assert!((dt["diffuseTransmissionFactor"].as_f64().unwrap() - p.leaves.transmission as f64).abs() < 1e-6);
    assert_eq!(dt["diffuseTransmissionColorFactor"].as_array().unwrap().len(), 3);
    assert!(leaf["extensions"].get("KHR_materials_transmission").is_none());
    let bark = &json["materials"][0];
    assert!(bark["normalTexture"].is_object() && bark.get("alphaMode").is_none());
    // Provenance.
    let extras = &json["asset"]["extras"];
    assert_eq!(extras["preset"], "Oak");
    assert_eq!(extras["seed"], p.seed);
    assert_eq!(extras["sylva_version"], env!("CARGO_PKG_VERSION"));
}

#[test]
fn a_species_export_embeds_only_its_leaf_and_bark_textures() {
    use sylva::model::preset::{BarkKind, LeafShape};
    let dir = fresh_dir("species_textures");
    let assets = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets");
    let cases = [
        (
            LeafShape::Oak,
            BarkKind::Fissured,
            [0.8, 0.75, 0.7],
            "leaf_oak",
            "bark_fissured",
        ),
        (
            LeafShape::SpruceShoot,
            BarkKind::Scaly,
            [1.0; 3],
            "leaf_spruce_shoot",
            "bark_scaly",
        ),
        (
            LeafShape::Willow,
            BarkKind::Birch,
            [1.0, 1.0, 0.9],
            "leaf_willow",
            "bark_birch",
        ),
    ];
    let mut files = Vec::new();
    for (shape, bark, tint, leaf_name, bark_name) in cases {
        let mut p = small_preset(6);
        p.leaves.shape = shape;
        p.geometry.bark = bark;
        p.geometry.bark_colour = tint;
        let glb = to_glb(&build_document(&plant_of(&p, 3), &p, &provenance(&p, 3)));
        let json = json_chunk(&glb);
        let json_len = u32::from_le_bytes(glb[12..16].try_into().unwrap()) as usize;
        let bin = &glb[20 + json_len + 8..];
        let images = json["images"].as_array().unwrap();
        let names: Vec<&str> = images.iter().map(|i| i["name"].as_str().unwrap()).collect();
        let albedo = format!("{bark_name}_albedo");
        let normal = format!("{bark_name}_normal");
        assert_eq!(names, [albedo.as_str(), normal.as_str(), leaf_name]);
        // Each image is the asset's PNG, byte for byte.
        for (image, name) in images.iter().zip(&names) {
            let view = &json["bufferViews"][image["bufferView"].as_u64().unwrap() as usize];
            let offset = view["byteOffset"].as_u64().unwrap_or(0) as usize;
            let len = view["byteLength"].as_u64().unwrap() as usize;
            let file = std::fs::read(assets.join(format!("{name}.png"))).unwrap();
            assert!(bin[offset..offset + len] == file[..], "{name} differs from its asset");
        }
        // The tint is the bark's baseColorFactor; white writes none (glTF's default).
        let factor = &json["materials"][0]["pbrMetallicRoughness"]["baseColorFactor"];
        if tint == [1.0; 3] {
            assert!(factor.is_null(), "{factor}");
        } else {
            let got: Vec<f64> = factor.as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
            let want = [tint[0] as f64, tint[1] as f64, tint[2] as f64, 1.0];
            assert!(got.iter().zip(want).all(|(g, w)| (g - w).abs() < 1e-6), "{got:?}");
        }
        let file = dir.join(format!("{leaf_name}.glb"));
        std::fs::write(&file, &glb).unwrap();
        files.push(file);
    }
    for report in validate(&files) {
        assert_clean(&report);
    }
}

#[test]
fn round_trip_through_the_gltf_crate_keeps_counts_and_bounds() {
    let p = preset("birch");
    let plant = plant_of(&p, 7);
    let glb = to_glb(&build_document(&plant, &p, &provenance(&p, 7)));
    let gltf = gltf::Gltf::from_slice_without_validation(&glb).unwrap();
    let blob = gltf.blob.as_deref().unwrap();
    let nodes: Vec<_> = gltf.document.nodes().collect();
    assert_eq!(nodes.len(), plant.lods.len());
    assert_eq!(gltf.document.images().count(), 3);
    for (node, lod) in nodes.iter().zip(&plant.lods) {
        let mesh = node.mesh().unwrap();
        let prims: Vec<_> = mesh.primitives().collect();
        assert_eq!(prims.len(), 2);
        for (prim, ours) in prims.iter().zip([&lod.bark, &lod.leaves]) {
            let reader = prim.reader(|_| Some(blob));
            let positions: Vec<[f32; 3]> = reader.read_positions().unwrap().collect();
            assert_eq!(positions, ours.positions);
            let indices: Vec<u32> = reader.read_indices().unwrap().into_u32().collect();
            assert_eq!(indices, ours.indices);
            assert_eq!(reader.read_normals().unwrap().count(), ours.vertex_count());
            assert_eq!(reader.read_tangents().map_or(0, |t| t.count()), ours.tangents.len());
            let bb = prim.bounding_box();
            let (lo, hi) = ours.bounds().unwrap();
            assert_eq!((bb.min, bb.max), (lo, hi));
        }
    }
}

/// One primitive's COLOR_0 as read back (`None` where it has none).
type Colour0 = Option<Vec<[u8; 4]>>;

/// Seed 7 of `p` exported and read back: the plant, and per level the COLOR_0 of its bark and of
/// its leaf primitive.
fn colour_0_per_level(p: &Preset) -> (PlantMesh, Vec<[Colour0; 2]>) {
    let plant = plant_of(p, 7);
    let glb = to_glb(&build_document(&plant, p, &provenance(p, 7)));
    let gltf = gltf::Gltf::from_slice_without_validation(&glb).unwrap();
    let blob = gltf.blob.as_deref().unwrap();
    let per_level = gltf
        .document
        .nodes()
        .map(|node| {
            let mesh = node.mesh().unwrap();
            [0, 1].map(|k| {
                let primitive = mesh.primitives().nth(k)?;
                let reader = primitive.reader(|_| Some(blob));
                reader.read_colors(0).map(|c| c.into_rgba_u8().collect())
            })
        })
        .collect();
    (plant, per_level)
}

#[test]
fn leaf_colours_are_written_as_color_0_only_when_they_vary() {
    let mut p = preset("birch");
    let (_, plain) = colour_0_per_level(&p);
    assert!(
        plain.iter().flatten().all(Option::is_none),
        "COLOR_0 without colour variation"
    );
    p.leaves.colour_variation = 0.15;
    let (plant, varied) = colour_0_per_level(&p);
    for (lod, [bark, leaves]) in plant.lods.iter().zip(varied) {
        assert!(bark.is_none(), "bark has no COLOR_0");
        let colours = leaves.expect("COLOR_0 on the leaf primitive");
        // Each card's four corners carry its leaf's colour, in the kept (rank) order.
        let expected: Vec<[u8; 4]> = plant.leaves[..lod.leaves_kept]
            .iter()
            .flat_map(|l| [l.colour; 4])
            .collect();
        assert_eq!(colours, expected, "LOD{}", lod.level.index);
    }
    // Up to 15% darker: red between 217 and 255, and not all alike.
    let reds: Vec<u8> = plant.leaves.iter().map(|l| l.colour[0]).collect();
    assert!(reds.iter().all(|&r| r >= 216) && reds.iter().any(|&r| r < 222) && reds.iter().any(|&r| r > 250));
}

#[test]
fn thick_bark_is_written_as_color_0_only_when_set() {
    let bark_colours = |p: &Preset| {
        let (plant, per_level) = colour_0_per_level(p);
        (plant, per_level.into_iter().map(|[bark, _]| bark).collect::<Vec<_>>())
    };
    let mut p = preset("birch");
    assert!(
        bark_colours(&p).1.iter().all(Option::is_none),
        "no COLOR_0 on plain bark"
    );
    // A radius alone, with a white tint, writes nothing either.
    p.geometry.thick_bark_radius_m = 0.02;
    assert!(
        bark_colours(&p).1.iter().all(Option::is_none),
        "no COLOR_0 for a white tint"
    );
    p.geometry.thick_bark_colour = [0.4, 0.4, 0.5];
    let (plant, read) = bark_colours(&p);
    for (lod, colours) in plant.lods.iter().zip(read) {
        assert_eq!(colours.as_ref(), Some(&lod.bark.colours), "LOD{}", lod.level.index);
    }
    // The trunk's base (the first ring, 3.6 cm) is thicker than 2 cm: tinted in full; the last
    // axis's tip cap (a twig's 4 mm tip) keeps the texture's own colour.
    let bark = &plant.lods[0].bark;
    assert_eq!(bark.colours[0], [102, 102, 128, 255]);
    assert_eq!(bark.colours.last(), Some(&[255; 4]));
}

#[test]
fn same_preset_and_seed_give_the_same_bytes() {
    let p = preset("conifer");
    let a = to_glb(&build_document(&plant_of(&p, 11), &p, &provenance(&p, 11)));
    let b = to_glb(&build_document(&plant_of(&p, 11), &p, &provenance(&p, 11)));
    assert!(a == b);
    let c = to_glb(&build_document(&plant_of(&p, 12), &p, &provenance(&p, 12)));
    assert!(a != c);
}

#[test]
fn a_failed_write_leaves_nothing_behind_and_keeps_what_was_there() {
    let dir = fresh_dir("atomic");
    let p = small_preset(5);
    let plant = plant_of(&p, 1);
    let doc = build_document(&plant, &p, &provenance(&p, 1));
    // A folder in the way is refused before anything is written, and kept as it was (the
    // rename-failure path itself is tested in src/model/atomic_write.rs).
    let blocked = dir.join("blocked.glb");
    std::fs::create_dir(&blocked).unwrap();
    std::fs::write(blocked.join("keep.txt"), b"precious").unwrap();
    let err = write_document(&doc, &blocked).unwrap_err().to_string();
    assert!(err.contains("is a folder") && err.ends_with("blocked.glb"), "{err}");
    assert_eq!(std::fs::read(blocked.join("keep.txt")).unwrap(), b"precious");
    // A .gltf whose .bin name is taken by a folder: refused before either file is touched.
    let pair = dir.join("pair.gltf");
    write_document(&doc, &pair).unwrap();
    let before = std::fs::read(&pair).unwrap();
    std::fs::remove_file(dir.join("pair.bin")).unwrap();
    std::fs::create_dir(dir.join("pair.bin")).unwrap();
    let err = write_document(&doc, &pair).unwrap_err().to_string();
    assert!(err.contains("is a folder") && err.ends_with("pair.bin"), "{err}");
    assert_eq!(std::fs::read(&pair).unwrap(), before);
    // Into a folder that does not exist: a clear error naming the file.
    let missing = dir.join("no/such/dir/tree.glb");
    let err = write_document(&doc, &missing).unwrap_err().to_string();
    assert!(err.contains("does not exist") && err.contains("tree.glb"), "{err}");
    // A successful export over an existing file replaces it whole.
    let good = dir.join("good.glb");
    std::fs::write(&good, b"old").unwrap();
    let bytes = write_document(&doc, &good).unwrap();
    assert_eq!(std::fs::metadata(&good).unwrap().len(), bytes);
    // No temporary files are left anywhere.
    let leftovers: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains(".tmp-"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
    // A wrong extension is refused before anything is written.
    let err = write_document(&doc, &dir.join("tree.obj")).unwrap_err().to_string();
    assert!(err.contains("NAME.glb or NAME.gltf"), "{err}");
    assert!(!dir.join("tree.obj").exists());
}

#[test]
fn a_coarse_level_that_keeps_leaves_keeps_its_trunk() {
    // Far away every twig and limb is under the cut, yet the kept leaves still need something to
    // hang from: the trunk stays whole, from the ground into the crown.
    let p = preset("oak");
    let skeleton = support::grown(&p, 3).skeleton;
    let far = sylva::model::lod::ViewSpec {
        distance_m: 5_000.0,
        screen_height_px: 1080.0,
        fov_y_rad: 45f32.to_radians(),
    };
    let plant = sylva::model::mesh::plant::build_plant_mesh(&skeleton, &p, sylva::model::seed::Seed(3), Some(far));
    let last = plant.lods.last().unwrap();
    assert!(last.leaves_kept > 0);
    let (lo, hi) = last.bark.bounds().expect("the trunk is drawn");
    let stats = skeleton.stats();
    assert!(lo[1] < 0.05, "the trunk stands on the ground: {lo:?}");
    assert!(
        hi[1] > 0.5 * stats.height_m,
        "and reaches into the crown: {hi:?} of {}",
        stats.height_m
    );
    // Without leaves, nothing holds the trunk in: a plant too small to show is still nothing.
    let (_, nothing) = support::nothing_to_draw();
    assert!(nothing.triangles_per_lod().iter().all(|&t| t == 0));
}
