//! Rotation-minimising frames by double reflection (Wang, Jüttler, Zheng, Liu 2008).
//!
//! Frenet frames flip at inflections and are undefined on straight runs; parallel transport by
//! rotation is O(h²). Double reflection costs the same and is O(h⁴), exact on straight runs and
//! on closed planar circles. Frames are carried in f64: a branch sweeps thousands of steps and
//! the check values (docs/algorithms.md §4.1) are below f32 resolution.

use glam::{DQuat, DVec3};

/// Squared lengths at or below this count as zero (duplicate points, no tangent change).
const ZERO_SQUARED: f64 = 1e-24;

/// The reference vector at sample `i + 1`, carried from sample `i` by double reflection.
///
/// `x` are sample positions, `t` unit tangents, `r_i` the unit reference (perpendicular to
/// `t_i`). The result is unit length and perpendicular to `t_next` (re-orthogonalised, so
/// rounding never accumulates). Guards: coincident points skip the first reflection and rotate by
/// the minimal arc instead (a lone reflection would mirror the frame); a vanishing second
/// reflection vector (for example a 180° reversal along the chord) keeps the first reflection.
pub(crate) fn double_reflection_step(x_i: DVec3, t_i: DVec3, r_i: DVec3, x_next: DVec3, t_next: DVec3) -> DVec3 {
    let v1 = x_next - x_i;
    let c1 = v1.length_squared();
    let r = if c1 <= ZERO_SQUARED {
        DQuat::from_rotation_arc(t_i, t_next) * r_i
    } else {
        let r_l = r_i - (2.0 / c1) * v1.dot(r_i) * v1;
        let t_l = t_i - (2.0 / c1) * v1.dot(t_i) * v1;
        let v2 = t_next - t_l;
        let c2 = v2.length_squared();
        if c2 <= ZERO_SQUARED {
            r_l
        } else {
            r_l - (2.0 / c2) * v2.dot(r_l) * v2
        }
    };
    orthonormal_reference(r, t_next)
}

/// `r` made unit and perpendicular to the unit `t`; any perpendicular if `r` is (nearly) parallel.
pub(crate) fn orthonormal_reference(r: DVec3, t: DVec3) -> DVec3 {
    (r - r.dot(t) * t)
        .try_normalize()
        .unwrap_or_else(|| t.any_orthonormal_vector())
}

#[cfg(test)]
/// Reference vectors along a whole polyline, starting from `r0` (made perpendicular to `t[0]`).
pub(crate) fn transport(points: &[DVec3], tangents: &[DVec3], r0: DVec3) -> Vec<DVec3> {
    let mut out = Vec::with_capacity(points.len());
    transport_into(points.iter().copied().zip(tangents.iter().copied()), r0, &mut out);
    out
}

/// [`transport`] over (position, unit tangent) pairs into a reused buffer (cleared first): the
/// form the mesher calls on each axis's kept rings.
pub(crate) fn transport_into(mut samples: impl Iterator<Item = (DVec3, DVec3)>, r0: DVec3, out: &mut Vec<DVec3>) {
    out.clear();
    let Some((mut x, mut t)) = samples.next() else {
        return;
    };
    let mut r = orthonormal_reference(r0, t);
    out.push(r);
    for (x_next, t_next) in samples {
        r = double_reflection_step(x, t, r, x_next, t_next);
        out.push(r);
        (x, t) = (x_next, t_next);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::TAU;

    /// Signed angle from `a` to `b` about the unit axis `t` (both perpendicular to `t`).
    fn angle_about(t: DVec3, a: DVec3, b: DVec3) -> f64 {
        a.cross(b).dot(t).atan2(a.dot(b))
    }

    fn helix(samples: usize) -> (Vec<DVec3>, Vec<DVec3>) {
        let (a, b) = (1.0f64, 0.5f64);
        let norm = (a * a + b * b).sqrt();
        (0..=samples)
            .map(|i| {
                let s = TAU * i as f64 / samples as f64;
                let x = DVec3::new(a * s.cos(), a * s.sin(), b * s);
                let t = DVec3::new(-a * s.sin(), a * s.cos(), b) / norm;
                (x, t)
            })
            .unzip()
    }

    /// The rotation (projection) method, for comparison: O(h²).
    fn rotation_method(points: &[DVec3], tangents: &[DVec3], r0: DVec3) -> DVec3 {
        let mut r = r0;
        for i in 1..points.len() {
            r = DQuat::from_rotation_arc(tangents[i - 1], tangents[i]) * r;
        }
        r
    }

    #[test]
    fn helix_turn_matches_total_torsion() {
        // (cos t, sin t, 0.5t), one turn: the frame ends rotated by −2πb/√(a²+b²) against the
        // (periodic) Frenet normal: the docs/algorithms.md §4.1 check value.
        let expected = -2.809_925_892_416_29;
        let (x, t) = helix(64);
        let frenet_normal = DVec3::new(-1.0, 0.0, 0.0);
        let r = transport(&x, &t, frenet_normal);
        let last = *r.last().unwrap();
        let got = angle_about(t[64], frenet_normal, last);
        let err = (got - expected).abs();
        assert!(
            err < 1e-7,
            "double reflection error {err:e} rad (docs/algorithms.md §4.1: ~6e-8)"
        );
        let rot = rotation_method(&x, &t, frenet_normal);
        let rot_err = (angle_about(t[64], frenet_normal, rot) - expected).abs();
        assert!(
            rot_err > 1e-3 && rot_err < 3e-3,
            "rotation method error {rot_err:e} (docs/algorithms.md §4.1: ~1.8e-3)"
        );
        assert!(err * 1000.0 < rot_err);
    }

    #[test]
    fn closed_planar_circle_closes() {
        let n = 37;
        let x: Vec<DVec3> = (0..=n)
            .map(|i| {
                let s = TAU * i as f64 / n as f64;
                DVec3::new(s.cos(), 0.0, s.sin())
            })
            .collect();
        let t: Vec<DVec3> = (0..=n)
            .map(|i| {
                let s = TAU * i as f64 / n as f64;
                DVec3::new(-s.sin(), 0.0, s.cos())
            })
            .collect();
        let r0 = DVec3::new(0.3, 1.0, 0.0).normalize();
        let r = transport(&x, &t, r0);
        let r0p = orthonormal_reference(r0, t[0]);
        assert!((r[n] - r0p).length() < 1e-12, "{:?} vs {:?}", r[n], r0p);
    }

    #[test]
    fn straight_run_is_exact() {
        let d = DVec3::new(1.0, 2.0, 3.0).normalize();
        let x: Vec<DVec3> = (0..100).map(|i| d * i as f64 * 0.37).collect();
        let t = vec![d; 100];
        let r0 = d.any_orthonormal_vector();
        for r in transport(&x, &t, r0) {
            assert!((r - r0).length() < 1e-15);
        }
    }

    #[test]
    fn duplicate_points_keep_a_proper_frame() {
        let x = [DVec3::ZERO, DVec3::Y, DVec3::Y, DVec3::Y, DVec3::new(1.0, 2.0, 0.0)];
        let t = [
            DVec3::Y,
            DVec3::Y,
            DVec3::new(1.0, 1.0, 0.0).normalize(),
            DVec3::X,
            DVec3::X,
        ];
        let r = transport(&x, &t, DVec3::Z);
        for (ri, ti) in r.iter().zip(t) {
            assert!((ri.length() - 1.0).abs() < 1e-12 && ri.dot(ti).abs() < 1e-12);
        }
        // Bending in the x–y plane never turns a z reference.
        assert!((r[4] - DVec3::Z).length() < 1e-12);
    }

    #[test]
    fn reversal_is_finite() {
        // A 180° reversal along the chord: t_L equals the next tangent, c2 = 0.
        let x = [DVec3::ZERO, DVec3::X];
        let t = [DVec3::X, -DVec3::X];
        let r = transport(&x, &t, DVec3::Y);
        assert!(r[1].is_finite() && (r[1].length() - 1.0).abs() < 1e-12 && r[1].dot(t[1]).abs() < 1e-12);
        // Tangent reversed at a single point (duplicate point and 180°).
        let r = transport(&[DVec3::ZERO, DVec3::ZERO], &t, DVec3::Y);
        assert!(r[1].is_finite() && (r[1].length() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn orthonormal_after_1e5_steps() {
        let n = 100_000;
        let curve = |s: f64| DVec3::new((3.0 * s).sin() + 0.2 * s, (5.0 * s).cos(), (2.0 * s).sin() * s);
        let x: Vec<DVec3> = (0..n).map(|i| curve(i as f64 * 1e-3)).collect();
        let t: Vec<DVec3> = (0..n)
            .map(|i| {
                let s = i as f64 * 1e-3;
                (curve(s + 1e-6) - curve(s - 1e-6)).normalize()
            })
            .collect();
        let r = transport(&x, &t, DVec3::Y);
        let last = r[n - 1];
        assert!((last.length() - 1.0).abs() < 1e-12);
        assert!(last.dot(t[n - 1]).abs() < 1e-12);
        assert!(t[n - 1].cross(last).length() > 1.0 - 1e-12);
    }
}
