//! The export's vertex encoding: f32 against `--quantize` (`KHR_mesh_quantization`). Cost: file
//! size, export time and the position grid; error: the quantised plant as a viewer loads it,
//! rendered and measured against the f32 one.

use std::time::Instant;

use glam::Vec3;

use super::super::measure::{Scene, camera_for, diff};
use super::{Plan, Row, SURFACE_ERROR_NAMES, Sweep, first_columns, surface_errors};
use crate::model::export::{
    Provenance, QuantizationReport, VertexEncoding, build_encoded_document, dequantized, to_glb,
};
use crate::model::growth::grow;
use crate::model::mesh::CpuMesh;
use crate::model::mesh::distance::surface_distance;
use crate::model::mesh::leaves::Leaf;
use crate::model::mesh::plant::{PlantMesh, build_plant_mesh};
use crate::model::preset::Preset;
use crate::model::seed::Seed;
use crate::render::RenderSettings;

/// The one plant at full detail, leaves on (their normals shade the crown, and quantisation
/// rounds them too), written both ways; the reference is the f32 file.
pub(crate) fn vertex_encoding(scene: &Scene, preset: &Preset, plan: Plan) -> Result<Vec<Sweep>, String> {
    let mut full = preset.clone();
    // One level: the file holds exactly what is rendered and measured.
    full.lod.levels = 1;
    let grown = grow(&full, Seed(full.seed)).map_err(|e| e.to_string())?;
    let mesh = build_plant_mesh(&grown.skeleton, &full, Seed(full.seed), None);
    let provenance = Provenance {
        preset_name: full.name.clone(),
        preset_file: String::new(),
        seed: full.seed,
    };
    let ref_draw = scene.upload(&mesh, &full, None);
    let camera = camera_for(&ref_draw);
    let settings = RenderSettings::default();
    let (background, reference) = scene.baseline(&ref_draw, &mesh, &full, &camera, &settings)?;
    // The whole export is a few milliseconds: the median of several keeps a scheduler hiccup out.
    let runs = if plan.quick { 3 } else { 9 };
    let mut rows = Vec::new();
    let mut f32_bytes = f64::NAN;
    for (label, encoding) in [("f32", VertexEncoding::Float), ("quantized", VertexEncoding::Quantized)] {
        // As `sylva grow` writes it by default: without the wind attributes (f32 in both).
        let (bytes, secs, report) = export(&mesh.clone().without_wind(), &full, &provenance, encoding, runs);
        if encoding == VertexEncoding::Float {
            f32_bytes = bytes as f64;
        }
        let (draw, seen_bark) = match encoding {
            VertexEncoding::Float => (scene.upload(&mesh, &full, Some(&ref_draw)), mesh.lods[0].bark.clone()),
            VertexEncoding::Quantized => {
                let (seen, shading) = as_drawn(dequantized(&mesh), &full)?;
                (
                    scene.upload(&seen, &shading, Some(&ref_draw)),
                    seen.lods[0].bark.clone(),
                )
            }
        };
        let img = scene
            .shot(&draw, &camera, &settings, 1)
            .map_err(|e| e.to_string())?
            .image;
        let d = diff(&img, &reference, &background);
        let g = surface_distance(&seen_bark, &mesh.lods[0].bark);
        let grid_mm = |m: Option<f32>| m.map_or(f64::NAN, |m| m as f64 * 1e3);
        let report = report.as_ref();
        rows.push(Row {
            setting: label.into(),
            costs: vec![
                bytes as f64 / 1e6,
                bytes as f64 / f32_bytes,
                secs,
                grid_mm(report.and_then(|r| r.position_step_m)),
                grid_mm(report.and_then(|r| r.position_error_max_m)),
            ],
            errors: surface_errors(&d, &g),
        });
    }
    Ok(vec![Sweep {
        title: "Export: vertex encoding".into(),
        about: "`sylva grow --quantize` (`KHR_mesh_quantization`): positions as i16 on one power-of-two grid (the position step; a vertex moves at most √3/2 of it, kept within the chord tolerance), normals and tangents as normalised i8, bark UVs as u16 on a grid undone by `KHR_texture_transform`; the reference is the f32 file. Full detail, leaves on (their normals are rounded too). *File MB* and *export s* (median of several) are the GLB built in memory; the image and bark-surface errors are of the quantised file as a viewer loads it (every attribute decoded from the file's integers, directions renormalised) against the f32 one, from the same camera.".into(),
        cost_names: vec!["file MB", "÷ f32", "export s", "position step mm", "max position error mm"],
        error_names: SURFACE_ERROR_NAMES.to_vec(),
        series: first_columns("encoding", &rows),
        rows,
        log_x: false,
        id: "encoding",
    }])
}

/// `mesh` exported with `encoding` in memory `runs` times: the GLB's length, the median time
/// (s) of building the document and its bytes, and the grids a quantised one chose.
fn export(
    mesh: &PlantMesh,
    preset: &Preset,
    provenance: &Provenance,
    encoding: VertexEncoding,
    runs: usize,
) -> (usize, f64, Option<QuantizationReport>) {
    let mut times = Vec::with_capacity(runs);
    let mut last = (0, None);
    for _ in 0..runs.max(1) {
        let t0 = Instant::now();
        let doc = build_encoded_document(mesh, preset, provenance, encoding);
        let len = to_glb(&doc).len();
        times.push(t0.elapsed().as_secs_f64());
        last = (len, doc.quantization);
    }
    times.sort_by(f64::total_cmp);
    (last.0, times[times.len() / 2], last.1)
}

/// `seen`, a plant as a viewer loads its quantised export, made drawable, and the preset to draw
/// it with.
///
/// The renderer draws leaves as instances rebuilt from [`PlantMesh::leaves`] (which are not in
/// the file), so each leaf is rebuilt from its decoded card instead: centre, half-sides and
/// normal as the renderer reads them off a card. The card normals already carry the preset's
/// outward bend and flip, so the drawing preset turns that off rather than apply it twice.
fn as_drawn(mut seen: PlantMesh, preset: &Preset) -> Result<(PlantMesh, Preset), String> {
    let top = &seen.lods[0];
    if top.leaves_kept != seen.leaves.len() || top.leaf_side_scale != 1.0 {
        return Err("the full-detail level must hold every leaf at its own size".into());
    }
    seen.leaves = leaves_from_cards(&top.leaves, &seen.leaves);
    let mut shading = preset.clone();
    shading.leaves.outward_normals = 0.0;
    Ok((seen, shading))
}

/// `like` (every leaf, in card order) with each leaf's placement and normal taken from its card
/// in `cards` (corners c − l + w, c − l − w, c + l − w, c + l + w; one normal per card).
fn leaves_from_cards(cards: &CpuMesh, like: &[Leaf]) -> Vec<Leaf> {
    cards
        .positions
        .chunks_exact(4)
        .zip(cards.normals.chunks_exact(4))
        .zip(like)
        .map(|((p, n), leaf)| {
            let [p0, p1, p2, p3] = [p[0], p[1], p[2], p[3]].map(Vec3::from);
            let half_l = (p2 + p3 - p0 - p1) * 0.25;
            let half_w = (p0 + p3 - p1 - p2) * 0.25;
            Leaf {
                centre_m: (p0 + p1 + p2 + p3) * 0.25,
                length_axis: half_l.normalize_or(leaf.length_axis),
                width_axis: half_w.normalize_or(leaf.width_axis),
                normal: Vec3::from(n[0]),
                length_m: 2.0 * half_l.length(),
                width_m: 2.0 * half_w.length(),
                ..*leaf
            }
        })
        .collect()
}
