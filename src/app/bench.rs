//! The editor's frame benchmark (`sylva edit --bench-frames N`): frame intervals measured in the
//! real window, in three phases — idle (UI redrawn, scene unchanged), orbiting (the scene
//! re-rendered every frame), and orbiting while a large tree regrows on the worker thread.

use std::time::Instant;

use super::state::EditorState;
use super::viewport::Viewport;

/// Iterations the regrowth phase grows the preset to (at least), so it runs for seconds.
const REGROW_MIN_ITERATIONS: u32 = 90;

/// State of a running benchmark.
pub(crate) struct FrameBench {
    frames: u32,
    phase: usize,
    ms: [Vec<f64>; 3],
    ui_ms: [Vec<f64>; 3],
    last: Option<Instant>,
    grow_started: Option<Instant>,
}

impl FrameBench {
    /// A benchmark of `frames` frames per phase (the regrowth phase lasts as long as growth).
    pub(crate) fn new(frames: u32) -> Self {
        Self {
            frames: frames.max(10),
            phase: 0,
            ms: Default::default(),
            ui_ms: Default::default(),
            last: None,
            grow_started: None,
        }
    }

    /// Called once per frame with the CPU time the frame's UI code took (ms); returns the
    /// report when done.
    pub(crate) fn frame(&mut self, state: &mut EditorState, viewport: &mut Viewport, ui_ms: f64) -> Option<String> {
        let busy = state.growth_progress().is_some() || state.meshing();
        // The first plant must be on screen before anything is measured.
        if self.phase == 0 && self.last.is_none() && (busy || state.shown.is_none()) {
            return None;
        }
        if self.phase > 2 {
            return None;
        }
        let now = Instant::now();
        if let Some(t) = self.last.replace(now) {
            self.ms[self.phase].push(now.duration_since(t).as_secs_f64() * 1e3);
            self.ui_ms[self.phase].push(ui_ms);
        }
        if self.phase >= 1 {
            viewport.orbit(egui::vec2(3.0, 0.0));
        }
        match self.phase {
            0 | 1 if self.ms[self.phase].len() as u32 >= self.frames => {
                self.phase += 1;
                if self.phase == 2 {
                    let g = &mut state.doc.preset.growth;
                    g.iterations = (g.iterations * 5 / 2).max(REGROW_MIN_ITERATIONS);
                    state.commit();
                    self.grow_started = Some(now);
                }
                None
            }
            2 if !busy && self.ms[2].len() > 2 => {
                self.phase = 3;
                Some(self.report(state, viewport))
            }
            _ => None,
        }
    }

    fn report(&self, state: &EditorState, viewport: &Viewport) -> String {
        let quantile = |v: &[f64], f: f64| quantile(v, f).unwrap_or(f64::NAN);
        let stats = |k: usize| {
            let v = &self.ms[k];
            format!(
                "{} frames, median {:.1} ms, p95 {:.1} ms, worst {:.1} ms (UI code {:.1} ms)",
                v.len(),
                quantile(v, 0.5),
                quantile(v, 0.95),
                quantile(v, 1.0),
                quantile(&self.ui_ms[k], 0.5)
            )
        };
        let grown = state.grown.as_ref();
        format!(
            "frame benchmark on {}, viewport {:?} px rendered (resolution scale {:.2})\n  idle (scene unchanged): {}\n  orbiting:               {}\n  orbiting while regrowing to {} iterations ({} internodes, growth {:.2} s, {:.2} s until shown): {}",
            viewport.adapter_name().unwrap_or_else(|| "no GPU".into()),
            viewport.report.as_ref().map(|r| r.size_px),
            viewport.resolution_scale,
            stats(0),
            stats(1),
            state.doc.preset.growth.iterations,
            state.shown.as_ref().map_or(0, |s| s.stats.internodes),
            grown.map_or(0.0, |g| g.grow_secs),
            self.grow_started.map_or(0.0, |t| t.elapsed().as_secs_f64()),
            stats(2),
        )
    }
}

/// The `f` quantile (0–1, nearest rank) of `v`; `None` when empty.
pub(crate) fn quantile(v: &[f64], f: f64) -> Option<f64> {
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    let last = s.len().checked_sub(1)?;
    Some(s[((last as f64 * f.clamp(0.0, 1.0)).round() as usize).min(last)])
}
