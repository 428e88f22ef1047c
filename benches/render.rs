//! Frame time of the preview renderer at 1280×720 on whatever adapter wgpu finds (lavapipe on a
//! machine without a GPU), for the largest preset (most triangles at full detail, leaf cards
//! counted as two): full detail against stochastic pruning at the framing distance and at four
//! times it. A frame is the uniform upload, the shadow pass and the main pass, waited for; no
//! readback. `cargo bench --bench render`.

use criterion::{Criterion, criterion_group, criterion_main};
use sylva::model::growth::grow;
use sylva::model::mesh::plant::{PlantMesh, build_plant_mesh};
use sylva::model::preset::Preset;
use sylva::model::seed::Seed;
use sylva::render::offscreen::{OFFSCREEN_FORMAT, Offscreen};
use sylva::render::{OrbitCamera, PlantDrawData, RenderSettings, RenderTarget};

const WIDTH: u32 = 1280;
const HEIGHT: u32 = 720;

fn largest_preset() -> (Preset, PlantMesh) {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("presets");
    let mut paths: Vec<_> = std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().path()).collect();
    paths.sort();
    paths
        .iter()
        .map(|path| {
            let preset = Preset::load(path).unwrap();
            let seed = Seed(preset.seed);
            let plant = build_plant_mesh(&grow(&preset, seed).unwrap().skeleton, &preset, seed, None);
            (preset, plant)
        })
        .max_by_key(|(_, plant)| plant.triangles_per_lod()[0])
        .unwrap()
}

/// One frame: uniforms, shadow pass, main pass, waited for.
fn one_frame(
    gpu: &Offscreen,
    draw: &PlantDrawData,
    camera: &OrbitCamera,
    target: &RenderTarget,
    settings: &RenderSettings,
) {
    let frame = gpu
        .renderer
        .prepare(&gpu.gpu.queue, draw, camera, target.aspect(), target.height, settings)
        .unwrap();
    let mut encoder = gpu.gpu.device.create_command_encoder(&Default::default());
    gpu.renderer.encode(&mut encoder, draw, &frame, target);
    gpu.gpu.queue.submit([encoder.finish()]);
    gpu.gpu.wait_idle().unwrap();
}

fn frames(c: &mut Criterion) {
    let gpu = Offscreen::new().unwrap_or_else(|e| panic!("{e}"));
    let (preset, plant) = largest_preset();
    let draw = gpu.upload(&plant, &preset);
    let target = RenderTarget::new(&gpu.gpu.device, WIDTH, HEIGHT, OFFSCREEN_FORMAT).unwrap();
    let framed = OrbitCamera::framing_box(
        draw.lo_m,
        draw.hi_m,
        200f32.to_radians(),
        8f32.to_radians(),
        40f32.to_radians(),
        target.aspect(),
    );
    eprintln!(
        "fixture: {} ({} leaves, {} full-detail triangles) on {}",
        preset.name,
        draw.leaf_count,
        plant.triangles_per_lod()[0],
        gpu.gpu.adapter_info.name
    );
    let mut group = c.benchmark_group("frame_1280x720");
    group.sample_size(20);
    for (name, distance_factor, pruned) in [
        ("full_detail", 1.0, false),
        ("pruned", 1.0, true),
        ("full_detail_far", 4.0, false),
        ("pruned_far", 4.0, true),
    ] {
        let camera = OrbitCamera {
            distance_m: framed.distance_m * distance_factor,
            ..framed
        };
        let settings = RenderSettings {
            lod_distance_m: pruned.then_some(camera.distance_m),
            ..RenderSettings::default()
        };
        let frame = gpu
            .renderer
            .prepare(&gpu.gpu.queue, &draw, &camera, target.aspect(), HEIGHT, &settings)
            .unwrap();
        eprintln!(
            "{name}: λ {:.3}, {} of {} leaves, bark level {}",
            frame.lod.kept_fraction, frame.leaves_drawn, draw.leaf_count, frame.lod.bark_level
        );
        group.bench_function(name, |b| b.iter(|| one_frame(&gpu, &draw, &camera, &target, &settings)));
    }
    // The floor under every frame: sky and ground alone (an empty plant, the same view).
    let empty = PlantMesh {
        lods: Vec::new(),
        leaves: Vec::new(),
        crown_centre_m: plant.crown_centre_m,
        extent_m: plant.extent_m,
        trunk_base_m: plant.trunk_base_m,
        impostor: None,
    };
    let mut empty_draw = gpu.upload(&empty, &preset);
    (
        empty_draw.lo_m,
        empty_draw.hi_m,
        empty_draw.centre_m,
        empty_draw.radius_m,
    ) = (draw.lo_m, draw.hi_m, draw.centre_m, draw.radius_m);
    let settings = RenderSettings::default();
    group.bench_function("sky_and_ground_only", |b| {
        b.iter(|| one_frame(&gpu, &empty_draw, &framed, &target, &settings))
    });
    group.finish();
}

criterion_group!(benches, frames);
criterion_main!(benches);
