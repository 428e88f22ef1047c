//! The per-vertex wind data: four `VEC4` float streams, the glTF attributes `_WIND_ANCHOR_1`,
//! `_WIND_ANCHOR_2`, `_WIND_BRANCH` and `_WIND_PARAMS` (docs/wind.md), and their packed
//! `COLOR_0` form.

/// One vertex's wind data (see [`WindStreams`] for what each component means).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WindVertex {
    /// xyz: anchor (m, mesh space) of the vertex's level-1 branch (the limb off the trunk it
    /// belongs to); w: that branch's length (m), 0 for trunk vertices (no level-1 bend).
    pub anchor_1: [f32; 4],
    /// xyz: anchor (m) of its level-2 branch; w: that branch's length (m), 0 below level 2.
    pub anchor_2: [f32; 4],
    /// x, y: stiffness (0–1, 1 rigid) and phase (cycles, 0–1) of the level-1 branch; z, w: the
    /// same for the level-2 branch.
    pub branch: [f32; 4],
    /// x: hierarchy level (0 trunk, 1 limb, 2 and deeper); y: leaf flutter reach (m: distance
    /// from the blade's attached edge, 0 on bark); z: leaf phase (cycles, 0–1); w: plant height
    /// (m), the main bend's scale.
    pub params: [f32; 4],
}

impl WindVertex {
    /// The vertex's own branch: (stiffness, phase) of its deepest stored level (the trunk's, 1
    /// and 0, for level 0).
    pub fn own_branch(&self) -> (f32, f32) {
        if self.anchor_2[3] > 0.0 {
            (self.branch[2], self.branch[3])
        } else if self.anchor_1[3] > 0.0 {
            (self.branch[0], self.branch[1])
        } else {
            (1.0, 0.0)
        }
    }

    /// The packed form for engines that read only vertex colours (Crysis's layout, Sousa 2007),
    /// normalised bytes: R leaf flutter (reach ÷ `leaf_length_m`, 0–1), G the own branch's
    /// phase, B its flexibility (1 − stiffness), A the level ÷ 2 (0, ½, 1).
    pub fn packed_colour(&self, leaf_length_m: f32) -> [u8; 4] {
        let (stiffness, phase) = self.own_branch();
        let flutter = if leaf_length_m > 0.0 {
            self.params[1] / leaf_length_m
        } else {
            0.0
        };
        let byte = |x: f32| (x.clamp(0.0, 1.0) * 255.0).round() as u8;
        [
            byte(flutter),
            byte(phase.rem_euclid(1.0)),
            byte(1.0 - stiffness),
            byte(self.params[0].min(2.0) / 2.0),
        ]
    }
}

/// A mesh's wind data, one entry per vertex in each stream (all empty: the mesh has none).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct WindStreams {
    /// `_WIND_ANCHOR_1` ([`WindVertex::anchor_1`]).
    pub anchor_1: Vec<[f32; 4]>,
    /// `_WIND_ANCHOR_2` ([`WindVertex::anchor_2`]).
    pub anchor_2: Vec<[f32; 4]>,
    /// `_WIND_BRANCH` ([`WindVertex::branch`]).
    pub branch: Vec<[f32; 4]>,
    /// `_WIND_PARAMS` ([`WindVertex::params`]).
    pub params: Vec<[f32; 4]>,
}

impl WindStreams {
    /// The glTF attribute names, in the order [`Self::streams`] gives them.
    pub const ATTRIBUTES: [&'static str; 4] = ["_WIND_ANCHOR_1", "_WIND_ANCHOR_2", "_WIND_BRANCH", "_WIND_PARAMS"];

    /// True when the mesh carries no wind data.
    pub fn is_empty(&self) -> bool {
        self.params.is_empty()
    }

    /// Vertices described.
    pub fn len(&self) -> usize {
        self.params.len()
    }

    /// Appends one vertex.
    pub fn push(&mut self, v: WindVertex) {
        self.anchor_1.push(v.anchor_1);
        self.anchor_2.push(v.anchor_2);
        self.branch.push(v.branch);
        self.params.push(v.params);
    }

    /// Room for `additional` more vertices in every stream.
    pub fn reserve(&mut self, additional: usize) {
        self.anchor_1.reserve(additional);
        self.anchor_2.reserve(additional);
        self.branch.reserve(additional);
        self.params.reserve(additional);
    }

    /// Appends `count` vertices with the same data (a ring's, a card edge's).
    pub fn push_repeated(&mut self, v: WindVertex, count: usize) {
        self.anchor_1.extend(std::iter::repeat_n(v.anchor_1, count));
        self.anchor_2.extend(std::iter::repeat_n(v.anchor_2, count));
        self.branch.extend(std::iter::repeat_n(v.branch, count));
        self.params.extend(std::iter::repeat_n(v.params, count));
    }

    /// Vertex `i`.
    pub fn get(&self, i: usize) -> Option<WindVertex> {
        Some(WindVertex {
            anchor_1: *self.anchor_1.get(i)?,
            anchor_2: *self.anchor_2.get(i)?,
            branch: *self.branch.get(i)?,
            params: *self.params.get(i)?,
        })
    }

    /// The four streams, in [`Self::ATTRIBUTES`] order.
    pub fn streams(&self) -> [&[[f32; 4]]; 4] {
        [&self.anchor_1, &self.anchor_2, &self.branch, &self.params]
    }

    /// The anchors turned by `rotation` and moved by `translation_m` (with the mesh they
    /// describe); lengths, stiffness and phases are unchanged.
    pub fn transform(&mut self, rotation: glam::Quat, translation_m: glam::Vec3) {
        for a in self.anchor_1.iter_mut().chain(&mut self.anchor_2) {
            let p = rotation * glam::Vec3::new(a[0], a[1], a[2]) + translation_m;
            *a = [p.x, p.y, p.z, a[3]];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn packs_the_own_branch_into_bytes() {
        let v = WindVertex {
            anchor_1: [0.0, 1.0, 0.0, 3.0],
            anchor_2: [0.5, 2.0, 0.0, 1.0],
            branch: [0.8, 0.25, 0.2, 0.5],
            params: [2.0, 0.05, 0.3, 10.0],
        };
        assert_eq!(v.own_branch(), (0.2, 0.5));
        assert_eq!(v.packed_colour(0.1), [128, 128, 204, 255]);
        let trunk = WindVertex::default();
        assert_eq!(trunk.own_branch(), (1.0, 0.0));
        assert_eq!(trunk.packed_colour(0.0), [0, 0, 0, 0]);
        let mut s = WindStreams::default();
        s.push(v);
        assert_eq!(s.get(0), Some(v));
        assert_eq!(s.len(), 1);
    }
}
