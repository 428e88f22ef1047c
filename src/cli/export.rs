//! The view and LOD flags shared by `sylva grow --out` and `sylva batch`, and how their export
//! failures are reported (the export itself is [`crate::model::export::export_plant`]).

use std::path::Path;

use clap::Args;

use super::Failure;
use crate::model::export::{ExportError, ExportOptions, LodLayout, VertexEncoding, check_destination};
use crate::model::lod::ViewSpec;
use crate::model::preset::Preset;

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
    /// instead of f32: about 40 % smaller, every position within the chord tolerance.
    #[arg(long)]
    pub quantize: bool,
    /// Where the levels of detail go: msft (one file, the coarser levels chained by MSFT_lod;
    /// three.js shows the finest), nodes (one file, a node NAME_LOD<k> per level under a parent,
    /// Unity's LOD naming; viewers without LODs show every level) or files (NAME_LOD<k>.glb per
    /// level beside --out, and NAME_lods.json with each level's switch coverage and distance).
    #[arg(long, value_name = "LAYOUT", value_parser = LodLayout::parse)]
    pub lod_layout: Option<LodLayout>,
    /// At most N triangles in the finest level (a game budget, e.g. 15000): Sylva measures renders
    /// (GPU) of that level at the view (--view-distance, or the plant filling the screen) and
    /// picks the leaf pruning, twig cut-off and tube tolerance that meet it at the least error;
    /// the coarser levels follow from there. A budget the plant cannot meet says the least it
    /// reaches.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..=1_000_000_000))]
    pub max_triangles: Option<u64>,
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
            || self.max_triangles.is_some()
    }

    /// The export options for `view` (from [`Self::view`]).
    pub fn export_options(&self, view: Option<ViewSpec>) -> ExportOptions {
        ExportOptions {
            view,
            encoding: self.encoding(),
            layout: self.lod_layout.unwrap_or_default(),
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

    /// `preset` with `--lods` applied.
    pub fn apply(&self, preset: &Preset) -> Preset {
        let mut p = preset.clone();
        if let Some(n) = self.lods {
            p.lod.levels = n;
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

/// With `--max-triangles`: the preset and view that bring `grown`'s finest level within the
/// budget at the least measured error (printed to stderr), for the view given or the plant
/// filling the screen; without it, `preset` and `view` as they are.
#[cfg(feature = "render")]
pub(crate) fn fit_triangle_budget(
    lod: &LodArgs,
    preset: Preset,
    grown: &crate::model::growth::Grown,
    view: Option<ViewSpec>,
    file: &Path,
) -> Result<(Preset, Option<ViewSpec>), Failure> {
    use crate::render::triangle_budget::{filling_view, fit_triangles};
    let Some(max) = lod.max_triangles else {
        return Ok((preset, view));
    };
    let off = crate::render::offscreen::Offscreen::new().map_err(super::render_failure)?;
    let at = view.unwrap_or_else(|| filling_view(&preset, grown.skeleton.stats().extent_m()));
    let fit = fit_triangles(&off, &preset, grown, at, max as usize)
        .map_err(|e| Failure::input(format!("{e}: {}", file.display())))?;
    eprintln!("triangle budget {max}: {}", fit.summary());
    Ok((fit.preset, fit.view.or(view)))
}

/// Without the renderer there is nothing to measure with.
#[cfg(not(feature = "render"))]
pub(crate) fn fit_triangle_budget(
    lod: &LodArgs,
    preset: Preset,
    _: &crate::model::growth::Grown,
    view: Option<ViewSpec>,
    _: &Path,
) -> Result<(Preset, Option<ViewSpec>), Failure> {
    match lod.max_triangles {
        None => Ok((preset, view)),
        Some(_) => Err(Failure::input(
            "--max-triangles measures renders: this build has no renderer (feature `render`)",
        )),
    }
}
