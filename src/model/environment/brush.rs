//! Painting growth volumes: turning a mouse drag into evenly spaced brush stamps and applying
//! them.
//!
//! The editor turns the cursor into a [`Ray`](super::ray::Ray), [`pick`](super::ray::pick)s a
//! [`SurfaceHit`] per mouse move, feeds the hits to a [`Stroke`] and [`apply`]s the [`Stamp`]s
//! it returns. Plant space throughout (m, Y up). Nothing here panics or loops unboundedly on any
//! f32 input: NaN, infinities and zero vectors give `None` or are ignored.

use glam::{DVec3, Vec3};

use super::ray::{PaintOn, SurfaceHit, unit};
use super::volume::{BrushStamp, GrowthVolume, Shape, StrokeMode};

/// Smallest brush radius (m); smaller, zero, negative and NaN radii clamp to it.
pub const MIN_RADIUS_M: f32 = 1e-3;
/// Largest brush radius (m); larger and infinite radii clamp to it.
pub const MAX_RADIUS_M: f32 = 100.0;
/// Most stamps one [`Stroke::add`] returns, so a wild jump of the cursor cannot exhaust memory.
pub const MAX_STAMPS_PER_ADD: usize = 4096;
/// Which list a brush edits.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BrushTarget {
    /// The growth volume's painted strokes ([`GrowthVolume::strokes`]).
    Volume,
    /// The obstacles ([`GrowthVolume::obstacles`]): Add paints obstacle spheres, Erase removes
    /// obstacle spheres whose centre lies inside the brush ball (other obstacle shapes stay).
    Obstacle,
}

/// A ball brush.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Brush {
    /// Ball radius (m); used clamped to [`MIN_RADIUS_M`]–[`MAX_RADIUS_M`] (NaN → minimum).
    pub radius_m: f32,
    /// How far each stamp builds out of (Add) or digs into (Erase) the painted surface, 0–1:
    /// the ball centre moves `radius·(2·strength − 1)` along the hit normal (Add outward, Erase
    /// inward), so 0.5 centres it on the surface and 1 puts the whole ball outside (Add) or inside
    /// (Erase). Used clamped to 0–1 (NaN → 0.5). Obstacle erasing always offsets outward, like
    /// obstacle adding, so it reaches the spheres an add with the same settings placed.
    pub strength: f32,
    /// Add or erase.
    pub mode: StrokeMode,
    /// Growth volume or obstacles.
    pub target: BrushTarget,
}

impl Brush {
    /// This brush with radius and strength clamped to their documented ranges.
    pub fn clamped(&self) -> Self {
        let radius_m = if self.radius_m.is_nan() {
            MIN_RADIUS_M
        } else {
            self.radius_m.clamp(MIN_RADIUS_M, MAX_RADIUS_M)
        };
        let strength = if self.strength.is_nan() {
            0.5
        } else {
            self.strength.clamp(0.0, 1.0)
        };
        Self {
            radius_m,
            strength,
            ..*self
        }
    }

    /// Signed distance (m) the ball centre moves along the hit normal on a surface (positive
    /// outward), from the clamped radius and strength.
    pub fn centre_offset_m(&self) -> f32 {
        let b = self.clamped();
        let outward = b.radius_m * (2.0 * b.strength - 1.0);
        match (b.target, b.mode) {
            (BrushTarget::Volume, StrokeMode::Erase) => -outward,
            _ => outward,
        }
    }

    /// The stamp this brush leaves at `hit`; `offset` moves it along the normal
    /// ([`Self::centre_offset_m`]; false on a camera plane). `None` for a non-finite hit.
    pub fn stamp(&self, hit: &SurfaceHit, offset: bool) -> Option<Stamp> {
        if !hit.point_m.is_finite() || !hit.normal.is_finite() {
            return None;
        }
        let n = unit(hit.normal).unwrap_or(Vec3::ZERO);
        let shift = if offset { self.centre_offset_m() } else { 0.0 };
        let centre = hit.point_m.as_dvec3() + n.as_dvec3() * f64::from(shift);
        self.stamp_at(centre.as_vec3())
    }

    /// The stamp of this (clamped) brush centred at `centre_m`; `None` if it is not finite.
    fn stamp_at(&self, centre_m: Vec3) -> Option<Stamp> {
        if !centre_m.is_finite() {
            return None;
        }
        let b = self.clamped();
        Some(match (b.target, b.mode) {
            (BrushTarget::Volume, mode) => Stamp::Ball(BrushStamp {
                centre_m,
                radius_m: b.radius_m,
                mode,
            }),
            (BrushTarget::Obstacle, StrokeMode::Add) => Stamp::Obstacle(Shape::Sphere {
                centre_m,
                radius_m: b.radius_m,
            }),
            (BrushTarget::Obstacle, StrokeMode::Erase) => Stamp::EraseObstacles {
                centre_m,
                radius_m: b.radius_m,
            },
        })
    }
}

/// One edit a brush makes; [`apply`] carries it out.
#[derive(Clone, Debug, PartialEq)]
pub enum Stamp {
    /// A ball added to or erased from the growth volume's strokes.
    Ball(BrushStamp),
    /// A shape appended to the obstacles (the brush paints spheres).
    Obstacle(Shape),
    /// Removes every obstacle `Shape::Sphere` whose centre lies within this ball (other shapes stay).
    EraseObstacles {
        /// Ball centre (m, plant space).
        centre_m: Vec3,
        /// Ball radius (m).
        radius_m: f32,
    },
}

/// Applies `stamps` to `volume` in order; stamps with non-finite values or a non-positive radius
/// are skipped.
pub fn apply(volume: &mut GrowthVolume, stamps: &[Stamp]) {
    for stamp in stamps {
        match stamp {
            Stamp::Ball(b) => {
                if ball_ok(b.centre_m, b.radius_m) {
                    volume.add_stamp(b.clone());
                }
            }
            Stamp::Obstacle(shape) => {
                if shape_ok(shape) {
                    volume.obstacles.push(shape.clone());
                }
            }
            &Stamp::EraseObstacles { centre_m, radius_m } => {
                if ball_ok(centre_m, radius_m) {
                    volume.obstacles.retain(|o| match *o {
                        Shape::Sphere { centre_m: c, .. } => !((c - centre_m).length() <= radius_m),
                        _ => true,
                    });
                }
            }
        }
    }
}

/// A brush drag: turns the hits of successive mouse moves into stamps spaced evenly along the
/// polyline through them.
#[derive(Clone, Debug)]
pub struct Stroke {
    /// The brush, clamped.
    brush: Brush,
    /// Whether stamps move along the hit normal (surface painting).
    offset: bool,
    /// The previous accepted hit (point in f64, unit-or-zero normal).
    last: Option<(DVec3, Vec3)>,
    /// Polyline distance from the latest stamp to `last` (m), in `[0, spacing]`.
    since_stamp_m: f64,
}

impl Stroke {
    /// A stroke painting on a surface: stamps move along the hit normal by
    /// [`Brush::centre_offset_m`].
    pub fn new(brush: Brush) -> Self {
        Self {
            brush: brush.clamped(),
            offset: true,
            last: None,
            since_stamp_m: 0.0,
        }
    }

    /// A stroke painting `on` a surface (offset along the normal) or a camera plane (no offset).
    pub fn painting_on(brush: Brush, on: &PaintOn) -> Self {
        Self {
            offset: matches!(on, PaintOn::Surface),
            ..Self::new(brush)
        }
    }

    /// Distance between consecutive stamps along the drag (m): half the brush radius.
    pub fn spacing_m(&self) -> f32 {
        0.5 * self.brush.radius_m
    }

    /// Extends the drag to `hit` and returns the new stamps: the first hit gets one, after that
    /// one every [`Self::spacing_m`] of distance along the hits (point and normal interpolated,
    /// leftover distance carried over). At most [`MAX_STAMPS_PER_ADD`] per call; past that the
    /// rest of the segment is skipped and the next call resumes with a stamp at this hit.
    /// Non-finite hits are ignored.
    pub fn add(&mut self, hit: SurfaceHit) -> Vec<Stamp> {
        if !hit.point_m.is_finite() || !hit.normal.is_finite() {
            return Vec::new();
        }
        let p1 = hit.point_m.as_dvec3();
        let n1 = unit(hit.normal).unwrap_or(Vec3::ZERO);
        let Some((p0, n0)) = self.last.replace((p1, n1)) else {
            self.since_stamp_m = 0.0;
            return self.stamp_at(p1, n1).into_iter().collect();
        };
        let spacing = f64::from(self.spacing_m());
        // Finite f32 points cannot overflow in f64.
        let len = (p1 - p0).length();
        let first = spacing - self.since_stamp_m;
        let slack = 1e-6 * spacing;
        if first > len + slack {
            self.since_stamp_m += len;
            return Vec::new();
        }
        let wanted = ((len + slack - first) / spacing).floor() + 1.0;
        let n = wanted.min(MAX_STAMPS_PER_ADD as f64) as usize;
        let mut out = Vec::with_capacity(n);
        for k in 0..n {
            let s = first + k as f64 * spacing;
            let t = if len > 0.0 { (s / len).clamp(0.0, 1.0) } else { 1.0 };
            let p = p0.lerp(p1, t);
            let nrm = unit(n0.lerp(n1, t as f32)).unwrap_or(Vec3::ZERO);
            out.extend(self.stamp_at(p, nrm));
        }
        self.since_stamp_m = if wanted > n as f64 {
            spacing
        } else {
            (len - (first + n.saturating_sub(1) as f64 * spacing)).clamp(0.0, spacing)
        };
        out
    }

    /// The stamp for a point on the drag.
    fn stamp_at(&self, p: DVec3, n: Vec3) -> Option<Stamp> {
        let shift = if self.offset {
            f64::from(self.brush.centre_offset_m())
        } else {
            0.0
        };
        self.brush.stamp_at((p + n.as_dvec3() * shift).as_vec3())
    }
}

/// `v` normalised; `None` when zero or non-finite (rescaled first, so huge and tiny vectors work).
/// A ball with a finite centre and a finite positive radius.
fn ball_ok(centre_m: Vec3, radius_m: f32) -> bool {
    centre_m.is_finite() && radius_m.is_finite() && radius_m > 0.0
}

/// Every number of `shape` is finite.
fn shape_ok(shape: &Shape) -> bool {
    let ((_, at), sizes) = shape.numbers();
    at.is_finite() && sizes.iter().all(|(_, size)| size.is_finite())
}

#[cfg(test)]
#[path = "brush_tests.rs"]
mod tests;
