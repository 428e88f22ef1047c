//! Growth speed for both environments at 10k internodes, the time to grow each mature species
//! of the library (`presets/`) to its stated age, and a stand of them grown together in one
//! environment (`scenes/beside_a_building.ron`: four trees and a building; criterion). The larger sizes and peak memory come
//! from `sylva bench` (see README), which runs each size in a fresh process.

use criterion::{Criterion, criterion_group, criterion_main};
use sylva::model::environment::EnvironmentKind;
use sylva::model::growth::{bench_preset, grow};
use sylva::model::preset::Preset;
use sylva::model::scene::{Scene, grow_scene};
use sylva::model::seed::Seed;

fn growth(c: &mut Criterion) {
    let mut group = c.benchmark_group("grow_10k_internodes");
    group.sample_size(10);
    for (name, kind) in [
        ("shadow", EnvironmentKind::ShadowPropagation),
        ("space", EnvironmentKind::SpaceColonisation),
    ] {
        let preset = bench_preset(kind, 10_000);
        group.bench_function(name, |b| b.iter(|| grow(&preset, Seed(1)).unwrap().skeleton.len()));
    }
    group.finish();
}

/// Every species in `presets/`, grown to its stated age with its own seed.
fn mature_species(c: &mut Criterion) {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("presets");
    let mut paths: Vec<_> = std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().path()).collect();
    paths.retain(|p| p.extension().is_some_and(|e| e == "ron"));
    paths.sort();
    let mut group = c.benchmark_group("grow_mature_species");
    group.sample_size(10);
    for path in paths {
        let preset = Preset::load(&path).unwrap();
        let name = path.file_stem().unwrap().to_string_lossy().into_owned();
        group.bench_function(name, |b| {
            b.iter(|| grow(&preset, Seed(preset.seed)).unwrap().skeleton.len())
        });
    }
    group.finish();
}

/// A scene's plants grown together in one shadow grid: the four trees beside a building (the
/// larger shipped stands take 6–20 s a run; `sylva grow --scene` times them, see README).
fn stand(c: &mut Criterion) {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/beside_a_building.ron");
    let scene = Scene::load(&path).unwrap();
    let mut group = c.benchmark_group("grow_stand");
    group.sample_size(10);
    group.bench_function("beside_a_building", |b| {
        b.iter(|| grow_scene(&scene).unwrap().plants.len())
    });
    group.finish();
}

criterion_group!(benches, growth, mature_species, stand);
criterion_main!(benches);
