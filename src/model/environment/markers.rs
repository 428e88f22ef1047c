//! Space colonisation (Pałubicki et al. 2009 §4.1; Runions et al. 2007): buds compete for marker
//! points scattered in the growth volume.
//!
//! Per iteration every marker inside any bud's occupancy sphere is deleted; each remaining marker
//! goes to the closest bud whose perception cone (half-angle θ, radius r) contains it, ties broken
//! by the lower bud index. A bud with markers has `Q = 1` and `V` = the normalised sum of unit
//! vectors to them. Queries use a uniform grid hash of the buds (cell = the larger radius), which
//! has none of a kd-tree's trouble with many buds sharing a coordinate on a straight trunk.
//! Markers are processed in parallel and reduced in marker order, so the result is identical for
//! any thread count.

use glam::{IVec3, Vec3};
use rayon::prelude::*;
use rustc_hash::FxHashMap;

use super::EnvironmentError;
use crate::model::environment::volume::GrowthVolume;
use crate::model::seed::{Rng, Seed, Stream};

/// Marker result: killed by an occupancy sphere.
const KILLED: u32 = u32::MAX - 1;
/// Marker result: perceived by no bud.
const UNCLAIMED: u32 = u32::MAX;

/// The live markers and the query radii (m).
#[derive(Clone, Debug)]
pub struct MarkerSet {
    /// Live marker positions (plant space, m).
    pub positions: Vec<Vec3>,
    occupancy_m: f32,
    perception_m: f32,
    cos_half_angle: f32,
}

impl MarkerSet {
    /// A marker set from explicit positions.
    pub fn new(positions: Vec<Vec3>, occupancy_m: f32, perception_m: f32, half_angle_rad: f32) -> Self {
        Self {
            positions,
            occupancy_m,
            perception_m,
            cos_half_angle: half_angle_rad.cos(),
        }
    }

    /// Samples markers uniformly inside `volume` at `density_per_m3`, from the seed's marker
    /// stream: the volume's bounding box gets `density × box volume` candidates, those inside stay.
    pub fn sample_positions(
        volume: &GrowthVolume,
        density_per_m3: f64,
        max_markers: u64,
        seed: Seed,
    ) -> Result<Vec<Vec3>, EnvironmentError> {
        let Some((lo, hi)) = volume.bounds_m() else {
            return Ok(Vec::new());
        };
        let size = (hi - lo).max(Vec3::ZERO).as_dvec3();
        let candidates = (density_per_m3 * size.x * size.y * size.z).round();
        if !(candidates <= max_markers as f64) {
            return Err(EnvironmentError::TooManyMarkers {
                markers: candidates,
                max: max_markers,
            });
        }
        let mut rng = Rng::new(seed, Stream::Markers);
        let mut out = Vec::new();
        for _ in 0..candidates as u64 {
            let u = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32());
            let p = lo + (hi - lo) * u;
            if volume.contains(p) {
                out.push(p);
            }
        }
        Ok(out)
    }

    /// Live marker count.
    pub fn len(&self) -> usize {
        self.positions.len()
    }

    /// True when every marker has been consumed.
    pub fn is_empty(&self) -> bool {
        self.positions.is_empty()
    }

    /// Deletes occupied markers, assigns the rest, and fills `q` (0 or 1) and `v` (unit, or the
    /// bud's own direction when it perceives nothing) for buds at `pos` facing `dir`.
    pub fn evaluate(&mut self, pos: &[Vec3], dir: &[Vec3], q: &mut [f32], v: &mut [Vec3]) {
        let cell = self.perception_m.max(self.occupancy_m).max(1e-6);
        let grid = BudGrid::new(pos, cell);
        let occ2 = self.occupancy_m * self.occupancy_m;
        let per2 = self.perception_m * self.perception_m;
        let cos_t = self.cos_half_angle;
        let claims: Vec<u32> = self
            .positions
            .par_iter()
            .with_min_len(1024)
            .map(|&m| {
                let mut best = UNCLAIMED;
                let mut best_d2 = f32::INFINITY;
                let c = grid.cell_of(m);
                for dz in -1..=1 {
                    for dy in -1..=1 {
                        for dx in -1..=1 {
                            for &b in grid.bucket(c + IVec3::new(dx, dy, dz)) {
                                let off = m - pos[b as usize];
                                let d2 = off.length_squared();
                                if d2 <= occ2 {
                                    return KILLED;
                                }
                                if d2 <= per2
                                    && off.dot(dir[b as usize]) >= cos_t * d2.sqrt()
                                    && (d2 < best_d2 || (d2 == best_d2 && b < best))
                                {
                                    best = b;
                                    best_d2 = d2;
                                }
                            }
                        }
                    }
                }
                best
            })
            .collect();
        q.iter_mut().for_each(|x| *x = 0.0);
        v.iter_mut().for_each(|x| *x = Vec3::ZERO);
        for (m, &b) in self.positions.iter().zip(&claims) {
            if b < KILLED {
                let off = *m - pos[b as usize];
                // d2 > occupancy² ≥ 0 here, so the offset is non-zero.
                v[b as usize] += off.normalize_or_zero();
                q[b as usize] = 1.0;
            }
        }
        for (vi, &d) in v.iter_mut().zip(dir) {
            *vi = vi.try_normalize().unwrap_or(d);
        }
        let mut k = 0;
        self.positions.retain(|_| {
            let keep = claims[k] != KILLED;
            k += 1;
            keep
        });
    }
}

/// Buds bucketed by a uniform grid; buckets hold bud indices in ascending order.
struct BudGrid {
    inv_cell: f32,
    order: Vec<u32>,
    buckets: FxHashMap<IVec3, (u32, u32)>,
}

impl BudGrid {
    fn new(pos: &[Vec3], cell: f32) -> Self {
        let inv_cell = 1.0 / cell;
        let cell_of = |p: Vec3| (p * inv_cell).floor().as_ivec3();
        let mut keyed: Vec<(IVec3, u32)> = pos.iter().enumerate().map(|(i, &p)| (cell_of(p), i as u32)).collect();
        keyed.par_sort_unstable_by_key(|&(c, i)| (c.x, c.y, c.z, i));
        let mut buckets = FxHashMap::default();
        let mut start = 0;
        while start < keyed.len() {
            let c = keyed[start].0;
            let mut end = start + 1;
            while end < keyed.len() && keyed[end].0 == c {
                end += 1;
            }
            buckets.insert(c, (start as u32, end as u32));
            start = end;
        }
        Self {
            inv_cell,
            order: keyed.into_iter().map(|(_, i)| i).collect(),
            buckets,
        }
    }

    #[inline]
    fn cell_of(&self, p: Vec3) -> IVec3 {
        (p * self.inv_cell).floor().as_ivec3()
    }

    #[inline]
    fn bucket(&self, c: IVec3) -> &[u32] {
        match self.buckets.get(&c) {
            Some(&(s, e)) => &self.order[s as usize..e as usize],
            None => &[],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closest_bud_wins_ties_by_index() {
        let mut m = MarkerSet::new(vec![Vec3::new(0.0, 1.0, 0.0), Vec3::new(3.0, 1.0, 0.0)], 0.1, 5.0, 1.5);
        let pos = [Vec3::new(-1.0, 1.0, 0.0), Vec3::new(1.0, 1.0, 0.0), Vec3::new(3.0, 0.0, 0.0)];
        let dir = [Vec3::X, -Vec3::X, Vec3::Y];
        let mut q = [0.0; 3];
        let mut v = [Vec3::ZERO; 3];
        m.evaluate(&pos, &dir, &mut q, &mut v);
        // Marker 0 is equidistant from buds 0 and 1: bud 0 wins by index.
        assert_eq!(q, [1.0, 0.0, 1.0]);
        assert!((v[0] - Vec3::X).length() < 1e-6);
        assert_eq!(v[1], -Vec3::X, "no markers: default direction");
        assert!((v[2] - Vec3::Y).length() < 1e-6);
        assert_eq!(m.len(), 2);
    }

    #[test]
    fn occupancy_kills_and_cone_filters() {
        let mut m = MarkerSet::new(
            vec![Vec3::ZERO, Vec3::new(0.0, -2.0, 0.0), Vec3::new(0.0, 2.0, 0.0)],
            0.5,
            4.0,
            0.5,
        );
        let mut q = [0.0];
        let mut v = [Vec3::ZERO];
        m.evaluate(&[Vec3::ZERO], &[Vec3::Y], &mut q, &mut v);
        assert_eq!(m.len(), 2, "the marker exactly on the bud is deleted");
        assert_eq!(q, [1.0]);
        assert!((v[0] - Vec3::Y).length() < 1e-6, "the marker behind the bud is outside its cone");
    }

    #[test]
    fn marker_on_bud_with_zero_occupancy_is_deleted_without_nan() {
        let mut m = MarkerSet::new(vec![Vec3::ONE], 0.0, 2.0, 1.0);
        let mut q = [0.0];
        let mut v = [Vec3::ZERO];
        m.evaluate(&[Vec3::ONE], &[Vec3::Y], &mut q, &mut v);
        assert!(m.is_empty());
        assert!(v[0].is_finite());
    }
}
