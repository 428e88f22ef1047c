//! Meshes built from a skeleton: branch tubes along rotation-minimising frames and shuffled leaf
//! cards, assembled into a level-of-detail chain ([`plant::PlantMesh`]).

pub mod axes;
pub mod branches;
mod centre_line;
pub mod distance;
mod forks;
pub(crate) mod frames;
pub mod impostor;
pub mod leaves;
pub mod plant;
mod sanity;
pub mod solids;
pub(crate) mod wind;

pub use sanity::MeshError;

/// An indexed triangle mesh in plant space (m), the layout glTF and wgpu take as is.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CpuMesh {
    /// Vertex positions (m).
    pub positions: Vec<[f32; 3]>,
    /// Unit shading normals, one per vertex.
    pub normals: Vec<[f32; 3]>,
    /// Tangents (xyz unit, along +u; w = ±1 gives the bitangent `w·(n × t)`); empty when the
    /// material has no normal map.
    pub tangents: Vec<[f32; 4]>,
    /// Texture coordinates; (0, 0) is the image's upper-left corner (glTF, wgpu).
    pub uvs: Vec<[f32; 2]>,
    /// Linear RGBA vertex colours (normalised bytes multiplying the material's base colour,
    /// glTF's COLOR_0); empty when the mesh has none.
    pub colours: Vec<[u8; 4]>,
    /// Triangle list, counter-clockwise seen from the side the normals face.
    pub indices: Vec<u32>,
    /// Per-vertex wind data (the `_WIND_*` attributes, docs/wind.md); empty when the mesh has
    /// none (the impostor, or an export with `--no-wind-data`).
    pub wind: crate::model::wind::WindStreams,
}

impl CpuMesh {
    /// The mesh turned by `rotation` and then moved by `translation_m` (plant space to scene
    /// space): positions, normals and tangents (their handedness `w` kept).
    pub fn transformed(mut self, rotation: glam::Quat, translation_m: glam::Vec3) -> Self {
        use glam::Vec3;
        for p in &mut self.positions {
            *p = (rotation * Vec3::from(*p) + translation_m).to_array();
        }
        for n in &mut self.normals {
            *n = (rotation * Vec3::from(*n)).to_array();
        }
        for t in &mut self.tangents {
            let v = rotation * Vec3::new(t[0], t[1], t[2]);
            *t = [v.x, v.y, v.z, t[3]];
        }
        self.wind.transform(rotation, translation_m);
        self
    }

    /// Triangle count.
    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }

    /// Vertex count.
    pub fn vertex_count(&self) -> usize {
        self.positions.len()
    }

    /// Axis-aligned bounds (min, max) of the positions, or `None` when empty.
    pub fn bounds(&self) -> Option<([f32; 3], [f32; 3])> {
        let first = *self.positions.first()?;
        let mut lo = first;
        let mut hi = first;
        for p in &self.positions {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        Some((lo, hi))
    }

    /// Total triangle area (m²), summed in f64.
    pub fn area_m2(&self) -> f64 {
        self.indices
            .chunks_exact(3)
            .map(|t| {
                let [a, b, c] = [0, 1, 2].map(|k| glam::Vec3::from(self.positions[t[k] as usize]).as_dvec3());
                0.5 * (b - a).cross(c - a).length()
            })
            .sum()
    }
}
