//! One plant's buffers on the GPU: the bark of every level and every leaf card once, in rank
//! order, so pruning is a draw count and a per-rank scale rather than a new buffer.

use crate::model::mesh::CpuMesh;
use crate::model::mesh::leaves::leaf_cards;
use crate::model::mesh::plant::PlantMesh;
use crate::model::preset::{BarkKind, LeafOptions, LodOptions, Preset};
use bytemuck::{Pod, Zeroable};
use glam::Vec3;
use std::sync::atomic::{AtomicU64, Ordering};
use wgpu::util::DeviceExt;

/// One leaf card as the leaf vertex shader reads it (instance step).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable, PartialEq)]
pub(super) struct LeafInstance {
    /// Card centre (m).
    pub centre_m: [f32; 3],
    /// Half the blade along its length (m), petiole to tip.
    pub half_length_m: [f32; 3],
    /// Half the blade across (m), on the side the card's winding puts it.
    pub half_width_m: [f32; 3],
    /// Shading normal (the export's, bent outward as the preset says).
    pub normal: [f32; 3],
    /// The leaf's colour, the export's COLOR_0 (normalised bytes multiplying the base colour).
    pub colour: [u8; 4],
    /// The wind data of the card's tip corners (the export's `_WIND_*`; the petiole corners
    /// differ only in their flutter reach, 0).
    pub wind: [[f32; 4]; 4],
}

/// Leaf instances for every leaf in rank order, taken from the export's own cards (so the
/// preview draws the same corners, sides and normals the glTF carries).
pub(super) fn leaf_instances(plant: &PlantMesh, leaves: &LeafOptions) -> Vec<LeafInstance> {
    let cards = leaf_cards(
        &plant.leaves,
        plant.leaves.len(),
        1.0,
        leaves.outward_normals,
        plant.crown_centre_m,
    );
    cards
        .positions
        .chunks_exact(4)
        .zip(cards.normals.chunks_exact(4))
        .zip(&plant.leaves)
        .enumerate()
        .map(|(i, ((p, n), leaf))| {
            let [p0, p1, p2, p3] = [p[0], p[1], p[2], p[3]].map(Vec3::from);
            // Corners are c − l + w, c − l − w, c + l − w, c + l + w.
            LeafInstance {
                centre_m: ((p0 + p1 + p2 + p3) * 0.25).to_array(),
                half_length_m: ((p2 + p3 - p0 - p1) * 0.25).to_array(),
                half_width_m: ((p0 + p3 - p1 - p2) * 0.25).to_array(),
                normal: n[0],
                colour: leaf.colour,
                wind: cards
                    .wind
                    .get(4 * i + 2)
                    .map_or([[0.0; 4]; 4], |w| [w.anchor_1, w.anchor_2, w.branch, w.params]),
            }
        })
        .collect()
}

/// A bark level's buffers.
pub struct BarkBuffers {
    /// POSITION, NORMAL, TANGENT, TEXCOORD_0 and COLOR_0 streams (white where the mesh has no
    /// colours, so one pipeline draws every bark), then the four wind attributes interleaved
    /// (zero, still, where it has no wind data: the impostor).
    pub streams: [wgpu::Buffer; 6],
    /// Triangle indices.
    pub indices: wgpu::Buffer,
    /// Number of indices.
    pub index_count: u32,
}

/// An impostor ready to draw: its quads (in the bark's streams: white colours) and its atlas,
/// uploaded on the first frame that draws it (the renderer holds the queue and the layouts).
pub struct ImpostorDraw {
    /// The billboards.
    pub quads: BarkBuffers,
    /// Plant height on screen (px) below which it is drawn.
    pub below_px: f32,
    /// Billboards (at yaws k·π / views).
    pub views: usize,
    /// The atlas, decoded: albedo and normals.
    pub(crate) atlas: [image::RgbaImage; 2],
    /// Its material group, made on first use.
    pub(crate) group: std::sync::OnceLock<wgpu::BindGroup>,
}

/// Source of [`PlantDrawData::id`]: every upload gets its own.
static NEXT_DRAW_ID: AtomicU64 = AtomicU64::new(1);

/// A plant ready to draw.
pub struct PlantDrawData {
    /// Unique per upload, so caches keyed on the plant (the shadow map) know its buffers.
    pub(crate) id: u64,
    /// Bark per level (`None` where a level has no bark).
    pub bark: Vec<Option<BarkBuffers>>,
    /// Every leaf card in rank order (`None` without leaves).
    pub leaves: Option<wgpu::Buffer>,
    /// Number of leaf cards.
    pub leaf_count: u32,
    /// Each card's area (m²) in rank order, for the area-keeping factor of pruning.
    pub leaf_areas_m2: Vec<f32>,
    /// Each card's centre (m), shading normal and winding normal (toward the side that is front
    /// facing) in rank order, for the mean leaf shading that contrast correction pulls
    /// survivors toward.
    pub leaf_centres_normals: Vec<[Vec3; 3]>,
    /// Bounding box (m), lower corner.
    pub lo_m: Vec3,
    /// Bounding box (m), upper corner.
    pub hi_m: Vec3,
    /// Centre of the plant's bounding sphere (m).
    pub centre_m: Vec3,
    /// Radius of the bounding sphere (m).
    pub radius_m: f32,
    /// Larger of height and width (m): what level sizes refer to.
    pub extent_m: f32,
    /// Where the trunk meets the ground (m, the mesh's space): what the wind's main bend turns
    /// about.
    pub trunk_base_m: Vec3,
    /// The level chain's sizes and the preset's LOD options, to choose λ and a level per view.
    pub lod: LodOptions,
    /// Plant height on screen (px) each level is for.
    pub level_heights_px: Vec<f32>,
    /// The preset's leaf material (its shape picks the leaf texture).
    pub leaf_material: LeafOptions,
    /// The preset's bark texture.
    pub bark_kind: BarkKind,
    /// The preset's bark tint (linear RGB).
    pub bark_colour: [f32; 3],
    /// The plant's impostor, when it has one (drawn instead of bark and leaves below its size).
    pub impostor: Option<ImpostorDraw>,
}

fn stream<T: Pod>(device: &wgpu::Device, label: &str, data: &[T], usage: wgpu::BufferUsages) -> wgpu::Buffer {
    device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some(label),
        contents: bytemuck::cast_slice(data),
        usage,
    })
}

fn bark_buffers(device: &wgpu::Device, mesh: &CpuMesh) -> Option<BarkBuffers> {
    if mesh.indices.is_empty() {
        return None;
    }
    let v = wgpu::BufferUsages::VERTEX;
    let white;
    let colours = if mesh.colours.is_empty() {
        white = vec![[255u8; 4]; mesh.positions.len()];
        &white
    } else {
        &mesh.colours
    };
    let wind: Vec<[[f32; 4]; 4]> = (0..mesh.positions.len())
        .map(|i| {
            mesh.wind
                .get(i)
                .map_or([[0.0; 4]; 4], |w| [w.anchor_1, w.anchor_2, w.branch, w.params])
        })
        .collect();
    Some(BarkBuffers {
        streams: [
            stream(device, "bark positions", &mesh.positions, v),
            stream(device, "bark normals", &mesh.normals, v),
            stream(device, "bark tangents", &mesh.tangents, v),
            stream(device, "bark uvs", &mesh.uvs, v),
            stream(device, "bark colours", colours, v),
            stream(device, "bark wind", &wind, v),
        ],
        indices: stream(device, "bark indices", &mesh.indices, wgpu::BufferUsages::INDEX),
        index_count: mesh.indices.len() as u32,
    })
}

impl PlantDrawData {
    /// This plant drawn inside `other`'s box (near and far planes, ground, shadow fit), so
    /// images of two variants, or of the empty view, share everything but the plant.
    pub fn with_bounds_of(mut self, other: &PlantDrawData) -> Self {
        (self.lo_m, self.hi_m, self.centre_m, self.radius_m) = (other.lo_m, other.hi_m, other.centre_m, other.radius_m);
        self
    }

    /// Uploads `plant`, meshed from `preset` (its leaf, bark and LOD options).
    pub fn new(device: &wgpu::Device, plant: &PlantMesh, preset: &Preset) -> Self {
        let (leaves, lod) = (&preset.leaves, &preset.lod);
        let instances = leaf_instances(plant, leaves);
        let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
        let meshes = plant.lods.first().map(|l| [&l.bark, &l.leaves]);
        for mesh in meshes.into_iter().flatten() {
            if let Some((a, b)) = mesh.bounds() {
                lo = lo.min(Vec3::from(a));
                hi = hi.max(Vec3::from(b));
            }
        }
        for leaf in &instances {
            let c = Vec3::from(leaf.centre_m);
            let r = Vec3::from(leaf.half_length_m).length() + Vec3::from(leaf.half_width_m).length();
            lo = lo.min(c - Vec3::splat(r));
            hi = hi.max(c + Vec3::splat(r));
        }
        if !(lo.x <= hi.x) {
            (lo, hi) = (Vec3::splat(-0.5), Vec3::splat(0.5));
        }
        let (centre_m, radius_m) = ((lo + hi) * 0.5, ((hi - lo) * 0.5).length().max(1e-3));
        Self {
            id: NEXT_DRAW_ID.fetch_add(1, Ordering::Relaxed),
            bark: plant.lods.iter().map(|l| bark_buffers(device, &l.bark)).collect(),
            leaves: (!instances.is_empty())
                .then(|| stream(device, "leaf instances", &instances, wgpu::BufferUsages::VERTEX)),
            leaf_count: instances.len() as u32,
            leaf_areas_m2: instances
                .iter()
                .map(|l| 4.0 * Vec3::from(l.half_length_m).length() * Vec3::from(l.half_width_m).length())
                .collect(),
            leaf_centres_normals: instances
                .iter()
                .map(|l| {
                    // Corners c − l + w, c − l − w, c + l − w wind counter-clockwise about l × w.
                    let winding = Vec3::from(l.half_length_m).cross(Vec3::from(l.half_width_m));
                    [Vec3::from(l.centre_m), Vec3::from(l.normal), winding]
                })
                .collect(),
            lo_m: lo,
            hi_m: hi,
            centre_m,
            radius_m,
            extent_m: plant.extent_m,
            trunk_base_m: plant.trunk_base_m,
            lod: lod.clone(),
            level_heights_px: plant.lods.iter().map(|l| l.level.plant_height_px).collect(),
            leaf_material: leaves.clone(),
            bark_kind: preset.geometry.bark,
            bark_colour: preset.geometry.bark_colour,
            impostor: plant.impostor.as_ref().and_then(|i| {
                let decode = |png: &[u8]| image::load_from_memory(png).ok().map(|d| d.to_rgba8());
                Some(ImpostorDraw {
                    quads: bark_buffers(device, &i.mesh)?,
                    below_px: i.below_px,
                    views: i.layout.views.len(),
                    atlas: [decode(&i.albedo_png)?, decode(&i.normal_png)?],
                    group: std::sync::OnceLock::new(),
                })
            }),
        }
    }

    /// This plant without its impostor: every size drawn from the mesh levels (comparisons of
    /// the impostor against the mesh).
    pub fn without_impostor(mut self) -> Self {
        self.impostor = None;
        self
    }
}
