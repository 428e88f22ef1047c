//! The view panel: level of detail, contrast correction, ground grid, wind, resolution.

use crate::app::viewport::{RESOLUTION_SCALE, Viewport};
use crate::model::wind::bend::MAX_STRENGTH;

/// View options: level of detail distance, grid, resolution.
pub(crate) fn view_panel(ui: &mut egui::Ui, viewport: &mut Viewport) {
    ui.heading("View");
    ui.checkbox(&mut viewport.full_detail, "full detail")
        .on_hover_text("Every leaf and the finest bark, whatever the distance (never the impostor).");
    ui.add_enabled_ui(!viewport.full_detail, |ui| {
        ui.checkbox(&mut viewport.lod_from_camera, "detail from camera distance")
            .on_hover_text(
                "Stochastic pruning follows the camera: zoom out and leaves thin out, the survivors grow; below \
                 lod.impostor_height_px the impostor, when the preset has one, stands in for the plant.",
            );
        ui.add_enabled(
            !viewport.lod_from_camera,
            egui::Slider::new(&mut viewport.lod_distance_m, 1.0..=2000.0)
                .logarithmic(true)
                .text("LOD distance")
                .suffix(" m"),
        )
        .on_hover_text("Distance the level of detail is chosen for (the camera stays where it is).");
    });
    ui.add_enabled(
        !viewport.full_detail,
        egui::Checkbox::new(&mut viewport.contrast_correction, "contrast correction"),
    )
    .on_hover_text(
        "Pull each kept leaf's shading toward the plant's mean by √λ (Cook et al. 2007): fewer leaves behind a \
         pixel vary more. docs/tradeoff measures what it buys (little, on the oak).",
    );
    let mut grid = viewport.grid_m.is_some();
    ui.horizontal(|ui| {
        ui.checkbox(&mut grid, "ground grid");
        let mut spacing = viewport.grid_m.unwrap_or(1.0);
        ui.add_enabled(
            grid,
            egui::DragValue::new(&mut spacing).range(0.01..=100.0).suffix(" m"),
        );
        viewport.grid_m = grid.then_some(spacing);
    });
    wind_controls(ui, viewport);
    ui.add(egui::Slider::new(&mut viewport.resolution_scale, RESOLUTION_SCALE).text("resolution"))
        .on_hover_text("Fraction of the window's pixels rendered; lower is faster on software drivers.");
    ui.label(format!("camera distance {:.1} m", viewport.camera.distance_m));
}

/// Wind on or off, its strength, direction and gusts (docs/wind.md): the preview bends bark,
/// leaves and shadows as an engine reading the exported `_WIND_*` attributes would.
fn wind_controls(ui: &mut egui::Ui, viewport: &mut Viewport) {
    ui.checkbox(&mut viewport.wind_on, "wind").on_hover_text(
        "Animate the plant in wind: the trunk sways, branches bend about where they grow from, leaves flutter. \
         Time runs only while this is on; a stand in wind draws a quarter of its leaves.",
    );
    ui.add_enabled_ui(viewport.wind_on, |ui| {
        let w = &mut viewport.wind;
        ui.add(egui::Slider::new(&mut w.strength, 0.0..=MAX_STRENGTH).text("strength"))
            .on_hover_text("0 still, 1 a gale: every bend grows in proportion.");
        let mut toward_deg = w.direction_rad.to_degrees().rem_euclid(360.0);
        ui.add(
            egui::Slider::new(&mut toward_deg, 0.0..=360.0)
                .text("blows toward")
                .suffix("°"),
        )
        .on_hover_text("Direction the wind blows toward, clockwise from north as the sun's azimuth (90° = east).");
        w.direction_rad = toward_deg.to_radians();
        ui.add(
            egui::Slider::new(&mut w.gust_frequency_hz, 0.01..=2.0)
                .logarithmic(true)
                .text("gusts")
                .suffix(" Hz"),
        )
        .on_hover_text("How often the wind swells and eases.");
    });
}
