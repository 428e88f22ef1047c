//! The view and LOD flags shared by `sylva grow --out` and `sylva batch`, and how their export
//! failures are reported (the export itself is [`crate::model::export::export_plant`]).

use std::path::Path;

use clap::Args;

use super::Failure;
use crate::model::export::{ExportError, ExportOptions, LodLayout, VertexEncoding, check_destination};
use crate::model::lod::ViewSpec;
use crate::model::lod::impostor::ImpostorBake;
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
    /// instead of f32: about 40 % smaller, every position within the chord tolerance.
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

    /// `preset` with `--lods` and `--impostor` applied.
    pub fn apply(&self, preset: &Preset) -> Preset {
        let mut p = preset.clone();
        if let Some(n) = self.lods {
            p.lod.levels = n;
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
