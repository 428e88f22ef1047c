//! Baking an impostor's atlas with the renderer's own shaders: each billboard of an
//! [`ImpostorLayout`] is one orthographic view of the plant along the billboard's normal,
//! drawn unlit into an albedo target (the glTF base colour: texture × factor × COLOR_0) and a
//! normal target at [`SUPERSAMPLE`]× the atlas's resolution, box-filtered down (colour averaged
//! in linear light) and divided by the coverage, so alpha is the share of the
//! texel the plant covers and colour and normal are those of the covered part. The normals are then written in the billboard's tangent
//! frame (`right`, +Y, `normal`: glTF's convention for the quads the model builds).
//!
//! Determinism: the bake draws the same buffers with the same pipelines in the same order and
//! reads the targets back; lavapipe rasterises and shades each tile the same way whatever its
//! thread count, and the CPU filtering and PNG encoding are plain loops, so one machine gives
//! the same atlas bytes every time.

use std::sync::Mutex;

use glam::{Mat4, Vec3, Vec4};
use image::RgbaImage;

use super::bindings::Bindings;
use super::draw_data::PlantDrawData;
use super::frame::FrameUniform;
use super::pipelines::{BARK_LAYOUTS, LEAF_LAYOUT};
use super::shaders;
use super::target::{DEPTH_FORMAT, check_size, read_texture, readback_target};
use super::{GpuContext, RenderError};
use crate::model::lod::pruning::TRANSITION;
use crate::model::mesh::impostor::{BillboardView, ImpostorLayout};
use crate::model::mesh::plant::ImpostorBake;
use crate::model::mesh::plant::PlantMesh;
use crate::model::preset::Preset;

/// Bake samples per atlas texel along each side (drawn at this many times the atlas's
/// resolution, one sample per pixel, and box-filtered down here: on lavapipe that is cheaper
/// than multisampling).
pub const SUPERSAMPLE: u32 = 2;
const ALBEDO_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;
const NORMAL_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;

/// A device with the bake pipelines: the renderer's [`ImpostorBake`].
pub struct ImpostorBaker {
    gpu: GpuContext,
    bindings: Bindings,
    bark: wgpu::RenderPipeline,
    leaves: wgpu::RenderPipeline,
    /// One frame uniform: one bake at a time (`sylva batch` shares the baker between items).
    busy: Mutex<()>,
}

impl std::fmt::Debug for ImpostorBaker {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ImpostorBaker")
            .field("adapter", &self.gpu.adapter_info.name)
            .finish()
    }
}

impl ImpostorBaker {
    /// Opens a headless device (lavapipe is fine) and builds the bake pipelines.
    pub fn new() -> Result<Self, RenderError> {
        Ok(Self::with_gpu(GpuContext::headless()?))
    }

    /// The same on a device the caller opened.
    pub fn with_gpu(gpu: GpuContext) -> Self {
        let device = &gpu.device;
        let bindings = Bindings::new(device, &gpu.queue, 64);
        let [_, (label, source)] = shaders::modules();
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some(label),
            source: wgpu::ShaderSource::Wgsl(source.into()),
        });
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("impostor bake"),
            bind_group_layouts: &[Some(&bindings.layouts.frame), Some(&bindings.layouts.material)],
            immediate_size: 0,
        });
        let targets = [ALBEDO_FORMAT, NORMAL_FORMAT].map(|format| {
            Some(wgpu::ColorTargetState {
                format,
                blend: None,
                write_mask: wgpu::ColorWrites::ALL,
            })
        });
        let pipeline = |label: &str, vertex: &str, fragment: &str, buffers: &[wgpu::VertexBufferLayout]| {
            let buffers: Vec<Option<wgpu::VertexBufferLayout>> = buffers.iter().cloned().map(Some).collect();
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(label),
                layout: Some(&layout),
                vertex: wgpu::VertexState {
                    module: &module,
                    entry_point: Some(vertex),
                    compilation_options: Default::default(),
                    buffers: &buffers,
                },
                primitive: wgpu::PrimitiveState::default(),
                depth_stencil: Some(wgpu::DepthStencilState {
                    format: DEPTH_FORMAT,
                    depth_write_enabled: Some(true),
                    depth_compare: Some(wgpu::CompareFunction::Less),
                    stencil: Default::default(),
                    bias: Default::default(),
                }),
                multisample: wgpu::MultisampleState::default(),
                fragment: Some(wgpu::FragmentState {
                    module: &module,
                    entry_point: Some(fragment),
                    compilation_options: Default::default(),
                    targets: &targets,
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        let bark = pipeline("bark bake", "vs_bark", "fs_bark_bake", &BARK_LAYOUTS);
        let leaves = pipeline("leaf bake", "vs_leaf", "fs_leaf_bake", &LEAF_LAYOUT);
        Self {
            gpu,
            bindings,
            bark,
            leaves,
            busy: Mutex::new(()),
        }
    }

    /// The albedo and tangent-space normal atlases of `level` (one level alone, leaves already
    /// at their exported size) meshed from `preset`, in the views of `layout`.
    pub fn bake(
        &self,
        level: &PlantMesh,
        preset: &Preset,
        layout: &ImpostorLayout,
    ) -> Result<(RgbaImage, RgbaImage), RenderError> {
        let _one_at_a_time = self.busy.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
        let device = &self.gpu.device;
        let draw = PlantDrawData::new(device, level, preset);
        let meshes = level.lods.first().map(|l| [&l.bark, &l.leaves]);
        let material =
            self.bindings
                .material_group(preset.leaves.shape, preset.leaves.alpha_cutoff, preset.geometry.bark);
        let mut albedo = RgbaImage::new(layout.atlas_px, layout.atlas_px);
        let mut normal = RgbaImage::new(layout.atlas_px, layout.atlas_px);
        for view in &layout.views {
            let depth_m = meshes.map_or(1.0, |m| view.depth_m(&m));
            let [x0, y0, w, h] = view.rect_px;
            let (sw, sh) = (w * SUPERSAMPLE, h * SUPERSAMPLE);
            check_size(device, sw, sh, 4)?;
            self.write_frame(&draw, preset, view, depth_m);
            let [a, n] = self.draw_view(&draw, &material, sw, sh)?;
            let (a, n) = unpremultiply(box_filter(&a, true), box_filter(&n, false), view);
            for y in 0..h {
                for x in 0..w {
                    albedo.put_pixel(x0 + x, y0 + y, *a.get_pixel(x, y));
                    normal.put_pixel(x0 + x, y0 + y, *n.get_pixel(x, y));
                }
            }
        }
        Ok((albedo, normal))
    }

    /// The frame uniform for one view: an orthographic camera looking along −normal at the
    /// billboard's rectangle, every leaf whole.
    fn write_frame(&self, draw: &PlantDrawData, preset: &Preset, view: &BillboardView, depth_m: f32) {
        let mid_y = 0.5 * (view.bottom_m + view.top_m);
        let half_h = 0.5 * (view.top_m - view.bottom_m);
        // ndc x = p·right / half width, y = (p.y − mid) / half height, depth 0 (near) at
        // p·normal = +depth to 1 at −depth.
        let r = view.right / view.half_width_m;
        let u = Vec3::Y / half_h;
        let d = -view.normal / (2.0 * depth_m);
        let clip_from_world = Mat4::from_cols(
            Vec4::new(r.x, u.x, d.x, 0.0),
            Vec4::new(r.y, u.y, d.y, 0.0),
            Vec4::new(r.z, u.z, d.z, 0.0),
            Vec4::new(0.0, -mid_y / half_h, 0.5, 1.0),
        );
        let leaves = &preset.leaves;
        let v4 = |c: [f32; 3], w: f32| [c[0], c[1], c[2], w];
        let uniform = FrameUniform {
            clip_from_world: clip_from_world.to_cols_array_2d(),
            world_from_clip: clip_from_world.inverse().to_cols_array_2d(),
            light_clip_from_world: Mat4::IDENTITY.to_cols_array_2d(),
            camera_pos_m: (view.normal * 2.0 * depth_m).extend(1.0).to_array(),
            sun_dir: [0.0, 1.0, 0.0, 0.0],
            sun_lux: [0.0, 0.0, 0.0, 1.0],
            sky_lux: [0.0; 4],
            ground: [0.0; 4],
            leaf_colour: v4(leaves.colour, leaves.alpha_cutoff),
            leaf_transmission: v4(leaves.transmission_colour, leaves.transmission),
            bark_colour: v4(preset.geometry.bark_colour, 0.0),
            pruning: [1.0, TRANSITION, draw.leaf_count.max(1) as f32, 1.0],
            sky: [0.0; 4],
            leaf_contrast: [1.0, 0.0, 0.0, 0.0],
            impostor: [0.0; 4],
            // The atlas is baked still: an impostor does not move with the wind.
            wind: [0.0; 4],
            wind_direction: [1.0, 0.0, 0.0, 0.0],
            wind_origin: [0.0; 4],
        };
        self.gpu
            .queue
            .write_buffer(&self.bindings.frame_buffer, 0, bytemuck::bytes_of(&uniform));
    }

    /// Draws the plant into fresh `width × height` targets and reads back [albedo, normal].
    fn draw_view(
        &self,
        draw: &PlantDrawData,
        material: &wgpu::BindGroup,
        width: u32,
        height: u32,
    ) -> Result<[RgbaImage; 2], RenderError> {
        let device = &self.gpu.device;
        let texture = |label: &str, format| readback_target(device, label, width, height, format);
        let targets = [ALBEDO_FORMAT, NORMAL_FORMAT].map(|f| texture("impostor view", f));
        let depth = texture("impostor depth", DEPTH_FORMAT);
        let views = targets.each_ref().map(|t| t.create_view(&Default::default()));
        let depth_view = depth.create_view(&Default::default());
        let mut encoder = device.create_command_encoder(&Default::default());
        {
            let attachments = [0, 1].map(|k| {
                Some(wgpu::RenderPassColorAttachment {
                    view: &views[k],
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT),
                        store: wgpu::StoreOp::Store,
                    },
                })
            });
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("impostor bake"),
                color_attachments: &attachments,
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &depth_view,
                    depth_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Clear(1.0),
                        store: wgpu::StoreOp::Discard,
                    }),
                    stencil_ops: None,
                }),
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_bind_group(0, &self.bindings.frame_group, &[]);
            pass.set_bind_group(1, material, &[]);
            if let Some(b) = draw.bark.first().and_then(Option::as_ref) {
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
                pass.draw(0..6, 0..draw.leaf_count);
            }
        }
        self.gpu.queue.submit([encoder.finish()]);
        let mut out = Vec::with_capacity(2);
        for t in &targets {
            let pixels = read_texture(&self.gpu, t, 4)?;
            out.push(
                RgbaImage::from_raw(width, height, pixels)
                    .ok_or_else(|| RenderError::Readback("short image".into()))?,
            );
        }
        let normal = out.pop().expect("two targets");
        let albedo = out.pop().expect("two targets");
        Ok([albedo, normal])
    }
}

impl ImpostorBake for ImpostorBaker {
    fn bake_atlas(
        &self,
        level: &PlantMesh,
        preset: &Preset,
        layout: &ImpostorLayout,
    ) -> Result<(RgbaImage, RgbaImage), String> {
        self.bake(level, preset, layout).map_err(|e| e.to_string())
    }
}

/// Averages each `SUPERSAMPLE`² block of `img` (in linear light for sRGB bytes), the cleared
/// (transparent, zero) samples included: a multisample resolve on the CPU.
fn box_filter(img: &RgbaImage, srgb: bool) -> RgbaImage {
    let (w, h) = (img.width() / SUPERSAMPLE, img.height() / SUPERSAMPLE);
    let n = (SUPERSAMPLE * SUPERSAMPLE) as f32;
    RgbaImage::from_fn(w, h, |x, y| {
        let mut sum = [0.0f32; 4];
        for dy in 0..SUPERSAMPLE {
            for dx in 0..SUPERSAMPLE {
                let p = img.get_pixel(x * SUPERSAMPLE + dx, y * SUPERSAMPLE + dy);
                for c in 0..4 {
                    sum[c] += if srgb && c < 3 {
                        srgb_decode(p[c])
                    } else {
                        p[c] as f32 / 255.0
                    };
                }
            }
        }
        image::Rgba(std::array::from_fn(|c| {
            let v = sum[c] / n;
            if srgb && c < 3 {
                srgb_encode(v)
            } else {
                (v.clamp(0.0, 1.0) * 255.0).round() as u8
            }
        }))
    })
}

fn srgb_decode(c: u8) -> f32 {
    let c = c as f32 / 255.0;
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

fn srgb_encode(c: f32) -> u8 {
    let c = c.clamp(0.0, 1.0);
    let e = if c <= 0.0031308 {
        12.92 * c
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    };
    (e * 255.0).round() as u8
}

/// A filtered view as atlas texels: the filter averaged every sample, the cleared ones
/// (transparent, zero) included, so colour and normal are premultiplied by the coverage (alpha).
/// Divides it out (the albedo in linear light), renormalises the normals and writes them in
/// `view`'s tangent frame. The albedo keeps the coverage as alpha; the normal's alpha becomes the
/// leaf share of the covered part (the leaves' diffuse transmission weight).
fn unpremultiply(mut albedo: RgbaImage, mut normal: RgbaImage, view: &BillboardView) -> (RgbaImage, RgbaImage) {
    let unit = |c: f32| ((c * 0.5 + 0.5).clamp(0.0, 1.0) * 255.0).round() as u8;
    for (a, n) in albedo.pixels_mut().zip(normal.pixels_mut()) {
        let coverage = a[3] as f32 / 255.0;
        if a[3] == 0 {
            *a = image::Rgba([0; 4]);
            *n = image::Rgba([0; 4]);
            continue;
        }
        for c in 0..3 {
            a[c] = srgb_encode(srgb_decode(a[c]) / coverage);
        }
        let mean = Vec3::new(n[0] as f32, n[1] as f32, n[2] as f32) / (255.0 * coverage);
        let world = (mean * 2.0 - Vec3::ONE).try_normalize().unwrap_or(view.normal);
        let ts = Vec3::new(world.dot(view.right), world.y, world.dot(view.normal));
        let leaf_share = ((n[3] as f32 / (255.0 * coverage)).clamp(0.0, 1.0) * 255.0).round() as u8;
        *n = image::Rgba([unit(ts.x), unit(ts.y), unit(ts.z), leaf_share]);
    }
    (albedo, normal)
}
