//! Budgets in the terms engines use: the finest level of at most N triangles, at the least image
//! error. The detail knobs are the error-budget fit's ([`super::budget`]): how early leaves are
//! pruned (λ), the twig cut-off and the tube tolerance, in pixels of the view. Each try is
//! measured as that fit measures it (the level exactly as exported, rendered against every leaf
//! and twig, block ΔE).
//!
//! The search starts from full detail. While the level is over budget, each round tries the next
//! coarser value of every knob still open: if some try meets the budget, the one of them with
//! the least ΔE is taken and the search ends; otherwise the try that adds the least ΔE per
//! triangle saved is taken. A knob closes at the end of its table. When every knob is closed
//! and the level is still over budget, the fit says the least it could reach.

use super::budget::{KNOBS, Measure, Rules, Tried, check_view, finest_kept_fraction, plant_px};
use super::offscreen::Offscreen;
use crate::model::growth::Grown;
use crate::model::lod::{ViewSpec, kept_fraction, lod_chain};
use crate::model::mesh::plant::{PlantMesh, build_plant_mesh};
use crate::model::preset::{Preset, validate};
use crate::model::seed::Seed;

/// Largest triangle budget (a billion: past any level a GLB can hold).
pub const MAX_TRIANGLE_BUDGET: usize = 1_000_000_000;

/// What [`fit_triangles`] chose and measured.
#[derive(Clone, Debug)]
pub struct TriangleFit {
    /// The preset with the chosen settings (export it with `view`).
    pub preset: Preset,
    /// The view to mesh for; `None` when full detail is already within the budget.
    pub view: Option<ViewSpec>,
    /// Kept leaf fraction λ of the finest level.
    pub kept_fraction: f32,
    /// Measured block ΔE of the finest level against full detail (0 at full detail).
    pub delta_e: f32,
    /// Triangles of the finest level.
    pub triangles: usize,
    /// The same at full detail.
    pub triangles_full: usize,
    /// Each setting tried, in order.
    pub tried: Vec<Tried>,
}

impl TriangleFit {
    /// One line: what was chosen and what it measured (the CLI prints it).
    pub fn summary(&self) -> String {
        match self.view {
            None => format!("full detail: {} triangles", self.triangles_full),
            Some(_) => format!(
                "λ {:.3} (full detail at {} px), twig cut {} px, tolerance {} px; measured ΔE {:.2}, {} of {} triangles",
                self.kept_fraction,
                self.preset.lod.full_detail_height_px,
                self.preset.lod.twig_cut_px,
                self.preset.lod.tolerance_px,
                self.delta_e,
                self.triangles,
                self.triangles_full
            ),
        }
    }
}

/// The view a finest level is for when none is given: the plant filling the preset's reference
/// screen height (`lod.reference_screen_height_px`) at a 45° field of view.
pub fn filling_view(preset: &Preset, extent_m: f32) -> ViewSpec {
    let fov_y_rad = 45f32.to_radians();
    // extent / (2 d tan(fov/2)) = 1: the plant spans the visible height.
    ViewSpec {
        distance_m: (extent_m / (2.0 * (0.5 * fov_y_rad).tan())).max(1e-3),
        screen_height_px: preset.lod.reference_screen_height_px,
        fov_y_rad,
    }
}

/// Chooses the detail of `full` (grown from `preset`) whose finest level at `view` has at most
/// `max_triangles` triangles at the least measured error. An error names the budget and says the
/// least the plant reached.
pub fn fit_triangles(
    off: &Offscreen,
    preset: &Preset,
    full: &Grown,
    view: ViewSpec,
    max_triangles: usize,
) -> Result<TriangleFit, String> {
    check_view(&view)?;
    if !(1..=MAX_TRIANGLE_BUDGET).contains(&max_triangles) {
        return Err(format!(
            "--max-triangles {max_triangles}: expected 1 to {MAX_TRIANGLE_BUDGET}"
        ));
    }
    let seed = Seed(preset.seed);
    let full_mesh = build_plant_mesh(&full.skeleton, preset, seed, None);
    let triangles_full = full_mesh.lods.first().map_or(0, |l| l.triangle_count());
    let mut tried = Vec::new();
    if triangles_full <= max_triangles {
        return Ok(TriangleFit {
            preset: preset.clone(),
            view: None,
            kept_fraction: 1.0,
            delta_e: 0.0,
            triangles: triangles_full,
            triangles_full,
            tried,
        });
    }
    let m = Measure::new(off, &full_mesh, preset, view)?;
    let px = plant_px(&full.skeleton, &view);
    let mut rules = Rules::FIRST_STEP;
    let mut best = apply(&rules, preset, px);
    if let Some(problem) = validate(&best).first() {
        return Err(format!("the first step down is not a valid preset: {problem}"));
    }
    let (mut delta_e, mut tris) = m.eval(&full.skeleton, &best)?;
    tried.push(Tried {
        knob: "lod.full_detail_height_px ×",
        value: rules.full_detail_multiple(),
        delta_e,
        triangles: tris,
        taken: true,
    });
    let mut open = [true; KNOBS];
    while tris > max_triangles {
        // (rules, preset, ΔE, triangles, index in `tried`) of the best try this round, and
        // whether it meets the budget.
        let mut round: Option<(Rules, Preset, f32, usize, usize, bool)> = None;
        for (k, is_open) in open.iter_mut().enumerate() {
            if !*is_open {
                continue;
            }
            // The knob's next value that saves triangles (a twig cut below the thinnest twig
            // saves none), or its last.
            let mut from = rules;
            let (r, p, e, n) = loop {
                let Some((r, knob, value)) = from.step(k) else {
                    break None;
                };
                let p = apply(&r, preset, px);
                if !validate(&p).is_empty() {
                    break None;
                }
                let (e, n) = m.try_knob(&mut tried, &full.skeleton, &p, (knob, value))?;
                if n < tris || r.step(k).is_none() {
                    break Some((r, p, e, n));
                }
                from = r;
            }
            .map_or((rules, best.clone(), f32::INFINITY, usize::MAX), |t| t);
            if n == usize::MAX {
                *is_open = false;
                continue;
            }
            let meets = n <= max_triangles;
            let better = match &round {
                None => n < tris,
                // A try within budget beats every try over it; among those within, the least ΔE.
                Some(c) if meets != c.5 => meets,
                Some(c) if meets => e < c.2,
                // Over budget: the least ΔE added per triangle saved.
                Some(c) => n < tris && cost(e - delta_e, tris - n) < cost(c.2 - delta_e, tris - c.3),
            };
            if better {
                round = Some((r, p, e, n, tried.len() - 1, meets));
            }
        }
        let Some((r, p, e, n, at, _)) = round else {
            return Err(format!(
                "--max-triangles {max_triangles}: cannot be met; the least this plant reaches at this view is {tris} \
                 triangles (twig cut {} px, tolerance {} px, full detail at {} px, ΔE {delta_e:.2})",
                best.lod.twig_cut_px, best.lod.tolerance_px, best.lod.full_detail_height_px
            ));
        };
        tried[at].taken = true;
        (rules, best, delta_e, tris) = (r, p, e, n);
    }
    Ok(TriangleFit {
        kept_fraction: finest_kept_fraction(&full.skeleton, &best, view),
        preset: best,
        view: Some(view),
        delta_e,
        triangles: tris,
        triangles_full,
        tried,
    })
}

/// Most levels a per-level budget may have (the chain's `lod.levels` range).
pub const MAX_LEVEL_BUDGETS: usize = 8;

/// Checks per-level triangle budgets (finest first): 1 to [`MAX_LEVEL_BUDGETS`] of them, each 1
/// to [`MAX_TRIANGLE_BUDGET`] and at most the one before. The message names no field: callers
/// put their flag's or field's name before it.
pub fn check_level_budgets(budgets: &[usize]) -> Result<(), String> {
    if budgets.is_empty() || budgets.len() > MAX_LEVEL_BUDGETS {
        return Err(format!(
            "{} budgets: expected 1 to {MAX_LEVEL_BUDGETS}, one per level, finest first",
            budgets.len()
        ));
    }
    if let Some(&n) = budgets.iter().find(|&&n| !(1..=MAX_TRIANGLE_BUDGET).contains(&n)) {
        return Err(format!("{n}: expected 1 to {MAX_TRIANGLE_BUDGET} triangles"));
    }
    if let Some(w) = budgets.windows(2).find(|w| w[1] > w[0]) {
        return Err(format!(
            "{} after {}: expected each level's budget at most the one before",
            w[1], w[0]
        ));
    }
    Ok(())
}

/// One budget per level (`--lod-triangles`, the editor's "triangles per level"): level k of
/// `full` (grown from `preset`) fitted like [`fit_triangles`] to `budgets[k]` at its own size,
/// the finest at `base` and each next level the preset's `lod.half_leaves_size_ratio` smaller
/// (farther by 1/h^k), each meshed alone with its fitted detail; the levels switch where the
/// preset's chain of `budgets.len()` levels for `base` switches. `on_fit(k, fit)` sees each
/// level's fit as it is made (the CLI prints its summary). An error names the level.
pub fn fit_level_triangles(
    off: &Offscreen,
    preset: &Preset,
    full: &Grown,
    base: ViewSpec,
    budgets: &[usize],
    mut on_fit: impl FnMut(usize, &TriangleFit),
) -> Result<PlantMesh, String> {
    check_level_budgets(budgets)?;
    let mut chain = preset.clone();
    chain.lod.levels = budgets.len() as u32;
    let h = chain.lod.half_leaves_size_ratio;
    let mut parts = Vec::with_capacity(budgets.len());
    for (k, &max) in budgets.iter().enumerate() {
        let at = ViewSpec {
            distance_m: base.distance_m / h.powi(k as i32),
            ..base
        };
        let fit = fit_triangles(off, &chain, full, at, max).map_err(|e| format!("LOD{k}: {e}"))?;
        on_fit(k, &fit);
        let mut one = fit.preset.clone();
        one.lod.levels = 1;
        parts.push(build_plant_mesh(&full.skeleton, &one, Seed(chain.seed), fit.view));
    }
    let extent_m = full.skeleton.stats().extent_m();
    let coverage: Vec<f32> = lod_chain(extent_m, &chain.geometry, &chain.lod, Some(base))
        .iter()
        .map(|l| l.screen_coverage)
        .collect();
    PlantMesh::from_finest_levels(parts, &coverage).ok_or_else(|| "no level was fitted".to_string())
}

/// `preset` with `rules` for a plant `px` tall at the view, its `lod.min_kept_fraction` lowered
/// to the λ the rules ask for: a game budget may need fewer leaves than the preset's floor (the
/// survivors grow so the leaf area stays the same).
fn apply(rules: &Rules, preset: &Preset, px: f32) -> Preset {
    let mut p = rules.apply(preset, px);
    let wanted = kept_fraction(1.0 / rules.full_detail_multiple(), p.lod.half_leaves_size_ratio, 0.0);
    p.lod.min_kept_fraction = p.lod.min_kept_fraction.min(wanted).max(MIN_KEPT_FRACTION);
    p
}

/// The least `lod.min_kept_fraction` a preset may have (its declared range).
const MIN_KEPT_FRACTION: f32 = 0.001;

/// ΔE added per triangle saved (a step that lowers the error counts as free).
fn cost(added_delta_e: f32, saved: usize) -> f32 {
    added_delta_e.max(0.0) / saved.max(1) as f32
}
