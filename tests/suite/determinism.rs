//! Same preset + seed ⇒ identical skeleton, for any thread count; different seeds differ.

use crate::support;

use sylva::model::growth::grow;
use sylva::model::seed::Seed;

fn hash_with_threads(p: &sylva::model::preset::Preset, seed: u64, threads: usize) -> u64 {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
    pool.install(|| grow(p, Seed(seed)).unwrap().skeleton.hash())
}

#[test]
fn same_seed_same_hash_for_one_and_two_threads() {
    for (path, p) in support::all_presets() {
        let one = hash_with_threads(&p, 42, 1);
        let two = hash_with_threads(&p, 42, 2);
        let again = hash_with_threads(&p, 42, 2);
        assert_eq!(one, two, "{}", path.display());
        assert_eq!(two, again, "{}", path.display());
    }
}

#[test]
fn different_seeds_differ() {
    for (path, p) in support::all_presets() {
        assert_ne!(
            hash_with_threads(&p, 1, 2),
            hash_with_threads(&p, 2, 2),
            "{}",
            path.display()
        );
    }
}

#[test]
fn pinned_hashes() {
    // Pins today's output; an intended change to growth updates these values in the same commit.
    // One preset per code path: Borchert–Honda in shadow, space colonisation, priority model.
    let got: Vec<String> = [("oak", 3), ("topiary", 4), ("birch", 9)]
        .iter()
        .map(|&(stem, seed)| {
            format!(
                "{:016x}",
                grow(&support::preset(stem), Seed(seed)).unwrap().skeleton.hash()
            )
        })
        .collect();
    assert_eq!(got, PINNED);
}

const PINNED: [&str; 3] = ["afad4fc6af3fb765", "63e799ca5a9d15d1", "11d65c3cfb42303e"];

/// FNV-1a over bytes.
fn fnv(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, &b| {
        (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

#[test]
fn pinned_export_bytes() {
    // Pins the whole GLB (mesh, leaf order, LOD chain, JSON) for two presets, on one and two
    // threads; an intended change to meshing or export (or the crate version, which the file
    // names) updates these values in the same commit. Also pinned without twig area
    // compensation (`lod.twig_area_compensation`), whose bytes are the ones from before it
    // existed; it changes the coarser levels only, so full detail is the same bytes either way.
    use sylva::model::export::{Provenance, build_document, to_glb};
    use sylva::model::mesh::plant::build_plant_mesh;
    let got: Vec<[String; 2]> = [("birch", 9), ("weeping", 2)]
        .iter()
        .map(|&(stem, seed)| {
            let p = support::preset(stem);
            let skeleton = grow(&p, Seed(seed)).unwrap().skeleton;
            let glb = |p: &sylva::model::preset::Preset, threads: usize| {
                let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
                pool.install(|| {
                    let skeleton = grow(p, Seed(seed)).unwrap().skeleton;
                    let plant = build_plant_mesh(&skeleton, p, Seed(seed), None);
                    let provenance = Provenance {
                        preset_name: p.name.clone(),
                        preset_file: format!("tests/fixtures/presets/{stem}.ron"),
                        seed,
                    };
                    fnv(&to_glb(&build_document(&plant, p, &provenance)))
                })
            };
            let mut plain = p.clone();
            plain.lod.twig_area_compensation = false;
            let (on, off) = (
                build_plant_mesh(&skeleton, &p, Seed(seed), None),
                build_plant_mesh(&skeleton, &plain, Seed(seed), None),
            );
            assert_eq!(on.lods[0], off.lods[0], "{stem}: compensation changed full detail");
            assert!(on.lods[0].level.full_detail);
            assert_eq!(glb(&p, 1), glb(&p, 2), "{stem}: thread count changed the bytes");
            [format!("{:016x}", glb(&p, 2)), format!("{:016x}", glb(&plain, 2))]
        })
        .collect();
    assert_eq!(got, PINNED_GLB);
}

/// Per preset: the default, then without twig area compensation. Both changed when coarse levels
/// that keep leaves began to keep the whole trunk, and the defaults again when compensation came
/// (it thickens the coarser levels' tubes); the full-detail levels never changed. All changed
/// again when every bark and leaf vertex gained the `_WIND_*` attributes (docs/wind.md; the
/// other attributes' bytes are as before).
const PINNED_GLB: [[&str; 2]; 2] = [
    ["c73fd81ef80797cb", "95fec4df0d68fe8b"],
    ["be692f37211f6838", "5bf309f6c262dd75"],
];

#[test]
fn without_wind_data_an_export_is_the_bytes_it_was_before_wind() {
    // `--wind-data off`: the files the pins above held before the `_WIND_*` attributes.
    use sylva::model::export::{Provenance, build_document, to_glb};
    use sylva::model::mesh::plant::build_plant_mesh;
    let got: Vec<String> = [("birch", 9), ("weeping", 2)]
        .iter()
        .map(|&(stem, seed)| {
            let p = support::preset(stem);
            let skeleton = grow(&p, Seed(seed)).unwrap().skeleton;
            let plant = build_plant_mesh(&skeleton, &p, Seed(seed), None).without_wind();
            let provenance = Provenance {
                preset_name: p.name.clone(),
                preset_file: format!("tests/fixtures/presets/{stem}.ron"),
                seed,
            };
            format!("{:016x}", fnv(&to_glb(&build_document(&plant, &p, &provenance))))
        })
        .collect();
    assert_eq!(got, ["c151a07504b183c0", "933d54002037ac25"]);
}
