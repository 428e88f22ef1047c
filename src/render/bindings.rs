//! The renderer's bind groups and what they hold: the frame uniform, the material textures and
//! their samplers (one group per leaf shape, alpha cutoff and bark kind a plant asks for, made
//! on first use), and the sun's shadow map with its comparison sampler.

use std::sync::Mutex;

use super::frame::FRAME_UNIFORM_BYTES;
use super::shadow::SHADOW_FORMAT;
use super::textures::{upload_bark, upload_leaf};
use crate::model::preset::{BarkKind, LeafShape};

/// What selects a material group: leaf shape, alpha cutoff (its bits: the leaf mips depend on
/// it) and bark kind.
type MaterialKey = (LeafShape, u32, BarkKind);

/// Material textures and bind groups, each uploaded once on first use.
struct MaterialCache {
    device: wgpu::Device,
    queue: wgpu::Queue,
    layout: wgpu::BindGroupLayout,
    bark_sampler: wgpu::Sampler,
    leaf_sampler: wgpu::Sampler,
    /// Leaf albedo per (shape, cutoff bits), in first-use order.
    leaves: Vec<((LeafShape, u32), wgpu::TextureView)>,
    /// Bark albedo and normal per kind, in first-use order.
    barks: Vec<(BarkKind, [wgpu::TextureView; 2])>,
    /// Bind groups, in first-use order (a handful: a linear search is enough).
    groups: Vec<(MaterialKey, wgpu::BindGroup)>,
}

impl MaterialCache {
    fn group(&mut self, key: MaterialKey) -> wgpu::BindGroup {
        if let Some((_, group)) = self.groups.iter().find(|(k, _)| *k == key) {
            return group.clone();
        }
        let (shape, cutoff_bits, bark) = key;
        let leaf_at = match self.leaves.iter().position(|(k, _)| *k == (shape, cutoff_bits)) {
            Some(i) => i,
            None => {
                let view = upload_leaf(&self.device, &self.queue, shape, f32::from_bits(cutoff_bits));
                self.leaves.push(((shape, cutoff_bits), view));
                self.leaves.len() - 1
            }
        };
        let bark_at = match self.barks.iter().position(|(k, _)| *k == bark) {
            Some(i) => i,
            None => {
                let views = upload_bark(&self.device, &self.queue, bark);
                self.barks.push((bark, views));
                self.barks.len() - 1
            }
        };
        let leaf = &self.leaves[leaf_at].1;
        let [bark_albedo, bark_normal] = &self.barks[bark_at].1;
        let group = self.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("materials"),
            layout: &self.layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::TextureView(bark_albedo),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::TextureView(bark_normal),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: wgpu::BindingResource::TextureView(leaf),
                },
                wgpu::BindGroupEntry {
                    binding: 3,
                    resource: wgpu::BindingResource::Sampler(&self.bark_sampler),
                },
                wgpu::BindGroupEntry {
                    binding: 4,
                    resource: wgpu::BindingResource::Sampler(&self.leaf_sampler),
                },
            ],
        });
        self.groups.push((key, group.clone()));
        group
    }

    /// A material group (the same layout) for an impostor: its albedo in the bark albedo slot
    /// (and the unused leaf slot), its normals in the bark normal slot, clamped.
    fn impostor_group(&self, albedo: &wgpu::TextureView, normal: &wgpu::TextureView) -> wgpu::BindGroup {
        let view = |binding, v| wgpu::BindGroupEntry {
            binding,
            resource: wgpu::BindingResource::TextureView(v),
        };
        self.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("impostor atlas"),
            layout: &self.layout,
            entries: &[
                view(0, albedo),
                view(1, normal),
                view(2, albedo),
                wgpu::BindGroupEntry {
                    binding: 3,
                    resource: wgpu::BindingResource::Sampler(&self.leaf_sampler),
                },
                wgpu::BindGroupEntry {
                    binding: 4,
                    resource: wgpu::BindingResource::Sampler(&self.leaf_sampler),
                },
            ],
        })
    }
}

/// The bind group layouts the pipelines are built against.
pub(crate) struct BindLayouts {
    /// Group 0: the frame uniform.
    pub(crate) frame: wgpu::BindGroupLayout,
    /// Group 1: bark albedo, bark normal, leaf albedo and their samplers.
    pub(crate) material: wgpu::BindGroupLayout,
    /// Group 2: the shadow map and its comparison sampler.
    pub(crate) shadow: wgpu::BindGroupLayout,
}

/// The long-lived bind groups and the resources behind them.
pub(crate) struct Bindings {
    /// The layouts (for building pipelines).
    pub(crate) layouts: BindLayouts,
    /// The frame uniform, written by `prepare`.
    pub(crate) frame_buffer: wgpu::Buffer,
    /// Group 0.
    pub(crate) frame_group: wgpu::BindGroup,
    /// Group 1, per material: see [`Bindings::material_group`].
    materials: Mutex<MaterialCache>,
    /// Group 2.
    pub(crate) shadow_group: wgpu::BindGroup,
    /// The shadow map, drawn into by the shadow pass.
    pub(crate) shadow_view: wgpu::TextureView,
    /// Shadow-map texels per side (as asked, clamped to 64 and the device's limit).
    pub(crate) shadow_map_px: u32,
}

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

impl Bindings {
    /// Layouts, the frame uniform, the material textures and a shadow map of `shadow_map_px`²
    /// texels.
    pub(crate) fn new(device: &wgpu::Device, queue: &wgpu::Queue, shadow_map_px: u32) -> Self {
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
        let materials = Mutex::new(MaterialCache {
            device: device.clone(),
            queue: queue.clone(),
            layout: material_layout.clone(),
            bark_sampler,
            leaf_sampler,
            leaves: Vec::new(),
            barks: Vec::new(),
            groups: Vec::new(),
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

        Self {
            layouts: BindLayouts {
                frame: frame_layout,
                material: material_layout,
                shadow: shadow_layout,
            },
            frame_buffer,
            frame_group,
            materials,
            shadow_group,
            shadow_view,
            shadow_map_px,
        }
    }

    /// Uploads an impostor's atlas (decoded PNGs) and makes its material group (group 1).
    pub(crate) fn impostor_group(&self, albedo: &image::RgbaImage, normal: &image::RgbaImage) -> wgpu::BindGroup {
        let cache = self.materials.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
        let [a, n] = super::textures::upload_impostor(&cache.device, &cache.queue, albedo, normal);
        cache.impostor_group(&a, &n)
    }

    /// The material group (group 1) for a plant's leaf shape, alpha cutoff and bark kind,
    /// uploading its textures the first time it is asked for.
    pub(crate) fn material_group(&self, shape: LeafShape, alpha_cutoff: f32, bark: BarkKind) -> wgpu::BindGroup {
        let mut cache = self.materials.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
        cache.group((shape, alpha_cutoff.to_bits(), bark))
    }
}
