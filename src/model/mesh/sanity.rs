//! `sanity_check`: the invariants every mesh must hold before it is drawn or exported.

use glam::Vec3;
use thiserror::Error;

use super::CpuMesh;

/// Largest deviation of a normal's or tangent's length from 1 that passes (the glTF validator
/// allows about 0.0067; this is far stricter).
pub const UNIT_TOLERANCE: f32 = 1e-4;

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
        for v in 0..n {
            let finite = [
                ("position", self.positions[v].iter().all(|x| x.is_finite())),
                ("normal", self.normals[v].iter().all(|x| x.is_finite())),
                ("uv", self.uvs[v].iter().all(|x| x.is_finite())),
            ];
            for (attribute, ok) in finite {
                if !ok {
                    return Err(MeshError::NotFinite { attribute, vertex: v });
                }
            }
            let len = Vec3::from(self.normals[v]).length();
            if (len - 1.0).abs() > UNIT_TOLERANCE {
                return Err(MeshError::NotUnit {
                    attribute: "normal",
                    vertex: v,
                    length: len,
                });
            }
            if let Some(t) = self.tangents.get(v) {
                if !t.iter().all(|x| x.is_finite()) {
                    return Err(MeshError::NotFinite {
                        attribute: "tangent",
                        vertex: v,
                    });
                }
                let len = Vec3::new(t[0], t[1], t[2]).length();
                if (len - 1.0).abs() > UNIT_TOLERANCE {
                    return Err(MeshError::NotUnit {
                        attribute: "tangent",
                        vertex: v,
                        length: len,
                    });
                }
                if t[3] != 1.0 && t[3] != -1.0 {
                    return Err(MeshError::TangentSign { vertex: v, w: t[3] });
                }
            }
        }
        for (triangle, t) in self.indices.chunks_exact(3).enumerate() {
            for &index in t {
                if index as usize >= n {
                    return Err(MeshError::IndexOutOfRange {
                        triangle,
                        index,
                        vertices: n,
                    });
                }
            }
            let [a, b, c] = [0, 1, 2].map(|k| Vec3::from(self.positions[t[k] as usize]));
            if t[0] == t[1] || t[1] == t[2] || t[0] == t[2] || (b - a).cross(c - a) == Vec3::ZERO {
                return Err(MeshError::ZeroArea(triangle));
            }
        }
        Ok(())
    }
}

/// True when the f32 triangle (a, b, c) has non-zero area (the test `sanity_check` applies).
#[inline]
pub fn has_area(a: Vec3, b: Vec3, c: Vec3) -> bool {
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
            indices: vec![0, 1, 2],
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
