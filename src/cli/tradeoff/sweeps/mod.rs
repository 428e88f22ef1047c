//! The knobs, each swept from fine to coarse and measured against its finest setting: one file
//! per family (growth, geometry, leaves, twig area compensation, the impostor, rendering, the export's vertex
//! encoding, the error-budget fits), sharing the row and
//! sweep types and the helpers here.

mod encoding;
mod fits;
mod geometry;
mod growth;
mod impostors;
mod leaves;
mod rendering;
mod twigs;

pub(crate) use encoding::vertex_encoding;
pub(crate) use fits::scene_fits;
pub(crate) use geometry::geometry;
pub(crate) use growth::growth;
pub(crate) use impostors::impostors;
pub(crate) use leaves::leaves;
pub(crate) use rendering::rendering;
pub(crate) use twigs::twig_compensation;

use super::plot::Series;
use crate::model::preset::Preset;

/// One setting's row: its name, then cost and error figures in the sweep's column order.
pub(super) struct Row {
    /// The setting ("0.05 m").
    pub setting: String,
    /// Cost figures.
    pub costs: Vec<f64>,
    /// Error figures.
    pub errors: Vec<f64>,
}

/// A measured sweep: a table and the series of its plot.
pub(super) struct Sweep {
    /// The sweep's heading in the report.
    pub title: String,
    /// What was swept and what the reference is.
    pub about: String,
    /// Names of the cost columns (the first is the plot's x).
    pub cost_names: Vec<&'static str>,
    /// Names of the error columns (the first is the plot's y).
    pub error_names: Vec<&'static str>,
    /// Rows, finest first.
    pub rows: Vec<Row>,
    /// The plot's lines (one per group of rows).
    pub series: Vec<Series>,
    /// Plot x on a log scale.
    pub log_x: bool,
    /// File stem of the plot.
    pub id: &'static str,
}

/// How much of each sweep to run.
#[derive(Clone, Copy, Debug)]
pub(super) struct Plan {
    /// Fewer settings and distances (tests).
    pub quick: bool,
}

pub(super) fn pick<T: Copy>(plan: Plan, all: &[T], quick: &[usize]) -> Vec<T> {
    if plan.quick {
        quick.iter().map(|&k| all[k]).collect()
    } else {
        all.to_vec()
    }
}

/// `base` once per value, set by `set` and labelled from the result by `label`.
pub(super) fn vary<T>(
    base: &Preset,
    values: Vec<T>,
    set: impl Fn(&mut Preset, T),
    label: impl Fn(&Preset) -> String,
) -> Vec<(String, Preset)> {
    values
        .into_iter()
        .map(|v| {
            let mut p = base.clone();
            set(&mut p, v);
            (label(&p), p)
        })
        .collect()
}

/// Error columns of a sweep that changes the mesh: the image against the reference and the
/// sampled distance of its surface from the reference's (`surface_errors`' values).
pub(super) const SURFACE_ERROR_NAMES: [&str; 5] = [
    "ΔE mean",
    "silhouette diff",
    "ΔE p95",
    "Hausdorff mm",
    "mean distance mm",
];

/// The [`SURFACE_ERROR_NAMES`] columns of one row.
pub(super) fn surface_errors(
    d: &crate::model::image_diff::ImageDiff,
    g: &crate::model::mesh::distance::SurfaceDistance,
) -> Vec<f64> {
    vec![
        d.mean_delta_e as f64,
        d.silhouette_difference as f64,
        d.p95_delta_e as f64,
        g.hausdorff_m as f64 * 1e3,
        g.mean_m as f64 * 1e3,
    ]
}

/// The one plot line of a sweep: its first cost column against its first error column.
pub(super) fn first_columns(id: &str, rows: &[Row]) -> Vec<Series> {
    vec![Series {
        label: id.into(),
        points: rows.iter().map(|r| (r.costs[0], r.errors[0])).collect(),
    }]
}
