//! Painting growth volumes: rays from the camera, picking what they hit, and turning a mouse drag
//! into evenly spaced brush stamps.
//!
//! Pure geometry, no GUI: the editor turns the cursor into a [`Ray`], [`pick`]s a [`SurfaceHit`]
//! per mouse move, feeds the hits to a [`Stroke`] and [`apply`]s the [`Stamp`]s it returns.
//! Plant space throughout (m, Y up, ground at y = 0). Nothing here panics or loops unboundedly on
//! any f32 input: NaN, infinities and zero vectors give `None` or are ignored.

use glam::{DVec3, Vec3};

use super::volume::{BrushStamp, GrowthVolume, Shape, StrokeMode};

/// Smallest brush radius (m); smaller, zero, negative and NaN radii clamp to it.
pub const MIN_RADIUS_M: f32 = 1e-3;
/// Largest brush radius (m); larger and infinite radii clamp to it.
pub const MAX_RADIUS_M: f32 = 100.0;
/// Most stamps one [`Stroke::add`] returns, so a wild jump of the cursor cannot exhaust memory.
pub const MAX_STAMPS_PER_ADD: usize = 4096;
/// Most sphere-tracing steps [`ray_volume`] takes before giving up.
pub const MAX_TRACE_STEPS: u32 = 1024;

/// Hit tolerance of [`ray_volume`] as a fraction of the volume's largest bounding-box extent.
const TRACE_TOLERANCE_REL: f32 = 1e-4;
/// Absolute floor of the hit tolerance (m).
const TRACE_TOLERANCE_MIN_M: f32 = 1e-6;
/// `|cos|` between ray and plane below which they count as parallel.
const PARALLEL_COS: f32 = 1e-6;

/// A half-line in plant space: `origin_m + t·dir` for t ≥ 0.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    /// Start (m, plant space).
    pub origin_m: Vec3,
    /// Unit direction.
    pub dir: Vec3,
}

impl Ray {
    /// A ray with `dir` normalised; `None` for a non-finite origin or a zero or non-finite `dir`.
    pub fn new(origin_m: Vec3, dir: Vec3) -> Option<Self> {
        if !origin_m.is_finite() {
            return None;
        }
        Some(Self {
            origin_m,
            dir: unit(dir)?,
        })
    }

    /// The point `t` metres along the ray (m).
    pub fn at_m(&self, t_m: f32) -> Vec3 {
        self.origin_m + self.dir * t_m
    }

    /// This ray re-validated (fields are public, so callers may have built a bad one).
    fn checked(&self) -> Option<Self> {
        Self::new(self.origin_m, self.dir)
    }
}

/// Where a ray met a surface.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfaceHit {
    /// The hit point (m, plant space).
    pub point_m: Vec3,
    /// Unit outward normal at the hit (zero only where a caller supplied one).
    pub normal: Vec3,
}

/// Intersection of `ray` with the plane through `point_m` with normal `normal`, in front of the
/// origin only; `None` when parallel, behind, or any input is non-finite or degenerate.
pub fn ray_plane(ray: &Ray, point_m: Vec3, normal: Vec3) -> Option<Vec3> {
    ray_plane_t(ray, point_m, normal).map(|(_, p)| p)
}

/// Intersection of `ray` with the ground plane y = 0 (see [`ray_plane`]).
pub fn ray_ground(ray: &Ray) -> Option<Vec3> {
    ray_plane(ray, Vec3::ZERO, Vec3::Y)
}

/// First point where `ray` enters `volume` within `max_distance_m` of its origin, by sphere
/// tracing the signed distance, with the outward normal.
///
/// `None` when the ray misses, the hit is farther than `max_distance_m` (which may be `+inf`),
/// the origin is inside the volume (its surface cannot be painted from within), the volume is
/// empty, or tracing does not converge within [`MAX_TRACE_STEPS`]. The hit tolerance is 1e-4 of
/// the volume's largest bounding-box extent (never below f32 resolution at the scene's
/// coordinates), so the hit point lies within that distance of the surface.
pub fn ray_volume(ray: &Ray, volume: &GrowthVolume, max_distance_m: f32) -> Option<SurfaceHit> {
    trace(ray, volume, max_distance_m).0
}

/// What a brush paints on.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PaintOn {
    /// A plane, typically through the focus point facing the camera (paints in mid-air).
    CameraPlane {
        /// Any point on the plane (m, plant space).
        point_m: Vec3,
        /// The plane's normal (need not be unit; either sign).
        normal: Vec3,
    },
    /// The growth volume's surface, or the ground where that is nearer.
    Surface,
}

/// What the cursor ray hits for painting `on`, within `max_distance_m` of the ray origin.
///
/// `CameraPlane`: the plane hit, normal the plane's, turned to face the ray origin.
/// `Surface`: the nearer of the `volume` hit ([`ray_volume`]) and the ground hit (normal +Y).
/// `None` for no hit or non-finite / non-positive `max_distance_m` (`+inf` means unlimited).
pub fn pick(ray: &Ray, on: &PaintOn, volume: Option<&GrowthVolume>, max_distance_m: f32) -> Option<SurfaceHit> {
    let ray = ray.checked()?;
    if !(max_distance_m > 0.0) {
        return None;
    }
    match *on {
        PaintOn::CameraPlane { point_m, normal } => {
            let (t, p) = ray_plane_t(&ray, point_m, normal)?;
            if !(t <= max_distance_m) {
                return None;
            }
            let n = unit(normal)?;
            let n = if n.dot(ray.dir) > 0.0 { -n } else { n };
            Some(SurfaceHit { point_m: p, normal: n })
        }
        PaintOn::Surface => {
            let ground = ray_plane_t(&ray, Vec3::ZERO, Vec3::Y)
                .filter(|&(t, _)| t <= max_distance_m)
                .map(|(t, p)| {
                    (
                        t,
                        SurfaceHit {
                            point_m: p,
                            normal: Vec3::Y,
                        },
                    )
                });
            let solid = volume
                .and_then(|v| ray_volume(&ray, v, max_distance_m))
                .map(|h| ((h.point_m - ray.origin_m).length(), h));
            match (ground, solid) {
                (Some((tg, g)), Some((ts, s))) => Some(if ts <= tg { s } else { g }),
                (g, s) => g.or(s).map(|(_, h)| h),
            }
        }
    }
}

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
fn unit(v: Vec3) -> Option<Vec3> {
    if !v.is_finite() {
        return None;
    }
    let m = v.abs().max_element();
    if !(m > 0.0) {
        return None;
    }
    (v / m).try_normalize()
}

/// [`ray_plane`] with the ray parameter (m) of the hit.
fn ray_plane_t(ray: &Ray, point_m: Vec3, normal: Vec3) -> Option<(f32, Vec3)> {
    let ray = ray.checked()?;
    let n = unit(normal)?;
    if !point_m.is_finite() {
        return None;
    }
    let cos = n.dot(ray.dir);
    if !(cos.abs() >= PARALLEL_COS) {
        return None;
    }
    let o = ray.origin_m.as_dvec3();
    let t = n.as_dvec3().dot(point_m.as_dvec3() - o) / f64::from(cos);
    if !(t >= 0.0) {
        return None;
    }
    let p = (o + ray.dir.as_dvec3() * t).as_vec3();
    let t = t as f32;
    (p.is_finite() && t.is_finite()).then_some((t, p))
}

/// Entry and exit ray parameters of the box `lo..hi` (clipped to t ≥ 0), or `None` on a miss.
fn ray_box(o: Vec3, d: Vec3, lo: Vec3, hi: Vec3) -> Option<(f64, f64)> {
    let (o, d, lo, hi) = (o.as_dvec3(), d.as_dvec3(), lo.as_dvec3(), hi.as_dvec3());
    let (mut t0, mut t1) = (0.0f64, f64::INFINITY);
    for i in 0..3 {
        if d[i] == 0.0 {
            if o[i] < lo[i] || o[i] > hi[i] {
                return None;
            }
        } else {
            let a = (lo[i] - o[i]) / d[i];
            let b = (hi[i] - o[i]) / d[i];
            t0 = t0.max(a.min(b));
            t1 = t1.min(a.max(b));
            if !(t0 <= t1) {
                return None;
            }
        }
    }
    Some((t0, t1))
}

/// Sphere tracing behind [`ray_volume`]; also returns the number of distance steps taken.
fn trace(ray: &Ray, volume: &GrowthVolume, max_distance_m: f32) -> (Option<SurfaceHit>, u32) {
    let Some(ray) = ray.checked() else {
        return (None, 0);
    };
    if !(max_distance_m > 0.0) {
        return (None, 0);
    }
    // Nothing can be inside without bounds (no shapes, no add-stamps).
    let Some((lo, hi)) = volume.bounds_m() else {
        return (None, 0);
    };
    let (lo, hi) = (lo.min(hi), lo.max(hi));
    let bounded = lo.is_finite() && hi.is_finite();
    let tol = if bounded {
        let extent = (hi - lo).max_element();
        let magnitude = lo.abs().max_element().max(hi.abs().max_element());
        (TRACE_TOLERANCE_REL * extent).max(16.0 * f32::EPSILON * magnitude)
    } else {
        16.0 * f32::EPSILON * ray.origin_m.abs().max_element()
    }
    .max(TRACE_TOLERANCE_MIN_M);
    let (t_start, t_exit) = if bounded {
        let pad = Vec3::splat(2.0 * tol);
        match ray_box(ray.origin_m, ray.dir, lo - pad, hi + pad) {
            Some(span) => span,
            None => return (None, 0),
        }
    } else {
        (0.0, f64::INFINITY)
    };
    let t_end = t_exit.min(f64::from(max_distance_m));
    if !(t_start <= t_end) {
        return (None, 0);
    }
    // Inside (or NaN) at the origin: no surface to paint from here.
    if !(volume.signed_distance_m(ray.origin_m) > 0.0) {
        return (None, 1);
    }
    let o = ray.origin_m.as_dvec3();
    let d = ray.dir.as_dvec3();
    let mut t = t_start;
    for step in 1..=MAX_TRACE_STEPS {
        let p = (o + d * t).as_vec3();
        let dist = volume.signed_distance_m(p);
        if dist.is_nan() || !p.is_finite() {
            return (None, step);
        }
        if dist < tol {
            let normal = surface_normal(volume, p, tol).unwrap_or(-ray.dir);
            return (Some(SurfaceHit { point_m: p, normal }), step);
        }
        t += f64::from(dist);
        if !(t <= t_end) {
            return (None, step);
        }
    }
    (None, MAX_TRACE_STEPS)
}

/// Outward unit normal of `volume` at `p` by central differences of step `h`.
fn surface_normal(volume: &GrowthVolume, p: Vec3, h: f32) -> Option<Vec3> {
    let f = |e: Vec3| volume.signed_distance_m(p + e) - volume.signed_distance_m(p - e);
    unit(Vec3::new(f(Vec3::X * h), f(Vec3::Y * h), f(Vec3::Z * h)))
}

/// A ball with a finite centre and a finite positive radius.
fn ball_ok(centre_m: Vec3, radius_m: f32) -> bool {
    centre_m.is_finite() && radius_m.is_finite() && radius_m > 0.0
}

/// Every number of `shape` is finite.
fn shape_ok(shape: &Shape) -> bool {
    match *shape {
        Shape::Sphere { centre_m, radius_m } => centre_m.is_finite() && radius_m.is_finite(),
        Shape::Ellipsoid { centre_m, radii_m } => centre_m.is_finite() && radii_m.is_finite(),
        Shape::Box {
            centre_m,
            half_extents_m,
        } => centre_m.is_finite() && half_extents_m.is_finite(),
        Shape::Cylinder {
            base_centre_m,
            radius_m,
            height_m,
        }
        | Shape::Cone {
            base_centre_m,
            radius_m,
            height_m,
        } => base_centre_m.is_finite() && radius_m.is_finite() && height_m.is_finite(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ray(o: [f32; 3], d: [f32; 3]) -> Ray {
        Ray::new(Vec3::from(o), Vec3::from(d)).expect("valid ray")
    }

    fn near(a: Vec3, b: Vec3, tol: f32) -> bool {
        (a - b).abs().max_element() <= tol
    }

    fn brush(radius_m: f32, strength: f32, mode: StrokeMode, target: BrushTarget) -> Brush {
        Brush {
            radius_m,
            strength,
            mode,
            target,
        }
    }

    fn hit(p: [f32; 3], n: [f32; 3]) -> SurfaceHit {
        SurfaceHit {
            point_m: Vec3::from(p),
            normal: Vec3::from(n),
        }
    }

    fn centre(s: &Stamp) -> Vec3 {
        match *s {
            Stamp::Ball(BrushStamp { centre_m, .. })
            | Stamp::Obstacle(Shape::Sphere { centre_m, .. })
            | Stamp::EraseObstacles { centre_m, .. } => centre_m,
            Stamp::Obstacle(_) => panic!("brush made a non-sphere obstacle"),
        }
    }

    /// Unit sphere at (0, 2, 0).
    fn unit_sphere() -> GrowthVolume {
        GrowthVolume::sphere(Vec3::new(0.0, 2.0, 0.0), 1.0)
    }

    #[test]
    fn ray_new_normalises_and_rejects_bad_input() {
        let r = ray([1.0, 2.0, 3.0], [0.0, 3.0, 4.0]);
        assert!(near(r.dir, Vec3::new(0.0, 0.6, 0.8), 1e-6));
        assert!(near(r.at_m(5.0), Vec3::new(1.0, 5.0, 7.0), 1e-5));
        // Huge and tiny directions still normalise.
        let big = Ray::new(Vec3::ZERO, Vec3::splat(f32::MAX)).unwrap();
        assert!(near(big.dir, Vec3::splat(1.0 / 3f32.sqrt()), 1e-6));
        let tiny = Ray::new(Vec3::ZERO, Vec3::new(1e-44, 0.0, 0.0)).unwrap();
        assert_eq!(tiny.dir, Vec3::X);
        for (o, d) in [
            (Vec3::ZERO, Vec3::ZERO),
            (Vec3::ZERO, Vec3::new(f32::NAN, 0.0, 1.0)),
            (Vec3::ZERO, Vec3::new(f32::INFINITY, 0.0, 0.0)),
            (Vec3::new(f32::NAN, 0.0, 0.0), Vec3::X),
            (Vec3::new(0.0, f32::NEG_INFINITY, 0.0), Vec3::X),
        ] {
            assert!(Ray::new(o, d).is_none(), "{o} {d}");
        }
    }

    #[test]
    fn ray_plane_hand_values() {
        // From (0,0,0) along (1,0,1)/√2 to the plane z = 10: (10, 0, 10).
        let r = ray([0.0; 3], [1.0, 0.0, 1.0]);
        let p = ray_plane(&r, Vec3::new(3.0, 7.0, 10.0), Vec3::new(0.0, 0.0, -2.0)).unwrap();
        assert!(near(p, Vec3::new(10.0, 0.0, 10.0), 1e-5), "{p}");
        // Tilted plane x + y = 2 (through (1,1,0), normal (1,1,0)), ray from (0,0,5) along +X: (2,0,5).
        let r = ray([0.0, 0.0, 5.0], [1.0, 0.0, 0.0]);
        let p = ray_plane(&r, Vec3::new(1.0, 1.0, 0.0), Vec3::new(1.0, 1.0, 0.0)).unwrap();
        assert!(near(p, Vec3::new(2.0, 0.0, 5.0), 1e-5), "{p}");
        // Parallel.
        assert!(ray_plane(&r, Vec3::ZERO, Vec3::Y).is_none());
        // Behind: the plane x = -1 is behind a ray going +X from x = 0.
        assert!(ray_plane(&r, Vec3::new(-1.0, 0.0, 0.0), Vec3::X).is_none());
        // Degenerate planes.
        assert!(ray_plane(&r, Vec3::new(2.0, 0.0, 0.0), Vec3::ZERO).is_none());
        assert!(ray_plane(&r, Vec3::new(f32::NAN, 0.0, 0.0), Vec3::X).is_none());
        assert!(ray_plane(&r, Vec3::new(2.0, 0.0, 0.0), Vec3::new(f32::INFINITY, 0.0, 0.0)).is_none());
    }

    #[test]
    fn ray_ground_from_above() {
        // From (2,10,-3) along (1,-2,0)/√5: y reaches 0 after 5 steps of (1,-2,0): (7, 0, -3).
        let p = ray_ground(&ray([2.0, 10.0, -3.0], [1.0, -2.0, 0.0])).unwrap();
        assert!(near(p, Vec3::new(7.0, 0.0, -3.0), 1e-5), "{p}");
        let p = ray_ground(&ray([4.0, 3.0, 1.0], [0.0, -1.0, 0.0])).unwrap();
        assert!(near(p, Vec3::new(4.0, 0.0, 1.0), 1e-6), "{p}");
        // Looking up from above the ground, or level with it: no hit.
        assert!(ray_ground(&ray([0.0, 1.0, 0.0], [0.0, 1.0, 0.0])).is_none());
        assert!(ray_ground(&ray([0.0, 1.0, 0.0], [1.0, 0.0, 0.0])).is_none());
    }

    #[test]
    fn traces_unit_sphere() {
        let v = unit_sphere();
        let h = ray_volume(&ray([0.0, 2.0, -5.0], [0.0, 0.0, 1.0]), &v, 100.0).unwrap();
        assert!(near(h.point_m, Vec3::new(0.0, 2.0, -1.0), 1e-3), "{h:?}");
        assert!(near(h.normal, Vec3::new(0.0, 0.0, -1.0), 1e-3), "{h:?}");
        // Unlimited distance works too; from above, the top (0,3,0) with normal +Y.
        let h = ray_volume(&ray([0.0, 9.0, 0.0], [0.0, -1.0, 0.0]), &v, f32::INFINITY).unwrap();
        assert!(near(h.point_m, Vec3::new(0.0, 3.0, 0.0), 1e-3), "{h:?}");
        assert!(near(h.normal, Vec3::Y, 1e-3), "{h:?}");
        // Oblique: from (3,2,-3) toward the centre, hit at distance 3√2 − 1 along the ray.
        let r = ray([3.0, 2.0, -3.0], [-1.0, 0.0, 1.0]);
        let h = ray_volume(&r, &v, 100.0).unwrap();
        let s = std::f32::consts::FRAC_1_SQRT_2;
        assert!(near(h.point_m, Vec3::new(s, 2.0, -s), 1e-3), "{h:?}");
        assert!(near(h.normal, Vec3::new(s, 0.0, -s), 1e-3), "{h:?}");
        // Too short a reach: the hit is 4 m away.
        assert!(ray_volume(&ray([0.0, 2.0, -5.0], [0.0, 0.0, 1.0]), &v, 3.9).is_none());
    }

    #[test]
    fn traces_box_faces() {
        let v = GrowthVolume {
            shapes: vec![Shape::Box {
                centre_m: Vec3::new(0.0, 1.0, 0.0),
                half_extents_m: Vec3::ONE,
            }],
            ..Default::default()
        };
        let h = ray_volume(&ray([0.3, 1.2, -5.0], [0.0, 0.0, 1.0]), &v, 100.0).unwrap();
        assert!(near(h.point_m, Vec3::new(0.3, 1.2, -1.0), 1e-3), "{h:?}");
        assert!(near(h.normal, Vec3::new(0.0, 0.0, -1.0), 1e-3), "{h:?}");
        // From above, diagonally: from (3, 5, 0.5) along (-1,-1,0) meets the top y = 2 at x = 0.
        let h = ray_volume(&ray([3.0, 5.0, 0.5], [-1.0, -1.0, 0.0]), &v, 100.0).unwrap();
        assert!(near(h.point_m, Vec3::new(0.0, 2.0, 0.5), 1e-3), "{h:?}");
        assert!(near(h.normal, Vec3::Y, 1e-3), "{h:?}");
    }

    #[test]
    fn traces_into_an_erased_dent() {
        let mut v = unit_sphere();
        let r = ray([0.0, 2.0, -5.0], [0.0, 0.0, 1.0]);
        let front = ray_volume(&r, &v, 100.0).unwrap();
        // Erase a ball of radius 0.5 centred on the surface where the ray hit it.
        let mut stroke = Stroke::new(brush(0.5, 0.5, StrokeMode::Erase, BrushTarget::Volume));
        let stamps = stroke.add(front);
        assert_eq!(stamps.len(), 1);
        apply(&mut v, &stamps);
        assert_eq!(v.strokes.len(), 1);
        // The ray now reaches the dent's bottom at z = -1 + 0.5, still facing the camera.
        let h = ray_volume(&r, &v, 100.0).unwrap();
        assert!(near(h.point_m, Vec3::new(0.0, 2.0, -0.5), 1e-3), "{h:?}");
        assert!(near(h.normal, Vec3::new(0.0, 0.0, -1.0), 1e-3), "{h:?}");
    }

    #[test]
    fn misses_within_the_step_cap() {
        let v = unit_sphere();
        // Passes the sphere 0.06 m off its surface, inside its bounding box.
        let r = ray([-5.0, 2.75, 0.75], [1.0, 0.0, 0.0]);
        let (h, steps) = trace(&r, &v, f32::INFINITY);
        assert!(h.is_none());
        assert!(steps > 1 && steps < MAX_TRACE_STEPS, "{steps}");
        // Grazes it 1 mm off the surface.
        let y = 2.0 + 1.001 * std::f32::consts::FRAC_1_SQRT_2;
        let r = ray([-5.0, y, y - 2.0], [1.0, 0.0, 0.0]);
        let (h, steps) = trace(&r, &v, f32::INFINITY);
        assert!(h.is_none(), "{h:?}");
        assert!(steps < MAX_TRACE_STEPS, "{steps}");
        // Misses the bounding box: no distance evaluations at all.
        let (h, steps) = trace(&ray([0.0, 2.0, -5.0], [0.0, 1.0, 0.0]), &v, 100.0);
        assert!(h.is_none());
        assert_eq!(steps, 0);
        // Pointing away.
        assert!(ray_volume(&ray([0.0, 2.0, -5.0], [0.0, 0.0, -1.0]), &v, 100.0).is_none());
    }

    #[test]
    fn inside_or_empty_gives_none() {
        let v = unit_sphere();
        assert!(ray_volume(&ray([0.0, 2.0, 0.0], [0.0, 0.0, 1.0]), &v, 100.0).is_none());
        assert!(ray_volume(&ray([0.0, 2.5, 0.2], [1.0, 0.0, 0.0]), &v, 100.0).is_none());
        let (h, steps) = trace(&ray([0.0, 2.0, -5.0], [0.0, 0.0, 1.0]), &GrowthVolume::default(), 100.0);
        assert!(h.is_none());
        assert_eq!(steps, 0);
        // Only erase strokes and obstacles: nothing can be inside.
        let mut only_erase = GrowthVolume::default();
        apply(
            &mut only_erase,
            &[Stamp::Ball(BrushStamp {
                centre_m: Vec3::ZERO,
                radius_m: 1.0,
                mode: StrokeMode::Erase,
            })],
        );
        assert!(ray_volume(&ray([0.0, 0.0, -5.0], [0.0, 0.0, 1.0]), &only_erase, 100.0).is_none());
    }

    #[test]
    fn bad_numbers_never_panic() {
        let v = unit_sphere();
        let nan = f32::NAN;
        let inf = f32::INFINITY;
        let bad_rays = [
            Ray {
                origin_m: Vec3::new(nan, 0.0, 0.0),
                dir: Vec3::Z,
            },
            Ray {
                origin_m: Vec3::ZERO,
                dir: Vec3::new(0.0, nan, 0.0),
            },
            Ray {
                origin_m: Vec3::splat(inf),
                dir: Vec3::Z,
            },
            Ray {
                origin_m: Vec3::ZERO,
                dir: Vec3::ZERO,
            },
            Ray {
                origin_m: Vec3::ZERO,
                dir: Vec3::new(-inf, 0.0, 0.0),
            },
        ];
        let planes = [
            PaintOn::CameraPlane {
                point_m: Vec3::Z,
                normal: Vec3::Z,
            },
            PaintOn::Surface,
        ];
        for r in &bad_rays {
            assert!(ray_plane(r, Vec3::Z, Vec3::Z).is_none(), "{r:?}");
            assert!(ray_ground(r).is_none(), "{r:?}");
            assert!(ray_volume(r, &v, 100.0).is_none(), "{r:?}");
            for on in &planes {
                assert!(pick(r, on, Some(&v), 100.0).is_none(), "{r:?}");
            }
        }
        let good = ray([0.0, 2.0, -5.0], [0.0, 0.0, 1.0]);
        for max in [nan, 0.0, -1.0, -inf] {
            assert!(ray_volume(&good, &v, max).is_none());
            assert!(pick(&good, &PaintOn::Surface, Some(&v), max).is_none());
        }
        let degenerate_planes = [
            PaintOn::CameraPlane {
                point_m: Vec3::Z,
                normal: Vec3::ZERO,
            },
            PaintOn::CameraPlane {
                point_m: Vec3::new(0.0, 0.0, nan),
                normal: Vec3::Z,
            },
            PaintOn::CameraPlane {
                point_m: Vec3::Z,
                normal: Vec3::new(inf, 0.0, 1.0),
            },
        ];
        for on in &degenerate_planes {
            assert!(pick(&good, on, None, 100.0).is_none(), "{on:?}");
        }
        // Odd volumes and far-away rays: any answer, but an answer.
        let odd = [
            GrowthVolume::sphere(Vec3::new(nan, 0.0, 0.0), 1.0),
            GrowthVolume::sphere(Vec3::ZERO, nan),
            GrowthVolume::sphere(Vec3::ZERO, inf),
            GrowthVolume::sphere(Vec3::ZERO, 0.0),
            GrowthVolume::sphere(Vec3::ZERO, -1.0),
            GrowthVolume::sphere(Vec3::splat(3e38), 3e38),
            GrowthVolume {
                shapes: vec![Shape::Box {
                    centre_m: Vec3::ZERO,
                    half_extents_m: Vec3::new(inf, 1.0, inf),
                }],
                ..Default::default()
            },
        ];
        let far_rays = [
            good,
            ray([1e30, 2.0, -1e30], [-1.0, 0.0, 1.0]),
            ray([3e38, -3e38, 3e38], [-1.0, 1.0, -1.0]),
            ray([0.0, 1e-40, 0.0], [1e-30, -1.0, 0.0]),
        ];
        for vol in odd.iter().chain([&v]) {
            for r in &far_rays {
                for max in [1.0, 1e30, inf] {
                    let (_, steps) = trace(r, vol, max);
                    assert!(steps <= MAX_TRACE_STEPS);
                    if let Some(h) = pick(r, &PaintOn::Surface, Some(vol), max) {
                        assert!(h.point_m.is_finite() && h.normal.is_finite(), "{vol:?} {r:?} {h:?}");
                    }
                }
            }
        }
        // A far ray at an ordinary scene still finds it (its hit is 1e6 m away).
        let h = ray_volume(&ray([0.0, 2.0, -1e6], [0.0, 0.0, 1.0]), &v, inf).unwrap();
        assert!(near(h.point_m, Vec3::new(0.0, 2.0, -1.0), 1e-3), "{h:?}");
        // Strokes ignore bad hits; apply skips bad stamps.
        let mut stroke = Stroke::new(brush(nan, nan, StrokeMode::Add, BrushTarget::Volume));
        for p in [nan, inf, -inf] {
            assert!(stroke.add(hit([p, 0.0, 0.0], [0.0, 1.0, 0.0])).is_empty());
            assert!(stroke.add(hit([0.0, 0.0, 0.0], [0.0, p, 0.0])).is_empty());
        }
        let mut vol = GrowthVolume::default();
        apply(
            &mut vol,
            &[
                Stamp::Ball(BrushStamp {
                    centre_m: Vec3::splat(nan),
                    radius_m: 1.0,
                    mode: StrokeMode::Add,
                }),
                Stamp::Ball(BrushStamp {
                    centre_m: Vec3::ZERO,
                    radius_m: -1.0,
                    mode: StrokeMode::Add,
                }),
                Stamp::Obstacle(Shape::Sphere {
                    centre_m: Vec3::ZERO,
                    radius_m: inf,
                }),
                Stamp::EraseObstacles {
                    centre_m: Vec3::ZERO,
                    radius_m: nan,
                },
            ],
        );
        assert_eq!(vol, GrowthVolume::default());
    }

    #[test]
    fn pick_camera_plane_faces_the_viewer() {
        let on = PaintOn::CameraPlane {
            point_m: Vec3::new(5.0, 5.0, 2.0),
            normal: Vec3::new(0.0, 0.0, 3.0),
        };
        let h = pick(&ray([0.0; 3], [0.0, 0.0, 1.0]), &on, None, 100.0).unwrap();
        assert!(near(h.point_m, Vec3::new(0.0, 0.0, 2.0), 1e-6), "{h:?}");
        assert_eq!(h.normal, Vec3::new(0.0, 0.0, -1.0));
        let h = pick(&ray([1.0, 0.0, 5.0], [0.0, 0.0, -1.0]), &on, None, 100.0).unwrap();
        assert!(near(h.point_m, Vec3::new(1.0, 0.0, 2.0), 1e-6), "{h:?}");
        assert_eq!(h.normal, Vec3::Z);
        // Reach is respected; the volume is ignored on a camera plane.
        assert!(pick(&ray([0.0; 3], [0.0, 0.0, 1.0]), &on, None, 1.5).is_none());
        let v = GrowthVolume::sphere(Vec3::new(0.0, 0.0, 1.0), 0.5);
        let h = pick(&ray([0.0, 0.0, -5.0], [0.0, 0.0, 1.0]), &on, Some(&v), 100.0).unwrap();
        assert!(near(h.point_m, Vec3::new(0.0, 0.0, 2.0), 1e-6), "{h:?}");
    }

    #[test]
    fn pick_surface_takes_the_nearer_of_volume_and_ground() {
        let v = unit_sphere();
        // Straight down onto the sphere's top (2 m) before the ground (5 m).
        let h = pick(
            &ray([0.0, 5.0, 0.0], [0.0, -1.0, 0.0]),
            &PaintOn::Surface,
            Some(&v),
            100.0,
        )
        .unwrap();
        assert!(near(h.point_m, Vec3::new(0.0, 3.0, 0.0), 1e-3), "{h:?}");
        assert!(near(h.normal, Vec3::Y, 1e-3), "{h:?}");
        // Beside the sphere: the ground.
        let h = pick(
            &ray([3.0, 5.0, 0.0], [0.0, -1.0, 0.0]),
            &PaintOn::Surface,
            Some(&v),
            100.0,
        )
        .unwrap();
        assert_eq!(h, hit([3.0, 0.0, 0.0], [0.0, 1.0, 0.0]));
        // Level ray: no ground, the sphere.
        let h = pick(
            &ray([0.0, 2.0, -5.0], [0.0, 0.0, 1.0]),
            &PaintOn::Surface,
            Some(&v),
            100.0,
        )
        .unwrap();
        assert!(near(h.point_m, Vec3::new(0.0, 2.0, -1.0), 1e-3), "{h:?}");
        // A volume below the ground: the ground is nearer.
        let buried = GrowthVolume::sphere(Vec3::new(0.0, -5.0, 0.0), 1.0);
        let h = pick(
            &ray([0.0, 5.0, 0.0], [0.0, -1.0, 0.0]),
            &PaintOn::Surface,
            Some(&buried),
            100.0,
        )
        .unwrap();
        assert_eq!(h, hit([0.0, 0.0, 0.0], [0.0, 1.0, 0.0]));
        // No volume: the ground; out of reach: nothing.
        let h = pick(&ray([1.0, 2.0, 0.0], [0.0, -1.0, 0.0]), &PaintOn::Surface, None, 100.0).unwrap();
        assert_eq!(h, hit([1.0, 0.0, 0.0], [0.0, 1.0, 0.0]));
        assert!(pick(&ray([1.0, 2.0, 0.0], [0.0, -1.0, 0.0]), &PaintOn::Surface, None, 1.0).is_none());
    }

    #[test]
    fn brush_clamps_radius_and_strength() {
        let nan = f32::NAN;
        let cases = [
            (0.0, 0.5, MIN_RADIUS_M, 0.5),
            (-3.0, -1.0, MIN_RADIUS_M, 0.0),
            (nan, nan, MIN_RADIUS_M, 0.5),
            (1e9, 7.0, MAX_RADIUS_M, 1.0),
            (f32::INFINITY, f32::INFINITY, MAX_RADIUS_M, 1.0),
            (f32::NEG_INFINITY, f32::NEG_INFINITY, MIN_RADIUS_M, 0.0),
            (0.25, 0.75, 0.25, 0.75),
        ];
        for (r, s, want_r, want_s) in cases {
            let b = brush(r, s, StrokeMode::Add, BrushTarget::Volume).clamped();
            assert_eq!((b.radius_m, b.strength), (want_r, want_s), "{r} {s}");
        }
    }

    #[test]
    fn strength_offsets_the_ball_along_the_normal() {
        // Surface point (0,1,0), normal +Y, radius 0.2.
        let h = hit([0.0, 1.0, 0.0], [0.0, 2.0, 0.0]);
        let cases = [
            (StrokeMode::Add, 0.0, 0.8),
            (StrokeMode::Add, 0.5, 1.0),
            (StrokeMode::Add, 1.0, 1.2),
            (StrokeMode::Erase, 0.0, 1.2),
            (StrokeMode::Erase, 0.5, 1.0),
            (StrokeMode::Erase, 1.0, 0.8),
        ];
        for (mode, s, want_y) in cases {
            let b = brush(0.2, s, mode, BrushTarget::Volume);
            let stamps = Stroke::new(b).add(h);
            assert_eq!(stamps.len(), 1);
            let Stamp::Ball(ball) = &stamps[0] else {
                panic!("{stamps:?}")
            };
            assert_eq!(ball.mode, mode);
            assert_eq!(ball.radius_m, 0.2);
            assert!(
                near(ball.centre_m, Vec3::new(0.0, want_y, 0.0), 1e-6),
                "{mode:?} {s}: {ball:?}"
            );
            // The same through Brush::stamp, and no offset on a camera plane.
            assert_eq!(b.stamp(&h, true).as_ref(), Some(&stamps[0]));
            let plane = PaintOn::CameraPlane {
                point_m: Vec3::ZERO,
                normal: Vec3::Y,
            };
            let flat = Stroke::painting_on(b, &plane).add(h);
            assert_eq!(centre(&flat[0]), Vec3::new(0.0, 1.0, 0.0));
            assert_eq!(Stroke::painting_on(b, &PaintOn::Surface).add(h), stamps);
        }
        // A zero normal means no offset.
        let stamps = Stroke::new(brush(0.2, 1.0, StrokeMode::Add, BrushTarget::Volume)).add(hit([0.0; 3], [0.0; 3]));
        assert_eq!(centre(&stamps[0]), Vec3::ZERO);
    }

    /// Stamp centres of a straight drag along +X with radius 0.4 (spacing 0.2), no offset.
    fn straight_drag(points: &[f32]) -> Vec<Vec3> {
        let mut stroke = Stroke::new(brush(0.4, 0.5, StrokeMode::Add, BrushTarget::Volume));
        assert_eq!(stroke.spacing_m(), 0.2);
        points
            .iter()
            .flat_map(|&x| stroke.add(hit([x, 1.0, -2.0], [0.0, 1.0, 0.0])))
            .map(|s| centre(&s))
            .collect()
    }

    #[test]
    fn stamps_are_evenly_spaced_along_a_drag() {
        let length_m = 2.3;
        let c = straight_drag(&[0.5, 0.5 + length_m]);
        // floor(2.3 / 0.2) + 1 = 12.
        assert_eq!(c.len(), 12);
        for (k, p) in c.iter().enumerate() {
            assert!(near(*p, Vec3::new(0.5 + 0.2 * k as f32, 1.0, -2.0), 1e-4), "{k}: {p}");
        }
        for w in c.windows(2) {
            assert!(((w[1] - w[0]).length() - 0.2).abs() < 1e-4);
        }
        // Exact multiples include the end stamp: 1.0 / 0.2 + 1 = 6.
        assert_eq!(straight_drag(&[0.0, 1.0]).len(), 6);
        // Standing still adds nothing after the first stamp.
        assert_eq!(straight_drag(&[0.0, 0.0, 0.0]).len(), 1);
    }

    #[test]
    fn many_small_moves_match_one_move() {
        let one = straight_drag(&[0.5, 2.8]);
        let steps = 1000;
        let many: Vec<f32> = (0..=steps).map(|i| 0.5 + 2.3 * i as f32 / steps as f32).collect();
        let many = straight_drag(&many);
        assert_eq!(one.len(), many.len());
        for (a, b) in one.iter().zip(&many) {
            assert!(near(*a, *b, 1e-4), "{a} {b}");
        }
        // Uneven moves, some shorter and some longer than the spacing.
        let uneven = straight_drag(&[0.5, 0.51, 0.9, 0.95, 1.6, 1.61, 1.62, 2.8]);
        assert_eq!(one.len(), uneven.len());
        for (a, b) in one.iter().zip(&uneven) {
            assert!(near(*a, *b, 1e-4), "{a} {b}");
        }
    }

    #[test]
    fn stroke_interpolates_around_corners_and_normals() {
        // An L: (0,0,0) → (0.3,0,0) → (0.3,0,0.3), spacing 0.2: stamps at arc length 0, 0.2, 0.4, 0.6.
        let mut stroke = Stroke::painting_on(
            brush(0.4, 1.0, StrokeMode::Add, BrushTarget::Volume),
            &PaintOn::CameraPlane {
                point_m: Vec3::ZERO,
                normal: Vec3::Y,
            },
        );
        let mut c = Vec::new();
        for p in [[0.0, 0.0, 0.0], [0.3, 0.0, 0.0], [0.3, 0.0, 0.3]] {
            c.extend(stroke.add(hit(p, [0.0, 1.0, 0.0])).iter().map(centre));
        }
        let want = [[0.0, 0.0, 0.0], [0.2, 0.0, 0.0], [0.3, 0.0, 0.1], [0.3, 0.0, 0.3]];
        assert_eq!(c.len(), want.len());
        for (a, b) in c.iter().zip(want) {
            assert!(near(*a, Vec3::from(b), 1e-5), "{a} {b:?}");
        }
        // Normals interpolate: halfway between +X and +Y hits, a strength-1 Add stamp (radius 0.4)
        // moves 0.4 along (1,1,0)/√2.
        let mut stroke = Stroke::new(brush(0.4, 1.0, StrokeMode::Add, BrushTarget::Volume));
        stroke.add(hit([0.0; 3], [1.0, 0.0, 0.0]));
        let s = stroke.add(hit([0.0, 0.0, 0.4], [0.0, 1.0, 0.0]));
        let k = 0.4 * std::f32::consts::FRAC_1_SQRT_2;
        assert!(near(centre(&s[0]), Vec3::new(k, k, 0.2), 1e-5), "{s:?}");
    }

    #[test]
    fn wild_jump_is_capped() {
        let mut stroke = Stroke::new(brush(0.1, 0.5, StrokeMode::Add, BrushTarget::Volume));
        assert_eq!(stroke.add(hit([0.0; 3], [0.0, 1.0, 0.0])).len(), 1);
        let s = stroke.add(hit([1e6, 0.0, 0.0], [0.0, 1.0, 0.0]));
        assert_eq!(s.len(), MAX_STAMPS_PER_ADD);
        // The capped stamps are still evenly spaced from the start.
        assert!(near(centre(&s[1]), Vec3::new(0.1, 0.0, 0.0), 1e-6));
        // The next move resumes at the cursor: a stamp at 1e6 and then every 0.05 m.
        let s = stroke.add(hit([1e6 + 0.125, 0.0, 0.0], [0.0, 1.0, 0.0]));
        assert_eq!(s.len(), 3);
        assert!(near(centre(&s[0]), Vec3::new(1e6, 0.0, 0.0), 1e-6));
        // Across the whole f32 range.
        let mut stroke = Stroke::new(brush(MIN_RADIUS_M, 0.5, StrokeMode::Add, BrushTarget::Volume));
        stroke.add(hit([-f32::MAX, -f32::MAX, 0.0], [0.0, 1.0, 0.0]));
        let s = stroke.add(hit([f32::MAX, f32::MAX, 0.0], [0.0, -1.0, 0.0]));
        assert_eq!(s.len(), MAX_STAMPS_PER_ADD);
        assert!(s.iter().all(|s| centre(s).is_finite()));
    }

    #[test]
    fn add_stroke_fills_every_stamp_centre() {
        let mut v = unit_sphere();
        let mut stroke = Stroke::new(brush(0.3, 1.0, StrokeMode::Add, BrushTarget::Volume));
        let mut stamps = Vec::new();
        // Drag across the sphere's front.
        for x in [-0.6, -0.3, 0.0, 0.3, 0.6] {
            let r = ray([x, 2.0, -5.0], [0.0, 0.0, 1.0]);
            if let Some(h) = pick(&r, &PaintOn::Surface, Some(&v), 100.0) {
                stamps.extend(stroke.add(h));
            }
        }
        assert!(stamps.len() > 5, "{}", stamps.len());
        let centres: Vec<Vec3> = stamps.iter().map(centre).collect();
        // Strength 1 Add puts each ball outside the surface it was painted on.
        assert!(centres.iter().all(|c| !v.contains(*c)));
        apply(&mut v, &stamps);
        assert_eq!(v.strokes.len(), stamps.len());
        for c in &centres {
            assert!(v.contains(*c), "{c}");
        }
    }

    #[test]
    fn obstacle_brush_adds_and_erases_obstacle_spheres() {
        let mut v = GrowthVolume {
            shapes: vec![Shape::Box {
                centre_m: Vec3::new(0.0, 1.0, 0.0),
                half_extents_m: Vec3::ONE,
            }],
            obstacles: vec![Shape::Box {
                centre_m: Vec3::new(0.0, 2.0, 0.0),
                half_extents_m: Vec3::splat(0.1),
            }],
            ..Default::default()
        };
        let drag = [
            hit([-0.5, 2.0, 0.0], [0.0, 1.0, 0.0]),
            hit([0.5, 2.0, 0.0], [0.0, 1.0, 0.0]),
        ];
        let paint = |mode, v: &mut GrowthVolume| {
            let mut stroke = Stroke::new(brush(0.4, 0.5, mode, BrushTarget::Obstacle));
            let stamps: Vec<Stamp> = drag.iter().flat_map(|h| stroke.add(*h)).collect();
            apply(v, &stamps);
            stamps
        };
        let stamps = paint(StrokeMode::Add, &mut v);
        // 1 m at spacing 0.2: 6 spheres, centred on the surface (strength 0.5).
        assert_eq!(stamps.len(), 6);
        assert!(
            stamps
                .iter()
                .all(|s| matches!(s, Stamp::Obstacle(Shape::Sphere { radius_m: 0.4, .. })))
        );
        assert!(v.strokes.is_empty());
        assert_eq!(v.obstacles.len(), 7);
        assert_eq!(
            &v.obstacles[1..],
            stamps
                .iter()
                .map(|s| match s {
                    Stamp::Obstacle(o) => o.clone(),
                    _ => unreachable!(),
                })
                .collect::<Vec<_>>()
        );
        for s in &stamps {
            assert!(!v.contains(centre(s)));
        }
        assert!(!v.contains(Vec3::new(0.0, 1.7, 0.0)));
        // Erasing over the same drag removes the spheres, not the hand-placed box.
        let erased = paint(StrokeMode::Erase, &mut v);
        assert!(erased.iter().all(|s| matches!(s, Stamp::EraseObstacles { .. })));
        assert_eq!(
            v.obstacles,
            vec![Shape::Box {
                centre_m: Vec3::new(0.0, 2.0, 0.0),
                half_extents_m: Vec3::splat(0.1),
            }]
        );
        assert!(v.contains(Vec3::new(0.0, 1.7, 0.0)));
        // Obstacle erasing offsets outward like adding, reaching spheres placed at strength 1.
        let mut v = GrowthVolume::default();
        let h = hit([0.0; 3], [0.0, 1.0, 0.0]);
        let add = brush(0.4, 1.0, StrokeMode::Add, BrushTarget::Obstacle);
        apply(&mut v, &[add.stamp(&h, true).unwrap()]);
        assert_eq!(
            v.obstacles,
            vec![Shape::Sphere {
                centre_m: Vec3::new(0.0, 0.4, 0.0),
                radius_m: 0.4
            }]
        );
        // A small eraser far from the centre leaves it; one over the centre removes it.
        let small = Brush {
            radius_m: 0.1,
            mode: StrokeMode::Erase,
            ..add
        };
        apply(
            &mut v,
            &[small.stamp(&hit([0.3, 0.0, 0.0], [0.0, 1.0, 0.0]), true).unwrap()],
        );
        assert_eq!(v.obstacles.len(), 1);
        apply(
            &mut v,
            &[Brush {
                mode: StrokeMode::Erase,
                ..add
            }
            .stamp(&h, true)
            .unwrap()],
        );
        assert!(v.obstacles.is_empty());
    }
}
