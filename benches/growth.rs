//! Growth speed for both environments at 10k internodes (criterion). The larger sizes and peak
//! memory come from `sylva bench` (see README), which runs each size in a fresh process.

use criterion::{Criterion, criterion_group, criterion_main};
use sylva::model::environment::EnvironmentKind;
use sylva::model::growth::{bench_preset, grow};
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

criterion_group!(benches, growth);
criterion_main!(benches);
