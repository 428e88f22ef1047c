//! `sanity_check`: the invariants every mesh must hold before it is drawn or exported.

use glam::Vec3;
use rayon::prelude::*;
use thiserror::Error;

use super::CpuMesh;

/// Largest deviation of a normal's or tangent's length from 1 that passes (the glTF validator
/// allows about 0.0067; this is far stricter).
pub(super) const UNIT_TOLERANCE: f32 = 1e-4;

/// A broken mesh invariant, naming the first offending element.
#[derive(Debug, Error, PartialEq)]
pub enum MeshError {
    /// An attribute array's length differs from the vertex count.
    #[error("{attribute} has {len} entries for {vertices} vertices")]
    AttributeLength {
        /// Attribute name.
        attribute: &'static str,
        /// Its length.
        len: usize,
        /// Vertex count.
        vertices: usize,
    },
    /// The index count is not a multiple of three.
    #[error("{0} indices do not make whole triangles")]
    NotTriangles(usize),
    /// An index points past the last vertex.
    #[error("index {index} at triangle {triangle} is out of range ({vertices} vertices)")]
    IndexOutOfRange {
        /// The triangle.
        triangle: usize,
        /// The bad index.
        index: u32,
        /// Vertex count.
        vertices: usize,
    },
    /// A NaN or infinite value.
    #[error("{attribute} of vertex {vertex} is not finite")]
    NotFinite {
        /// Attribute name.
        attribute: &'static str,
        /// The vertex.
        vertex: usize,
    },
    /// A normal or tangent that is not unit length.
    #[error("{attribute} of vertex {vertex} has length {length}")]
    NotUnit {
        /// Attribute name.
        attribute: &'static str,
        /// The vertex.
        vertex: usize,
        /// Its length.
        length: f32,
    },
    /// A tangent whose w is not ±1.
    #[error("tangent w of vertex {vertex} is {w}, expected 1 or -1")]
    TangentSign {
        /// The vertex.
        vertex: usize,
        /// The value found.
        w: f32,
    },
    /// A triangle with zero area (repeated index or collinear corners, in f32).
    #[error("triangle {0} has zero area")]
    ZeroArea(usize),
}

impl CpuMesh {
    /// Checks: attribute lengths, whole triangles, indices in range, finite values, unit normals
    /// and tangents, tangent w = ±1, no zero-area triangle.
    pub fn sanity_check(&self) -> Result<(), MeshError> {
        let n = self.positions.len();
        let lens = [
            ("normals", self.normals.len(), false),
            ("uvs", self.uvs.len(), false),
            ("tangents", self.tangents.len(), true),
            ("colours", self.colours.len(), true),
            ("wind anchor 1", self.wind.anchor_1.len(), true),
            ("wind anchor 2", self.wind.anchor_2.len(), true),
            ("wind branch", self.wind.branch.len(), true),
            ("wind params", self.wind.params.len(), true),
        ];
        for (attribute, len, optional) in lens {
            if len != n && !(optional && len == 0) {
                return Err(MeshError::AttributeLength {
                    attribute,
                    len,
                    vertices: n,
                });
            }
        }
        if !self.indices.len().is_multiple_of(3) {
            return Err(MeshError::NotTriangles(self.indices.len()));
        }
        // Vertices and triangles are checked in parallel chunks; the error reported is still
        // the first in order.
        if let Some(e) = (0..n)
            .into_par_iter()
            .with_min_len(8192)
            .find_map_first(|v| self.vertex_error(v))
        {
            return Err(e);
        }
        if let Some(e) = self
            .indices
            .par_chunks_exact(3)
            .enumerate()
            .with_min_len(8192)
            .find_map_first(|(triangle, t)| self.triangle_error(triangle, t))
        {
            return Err(e);
        }
        Ok(())
    }

    /// The first broken invariant of vertex `v`, if any.
    fn vertex_error(&self, v: usize) -> Option<MeshError> {
        let finite = [
            ("position", self.positions[v].iter().all(|x| x.is_finite())),
            ("normal", self.normals[v].iter().all(|x| x.is_finite())),
            ("uv", self.uvs[v].iter().all(|x| x.is_finite())),
            (
                "wind",
                self.wind.get(v).is_none_or(|w| {
                    [w.anchor_1, w.anchor_2, w.branch, w.params]
                        .iter()
                        .all(|a| a.iter().all(|x| x.is_finite()))
                }),
            ),
        ];
        for (attribute, ok) in finite {
            if !ok {
                return Some(MeshError::NotFinite { attribute, vertex: v });
            }
        }
        let len2 = Vec3::from(self.normals[v]).length_squared();
        if !is_unit_squared(len2) {
            return Some(MeshError::NotUnit {
                attribute: "normal",
                vertex: v,
                length: len2.sqrt(),
            });
        }
        let t = self.tangents.get(v)?;
        if !t.iter().all(|x| x.is_finite()) {
            return Some(MeshError::NotFinite {
                attribute: "tangent",
                vertex: v,
            });
        }
        let len2 = Vec3::new(t[0], t[1], t[2]).length_squared();
        if !is_unit_squared(len2) {
            return Some(MeshError::NotUnit {
                attribute: "tangent",
                vertex: v,
                length: len2.sqrt(),
            });
        }
        (t[3] != 1.0 && t[3] != -1.0).then_some(MeshError::TangentSign { vertex: v, w: t[3] })
    }

    /// The first broken invariant of triangle `triangle` (indices `t`), if any.
    fn triangle_error(&self, triangle: usize, t: &[u32]) -> Option<MeshError> {
        let n = self.positions.len();
        if let Some(&index) = t.iter().find(|&&i| i as usize >= n) {
            return Some(MeshError::IndexOutOfRange {
                triangle,
                index,
                vertices: n,
            });
        }
        let [a, b, c] = [0, 1, 2].map(|k| Vec3::from(self.positions[t[k] as usize]));
        let repeated = t[0] == t[1] || t[1] == t[2] || t[0] == t[2];
        (repeated || !has_area(a, b, c)).then_some(MeshError::ZeroArea(triangle))
    }
}

/// True when a squared length is that of a vector within [`UNIT_TOLERANCE`] of unit length.
#[inline]
fn is_unit_squared(len2: f32) -> bool {
    const LO: f32 = (1.0 - UNIT_TOLERANCE) * (1.0 - UNIT_TOLERANCE);
    const HI: f32 = (1.0 + UNIT_TOLERANCE) * (1.0 + UNIT_TOLERANCE);
    (LO..=HI).contains(&len2)
}

/// True when the f32 triangle (a, b, c) has non-zero area (the test `sanity_check` applies).
#[inline]
pub(super) fn has_area(a: Vec3, b: Vec3, c: Vec3) -> bool {
    (b - a).cross(c - a) != Vec3::ZERO
}

#[cfg(test)]
mod tests {
    use super::*;

    fn triangle() -> CpuMesh {
        CpuMesh {
            positions: vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
            normals: vec![[0.0, 0.0, 1.0]; 3],
            tangents: vec![[1.0, 0.0, 0.0, 1.0]; 3],
            uvs: vec![[0.0, 0.0]; 3],
            colours: Vec::new(),
            indices: vec![0, 1, 2],
            wind: Default::default(),
        }
    }

    #[test]
    fn each_invariant_is_caught() {
        assert_eq!(triangle().sanity_check(), Ok(()));
        let mut m = triangle();
        m.indices[2] = 3;
        assert!(matches!(
            m.sanity_check(),
            Err(MeshError::IndexOutOfRange { index: 3, .. })
        ));
        let mut m = triangle();
        m.indices[2] = 1;
        assert_eq!(m.sanity_check(), Err(MeshError::ZeroArea(0)));
        let mut m = triangle();
        m.positions[2] = [2.0, 0.0, 0.0];
        assert_eq!(m.sanity_check(), Err(MeshError::ZeroArea(0)));
        let mut m = triangle();
        m.normals[1] = [0.0, 0.0, 1.1];
        assert!(matches!(m.sanity_check(), Err(MeshError::NotUnit { vertex: 1, .. })));
        let mut m = triangle();
        m.positions[0][0] = f32::NAN;
        assert!(matches!(m.sanity_check(), Err(MeshError::NotFinite { vertex: 0, .. })));
        let mut m = triangle();
        m.tangents[2][3] = 0.5;
        assert!(matches!(
            m.sanity_check(),
            Err(MeshError::TangentSign { vertex: 2, .. })
        ));
        let mut m = triangle();
        m.uvs.pop();
        assert!(matches!(m.sanity_check(), Err(MeshError::AttributeLength { .. })));
        let mut m = triangle();
        m.indices.push(0);
        assert_eq!(m.sanity_check(), Err(MeshError::NotTriangles(4)));
    }
}
