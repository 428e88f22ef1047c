//! Exporting many placed plants as one glTF file (a scene): each plant meshed and built into
//! its own document exactly as a single plant's export builds it ([`build_levels_document`]:
//! its levels of detail, materials and textures), then the documents merged into one — every
//! index shifted past the plants before it, the buffers laid end to end — under one node per
//! plant that carries its place (`translation`) and yaw (`rotation`). Texture images that are the
//! same bytes (plants of one species share their bark and leaf PNGs) are stored once.

use std::borrow::Cow;
use std::path::Path;
use std::time::Instant;

use glam::{Quat, Vec3};
use serde::Serialize;
use serde_json::{Value, json};

use super::document::build_levels_document;
use super::{Document, DocumentLevels, ExportError, ExportOptions, LodLayout, Origin, Provenance, stage_document};
use crate::model::mesh::plant::{PlantMesh, add_impostor, build_plant_mesh};
use crate::model::preset::{ImpostorKind, Preset};
use crate::model::skeleton::Skeleton;

/// One plant of a scene export.
#[derive(Clone, Copy, Debug)]
pub struct PlacedExport<'a> {
    /// Its node's name.
    pub name: &'a str,
    /// The grown skeleton (plant space).
    pub skeleton: &'a Skeleton,
    /// The preset it was grown and is meshed with.
    pub preset: &'a Preset,
    /// Its preset file and seed.
    pub origin: Origin<'a>,
    /// Its trunk base in the scene (m).
    pub translation_m: Vec3,
    /// Its rotation (a yaw about +Y).
    pub rotation: Quat,
}

/// What a scene export wrote.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SceneExportReport {
    /// The file written.
    pub out: String,
    /// Bytes written.
    pub bytes: u64,
    /// Triangles per level, finest first, for each plant.
    pub triangles_per_plant: Vec<Vec<usize>>,
    /// Texture images stored (after sharing identical ones).
    pub images: usize,
    /// Meshing time (s).
    pub mesh_secs: f64,
    /// Document building and writing time (s).
    pub export_secs: f64,
}

/// Meshes every plant for `options.view` and writes them as one file (`.glb` or `.gltf`), a node
/// per plant named by it, placed and turned, holding the plant's levels as its single export
/// would (`options.layout`: `msft` or `nodes`; `files` is refused, a scene is one file). Nothing
/// is written when a plant's mesh fails its sanity check.
pub fn export_scene(
    scene_name: &str,
    plants: &[PlacedExport<'_>],
    options: &ExportOptions<'_>,
    out: &Path,
) -> Result<SceneExportReport, ExportError> {
    let levels = match options.layout {
        LodLayout::Msft => DocumentLevels::Chain,
        LodLayout::Nodes => DocumentLevels::Nodes,
        LodLayout::Files => return Err(ExportError::SceneNeedsOneFile(out.to_path_buf())),
    };
    super::check_destination(out)?;
    let t0 = Instant::now();
    let mut meshes: Vec<PlantMesh> = Vec::with_capacity(plants.len());
    for p in plants {
        let mut plant = build_plant_mesh(p.skeleton, p.preset, p.origin.seed, options.view);
        match (p.preset.lod.impostor, options.impostor) {
            (ImpostorKind::Off, _) => {}
            (_, Some(baker)) => add_impostor(&mut plant, p.preset, options.view, baker).map_err(|message| {
                ExportError::ImpostorBake {
                    message,
                    path: out.to_path_buf(),
                }
            })?,
            (kind, None) => {
                return Err(ExportError::NoImpostorBaker {
                    kind,
                    path: out.to_path_buf(),
                });
            }
        }
        plant.sanity_check().map_err(|message| ExportError::Internal {
            message: format!("{}: {message}", p.name),
            path: out.to_path_buf(),
        })?;
        meshes.push(plant);
    }
    let mesh_secs = t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    let mut merged = Merged::default();
    for (p, plant) in plants.iter().zip(&meshes) {
        let provenance = Provenance {
            preset_name: p.preset.name.clone(),
            preset_file: p
                .origin
                .preset_file
                .and_then(Path::file_name)
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default(),
            seed: p.origin.seed.0,
        };
        let doc = build_levels_document(plant, p.preset, &provenance, options.encoding, levels);
        merged.add(doc, p, &provenance);
    }
    let images = merged.images.len();
    let doc = merged.finish(scene_name);
    let bytes = stage_document(&doc, out)?.commit()?;
    Ok(SceneExportReport {
        out: out.display().to_string(),
        bytes,
        triangles_per_plant: meshes.iter().map(PlantMesh::triangles_per_lod).collect(),
        images,
        mesh_secs,
        export_secs: t1.elapsed().as_secs_f64(),
    })
}

/// The scene's document as it is merged, plant by plant.
#[derive(Default)]
struct Merged {
    chunks: Vec<Cow<'static, [u8]>>,
    len: usize,
    nodes: Vec<Value>,
    roots: Vec<usize>,
    meshes: Vec<Value>,
    materials: Vec<Value>,
    textures: Vec<Value>,
    images: Vec<Value>,
    samplers: Vec<Value>,
    views: Vec<Value>,
    accessors: Vec<Value>,
    used: Vec<String>,
    required: Vec<String>,
    /// Each stored image's bytes and its view, to share identical ones.
    image_bytes: Vec<(Vec<u8>, usize)>,
}

/// The entries of array `key` of `json` (none when it has none).
fn list(json: &Value, key: &str) -> Vec<Value> {
    json.get(key).and_then(Value::as_array).cloned().unwrap_or_default()
}

/// Adds `by` to the index at `v[key]`, when there is one.
fn shift(v: &mut Value, key: &str, by: usize) {
    if let Some(i) = v.get(key).and_then(Value::as_u64) {
        v[key] = json!(i as usize + by);
    }
}

/// Shifts every texture reference (`{"index": i}` under a key ending in `Texture`) in a material.
fn shift_textures(v: &mut Value, by: usize) {
    if let Value::Object(map) = v {
        for (key, child) in map.iter_mut() {
            if key.ends_with("Texture") {
                shift(child, "index", by);
            } else {
                shift_textures(child, by);
            }
        }
    }
}

impl Merged {
    /// Appends `bytes` as a new buffer view (4-byte aligned), copying `template`'s stride and
    /// target; returns its index.
    fn view(&mut self, bytes: &[u8], template: &Value) -> usize {
        let pad = self.len.next_multiple_of(4) - self.len;
        if pad > 0 {
            self.chunks.push(Cow::Owned(vec![0; pad]));
            self.len += pad;
        }
        let mut v = json!({ "buffer": 0, "byteOffset": self.len, "byteLength": bytes.len() });
        for key in ["byteStride", "target"] {
            if let Some(x) = template.get(key) {
                v[key] = x.clone();
            }
        }
        self.len += bytes.len();
        self.chunks.push(Cow::Owned(bytes.to_vec()));
        self.views.push(v);
        self.views.len() - 1
    }

    /// Merges one plant's document under a node placing it.
    fn add(&mut self, doc: Document<'_>, p: &PlacedExport<'_>, provenance: &Provenance) {
        let bin: Vec<u8> = doc.chunks.concat();
        let json = &doc.json;
        let views = list(json, "bufferViews");
        let images = list(json, "images");
        let range = |v: &Value| {
            let at = v["byteOffset"].as_u64().unwrap_or(0) as usize;
            at..at + v["byteLength"].as_u64().unwrap_or(0) as usize
        };
        // Images first: one already stored (the same bytes) is shared, its view not copied.
        let mut view_map: Vec<Option<usize>> = vec![None; views.len()];
        let mut image_map = Vec::with_capacity(images.len());
        for image in &images {
            let view = image["bufferView"].as_u64().unwrap_or(0) as usize;
            let bytes = &bin[range(&views[view])];
            let stored = self.image_bytes.iter().position(|(b, _)| b[..] == *bytes);
            match stored {
                Some(k) => {
                    view_map[view] = Some(self.image_bytes[k].1);
                    image_map.push(k);
                }
                None => {
                    let merged_view = self.view(bytes, &views[view]);
                    view_map[view] = Some(merged_view);
                    let mut image = image.clone();
                    image["bufferView"] = json!(merged_view);
                    self.images.push(image);
                    self.image_bytes.push((bytes.to_vec(), merged_view));
                    image_map.push(self.images.len() - 1);
                }
            }
        }
        for (j, v) in views.iter().enumerate() {
            if view_map[j].is_none() {
                view_map[j] = Some(self.view(&bin[range(v)], v));
            }
        }
        let at_view = |v: &Value| view_map[v.as_u64().unwrap_or(0) as usize].unwrap_or(0);
        let accessors_off = self.accessors.len();
        for mut a in list(json, "accessors") {
            a["bufferView"] = json!(at_view(&a["bufferView"]));
            self.accessors.push(a);
        }
        let (materials_off, textures_off, samplers_off) =
            (self.materials.len(), self.textures.len(), self.samplers.len());
        for mut m in list(json, "materials") {
            shift_textures(&mut m, textures_off);
            self.materials.push(m);
        }
        for mut t in list(json, "textures") {
            t["source"] = json!(image_map[t["source"].as_u64().unwrap_or(0) as usize]);
            shift(&mut t, "sampler", samplers_off);
            self.textures.push(t);
        }
        self.samplers.extend(list(json, "samplers"));
        let meshes_off = self.meshes.len();
        for mut m in list(json, "meshes") {
            if let Some(prims) = m["primitives"].as_array_mut() {
                for prim in prims {
                    if let Some(attrs) = prim["attributes"].as_object_mut() {
                        for a in attrs.values_mut() {
                            *a = json!(a.as_u64().unwrap_or(0) as usize + accessors_off);
                        }
                    }
                    shift(prim, "indices", accessors_off);
                    shift(prim, "material", materials_off);
                }
            }
            self.meshes.push(m);
        }
        let nodes_off = self.nodes.len();
        let shifted = |ids: &Value| -> Value {
            ids.as_array()
                .map(|a| {
                    a.iter()
                        .map(|i| json!(i.as_u64().unwrap_or(0) as usize + nodes_off))
                        .collect()
                })
                .unwrap_or_default()
        };
        for mut n in list(json, "nodes") {
            shift(&mut n, "mesh", meshes_off);
            if n.get("children").is_some() {
                n["children"] = shifted(&n["children"]);
            }
            if let Some(ids) = n.pointer("/extensions/MSFT_lod/ids").cloned() {
                n["extensions"]["MSFT_lod"]["ids"] = shifted(&ids);
            }
            self.nodes.push(n);
        }
        let children = shifted(&json["scenes"][0]["nodes"]);
        let r = p.rotation;
        let mut node = json!({
            "name": p.name,
            "children": children,
            "extras": {
                "preset": provenance.preset_name,
                "preset_file": provenance.preset_file,
                "seed": provenance.seed,
                "seed_text": provenance.seed.to_string(),
            }
        });
        if p.translation_m != Vec3::ZERO {
            node["translation"] = json!(p.translation_m.to_array());
        }
        if r != Quat::IDENTITY {
            node["rotation"] = json!([r.x, r.y, r.z, r.w]);
        }
        self.nodes.push(node);
        self.roots.push(self.nodes.len() - 1);
        for (key, into) in [
            ("extensionsUsed", &mut self.used),
            ("extensionsRequired", &mut self.required),
        ] {
            for e in list(json, key) {
                if let Some(e) = e.as_str()
                    && !into.iter().any(|u| u == e)
                {
                    into.push(e.to_string());
                }
            }
        }
    }

    /// The scene's document.
    fn finish(self, scene_name: &str) -> Document<'static> {
        let mut json = json!({
            "asset": {
                "version": "2.0",
                "generator": format!("Sylva {}", env!("CARGO_PKG_VERSION")),
                "extras": {
                    "scene": scene_name,
                    "plants": self.roots.len(),
                    "sylva_version": env!("CARGO_PKG_VERSION"),
                    "units": "metres, Y up",
                    "lod_screen_coverage": "MSFT_screencoverage values are fractions of the screen height",
                    "leaf_order": "leaf quads are stored in a shuffled order; any prefix is a fair sample",
                }
            },
            "scene": 0,
            "scenes": [{ "name": scene_name, "nodes": self.roots }],
            "nodes": self.nodes,
        });
        let mut chunks = self.chunks;
        let pad = self.len.next_multiple_of(4) - self.len;
        if pad > 0 {
            chunks.push(Cow::Owned(vec![0; pad]));
        }
        let len = self.len + pad;
        if len > 0 {
            json["buffers"] = json!([{ "byteLength": len }]);
        }
        let strings = |v: Vec<String>| v.into_iter().map(Value::from).collect::<Vec<_>>();
        for (key, list) in [
            ("extensionsUsed", strings(self.used)),
            ("extensionsRequired", strings(self.required)),
            ("meshes", self.meshes),
            ("materials", self.materials),
            ("textures", self.textures),
            ("samplers", self.samplers),
            ("images", self.images),
            ("bufferViews", self.views),
            ("accessors", self.accessors),
        ] {
            if !list.is_empty() {
                json[key] = Value::Array(list);
            }
        }
        Document {
            json,
            chunks,
            quantization: None,
        }
    }
}
