//! Model only what a scene requires: for a view (distance, screen height, field of view) and an
//! error budget (ΔE), find the cheapest settings whose exported level for that view stays within
//! the budget of the full-detail plant, by measuring.
//!
//! Each try meshes the plant for the view and renders that level exactly as the export writes it
//! (its kept leaves grown by its side scale, its bark; [`crate::model::mesh::plant::PlantMesh::level_as_exported`]) against
//! every leaf and twig. The search starts at full detail and takes, round after round, the next
//! coarser value of whichever knob saves the most triangles while staying within budget: how
//! early leaves are pruned (`lod.full_detail_height_px` as a multiple of the plant's on-screen
//! height, so λ), the twig cut-off and the tube tolerance (pixels of the view). The shadow-grid
//! voxel size (shadow propagation only; it regrows the plant) is coarsened last. When even the
//! first step exceeds the budget, or saves nothing, the plant is exported at full detail.

use std::time::Instant;

use glam::Vec3;
use image::RgbaImage;

use super::offscreen::Offscreen;
use super::{OrbitCamera, PlantDrawData, RenderSettings};
use crate::model::growth::{Grown, grow};
use crate::model::image_diff::compare;
use crate::model::lod::ViewSpec;
use crate::model::mesh::plant::{PlantMesh, build_plant_mesh};
use crate::model::preset::{EnvironmentKind, Preset, validate};
use crate::model::seed::Seed;
use crate::model::skeleton::Skeleton;

/// Largest side of the measuring renders (px): the view is cropped to it, the plant keeps its
/// on-screen pixel size.
pub(crate) const MEASURE_PX: u32 = 384;
/// Azimuth of the measuring camera (rad, clockwise from north): from the south-west, as the
/// trade-off report's renders.
pub(crate) const MEASURE_AZIMUTH_RAD: f32 = 200.0 * std::f32::consts::PI / 180.0;
/// Elevation of the measuring camera (rad).
pub(crate) const MEASURE_ELEVATION_RAD: f32 = 10.0 * std::f32::consts::PI / 180.0;
/// Voxel size factors tried (× the preset's).
const VOXEL_FACTORS: [f32; 3] = [1.5, 2.0, 3.0];
/// `lod.full_detail_height_px` tried, as multiples of the plant's height at the view (1 = full
/// detail; m keeps λ = (1/m)^(log ½ / log h) of the leaves).
/// Past 64 the preset's `lod.min_kept_fraction` usually clamps λ; only triangle budgets lower it.
const FULL_DETAIL_MULTIPLES: [f32; 16] = [
    1.0, 1.1, 1.25, 1.5, 2.0, 3.0, 4.0, 6.0, 8.0, 12.0, 16.0, 32.0, 64.0, 128.0, 256.0, 512.0,
];
/// `lod.twig_cut_px` values tried, finest first (0 keeps every twig: sub-pixel twigs still
/// darken the crown together). The steps below a quarter pixel are where twig area
/// compensation pays: the fixture oak 30 px tall keeps 8,550 bark triangles at 0.05 px,
/// 2,202 at 0.1 px and 390 at 0.25 px, and the thicker tubes carry the cut twigs' area. The
/// coarsest values are for triangle budgets ([`super::triangle_budget`]), which may have to give
/// up more error than any error budget would.
const TWIG_CUT_PX: [f32; 11] = [0.0, 0.05, 0.1, 0.25, 0.5, 1.0, 2.0, 4.0, 8.0, 16.0, 32.0];
/// `lod.tolerance_px` values tried, finest first.
const TOLERANCE_PX: [f32; 7] = [0.25, 0.5, 1.0, 2.0, 4.0, 8.0, 16.0];

/// A view and how much it may differ from full detail.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SceneBudget {
    /// The view the plant is for.
    pub view: ViewSpec,
    /// Largest mean ΔE of 4×4-pixel blocks against the full-detail render, 0.1–100.
    pub max_delta_e: f32,
}

/// One setting the search measured.
#[derive(Clone, Debug, PartialEq)]
pub struct Tried {
    /// The knob turned ("lod.twig_cut_px").
    pub knob: &'static str,
    /// Its value.
    pub value: f32,
    /// Measured block ΔE.
    pub delta_e: f32,
    /// Triangles of the exported level.
    pub triangles: usize,
    /// Taken (within budget and the largest saving of its round).
    pub taken: bool,
}

/// What [`fit`] chose and measured.
#[derive(Clone, Debug)]
pub struct Fitted {
    /// The preset with the chosen settings (export it with `view`).
    pub preset: Preset,
    /// The view to mesh for; `None` when only full detail stays within the budget.
    pub view: Option<ViewSpec>,
    /// The grown plant it was measured with (regrown when the voxel size changed): export this.
    pub grown: Grown,
    /// The chosen voxel size factor (1 = the preset's).
    pub voxel_factor: f32,
    /// The chosen `lod.full_detail_height_px` as a multiple of the plant's height at the view.
    pub full_detail_multiple: f32,
    /// Kept leaf fraction λ of the exported level (1 at full detail).
    pub kept_fraction: f32,
    /// Measured block ΔE of the exported level against full detail.
    pub delta_e: f32,
    /// Triangles of the exported level for the view (bark plus two per kept leaf).
    pub triangles: usize,
    /// The same at full detail.
    pub triangles_full: usize,
    /// Growth wall time of the chosen and the preset's voxel size (s).
    pub grow_secs: (f64, f64),
    /// Each setting tried, in order.
    pub tried: Vec<Tried>,
}

impl Fitted {
    /// One line: what was chosen and what it measured (the CLI prints it).
    pub fn summary(&self) -> String {
        match self.view {
            None => format!(
                "full detail ({} triangles): the first step down exceeds the budget or saves nothing",
                self.triangles_full
            ),
            Some(_) => format!(
                "full detail at {}× the plant's height (λ {:.3}), twig cut {} px, tolerance {} px, voxel size ×{}; measured ΔE {:.2}, {} of {} triangles",
                self.full_detail_multiple,
                self.kept_fraction,
                self.preset.lod.twig_cut_px,
                self.preset.lod.tolerance_px,
                self.voxel_factor,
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
            azimuth_rad: MEASURE_AZIMUTH_RAD,
            elevation_rad: MEASURE_ELEVATION_RAD,
            fov_y_rad: fov.max(1e-4),
        },
        size,
    )
}

/// The render settings that draw a [`crate::model::mesh::plant::PlantMesh::level_as_exported`] as it is: every leaf in
/// its list (λ = 1, so no area factor), the finest (only) bark.
pub fn as_exported() -> RenderSettings {
    RenderSettings {
        lod_distance_m: None,
        ..RenderSettings::default()
    }
}

/// Kept leaf fraction λ of the finest level `preset` exports for `skeleton` at `view`.
pub(crate) fn finest_kept_fraction(skeleton: &Skeleton, preset: &Preset, view: ViewSpec) -> f32 {
    crate::model::lod::lod_chain(skeleton.stats().extent_m(), &preset.geometry, &preset.lod, Some(view))
        .first()
        .map_or(1.0, |l| l.kept_fraction)
}

/// The plant's height on screen at `view` (px), as the LOD chain computes it.
pub(crate) fn plant_px(skeleton: &Skeleton, view: &ViewSpec) -> f32 {
    view.height_px(skeleton.stats().extent_m())
}

/// Renders levels at a view and compares them with the full-detail plant there.
pub(crate) struct Measure<'a> {
    off: &'a Offscreen,
    view: ViewSpec,
    camera: OrbitCamera,
    size: u32,
    reference_draw: PlantDrawData,
    reference: RgbaImage,
    background: RgbaImage,
}

/// A point of the search: indices into the knob tables.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Rules {
    pub(crate) multiple: usize,
    pub(crate) twig: usize,
    pub(crate) tolerance: usize,
}

/// The knobs [`Rules::step`] turns.
pub(crate) const KNOBS: usize = 3;

impl Rules {
    /// The first step down from full detail: leaves pruned a little, the finest bark rules.
    pub(crate) const FIRST_STEP: Rules = Rules {
        multiple: 1,
        twig: 0,
        tolerance: 0,
    };

    /// The chosen `lod.full_detail_height_px` as a multiple of the plant's height at the view.
    pub(crate) fn full_detail_multiple(&self) -> f32 {
        FULL_DETAIL_MULTIPLES[self.multiple]
    }

    /// `preset` with these rules for a plant `px` tall at the view.
    pub(crate) fn apply(&self, preset: &Preset, px: f32) -> Preset {
        let mut p = preset.clone();
        p.lod.full_detail_height_px = (FULL_DETAIL_MULTIPLES[self.multiple] * px).clamp(1.0, 1_000_000.0);
        p.lod.twig_cut_px = TWIG_CUT_PX[self.twig];
        p.lod.tolerance_px = TOLERANCE_PX[self.tolerance];
        p
    }

    /// The next coarser value of knob `k` (0 = leaves, 1 = twigs, 2 = tolerance), if any.
    pub(crate) fn step(&self, k: usize) -> Option<(Rules, &'static str, f32)> {
        let mut r = *self;
        let (i, table, name): (&mut usize, &[f32], _) = match k {
            0 => (&mut r.multiple, &FULL_DETAIL_MULTIPLES, "lod.full_detail_height_px ×"),
            1 => (&mut r.twig, &TWIG_CUT_PX, "lod.twig_cut_px"),
            _ => (&mut r.tolerance, &TOLERANCE_PX, "lod.tolerance_px"),
        };
        *i += 1;
        let v = *table.get(*i)?;
        Some((r, name, v))
    }
}

impl<'a> Measure<'a> {
    /// Renders `full_mesh` (full detail, meshed from `preset`) at `view` as the reference.
    pub(crate) fn new(
        off: &'a Offscreen,
        full_mesh: &PlantMesh,
        preset: &Preset,
        view: ViewSpec,
    ) -> Result<Self, String> {
        let reference_draw = off.upload(full_mesh, preset);
        let (camera, size) = measuring_camera(reference_draw.centre_m, &view);
        let (reference, _) = off
            .render(&reference_draw, &camera, size, size, &as_exported())
            .map_err(|e| e.to_string())?;
        let background = off
            .render_without_plant(full_mesh, preset, &reference_draw, &camera, size, size)
            .map_err(|e| e.to_string())?;
        Ok(Measure {
            off,
            view,
            camera,
            size,
            reference_draw,
            reference,
            background,
        })
    }

    /// [`Self::eval`], recorded in `tried` as a try of `knob` at `value` (not taken).
    pub(crate) fn try_knob(
        &self,
        tried: &mut Vec<Tried>,
        skeleton: &Skeleton,
        preset: &Preset,
        (knob, value): (&'static str, f32),
    ) -> Result<(f32, usize), String> {
        let (delta_e, triangles) = self.eval(skeleton, preset)?;
        tried.push(Tried {
            knob,
            value,
            delta_e,
            triangles,
            taken: false,
        });
        Ok((delta_e, triangles))
    }

    /// Block ΔE and triangles of `preset`'s exported level for the view, grown as `skeleton`.
    pub(crate) fn eval(&self, skeleton: &Skeleton, preset: &Preset) -> Result<(f32, usize), String> {
        // Only the first level is measured (and the view's is the finest): mesh just that one.
        let one = Preset {
            lod: crate::model::preset::LodOptions {
                levels: 1,
                ..preset.lod.clone()
            },
            ..preset.clone()
        };
        let plant = build_plant_mesh(skeleton, &one, Seed(preset.seed), Some(self.view)).level_as_exported(0);
        let draw = self.off.upload(&plant, preset).with_bounds_of(&self.reference_draw);
        let (img, _) = self
            .off
            .render(&draw, &self.camera, self.size, self.size, &as_exported())
            .map_err(|e| e.to_string())?;
        let d = compare(&img, &self.reference, &self.background)?;
        Ok((d.block_delta_e, plant.lods[0].triangle_count()))
    }
}

/// Finds the cheapest settings of `preset` whose level exported for `budget.view` stays within
/// `budget.max_delta_e` of full detail; grows the plant first.
pub fn fit(off: &Offscreen, preset: &Preset, budget: SceneBudget) -> Result<Fitted, String> {
    check(&budget)?;
    let t0 = Instant::now();
    let full = grow(preset, Seed(preset.seed)).map_err(|e| e.to_string())?;
    fit_grown(off, preset, full, t0.elapsed().as_secs_f64(), budget)
}

/// Refuses a budget or view outside what the fit can measure, naming the field.
fn check(budget: &SceneBudget) -> Result<(), String> {
    if !(budget.max_delta_e >= 0.1 && budget.max_delta_e <= 100.0) {
        return Err(format!("error budget ΔE = {}: expected 0.1 to 100", budget.max_delta_e));
    }
    check_view(&budget.view)
}

/// Refuses a view the fits cannot measure at, naming the field.
pub(crate) fn check_view(view: &ViewSpec) -> Result<(), String> {
    if !(view.screen_height_px >= 1.0 && view.screen_height_px.is_finite()) {
        return Err(format!(
            "view screen height {} px: expected at least 1 px",
            view.screen_height_px
        ));
    }
    if !(view.fov_y_rad > 0.0 && view.fov_y_rad < std::f32::consts::PI) {
        return Err(format!(
            "view field of view {} rad: expected between 0 and π",
            view.fov_y_rad
        ));
    }
    if !(view.distance_m > 0.0 && view.distance_m.is_finite()) {
        return Err(format!(
            "view distance {} m: expected a positive distance",
            view.distance_m
        ));
    }
    Ok(())
}

/// [`fit`] for `full`, already grown from `preset` (in `full_secs`): the editor's plant on
/// screen, or one a caller grew to choose the view.
pub fn fit_grown(
    off: &Offscreen,
    preset: &Preset,
    full: Grown,
    full_secs: f64,
    budget: SceneBudget,
) -> Result<Fitted, String> {
    check(&budget)?;
    let view = budget.view;
    let seed = Seed(preset.seed);
    let full_mesh = build_plant_mesh(&full.skeleton, preset, seed, None);
    let m = Measure::new(off, &full_mesh, preset, view)?;
    let triangles_full = full_mesh.lods.first().map_or(0, |l| l.triangle_count());
    let full_detail = |full: Grown, tried| Fitted {
        preset: preset.clone(),
        view: None,
        grown: full,
        voxel_factor: 1.0,
        full_detail_multiple: 1.0,
        kept_fraction: 1.0,
        delta_e: 0.0,
        triangles: triangles_full,
        triangles_full,
        grow_secs: (full_secs, full_secs),
        tried,
    };
    let mut tried = Vec::new();
    // The first step down from full detail: leaves pruned a little, the finest bark rules.
    let px = plant_px(&full.skeleton, &view);
    let mut rules = Rules::FIRST_STEP;
    let mut best = rules.apply(preset, px);
    if let Some(problem) = validate(&best).first() {
        return Err(format!("the first step down is not a valid preset: {problem}"));
    }
    let (mut delta_e, mut tris) = m.eval(&full.skeleton, &best)?;
    let ok = delta_e <= budget.max_delta_e && tris < triangles_full;
    tried.push(Tried {
        knob: "lod.full_detail_height_px ×",
        value: FULL_DETAIL_MULTIPLES[1],
        delta_e,
        triangles: tris,
        taken: ok,
    });
    if !ok {
        return Ok(full_detail(full, tried));
    }
    // Steepest saving: each round tries the next value of every knob still open and takes the
    // one with the fewest triangles within budget. A knob that fails is closed (coarser values
    // of it only add error).
    let mut open = [true; 3];
    loop {
        let mut round: Option<(Rules, Preset, f32, usize, usize)> = None;
        for (k, is_open) in open.iter_mut().enumerate() {
            if !*is_open {
                continue;
            }
            let Some((r, knob, value)) = rules.step(k) else {
                *is_open = false;
                continue;
            };
            let p = r.apply(preset, px);
            if !validate(&p).is_empty() {
                *is_open = false;
                continue;
            }
            let (e, n) = m.try_knob(&mut tried, &full.skeleton, &p, (knob, value))?;
            let within = e <= budget.max_delta_e && n <= tris;
            if !within {
                *is_open = false;
            } else if round.as_ref().is_none_or(|c| n < c.3) {
                round = Some((r, p, e, n, tried.len() - 1));
            }
        }
        let Some((r, p, e, n, at)) = round else { break };
        tried[at].taken = true;
        (rules, best, delta_e, tris) = (r, p, e, n);
    }
    let mut grown = full;
    let (mut grow_secs, mut voxel_factor) = (full_secs, 1.0);
    if preset.environment.kind == EnvironmentKind::ShadowPropagation {
        let multiple = FULL_DETAIL_MULTIPLES[rules.multiple];
        for f in VOXEL_FACTORS {
            let mut p = best.clone();
            p.environment.shadow.voxel_size_m = preset.environment.shadow.voxel_size_m * f;
            if !validate(&p).is_empty() {
                break;
            }
            let t = Instant::now();
            let Ok(g) = grow(&p, seed) else { break };
            let secs = t.elapsed().as_secs_f64();
            // Another plant has another height: keep the rules relative to it.
            p.lod.full_detail_height_px = (multiple * plant_px(&g.skeleton, &view)).clamp(1.0, 1_000_000.0);
            let (e, n) = m.eval(&g.skeleton, &p)?;
            // A coarser grid grows another plant: take it only if it stays within budget and
            // draws no more than the best so far (it saves growth time, not triangles).
            let ok = e <= budget.max_delta_e && n <= tris;
            tried.push(Tried {
                knob: "environment.shadow.voxel_size_m ×",
                value: f,
                delta_e: e,
                triangles: n,
                taken: ok,
            });
            if !ok {
                break;
            }
            (best, grown, grow_secs, voxel_factor, delta_e, tris) = (p, g, secs, f, e, n);
        }
    }
    Ok(Fitted {
        kept_fraction: finest_kept_fraction(&grown.skeleton, &best, view),
        preset: best,
        view: Some(view),
        grown,
        voxel_factor,
        full_detail_multiple: FULL_DETAIL_MULTIPLES[rules.multiple],
        delta_e,
        triangles: tris,
        triangles_full,
        grow_secs: (grow_secs, full_secs),
        tried,
    })
}
