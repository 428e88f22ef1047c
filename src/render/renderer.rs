//! PlantRenderer: the long-lived pipelines, material textures, shadow map and frame uniform.

use super::camera::OrbitCamera;
use super::draw_data::{LeafInstance, PlantDrawData};
use super::frame::{FRAME_UNIFORM_BYTES, FrameUniform};
use super::lighting::{Exposure, Lighting};
use super::shaders;
use super::shadow::{LightFit, SHADOW_FORMAT, fit_light};
use super::target::{DEPTH_FORMAT, MSAA_SAMPLES, RenderTarget};
use super::textures::MaterialTextures;
use crate::model::lod::ViewSpec;
use crate::model::lod::pruning::{TRANSITION, ViewLod, area_factor, contrast_factor, mean_leaf_orientation, view_lod};
use crate::model::sky::{SkyError, SkyParams};
use std::sync::Mutex;

/// What a frame shows besides the plant and camera: sky, exposure, level of detail, material
/// switches for comparisons.
#[derive(Clone, Debug, PartialEq)]
pub struct RenderSettings {
    /// Sky and sun.
    pub sky: SkyParams,
    /// How the exposure is set: metered (with compensation) or fixed.
    pub exposure: Exposure,
    /// Camera distance (m) the level of detail is chosen for; `None` draws full detail.
    pub lod_distance_m: Option<f32>,
    /// Draw the leaves' diffuse transmission (off only to see what it adds).
    pub leaf_transmission: bool,
    /// Draw the sun's disc in the sky.
    pub sun_disc: bool,
    /// Ground albedo (linear RGB).
    pub ground_albedo: [f32; 3],
    /// Spacing (m) of grid lines drawn on the ground (the editor's); `None` draws no grid.
    pub ground_grid_m: Option<f32>,
    /// Draw this kept leaf fraction λ instead of the one the view asks for (the trade-off
    /// report's sweeps); the bark level still follows the view. Clamped to 0–1.
    pub kept_fraction_override: Option<f32>,
    /// Grow the kept leaves so the plant keeps its leaf area (Cook et al. 2007); off only to
    /// measure what that compensation buys.
    pub leaf_area_compensation: bool,
    /// Pull each kept leaf's shading toward the plant's mean by √λ (Cook et al. 2007's contrast
    /// correction); off by default (the trade-off report measures what it does).
    pub leaf_contrast_correction: bool,
}

impl Default for RenderSettings {
    fn default() -> Self {
        Self {
            sky: SkyParams::default(),
            exposure: Exposure::Metered { compensation_ev: 0.0 },
            lod_distance_m: None,
            leaf_transmission: true,
            sun_disc: true,
            // Grass and soil (a typical field albedo of about 0.2).
            ground_albedo: [0.14, 0.18, 0.08],
            ground_grid_m: None,
            kept_fraction_override: None,
            leaf_area_compensation: true,
            leaf_contrast_correction: false,
        }
    }
}

/// What `prepare` decided for a frame, for reports and the encoder.
#[derive(Clone, Debug, PartialEq)]
pub struct PreparedFrame {
    /// Sun, sky ambient and exposure.
    pub lighting: Lighting,
    /// The level of detail drawn.
    pub lod: ViewLod,
    /// Leaf cards drawn (kept plus those shrinking in the transition window).
    pub leaves_drawn: u32,
    /// Factor on the drawn leaves' weighted area that keeps the plant's total leaf area.
    pub leaf_area_factor: f32,
    /// The shadow map's fit.
    pub light: LightFit,
}

/// Texels per shadow-map side unless the caller asks otherwise.
pub const DEFAULT_SHADOW_MAP_PX: u32 = 2048;
/// Normal offset of shadow receivers (texels), with the casters' slope-scaled bias.
pub const SHADOW_NORMAL_OFFSET_TEXELS: f32 = 1.5;
/// The ground square reaches this many plant radii from the trunk (shadows fall inside it; the
/// sky pass continues the ground beyond it).
pub const GROUND_RADII: f32 = 12.0;

/// The camera's clip-from-world matrix for `draw` as the renderer uses it (near and far planes
/// around the plant and its ground square).
pub fn scene_clip_from_world(camera: &OrbitCamera, draw: &PlantDrawData, aspect: f32) -> glam::Mat4 {
    camera.clip_from_world(aspect, draw.radius_m, 2.0 * GROUND_RADII * draw.radius_m)
}

/// Pipelines and shared resources; one per device and colour format.
pub struct PlantRenderer {
    format: wgpu::TextureFormat,
    frame_buffer: wgpu::Buffer,
    frame_group: wgpu::BindGroup,
    material_group: wgpu::BindGroup,
    shadow_group: wgpu::BindGroup,
    shadow_view: wgpu::TextureView,
    shadow_map_px: u32,
    samples: u32,
    sky: wgpu::RenderPipeline,
    sky_xyy: wgpu::RenderPipeline,
    ground: wgpu::RenderPipeline,
    bark: wgpu::RenderPipeline,
    leaves: wgpu::RenderPipeline,
    bark_shadow: wgpu::RenderPipeline,
    leaf_shadow: wgpu::RenderPipeline,
    /// The last frame's lighting and what it was made from: orbiting the camera or moving the
    /// LOD does not change the sky, so its hemisphere integral (about 0.3 ms) is not redone.
    lighting: Mutex<Option<(LightingKey, Lighting)>>,
}

/// The settings lighting depends on.
type LightingKey = (SkyParams, Exposure);

const BARK_LAYOUTS: [wgpu::VertexBufferLayout<'static>; 4] = [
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
];

const LEAF_LAYOUT: [wgpu::VertexBufferLayout<'static>; 1] = [wgpu::VertexBufferLayout {
    array_stride: std::mem::size_of::<LeafInstance>() as u64,
    step_mode: wgpu::VertexStepMode::Instance,
    attributes: &wgpu::vertex_attr_array![4 => Float32x3, 5 => Float32x3, 6 => Float32x3, 7 => Float32x3],
}];

fn texture_entry(binding: u32, sample_type: wgpu::TextureSampleType) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::FRAGMENT,
        ty: wgpu::BindingType::Texture {
            sample_type,
            view_dimension: wgpu::TextureViewDimension::D2,
            multisampled: false,
        },
        count: None,
    }
}

fn sampler_entry(binding: u32, kind: wgpu::SamplerBindingType) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::FRAGMENT,
        ty: wgpu::BindingType::Sampler(kind),
        count: None,
    }
}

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
        write_mask: wgpu::ColorWrites::ALL,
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

/// A depth attachment cleared to the far plane.
fn cleared_depth(view: &wgpu::TextureView, store: wgpu::StoreOp) -> wgpu::RenderPassDepthStencilAttachment<'_> {
    wgpu::RenderPassDepthStencilAttachment {
        view,
        depth_ops: Some(wgpu::Operations {
            load: wgpu::LoadOp::Clear(1.0),
            store,
        }),
        stencil_ops: None,
    }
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

impl PlantRenderer {
    /// Builds every pipeline for colour targets of `format` and a shadow map of
    /// `shadow_map_px`² texels.
    pub fn new(device: &wgpu::Device, queue: &wgpu::Queue, format: wgpu::TextureFormat, shadow_map_px: u32) -> Self {
        Self::with_samples(device, queue, format, shadow_map_px, MSAA_SAMPLES)
    }

    /// The same drawing `samples` per pixel (1, or a count the device supports for `format`;
    /// [`super::offscreen::SUPPORTED_SAMPLES`] are safe everywhere). With one sample leaves are
    /// alpha-tested instead of alpha to coverage.
    pub fn with_samples(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        format: wgpu::TextureFormat,
        shadow_map_px: u32,
        samples: u32,
    ) -> Self {
        let samples = samples.max(1);
        let [(sky_label, sky_src), (plant_label, plant_src)] = shaders::modules();
        let sky_module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some(sky_label),
            source: wgpu::ShaderSource::Wgsl(sky_src.into()),
        });
        let plant_module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some(plant_label),
            source: wgpu::ShaderSource::Wgsl(plant_src.into()),
        });

        let frame_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("frame"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: wgpu::BufferSize::new(FRAME_UNIFORM_BYTES),
                },
                count: None,
            }],
        });
        let float = wgpu::TextureSampleType::Float { filterable: true };
        let material_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("materials"),
            entries: &[
                texture_entry(0, float),
                texture_entry(1, float),
                texture_entry(2, float),
                sampler_entry(3, wgpu::SamplerBindingType::Filtering),
                sampler_entry(4, wgpu::SamplerBindingType::Filtering),
            ],
        });
        let shadow_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("shadow map"),
            entries: &[
                texture_entry(0, wgpu::TextureSampleType::Depth),
                sampler_entry(1, wgpu::SamplerBindingType::Comparison),
            ],
        });

        let frame_buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("frame uniform"),
            size: FRAME_UNIFORM_BYTES,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let frame_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("frame"),
            layout: &frame_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: frame_buffer.as_entire_binding(),
            }],
        });

        let textures = MaterialTextures::new(device, queue);
        let sampler = |label: &str, mode: wgpu::AddressMode| {
            device.create_sampler(&wgpu::SamplerDescriptor {
                label: Some(label),
                address_mode_u: mode,
                address_mode_v: mode,
                mag_filter: wgpu::FilterMode::Linear,
                min_filter: wgpu::FilterMode::Linear,
                mipmap_filter: wgpu::MipmapFilterMode::Linear,
                anisotropy_clamp: 1,
                ..Default::default()
            })
        };
        let bark_sampler = sampler("bark", wgpu::AddressMode::Repeat);
        let leaf_sampler = sampler("leaf", wgpu::AddressMode::ClampToEdge);
        let material_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("materials"),
            layout: &material_layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::TextureView(&textures.bark_albedo),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::TextureView(&textures.bark_normal),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: wgpu::BindingResource::TextureView(&textures.leaf_albedo),
                },
                wgpu::BindGroupEntry {
                    binding: 3,
                    resource: wgpu::BindingResource::Sampler(&bark_sampler),
                },
                wgpu::BindGroupEntry {
                    binding: 4,
                    resource: wgpu::BindingResource::Sampler(&leaf_sampler),
                },
            ],
        });

        let shadow_map_px = shadow_map_px.clamp(64, device.limits().max_texture_dimension_2d);
        let shadow_texture = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("shadow map"),
            size: wgpu::Extent3d {
                width: shadow_map_px,
                height: shadow_map_px,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: SHADOW_FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
            view_formats: &[],
        });
        let shadow_view = shadow_texture.create_view(&Default::default());
        let shadow_sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("shadow comparison"),
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            compare: Some(wgpu::CompareFunction::LessEqual),
            ..Default::default()
        });
        let shadow_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("shadow map"),
            layout: &shadow_layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::TextureView(&shadow_view),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::Sampler(&shadow_sampler),
                },
            ],
        });

        let layout = |label: &str, groups: &[Option<&wgpu::BindGroupLayout>]| {
            device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
                label: Some(label),
                bind_group_layouts: groups,
                immediate_size: 0,
            })
        };
        let sky_layout = layout("sky", &[Some(&frame_layout)]);
        let main_layout = layout(
            "main",
            &[Some(&frame_layout), Some(&material_layout), Some(&shadow_layout)],
        );
        let caster_layout = layout("shadow casters", &[Some(&frame_layout), Some(&material_layout)]);

        let main_depth = |write| depth_state(DEPTH_FORMAT, write, wgpu::CompareFunction::Less, Default::default());
        // Slope-scaled only: a constant bias on Depth32Float is not portable (REFERENCE §6);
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
            format,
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
            leaves: pipeline(
                device,
                PipelineSpec {
                    label: "leaves",
                    vertex: "vs_leaf",
                    fragment: Some("fs_leaf"),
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
                    buffers: &BARK_LAYOUTS[..1],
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
            lighting: Mutex::new(None),
            frame_buffer,
            frame_group,
            material_group,
            shadow_group,
            shadow_view,
            shadow_map_px,
            samples,
        }
    }

    /// Lighting for `settings`, from the cache when the sky and exposure are unchanged.
    fn lighting(&self, settings: &RenderSettings) -> Result<Lighting, SkyError> {
        let key = (settings.sky, settings.exposure);
        let mut cache = self.lighting.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
        if let Some((cached_key, lighting)) = cache.as_ref()
            && *cached_key == key
        {
            return Ok(lighting.clone());
        }
        let lighting = Lighting::new(&key.0, key.1)?;
        *cache = Some((key, lighting.clone()));
        Ok(lighting)
    }

    /// Colour format the pipelines draw into.
    pub fn format(&self) -> wgpu::TextureFormat {
        self.format
    }

    /// Samples per pixel the pipelines draw.
    pub fn samples(&self) -> u32 {
        self.samples
    }

    /// Computes lighting, level of detail and the shadow fit for a frame and uploads the uniform.
    pub fn prepare(
        &self,
        queue: &wgpu::Queue,
        draw: &PlantDrawData,
        camera: &OrbitCamera,
        target_aspect: f32,
        target_height_px: u32,
        settings: &RenderSettings,
    ) -> Result<PreparedFrame, SkyError> {
        let lighting = self.lighting(settings)?;
        let lod = match settings.lod_distance_m {
            None => ViewLod::FULL,
            Some(distance_m) => view_lod(
                draw.extent_m,
                &draw.level_heights_px,
                &draw.lod,
                ViewSpec {
                    distance_m,
                    screen_height_px: target_height_px as f32,
                    fov_y_rad: camera.fov_y_rad,
                },
            ),
        };
        let mut lod = lod;
        if let Some(lambda) = settings.kept_fraction_override.filter(|l| l.is_finite()) {
            lod.kept_fraction = lambda.clamp(0.0, 1.0);
        }
        let leaves_drawn = lod.leaves_drawn(draw.leaf_count as usize) as u32;
        let leaf_area_factor = if settings.leaf_area_compensation {
            area_factor(&draw.leaf_areas_m2, lod.kept_fraction, TRANSITION)
        } else {
            1.0
        };
        let leaf_contrast = if settings.leaf_contrast_correction && lod.kept_fraction < 1.0 {
            let [lit, through, up] = mean_leaf_orientation(
                &draw.leaf_centres_normals,
                &draw.leaf_areas_m2,
                camera.eye_m(),
                lighting.sun_dir,
            );
            [contrast_factor(lod.kept_fraction), lit, through, up]
        } else {
            [1.0, 0.0, 0.0, 0.0]
        };
        let light = fit_light(lighting.sun_dir, draw.centre_m, draw.radius_m, self.shadow_map_px);
        let ground_half_m = GROUND_RADII * draw.radius_m;
        let clip_from_world = scene_clip_from_world(camera, draw, target_aspect);
        let leaves = &draw.leaf_material;
        let transmission = if settings.leaf_transmission {
            leaves.transmission
        } else {
            0.0
        };
        let v4 = |c: [f32; 3], w: f32| [c[0], c[1], c[2], w];
        let uniform = FrameUniform {
            clip_from_world: clip_from_world.to_cols_array_2d(),
            world_from_clip: clip_from_world.inverse().to_cols_array_2d(),
            light_clip_from_world: light.clip_from_world.to_cols_array_2d(),
            camera_pos_m: camera.eye_m().extend(lighting.exposure()).to_array(),
            sun_dir: lighting.sun_dir.extend(light.texel_m).to_array(),
            // w: 1 when leaves must be alpha-tested (one sample, no alpha to coverage).
            sun_lux: v4(lighting.sun_lux, if self.samples == 1 { 1.0 } else { 0.0 }),
            sky_lux: v4(lighting.sky_lux, if self.format.is_srgb() { 0.0 } else { 1.0 }),
            ground: v4(settings.ground_albedo, ground_half_m),
            leaf_colour: v4(leaves.colour, leaves.alpha_cutoff),
            leaf_transmission: v4(leaves.transmission_colour, transmission),
            bark_colour: [1.0, 1.0, 1.0, SHADOW_NORMAL_OFFSET_TEXELS],
            pruning: [
                lod.kept_fraction,
                TRANSITION,
                draw.leaf_count.max(1) as f32,
                leaf_area_factor,
            ],
            sky: [
                settings.sky.turbidity as f32,
                lighting.sky.twilight() as f32,
                if settings.sun_disc { 1.0 } else { 0.0 },
                settings
                    .ground_grid_m
                    .filter(|g| g.is_finite() && *g > 0.0)
                    .unwrap_or(0.0),
            ],
            leaf_contrast,
        };
        queue.write_buffer(&self.frame_buffer, 0, bytemuck::bytes_of(&uniform));
        Ok(PreparedFrame {
            lighting,
            lod,
            leaves_drawn,
            leaf_area_factor,
            light,
        })
    }

    /// Records the shadow pass and the main pass (ground, bark, leaves, then the sky behind them)
    /// into `target`, for the frame `prepare` last uploaded: there is one frame uniform, so submit
    /// this frame's commands before preparing the next view. `target` must have the renderer's
    /// colour format.
    pub fn encode(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        draw: &PlantDrawData,
        frame: &PreparedFrame,
        target: &RenderTarget,
    ) {
        assert_eq!(
            target.format, self.format,
            "render target format differs from the renderer's"
        );
        assert_eq!(
            target.samples, self.samples,
            "render target sample count differs from the renderer's"
        );
        let bark = draw.bark.get(frame.lod.bark_level).and_then(Option::as_ref);
        let leaves_drawn = frame.leaves_drawn.min(draw.leaf_count);
        {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("sun shadow"),
                color_attachments: &[],
                depth_stencil_attachment: Some(cleared_depth(&self.shadow_view, wgpu::StoreOp::Store)),
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_bind_group(0, &self.frame_group, &[]);
            pass.set_bind_group(1, &self.material_group, &[]);
            if let Some(b) = bark {
                pass.set_pipeline(&self.bark_shadow);
                pass.set_vertex_buffer(0, b.streams[0].slice(..));
                pass.set_index_buffer(b.indices.slice(..), wgpu::IndexFormat::Uint32);
                pass.draw_indexed(0..b.index_count, 0, 0..1);
            }
            if let Some(leaves) = &draw.leaves {
                pass.set_pipeline(&self.leaf_shadow);
                pass.set_vertex_buffer(0, leaves.slice(..));
                pass.draw(0..6, 0..leaves_drawn);
            }
        }
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("main"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: &target.msaa_view,
                depth_slice: None,
                // One sample draws into the resolved texture itself: keep what is drawn.
                resolve_target: (target.samples > 1).then_some(&target.resolved_view),
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                    store: if target.samples > 1 {
                        wgpu::StoreOp::Discard
                    } else {
                        wgpu::StoreOp::Store
                    },
                },
            })],
            depth_stencil_attachment: Some(cleared_depth(&target.depth_view, wgpu::StoreOp::Discard)),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_bind_group(0, &self.frame_group, &[]);
        pass.set_bind_group(1, &self.material_group, &[]);
        pass.set_bind_group(2, &self.shadow_group, &[]);
        pass.set_pipeline(&self.ground);
        pass.draw(0..6, 0..1);
        if let Some(b) = bark {
            pass.set_pipeline(&self.bark);
            for (slot, s) in b.streams.iter().enumerate() {
                pass.set_vertex_buffer(slot as u32, s.slice(..));
            }
            pass.set_index_buffer(b.indices.slice(..), wgpu::IndexFormat::Uint32);
            pass.draw_indexed(0..b.index_count, 0, 0..1);
        }
        if let Some(leaves) = &draw.leaves {
            pass.set_pipeline(&self.leaves);
            pass.set_vertex_buffer(0, leaves.slice(..));
            pass.draw(0..6, 0..leaves_drawn);
        }
        // Last, at the far plane with a less-or-equal test: only pixels nothing else covered
        // pay for the sky model.
        pass.set_pipeline(&self.sky);
        pass.draw(0..3, 0..1);
    }

    /// Records the raw sky model (x, y, Y kcd/m² per pixel, no disc or ground) into a
    /// single-sampled `Rgba32Float` view, for comparing the WGSL port with the CPU model. Call
    /// `prepare` first: the sky and camera come from the frame uniform.
    pub fn encode_sky_xyy(&self, encoder: &mut wgpu::CommandEncoder, view: &wgpu::TextureView) {
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("sky xyY"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: None,
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_bind_group(0, &self.frame_group, &[]);
        pass.set_pipeline(&self.sky_xyy);
        pass.draw(0..3, 0..1);
    }
}
