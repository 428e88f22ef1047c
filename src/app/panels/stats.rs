//! The stats panel: skeleton, leaves, triangles per level, timings.

use crate::app::state::EditorState;
use crate::app::viewport::Viewport;

/// Stats: skeleton, leaves, triangles per level, timings.
pub(crate) fn stats(ui: &mut egui::Ui, state: &EditorState, viewport: &Viewport, frame_ms: Option<f64>) {
    ui.heading("Stats");
    egui::Grid::new("stats").num_columns(2).show(ui, |ui| {
        let row = |ui: &mut egui::Ui, k: &str, v: String| {
            ui.label(k);
            ui.label(v);
            ui.end_row();
        };
        if let Some(s) = &state.shown {
            let growing = if s.preview { " (growing)" } else { "" };
            row(ui, "iteration", format!("{}{growing}", s.iteration));
            row(ui, "internodes", s.stats.internodes.to_string());
            row(ui, "leaves", s.mesh.leaves.len().to_string());
            row(ui, "height", format!("{:.2} m", s.stats.height_m));
            row(ui, "triangles per LOD", format!("{:?}", s.mesh.triangles_per_lod()));
            row(ui, "mesh", format!("{:.0} ms", s.mesh_secs * 1e3));
            if let Some(secs) = s.impostor_secs {
                row(ui, "impostor bake", format!("{:.0} ms", secs * 1e3));
            }
            if let Some(e) = &s.impostor_error {
                row(ui, "impostor", e.clone());
            }
        }
        if let Some(g) = &state.grown {
            row(
                ui,
                "growth",
                format!("{:.0} ms ({:?})", g.grow_secs * 1e3, g.report.stop_reason),
            );
            row(ui, "snapshots", g.snapshots.memory_report());
            row(ui, "snapshots of", g.snapshots.stride_report());
        }
        if let Some(r) = &viewport.report {
            row(
                ui,
                "leaves drawn",
                format!("{} (λ {:.3})", r.frame.leaves_drawn, r.frame.lod.kept_fraction),
            );
            row(ui, "level drawn", r.level_drawn());
            row(ui, "render size", format!("{}×{} px", r.size_px[0], r.size_px[1]));
            row(ui, "encode", format!("{:.1} ms", r.encode_ms));
        }
        if let Some(ms) = frame_ms {
            row(ui, "frame", format!("{ms:.1} ms"));
        }
    });
}
