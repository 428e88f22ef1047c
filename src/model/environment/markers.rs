//! Space colonisation (Pałubicki et al. 2009 §4.1; Runions et al. 2007): buds compete for marker
//! points scattered in the growth volume.
//!
//! Per iteration every marker inside any bud's occupancy sphere is deleted; each remaining marker
//! goes to the closest bud whose perception cone (half-angle θ, radius r) contains it, ties broken
//! by the lower bud index. A bud with markers has `Q = 1` and `V` = the normalised sum of unit
//! vectors to them. Queries use uniform grids (markers bucketed by cells of the perception radius,
//! buds counting-sorted into a dense grid of half that), which have none of a kd-tree's trouble
//! with many buds sharing a coordinate on a straight trunk; only marker cells within reach of a
//! bud are visited, so markers far from the crown cost nothing until the plant reaches them.
//! Markers are processed in parallel and reduced in marker order, so the result is identical for
//! any thread count.

use glam::{IVec3, Vec3};
use rayon::prelude::*;

use super::EnvironmentError;
use crate::model::environment::volume::GrowthVolume;
use crate::model::options::{FieldProblem, options};
use crate::model::seed::{Rng, Seed, Stream};

options! {
    /// Space colonisation (marker) settings. Radii are in base internode lengths.
    pub struct MarkerOptions {
        /// Markers per cubic metre of growth volume.
        #[range(1e-3, 1e9)]
        density_per_m3: f64 = 2000.0,
        /// Occupancy radius ρ (internode lengths): markers this close to a bud are removed. At
        /// least half an internode, so a marker approached head-on always dies (Runions et al.
        /// 2007) and a volume can fill; less than the perception radius.
        #[range(0.5, 100.0)]
        occupancy_radius_internodes: f32 = 2.0,
        /// Perception radius r (internode lengths).
        #[range(0.01, 100.0)]
        perception_radius_internodes: f32 = 4.0,
        /// Perception cone half-angle θ (rad) around the bud direction (a half-angle, not the
        /// aperture; 0.8 ≈ 46°).
        #[range(0.01, std::f64::consts::PI)]
        perception_half_angle_rad: f32 = 0.8,
        /// Most markers allowed; more fails with a clear error.
        #[range(1, 200_000_000)]
        max_markers: u64 = 20_000_000,
    }
    check = check_radii;
}

/// Runions et al. 2007: the kill distance must be below the influence radius, or every marker a
/// bud could perceive is deleted first and nothing grows.
fn check_radii(m: &MarkerOptions, prefix: &str, out: &mut Vec<FieldProblem>) {
    if m.occupancy_radius_internodes >= m.perception_radius_internodes {
        out.push(FieldProblem {
            path: format!("{prefix}occupancy_radius_internodes"),
            value: m.occupancy_radius_internodes.to_string(),
            expected: format!(
                "less than {prefix}perception_radius_internodes = {}",
                m.perception_radius_internodes
            ),
        });
    }
}

/// Marker result: killed by an occupancy sphere.
const KILLED: u32 = u32::MAX - 1;
/// Marker result: perceived by no bud.
const UNCLAIMED: u32 = u32::MAX;

/// The markers, bucketed by cells of the perception radius, and the query radii (m).
#[derive(Clone, Debug)]
pub(crate) struct MarkerSet {
    /// Marker positions (plant space, m), sorted by cell; dead ones stay until compaction.
    positions: Vec<Vec3>,
    alive: Vec<bool>,
    /// True when the marker was perceived by no bud at its last evaluation: it can only change
    /// fate when a new bud appears within reach (old buds never move, only disappear).
    settled: Vec<bool>,
    live: usize,
    /// Non-empty cells in key order: (cell, first marker, end).
    cells: Vec<(IVec3, u32, u32)>,
    cell_m: f32,
    occupancy_m: f32,
    perception_m: f32,
    cos_half_angle: f32,
}

impl MarkerSet {
    /// A marker set from explicit positions.
    pub(crate) fn new(positions: Vec<Vec3>, occupancy_m: f32, perception_m: f32, half_angle_rad: f32) -> Self {
        let cell_m = perception_m.max(occupancy_m).max(1e-6);
        let inv = 1.0 / cell_m;
        let mut keyed: Vec<((i32, i32, i32), u32, Vec3)> = positions
            .into_iter()
            .enumerate()
            .map(|(i, p)| (key(cell_of(p, inv)), i as u32, p))
            .collect();
        // (cell, original index) is unique, so an unstable sort is as repeatable as a stable one.
        keyed.par_sort_unstable_by_key(|&(k, i, _)| (k, i));
        let mut set = Self {
            positions: keyed.into_iter().map(|(_, _, p)| p).collect(),
            alive: Vec::new(),
            settled: Vec::new(),
            live: 0,
            cells: Vec::new(),
            cell_m,
            occupancy_m,
            perception_m,
            cos_half_angle: half_angle_rad.cos(),
        };
        set.alive = vec![true; set.positions.len()];
        set.settled = vec![false; set.positions.len()];
        set.rebuild();
        set
    }

    /// Drops dead markers and rebuilds the cell index (order is kept).
    fn rebuild(&mut self) {
        let alive = &self.alive;
        let mut k = 0;
        self.positions.retain(|_| {
            k += 1;
            alive[k - 1]
        });
        let mut k = 0;
        self.settled.retain(|_| {
            k += 1;
            alive[k - 1]
        });
        self.alive = vec![true; self.positions.len()];
        self.live = self.positions.len();
        self.cells.clear();
        let inv = 1.0 / self.cell_m;
        let mut start = 0;
        while start < self.positions.len() {
            let c = cell_of(self.positions[start], inv);
            let mut end = start + 1;
            while end < self.positions.len() && cell_of(self.positions[end], inv) == c {
                end += 1;
            }
            self.cells.push((c, start as u32, end as u32));
            start = end;
        }
    }

    /// Samples markers uniformly inside `volume` at `density_per_m3`, from the seed's marker
    /// stream: the volume's bounding box gets `density × box volume` candidates, those inside stay.
    pub(crate) fn sample_positions(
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
    pub(crate) fn len(&self) -> usize {
        self.live
    }

    /// True when every marker has been consumed.
    pub(crate) fn is_empty(&self) -> bool {
        self.live == 0
    }

    /// Bytes held.
    pub(crate) fn bytes(&self) -> usize {
        use std::mem::size_of;
        self.positions.capacity() * size_of::<Vec3>()
            + self.alive.capacity() * size_of::<bool>()
            + self.settled.capacity() * size_of::<bool>()
            + self.cells.capacity() * size_of::<(IVec3, u32, u32)>()
    }

    /// Deletes occupied markers, assigns the rest, and fills `q` (0 or 1) and `v` (unit, or the
    /// bud's own direction when it perceives nothing) for buds at `pos` facing `dir`.
    ///
    /// `fresh[b]` says bud `b` appeared since the previous call: a marker no bud perceived last
    /// time is only looked at again when a fresh bud is within reach.
    pub(crate) fn evaluate(&mut self, pos: &[Vec3], dir: &[Vec3], fresh: &[bool], q: &mut [f32], v: &mut [Vec3]) {
        q.iter_mut().for_each(|x| *x = 0.0);
        v.iter_mut().for_each(|x| *x = Vec3::ZERO);
        let reach = self.perception_m.max(self.occupancy_m);
        let Some(grid) = BudGrid::new(pos, dir, 0.5 * reach, reach) else {
            return;
        };
        let (fresh_pos, fresh_dir): (Vec<Vec3>, Vec<Vec3>) =
            (0..pos.len()).filter(|&b| fresh[b]).map(|b| (pos[b], dir[b])).unzip();
        let fresh_grid = BudGrid::new(&fresh_pos, &fresh_dir, 0.5 * reach, reach);
        // Live markers in cells that some bud can reach, in cell order.
        let cell_m = self.cell_m;
        // (cell, whether a fresh bud can reach it): settled markers in cells no fresh bud can
        // reach keep their fate without a look.
        let near: Vec<(usize, bool)> = (0..self.cells.len())
            .into_par_iter()
            .with_min_len(256)
            .filter_map(|i| {
                let lo = self.cells[i].0.as_vec3() * cell_m;
                let (lo, hi) = (lo - reach, lo + cell_m + reach);
                grid.any_bud_near_box(lo, hi)
                    .then(|| (i, fresh_grid.as_ref().is_some_and(|g| g.any_bud_near_box(lo, hi))))
            })
            .collect();
        let positions = &self.positions;
        let settled = &self.settled;
        let alive = &self.alive;
        let cells = &self.cells;
        let candidates: Vec<u32> = near
            .par_iter()
            .with_min_len(64)
            .flat_map_iter(|&(i, fresh_near)| {
                let (_, s, e) = cells[i];
                let fresh_grid = fresh_grid.as_ref();
                (s..e).filter(move |&m| {
                    let m = m as usize;
                    alive[m]
                        && (!settled[m]
                            || (fresh_near && fresh_grid.is_some_and(|g| g.any_bud_within(positions[m], reach))))
                })
            })
            .collect();
        let occ2 = self.occupancy_m * self.occupancy_m;
        let per2 = self.perception_m * self.perception_m;
        let cos_t = self.cos_half_angle;
        let claims: Vec<u32> = candidates
            .par_iter()
            .with_min_len(512)
            .map(|&mi| grid.closest_in_cone(positions[mi as usize], occ2, per2, cos_t))
            .collect();
        let mut killed = 0;
        for (&mi, &b) in candidates.iter().zip(&claims) {
            self.settled[mi as usize] = b == UNCLAIMED;
            if b == KILLED {
                self.alive[mi as usize] = false;
                killed += 1;
            } else if b != UNCLAIMED {
                let off = self.positions[mi as usize] - pos[b as usize];
                // d2 > occupancy² ≥ 0 here, so the offset is non-zero.
                v[b as usize] += off.normalize_or_zero();
                q[b as usize] = 1.0;
            }
        }
        for (vi, &d) in v.iter_mut().zip(dir) {
            *vi = vi.try_normalize().unwrap_or(d);
        }
        self.live -= killed;
        if self.live < self.positions.len() - self.live {
            self.rebuild();
        }
    }
}

#[inline]
fn cell_of(p: Vec3, inv_cell: f32) -> IVec3 {
    (p * inv_cell).floor().as_ivec3()
}

/// Sort key for a cell: x, then y, then z.
#[inline]
fn key(c: IVec3) -> (i32, i32, i32) {
    (c.x, c.y, c.z)
}

/// Buds counting-sorted into a dense grid over their bounds; each cell lists its buds in
/// ascending index order.
struct BudGrid {
    lo: Vec3,
    cell_m: f32,
    inv_cell: f32,
    dims: IVec3,
    /// Prefix sums: buds of cell c are `order[starts[c]..starts[c + 1]]`.
    starts: Vec<u32>,
    order: Vec<u32>,
    /// Bud positions and directions in `order` (cell order), for cache-friendly scans.
    slot_pos: Vec<Vec3>,
    slot_dir: Vec<Vec3>,
    /// Cell offsets within reach, with a lower bound of the squared distance from any point of
    /// the home cell to that cell, nearest first.
    offsets: Vec<(IVec3, f32)>,
}

impl BudGrid {
    /// Most cells per bud the grid may use before its cells are made coarser.
    const CELLS_PER_BUD: usize = 8;

    fn new(pos: &[Vec3], dir: &[Vec3], cell_m: f32, reach_m: f32) -> Option<Self> {
        if pos.is_empty() {
            return None;
        }
        let (lo, hi) = pos.iter().fold(
            (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
            |(a, b), &p| (a.min(p), b.max(p)),
        );
        let mut cell_m = cell_m.max(1e-6);
        let budget = (pos.len() * Self::CELLS_PER_BUD).max(1 << 16);
        let dims = loop {
            // Cell counts in f64: a huge spread over a tiny cell must not overflow an integer.
            let d = ((hi - lo) / cell_m).floor().as_dvec3() + glam::DVec3::ONE;
            if d.x * d.y * d.z <= budget as f64 {
                break d.as_ivec3();
            }
            cell_m *= 2.0;
        };
        let inv_cell = 1.0 / cell_m;
        let cells = (dims.x * dims.y * dims.z) as usize;
        let index = |p: Vec3| {
            let c = ((p - lo) * inv_cell)
                .floor()
                .as_ivec3()
                .clamp(IVec3::ZERO, dims - IVec3::ONE);
            ((c.z * dims.y + c.y) * dims.x + c.x) as usize
        };
        let mut starts = vec![0u32; cells + 1];
        let idx: Vec<u32> = pos.iter().map(|&p| index(p) as u32).collect();
        for &c in &idx {
            starts[c as usize + 1] += 1;
        }
        for c in 0..cells {
            starts[c + 1] += starts[c];
        }
        let mut fill = starts.clone();
        let mut order = vec![0u32; pos.len()];
        for (b, &c) in idx.iter().enumerate() {
            order[fill[c as usize] as usize] = b as u32;
            fill[c as usize] += 1;
        }
        let k = (reach_m / cell_m).ceil() as i32;
        let mut offsets = Vec::with_capacity(((2 * k + 1) as usize).pow(3));
        for z in -k..=k {
            for y in -k..=k {
                for x in -k..=k {
                    let o = IVec3::new(x, y, z);
                    let gap = ((o.abs() - IVec3::ONE).max(IVec3::ZERO)).as_vec3() * cell_m;
                    offsets.push((o, gap.length_squared()));
                }
            }
        }
        offsets.sort_by(|a, b| a.1.total_cmp(&b.1).then(key(a.0).cmp(&key(b.0))));
        let slot_pos = order.iter().map(|&b| pos[b as usize]).collect();
        let slot_dir = order.iter().map(|&b| dir[b as usize]).collect();
        Some(Self {
            lo,
            cell_m,
            inv_cell,
            dims,
            starts,
            order,
            slot_pos,
            slot_dir,
            offsets,
        })
    }

    /// Cell range covering the box `lo..hi`, clipped to the grid; `None` if outside it.
    #[inline]
    fn cell_range(&self, lo: Vec3, hi: Vec3) -> Option<(IVec3, IVec3)> {
        let a = ((lo - self.lo) * self.inv_cell).floor().as_ivec3().max(IVec3::ZERO);
        let b = ((hi - self.lo) * self.inv_cell)
            .floor()
            .as_ivec3()
            .min(self.dims - IVec3::ONE);
        a.cmple(b).all().then_some((a, b))
    }

    fn any_bud_near_box(&self, lo: Vec3, hi: Vec3) -> bool {
        let Some((a, b)) = self.cell_range(lo, hi) else {
            return false;
        };
        for z in a.z..=b.z {
            for y in a.y..=b.y {
                let row = ((z * self.dims.y + y) * self.dims.x) as usize;
                if self.starts[row + a.x as usize] != self.starts[row + b.x as usize + 1] {
                    return true;
                }
            }
        }
        false
    }

    /// True if some bud lies within `r` of `p`.
    fn any_bud_within(&self, p: Vec3, r: f32) -> bool {
        let Some((a, b)) = self.cell_range(p - r, p + r) else {
            return false;
        };
        let r2 = r * r;
        for z in a.z..=b.z {
            for y in a.y..=b.y {
                for x in a.x..=b.x {
                    let ci = ((z * self.dims.y + y) * self.dims.x + x) as usize;
                    let (s, e) = (self.starts[ci] as usize, self.starts[ci + 1] as usize);
                    if s != e && self.slot_pos[s..e].iter().any(|b| b.distance_squared(p) <= r2) {
                        return true;
                    }
                }
            }
        }
        false
    }

    /// The marker's fate: [`KILLED`] if a bud is within the occupancy radius, else the closest
    /// bud within the perception radius whose cone contains it (ties: lower index), else
    /// [`UNCLAIMED`]. Cells are visited nearest first and the search stops once no unvisited
    /// cell can hold a closer bud.
    #[inline]
    fn closest_in_cone(&self, m: Vec3, occ2: f32, per2: f32, cos_t: f32) -> u32 {
        let home = ((m - self.lo) * self.inv_cell).floor().as_ivec3();
        let mut best = UNCLAIMED;
        let mut best_d2 = per2;
        // Cells are pruned against the farther of the two radii, so no killing bud is skipped
        // (validation keeps occupancy below perception; the API does not).
        let mut reach2 = per2.max(occ2);
        for &(off, lower_bound2) in &self.offsets {
            if lower_bound2 > reach2 {
                break;
            }
            let c = home + off;
            if c.cmplt(IVec3::ZERO).any() || c.cmpge(self.dims).any() {
                continue;
            }
            let cell_lo = self.lo + c.as_vec3() * self.cell_m;
            if m.clamp(cell_lo, cell_lo + self.cell_m).distance_squared(m) > reach2 {
                continue;
            }
            let ci = ((c.z * self.dims.y + c.y) * self.dims.x + c.x) as usize;
            for slot in self.starts[ci] as usize..self.starts[ci + 1] as usize {
                let off = m - self.slot_pos[slot];
                let d2 = off.length_squared();
                if d2 <= occ2 {
                    return KILLED;
                }
                let b = self.order[slot];
                if d2 <= best_d2 && (d2 < best_d2 || b < best) && off.dot(self.slot_dir[slot]) >= cos_t * d2.sqrt() {
                    best = b;
                    best_d2 = d2;
                    reach2 = best_d2.max(occ2);
                }
            }
        }
        best
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn markers_exactly_on_buds_and_many_buds_on_one_line() {
        // 100 buds sharing x and z (a straight trunk: the case that breaks kd-trees), markers on
        // every bud and between them, occupancy radius 0.
        let pos: Vec<Vec3> = (0..100).map(|i| Vec3::new(1.0, i as f32 * 0.1, 1.0)).collect();
        let dir = vec![Vec3::Y; 100];
        let mut markers: Vec<Vec3> = pos.clone();
        markers.extend(pos.iter().map(|p| *p + Vec3::new(0.0, 0.05, 0.0)));
        let mut set = MarkerSet::new(markers, 0.0, 0.3, 0.8);
        let mut q = vec![0.0; 100];
        let mut v = vec![Vec3::ZERO; 100];
        set.evaluate(&pos, &dir, &[true; 100], &mut q, &mut v);
        assert_eq!(set.len(), 100, "markers on buds are deleted, the others stay");
        assert!(v.iter().all(|d| d.is_finite() && (d.length() - 1.0).abs() < 1e-5));
        // Each in-between marker goes to the bud just below it (closest, inside its cone).
        assert_eq!(q.iter().filter(|&&x| x == 1.0).count(), 100);
    }

    #[test]
    fn closest_bud_wins_ties_by_index() {
        let mut m = MarkerSet::new(vec![Vec3::new(0.0, 1.0, 0.0), Vec3::new(3.0, 1.0, 0.0)], 0.1, 5.0, 1.5);
        let pos = [
            Vec3::new(-1.0, 1.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::new(3.0, 0.0, 0.0),
        ];
        let dir = [Vec3::X, -Vec3::X, Vec3::Y];
        let mut q = [0.0; 3];
        let mut v = [Vec3::ZERO; 3];
        m.evaluate(&pos, &dir, &[true; 3], &mut q, &mut v);
        // Marker 0 is equidistant from buds 0 and 1: bud 0 wins by index.
        assert_eq!(q, [1.0, 0.0, 1.0]);
        assert!((v[0] - Vec3::X).length() < 1e-6);
        assert_eq!(v[1], -Vec3::X, "no markers: default direction");
        assert!((v[2] - Vec3::Y).length() < 1e-6);
        assert_eq!(m.len(), 2);
    }

    #[test]
    fn sampling_stays_inside_the_volume_at_the_requested_density() {
        use crate::model::environment::volume::{BrushStamp, StrokeMode};
        let mut volume = GrowthVolume::sphere(Vec3::Y, 1.0);
        volume.add_stamp(BrushStamp {
            centre_m: Vec3::Y,
            radius_m: 0.5,
            mode: StrokeMode::Erase,
        });
        let pts = MarkerSet::sample_positions(&volume, 5000.0, 1_000_000, Seed(3)).unwrap();
        assert!(pts.iter().all(|&p| volume.contains(p)));
        // Ball minus inner ball: 4/3·π·(1 − 0.125) m³ ≈ 3.665 m³ → ≈ 18,326 markers.
        let expected = 5000.0 * 4.0 / 3.0 * std::f64::consts::PI * 0.875;
        assert!(
            (pts.len() as f64 - expected).abs() < 0.03 * expected,
            "{} vs {expected}",
            pts.len()
        );
        assert_eq!(
            pts,
            MarkerSet::sample_positions(&volume, 5000.0, 1_000_000, Seed(3)).unwrap()
        );
    }

    #[test]
    fn equidistant_buds_in_different_cells_go_to_the_lower_index() {
        // Bud 1 sits in the cell visited first (offset −1), bud 0 in a later one (offset +1):
        // "first found wins" would pick bud 1.
        let pos = [Vec3::new(1.0, 0.0, 0.0), Vec3::new(0.0, 0.0, 0.0)];
        let dir = [-Vec3::X, Vec3::X];
        let mut m = MarkerSet::new(vec![Vec3::new(0.5, 0.0, 0.0)], 0.01, 1.0, 0.5);
        let mut q = [0.0; 2];
        let mut v = [Vec3::ZERO; 2];
        m.evaluate(&pos, &dir, &[true; 2], &mut q, &mut v);
        assert_eq!(q, [1.0, 0.0]);
    }

    #[test]
    fn occupancy_beyond_perception_still_kills() {
        let mut m = MarkerSet::new(vec![Vec3::new(7.0, 0.0, 0.0)], 8.0, 1.0, 1.0);
        let mut q = [0.0];
        let mut v = [Vec3::ZERO];
        m.evaluate(&[Vec3::ZERO], &[Vec3::X], &[true], &mut q, &mut v);
        assert!(m.is_empty());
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
        m.evaluate(&[Vec3::ZERO], &[Vec3::Y], &[true], &mut q, &mut v);
        assert_eq!(m.len(), 2, "the marker exactly on the bud is deleted");
        assert_eq!(q, [1.0]);
        assert!(
            (v[0] - Vec3::Y).length() < 1e-6,
            "the marker behind the bud is outside its cone"
        );
    }

    #[test]
    fn marker_on_bud_with_zero_occupancy_is_deleted_without_nan() {
        let mut m = MarkerSet::new(vec![Vec3::ONE], 0.0, 2.0, 1.0);
        let mut q = [0.0];
        let mut v = [Vec3::ZERO];
        m.evaluate(&[Vec3::ONE], &[Vec3::Y], &[true], &mut q, &mut v);
        assert!(m.is_empty());
        assert!(v[0].is_finite());
    }
}
