//! What a viewer reads back from a `--quantize` export: each attribute decoded from the
//! integers [`super::quantize`] writes, as glTF defines them (positions `translation + scale · q`,
//! normalised bytes `max(c / 127, −1)`, UVs through the texture transform), directions
//! renormalised as a shader does. Built on the encoder's own functions, so what is measured is
//! exactly what the file holds; `sylva tradeoff` renders it against the f32 plant.

use super::quantize::{
    NORMAL_STRIDE_BYTES, POSITION_STRIDE_BYTES, PlantGrids, PositionGrid, USHORT_MAX, UvGrid, encode_normals,
    encode_tangents,
};
use crate::model::mesh::CpuMesh;
use crate::model::mesh::plant::PlantMesh;

impl PositionGrid {
    /// Where a viewer puts each padded i16 triple of `bytes` ([`Self::encode`]'s): the node's
    /// `translation + scale · q`, in f32 as a node transform computes it.
    pub(crate) fn decode(&self, bytes: &[u8]) -> Vec<[f32; 3]> {
        bytes
            .chunks_exact(POSITION_STRIDE_BYTES)
            .map(|e| {
                [0, 1, 2].map(|k| self.offset_m[k] + self.step_m * i16::from_le_bytes([e[2 * k], e[2 * k + 1]]) as f32)
            })
            .collect()
    }
}

impl UvGrid {
    /// The UVs a viewer samples with from `bytes` ([`Self::encode`]'s): `q / 65535`, or the
    /// texture transform's `offset + scale · q`.
    pub(crate) fn decode(&self, bytes: &[u8]) -> Vec<[f32; 2]> {
        bytes
            .chunks_exact(4)
            .map(|e| {
                [0, 1].map(|k| {
                    let q = u16::from_le_bytes([e[2 * k], e[2 * k + 1]]) as f32;
                    match *self {
                        UvGrid::Unit => q / USHORT_MAX as f32,
                        UvGrid::Grid { offset, step } => offset[k] + step[k] * q,
                    }
                })
            })
            .collect()
    }
}

impl PlantGrids {
    /// `plant` as a viewer loading an export on these grids sees it: every level's attributes
    /// encoded as the file stores them and decoded as glTF reads them back. An attribute without
    /// a grid stays as it is (the file keeps it f32); colours and indices are stored unchanged,
    /// and [`PlantMesh::leaves`] (the pruning order, not in the file) is left as it is.
    pub(crate) fn round_trip(&self, plant: &PlantMesh) -> PlantMesh {
        let mut out = plant.clone();
        for lod in &mut out.lods {
            round_trip_mesh(&mut lod.bark, self.position, self.bark_uv);
            round_trip_mesh(&mut lod.leaves, self.position, self.leaf_uv);
        }
        out
    }
}

/// `plant` as a viewer sees its `--quantize` export ([`PlantGrids::round_trip`] on the export's
/// own grids), for measuring what quantisation costs on screen.
pub(crate) fn dequantized(plant: &PlantMesh) -> PlantMesh {
    PlantGrids::for_export(plant).round_trip(plant)
}

/// One mesh's attributes through the file and back (see [`PlantGrids::round_trip`]).
fn round_trip_mesh(mesh: &mut CpuMesh, position: Option<PositionGrid>, uv: Option<UvGrid>) {
    if let Some(grid) = position {
        mesh.positions = grid.decode(&grid.encode(&mesh.positions).0);
    }
    mesh.normals = decode_normals(&encode_normals(&mesh.normals));
    mesh.tangents = decode_tangents(&encode_tangents(&mesh.tangents));
    if let Some(grid) = uv {
        mesh.uvs = grid.decode(&grid.encode(&mesh.uvs));
    }
}

/// A normalised `BYTE` as glTF reads it: `max(c / 127, −1)`.
fn unorm_i8(c: u8) -> f32 {
    (c as i8 as f32 / 127.0).max(-1.0)
}

/// A normalised i8 direction renormalised, as a shader does before lighting with it (the
/// stored one is unit only within the validator's slack).
fn unit_from_i8(e: &[u8]) -> [f32; 3] {
    let v = glam::Vec3::new(unorm_i8(e[0]), unorm_i8(e[1]), unorm_i8(e[2]));
    v.normalize_or(v).to_array()
}

/// The normals a viewer lights with from `bytes` ([`encode_normals`]'), renormalised.
pub(crate) fn decode_normals(bytes: &[u8]) -> Vec<[f32; 3]> {
    bytes.chunks_exact(NORMAL_STRIDE_BYTES).map(unit_from_i8).collect()
}

/// The tangents a viewer reads from `bytes` ([`encode_tangents`]'), `xyz` renormalised.
pub(crate) fn decode_tangents(bytes: &[u8]) -> Vec<[f32; 4]> {
    bytes
        .chunks_exact(4)
        .map(|e| {
            let [x, y, z] = unit_from_i8(e);
            [x, y, z, unorm_i8(e[3])]
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::super::quantize::tests::mesh;
    use super::*;

    #[test]
    fn decoding_inverts_the_encoders_bytes() {
        let m = mesh(
            vec![[-1.0, 0.0, 0.5], [3.0, 25.7, -2.0], [0.123_4, 4.567_8, -0.891_2]],
            vec![[0.0, 0.0], [9.0, 60.1], [3.33, 0.707]],
        );
        // Positions and bark UVs: what a viewer reads back lies on the grid, within half a
        // step of the vertex, and encodes to the very bytes it came from.
        let grid = PositionGrid::fit(std::iter::once(&m), 0.002).unwrap();
        let (bytes, ..) = grid.encode(&m.positions);
        let back = grid.decode(&bytes);
        assert_eq!(grid.encode(&back).0, bytes);
        for (p, b) in m.positions.iter().zip(&back) {
            assert!((0..3).all(|k| (p[k] - b[k]).abs() <= grid.step_m / 2.0), "{p:?} {b:?}");
        }
        let uv = UvGrid::fit(std::iter::once(&m), (256, 512)).unwrap();
        let bytes = uv.encode(&m.uvs);
        let back = uv.decode(&bytes);
        assert_eq!(uv.encode(&back), bytes);
        let UvGrid::Grid { step, .. } = uv else {
            panic!("bark UVs need a transform")
        };
        for (t, b) in m.uvs.iter().zip(&back) {
            assert!((0..2).all(|k| (t[k] - b[k]).abs() <= step[k] / 2.0), "{t:?} {b:?}");
        }
        // Leaf corners are exact at 0 and 1.
        let corners = [[0.0, 1.0], [1.0, 0.0]];
        assert_eq!(UvGrid::Unit.decode(&UvGrid::Unit.encode(&corners)), corners);
        // Directions: unit, along the stored integers, within the encoder's bound of the
        // original; tangent signs exact.
        let n = glam::Vec3::new(0.3, -0.8, 0.52).normalize();
        let bytes = encode_normals(&[n.to_array()]);
        let back = glam::Vec3::from(decode_normals(&bytes)[0]);
        let stored = glam::Vec3::new(bytes[0] as i8 as f32, bytes[1] as i8 as f32, bytes[2] as i8 as f32);
        assert!(
            (back.length() - 1.0).abs() < 1e-6 && back.cross(stored).length() < 1e-4,
            "{back} {stored}"
        );
        assert!((back - n).length() <= 1.0 / 127.0, "{back} {n}");
        let t = decode_tangents(&encode_tangents(&[[0.0, 0.6, 0.8, -1.0]]))[0];
        assert_eq!(t[3], -1.0);
        assert!((glam::Vec3::new(t[0], t[1], t[2]) - glam::Vec3::new(0.0, 0.6, 0.8)).length() <= 1.0 / 127.0);
        assert_eq!(decode_normals(&[0, 129, 0, 0]), [[0.0, -1.0, 0.0]]);
    }

    #[test]
    fn a_round_tripped_plant_moves_within_the_reported_error() {
        let level = crate::model::lod::chain::LodLevel {
            index: 0,
            plant_height_px: 600.0,
            full_detail: true,
            kept_fraction: 1.0,
            chord_tolerance_m: 0.002,
            cut_radius_m: 0.0,
            screen_coverage: 0.0,
        };
        let bark = CpuMesh {
            positions: vec![[0.0, 0.0, 0.0], [0.31, 2.7, -0.05], [-0.2, 5.1, 0.4]],
            normals: vec![[1.0, 0.0, 0.0], [0.0, 0.6, 0.8], [0.48, 0.6, 0.64]],
            tangents: vec![[0.0, 1.0, 0.0, 1.0]; 3],
            uvs: vec![[0.0, 0.0], [0.5, 13.37], [1.0, 27.1]],
            colours: vec![[200, 180, 160, 255]; 3],
            indices: vec![0, 1, 2],
            wind: Default::default(),
        };
        let leaves = CpuMesh {
            positions: vec![[0.1, 5.0, 0.1], [0.1, 5.1, 0.1], [0.2, 5.1, 0.1]],
            normals: vec![[0.0, 0.0, 1.0]; 3],
            uvs: vec![[0.0, 1.0], [1.0, 1.0], [1.0, 0.0]],
            indices: vec![0, 1, 2],
            ..Default::default()
        };
        let plant = PlantMesh {
            lods: vec![crate::model::mesh::plant::LodMesh {
                level,
                bark,
                leaves,
                leaves_kept: 0,
                leaf_side_scale: 1.0,
                axes_dropped: 0,
                twig_areas: None,
            }],
            leaves: Vec::new(),
            crown_centre_m: glam::Vec3::ZERO,
            trunk_base_m: glam::Vec3::ZERO,
            extent_m: 5.1,
            impostor: None,
        };
        let grids = PlantGrids::for_export(&plant);
        let report = grids.report();
        let seen = dequantized(&plant);
        assert_eq!(seen, grids.round_trip(&plant));
        let (a, b) = (&plant.lods[0], &seen.lods[0]);
        let moved = [(&a.bark, &b.bark), (&a.leaves, &b.leaves)]
            .iter()
            .flat_map(|(x, y)| x.positions.iter().zip(&y.positions))
            .map(|(p, q)| glam::Vec3::from(*p).distance(glam::Vec3::from(*q)))
            .fold(0.0, f32::max);
        assert!(
            moved > 0.0 && moved <= report.position_error_max_m.unwrap(),
            "{moved} {report:?}"
        );
        // What a viewer reads is already on every grid: a second trip changes nothing.
        let again = grids.round_trip(&seen);
        assert_eq!(again.lods[0].bark.positions, b.bark.positions);
        assert_eq!(again.lods[0].bark.uvs, b.bark.uvs);
        assert_eq!(b.leaves.uvs, a.leaves.uvs, "leaf corners are exact");
        assert_eq!((&b.bark.colours, &b.bark.indices), (&a.bark.colours, &a.bark.indices));
    }
}
