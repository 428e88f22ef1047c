//! Wind: the exported `_WIND_*` attributes (validator-clean, through the LOD chain, loading
//! unchanged in three.js), and the physical sense of the one displacement formula the preview's
//! shader runs (`model::wind::bend`; the shader is compared with it in
//! `render::shaders::wind_tests`): the trunk base never moves, displacement grows with height
//! and strength, thin branches bend more, every bend stays within its documented fraction of its
//! branch's length, and children move with their parents.

use crate::support;

use glam::Vec3;
use serde_json::Value;
use support::{assert_clean, fresh_dir, grown, plant_of, preset, provenance, threejs_load, validate};
use sylva::model::export::{VertexEncoding, WindData, build_encoded_document, to_glb};
use sylva::model::mesh::CpuMesh;
use sylva::model::mesh::plant::{MeshWind, PlantMesh, build_plant_mesh, build_plant_mesh_with};
use sylva::model::seed::Seed;
use sylva::model::wind::bend::{
    LEAF_FLUTTER_RAD, MAX_BRANCH_DISPLACEMENT_FRACTION, MAX_TRUNK_DISPLACEMENT_FRACTION, bend_about_anchor, flutter,
    main_bend,
};
use sylva::model::wind::{WindSettings, WindStreams, WindVertex, displace};

/// The JSON chunk of a GLB.
fn json_of(glb: &[u8]) -> Value {
    let len = u32::from_le_bytes(glb[12..16].try_into().unwrap()) as usize;
    serde_json::from_slice(&glb[20..20 + len]).unwrap()
}

fn wind(strength: f32, time_s: f32) -> WindSettings {
    WindSettings {
        strength,
        time_s,
        direction_rad: 0.4,
        gust_frequency_hz: 0.3,
    }
}

/// Times that sample every oscillation (branch, leaf, gust) over a few seconds.
fn times() -> impl Iterator<Item = f32> {
    (0..40).map(|k| k as f32 * 0.137)
}

/// Every vertex of a mesh with its wind data.
fn vertices(mesh: &CpuMesh) -> impl Iterator<Item = (Vec3, Vec3, WindVertex)> + '_ {
    (0..mesh.vertex_count()).map(|i| {
        (
            Vec3::from(mesh.positions[i]),
            Vec3::from(mesh.normals[i]),
            mesh.wind.get(i).unwrap(),
        )
    })
}

#[test]
fn exports_carry_wind_attributes_validator_clean_and_loading_unchanged_in_three_js() {
    let dir = fresh_dir("wind_export");
    let p = preset("oak");
    let plant = plant_of(&p, p.seed);
    let prov = provenance(&p, p.seed);
    let mut files = Vec::new();
    for (name, data, encoding) in [
        ("attributes.glb", WindData::Attributes, VertexEncoding::Float),
        ("quantized.glb", WindData::Attributes, VertexEncoding::Quantized),
        ("colour.glb", WindData::Colour, VertexEncoding::Float),
        ("off.glb", WindData::Off, VertexEncoding::Float),
    ] {
        let meshed = data.apply(plant.clone());
        let glb = to_glb(&build_encoded_document(&meshed, &p, &prov, encoding));
        let json = json_of(&glb);
        for mesh in json["meshes"].as_array().unwrap() {
            for primitive in mesh["primitives"].as_array().unwrap() {
                let attributes = &primitive["attributes"];
                let count = json["accessors"][attributes["POSITION"].as_u64().unwrap() as usize]["count"].clone();
                for attribute in WindStreams::ATTRIBUTES {
                    match data {
                        WindData::Off => assert!(attributes.get(attribute).is_none(), "{name}: {attribute}"),
                        _ => {
                            let a = &json["accessors"][attributes[attribute].as_u64().unwrap() as usize];
                            assert_eq!(
                                (&a["type"], &a["componentType"]),
                                (&"VEC4".into(), &5126.into()),
                                "{name}"
                            );
                            assert_eq!(a["count"], count, "{name}: {attribute}");
                        }
                    }
                }
                if data == WindData::Colour {
                    let c = &json["accessors"][attributes["COLOR_0"].as_u64().unwrap() as usize];
                    assert_eq!((&c["componentType"], &c["normalized"]), (&5121.into(), &true.into()));
                }
            }
        }
        let file = dir.join(name);
        std::fs::write(&file, &glb).unwrap();
        files.push(file);
    }
    for report in validate(&files) {
        assert_clean(&report);
    }
    // three.js loads every variant and draws the same triangles per level as without wind data.
    let per_level: Vec<u64> = plant.triangles_per_lod().iter().map(|&t| t as u64).collect();
    for r in threejs_load(&files) {
        assert!(r.get("error").is_none(), "{r}");
        assert_eq!(r["warnings"], serde_json::json!([]), "{r}");
        let got: Vec<u64> = r["nodes"]
            .as_array()
            .unwrap()
            .iter()
            .map(|n| n["triangles"].as_u64().unwrap())
            .collect();
        assert_eq!(got, per_level, "{r}");
    }
}

#[test]
fn wind_data_survives_the_lod_chain() {
    let p = preset("oak");
    let plant = plant_of(&p, p.seed);
    assert!(plant.lods.len() > 1);
    let finest = &plant.lods[0];
    for l in &plant.lods {
        for mesh in [&l.bark, &l.leaves] {
            assert_eq!(mesh.wind.len(), mesh.vertex_count(), "LOD{}", l.level.index);
        }
        // A level's leaves are a prefix of the finest's, with the same wind data; only the
        // flutter reach follows the level's larger cards.
        for i in 0..l.leaves.vertex_count() {
            let (a, b) = (l.leaves.wind.get(i).unwrap(), finest.leaves.wind.get(i).unwrap());
            assert_eq!((a.anchor_1, a.anchor_2, a.branch), (b.anchor_1, b.anchor_2, b.branch));
            assert_eq!(
                (a.params[0], a.params[2], a.params[3]),
                (b.params[0], b.params[2], b.params[3])
            );
            let ratio = if b.params[1] > 0.0 {
                a.params[1] / b.params[1]
            } else {
                l.leaf_side_scale
            };
            assert!((ratio - l.leaf_side_scale).abs() < 1e-3, "LOD{} {ratio}", l.level.index);
        }
        // Pruned bark keeps the finest level's branch data: every anchor it names is one the
        // finest level has.
        let anchors: std::collections::BTreeSet<[u32; 4]> =
            finest.bark.wind.anchor_1.iter().map(|a| a.map(f32::to_bits)).collect();
        assert!(
            l.bark
                .wind
                .anchor_1
                .iter()
                .all(|a| anchors.contains(&a.map(f32::to_bits)))
        );
    }
    // Every level below the trunk is there.
    let levels: std::collections::BTreeSet<u32> = finest.bark.wind.params.iter().map(|p| p[0] as u32).collect();
    assert!(
        levels.contains(&0) && levels.contains(&1) && levels.contains(&2),
        "{levels:?}"
    );
    let still = plant.clone().without_wind();
    assert!(
        still
            .lods
            .iter()
            .all(|l| l.bark.wind.is_empty() && l.leaves.wind.is_empty())
    );
    // Meshed without wind data (an export that writes none), every level is the same but for it.
    let omitted = build_plant_mesh_with(&grown(&p, p.seed).skeleton, &p, Seed(p.seed), None, MeshWind::Omitted);
    assert!(omitted.lods == still.lods, "meshing without wind data changed a level");
}

#[cfg(feature = "render")]
#[test]
fn the_impostor_level_carries_no_wind() {
    use sylva::model::mesh::plant::add_impostor;
    use sylva::render::impostor::ImpostorBaker;
    let mut p = preset("oak");
    p.lod.impostor = sylva::model::preset::ImpostorKind::Billboards;
    p.lod.impostor_atlas_px = 256;
    let mut plant = plant_of(&p, p.seed);
    add_impostor(&mut plant, &p, None, &ImpostorBaker::new().unwrap()).unwrap();
    let impostor = plant.impostor.as_ref().unwrap();
    assert!(impostor.mesh.wind.is_empty());
    let json = json_of(&to_glb(&build_encoded_document(
        &plant,
        &p,
        &provenance(&p, p.seed),
        VertexEncoding::Float,
    )));
    let last = json["meshes"].as_array().unwrap().last().unwrap();
    assert!(
        last["primitives"][0]["attributes"].get("_WIND_PARAMS").is_none(),
        "{last}"
    );
}

/// The oak's finest level: bark and leaves.
fn oak() -> PlantMesh {
    let p = preset("oak");
    plant_of(&p, p.seed)
}

#[test]
fn the_trunk_base_never_moves() {
    let plant = oak();
    let lod = &plant.lods[0];
    let mut checked = 0;
    for (p, n, v) in vertices(&lod.bark).chain(vertices(&lod.leaves)) {
        if p.y <= 0.0 && v.params[0] == 0.0 {
            for t in times() {
                for s in [0.3, 1.0, 5.0] {
                    assert_eq!(displace(p, n, &v, &wind(s, t)), p);
                }
            }
            checked += 1;
        }
    }
    assert!(checked >= 3, "the trunk's base ring: {checked} vertices");
}

/// Mean displacement (m) over time of `items` at `strength`.
fn mean_displacement(items: &[(Vec3, Vec3, WindVertex)], strength: f32) -> f64 {
    let mut sum = 0.0;
    let mut n = 0;
    for (p, normal, v) in items {
        for t in times() {
            sum += displace(*p, *normal, v, &wind(strength, t)).distance(*p) as f64;
            n += 1;
        }
    }
    sum / n.max(1) as f64
}

#[test]
fn displacement_grows_with_height_and_with_strength() {
    let plant = oak();
    let lod = &plant.lods[0];
    let all: Vec<_> = vertices(&lod.bark).chain(vertices(&lod.leaves)).step_by(17).collect();
    let height_m = all.iter().map(|(p, ..)| p.y).fold(0.0f32, f32::max);
    let band_means = |items: &[(Vec3, Vec3, WindVertex)]| -> Vec<f64> {
        (0..5)
            .map(|b| {
                let (lo, hi) = (b as f32 * height_m / 5.0, (b + 1) as f32 * height_m / 5.0);
                let band: Vec<_> = items.iter().filter(|(p, ..)| p.y >= lo && p.y < hi).copied().collect();
                mean_displacement(&band, 1.0)
            })
            .collect()
    };
    // The trunk: each of five height bands moves more on average than the one below.
    let trunk: Vec<_> = all.iter().filter(|(.., v)| v.params[0] == 0.0).copied().collect();
    let bands = band_means(&trunk);
    assert!(
        bands[0] >= 0.0 && bands.windows(2).all(|w| w[0] < w[1]),
        "trunk by height: {bands:?}"
    );
    // The whole plant: the higher a vertex, the more it moves (rank correlation), though a long
    // low limb may swing more than a short shoot above it.
    let moved: Vec<f64> = all
        .iter()
        .map(|v| mean_displacement(std::slice::from_ref(v), 1.0))
        .collect();
    let rank = |x: Vec<f64>| {
        let mut order: Vec<usize> = (0..x.len()).collect();
        order.sort_by(|&a, &b| x[a].total_cmp(&x[b]));
        let mut r = vec![0.0; x.len()];
        for (k, &i) in order.iter().enumerate() {
            r[i] = k as f64;
        }
        r
    };
    let (rh, rd) = (rank(all.iter().map(|(p, ..)| p.y as f64).collect()), rank(moved));
    let n = rh.len() as f64;
    let mean = (n - 1.0) / 2.0;
    let cov: f64 = rh.iter().zip(&rd).map(|(a, b)| (a - mean) * (b - mean)).sum();
    let var: f64 = rh.iter().map(|a| (a - mean) * (a - mean)).sum();
    let spearman = cov / var;
    let bands = band_means(&all);
    assert!(
        spearman > 0.4 && bands[4] > 2.0 * bands[1],
        "ρ {spearman}, bands {bands:?}"
    );
    let by_strength: Vec<f64> = [0.0, 0.25, 0.5, 1.0]
        .iter()
        .map(|&s| mean_displacement(&all, s))
        .collect();
    assert_eq!(by_strength[0], 0.0);
    assert!(
        by_strength.windows(2).all(|w| w[0] < w[1]),
        "by strength: {by_strength:?}"
    );
    // Beyond the strongest wind nothing moves further.
    assert_eq!(mean_displacement(&all, 4.0), by_strength[3]);
}

#[test]
fn thin_branches_bend_more_than_thick_ones() {
    use sylva::model::skeleton::{Internode, NO_NODE, Skeleton};
    // A trunk with two level-1 branches of the same length, one three times thicker.
    let mut nodes: Vec<Internode> = Vec::new();
    let mut push = |parent: u32, dir: Vec3, radius: f32, lateral: bool| {
        let mut n = Internode::seedling(1.0, radius);
        n.parent = parent;
        n.direction = dir;
        n.frame_ref = if dir.y.abs() > 0.9 { Vec3::X } else { Vec3::Y };
        let id = nodes.len() as u32;
        if parent != NO_NODE {
            let p = &mut nodes[parent as usize];
            n.base_plant_m = p.tip_plant_m();
            if lateral {
                p.lateral_child = id
            } else {
                p.main_child = id
            }
        }
        nodes.push(n);
    };
    push(NO_NODE, Vec3::Y, 0.2, false); // 0
    push(0, Vec3::Y, 0.18, false); // 1
    push(1, Vec3::Y, 0.16, false); // 2
    push(0, Vec3::X, 0.02, true); // 3 thin, 2 m
    push(3, Vec3::X, 0.018, false); // 4
    push(1, -Vec3::X, 0.06, true); // 5 thick, 2 m
    push(5, -Vec3::X, 0.055, false); // 6
    let skeleton = Skeleton {
        internodes: nodes,
        ..Default::default()
    };
    let mut p = preset("oak");
    p.leaves.enabled = false;
    let plant = build_plant_mesh(&skeleton, &p, Seed(1), None);
    let bark = &plant.lods[0].bark;
    // Largest displacement over time of each branch's vertices, relative to the branch length.
    let bend = |side: f32| {
        vertices(bark)
            .filter(|(q, _, v)| v.params[0] == 1.0 && q.x * side > 1.5)
            .flat_map(|(q, n, v)| times().map(move |t| displace(q, n, &v, &wind(1.0, t)).distance(q)))
            .fold(0.0f32, f32::max)
    };
    let (thin, thick) = (bend(1.0), bend(-1.0));
    assert!(thick > 0.0 && thin > 1.5 * thick, "thin {thin} m, thick {thick} m");
}

#[test]
fn every_bend_stays_within_its_fraction_of_the_branch_length() {
    let plant = oak();
    let lod = &plant.lods[0];
    let anchor = |a: [f32; 4]| Vec3::new(a[0], a[1], a[2]);
    let mut worst = [0.0f32; 4];
    for (p, n, v) in vertices(&lod.bark).chain(vertices(&lod.leaves)).step_by(2) {
        for t in times() {
            for s in [1.0, 3.0] {
                let w = wind(s, t);
                // Each stage as displace runs them, each against its own bound.
                let p0 = flutter(p, n, v.params[1], v.params[2], &w);
                let (a1, a2) = (anchor(v.anchor_1), anchor(v.anchor_2));
                let p1 = bend_about_anchor(p0, p0, a2, v.anchor_2[3], v.branch[2], v.branch[3], &w);
                let reach = if v.anchor_2[3] > 0.0 { a2 } else { p1 };
                let p2 = bend_about_anchor(p1, reach, a1, v.anchor_1[3], v.branch[0], v.branch[1], &w);
                let p3 = main_bend(p2, if v.anchor_1[3] > 0.0 { a1.y } else { p2.y }, v.params[3], &w);
                assert_eq!(p3, displace(p, n, &v, &w));
                let stages = [
                    (p0.distance(p), LEAF_FLUTTER_RAD * v.params[1]),
                    (p1.distance(p0), MAX_BRANCH_DISPLACEMENT_FRACTION * v.anchor_2[3]),
                    (p2.distance(p1), MAX_BRANCH_DISPLACEMENT_FRACTION * v.anchor_1[3]),
                    (p3.distance(p2), MAX_TRUNK_DISPLACEMENT_FRACTION * v.params[3]),
                ];
                for (k, (moved, bound)) in stages.into_iter().enumerate() {
                    assert!(moved <= bound * 1.001 + 1e-6, "stage {k}: {moved} m > {bound} m at {p}");
                    if bound > 0.0 {
                        worst[k] = worst[k].max(moved / bound);
                    }
                }
            }
        }
    }
    // The bounds are reached, not loose: the strongest wind uses most of each.
    assert!(worst.iter().all(|&w| w > 0.5), "share of each bound used: {worst:?}");
}

#[test]
fn children_move_with_their_parents_without_stretching() {
    let plant = oak();
    let bark = &plant.lods[0].bark;
    for t in times().step_by(4) {
        let w = wind(1.0, t);
        // A fork: the point where a level-2 branch starts moves with its parent.
        for (_, n, v) in vertices(bark).filter(|(.., v)| v.anchor_2[3] > 0.0).step_by(50) {
            let at = Vec3::new(v.anchor_2[0], v.anchor_2[1], v.anchor_2[2]);
            let parent = WindVertex {
                anchor_2: [0.0; 4],
                ..v
            };
            assert!(displace(at, n, &v, &w).distance(displace(at, n, &parent, &w)) < 1e-5);
        }
        // No tearing and little stretching at the strongest wind (docs/wind.md): half the bark
        // edges keep their length within 2 %, 99 % within 8 %, every one within 20 %.
        let moved: Vec<Vec3> = vertices(bark).map(|(p, n, v)| displace(p, n, &v, &w)).collect();
        let mut stretch: Vec<f32> = bark
            .indices
            .chunks_exact(3)
            .flat_map(|tri| [(tri[0], tri[1]), (tri[1], tri[2]), (tri[2], tri[0])])
            .map(|(a, b)| {
                let (a, b) = (a as usize, b as usize);
                let rest = Vec3::from(bark.positions[a]).distance(Vec3::from(bark.positions[b]));
                (moved[a].distance(moved[b]) - rest).abs() / rest.max(1e-4)
            })
            .collect();
        stretch.sort_by(f32::total_cmp);
        let q = |f: f64| stretch[((stretch.len() - 1) as f64 * f) as usize];
        let (median, p99, max) = (q(0.5), q(0.99), q(1.0));
        assert!(
            median < 0.02 && p99 < 0.08 && max < 0.2,
            "edge stretch at {t} s: {median} {p99} {max}"
        );
    }
}

#[test]
fn wind_data_is_the_same_bytes_for_any_thread_count() {
    let p = preset("birch");
    let g = grown(&p, 9);
    let mesh = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| build_plant_mesh(&g.skeleton, &p, Seed(9), None))
    };
    let (one, two) = (mesh(1), mesh(2));
    for (a, b) in one.lods.iter().zip(&two.lods) {
        assert_eq!(a.bark.wind, b.bark.wind);
        assert_eq!(a.leaves.wind, b.leaves.wind);
    }
}

/// `sylva` with `args`.
#[cfg(feature = "render")]
fn sylva(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_sylva"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap()
}

#[cfg(feature = "render")]
#[test]
fn render_frames_are_deterministic_and_still_without_wind() {
    let dir = fresh_dir("wind_frames");
    let preset = "tests/fixtures/presets/birch.ron";
    let common = [
        "render", "--preset", preset, "--width", "96", "--height", "64", "--seed", "9",
    ];
    let run = |extra: &[&str]| {
        let o = sylva(&[&common[..], extra].concat());
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    };
    let (a, b) = (dir.join("a"), dir.join("b"));
    for d in [&a, &b] {
        run(&[
            "--wind",
            "1",
            "--frames",
            "3",
            "--fps",
            "8",
            "--out",
            d.to_str().unwrap(),
        ]);
    }
    let frame = |d: &std::path::Path, k: usize| std::fs::read(d.join(format!("frame_{k:04}.png"))).unwrap();
    for k in 0..3 {
        assert!(frame(&a, k) == frame(&b, k), "frame {k} differs between two runs");
    }
    assert!(frame(&a, 1) != frame(&a, 2), "the wind moved nothing");
    // No wind, or --wind 0: the still render, pixel for pixel.
    let still = dir.join("still.png");
    run(&["--out", still.to_str().unwrap()]);
    let calm = dir.join("calm");
    run(&["--wind", "0", "--frames", "1", "--out", calm.to_str().unwrap()]);
    let pixels = |f: &std::path::Path| image::open(f).unwrap().to_rgb8().into_raw();
    assert!(pixels(&still) == pixels(&calm.join("frame_0000.png")));
    // `--out tree.gif`: the same frames as one looping GIF, the same bytes every time.
    let gif = |name: &str| {
        let out = dir.join(name);
        run(&[
            "--wind",
            "1",
            "--frames",
            "3",
            "--fps",
            "8",
            "--out",
            out.to_str().unwrap(),
        ]);
        std::fs::read(out).unwrap()
    };
    let (g1, g2) = (gif("a.gif"), gif("b.gif"));
    assert!(g1 == g2, "the same GIF bytes for the same arguments");
    use image::AnimationDecoder;
    let frames = image::codecs::gif::GifDecoder::new(std::io::Cursor::new(&g1))
        .unwrap()
        .into_frames()
        .collect_frames()
        .unwrap();
    assert_eq!(frames.len(), 3);
    assert_eq!(frames[0].buffer().dimensions(), (96, 64));
    // GIF keeps delays in hundredths of a second: 1/8 s is written as the nearest, 0.13 s.
    let (n, d) = frames[0].delay().numer_denom_ms();
    assert!((n as f64 / d as f64 - 130.0).abs() < 1.0, "1/8 s a frame: {n}/{d} ms");
    assert!(frames[1].buffer() != frames[2].buffer(), "the GIF moves");
}

#[cfg(feature = "render")]
#[test]
fn bad_wind_flags_are_refused_in_one_line_naming_the_flag() {
    let dir = fresh_dir("wind_flags");
    let out = dir.join("f");
    let out = out.to_str().unwrap();
    let base = ["render", "--preset", "tests/fixtures/presets/birch.ron", "--out", out];
    for (extra, needle) in [
        (&["--frames", "0"][..], "--frames"),
        (&["--frames", "100000000"][..], "--frames"),
        (&["--wind", "2", "--frames", "2"][..], "--wind"),
        (&["--wind", "-1", "--frames", "2"][..], "--wind"),
        (&["--wind", "1", "--gust-hz", "50", "--frames", "2"][..], "--gust-hz"),
        (&["--frames", "2", "--fps", "0"][..], "--fps"),
    ] {
        let o = sylva(&[&base[..], extra].concat());
        let e = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{extra:?}: {e}");
        assert!(e.contains(needle) && e.trim().lines().count() == 1, "{extra:?}: {e}");
    }
    // A GIF is encoded in memory: one too large for it is refused before anything renders.
    let gif = dir.join("tree.gif");
    let o = sylva(&[
        "render",
        "--preset",
        "tests/fixtures/presets/birch.ron",
        "--wind",
        "1",
        "--frames",
        "3600",
        "--out",
        gif.to_str().unwrap(),
    ]);
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(e.contains("--frames") && e.trim().lines().count() == 1, "{e}");
    assert!(!gif.exists());
    let o = sylva(&[
        "grow",
        "--preset",
        "tests/fixtures/presets/birch.ron",
        "--wind-data",
        "sideways",
    ]);
    assert!(String::from_utf8_lossy(&o.stderr).contains("--wind-data"));
}
