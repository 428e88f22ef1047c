//! Exporting many placed plants as one glTF file (a scene): each plant meshed and built into
//! its own document exactly as a single plant's export builds it ([`build_levels_document`]:
//! its levels of detail, materials and textures), then merged into one — every index shifted
//! past the plants before it, the buffers laid end to end — under one node per plant that
//! carries its place (`translation`) and yaw (`rotation`). Texture images that are the same
//! bytes (plants of one species share their bark and leaf PNGs) are stored once.
//!
//! The merge streams: each plant is meshed, its buffer written straight to a temporary file
//! and its mesh dropped before the next is meshed, so memory holds one plant's mesh and the
//! scene's JSON, never the scene's buffer. A `.glb` then writes its head and copies that file
//! after it (file to file, by the OS); a `.gltf`'s `.bin` is that file.
//!
//! A scene of variants ([`export_instanced_scene`]) writes each variant's meshes once: its
//! instances as one node per level mesh with `EXT_mesh_gpu_instancing` (TRANSLATION, ROTATION,
//! SCALE accessors, a level's own node transform folded into them), or as plain nodes per plant
//! that name the variant's meshes.

use std::borrow::Cow;
use std::path::Path;
use std::time::Instant;

use glam::{Quat, Vec3};
use serde::Serialize;
use serde_json::{Value, json};

use super::document::build_levels_document;
use super::glb::glb_head_of;
use super::{
    Document, DocumentLevels, ExportError, ExportOptions, Format, GLB_MAX_BYTES, LodLayout, Origin, Provenance,
    StagedDocument, io_error,
};
use crate::model::atomic_write::StagedWriter;
use crate::model::environment::volume::Shape;
use crate::model::lod::ViewSpec;
use crate::model::mesh::plant::{PlantMesh, add_impostor, build_plant_mesh_with};
use crate::model::mesh::solids::obstacles_as_plant;
use crate::model::preset::{ImpostorKind, Preset};
use crate::model::scene::ScenePlant;
use crate::model::seed::Seed;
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
    /// The view it is meshed for, in place of the options' (a scene camera's view of this
    /// plant: its distance, the screen); `None`: the options' view.
    pub view: Option<ViewSpec>,
}

impl<'a> PlacedExport<'a> {
    /// Scene plant `p`, grown as `skeleton` from `seed`, as the scene export takes it: named by
    /// its label, at its place, meshed for `view` (`None`: the export options' view).
    pub fn of_scene_plant(p: &'a ScenePlant, skeleton: &'a Skeleton, seed: Seed, view: Option<ViewSpec>) -> Self {
        let placement = p.placement();
        Self {
            name: &p.label,
            skeleton,
            preset: &p.preset,
            origin: Origin {
                preset_file: Some(&p.preset_file),
                seed,
            },
            translation_m: placement.translation_m,
            rotation: placement.rotation(),
            view,
        }
    }
}

/// One variant of a scene of variants: a plant grown once and drawn at many places.
#[derive(Clone, Copy, Debug)]
pub struct VariantExport<'a> {
    /// Its node's name.
    pub name: &'a str,
    /// The grown skeleton (plant space).
    pub skeleton: &'a Skeleton,
    /// The preset it was grown and is meshed with.
    pub preset: &'a Preset,
    /// Its preset file and seed.
    pub origin: Origin<'a>,
    /// The view it is meshed for, in place of the options' (with a scene camera: that of its
    /// nearest instance, the closest it is seen from); `None`: the options' view.
    pub view: Option<ViewSpec>,
}

/// One place a variant stands in a scene of variants.
#[derive(Clone, Copy, Debug)]
pub struct InstanceExport<'a> {
    /// Its name (the node's, without instancing).
    pub name: &'a str,
    /// Which variant (an index into the variants).
    pub variant: usize,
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
    /// For each plant, one line per level: what it leaves out against full detail (as a single
    /// plant's export report says).
    pub left_out_per_plant: Vec<Vec<String>>,
    /// Texture images stored (after sharing identical ones).
    pub images: usize,
    /// Meshes written (glTF meshes: one per level of each plant, or of each variant).
    pub meshes: usize,
    /// For a scene of variants: how many plants each variant stands for, in variant order
    /// (empty for plants grown together).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub instances_per_variant: Vec<usize>,
    /// For a scene of variants: whether they are drawn with `EXT_mesh_gpu_instancing`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub instancing: Option<bool>,
    /// Meshing time (s).
    pub mesh_secs: f64,
    /// Document building and writing time (s).
    pub export_secs: f64,
}

/// The document levels `options.layout` asks of a scene (one file: not `files`).
fn scene_levels(options: &ExportOptions<'_>, out: &Path) -> Result<DocumentLevels, ExportError> {
    match options.layout {
        LodLayout::Msft => Ok(DocumentLevels::Chain),
        LodLayout::Nodes => Ok(DocumentLevels::Nodes),
        LodLayout::Files => Err(ExportError::SceneNeedsOneFile(out.to_path_buf())),
    }
}

/// One plant (or variant) of a scene export, before it is placed.
struct OnePlant<'a> {
    name: &'a str,
    skeleton: &'a Skeleton,
    preset: &'a Preset,
    origin: Origin<'a>,
    view: Option<ViewSpec>,
}

/// What meshing one plant gave the scene's report.
struct Added {
    triangles_per_lod: Vec<usize>,
    left_out: Vec<String>,
    mesh_secs: f64,
    /// When meshing ended (the document's time counts as export time from there).
    meshed_at: Instant,
}

impl OnePlant<'_> {
    /// Meshes the plant for its own view (else the scene's) and adds its document to `merged`
    /// as a prototype to place: the step both scene exports take for every plant or variant.
    fn add(
        &self,
        merged: &mut Merged,
        options: &ExportOptions<'_>,
        levels: DocumentLevels,
        out: &Path,
    ) -> Result<(Prototype, Provenance, Added), ExportError> {
        let t0 = Instant::now();
        let own = ExportOptions {
            view: self.view.or(options.view),
            ..*options
        };
        let plant = mesh_one(self.name, self.skeleton, self.preset, self.origin, &own, out)?;
        let meshed_at = Instant::now();
        let added = Added {
            triangles_per_lod: plant.triangles_per_lod(),
            left_out: plant.left_out(),
            mesh_secs: (meshed_at - t0).as_secs_f64(),
            meshed_at,
        };
        let provenance = provenance_of(self.preset, self.origin);
        let doc = build_levels_document(&plant, self.preset, &provenance, options.encoding, levels);
        let proto = merged.add_document(&doc)?;
        Ok((proto, provenance, added))
    }
}

/// Meshes one plant (with its impostor) for `options.view` and checks it.
fn mesh_one(
    name: &str,
    skeleton: &Skeleton,
    preset: &Preset,
    origin: Origin<'_>,
    options: &ExportOptions<'_>,
    out: &Path,
) -> Result<PlantMesh, ExportError> {
    let mut plant = options.wind.apply(build_plant_mesh_with(
        skeleton,
        preset,
        origin.seed,
        options.view,
        options.wind.mesh_wind(),
    ));
    match (preset.lod.impostor, options.impostor) {
        (ImpostorKind::Off, _) => {}
        (_, Some(baker)) => {
            add_impostor(&mut plant, preset, options.view, baker).map_err(|message| ExportError::ImpostorBake {
                message,
                path: out.to_path_buf(),
            })?
        }
        (kind, None) => {
            return Err(ExportError::NoImpostorBaker {
                kind,
                path: out.to_path_buf(),
            });
        }
    }
    plant.sanity_check().map_err(|message| ExportError::Internal {
        message: format!("{name}: {message}"),
        path: out.to_path_buf(),
    })?;
    Ok(plant)
}

fn provenance_of(preset: &Preset, origin: Origin<'_>) -> Provenance {
    Provenance {
        preset_name: preset.name.clone(),
        preset_file: origin
            .preset_file
            .and_then(Path::file_name)
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default(),
        seed: origin.seed.0,
    }
}

/// The scene's obstacles (walls, buildings) as one more node, `obstacles`, after the plants: one
/// level, bark only, in the grey the renderer draws them in ([`obstacles_as_plant`]). None
/// without obstacles.
fn add_obstacles(
    merged: &mut Merged,
    obstacles: &[Shape],
    options: &ExportOptions<'_>,
    levels: DocumentLevels,
) -> Result<(), ExportError> {
    let Some((plant, preset)) = obstacles_as_plant(obstacles) else {
        return Ok(());
    };
    let provenance = Provenance {
        preset_name: preset.name.clone(),
        preset_file: String::new(),
        seed: 0,
    };
    let doc = build_levels_document(&plant, &preset, &provenance, options.encoding, levels);
    let proto = merged.add_document(&doc)?;
    let children = merged.instantiate(&proto);
    merged.place(
        "obstacles",
        children,
        Vec3::ZERO,
        Quat::IDENTITY,
        json!({ "obstacles": obstacles.len() }),
    );
    Ok(())
}

/// The `extras` of a plant's or variant's node.
fn provenance_extras(provenance: &Provenance) -> Value {
    json!({
        "preset": provenance.preset_name,
        "preset_file": provenance.preset_file,
        "seed": provenance.seed,
        "seed_text": provenance.seed.to_string(),
    })
}

/// Meshes every plant for its own view (or `options.view`) and writes them as one file (`.glb`
/// or `.gltf`), a node per plant named by it, placed and turned, holding the plant's levels as its single export
/// would (`options.layout`: `msft` or `nodes`; `files` is refused, a scene is one file). One
/// plant's mesh is held at a time (see the module's notes). Nothing is written when a plant's
/// mesh fails its sanity check.
pub fn export_scene(
    scene_name: &str,
    plants: &[PlacedExport<'_>],
    obstacles: &[Shape],
    options: &ExportOptions<'_>,
    out: &Path,
) -> Result<SceneExportReport, ExportError> {
    let levels = scene_levels(options, out)?;
    let format = super::check_destination(out)?;
    let mut merged = Merged::new(out, format)?;
    let (mut mesh_secs, mut export_secs) = (0.0, 0.0);
    let mut triangles_per_plant = Vec::with_capacity(plants.len());
    let mut left_out_per_plant = Vec::with_capacity(plants.len());
    for p in plants {
        let one = OnePlant {
            name: p.name,
            skeleton: p.skeleton,
            preset: p.preset,
            origin: p.origin,
            view: p.view,
        };
        let (proto, provenance, added) = one.add(&mut merged, options, levels, out)?;
        let t1 = added.meshed_at;
        mesh_secs += added.mesh_secs;
        triangles_per_plant.push(added.triangles_per_lod);
        left_out_per_plant.push(added.left_out);
        let children = merged.instantiate(&proto);
        merged.place(
            p.name,
            children,
            p.translation_m,
            p.rotation,
            provenance_extras(&provenance),
        );
        export_secs += t1.elapsed().as_secs_f64();
    }
    let t2 = Instant::now();
    add_obstacles(&mut merged, obstacles, options, levels)?;
    let (images, meshes) = (merged.images.len(), merged.meshes.len());
    let bytes = merged.finish(scene_name, out)?.commit()?;
    Ok(SceneExportReport {
        out: out.display().to_string(),
        bytes,
        triangles_per_plant,
        left_out_per_plant,
        images,
        meshes,
        instances_per_variant: Vec::new(),
        instancing: None,
        mesh_secs,
        export_secs: export_secs + t2.elapsed().as_secs_f64(),
    })
}

/// Meshes every variant once (for its own view, or `options.view`) and writes the scene of
/// `instances` as one file: with `instancing`, a node per variant holding its levels, each level's node drawing every
/// instance of it (`EXT_mesh_gpu_instancing`); without, a node per instance, placed and turned,
/// whose level nodes name its variant's meshes. Layouts as [`export_scene`]. A variant no
/// instance uses is not written.
pub fn export_instanced_scene(
    scene_name: &str,
    variants: &[VariantExport<'_>],
    instances: &[InstanceExport<'_>],
    instancing: bool,
    obstacles: &[Shape],
    options: &ExportOptions<'_>,
    out: &Path,
) -> Result<SceneExportReport, ExportError> {
    let levels = scene_levels(options, out)?;
    let format = super::check_destination(out)?;
    let mut merged = Merged::new(out, format)?;
    let (mut mesh_secs, mut export_secs) = (0.0, 0.0);
    let mut per_variant = vec![0; variants.len()];
    for i in instances {
        per_variant[i.variant] += 1;
    }
    let mut protos = Vec::with_capacity(variants.len());
    let mut triangles = Vec::with_capacity(variants.len());
    let mut left_out = Vec::with_capacity(variants.len());
    for (v, count) in variants.iter().zip(&per_variant) {
        if *count == 0 {
            protos.push(None);
            triangles.push(Vec::new());
            left_out.push(Vec::new());
            continue;
        }
        let one = OnePlant {
            name: v.name,
            skeleton: v.skeleton,
            preset: v.preset,
            origin: v.origin,
            view: v.view,
        };
        let (proto, provenance, added) = one.add(&mut merged, options, levels, out)?;
        let t1 = added.meshed_at;
        mesh_secs += added.mesh_secs;
        triangles.push(added.triangles_per_lod);
        left_out.push(added.left_out);
        if instancing {
            let mine: Vec<&InstanceExport<'_>> = instances.iter().filter(|i| i.variant == protos.len()).collect();
            let children = merged.instantiate(&proto);
            merged.instance_nodes(&children, &mine)?;
            let mut extras = provenance_extras(&provenance);
            extras["instances"] = json!(mine.len());
            merged.place(v.name, children, Vec3::ZERO, Quat::IDENTITY, extras);
        }
        protos.push(Some((proto, provenance)));
        export_secs += t1.elapsed().as_secs_f64();
    }
    let t2 = Instant::now();
    if !instancing {
        for i in instances {
            let (proto, provenance) = protos[i.variant].as_ref().expect("a used variant is written");
            let children = merged.instantiate(proto);
            let mut extras = provenance_extras(provenance);
            extras["variant"] = json!(variants[i.variant].name);
            merged.place(i.name, children, i.translation_m, i.rotation, extras);
        }
    }
    add_obstacles(&mut merged, obstacles, options, levels)?;
    let (images, meshes) = (merged.images.len(), merged.meshes.len());
    let bytes = merged.finish(scene_name, out)?.commit()?;
    Ok(SceneExportReport {
        out: out.display().to_string(),
        bytes,
        triangles_per_plant: instances.iter().map(|i| triangles[i.variant].clone()).collect(),
        left_out_per_plant: instances.iter().map(|i| left_out[i.variant].clone()).collect(),
        images,
        meshes,
        instances_per_variant: per_variant,
        instancing: Some(instancing),
        mesh_secs,
        export_secs: export_secs + t2.elapsed().as_secs_f64(),
    })
}

/// One plant's document merged: its nodes (meshes already shifted, node indices its own) and
/// which of them its scene shows. Each [`Merged::instantiate`] adds a copy of the nodes.
struct Prototype {
    nodes: Vec<Value>,
    scene_nodes: Vec<usize>,
}

/// The scene's document as it is merged, plant by plant; its buffer goes straight to a
/// temporary file.
struct Merged {
    bin: StagedWriter,
    /// The export file, for messages.
    out: std::path::PathBuf,
    format: Format,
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

/// The bytes `range` of a buffer held as `chunks` starting at `starts`: borrowed when one chunk
/// holds them (every view is its own chunk), joined otherwise.
fn bytes_at<'c>(chunks: &'c [Cow<'_, [u8]>], starts: &[usize], range: std::ops::Range<usize>) -> Cow<'c, [u8]> {
    let k = starts.partition_point(|&s| s <= range.start).saturating_sub(1);
    if let Some(c) = chunks.get(k) {
        let at = range.start - starts[k];
        if at + range.len() <= c.len() {
            return Cow::Borrowed(&c[at..at + range.len()]);
        }
    }
    let mut joined = Vec::with_capacity(range.len());
    for (c, &s) in chunks.iter().zip(starts).skip(k) {
        if s >= range.end {
            break;
        }
        let lo = range.start.max(s) - s;
        let hi = range.end.min(s + c.len()) - s;
        joined.extend_from_slice(&c[lo..hi]);
    }
    Cow::Owned(joined)
}

const ZEROS: [u8; 4] = [0; 4];

impl Merged {
    fn new(out: &Path, format: Format) -> Result<Self, ExportError> {
        let bin_path = out.with_extension("bin");
        let bin = StagedWriter::create(&bin_path).map_err(|e| io_error(e, out))?;
        Ok(Self {
            bin,
            out: out.to_path_buf(),
            format,
            nodes: Vec::new(),
            roots: Vec::new(),
            meshes: Vec::new(),
            materials: Vec::new(),
            textures: Vec::new(),
            images: Vec::new(),
            samplers: Vec::new(),
            views: Vec::new(),
            accessors: Vec::new(),
            used: Vec::new(),
            required: Vec::new(),
            image_bytes: Vec::new(),
        })
    }

    /// The buffer's length so far.
    fn len(&self) -> usize {
        self.bin.len() as usize
    }

    /// Pads the buffer to 4 bytes.
    fn align(&mut self) -> Result<(), ExportError> {
        let pad = self.len().next_multiple_of(4) - self.len();
        self.bin.write(&ZEROS[..pad]).map_err(|e| io_error(e, &self.out))
    }

    /// Appends `bytes` as a new buffer view (4-byte aligned), copying `template`'s stride and
    /// target; returns its index.
    fn view(&mut self, bytes: &[u8], template: &Value) -> Result<usize, ExportError> {
        self.align()?;
        let mut v = json!({ "buffer": 0, "byteOffset": self.len(), "byteLength": bytes.len() });
        for key in ["byteStride", "target"] {
            if let Some(x) = template.get(key) {
                v[key] = x.clone();
            }
        }
        self.bin.write(bytes).map_err(|e| io_error(e, &self.out))?;
        self.views.push(v);
        Ok(self.views.len() - 1)
    }

    /// Merges one plant's document: its buffer written out, its accessors, materials, textures
    /// and meshes added; its nodes kept to be instantiated.
    fn add_document(&mut self, doc: &Document<'_>) -> Result<Prototype, ExportError> {
        let starts: Vec<usize> = doc
            .chunks
            .iter()
            .scan(0, |at, c| {
                let s = *at;
                *at += c.len();
                Some(s)
            })
            .collect();
        let json = &doc.json;
        let views = list(json, "bufferViews");
        let images = list(json, "images");
        let bytes = |v: &Value| {
            let at = v["byteOffset"].as_u64().unwrap_or(0) as usize;
            bytes_at(
                &doc.chunks,
                &starts,
                at..at + v["byteLength"].as_u64().unwrap_or(0) as usize,
            )
        };
        // Images first: one already stored (the same bytes) is shared, its view not copied.
        let mut view_map: Vec<Option<usize>> = vec![None; views.len()];
        let mut image_map = Vec::with_capacity(images.len());
        for image in &images {
            let view = image["bufferView"].as_u64().unwrap_or(0) as usize;
            let data = bytes(&views[view]);
            let stored = self.image_bytes.iter().position(|(b, _)| b[..] == *data);
            match stored {
                Some(k) => {
                    view_map[view] = Some(self.image_bytes[k].1);
                    image_map.push(k);
                }
                None => {
                    let merged_view = self.view(&data, &views[view])?;
                    view_map[view] = Some(merged_view);
                    let mut image = image.clone();
                    image["bufferView"] = json!(merged_view);
                    self.images.push(image);
                    self.image_bytes.push((data.into_owned(), merged_view));
                    image_map.push(self.images.len() - 1);
                }
            }
        }
        for (j, v) in views.iter().enumerate() {
            if view_map[j].is_none() {
                view_map[j] = Some(self.view(&bytes(v), v)?);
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
        let mut nodes = list(json, "nodes");
        for n in &mut nodes {
            shift(n, "mesh", meshes_off);
        }
        let scene_nodes = json["scenes"][0]["nodes"]
            .as_array()
            .map(|a| a.iter().map(|i| i.as_u64().unwrap_or(0) as usize).collect())
            .unwrap_or_default();
        for (key, into) in [
            ("extensionsUsed", &mut self.used),
            ("extensionsRequired", &mut self.required),
        ] {
            for e in list(json, key) {
                if let Some(e) = e.as_str() {
                    add_name(into, e);
                }
            }
        }
        Ok(Prototype { nodes, scene_nodes })
    }

    /// Adds a copy of `proto`'s nodes; returns its scene nodes' indices.
    fn instantiate(&mut self, proto: &Prototype) -> Vec<usize> {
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
        for n in &proto.nodes {
            let mut n = n.clone();
            if n.get("children").is_some() {
                n["children"] = shifted(&n["children"]);
            }
            if let Some(ids) = n.pointer("/extensions/MSFT_lod/ids").cloned() {
                n["extensions"]["MSFT_lod"]["ids"] = shifted(&ids);
            }
            self.nodes.push(n);
        }
        proto.scene_nodes.iter().map(|i| i + nodes_off).collect()
    }

    /// Makes every node with a mesh at or below `roots` (children and `MSFT_lod` levels) draw
    /// one instance per entry of `instances`: its own translation and uniform scale (a
    /// quantised level's grid) folded into each instance's transform.
    fn instance_nodes(&mut self, roots: &[usize], instances: &[&InstanceExport<'_>]) -> Result<(), ExportError> {
        let mut stack = roots.to_vec();
        let mut seen = Vec::new();
        // Instance accessors by the node transform they fold in (levels on one grid share them).
        let mut by_transform: Vec<(Value, Value)> = Vec::new();
        while let Some(i) = stack.pop() {
            if seen.contains(&i) {
                continue;
            }
            seen.push(i);
            let node = &self.nodes[i];
            for key in ["/children", "/extensions/MSFT_lod/ids"] {
                if let Some(ids) = node.pointer(key).and_then(Value::as_array) {
                    stack.extend(ids.iter().filter_map(Value::as_u64).map(|k| k as usize));
                }
            }
            if node.get("mesh").is_none() {
                continue;
            }
            let vec3 = |v: Option<&Value>, default: f32| -> Vec3 {
                v.and_then(Value::as_array)
                    .map(|a| Vec3::from_array(std::array::from_fn(|k| a[k].as_f64().unwrap_or(0.0) as f32)))
                    .unwrap_or(Vec3::splat(default))
            };
            let own = json!([node.get("translation"), node.get("scale")]);
            let t_node = vec3(node.get("translation"), 0.0);
            let s_node = vec3(node.get("scale"), 1.0);
            let attributes = match by_transform.iter().find(|(k, _)| *k == own) {
                Some((_, a)) => a.clone(),
                None => {
                    let t: Vec<[f32; 3]> = instances
                        .iter()
                        .map(|p| (p.translation_m + p.rotation * t_node).to_array())
                        .collect();
                    let r: Vec<[f32; 4]> = instances.iter().map(|p| p.rotation.to_array()).collect();
                    let s: Vec<[f32; 3]> = instances.iter().map(|_| s_node.to_array()).collect();
                    let a = json!({
                        "TRANSLATION": self.instance_accessor(bytemuck::cast_slice(&t), t.len(), "VEC3")?,
                        "ROTATION": self.instance_accessor(bytemuck::cast_slice(&r), r.len(), "VEC4")?,
                        "SCALE": self.instance_accessor(bytemuck::cast_slice(&s), s.len(), "VEC3")?,
                    });
                    by_transform.push((own, a.clone()));
                    a
                }
            };
            let node = &mut self.nodes[i];
            if let Some(map) = node.as_object_mut() {
                map.remove("translation");
                map.remove("scale");
            }
            if node.get("extensions").is_none() {
                node["extensions"] = json!({});
            }
            node["extensions"]["EXT_mesh_gpu_instancing"] = json!({ "attributes": attributes });
        }
        add_name(&mut self.used, "EXT_mesh_gpu_instancing");
        // Without it a viewer would draw each variant once, at the origin: required.
        add_name(&mut self.required, "EXT_mesh_gpu_instancing");
        Ok(())
    }

    /// An f32 accessor of `count` `kind`s over `bytes` (little-endian f32s), in a view of its own.
    fn instance_accessor(&mut self, bytes: &[u8], count: usize, kind: &str) -> Result<usize, ExportError> {
        let le: Cow<'_, [u8]> = if cfg!(target_endian = "little") {
            Cow::Borrowed(bytes)
        } else {
            Cow::Owned(bytes.chunks_exact(4).flat_map(|w| [w[3], w[2], w[1], w[0]]).collect())
        };
        let view = self.view(&le, &Value::Null)?;
        self.accessors
            .push(json!({ "bufferView": view, "componentType": 5126, "count": count, "type": kind }));
        Ok(self.accessors.len() - 1)
    }

    /// Adds a scene root named `name` over `children`, placed and turned, with `extras`.
    fn place(&mut self, name: &str, children: Vec<usize>, translation_m: Vec3, r: Quat, extras: Value) {
        let mut node = json!({ "name": name, "children": children, "extras": extras });
        if translation_m != Vec3::ZERO {
            node["translation"] = json!(translation_m.to_array());
        }
        if r != Quat::IDENTITY {
            node["rotation"] = json!([r.x, r.y, r.z, r.w]);
        }
        self.nodes.push(node);
        self.roots.push(self.nodes.len() - 1);
    }

    /// The scene's JSON, and its files staged for `out`.
    fn finish(mut self, scene_name: &str, out: &Path) -> Result<StagedDocument, ExportError> {
        self.align()?;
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
        let len = self.bin.len();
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
        let io = |e| io_error(e, out);
        let mut staged = StagedDocument::default();
        match self.format {
            Format::Glb => {
                let head = glb_head_of(&json, len as usize);
                let total = head.len() as u64 + len;
                if total > GLB_MAX_BYTES {
                    return Err(ExportError::TooLarge {
                        bytes: total,
                        path: out.to_path_buf(),
                    });
                }
                let mut glb = StagedWriter::create(out).map_err(io)?;
                glb.write(&head).map_err(io)?;
                glb.append_file(self.bin).map_err(io)?;
                staged.push(glb.finish().map_err(io)?, out.to_path_buf(), total);
            }
            Format::Gltf => {
                if len > 0 {
                    let bin_path = out.with_extension("bin");
                    let bin_name = bin_path
                        .file_name()
                        .map(|n| n.to_string_lossy().into_owned())
                        .unwrap_or_default();
                    json["buffers"][0]["uri"] = Value::String(super::uri_escape(&bin_name));
                    let bin = self.bin.finish().map_err(|e| io_error(e, &bin_path))?;
                    staged.push(bin, bin_path, len);
                }
                let text = serde_json::to_vec_pretty(&json).expect("a serde_json::Value always serialises");
                let gltf = crate::model::atomic_write::StagedFile::stage(out, &[&text]).map_err(io)?;
                staged.push(gltf, out.to_path_buf(), text.len() as u64);
            }
        }
        Ok(staged)
    }
}

/// Adds `name` to `names` unless it is there.
fn add_name(names: &mut Vec<String>, name: &str) {
    if !names.iter().any(|u| u == name) {
        names.push(name.to_string());
    }
}
