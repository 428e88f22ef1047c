//! `KHR_mesh_quantization` (`--quantize`): vertex attributes as 16- and 8-bit integers instead
//! of f32, for files about 40 % smaller. What each attribute becomes, and why:
//!
//! - **POSITION**: `SHORT` VEC3, *not* normalised, each element padded to 8 bytes (glTF aligns
//!   every vertex element to 4). The integers count steps of one grid for the whole plant
//!   (every level, bark and leaves), which every level's node carries: `scale` is the step on
//!   all three axes (uniform, so normals need no correction) and `translation` the grid's
//!   origin, so a vertex is `translation + scale · q`. Not normalised, because then the step
//!   is the scale itself: a power of two, exact in JSON and in f32, and the accessor's
//!   `min`/`max` are the integers written, which the validator compares exactly (normalised
//!   values are divided by 32767 first). One grid for every level, so a viewer that shows a
//!   coarser MSFT_lod level under the first level's transform still places it right.
//!   The step is the finest power of two that holds the plant within ±32767 steps. Each
//!   coordinate moves by at most half a step, a vertex by at most √3/2 of one, and that must
//!   stay within the finest level's chord tolerance (the mesher's own error bound): a plant
//!   wider than 65,534 steps of the largest power of two within 2/√3 tolerances (128 m at the
//!   default 2 mm; every species in `presets/` is under 31 m and gets a step of 0.49 mm or
//!   finer) keeps f32 positions, its other attributes still quantised.
//! - **NORMAL**: normalised `BYTE` VEC3 padded to 4 bytes; **TANGENT**: normalised `BYTE` VEC4,
//!   `w` = ±127, exactly ±1. Components are rounded to 1/127 (a direction error of at most
//!   √3/2 · 1/127); a rounded vector whose length strays past what the validator accepts as
//!   unit (0.00674) is replaced by the closest direction among its neighbours that does not.
//! - **TEXCOORD_0**: `UNSIGNED_SHORT` VEC2. UVs inside [0, 1] (the leaf cards' corners) are
//!   normalised: `q / 65535`, exact at 0 and 1, no transform. Bark UVs run past 1 (`u` counts
//!   tiles around an axis, `v` grows along it, up to about 90 repeats), so they are not
//!   normalised: `offset + step · q` on a power-of-two grid per axis (offset a whole number of
//!   repeats, step the finest that holds the range), undone by `KHR_texture_transform` on the
//!   material's textures, which glTF applies as `offset + scale · uv`. The error is at most
//!   half a step; a range that would need a step coarser than one texel of the texture keeps
//!   f32 UVs for that material.
//! - **COLOR_0** is already normalised `UNSIGNED_BYTE`, and indices stay `UNSIGNED_INT`.
//!
//! Every value is computed element by element from the mesh alone, so the bytes are the same
//! for any thread count.

use rayon::prelude::*;
use serde::Serialize;

use crate::model::mesh::CpuMesh;
use crate::model::mesh::plant::PlantMesh;
use crate::model::textures::{BARK_SIZE_PX, LEAF_SIZE_PX};

/// How an export stores its vertex attributes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum VertexEncoding {
    /// f32 everywhere: core glTF 2.0, every viewer loads it.
    #[default]
    Float,
    /// `KHR_mesh_quantization` (a required extension): 16- and 8-bit integers, positions within
    /// the chord tolerance (the layout: docs/algorithms.md §7).
    Quantized,
}

/// What a quantised export chose: the grids and the error they allow.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct QuantizationReport {
    /// POSITION grid step (m), a power of two; `None` when the plant is too large for 16 bits
    /// within the chord tolerance and positions stayed f32.
    pub position_step_m: Option<f32>,
    /// Largest distance a vertex moves (m): √3/2 of the step.
    pub position_error_max_m: Option<f32>,
    /// Bark TEXCOORD_0 step (u, v) in texture repeats; `None` when there is no bark or its UVs
    /// stayed f32.
    pub bark_uv_step: Option<[f32; 2]>,
}

/// The validator's slack on a unit vector's length (0.00674), less a margin for its f32 sums.
const UNIT_SLACK: f32 = 0.0065;
/// Largest signed 16-bit grid index used (−32767..=32767, symmetric).
const SHORT_MAX: f64 = 32767.0;
/// Largest unsigned 16-bit value.
pub(super) const USHORT_MAX: f64 = 65535.0;
/// Bytes per padded POSITION element: three i16 and two bytes of padding.
pub(crate) const POSITION_STRIDE_BYTES: usize = 8;
/// Bytes per padded NORMAL element: three i8 and one byte of padding.
pub(crate) const NORMAL_STRIDE_BYTES: usize = 4;

/// The power of two `2^e` with the smallest `e` for which `range / 2^e <= steps` (exact
/// comparisons only, so the choice is the same on every platform); `None` for a range that is
/// not finite.
fn power_of_two_step(range: f64, steps: f64) -> Option<f64> {
    if !range.is_finite() || range < 0.0 {
        return None;
    }
    // Start from the logarithm's guess and correct it exactly: a libm that rounds differently
    // cannot change the result. Below 2^-40 m (or repeats) a finer step buys nothing in f32.
    let mut e = (range / steps).log2().ceil().clamp(-40.0, 1000.0) as i32;
    while e > -40 && range / 2f64.powi(e - 1) <= steps {
        e -= 1;
    }
    while range / 2f64.powi(e) > steps {
        e += 1;
    }
    Some(2f64.powi(e))
}

/// One uniform grid for every position of a plant: `offset_m + step_m · q`, `q` in i16³.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct PositionGrid {
    /// The grid's origin (m), a whole number of steps: the nodes' `translation`.
    pub offset_m: [f32; 3],
    /// The step (m), a power of two: the nodes' `scale`.
    pub step_m: f32,
}

impl PositionGrid {
    /// The finest power-of-two grid that holds every vertex of `meshes` within ±32767 steps,
    /// or `None` when there is no vertex, a coordinate is not finite, or the grid's error
    /// (√3/2 of a step) would exceed `max_error_m`.
    pub(crate) fn fit<'m>(meshes: impl Iterator<Item = &'m CpuMesh> + Clone, max_error_m: f32) -> Option<Self> {
        let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
        for p in meshes.clone().flat_map(|m| &m.positions) {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k] as f64);
                hi[k] = hi[k].max(p[k] as f64);
            }
        }
        if !lo.iter().chain(&hi).all(|c| c.is_finite()) {
            return None;
        }
        let extent = (0..3).map(|k| hi[k] - lo[k]).fold(0.0, f64::max);
        let mut step = power_of_two_step(extent, 2.0 * SHORT_MAX - 1.0)?;
        // The origin is a whole number of steps, rounded to f32: far from the plant's origin
        // that can push a side past the range, so the step doubles until every vertex fits
        // (or the tolerance stops it).
        for _ in 0..64 {
            if step * 3f64.sqrt() / 2.0 > max_error_m as f64 {
                return None;
            }
            let offset_m = [0, 1, 2].map(|k| ((0.5 * (lo[k] + hi[k]) / step).round() * step) as f32);
            let grid = PositionGrid {
                offset_m,
                step_m: step as f32,
            };
            let fits = (0..3).all(|k| {
                let q = |c: f64| ((c - offset_m[k] as f64) / step).round();
                q(lo[k]) >= -SHORT_MAX && q(hi[k]) <= SHORT_MAX
            });
            if fits {
                return Some(grid);
            }
            step *= 2.0;
        }
        None
    }

    /// Largest distance (m) a vertex moves on this grid.
    pub(crate) fn max_error_m(&self) -> f32 {
        self.step_m * 3f32.sqrt() / 2.0
    }

    /// The grid index of one coordinate (clamped: [`Self::fit`] made every vertex fit).
    fn index(&self, c: f32, k: usize) -> i16 {
        ((c as f64 - self.offset_m[k] as f64) / self.step_m as f64)
            .round()
            .clamp(-SHORT_MAX, SHORT_MAX) as i16
    }

    /// `positions` as padded little-endian i16 triples, with their per-axis min and max.
    pub(crate) fn encode(&self, positions: &[[f32; 3]]) -> (Vec<u8>, [i16; 3], [i16; 3]) {
        let q: Vec<[i16; 3]> = positions
            .par_iter()
            .with_min_len(PARALLEL_MIN)
            .map(|p| [0, 1, 2].map(|k| self.index(p[k], k)))
            .collect();
        let (lo, hi) = q
            .par_iter()
            .with_min_len(PARALLEL_MIN)
            .fold(
                || ([i16::MAX; 3], [i16::MIN; 3]),
                |(lo, hi), v| ([0, 1, 2].map(|k| lo[k].min(v[k])), [0, 1, 2].map(|k| hi[k].max(v[k]))),
            )
            .reduce(
                || ([i16::MAX; 3], [i16::MIN; 3]),
                |(a, b), (c, d)| ([0, 1, 2].map(|k| a[k].min(c[k])), [0, 1, 2].map(|k| b[k].max(d[k]))),
            );
        let bytes = q
            .par_iter()
            .with_min_len(PARALLEL_MIN)
            .flat_map_iter(|v| {
                let [x, y, z] = v.map(i16::to_le_bytes);
                [x[0], x[1], y[0], y[1], z[0], z[1], 0, 0]
            })
            .collect();
        (bytes, lo, hi)
    }
}

/// Fewest vertices an encoding task takes: below it, splitting costs more than it saves.
const PARALLEL_MIN: usize = 16_384;

/// How one material's TEXCOORD_0 is stored.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum UvGrid {
    /// Every coordinate inside [0, 1]: normalised u16, `q / 65535`, no texture transform.
    Unit,
    /// `offset + step · q` per axis, u16 not normalised, undone by `KHR_texture_transform`.
    Grid {
        /// Whole repeats: the transform's `offset`.
        offset: [f32; 2],
        /// Powers of two: the transform's `scale`.
        step: [f32; 2],
    },
}

impl UvGrid {
    /// The grid for every UV of `meshes`, or `None` when there is none, one is not finite, or
    /// the range needs a step coarser than one texel of a `texture_px` image (keep f32).
    pub(crate) fn fit<'m>(meshes: impl Iterator<Item = &'m CpuMesh>, texture_px: (u32, u32)) -> Option<Self> {
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for uv in meshes.flat_map(|m| &m.uvs) {
            for k in 0..2 {
                lo[k] = lo[k].min(uv[k] as f64);
                hi[k] = hi[k].max(uv[k] as f64);
            }
        }
        if !lo.iter().chain(&hi).all(|c| c.is_finite()) {
            return None;
        }
        if lo.iter().all(|&c| c >= 0.0) && hi.iter().all(|&c| c <= 1.0) {
            return Some(UvGrid::Unit);
        }
        let texels = [texture_px.0, texture_px.1];
        let mut offset = [0.0; 2];
        let mut step = [0.0; 2];
        for k in 0..2 {
            offset[k] = lo[k].floor();
            let s = power_of_two_step(hi[k] - offset[k], USHORT_MAX)?;
            if s > 1.0 / texels[k] as f64 {
                return None;
            }
            step[k] = s;
        }
        Some(UvGrid::Grid {
            offset: offset.map(|c| c as f32),
            step: step.map(|c| c as f32),
        })
    }

    /// True when the values are normalised (no texture transform).
    pub(crate) fn normalized(&self) -> bool {
        matches!(self, UvGrid::Unit)
    }

    /// The texture transform that undoes the grid, `(offset, scale)`; `None` for [`UvGrid::Unit`].
    pub(crate) fn transform(&self) -> Option<([f32; 2], [f32; 2])> {
        match *self {
            UvGrid::Unit => None,
            UvGrid::Grid { offset, step } => Some((offset, step)),
        }
    }

    /// `uvs` as little-endian u16 pairs.
    pub(crate) fn encode(&self, uvs: &[[f32; 2]]) -> Vec<u8> {
        let grid = *self;
        uvs.par_iter()
            .with_min_len(PARALLEL_MIN)
            .flat_map_iter(move |uv| {
                let [u, v] = [0, 1].map(|k| {
                    let c = uv[k] as f64;
                    let q = match grid {
                        UvGrid::Unit => c * USHORT_MAX,
                        UvGrid::Grid { offset, step } => (c - offset[k] as f64) / step[k] as f64,
                    };
                    (q.round().clamp(0.0, USHORT_MAX) as u16).to_le_bytes()
                });
                [u[0], u[1], v[0], v[1]]
            })
            .collect()
    }
}

/// The grids of one plant's export.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct PlantGrids {
    /// Every level's positions; `None`: they stay f32.
    pub position: Option<PositionGrid>,
    /// Bark UVs (every level); `None`: no bark, or f32.
    pub bark_uv: Option<UvGrid>,
    /// Leaf UVs (every level); `None`: no leaves, or f32.
    pub leaf_uv: Option<UvGrid>,
}

impl PlantGrids {
    /// The grids for `plant`, its bark textures `bark_px` and leaf texture `leaf_px` in size.
    pub(crate) fn fit(plant: &PlantMesh, bark_px: (u32, u32), leaf_px: (u32, u32)) -> Self {
        let meshes = plant.lods.iter().flat_map(|l| [&l.bark, &l.leaves]);
        // The finest level's tolerance is the smallest (coarser levels only ever relax it).
        let tolerance_m = plant
            .lods
            .iter()
            .map(|l| l.level.chord_tolerance_m)
            .fold(f32::INFINITY, f32::min);
        PlantGrids {
            position: PositionGrid::fit(meshes, tolerance_m),
            bark_uv: UvGrid::fit(plant.lods.iter().map(|l| &l.bark), bark_px),
            leaf_uv: UvGrid::fit(plant.lods.iter().map(|l| &l.leaves), leaf_px),
        }
    }

    /// The grids an export of `plant` uses: UV steps bounded by a texel of its bark and leaf
    /// textures.
    pub(crate) fn for_export(plant: &PlantMesh) -> Self {
        Self::fit(plant, BARK_SIZE_PX, (LEAF_SIZE_PX, LEAF_SIZE_PX))
    }

    /// What these grids mean for the user.
    pub(crate) fn report(&self) -> QuantizationReport {
        QuantizationReport {
            position_step_m: self.position.map(|g| g.step_m),
            position_error_max_m: self.position.map(|g| g.max_error_m()),
            bark_uv_step: self.bark_uv.map(|g| match g {
                UvGrid::Unit => [1.0 / USHORT_MAX as f32; 2],
                UvGrid::Grid { step, .. } => step,
            }),
        }
    }
}

/// A unit vector as three i8 (of 127ths): rounded, or, when rounding strays past the
/// validator's unit-length slack, the closest direction among its neighbours that does not.
fn unit_i8(v: [f32; 3]) -> [i8; 3] {
    let rounded = v.map(|c| (c * 127.0).round().clamp(-127.0, 127.0));
    let length_ok = |c: [f32; 3]| ((c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt() / 127.0 - 1.0).abs() <= UNIT_SLACK;
    if length_ok(rounded) {
        return rounded.map(|c| c as i8);
    }
    let mut best = (rounded, f32::NEG_INFINITY);
    for d in 0..27 {
        let step = [d % 3, d / 3 % 3, d / 9].map(|s| s as f32 - 1.0);
        let c = [0, 1, 2].map(|k| (rounded[k] + step[k]).clamp(-127.0, 127.0));
        if !length_ok(c) {
            continue;
        }
        let cos = (c[0] * v[0] + c[1] * v[1] + c[2] * v[2]) / (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt();
        if cos > best.1 {
            best = (c, cos);
        }
    }
    best.0.map(|c| c as i8)
}

/// Unit normals as normalised i8 triples padded to 4 bytes.
pub(crate) fn encode_normals(normals: &[[f32; 3]]) -> Vec<u8> {
    normals
        .par_iter()
        .with_min_len(PARALLEL_MIN)
        .flat_map_iter(|&n| {
            let [x, y, z] = unit_i8(n);
            [x as u8, y as u8, z as u8, 0]
        })
        .collect()
}

/// Tangents as normalised i8 quadruples, `w` ±127 (exactly ±1).
pub(crate) fn encode_tangents(tangents: &[[f32; 4]]) -> Vec<u8> {
    tangents
        .par_iter()
        .with_min_len(PARALLEL_MIN)
        .flat_map_iter(|&[x, y, z, w]| {
            let [x, y, z] = unit_i8([x, y, z]);
            let w: i8 = if w < 0.0 { -127 } else { 127 };
            [x as u8, y as u8, z as u8, w as u8]
        })
        .collect()
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// A mesh of just these positions and UVs (the dequantiser's tests use it too).
    pub(crate) fn mesh(positions: Vec<[f32; 3]>, uvs: Vec<[f32; 2]>) -> CpuMesh {
        CpuMesh {
            positions,
            uvs,
            ..Default::default()
        }
    }

    #[test]
    fn position_grid_is_the_finest_power_of_two_that_fits() {
        let m = mesh(vec![[-1.0, 0.0, 0.5], [3.0, 25.7, -2.0]], vec![]);
        let grid = PositionGrid::fit(std::iter::once(&m), 0.002).unwrap();
        // 25.7 m in 65,534 steps: 0.39 mm, so 2^-11 m.
        assert_eq!(grid.step_m, 2f32.powi(-11));
        let (bytes, lo, hi) = grid.encode(&m.positions);
        assert_eq!(bytes.len(), 16);
        assert!(lo.iter().chain(&hi).all(|&q| q != i16::MIN), "the range is symmetric");
        for (p, q) in m.positions.iter().zip(bytes.chunks_exact(8)) {
            for k in 0..3 {
                let q = i16::from_le_bytes([q[2 * k], q[2 * k + 1]]);
                let back = grid.offset_m[k] + grid.step_m * q as f32;
                assert!((back - p[k]).abs() <= grid.step_m / 2.0, "{back} {p:?}");
            }
        }
        // 200 m across cannot meet 2 mm in 16 bits; nothing at all has no grid.
        let huge = mesh(vec![[0.0; 3], [200.0, 0.0, 0.0]], vec![]);
        assert_eq!(PositionGrid::fit(std::iter::once(&huge), 0.002), None);
        assert!(PositionGrid::fit(std::iter::once(&huge), 0.01).is_some());
        assert_eq!(PositionGrid::fit(std::iter::once(&CpuMesh::default()), 0.002), None);
        let nan = mesh(vec![[f32::NAN, 0.0, 0.0]], vec![]);
        assert_eq!(PositionGrid::fit(std::iter::once(&nan), 0.002), None);
    }

    #[test]
    fn uv_grids_are_unit_or_a_transform_within_a_texel() {
        let leaf = mesh(vec![], vec![[0.0, 1.0], [1.0, 0.0]]);
        assert_eq!(UvGrid::fit(std::iter::once(&leaf), (256, 256)), Some(UvGrid::Unit));
        assert_eq!(UvGrid::Unit.encode(&leaf.uvs), [0, 0, 255, 255, 255, 255, 0, 0]);
        let bark = mesh(vec![], vec![[0.0, 0.0], [9.0, 60.1]]);
        let grid = UvGrid::fit(std::iter::once(&bark), (256, 512)).unwrap();
        assert_eq!(
            grid,
            UvGrid::Grid {
                offset: [0.0, 0.0],
                step: [2f32.powi(-12), 2f32.powi(-10)]
            }
        );
        // 300 repeats along would need a step of 1/128: coarser than a texel of 512.
        let long = mesh(vec![], vec![[0.0, 0.0], [1.0, 300.0]]);
        assert_eq!(UvGrid::fit(std::iter::once(&long), (256, 512)), None);
    }

    #[test]
    fn normals_stay_unit_and_close() {
        let mut worst = 0.0f32;
        for i in 0..20_000 {
            // A spiral over the sphere, plus the axes and diagonals.
            let t = i as f32 / 20_000.0;
            let (z, a) = (1.0 - 2.0 * t, i as f32 * 2.399_963);
            let r = (1.0 - z * z).max(0.0).sqrt();
            let n = glam::Vec3::new(r * a.cos(), r * a.sin(), z).normalize();
            let q = glam::Vec3::from(unit_i8(n.to_array()).map(|c| c as f32 / 127.0));
            assert!((q.length() - 1.0).abs() <= 0.00674, "{n} {q}");
            worst = worst.max((q.normalize() - n).length());
        }
        assert!(worst <= 1.0 / 127.0, "{worst}");
        assert_eq!(encode_tangents(&[[1.0, 0.0, 0.0, -1.0]]), [127, 0, 0, 129]);
        assert_eq!(encode_normals(&[[0.0, -1.0, 0.0]]), [0, 129, 0, 0]);
    }
}
