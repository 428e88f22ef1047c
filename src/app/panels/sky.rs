//! The sky and light panel: turbidity, sun, exposure, transmission (the document's preview
//! settings, undoable, not saved in the preset).

use crate::app::state::EditorState;

/// Sky and light: turbidity, sun, exposure, transmission.
pub(crate) fn sky_panel(ui: &mut egui::Ui, state: &mut EditorState) {
    egui::CollapsingHeader::new("Sky and light").show(ui, |ui| {
        let settings = &mut state.doc.sky;
        let sky = &mut settings.sky;
        ui.add(egui::Slider::new(&mut sky.turbidity, 2.0..=10.0).text("turbidity"))
            .on_hover_text("Haze of the Preetham sky: 2 very clear, 3 clear, 6 hazy, 10 very hazy.");
        let mut elev = sky.sun_elevation_rad.to_degrees();
        if ui
            .add(
                egui::Slider::new(&mut elev, -18.0..=90.0)
                    .text("sun elevation")
                    .suffix("°"),
            )
            .on_hover_text("Sun height above the horizon; below 0 the sky dims through twilight.")
            .changed()
        {
            sky.sun_elevation_rad = elev.to_radians();
        }
        let mut az = sky.sun_azimuth_rad.to_degrees();
        if ui
            .add(egui::Slider::new(&mut az, 0.0..=360.0).text("sun azimuth").suffix("°"))
            .on_hover_text("Sun direction clockwise from north (−Z): 90° east (+X), 180° south (+Z).")
            .changed()
        {
            sky.sun_azimuth_rad = az.to_radians();
        }
        ui.add(
            egui::Slider::new(&mut settings.exposure_compensation_ev, -4.0..=4.0)
                .text("exposure")
                .suffix(" EV"),
        )
        .on_hover_text("Compensation on the metered exposure (+1 EV is twice as bright).");
        ui.checkbox(&mut settings.leaf_transmission, "leaf transmission")
            .on_hover_text("Light through the leaves (KHR_materials_diffuse_transmission); off to see what it adds.");
        ui.checkbox(&mut settings.sun_disc, "sun disc");
    });
}
