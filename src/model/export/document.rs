//! The glTF 2.0 document for a meshed plant: JSON plus one binary buffer.
//!
//! Layout: per level, bark (POSITION, NORMAL, TANGENT, TEXCOORD_0, indices) and leaves
//! (POSITION, NORMAL, TEXCOORD_0, indices, and COLOR_0 when leaf colours vary), each with the
//! `_WIND_*` attributes when the mesh carries wind data (docs/wind.md), then the PNG
//! textures of the preset's bark kind and leaf shape. Every view starts on a
//! 4-byte boundary. In the default [`DocumentLevels::Chain`] the top level's node is the only one
//! in the scene; it names the coarser levels' nodes in `MSFT_lod.ids` and carries switch hints in
//! `extras.MSFT_screencoverage` (fraction of the screen height; one value per level, the last 0 =
//! never culled). An impostor ([`crate::model::mesh::impostor`]) is the last level: its quads (f32
//! attributes in every encoding), its atlas PNGs and an alpha-tested, double-sided material.
//! [`DocumentLevels::Nodes`] puts every level's node in the scene under a parent,
//! each with its `extras.lod_screen_coverage`; [`DocumentLevels::One`] writes one level alone.
//!
//! With [`VertexEncoding::Quantized`] the attributes are integers (`KHR_mesh_quantization`, see
//! [`super::quantize`]): the same views in the same order, each level's node carrying the
//! position grid as `scale` and `translation`, and the bark textures a `KHR_texture_transform`.

use std::borrow::Cow;

use serde_json::{Value, json};

use super::quantize::{
    NORMAL_STRIDE_BYTES, POSITION_STRIDE_BYTES, PlantGrids, PositionGrid, QuantizationReport, UvGrid, VertexEncoding,
    encode_normals, encode_tangents,
};
use crate::model::mesh::CpuMesh;
use crate::model::mesh::impostor::Impostor;
use crate::model::mesh::plant::PlantMesh;
use crate::model::preset::{LeafOptions, Preset};
use crate::model::textures::{bark_file_names, bark_pngs, leaf_albedo_png, leaf_file_name};
use crate::model::wind::WindStreams;

/// glTF `ARRAY_BUFFER` and `ELEMENT_ARRAY_BUFFER` buffer-view targets.
const ARRAY_BUFFER: u32 = 34962;
const ELEMENT_ARRAY_BUFFER: u32 = 34963;
/// Component types.
const FLOAT: u32 = 5126;
const BYTE: u32 = 5120;
const UNSIGNED_BYTE: u32 = 5121;
const SHORT: u32 = 5122;
const UNSIGNED_SHORT: u32 = 5123;
const UNSIGNED_INT: u32 = 5125;
/// Sampler filters and wraps.
const LINEAR: u32 = 9729;
const LINEAR_MIPMAP_LINEAR: u32 = 9987;
const REPEAT: u32 = 10497;
const CLAMP_TO_EDGE: u32 = 33071;

/// Where a plant came from, written to `asset.extras`.
#[derive(Clone, Debug, PartialEq)]
pub struct Provenance {
    /// Preset name.
    pub preset_name: String,
    /// Preset file name without its folder (so the bytes do not depend on how the path was
    /// typed; may be empty).
    pub preset_file: String,
    /// The seed it was grown with.
    pub seed: u64,
}

/// A glTF document: its JSON and its binary buffer (the GLB BIN chunk or the .bin file).
///
/// The buffer is kept as a list of byte runs borrowed from the meshes (and the embedded
/// textures), so writing it copies the data once, straight into the file.
pub struct Document<'a> {
    /// The JSON root.
    pub json: Value,
    /// The buffer, in order: mesh arrays, zero padding to 4 bytes, textures.
    pub chunks: Vec<Cow<'a, [u8]>>,
    /// The grids a quantised document chose (`None` for float attributes).
    pub quantization: Option<QuantizationReport>,
}

impl Document<'_> {
    /// Total buffer length (a multiple of 4).
    pub fn bin_len(&self) -> usize {
        self.chunks.iter().map(|c| c.len()).sum()
    }
}

/// Accumulates buffer views and accessors over one binary buffer.
struct Builder<'a> {
    chunks: Vec<Cow<'a, [u8]>>,
    len: usize,
    views: Vec<Value>,
    accessors: Vec<Value>,
}

const ZEROS: [u8; 4] = [0; 4];

impl<'a> Builder<'a> {
    /// Pads the buffer to a 4-byte boundary.
    fn align(&mut self) {
        let pad = self.len.next_multiple_of(4) - self.len;
        if pad > 0 {
            self.chunks.push(Cow::Borrowed(&ZEROS[..pad]));
            self.len += pad;
        }
    }

    fn view(&mut self, bytes: Cow<'a, [u8]>, target: Option<u32>) -> usize {
        self.align();
        let mut v = json!({ "buffer": 0, "byteOffset": self.len, "byteLength": bytes.len() });
        if let Some(t) = target {
            v["target"] = json!(t);
        }
        self.len += bytes.len();
        self.chunks.push(bytes);
        self.views.push(v);
        self.views.len() - 1
    }

    /// A float vector accessor (`N` components).
    fn floats<const N: usize>(&mut self, data: &'a [[f32; N]], kind: &str) -> usize {
        let view = self.view(le_bytes(data), Some(ARRAY_BUFFER));
        self.accessors
            .push(json!({ "bufferView": view, "componentType": FLOAT, "count": data.len(), "type": kind }));
        self.accessors.len() - 1
    }

    /// An integer vector accessor over `bytes` (`count` elements of `component`, each `stride`
    /// bytes apart when padded to glTF's 4-byte alignment).
    fn integers(
        &mut self,
        bytes: Vec<u8>,
        count: usize,
        stride: Option<usize>,
        (component, normalized): (u32, bool),
        kind: &str,
    ) -> usize {
        let view = self.view(Cow::Owned(bytes), Some(ARRAY_BUFFER));
        if let Some(stride) = stride {
            self.views[view]["byteStride"] = json!(stride);
        }
        let mut accessor = json!({ "bufferView": view, "componentType": component, "count": count, "type": kind });
        if normalized {
            accessor["normalized"] = json!(true);
        }
        self.accessors.push(accessor);
        self.accessors.len() - 1
    }

    /// POSITION: on `grid` (i16, min/max the integers written), or f32 without one (min/max
    /// of the f32 data written).
    fn positions(&mut self, mesh: &'a CpuMesh, grid: Option<PositionGrid>) -> usize {
        let Some(grid) = grid else {
            let position = self.floats(&mesh.positions, "VEC3");
            if let Some((lo, hi)) = mesh.bounds() {
                self.accessors[position]["min"] = json!(lo.to_vec());
                self.accessors[position]["max"] = json!(hi.to_vec());
            }
            return position;
        };
        let (bytes, lo, hi) = grid.encode(&mesh.positions);
        let count = mesh.positions.len();
        let position = self.integers(bytes, count, Some(POSITION_STRIDE_BYTES), (SHORT, false), "VEC3");
        self.accessors[position]["min"] = json!(lo.to_vec());
        self.accessors[position]["max"] = json!(hi.to_vec());
        position
    }

    /// A normalised unsigned-byte VEC4 accessor (COLOR_0).
    fn colours(&mut self, data: &'a [[u8; 4]]) -> usize {
        let count = data.len();
        let view = self.view(Cow::Borrowed(data.as_flattened()), Some(ARRAY_BUFFER));
        self.accessors.push(json!({
            "bufferView": view, "componentType": UNSIGNED_BYTE, "normalized": true, "count": count, "type": "VEC4"
        }));
        self.accessors.len() - 1
    }

    fn indices(&mut self, data: &'a [u32]) -> usize {
        let view = self.view(le_bytes(data), Some(ELEMENT_ARRAY_BUFFER));
        self.accessors.push(json!({
            "bufferView": view, "componentType": UNSIGNED_INT, "count": data.len(), "type": "SCALAR"
        }));
        self.accessors.len() - 1
    }

    /// A primitive for `mesh` with `material`, or `None` for an empty mesh.
    fn primitive(&mut self, mesh: &'a CpuMesh, material: usize, layout: Layout) -> Option<Value> {
        if mesh.indices.is_empty() {
            return None;
        }
        let mut attributes = match layout {
            Layout::Float => json!({
                "POSITION": self.positions(mesh, None),
                "NORMAL": self.floats(&mesh.normals, "VEC3"),
            }),
            Layout::Quantized { position, .. } => json!({
                "POSITION": self.positions(mesh, position),
                "NORMAL": self.integers(
                    encode_normals(&mesh.normals),
                    mesh.normals.len(),
                    Some(NORMAL_STRIDE_BYTES),
                    (BYTE, true),
                    "VEC3",
                ),
            }),
        };
        if !mesh.tangents.is_empty() {
            attributes["TANGENT"] = json!(match layout {
                Layout::Float => self.floats(&mesh.tangents, "VEC4"),
                Layout::Quantized { .. } => {
                    self.integers(
                        encode_tangents(&mesh.tangents),
                        mesh.tangents.len(),
                        None,
                        (BYTE, true),
                        "VEC4",
                    )
                }
            });
        }
        attributes["TEXCOORD_0"] = json!(match layout {
            Layout::Quantized { uv: Some(grid), .. } => self.integers(
                grid.encode(&mesh.uvs),
                mesh.uvs.len(),
                None,
                (UNSIGNED_SHORT, grid.normalized()),
                "VEC2"
            ),
            _ => self.floats(&mesh.uvs, "VEC2"),
        });
        if !mesh.colours.is_empty() {
            attributes["COLOR_0"] = json!(self.colours(&mesh.colours));
        }
        // Wind data stays f32 in every encoding (plant metres: docs/wind.md).
        if !mesh.wind.is_empty() {
            for (name, stream) in WindStreams::ATTRIBUTES.into_iter().zip(mesh.wind.streams()) {
                attributes[name] = json!(self.floats(stream, "VEC4"));
            }
        }
        Some(
            json!({ "attributes": attributes, "indices": self.indices(&mesh.indices), "material": material, "mode": 4 }),
        )
    }
}

/// How one primitive's attributes are written.
#[derive(Clone, Copy)]
enum Layout {
    /// f32 everywhere.
    Float,
    /// Integers (`KHR_mesh_quantization`); a grid of `None` keeps that attribute f32.
    Quantized {
        /// The plant's position grid.
        position: Option<PositionGrid>,
        /// This material's UV grid.
        uv: Option<UvGrid>,
    },
}

/// A material's reference to texture `index`, with the `KHR_texture_transform` that undoes
/// the material's UV grid when it has one.
fn texture_info(index: usize, uv: Option<UvGrid>) -> Value {
    let mut info = json!({ "index": index });
    if let Some((offset, scale)) = uv.and_then(|g| g.transform()) {
        info["extensions"] = json!({ "KHR_texture_transform": { "offset": offset, "scale": scale } });
    }
    info
}

/// The little-endian bytes of plain numeric data (glTF is little-endian): borrowed as is on
/// little-endian machines, converted on others.
fn le_bytes<T: bytemuck::Pod>(data: &[T]) -> Cow<'_, [u8]> {
    let bytes: &[u8] = bytemuck::cast_slice(data);
    if cfg!(target_endian = "little") {
        Cow::Borrowed(bytes)
    } else {
        // Every element type written here is built from 4-byte words.
        Cow::Owned(bytes.chunks_exact(4).flat_map(|w| [w[3], w[2], w[1], w[0]]).collect())
    }
}

/// A texture's name in the document: its file name in `assets/` without the extension.
fn texture_name(file: &str) -> &str {
    file.strip_suffix(".png").unwrap_or(file)
}

/// Builds the document for `plant`, meshed from `preset` (whose materials it writes), with f32
/// attributes.
pub fn build_document<'a>(plant: &'a PlantMesh, preset: &Preset, provenance: &Provenance) -> Document<'a> {
    build_encoded_document(plant, preset, provenance, VertexEncoding::Float)
}

/// [`build_document`] with the attributes stored as `encoding` says.
pub fn build_encoded_document<'a>(
    plant: &'a PlantMesh,
    preset: &Preset,
    provenance: &Provenance,
    encoding: VertexEncoding,
) -> Document<'a> {
    build_levels_document(plant, preset, provenance, encoding, DocumentLevels::Chain)
}

/// Which levels of a plant a document holds, and how its scene shows them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DocumentLevels {
    /// Every level; the finest alone in the scene, naming the others in `MSFT_lod`.
    Chain,
    /// Every level, each a node `<name>_LOD<k>` under one parent node in the scene.
    Nodes,
    /// Level `k` alone, its node in the scene.
    One(usize),
}

/// The document of `levels` of `plant`, with the attributes stored as `encoding` says.
pub fn build_levels_document<'a>(
    plant: &'a PlantMesh,
    preset: &Preset,
    provenance: &Provenance,
    encoding: VertexEncoding,
    levels: DocumentLevels,
) -> Document<'a> {
    // Level `lods.len()` is the impostor, when the plant has one.
    let (lods, impostor) = match levels {
        DocumentLevels::One(k) if k >= plant.lods.len() => (&plant.lods[..0], plant.impostor.as_ref()),
        DocumentLevels::One(k) => (&plant.lods[k..=k], None),
        DocumentLevels::Chain | DocumentLevels::Nodes => (&plant.lods[..], plant.impostor.as_ref()),
    };
    let (leaves, geometry) = (&preset.leaves, &preset.geometry);
    let mut b = Builder {
        chunks: Vec::new(),
        len: 0,
        views: Vec::new(),
        accessors: Vec::new(),
    };
    // Only what some level uses is written: a leafless plant has no leaf material, texture or
    // transmission extension (each would be an unused object).
    let has_bark = lods.iter().any(|l| !l.bark.indices.is_empty());
    let has_leaves = lods.iter().any(|l| !l.leaves.indices.is_empty());
    let bark_material = 0;
    let leaf_material = has_bark as usize;
    // A plant with nothing to draw has nothing to quantise: its file stays plain glTF.
    let grids =
        (encoding == VertexEncoding::Quantized && (has_bark || has_leaves)).then(|| PlantGrids::for_export(plant));
    let (bark_layout, leaf_layout) = match grids {
        None => (Layout::Float, Layout::Float),
        Some(g) => (
            Layout::Quantized {
                position: g.position,
                uv: g.bark_uv,
            },
            Layout::Quantized {
                position: g.position,
                uv: g.leaf_uv,
            },
        ),
    };
    let mut meshes = Vec::new();
    let mut nodes = Vec::new();
    for lod in lods {
        // Vertex colours (the bark's thick-bark tint, each leaf's colour) are COLOR_0, which glTF
        // multiplies into the base colour.
        let bark = b.primitive(&lod.bark, bark_material, bark_layout);
        let cards = b.primitive(&lod.leaves, leaf_material, leaf_layout);
        let primitives: Vec<Value> = [bark, cards].into_iter().flatten().collect();
        let name = format!("{}_LOD{}", provenance.preset_name, lod.level.index);
        let mut node = json!({ "name": name });
        // Every level on the same grid, so any level shows right under any level's transform.
        if let Some(grid) = grids.and_then(|g| g.position) {
            node["translation"] = json!(grid.offset_m);
            node["scale"] = json!([grid.step_m, grid.step_m, grid.step_m]);
        }
        if !primitives.is_empty() {
            meshes.push(json!({ "name": name, "primitives": primitives }));
            node["mesh"] = json!(meshes.len() - 1);
        }
        nodes.push(node);
    }
    let impostor_index = has_bark as usize + has_leaves as usize;
    if let Some(imp) = impostor {
        let name = format!("{}_LOD{}", provenance.preset_name, plant.lods.len());
        nodes.push(impostor_node(&mut b, &mut meshes, imp, impostor_index, name));
    }
    let (mut materials, mut textures, mut images, mut samplers) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let mut texture = |b: &mut Builder<'a>, name: &str, png: &'a [u8], sampler: usize| {
        let view = b.view(Cow::Borrowed(png), None);
        images.push(json!({ "name": name, "bufferView": view, "mimeType": "image/png" }));
        textures.push(json!({ "name": name, "source": images.len() - 1, "sampler": sampler }));
        textures.len() - 1
    };
    let mut used = Vec::new();
    let bark_uv = grids.and_then(|g| g.bark_uv);
    let leaf_uv = grids.and_then(|g| g.leaf_uv);
    if has_bark {
        samplers
            .push(json!({ "magFilter": LINEAR, "minFilter": LINEAR_MIPMAP_LINEAR, "wrapS": REPEAT, "wrapT": REPEAT }));
        let sampler = samplers.len() - 1;
        let (albedo_png, normal_png) = bark_pngs(geometry.bark);
        let (albedo_name, normal_name) = bark_file_names(geometry.bark);
        let albedo = texture(&mut b, texture_name(albedo_name), albedo_png, sampler);
        let normal = texture(&mut b, texture_name(normal_name), normal_png, sampler);
        let mut material = json!({
            "name": "bark",
            "pbrMetallicRoughness": {
                "baseColorTexture": texture_info(albedo, bark_uv),
                "metallicFactor": 0.0,
                "roughnessFactor": 0.9
            },
            "normalTexture": texture_info(normal, bark_uv)
        });
        // glTF's default factor is white: an untinted bark writes none, as before tints existed.
        if geometry.bark_colour != [1.0; 3] {
            let [r, g, bl] = geometry.bark_colour;
            material["pbrMetallicRoughness"]["baseColorFactor"] = json!([r, g, bl, 1.0]);
        }
        materials.push(material);
    }
    if has_leaves {
        samplers.push(json!({
            "magFilter": LINEAR, "minFilter": LINEAR_MIPMAP_LINEAR, "wrapS": CLAMP_TO_EDGE, "wrapT": CLAMP_TO_EDGE
        }));
        let sampler = samplers.len() - 1;
        let name = texture_name(leaf_file_name(leaves.shape));
        let albedo = texture(&mut b, name, leaf_albedo_png(leaves.shape), sampler);
        let [r, g, bl] = leaves.colour;
        materials.push(json!({
            "name": "leaf",
            "pbrMetallicRoughness": {
                "baseColorTexture": texture_info(albedo, leaf_uv),
                "baseColorFactor": [r, g, bl, 1.0],
                "metallicFactor": 0.0,
                "roughnessFactor": 0.6
            },
            "alphaMode": "MASK",
            "alphaCutoff": leaves.alpha_cutoff,
            "doubleSided": true,
            "extensions": {
                "KHR_materials_diffuse_transmission": {
                    "diffuseTransmissionFactor": leaves.transmission,
                    "diffuseTransmissionColorFactor": leaves.transmission_colour
                }
            }
        }));
        used.push("KHR_materials_diffuse_transmission");
    }
    if let Some(imp) = impostor {
        samplers.push(json!({
            "magFilter": LINEAR, "minFilter": LINEAR_MIPMAP_LINEAR, "wrapS": CLAMP_TO_EDGE, "wrapT": CLAMP_TO_EDGE
        }));
        let sampler = samplers.len() - 1;
        let albedo = texture(&mut b, "impostor_albedo", &imp.albedo_png, sampler);
        let normal = texture(&mut b, "impostor_normal", &imp.normal_png, sampler);
        let leafy = !plant.leaves.is_empty();
        materials.push(impostor_material(albedo, normal, leafy.then_some(leaves)));
        if leafy && !used.contains(&"KHR_materials_diffuse_transmission") {
            used.push("KHR_materials_diffuse_transmission");
        }
    }
    b.align();
    let coverage: Vec<f32> = lods
        .iter()
        .map(|l| l.level.screen_coverage)
        .chain(impostor.map(|_| 0.0))
        .collect();
    let scene_nodes = match levels {
        DocumentLevels::Chain => {
            if nodes.len() > 1 {
                let ids: Vec<usize> = (1..nodes.len()).collect();
                nodes[0]["extensions"] = json!({ "MSFT_lod": { "ids": ids } });
                nodes[0]["extras"] = json!({ "MSFT_screencoverage": coverage });
                used.push("MSFT_lod");
            }
            vec![0]
        }
        DocumentLevels::Nodes => {
            // Each level says when to leave it, in the terms an LOD group uses: the screen
            // height fraction below which the next level takes over.
            for (node, c) in nodes.iter_mut().zip(&coverage) {
                node["extras"] = json!({ "lod_screen_coverage": c });
            }
            let children: Vec<usize> = (0..nodes.len()).collect();
            nodes.push(json!({ "name": provenance.preset_name, "children": children }));
            vec![nodes.len() - 1]
        }
        DocumentLevels::One(_) => vec![0],
    };
    // Without these a viewer would misplace the vertices or stretch the bark: required.
    let mut required = Vec::new();
    if grids.is_some() {
        required.push("KHR_mesh_quantization");
    }
    let transforms = [(has_bark, bark_uv), (has_leaves, leaf_uv)];
    if transforms
        .iter()
        .any(|(used, uv)| *used && uv.is_some_and(|g| g.transform().is_some()))
    {
        required.push("KHR_texture_transform");
    }
    used.extend(&required);
    let mut json = json!({
        "asset": {
            "version": "2.0",
            "generator": format!("Sylva {}", env!("CARGO_PKG_VERSION")),
            "extras": {
                "preset": provenance.preset_name,
                "preset_file": provenance.preset_file,
                "seed": provenance.seed,
                // JavaScript numbers lose seeds above 2^53; the text keeps every digit.
                "seed_text": provenance.seed.to_string(),
                "sylva_version": env!("CARGO_PKG_VERSION"),
                "units": "metres, Y up",
                "lod_screen_coverage": "MSFT_screencoverage values are fractions of the screen height",
                "leaf_order": "leaf quads are stored in a shuffled order; any prefix is a fair sample",
            }
        },
        "scene": 0,
        "scenes": [{ "name": provenance.preset_name, "nodes": scene_nodes }],
        "nodes": nodes,
    });
    // A buffer must have at least one byte: a plant with nothing left to draw has none.
    if b.len > 0 {
        json["buffers"] = json!([{ "byteLength": b.len }]);
    }
    // glTF forbids empty top-level arrays: write each only when it has entries.
    for (key, list) in [
        ("extensionsUsed", used.into_iter().map(Value::from).collect()),
        ("extensionsRequired", required.into_iter().map(Value::from).collect()),
        ("meshes", meshes),
        ("materials", materials),
        ("textures", textures),
        ("samplers", samplers),
        ("images", images),
        ("bufferViews", b.views),
        ("accessors", b.accessors),
    ] {
        if !list.is_empty() {
            json[key] = Value::Array(list);
        }
    }
    Document {
        json,
        chunks: b.chunks,
        quantization: grids.map(|g| g.report()),
    }
}

/// The impostor level's node, its mesh (f32 attributes whatever the encoding: four quads) added
/// to `meshes`, drawn with material `material`.
fn impostor_node<'a>(
    b: &mut Builder<'a>,
    meshes: &mut Vec<Value>,
    impostor: &'a Impostor,
    material: usize,
    name: String,
) -> Value {
    let mut node = json!({ "name": name });
    if let Some(primitive) = b.primitive(&impostor.mesh, material, Layout::Float) {
        meshes.push(json!({ "name": name, "primitives": [primitive] }));
        node["mesh"] = json!(meshes.len() - 1);
    }
    node
}

/// The impostor's material: the atlas's albedo and normals, alpha-tested coverage, both sides
/// drawn, and the leaves' diffuse transmission when the plant has leaves, weighted per texel by
/// the normal texture's alpha (the texel's leaf share: bark transmits nothing).
fn impostor_material(albedo: usize, normal: usize, leaves: Option<&LeafOptions>) -> Value {
    let mut material = json!({
        "name": "impostor",
        "pbrMetallicRoughness": {
            "baseColorTexture": { "index": albedo },
            "metallicFactor": 0.0,
            "roughnessFactor": 0.7
        },
        "normalTexture": { "index": normal },
        "alphaMode": "MASK",
        "alphaCutoff": 0.5,
        "doubleSided": true
    });
    if let Some(leaves) = leaves {
        material["extensions"] = json!({
            "KHR_materials_diffuse_transmission": {
                "diffuseTransmissionFactor": leaves.transmission,
                "diffuseTransmissionTexture": { "index": normal },
                "diffuseTransmissionColorFactor": leaves.transmission_colour
            }
        });
    }
    material
}
