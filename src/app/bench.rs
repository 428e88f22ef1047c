//! The editor's frame benchmark (`sylva edit --bench-frames N`): frame intervals measured in the
//! real window, in three phases — idle (UI redrawn, scene unchanged), orbiting (the scene
//! re-rendered every frame), and orbiting while a large tree regrows on the worker thread.

use std::time::Instant;

use super::state::EditorState;
use super::viewport::Viewport;

/// Iterations the regrowth phase grows the preset to (at least), so it runs for seconds.
const REGROW_MIN_ITERATIONS: u32 = 90;

/// Iterations the regrowth phase grows a preset of `iterations` to unless told: 2.5× a young
/// tree's (at least [`REGROW_MIN_ITERATIONS`]), a mature tree's plus ten years (2.5× a
/// 100-year oak would only shed what it grows).
pub(crate) fn default_regrow_iterations(iterations: u32) -> u32 {
    (iterations * 5 / 2).min(iterations + 10).max(REGROW_MIN_ITERATIONS)
}

/// State of a running benchmark.
pub(crate) struct FrameBench {
    frames: u32,
    phase: usize,
    ms: [Vec<f64>; 3],
    ui_ms: [Vec<f64>; 3],
    last: Option<Instant>,
    grow_started: Option<Instant>,
    regrow_iterations: Option<u32>,
    /// Seconds from the regrowth's start to the first growing preview on screen.
    first_preview_secs: Option<f64>,
    /// Growing previews uploaded during the regrowth.
    previews: u32,
    last_preview_version: u64,
    /// What the orbiting phase drew (level, triangles, leaves), taken at its end.
    orbit_drawn: String,
}

impl FrameBench {
    /// A benchmark of `frames` frames per phase (the regrowth phase lasts as long as growth),
    /// regrowing to `regrow_iterations` (default: [`default_regrow_iterations`]).
    pub(crate) fn new(frames: u32, regrow_iterations: Option<u32>) -> Self {
        Self {
            frames: frames.max(10),
            phase: 0,
            ms: Default::default(),
            ui_ms: Default::default(),
            last: None,
            grow_started: None,
            regrow_iterations,
            first_preview_secs: None,
            previews: 0,
            last_preview_version: 0,
            orbit_drawn: String::new(),
        }
    }

    /// Called once per frame with the CPU time the frame's UI code took (ms); returns the
    /// report when done.
    pub(crate) fn frame(&mut self, state: &mut EditorState, viewport: &mut Viewport, ui_ms: f64) -> Option<String> {
        let busy = state.growth_progress().is_some()
            || state.meshing()
            || viewport.uploading()
            || (viewport.adapter_name().is_some() && viewport.uploaded_version() != state.shown_version);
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
        if self.phase == 2 && viewport.showing_preview() && self.last_preview_version != viewport.uploaded_version() {
            self.last_preview_version = viewport.uploaded_version();
            self.previews += 1;
            let since = self.grow_started.map_or(0.0, |t| t.elapsed().as_secs_f64());
            self.first_preview_secs.get_or_insert(since);
        }
        match self.phase {
            0 | 1 if self.ms[self.phase].len() as u32 >= self.frames => {
                self.phase += 1;
                if self.phase == 2 {
                    self.orbit_drawn = drawn(state, viewport);
                    let g = &mut state.doc.preset.growth;
                    g.iterations = self
                        .regrow_iterations
                        .unwrap_or_else(|| default_regrow_iterations(g.iterations));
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
        let drawn = &self.orbit_drawn;
        let previews = match self.first_preview_secs {
            Some(first) => format!("{} growing previews shown, the first after {first:.2} s", self.previews),
            None => "no growing preview shown".into(),
        };
        format!(
            "frame benchmark on {}, viewport {:?} px rendered (resolution scale {:.2}){drawn}\n  idle (scene unchanged): {}\n  orbiting:               {}\n  orbiting while regrowing to {} iterations ({} internodes, growth {:.2} s, {:.2} s until shown; {previews}): {}",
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

/// What the last frame drew: ", bark level 1 (412,000 triangles), 80,000 of 260,000 leaves (λ 0.31)".
fn drawn(state: &EditorState, viewport: &Viewport) -> String {
    let (Some(r), Some(shown)) = (viewport.report.as_ref(), state.shown.as_ref()) else {
        return String::new();
    };
    let level = r.frame.lod.bark_level;
    let triangles = shown.mesh.triangles_per_lod().get(level).copied().unwrap_or(0);
    format!(
        ", bark level {level} of {} ({triangles} triangles), {} of {} leaves drawn (λ {:.3})",
        shown.mesh.lods.len(),
        r.frame.leaves_drawn,
        shown.mesh.leaves.len(),
        r.frame.lod.kept_fraction
    )
}

/// The `f` quantile (0–1, nearest rank) of `v`; `None` when empty.
pub(crate) fn quantile(v: &[f64], f: f64) -> Option<f64> {
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    let last = s.len().checked_sub(1)?;
    Some(s[((last as f64 * f.clamp(0.0, 1.0)).round() as usize).min(last)])
}
