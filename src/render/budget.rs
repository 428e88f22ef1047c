//! Model only what a scene requires: for a view (distance, screen height, field of view) and an
//! error budget (ΔE), find the cheapest settings whose render stays within the budget of the
//! full-detail plant's, by measuring. Starting from the finest rules, knobs are coarsened greedily
//! one after another, each kept at the coarsest value that stays within budget: the rate at which
//! leaves are pruned (`lod.half_leaves_size_ratio`, so λ; leaves are most of the triangles), the
//! twig cut-off and the tube tolerance (pixels of the view), then the shadow-grid voxel size
//! (shadow propagation only; it regrows the plant). When even the finest rules exceed the budget
//! the plant is exported at full detail.

use std::time::Instant;

use glam::Vec3;
use image::RgbaImage;

use super::offscreen::Offscreen;
use super::{OrbitCamera, PlantDrawData, RenderSettings};
use crate::model::growth::grow;
use crate::model::image_diff::compare;
use crate::model::lod::ViewSpec;
use crate::model::mesh::plant::{PlantMesh, build_plant_mesh};
use crate::model::preset::{EnvironmentKind, Preset, validate};
use crate::model::seed::Seed;
use crate::model::skeleton::Skeleton;

/// Largest side of the measuring renders (px): the view is cropped to it, the plant keeps its
/// on-screen pixel size.
pub const MEASURE_PX: u32 = 384;
/// Voxel size factors tried (× the preset's).
const VOXEL_FACTORS: [f32; 3] = [1.5, 2.0, 3.0];
/// `lod.tolerance_px` values tried, finest first.
const TOLERANCE_PX: [f32; 6] = [0.25, 0.5, 1.0, 2.0, 4.0, 8.0];
/// `lod.twig_cut_px` values tried, finest first (0 keeps every twig: sub-pixel twigs still
/// darken the crown together).
const TWIG_CUT_PX: [f32; 7] = [0.0, 0.25, 0.5, 1.0, 2.0, 4.0, 8.0];
/// `lod.half_leaves_size_ratio` values tried, finest first (λ falls faster with each).
const HALF_LEAVES: [f32; 8] = [0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8];

/// A view and how much it may differ from full detail.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SceneBudget {
    /// The view the plant is for.
    pub view: ViewSpec,
    /// Largest mean ΔE of 4×4-pixel blocks against the full-detail render, 0.1–100.
    pub max_delta_e: f32,
}

/// What [`fit`] chose and measured.
#[derive(Clone, Debug)]
pub struct Fitted {
    /// The preset with the chosen settings (export it with `view`).
    pub preset: Preset,
    /// The view to mesh for; `None` when only full detail stays within the budget.
    pub view: Option<ViewSpec>,
    /// The grown plant it was measured with (regrown when the voxel size changed).
    pub skeleton: Skeleton,
    /// The chosen voxel size factor (1 = the preset's).
    pub voxel_factor: f32,
    /// Measured block ΔE of the choice against full detail.
    pub delta_e: f32,
    /// Triangles drawn at the view: bark plus two per kept leaf.
    pub triangles: usize,
    /// The same at full detail.
    pub triangles_full: usize,
    /// Growth wall time of the chosen and the preset's voxel size (s).
    pub grow_secs: (f64, f64),
    /// Each setting tried: knob, value, ΔE, triangles, kept.
    pub tried: Vec<(String, f32, f32, usize, bool)>,
}

impl Fitted {
    /// One line: what was chosen and what it measured (the CLI prints it).
    pub fn summary(&self) -> String {
        match self.view {
            None => format!(
                "full detail ({} triangles): the finest rules tried exceed the budget",
                self.triangles_full
            ),
            Some(_) => format!(
                "voxel size ×{}, tolerance {} px, twig cut {} px, half-leaves ratio {}; measured ΔE {:.2}, {} of {} triangles",
                self.voxel_factor,
                self.preset.lod.tolerance_px,
                self.preset.lod.twig_cut_px,
                self.preset.lod.half_leaves_size_ratio,
                self.delta_e,
                self.triangles,
                self.triangles_full
            ),
        }
    }
}

/// The measuring camera and image for `view`: the plant's centre from the south-west at the
/// view distance, the field of view narrowed so a `MEASURE_PX` image shows the plant at the
/// view's pixel size.
pub fn measuring_camera(centre_m: Vec3, view: &ViewSpec) -> (OrbitCamera, u32) {
    let size = (view.screen_height_px as u32).clamp(16, MEASURE_PX);
    let fov = 2.0 * ((0.5 * view.fov_y_rad).tan() * size as f32 / view.screen_height_px.max(1.0)).atan();
    (
        OrbitCamera {
            target_m: centre_m,
            distance_m: view.distance_m,
            azimuth_rad: 200f32.to_radians(),
            elevation_rad: 10f32.to_radians(),
            fov_y_rad: fov.max(1e-4),
        },
        size,
    )
}

/// Triangles drawn of `plant`'s finest level.
fn triangles(plant: &PlantMesh) -> usize {
    plant
        .lods
        .first()
        .map_or(0, |l| l.bark.triangle_count() + 2 * l.leaves_kept)
}

struct Measure<'a> {
    off: &'a Offscreen,
    budget: SceneBudget,
    camera: OrbitCamera,
    size: u32,
    reference_draw: PlantDrawData,
    reference: RgbaImage,
    background: RgbaImage,
}

impl Measure<'_> {
    /// Block ΔE and triangles of `preset` grown as `skeleton`, meshed for the view.
    fn eval(&self, skeleton: &Skeleton, preset: &Preset) -> Result<(f32, usize), String> {
        let plant = build_plant_mesh(skeleton, preset, Seed(preset.seed), Some(self.budget.view));
        let draw = self.off.upload(&plant, preset).with_bounds_of(&self.reference_draw);
        let settings = RenderSettings {
            lod_distance_m: Some(self.budget.view.distance_m),
            ..RenderSettings::default()
        };
        let (img, _) = self
            .off
            .render(&draw, &self.camera, self.size, self.size, &settings)
            .map_err(|e| e.to_string())?;
        let d = compare(&img, &self.reference, &self.background)?;
        Ok((d.block_delta_e, triangles(&plant)))
    }
}

/// Finds the cheapest settings of `preset` that keep the plant within `budget` at its view.
pub fn fit(off: &Offscreen, preset: &Preset, budget: SceneBudget) -> Result<Fitted, String> {
    if !(budget.max_delta_e >= 0.1 && budget.max_delta_e <= 100.0) {
        return Err(format!("error budget ΔE = {}: expected 0.1 to 100", budget.max_delta_e));
    }
    let seed = Seed(preset.seed);
    let t0 = Instant::now();
    let full = grow(preset, seed).map_err(|e| e.to_string())?;
    let full_secs = t0.elapsed().as_secs_f64();
    let full_mesh = build_plant_mesh(&full.skeleton, preset, seed, None);
    let reference_draw = off.upload(&full_mesh, preset);
    let (camera, size) = measuring_camera(reference_draw.centre_m, &budget.view);
    let everything = RenderSettings {
        lod_distance_m: None,
        ..RenderSettings::default()
    };
    let (reference, _) = off
        .render(&reference_draw, &camera, size, size, &everything)
        .map_err(|e| e.to_string())?;
    let empty_draw = off
        .upload(&full_mesh.without_plant(), preset)
        .with_bounds_of(&reference_draw);
    let (background, _) = off
        .render(&empty_draw, &camera, size, size, &everything)
        .map_err(|e| e.to_string())?;
    let m = Measure {
        off,
        budget,
        camera,
        size,
        reference_draw,
        reference,
        background,
    };
    let triangles_full = triangles(&full_mesh);
    let mut tried = Vec::new();
    let mut best = preset.clone();
    (
        best.lod.half_leaves_size_ratio,
        best.lod.twig_cut_px,
        best.lod.tolerance_px,
    ) = (HALF_LEAVES[0], TWIG_CUT_PX[0], TOLERANCE_PX[0]);
    let mut skeleton = full.skeleton;
    let mut grow_secs = full_secs;
    let mut voxel_factor = 1.0;
    let (mut delta_e, mut tris) = m.eval(&skeleton, &best)?;
    tried.push(("finest rules".into(), 0.0, delta_e, tris, delta_e <= budget.max_delta_e));
    if delta_e > budget.max_delta_e || tris >= triangles_full {
        // Even the finest rules are too coarse for this budget (or save nothing): full detail.
        return Ok(Fitted {
            preset: preset.clone(),
            view: None,
            skeleton,
            voxel_factor,
            delta_e: 0.0,
            triangles: triangles_full,
            triangles_full,
            grow_secs: (full_secs, full_secs),
            tried,
        });
    }
    type Knob = (&'static str, &'static [f32], fn(&mut Preset, f32));
    let knobs: [Knob; 3] = [
        ("lod.half_leaves_size_ratio", &HALF_LEAVES, |p, v| {
            p.lod.half_leaves_size_ratio = v
        }),
        ("lod.twig_cut_px", &TWIG_CUT_PX, |p, v| p.lod.twig_cut_px = v),
        ("lod.tolerance_px", &TOLERANCE_PX, |p, v| p.lod.tolerance_px = v),
    ];
    for (name, values, set) in knobs {
        for &v in &values[1..] {
            let mut p = best.clone();
            set(&mut p, v);
            if !validate(&p).is_empty() {
                break;
            }
            let (e, n) = m.eval(&skeleton, &p)?;
            let ok = e <= budget.max_delta_e && n <= tris;
            tried.push((name.into(), v, e, n, ok));
            if !ok {
                break;
            }
            (best, delta_e, tris) = (p, e, n);
        }
    }
    if preset.environment.kind == EnvironmentKind::ShadowPropagation {
        for f in VOXEL_FACTORS {
            let mut p = best.clone();
            p.environment.shadow.voxel_size_m *= f;
            if !validate(&p).is_empty() {
                break;
            }
            let t = Instant::now();
            let Ok(g) = grow(&p, seed) else { break };
            let secs = t.elapsed().as_secs_f64();
            let (e, n) = m.eval(&g.skeleton, &p)?;
            let ok = e <= budget.max_delta_e;
            tried.push(("voxel size ×".into(), f, e, n, ok));
            if !ok {
                break;
            }
            (best, skeleton, grow_secs, voxel_factor, delta_e, tris) = (p, g.skeleton, secs, f, e, n);
        }
    }
    Ok(Fitted {
        preset: best,
        view: Some(budget.view),
        skeleton,
        voxel_factor,
        delta_e,
        triangles: tris,
        triangles_full,
        grow_secs: (grow_secs, full_secs),
        tried,
    })
}
