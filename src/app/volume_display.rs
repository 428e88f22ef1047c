//! The growth volume drawn over the view: points on its surface (shell) or filling it (markers),
//! and the obstacles' surfaces, projected onto the viewport with the renderer's camera. Sampled
//! per shape and stamp on the CPU; while a stroke adds stamps only the new ones are sampled.

use glam::Vec3;

use super::viewport::Viewport;
use crate::model::environment::volume::{BrushStamp, GrowthVolume, Shape, StrokeMode};

/// How the volume is drawn over the view.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VolumeDisplay {
    /// Not drawn.
    Off,
    /// Points on its surface.
    Shell,
    /// Points filling it, like space colonisation's markers.
    Markers,
}

/// Lattice cells along a shape's or stamp's longest side when sampling it for display.
const DISPLAY_CELLS: f32 = 24.0;
/// Most points drawn per list.
const DISPLAY_MAX_POINTS: usize = 40_000;

/// Points sampled from a volume for display, and what they were sampled from.
#[derive(Default)]
pub(crate) struct DisplayCache {
    volume: Option<GrowthVolume>,
    display: Option<VolumeDisplay>,
    inside: Vec<Vec3>,
    obstacles: Vec<Vec3>,
    /// Points were only added to during a stroke: covered or erased ones are still there until
    /// the next full sampling.
    partial: bool,
}

impl DisplayCache {
    /// Brings the points up to date with `volume`. Stamps and obstacles appended since the last
    /// call are sampled alone (`incremental`, during a stroke: points the new balls cover or
    /// erase stay until the stroke ends); anything else, and the first call after a stroke,
    /// resamples everything.
    fn update(&mut self, volume: &GrowthVolume, display: VolumeDisplay, incremental: bool) {
        let same = self.display == Some(display) && self.volume.as_ref() == Some(volume);
        if same && (incremental || !self.partial) {
            return;
        }
        let appended = match (&self.volume, incremental && self.display == Some(display)) {
            (Some(old), true)
                if old.shapes == volume.shapes
                    && volume.obstacles.starts_with(&old.obstacles)
                    && volume.strokes.starts_with(&old.strokes) =>
            {
                Some((old.strokes.len(), old.obstacles.len()))
            }
            _ => None,
        };
        match appended {
            Some((strokes, obstacles)) => {
                sample_stamps(volume, display, &volume.strokes[strokes..], &mut self.inside);
                sample_obstacles(volume, &volume.obstacles[obstacles..], &mut self.obstacles);
                self.partial = true;
            }
            None => *self = sample_display(volume, display),
        }
        self.volume = Some(volume.clone());
        self.display = Some(display);
    }

    /// Draws the points over the viewport (call after the scene image).
    pub(crate) fn draw(
        &mut self,
        painter: &egui::Painter,
        viewport: &Viewport,
        volume: &GrowthVolume,
        display: VolumeDisplay,
        stroking: bool,
    ) {
        if display == VolumeDisplay::Off {
            return;
        }
        self.update(volume, display, stroking);
        let clip = viewport.clip_from_world();
        let obstacle = egui::Color32::from_rgba_unmultiplied(255, 90, 70, 90);
        let inside = match display {
            VolumeDisplay::Shell => egui::Color32::from_rgba_unmultiplied(120, 200, 255, 70),
            _ => egui::Color32::from_rgba_unmultiplied(200, 255, 160, 90),
        };
        let mut mesh = egui::Mesh::default();
        for (points, colour) in [(&self.inside, inside), (&self.obstacles, obstacle)] {
            for &p in points {
                if let Some(s) = viewport.project(&clip, p) {
                    mesh.add_colored_rect(egui::Rect::from_center_size(s, egui::vec2(2.5, 2.5)), colour);
                }
            }
        }
        painter.add(egui::Shape::mesh(mesh));
    }
}

/// Samples the volume for display: surface cells (Shell) or all inside cells (Markers, jittered
/// like markers), and the obstacles' surfaces. Each shape and stamp is sampled on a lattice of
/// its own size, so a small stamp far from the rest still shows and a big volume stays cheap.
fn sample_display(volume: &GrowthVolume, display: VolumeDisplay) -> DisplayCache {
    let mut inside = Vec::new();
    let mut obstacles = Vec::new();
    for (lo, hi) in volume.shapes.iter().map(Shape::bounds_m) {
        sample_grid(lo, hi, min_cell(volume.bounds_m()), &mut inside, |p, cell| {
            keep(volume.signed_distance_m(p), cell, display)
        });
    }
    sample_stamps(volume, display, &volume.strokes, &mut inside);
    sample_obstacles(volume, &volume.obstacles, &mut obstacles);
    DisplayCache {
        volume: Some(volume.clone()),
        display: Some(display),
        inside,
        obstacles,
        partial: false,
    }
}

/// Samples the shells of `shapes`, obstacles of `volume`, against all its obstacles.
fn sample_obstacles(volume: &GrowthVolume, shapes: &[Shape], out: &mut Vec<Vec3>) {
    let obstacle_volume = GrowthVolume {
        shapes: volume.obstacles.clone(),
        ..Default::default()
    };
    let obstacle_cell = min_cell(obstacle_volume.bounds_m());
    for (lo, hi) in shapes.iter().map(Shape::bounds_m) {
        sample_grid(lo, hi, obstacle_cell, out, |p, cell| {
            let d = obstacle_volume.signed_distance_m(p);
            d <= 0.0 && d > -cell
        });
    }
}

/// Cells no smaller than 1/80 of the whole: overlapping stamps do not pile up points.
fn min_cell(bounds: Option<(Vec3, Vec3)>) -> f32 {
    bounds.map_or(0.0, |(lo, hi)| (hi - lo).max_element() / 80.0)
}

/// Whether a point at signed distance `d` is drawn.
fn keep(d: f32, cell: f32, display: VolumeDisplay) -> bool {
    match display {
        VolumeDisplay::Shell => d <= 0.0 && d > -cell,
        _ => d <= 0.0,
    }
}

/// Samples the add-stamps among `stamps` against the whole volume.
fn sample_stamps(volume: &GrowthVolume, display: VolumeDisplay, stamps: &[BrushStamp], out: &mut Vec<Vec3>) {
    let cell = min_cell(volume.bounds_m());
    for s in stamps.iter().filter(|s| s.mode == StrokeMode::Add) {
        sample_grid(s.centre_m - s.radius_m, s.centre_m + s.radius_m, cell, out, |p, c| {
            keep(volume.signed_distance_m(p), c, display)
        });
    }
}

fn sample_grid(lo: Vec3, hi: Vec3, min_cell_m: f32, out: &mut Vec<Vec3>, keep: impl Fn(Vec3, f32) -> bool) {
    let size = (hi - lo).max(Vec3::splat(1e-3));
    if !size.is_finite() {
        return;
    }
    let cell = (size.max_element() / DISPLAY_CELLS).max(min_cell_m);
    if out.len() >= DISPLAY_MAX_POINTS {
        return;
    }
    let n = (size / cell).ceil().as_uvec3() + 1;
    let mut k = 0u32;
    for ix in 0..n.x {
        for iy in 0..n.y {
            for iz in 0..n.z {
                k = k.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
                let jitter = Vec3::new(
                    (k & 0xff) as f32 / 255.0 - 0.5,
                    ((k >> 8) & 0xff) as f32 / 255.0 - 0.5,
                    ((k >> 16) & 0xff) as f32 / 255.0 - 0.5,
                ) * 0.6;
                let p = lo + (Vec3::new(ix as f32, iy as f32, iz as f32) + jitter) * cell;
                if keep(p, cell) {
                    out.push(p);
                    if out.len() >= DISPLAY_MAX_POINTS {
                        return;
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_stroke_samples_only_its_new_stamps_and_the_end_resamples() {
        let mut v = GrowthVolume::sphere(Vec3::ZERO, 1.0);
        let mut cache = DisplayCache::default();
        cache.update(&v, VolumeDisplay::Shell, true);
        let before = cache.inside.len();
        v.add_stamp(BrushStamp {
            centre_m: Vec3::new(3.0, 0.0, 0.0),
            radius_m: 0.5,
            mode: StrokeMode::Add,
        });
        cache.update(&v, VolumeDisplay::Shell, true);
        let grown = cache.inside.len();
        assert!(grown > before, "the new stamp's shell was added");
        assert!(
            cache.inside[..before].iter().all(|p| p.length() < 1.01),
            "the old points stay"
        );
        // An erase stamp is not sampled during the stroke; obstacles painted are added alone.
        v.add_stamp(BrushStamp {
            centre_m: Vec3::new(0.0, 0.9, 0.0),
            radius_m: 0.5,
            mode: StrokeMode::Erase,
        });
        v.obstacles.push(Shape::Sphere {
            centre_m: Vec3::new(0.0, -2.0, 0.0),
            radius_m: 0.3,
        });
        cache.update(&v, VolumeDisplay::Shell, true);
        assert_eq!(cache.inside.len(), grown, "the erase stamp waits for the stroke's end");
        let erased = |points: &[Vec3]| {
            points
                .iter()
                .filter(|p| p.distance(Vec3::new(0.0, 0.9, 0.0)) < 0.49)
                .count()
        };
        assert!(erased(&cache.inside) > 0, "stale points inside the erased ball");
        assert!(!cache.obstacles.is_empty(), "the painted obstacle shows at once");
        // The stroke ends (same volume, not incremental): resampled, the erased points gone.
        cache.update(&v, VolumeDisplay::Shell, false);
        let fresh = sample_display(&v, VolumeDisplay::Shell);
        assert_eq!(cache.inside, fresh.inside);
        assert_eq!(cache.obstacles, fresh.obstacles);
        assert_eq!(erased(&cache.inside), 0, "points the erase stamp removed are gone");
        assert!(!cache.partial);
        cache.update(&v, VolumeDisplay::Markers, false);
        assert!(cache.inside.len() > grown, "markers fill the inside");
    }

    #[test]
    fn the_display_samples_the_shell_and_the_inside() {
        let mut v = GrowthVolume::sphere(Vec3::new(0.0, 2.5, 0.0), 3.0);
        v.obstacles.push(Shape::Box {
            centre_m: Vec3::new(3.0, 1.0, 0.0),
            half_extents_m: Vec3::splat(0.5),
        });
        let shell = sample_display(&v, VolumeDisplay::Shell);
        let inside = sample_display(&v, VolumeDisplay::Markers);
        assert!(shell.inside.len() > 1000, "{}", shell.inside.len());
        assert!(inside.inside.len() > 3 * shell.inside.len());
        assert!(!shell.obstacles.is_empty());
        for p in &shell.inside {
            let d = v.signed_distance_m(*p);
            assert!(d <= 0.0 && d > -6.0 / DISPLAY_CELLS, "{p} at {d}");
        }
    }
}
