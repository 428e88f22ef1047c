//! The shader's wind is the Rust formula: `shaders/wind.wgsl` (with the constants the plant
//! module gets) run in a compute pass on real vertices of a meshed plant, read back and compared
//! with `model::wind::bend::displace`.

use super::wind_source;
use crate::model::wind::{WindSettings, WindVertex, displace};
use crate::render::GpuContext;
use glam::Vec3;
use wgpu::util::DeviceExt;

/// One vertex and one wind: eight vec4s, as the compute shader's `Case`.
type Case = [[f32; 4]; 8];

const HARNESS: &str = r#"
struct Case {
    p: vec4<f32>, n: vec4<f32>, a1: vec4<f32>, a2: vec4<f32>,
    br: vec4<f32>, pa: vec4<f32>, wind: vec4<f32>, dir: vec4<f32>,
}
@group(0) @binding(0) var<storage, read> cases: array<Case>;
@group(0) @binding(1) var<storage, read_write> moved: array<vec4<f32>>;

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    let i = id.x;
    if (i >= arrayLength(&cases)) {
        return;
    }
    let c = cases[i];
    var w: WindIn;
    w.anchor_1 = c.a1;
    w.anchor_2 = c.a2;
    w.branch = c.br;
    w.params = c.pa;
    moved[i] = vec4<f32>(wind_displace(c.p.xyz, c.n.xyz, w, c.wind, c.dir.xyz), 0.0);
}
"#;

/// Runs the shader's `wind_displace` on `cases`.
fn gpu_displace(gpu: &GpuContext, cases: &[Case]) -> Vec<[f32; 4]> {
    let device = &gpu.device;
    let source = format!("{}\n{HARNESS}", wind_source());
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("wind test"),
        source: wgpu::ShaderSource::Wgsl(source.into()),
    });
    let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label: Some("wind test"),
        layout: None,
        module: &module,
        entry_point: Some("main"),
        compilation_options: Default::default(),
        cache: None,
    });
    let input = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("cases"),
        contents: bytemuck::cast_slice(cases),
        usage: wgpu::BufferUsages::STORAGE,
    });
    let size = (cases.len() * 16) as u64;
    let output = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("moved"),
        size,
        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
        mapped_at_creation: false,
    });
    let readback = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("readback"),
        size,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let group = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: None,
        layout: &pipeline.get_bind_group_layout(0),
        entries: &[
            wgpu::BindGroupEntry {
                binding: 0,
                resource: input.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 1,
                resource: output.as_entire_binding(),
            },
        ],
    });
    let mut encoder = device.create_command_encoder(&Default::default());
    {
        let mut pass = encoder.begin_compute_pass(&Default::default());
        pass.set_pipeline(&pipeline);
        pass.set_bind_group(0, &group, &[]);
        pass.dispatch_workgroups(cases.len().div_ceil(64) as u32, 1, 1);
    }
    encoder.copy_buffer_to_buffer(&output, 0, &readback, 0, size);
    gpu.queue.submit([encoder.finish()]);
    readback.slice(..).map_async(wgpu::MapMode::Read, |r| r.unwrap());
    gpu.wait_idle().unwrap();
    let view = readback.slice(..).get_mapped_range().unwrap();
    bytemuck::cast_slice(&view).to_vec()
}

#[test]
fn the_shader_moves_vertices_as_the_rust_formula_does() {
    let Ok(gpu) = GpuContext::headless() else {
        panic!("no GPU adapter (lavapipe is expected in tests)");
    };
    // A small plant's bark and leaves: every level of the hierarchy, flutter included.
    let preset = crate::model::preset::Preset::load(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/fixtures/presets/birch.ron"
    )))
    .unwrap();
    let seed = crate::model::seed::Seed(9);
    let grown = crate::model::growth::grow(&preset, seed).unwrap();
    let plant = crate::model::mesh::plant::build_plant_mesh(&grown.skeleton, &preset, seed, None);
    let lod = &plant.lods[0];
    let winds = [
        WindSettings {
            strength: 1.0,
            time_s: 0.37,
            ..Default::default()
        },
        WindSettings {
            strength: 0.4,
            direction_rad: 2.1,
            gust_frequency_hz: 0.7,
            time_s: 12.9,
        },
        // Beyond the strongest: clamped the same way on both sides.
        WindSettings {
            strength: 3.0,
            direction_rad: -0.6,
            gust_frequency_hz: 0.05,
            time_s: 3.3,
        },
    ];
    let mut cases: Vec<Case> = Vec::new();
    let mut expected: Vec<Vec3> = Vec::new();
    let mut levels = [0usize; 3];
    for mesh in [&lod.bark, &lod.leaves] {
        assert_eq!(mesh.wind.len(), mesh.vertex_count());
        for i in (0..mesh.vertex_count()).step_by(7) {
            let w = mesh.wind.get(i).unwrap();
            levels[(w.params[0] as usize).min(2)] += 1;
            for wind in &winds {
                let [u, d] = wind.uniform();
                let (p, n) = (Vec3::from(mesh.positions[i]), Vec3::from(mesh.normals[i]));
                let WindVertex {
                    anchor_1,
                    anchor_2,
                    branch,
                    params,
                } = w;
                cases.push([
                    p.extend(1.0).into(),
                    n.extend(0.0).into(),
                    anchor_1,
                    anchor_2,
                    branch,
                    params,
                    u,
                    d,
                ]);
                expected.push(displace(p, n, &w, wind));
            }
        }
    }
    assert!(levels.iter().all(|&n| n > 0), "every level sampled: {levels:?}");
    let got = gpu_displace(&gpu, &cases);
    let mut moved = 0;
    for (k, (g, e)) in got.iter().zip(&expected).enumerate() {
        let g = Vec3::new(g[0], g[1], g[2]);
        let p = Vec3::new(cases[k][0][0], cases[k][0][1], cases[k][0][2]);
        // f32 on both sides; the GPU's sin and sqrt may differ in the last bits.
        let tolerance = 2e-4 * (1.0 + p.length());
        assert!(g.distance(*e) <= tolerance, "case {k}: shader {g}, Rust {e}, rest {p}");
        moved += (e.distance(p) > 1e-3) as usize;
    }
    assert!(
        moved > cases.len() / 2,
        "the wind moved only {moved} of {}",
        cases.len()
    );
}
