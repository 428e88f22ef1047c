//! The view and LOD flags shared by `sylva grow --out` and `sylva batch`, and how their export
//! failures are reported (the export itself is [`crate::model::export::export_plant`]).

use std::path::Path;

use clap::Args;

use super::Failure;
use crate::model::export::{ExportError, ExportOptions, LodLayout, VertexEncoding, WindData, check_destination};
use crate::model::lod::ViewSpec;
use crate::model::mesh::plant::ImpostorBake;
use crate::model::preset::{ImpostorKind, Preset};

/// Level-of-detail, "model only what a scene requires" and attribute-encoding flags.
#[derive(Clone, Debug, Default, Args)]
pub struct LodArgs {
    /// Levels of detail in the export, 1–8 (default: the preset's lod.levels); a level that
    /// would repeat the one before (a far view) is merged into it.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=8))]
    pub lods: Option<u32>,
    /// Closest distance (m) the plant will be seen from: detail that would not show there is left
    /// out. Needs --screen-height-px.
    #[arg(long, value_name = "M", requires = "screen_height_px", allow_negative_numbers = true)]
    pub view_distance: Option<f32>,
    /// Screen (image) height in pixels for --view-distance.
    #[arg(long, value_name = "PX", requires = "view_distance")]
    pub screen_height_px: Option<f32>,
    /// Vertical field of view in degrees for --view-distance (default 45).
    #[arg(long, value_name = "DEG", requires = "view_distance")]
    pub fov_deg: Option<f32>,
    /// Write 16- and 8-bit vertex attributes (KHR_mesh_quantization, a required extension)
    /// instead of f32: about 40 % smaller (20 % with the wind data, which stays f32), every
    /// position within the chord tolerance.
    #[arg(long)]
    pub quantize: bool,
    /// Where the levels of detail go: msft (one file, the coarser levels chained by MSFT_lod;
    /// three.js shows the finest), nodes (one file, a node NAME_LOD<k> per level under a parent,
    /// Unity's LOD naming; viewers without LODs show every level) or files (NAME_LOD<k>.glb per
    /// level beside --out, and NAME_lods.json with each level's switch coverage and distance).
    #[arg(long, value_name = "LAYOUT", value_parser = LodLayout::parse)]
    pub lod_layout: Option<LodLayout>,
    /// The last level: off, or billboards (crossed quads with an atlas of albedo and normals
    /// baked by the renderer, drawn below lod.impostor_height_px); default: the preset's
    /// lod.impostor.
    #[arg(long, value_name = "KIND", value_parser = parse_impostor)]
    pub impostor: Option<ImpostorKind>,
    /// At most N triangles in the finest level (a game budget, e.g. 15000): Sylva measures renders
    /// (GPU) of that level at the view (--view-distance, or the plant filling the screen) and
    /// picks the leaf pruning, twig cut-off and tube tolerance that meet it at the least error;
    /// the coarser levels follow from there. A budget the plant cannot meet says the least it
    /// reaches.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..=1_000_000_000))]
    pub max_triangles: Option<u64>,
    /// At most a, b, c… triangles in each level, finest first (one level per number): each level
    /// is fitted like --max-triangles at its own size (the finest level's view, each next level
    /// the preset's lod.half_leaves_size_ratio smaller).
    #[arg(
        long,
        value_name = "A,B,C",
        value_delimiter = ',',
        num_args = 1..=8,
        conflicts_with_all = ["max_triangles", "lods"],
        value_parser = clap::value_parser!(u64).range(1..=1_000_000_000)
    )]
    pub lod_triangles: Vec<u64>,
    /// Wind data for engines' wind shaders (docs/wind.md): off (default: the attributes double a
    /// file), attributes (_WIND_ANCHOR_1, _WIND_ANCHOR_2, _WIND_BRANCH, _WIND_PARAMS on every bark
    /// and leaf vertex) or colour (those, and COLOR_0 packed for engines that read only vertex
    /// colours, replacing bark tints and leaf colours). Scenes take it too.
    #[arg(long, value_name = "KIND", value_parser = WindData::parse)]
    pub wind_data: Option<WindData>,
}

/// `--impostor off|billboards`.
fn parse_impostor(name: &str) -> Result<ImpostorKind, String> {
    match name {
        "off" => Ok(ImpostorKind::Off),
        "billboards" => Ok(ImpostorKind::Billboards),
        _ => Err(format!("--impostor = {name:?}: expected one of off, billboards")),
    }
}

/// The renderer's impostor baker (a headless device of its own) when `wanted`: an export of a
/// preset whose `lod.impostor` is not none needs one. Without the `render` feature there is
/// none, and such an export fails with [`crate::model::export::ExportError::NoImpostorBaker`].
#[cfg(feature = "render")]
pub(crate) fn impostor_baker(wanted: bool) -> Result<Option<Box<dyn ImpostorBake>>, Failure> {
    if !wanted {
        return Ok(None);
    }
    let baker = crate::render::impostor::ImpostorBaker::new().map_err(super::render_failure)?;
    Ok(Some(Box::new(baker)))
}

/// Without the renderer nothing can bake (the export says so in one line).
#[cfg(not(feature = "render"))]
pub(crate) fn impostor_baker(_wanted: bool) -> Result<Option<Box<dyn ImpostorBake>>, Failure> {
    Ok(None)
}

/// The field of view when `--fov-deg` is not given (degrees).
pub(crate) const DEFAULT_FOV_DEG: f32 = 45.0;

impl LodArgs {
    /// True when any of these flags was given.
    pub fn is_set(&self) -> bool {
        self.lods.is_some()
            || self.view_distance.is_some()
            || self.screen_height_px.is_some()
            || self.fov_deg.is_some()
            || self.quantize
            || self.lod_layout.is_some()
            || self.impostor.is_some()
            || self.max_triangles.is_some()
            || !self.lod_triangles.is_empty()
            || self.wind_data.is_some()
    }

    /// The export options for `view` (from [`Self::view`]).
    pub fn export_options<'a>(
        &self,
        view: Option<ViewSpec>,
        impostor: Option<&'a dyn ImpostorBake>,
    ) -> ExportOptions<'a> {
        ExportOptions {
            view,
            encoding: self.encoding(),
            layout: self.lod_layout.unwrap_or_default(),
            impostor,
            wind: self.wind_data.unwrap_or_default(),
        }
    }

    /// How the export stores its vertex attributes.
    pub fn encoding(&self) -> VertexEncoding {
        if self.quantize {
            VertexEncoding::Quantized
        } else {
            VertexEncoding::Float
        }
    }

    /// The view, checked, if one was given.
    pub fn view(&self) -> Result<Option<ViewSpec>, Failure> {
        let (Some(d), Some(px)) = (self.view_distance, self.screen_height_px) else {
            return Ok(None);
        };
        if !(d > 0.0 && d <= 1e7) {
            return Err(Failure::input(format!(
                "--view-distance = {d}: expected greater than 0, at most 1e7 m"
            )));
        }
        super::check_range("--screen-height-px", px as f64, 1.0, 100_000.0)?;
        let fov_deg = self.fov_deg.unwrap_or(DEFAULT_FOV_DEG);
        super::check_range("--fov-deg", fov_deg as f64, 0.1, 179.0)?;
        Ok(Some(ViewSpec {
            distance_m: d,
            screen_height_px: px,
            fov_y_rad: fov_deg.to_radians(),
        }))
    }

    /// `preset` with `--lods` (or as many levels as `--lod-triangles` budgets) and `--impostor`
    /// applied.
    pub fn apply(&self, preset: &Preset) -> Preset {
        let mut p = preset.clone();
        if let Some(n) = self.lods {
            p.lod.levels = n;
        }
        if !self.lod_triangles.is_empty() {
            p.lod.levels = self.lod_triangles.len() as u32;
        }
        if let Some(kind) = self.impostor {
            p.lod.impostor = kind;
        }
        p
    }
}

/// Checks an export path before any work (see [`check_destination`]); bad paths are input errors.
pub(crate) fn check_out_path(out: &Path) -> Result<(), Failure> {
    check_destination(out).map(|_| ()).map_err(Failure::input)
}

/// An export failure with its exit code: 2 for a request that was wrong, 1 otherwise.
pub(crate) fn export_failure(e: ExportError) -> Failure {
    if e.is_bad_request() {
        Failure::input(e)
    } else {
        Failure::other(e)
    }
}

/// What a triangle budget chose: the preset and view to mesh with, or (per-level budgets) the
/// plant already meshed level by level.
pub(crate) struct Budgeted {
    /// The preset (fitted for `--max-triangles`).
    pub preset: Preset,
    /// The view to mesh for.
    pub view: Option<ViewSpec>,
    /// With `--lod-triangles`: every level, each fitted to its budget.
    pub meshed: Option<crate::model::mesh::plant::PlantMesh>,
}

/// Exports `skeleton` as `budgeted` says: meshed from its preset and view, or its levels as fitted.
pub(crate) fn export_budgeted(
    skeleton: &crate::model::skeleton::Skeleton,
    budgeted: Budgeted,
    origin: crate::model::export::Origin<'_>,
    lod: &LodArgs,
    impostor: Option<&dyn ImpostorBake>,
    out: &Path,
) -> Result<(crate::model::mesh::plant::PlantMesh, crate::model::export::ExportReport), Failure> {
    let options = lod.export_options(budgeted.view, impostor);
    let start = std::time::Instant::now();
    let plant = match budgeted.meshed {
        None => crate::model::mesh::plant::build_plant_mesh_with(
            skeleton,
            &budgeted.preset,
            origin.seed,
            budgeted.view,
            options.wind.mesh_wind(),
        ),
        Some(plant) => plant,
    };
    crate::model::export::export_meshed_plant(plant, &budgeted.preset, origin, &options, start, out)
        .map_err(export_failure)
}

/// With `--max-triangles` or `--lod-triangles`: the detail that brings `grown`'s levels within
/// their budgets at the least measured error (printed to stderr), for the view given or the plant
/// filling the screen; without them, `preset` and `view` as they are.
#[cfg(feature = "render")]
pub(crate) fn fit_triangle_budget(
    lod: &LodArgs,
    preset: Preset,
    grown: &crate::model::growth::Grown,
    view: Option<ViewSpec>,
    file: &Path,
) -> Result<Budgeted, Failure> {
    use crate::render::triangle_budget::{check_level_budgets, filling_view, fit_level_triangles, fit_triangles};
    let budgets: Vec<u64> = match lod.max_triangles {
        Some(max) => vec![max],
        None => lod.lod_triangles.clone(),
    };
    if budgets.is_empty() {
        return Ok(Budgeted {
            preset,
            view,
            meshed: None,
        });
    }
    let budgets: Vec<usize> = budgets.iter().map(|&n| n as usize).collect();
    if lod.max_triangles.is_none() {
        check_level_budgets(&budgets).map_err(|e| Failure::input(format!("--lod-triangles: {e}")))?;
    }
    let off = crate::render::offscreen::Offscreen::new().map_err(super::render_failure)?;
    let extent_m = grown.skeleton.stats().extent_m();
    let base = view.unwrap_or_else(|| filling_view(&preset, extent_m));
    let unmet = |e: String| Failure::input(format!("{e}: {}", file.display()));
    if lod.max_triangles.is_some() {
        let fit = fit_triangles(&off, &preset, grown, base, budgets[0]).map_err(unmet)?;
        eprintln!("triangle budget {}: {}", budgets[0], fit.summary());
        return Ok(Budgeted {
            preset: fit.preset,
            view: fit.view.or(view),
            meshed: None,
        });
    }
    let meshed = fit_level_triangles(&off, &preset, grown, base, &budgets, |k, fit| {
        eprintln!("triangle budget {}: {}", budgets[k], fit.summary());
    })
    .map_err(unmet)?;
    Ok(Budgeted {
        preset,
        view,
        meshed: Some(meshed),
    })
}

/// Without the renderer there is nothing to measure with.
#[cfg(not(feature = "render"))]
pub(crate) fn fit_triangle_budget(
    lod: &LodArgs,
    preset: Preset,
    _: &crate::model::growth::Grown,
    view: Option<ViewSpec>,
    _: &Path,
) -> Result<Budgeted, Failure> {
    if lod.max_triangles.is_none() && lod.lod_triangles.is_empty() {
        return Ok(Budgeted {
            preset,
            view,
            meshed: None,
        });
    }
    Err(Failure::input(
        "--max-triangles and --lod-triangles measure renders: this build has no renderer (feature `render`)",
    ))
}
