//! The renderer's nine pipelines: sky, sky in xyY (for tests against the CPU sky), ground,
//! bark, leaves, impostor, and the bark, leaf and impostor shadow casters. Each is described by what differs from
//! the main pass it shares most with.

use super::bindings::BindLayouts;
use super::draw_data::LeafInstance;
use super::shaders;
use super::shadow::SHADOW_FORMAT;
use super::target::DEPTH_FORMAT;

/// Every pipeline, for one colour format and sample count.
pub(crate) struct Pipelines {
    pub(crate) sky: wgpu::RenderPipeline,
    pub(crate) sky_xyy: wgpu::RenderPipeline,
    pub(crate) ground: wgpu::RenderPipeline,
    pub(crate) bark: wgpu::RenderPipeline,
    pub(crate) leaves: wgpu::RenderPipeline,
    pub(crate) bark_shadow: wgpu::RenderPipeline,
    pub(crate) leaf_shadow: wgpu::RenderPipeline,
    pub(crate) impostor: wgpu::RenderPipeline,
    pub(crate) impostor_shadow: wgpu::RenderPipeline,
}

/// The bark's streams: POSITION, NORMAL, TANGENT, TEXCOORD_0, COLOR_0, then the four wind
/// attributes interleaved in one (shaders/wind.wgsl's `WindIn`, locations 9–12; devices may
/// bind only 8 vertex buffers).
pub(super) const BARK_LAYOUTS: [wgpu::VertexBufferLayout<'static>; 6] = [
    wgpu::VertexBufferLayout {
        array_stride: 12,
        step_mode: wgpu::VertexStepMode::Vertex,
        attributes: &wgpu::vertex_attr_array![0 => Float32x3],
    },
    wgpu::VertexBufferLayout {
        array_stride: 12,
        step_mode: wgpu::VertexStepMode::Vertex,
        attributes: &wgpu::vertex_attr_array![1 => Float32x3],
    },
    wgpu::VertexBufferLayout {
        array_stride: 16,
        step_mode: wgpu::VertexStepMode::Vertex,
        attributes: &wgpu::vertex_attr_array![2 => Float32x4],
    },
    wgpu::VertexBufferLayout {
        array_stride: 8,
        step_mode: wgpu::VertexStepMode::Vertex,
        attributes: &wgpu::vertex_attr_array![3 => Float32x2],
    },
    wgpu::VertexBufferLayout {
        array_stride: 4,
        step_mode: wgpu::VertexStepMode::Vertex,
        attributes: &wgpu::vertex_attr_array![4 => Unorm8x4],
    },
    wgpu::VertexBufferLayout {
        array_stride: 64,
        step_mode: wgpu::VertexStepMode::Vertex,
        attributes: &wgpu::vertex_attr_array![9 => Float32x4, 10 => Float32x4, 11 => Float32x4, 12 => Float32x4],
    },
];

pub(super) const LEAF_LAYOUT: [wgpu::VertexBufferLayout<'static>; 1] = [wgpu::VertexBufferLayout {
    array_stride: std::mem::size_of::<LeafInstance>() as u64,
    step_mode: wgpu::VertexStepMode::Instance,
    attributes: &wgpu::vertex_attr_array![
        4 => Float32x3, 5 => Float32x3, 6 => Float32x3, 7 => Float32x3, 8 => Unorm8x4,
        9 => Float32x4, 10 => Float32x4, 11 => Float32x4, 12 => Float32x4
    ],
}];

/// One pipeline's varying parts.
#[derive(Clone)]
struct PipelineSpec<'a> {
    label: &'a str,
    module: &'a wgpu::ShaderModule,
    layout: &'a wgpu::PipelineLayout,
    vertex: &'a str,
    fragment: Option<&'a str>,
    buffers: &'a [wgpu::VertexBufferLayout<'a>],
    /// Colour target and sample count; `None` for depth-only passes.
    colour: Option<(wgpu::TextureFormat, u32)>,
    depth: Option<wgpu::DepthStencilState>,
    cull: Option<wgpu::Face>,
    alpha_to_coverage: bool,
}

fn pipeline(device: &wgpu::Device, s: PipelineSpec) -> wgpu::RenderPipeline {
    let buffers: Vec<Option<wgpu::VertexBufferLayout>> = s.buffers.iter().cloned().map(Some).collect();
    let targets = [s.colour.map(|(format, _)| wgpu::ColorTargetState {
        format,
        blend: None,
        // With alpha to coverage the alpha says which samples are drawn, not how opaque they
        // are: the samples drawn keep the opaque alpha they were cleared to, so the resolved
        // image is opaque (a PNG would otherwise show the partly covered edge see-through).
        write_mask: if s.alpha_to_coverage {
            wgpu::ColorWrites::COLOR
        } else {
            wgpu::ColorWrites::ALL
        },
    })];
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some(s.label),
        layout: Some(s.layout),
        vertex: wgpu::VertexState {
            module: s.module,
            entry_point: Some(s.vertex),
            compilation_options: Default::default(),
            buffers: &buffers,
        },
        primitive: wgpu::PrimitiveState {
            cull_mode: s.cull,
            ..Default::default()
        },
        depth_stencil: s.depth,
        multisample: wgpu::MultisampleState {
            count: s.colour.map_or(1, |(_, n)| n),
            mask: !0,
            alpha_to_coverage_enabled: s.alpha_to_coverage,
        },
        fragment: s.fragment.map(|entry| wgpu::FragmentState {
            module: s.module,
            entry_point: Some(entry),
            compilation_options: Default::default(),
            targets: if s.colour.is_some() { &targets } else { &[] },
        }),
        multiview_mask: None,
        cache: None,
    })
}

fn depth_state(
    format: wgpu::TextureFormat,
    write: bool,
    compare: wgpu::CompareFunction,
    bias: wgpu::DepthBiasState,
) -> wgpu::DepthStencilState {
    wgpu::DepthStencilState {
        format,
        depth_write_enabled: Some(write),
        depth_compare: Some(compare),
        stencil: Default::default(),
        bias,
    }
}

impl Pipelines {
    /// Compiles the shaders and builds every pipeline for colour targets of `format` drawn with
    /// `samples` per pixel (leaves use alpha to coverage when there are several).
    pub(crate) fn new(device: &wgpu::Device, layouts: &BindLayouts, format: wgpu::TextureFormat, samples: u32) -> Self {
        let [(sky_label, sky_src), (plant_label, plant_src)] = shaders::modules();
        let sky_module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some(sky_label),
            source: wgpu::ShaderSource::Wgsl(sky_src.into()),
        });
        let plant_module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some(plant_label),
            source: wgpu::ShaderSource::Wgsl(plant_src.into()),
        });

        let layout = |label: &str, groups: &[Option<&wgpu::BindGroupLayout>]| {
            device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some(label),
                bind_group_layouts: groups,
                immediate_size: 0,
            })
        };
        let sky_layout = layout("sky", &[Some(&layouts.frame)]);
        let main_layout = layout(
            "main",
            &[Some(&layouts.frame), Some(&layouts.material), Some(&layouts.shadow)],
        );
        let caster_layout = layout("shadow casters", &[Some(&layouts.frame), Some(&layouts.material)]);

        let main_depth = |write| depth_state(DEPTH_FORMAT, write, wgpu::CompareFunction::Less, Default::default());
        // Slope-scaled only: a constant bias on Depth32Float is not portable (docs/algorithms.md §6);
        // the receivers' normal offset does the rest.
        let caster_depth = depth_state(
            SHADOW_FORMAT,
            true,
            wgpu::CompareFunction::Less,
            wgpu::DepthBiasState {
                constant: 0,
                slope_scale: 2.0,
                clamp: 0.0,
            },
        );
        let sky_depth = depth_state(
            DEPTH_FORMAT,
            false,
            wgpu::CompareFunction::LessEqual,
            Default::default(),
        );
        // What the main-pass pipelines share; each below names only what differs.
        let main = PipelineSpec {
            label: "",
            module: &plant_module,
            layout: &main_layout,
            vertex: "",
            fragment: None,
            buffers: &[],
            colour: Some((format, samples)),
            depth: Some(main_depth(true)),
            cull: None,
            alpha_to_coverage: false,
        };
        let caster = PipelineSpec {
            layout: &caster_layout,
            colour: None,
            depth: Some(caster_depth),
            ..main.clone()
        };
        let sky = PipelineSpec {
            module: &sky_module,
            layout: &sky_layout,
            vertex: "vs_sky",
            ..main.clone()
        };
        Self {
            sky: pipeline(
                device,
                PipelineSpec {
                    label: "sky",
                    fragment: Some("fs_sky"),
                    depth: Some(sky_depth),
                    ..sky.clone()
                },
            ),
            sky_xyy: pipeline(
                device,
                PipelineSpec {
                    label: "sky xyY",
                    fragment: Some("fs_sky_xyy"),
                    colour: Some((wgpu::TextureFormat::Rgba32Float, 1)),
                    depth: None,
                    ..sky
                },
            ),
            ground: pipeline(
                device,
                PipelineSpec {
                    label: "ground",
                    vertex: "vs_ground",
                    fragment: Some("fs_ground"),
                    ..main.clone()
                },
            ),
            bark: pipeline(
                device,
                PipelineSpec {
                    label: "bark",
                    vertex: "vs_bark",
                    fragment: Some("fs_bark"),
                    buffers: &BARK_LAYOUTS,
                    cull: Some(wgpu::Face::Back),
                    ..main.clone()
                },
            ),
            impostor: pipeline(
                device,
                PipelineSpec {
                    label: "impostor",
                    vertex: "vs_bark",
                    fragment: Some(if samples > 1 {
                        "fs_impostor"
                    } else {
                        "fs_impostor_tested"
                    }),
                    buffers: &BARK_LAYOUTS,
                    alpha_to_coverage: samples > 1,
                    ..main.clone()
                },
            ),
            impostor_shadow: pipeline(
                device,
                PipelineSpec {
                    label: "impostor shadow",
                    vertex: "vs_impostor_shadow",
                    fragment: Some("fs_impostor_shadow"),
                    buffers: &BARK_LAYOUTS,
                    ..caster.clone()
                },
            ),
            leaves: pipeline(
                device,
                PipelineSpec {
                    label: "leaves",
                    vertex: "vs_leaf",
                    // One sample alpha-tests (a shader with `discard`); several use coverage.
                    fragment: Some(if samples > 1 { "fs_leaf" } else { "fs_leaf_tested" }),
                    buffers: &LEAF_LAYOUT,
                    // wgpu allows coverage from alpha only with several samples.
                    alpha_to_coverage: samples > 1,
                    ..main
                },
            ),
            bark_shadow: pipeline(
                device,
                PipelineSpec {
                    label: "bark shadow",
                    vertex: "vs_bark_shadow",
                    buffers: &BARK_LAYOUTS,
                    ..caster.clone()
                },
            ),
            leaf_shadow: pipeline(
                device,
                PipelineSpec {
                    label: "leaf shadow",
                    vertex: "vs_leaf_shadow",
                    fragment: Some("fs_leaf_shadow"),
                    buffers: &LEAF_LAYOUT,
                    ..caster
                },
            ),
        }
    }
}
