//! Ray queries for painting: where a ray from the camera meets a plane, the ground or a growth
//! volume's surface (sphere tracing its signed distance), and what a brush [`pick`]s.
//!
//! Pure geometry, no GUI. Plant space throughout (m, Y up, ground at y = 0). Nothing here panics
//! or loops unboundedly on any f32 input: NaN, infinities and zero vectors give `None`.

use glam::Vec3;

use super::volume::GrowthVolume;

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

pub(crate) fn unit(v: Vec3) -> Option<Vec3> {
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
pub(crate) fn trace(ray: &Ray, volume: &GrowthVolume, max_distance_m: f32) -> (Option<SurfaceHit>, u32) {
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

#[cfg(test)]
#[path = "ray_tests.rs"]
mod tests;
