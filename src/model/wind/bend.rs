//! The wind's displacement of one vertex: the one formula the preview's vertex shader runs
//! (`shaders/wind.wgsl` mirrors it line by line, with these constants written in by
//! [`wgsl_constants`]) and the physical-sense tests check. docs/wind.md explains it.
//!
//! A vertex is moved from the outermost level inward, so it accumulates every ancestor's bend
//! (children move with their parents): its leaf flutters along its normal, then it turns about
//! its level-2 anchor, then about its level-1 anchor, then the whole plant bends about the trunk
//! base with height² (Sousa 2007's main bending). Each bend rotates the vertex about the point it
//! bends around (its distance to it is kept: branches bend on arcs, they do not shear), by an
//! amount growing with the square of the distance along the branch (0 at the anchor, so a fork
//! never tears).

use glam::Vec3;

use super::streams::WindVertex;

/// Strongest wind: strengths are clamped to 0–`MAX_STRENGTH`.
pub const MAX_STRENGTH: f32 = 1.0;
/// Main bend: at full strength and the gust's peak, the plant's top moves this fraction of the
/// plant's height downwind.
pub const TRUNK_BEND: f32 = 0.03;
/// Branch bend: at full strength a fully flexible branch's tip is pushed this fraction of the
/// branch's length (before the sway below is added).
pub const BRANCH_BEND: f32 = 0.12;
/// The branch's oscillation across the wind and up and down, as a share of its push.
pub const BRANCH_SWAY: f32 = 0.5;
/// Branch oscillation frequency (Hz) for phase 0; a branch of phase φ sways at (¾ + ½φ)× this.
pub const BRANCH_FREQUENCY_HZ: f32 = 0.9;
/// Leaf flutter: the blade turns about its attached edge by up to this angle (rad) at full
/// strength (moved along its normal: the blade's tip stretches by < 1 − cos of it).
pub const LEAF_FLUTTER_RAD: f32 = 0.3;
/// Leaf flutter frequency (Hz) for phase 0; a leaf of phase φ flutters at (¾ + ½φ)× this.
pub const LEAF_FREQUENCY_HZ: f32 = 3.0;
/// Largest displacement a branch level's bend adds, as a fraction of that branch's length:
/// [`BRANCH_BEND`] × (1 + [`BRANCH_SWAY`]) (the rotation moves a point no further than its push).
pub const MAX_BRANCH_DISPLACEMENT_FRACTION: f32 = BRANCH_BEND * (1.0 + BRANCH_SWAY);
/// Largest displacement the main bend adds, as a fraction of the plant's height.
pub const MAX_TRUNK_DISPLACEMENT_FRACTION: f32 = TRUNK_BEND;

const TAU: f32 = std::f32::consts::TAU;

/// The wind a frame shows: what the renderer and `sylva render --wind` set (a plain struct the
/// editor can set too).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WindSettings {
    /// 0 (no wind: nothing moves, the frame is the still one) to [`MAX_STRENGTH`] (a gale).
    pub strength: f32,
    /// Direction the wind blows toward (rad), clockwise from north seen from above, as the sun's
    /// and the camera's azimuths are (north = −Z, π/2 = toward the east, +X).
    pub direction_rad: f32,
    /// Gusts per second (Hz): how often the wind swells and eases.
    pub gust_frequency_hz: f32,
    /// Time (s) of the frame.
    pub time_s: f32,
}

impl Default for WindSettings {
    fn default() -> Self {
        Self {
            strength: 0.0,
            direction_rad: 0.0,
            gust_frequency_hz: 0.2,
            time_s: 0.0,
        }
    }
}

impl WindSettings {
    /// True when the wind moves anything.
    pub fn is_on(&self) -> bool {
        self.strength > 0.0 && self.strength.is_finite()
    }

    /// The strength used: clamped to 0–[`MAX_STRENGTH`] (0 for a non-finite one).
    pub fn clamped_strength(&self) -> f32 {
        if self.strength.is_finite() {
            self.strength.clamp(0.0, MAX_STRENGTH)
        } else {
            0.0
        }
    }

    /// The uniform the shader reads: x strength (clamped), y time (s), z gust frequency (Hz),
    /// w 0; then the unit horizontal direction (x, 0, z, 0).
    pub fn uniform(&self) -> [[f32; 4]; 2] {
        let d = self.direction();
        [
            [self.clamped_strength(), self.time_s, self.gust_frequency_hz, 0.0],
            [d.x, 0.0, d.z, 0.0],
        ]
    }

    /// The unit horizontal direction the wind blows toward.
    pub fn direction(&self) -> Vec3 {
        let (s, c) = self.direction_rad.sin_cos();
        Vec3::new(s, 0.0, -c)
    }
}

/// The gust envelope at `cycles` (gust periods): 0–1, two incommensurate sines so it never
/// repeats exactly.
pub fn gust(cycles: f32) -> f32 {
    0.5 + 0.5 * (0.7 * (TAU * cycles).sin() + 0.3 * (TAU * 2.37 * cycles + 1.0).sin())
}

/// `p` bent about `centre` toward `p + push` on a circular arc: only the push across the radius
/// counts; the chord from `centre` turns by θ = atan(|push⊥| / r) and shortens to r·sin θ / θ,
/// as the chord of an arc of length r whose tangent turns by 2θ (a bent branch keeps its length;
/// pushes that grow as distance² give every point of a straight branch the same curvature).
/// Unchanged at the centre.
fn turn_about(p: Vec3, centre: Vec3, push: Vec3) -> Vec3 {
    let v = p - centre;
    let r = v.length();
    if r > 1e-9 {
        let radial = v / r;
        let across = push - radial * push.dot(radial);
        let moved = v + across;
        let theta = (across.length() / r).atan();
        let chord = if theta > 1e-6 { theta.sin() / theta } else { 1.0 };
        centre + moved * (r * chord / moved.length())
    } else {
        p
    }
}

/// Leaf flutter: `p` moved along `normal` by its flutter reach (m) × [`LEAF_FLUTTER_RAD`] ×
/// strength × an oscillation of the leaf's own phase (gust-weighted).
pub fn flutter(p: Vec3, normal: Vec3, reach_m: f32, leaf_phase: f32, wind: &WindSettings) -> Vec3 {
    let s = wind.clamped_strength();
    if reach_m <= 0.0 || s <= 0.0 {
        return p;
    }
    let t = wind.time_s;
    let frequency = LEAF_FREQUENCY_HZ * (0.75 + 0.5 * leaf_phase);
    let swing = (TAU * (frequency * t + leaf_phase)).sin();
    let envelope = 0.3 + 0.7 * gust(wind.gust_frequency_hz * t + 0.61 * leaf_phase);
    p + normal * (reach_m * LEAF_FLUTTER_RAD * s * envelope * swing)
}

/// One branch level's bend: `p` turned about `anchor` (the branch's base) by a push downwind
/// (gusting) plus a sway across the wind and up and down (the branch's own phase), of size
/// strength × [`BRANCH_BEND`] × (1 − stiffness) × length × x², x = the distance of `reach` from
/// the anchor ÷ length (≤ 1). `reach` is `p` itself on the branch; a child branch's vertices
/// pass the child's anchor, so the whole child takes the push of the point it grows from (it
/// moves with its parent there, and is not sheared across its thickness).
pub fn bend_about_anchor(
    p: Vec3,
    reach: Vec3,
    anchor: Vec3,
    length_m: f32,
    stiffness: f32,
    phase: f32,
    wind: &WindSettings,
) -> Vec3 {
    let s = wind.clamped_strength();
    if length_m <= 0.0 || s <= 0.0 {
        return p;
    }
    let t = wind.time_s;
    let d = wind.direction();
    let across = Vec3::new(-d.z, 0.0, d.x);
    let x = ((reach - anchor).length() / length_m).min(1.0);
    let amount = s * BRANCH_BEND * (1.0 - stiffness.clamp(0.0, 1.0)) * length_m * x * x;
    let push = 0.4 + 0.6 * gust(wind.gust_frequency_hz * t + 0.37 * phase);
    let frequency = BRANCH_FREQUENCY_HZ * (0.75 + 0.5 * phase);
    let sway = BRANCH_SWAY * (TAU * (frequency * t + phase)).sin();
    let offset = d * push + (across * 0.6 + Vec3::Y * 0.8) * sway;
    turn_about(p, anchor, offset * amount)
}

/// The main bend: the whole plant turned about the trunk base (the origin) downwind by
/// strength × [`TRUNK_BEND`] × height × h², h = `reach_height_m` ÷ the plant's height (0–1):
/// the vertex's own height on the trunk, its limb's anchor's on a limb (limbs move with the
/// trunk where they grow from). The trunk base never moves and the top moves most.
pub fn main_bend(p: Vec3, reach_height_m: f32, plant_height_m: f32, wind: &WindSettings) -> Vec3 {
    let s = wind.clamped_strength();
    if plant_height_m <= 0.0 || s <= 0.0 {
        return p;
    }
    let h = (reach_height_m / plant_height_m).clamp(0.0, 1.0);
    let amount = s * TRUNK_BEND * plant_height_m * h * h * (0.4 + 0.6 * gust(wind.gust_frequency_hz * wind.time_s));
    if amount <= 0.0 {
        return p;
    }
    turn_about(p, Vec3::ZERO, wind.direction() * amount)
}

/// Where the wind moves a vertex at rest at `p` (mesh space, m) with unit normal `normal` and
/// wind data `v`: flutter, then the level-2 bend, the level-1 bend and the main bend (outermost
/// first, so each vertex carries its ancestors' bends; each ancestor's bend is the one at the
/// point the vertex's branch grows from). With no wind it is `p` exactly.
pub fn displace(p: Vec3, normal: Vec3, v: &WindVertex, wind: &WindSettings) -> Vec3 {
    if !wind.is_on() {
        return p;
    }
    let anchor = |a: [f32; 4]| Vec3::new(a[0], a[1], a[2]);
    let (a1, a2) = (anchor(v.anchor_1), anchor(v.anchor_2));
    let q = flutter(p, normal, v.params[1], v.params[2], wind);
    let q = bend_about_anchor(q, q, a2, v.anchor_2[3], v.branch[2], v.branch[3], wind);
    let reach_1 = if v.anchor_2[3] > 0.0 { a2 } else { q };
    let q = bend_about_anchor(q, reach_1, a1, v.anchor_1[3], v.branch[0], v.branch[1], wind);
    let reach_height_m = if v.anchor_1[3] > 0.0 { a1.y } else { q.y };
    main_bend(q, reach_height_m, v.params[3], wind)
}

/// The constants above as WGSL declarations, prepended to `shaders/wind.wgsl` so the shader
/// runs with exactly these values.
pub fn wgsl_constants() -> String {
    [
        ("WIND_TRUNK_BEND", TRUNK_BEND),
        ("WIND_BRANCH_BEND", BRANCH_BEND),
        ("WIND_BRANCH_SWAY", BRANCH_SWAY),
        ("WIND_BRANCH_FREQUENCY_HZ", BRANCH_FREQUENCY_HZ),
        ("WIND_LEAF_FLUTTER_RAD", LEAF_FLUTTER_RAD),
        ("WIND_LEAF_FREQUENCY_HZ", LEAF_FREQUENCY_HZ),
        ("WIND_MAX_STRENGTH", MAX_STRENGTH),
        ("WIND_TAU", TAU),
    ]
    .iter()
    .map(|(name, value)| format!("const {name}: f32 = {value:?};\n"))
    .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Wind toward the east (+X).
    fn wind(strength: f32, time_s: f32) -> WindSettings {
        WindSettings {
            strength,
            time_s,
            direction_rad: std::f32::consts::FRAC_PI_2,
            ..Default::default()
        }
    }

    #[test]
    fn no_wind_moves_nothing_bit_for_bit() {
        let v = WindVertex {
            anchor_1: [0.0, 1.0, 0.0, 2.0],
            branch: [0.2, 0.4, 0.0, 0.0],
            params: [1.0, 0.0, 0.0, 5.0],
            ..Default::default()
        };
        let p = Vec3::new(1.3, 2.1, -0.2);
        assert_eq!(displace(p, Vec3::Y, &v, &wind(0.0, 3.0)), p);
    }

    #[test]
    fn bends_keep_the_branch_length_on_an_arc() {
        let w = wind(1.0, 1.7);
        let (p, a) = (Vec3::new(2.0, 3.0, 0.5), Vec3::new(0.0, 2.5, 0.0));
        let q = bend_about_anchor(p, p, a, 2.0, 0.1, 0.3, &w);
        // On an arc: the chord shortens a little (sin θ / θ), never grows.
        let (r0, r1) = ((p - a).length(), (q - a).length());
        assert!(r1 <= r0 && r1 > 0.98 * r0, "{r0} {r1}");
        assert_ne!(p, q);
        let top = Vec3::new(0.1, 10.0, 0.0);
        let bent = main_bend(top, top.y, 10.0, &w);
        assert!(bent.length() <= top.length() && bent.length() > 0.99 * top.length());
        assert!(bent.x > top.x);
    }

    #[test]
    fn direction_is_a_compass_azimuth_like_the_suns() {
        let toward = |deg: f32| {
            WindSettings {
                direction_rad: deg.to_radians(),
                ..Default::default()
            }
            .direction()
        };
        // North is −Z and east +X, as for the sun and the camera.
        assert!(toward(0.0).abs_diff_eq(Vec3::NEG_Z, 1e-6));
        assert!(toward(90.0).abs_diff_eq(Vec3::X, 1e-6));
        assert!(toward(180.0).abs_diff_eq(Vec3::Z, 1e-6));
        let sun = crate::model::sky::direction_from_angles(std::f64::consts::FRAC_PI_2, 1.0);
        let wind = toward(1f32.to_degrees());
        assert!((wind.x as f64 - sun.x).abs() < 1e-6 && (wind.z as f64 - sun.z).abs() < 1e-6);
    }

    #[test]
    fn constants_reach_the_shader_exactly() {
        let c = wgsl_constants();
        assert!(c.contains("const WIND_BRANCH_BEND: f32 = 0.12;"), "{c}");
        assert_eq!(c.lines().count(), 8);
    }
}
