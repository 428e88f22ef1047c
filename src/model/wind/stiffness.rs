//! A branch's stiffness against the wind, from its radius and length.

/// Slenderness (length ÷ base radius) at which a branch of [`REFERENCE_RADIUS_M`] is half as
/// stiff as a rigid one.
pub const REFERENCE_SLENDERNESS: f32 = 60.0;
/// Radius (m) at which the slenderness alone sets the stiffness; thinner branches are softer
/// still (a cantilever's bend grows with L³/r⁴, so thin twigs swing far more than limbs).
pub const REFERENCE_RADIUS_M: f32 = 0.05;
/// Thinnest radius (m) the formula takes (a vanishing radius would make the stiffness 0).
const MIN_RADIUS_M: f32 = 1e-4;

/// Stiffness in (0, 1] of a branch `length_m` long with base radius `radius_m`: 1 is rigid, 0
/// bends fully. `1 / (1 + (L / r) / S · √(R / r))` with S = [`REFERENCE_SLENDERNESS`] and
/// R = [`REFERENCE_RADIUS_M`]: it falls with length and rises with radius.
pub fn branch_stiffness(length_m: f32, radius_m: f32) -> f32 {
    let r = radius_m.max(MIN_RADIUS_M);
    let l = length_m.max(0.0);
    let softness = (l / r) / REFERENCE_SLENDERNESS * (REFERENCE_RADIUS_M / r).sqrt();
    if softness.is_finite() {
        1.0 / (1.0 + softness)
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thinner_and_longer_branches_are_softer() {
        assert!(branch_stiffness(2.0, 0.02) < branch_stiffness(2.0, 0.05));
        assert!(branch_stiffness(4.0, 0.05) < branch_stiffness(2.0, 0.05));
        assert_eq!(branch_stiffness(0.0, 0.05), 1.0);
        for (l, r) in [(0.0, 0.0), (1e9, 1e-9), (f32::MAX, 1.0)] {
            let s = branch_stiffness(l, r);
            assert!((0.0..=1.0).contains(&s), "{l} {r}: {s}");
        }
    }
}
