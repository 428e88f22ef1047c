//! Same preset + seed ⇒ identical skeleton, for any thread count; different seeds differ.

mod support;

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

const PINNED: [&str; 3] = ["c552d2a20fd8b0f8", "63e799ca5a9d15d1", "d963d85966f19254"];
