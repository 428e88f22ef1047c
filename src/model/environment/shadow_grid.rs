//! Shadow propagation (Pałubicki et al. 2009, §4.2) in a voxel grid that grows with the tree,
//! with its constants in metres so that a finer grid converges to the same shade.
//!
//! Each node shades the square pyramid of voxels `(I±p, J−q, K±p)`, `|p| ≤ q`, below it, down to
//! `shade_depth_m`: every node in the 45° cone above a bud, to that depth, darkens it by
//! `a·2^(−d/h)` at depth `d` (`h` = `shade_half_depth_m`). The paper's per-voxel `b^(−q)` and
//! `q_max` are this with `d = q·voxel`; written in metres, halving the voxel doubles the layers
//! and keeps the shade a bud receives (docs/algorithms.md §1.2). The pyramid is the cone's
//! discretisation by the trapezoid rule: a layer's rim voxels lie half inside the cone (weight ½,
//! corners ¼), the deepest layer is half a slab (½), and the node's own layer is the cone's apex
//! (0: a node does not shade itself, so exposure needs no self-cancel).
//!
//! Shadow is stored as 32-bit fixed-point integers (2⁻¹⁶ units) added and removed exactly, so
//! removing a shed branch restores the grid bit for bit (no float drift). A voxel's shadow is not
//! bounded (every node above it adds shade, whether or not its buds grow), so an add that would
//! pass 65536 shadow units fails with a clear error instead of wrapping. The shipped presets peak
//! well below that. 32 bits rather than 64 halve the memory traffic, which is what a pyramid costs.
//! Voxel indices are `floor(p / voxel_size)` on a lattice fixed in plant space, so growing the
//! grid never changes a value: a tree grown in a small grid that expands equals one grown in a
//! big grid.
//!
//! Growth queues the nodes an iteration adds and sheds and [`ShadowGrid::flush`]es them once, at
//! the end of the iteration (nothing reads the grid in between): a mature oak casts and removes
//! about seven pyramids per internode it keeps, each touching ~450 voxels spread over ~70 cache
//! lines of a grid far larger than the caches, so the flush is bound by memory and is split over
//! the cores by z-plane (the data is laid out z, y, x, so a plane is one contiguous slice).
//! Memory is allocated zeroed and rows that were never shaded are not copied when the grid grows,
//! so the pages the tree never shades stay untouched and cost no resident memory.

use glam::{IVec3, Vec3};
use rayon::prelude::*;

use super::EnvironmentError;
use crate::model::options::options;

options! {
    /// Shadow propagation (voxel grid) settings.
    pub struct ShadowOptions {
        /// Voxel edge (m); about one internode.
        #[range(1e-4, 100.0)]
        voxel_size_m: f32 = 0.1,
        /// Shade `a` one node casts just below itself (in units of full light).
        #[range(1e-4, 100.0)]
        shadow_a: f32 = 0.75,
        /// How deep (m) below a node its shade reaches: the pyramid's height.
        #[range(1e-3, 100.0)]
        shade_depth_m: f32 = 0.6,
        /// Depth (m) over which a node's shade halves: `a·2^(−d/h)` at depth `d`.
        #[range(1e-3, 100.0)]
        shade_half_depth_m: f32 = 0.1,
        /// Full light `C`: exposure is `max(C − s, 0)`.
        #[range(0.0, 100.0)]
        full_light: f32 = 1.0,
        /// Radius of the neighbourhood searched for the least-shadowed direction (m), rounded to
        /// whole voxels (at least one): in metres, so a finer grid looks as far.
        #[range(1e-3, 100.0)]
        perception_radius_m: f32 = 0.1,
        /// Half-angle of the perception cone around the bud direction (rad; 0.8 ≈ 46°).
        #[range(0.01, std::f64::consts::PI)]
        perception_half_angle_rad: f32 = 0.8,
        /// Largest grid allowed, in voxels (4 bytes each); past it growth fails with a clear
        /// error.
        #[range(1, 1_000_000_000)]
        max_grid_voxels: u64 = 100_000_000,
    }
    check = check_shadow;
}

/// Most pyramid layers a node may shade (`shade_depth_m / voxel_size_m`): 64 layers already touch
/// 89,440 voxels per node.
pub(crate) const MAX_SHADE_LAYERS: u32 = 64;

/// A length in whole voxels: `length_m / voxel_size_m`, rounded, at least 1 (`u32::MAX` when
/// not finite, so a check refuses it).
fn whole_voxels(length_m: f32, voxel_size_m: f32) -> u32 {
    let voxels = (length_m as f64 / voxel_size_m as f64).round();
    if voxels.is_finite() {
        voxels.clamp(1.0, u32::MAX as f64) as u32
    } else {
        u32::MAX
    }
}

/// Pyramid layers below a node: `shade_depth_m` in whole voxels.
fn shade_layers(o: &ShadowOptions) -> u32 {
    whole_voxels(o.shade_depth_m, o.voxel_size_m)
}

/// Most voxels a bud may look along each axis for its direction (`perception_radius_m /
/// voxel_size_m`): 8 is a 17³ block, 4,912 neighbours per growing bud.
pub(crate) const MAX_PERCEPTION_VOXELS: u32 = 8;

/// Voxels searched along each axis for a bud's direction: `perception_radius_m` in whole voxels.
fn perception_voxels(o: &ShadowOptions) -> u32 {
    whole_voxels(o.perception_radius_m, o.voxel_size_m)
}

/// The shade pyramid and the direction search must stay affordable: at most
/// [`MAX_SHADE_LAYERS`] layers deep and [`MAX_PERCEPTION_VOXELS`] voxels out.
fn check_shadow(o: &ShadowOptions, prefix: &str, out: &mut Vec<crate::model::options::FieldProblem>) {
    let limits = [
        (
            "perception_radius_m",
            o.perception_radius_m,
            perception_voxels(o),
            MAX_PERCEPTION_VOXELS,
            "radius",
        ),
        (
            "shade_depth_m",
            o.shade_depth_m,
            shade_layers(o),
            MAX_SHADE_LAYERS,
            "depth",
        ),
    ];
    for (field, value, voxels, max, what) in limits {
        if voxels > max {
            out.push(crate::model::options::FieldProblem {
                path: format!("{prefix}{field}"),
                value: value.to_string(),
                expected: format!(
                    "at most {max} voxels ({prefix}voxel_size_m = {} gives {voxels}): \
                     raise the voxel size or lower the {what}",
                    o.voxel_size_m
                ),
            });
        }
    }
}

/// Stored shadow: fixed point, [`SCALE`] units per shadow unit.
type Fixed = u32;

/// Fixed-point scale of stored shadow values (2¹⁶).
const SCALE: f64 = 65_536.0;

/// Which of a grid's [`Caster`]s a node casts with (and a bud reads light with).
pub(crate) type CasterId = u16;

/// How one plant (or an obstacle) casts shade and reads it, from its own [`ShadowOptions`] at
/// the grid's voxel: its pyramid, its full light and its perception. A grid of one plant has
/// one; a stand's grid has one per distinct set of options.
#[derive(Clone, Debug)]
pub(crate) struct Caster {
    /// Fixed-point shadow added at pyramid layer q: `[inside, rim, corner]` (full, ½, ¼).
    delta: Vec<[Fixed; 3]>,
    q_max: i32,
    full_light: f32,
    cos_half_angle: f32,
    /// Neighbour offsets searched for the optimal direction, with unit directions to them.
    neighbours: Vec<(IVec3, Vec3)>,
}

impl Caster {
    /// The caster of `o`'s shade and perception (in metres) on voxels of `voxel_size_m`.
    fn new(o: &ShadowOptions, voxel_size_m: f32) -> Self {
        let o = &ShadowOptions {
            voxel_size_m,
            ..o.clone()
        };
        let q_max = shade_layers(o).min(MAX_SHADE_LAYERS);
        let voxels_per_half = o.shade_half_depth_m as f64 / o.voxel_size_m as f64;
        let delta = (0..=q_max)
            .map(|q| {
                // The apex carries nothing (a node does not shade itself); the deepest layer is
                // half a slab (trapezoid rule).
                let slab = if q == 0 {
                    0.0
                } else if q == q_max {
                    0.5
                } else {
                    1.0
                };
                let s = o.shadow_a as f64 * (-(q as f64) / voxels_per_half).exp2() * slab * SCALE;
                [s, s * 0.5, s * 0.25].map(|v| v.round() as Fixed)
            })
            .collect();
        let r = perception_voxels(o).min(MAX_PERCEPTION_VOXELS) as i32;
        let mut neighbours = Vec::new();
        for y in -r..=r {
            for z in -r..=r {
                for x in -r..=r {
                    let off = IVec3::new(x, y, z);
                    if off != IVec3::ZERO {
                        neighbours.push((off, off.as_vec3().normalize()));
                    }
                }
            }
        }
        Self {
            delta,
            q_max: q_max as i32,
            full_light: o.full_light,
            cos_half_angle: o.perception_half_angle_rad.cos(),
            neighbours,
        }
    }
}

/// The shadow grid and its casters.
#[derive(Clone, Debug)]
pub(crate) struct ShadowGrid {
    voxel_size_m: f32,
    inv_voxel_size: f32,
    /// Voxel coordinate of `data[0]`.
    origin: IVec3,
    /// Extent in voxels.
    dims: IVec3,
    data: Vec<Fixed>,
    /// Every caster; nodes name theirs by index.
    casters: Vec<Caster>,
    /// The deepest pyramid of any caster.
    q_max: i32,
    max_voxels: u64,
    /// Lowest voxel layer that receives shadow (just below the ground; nothing grows lower).
    floor_y: i32,
    /// Nodes queued by [`Self::queue_node`] since the last [`Self::flush`]: voxel, caster, `±1`.
    pending: Vec<(IVec3, CasterId, i32)>,
}

impl ShadowGrid {
    /// An empty grid for one plant of options `o` (no voxels allocated until the first node):
    /// its one caster is number 0.
    pub(crate) fn new(o: &ShadowOptions) -> Self {
        let mut g = Self::shared(o.voxel_size_m, o.max_grid_voxels);
        g.add_caster(o);
        g
    }

    /// An empty grid of `voxel_size_m` voxels, at most `max_voxels`, with no casters yet.
    pub(crate) fn shared(voxel_size_m: f32, max_voxels: u64) -> Self {
        Self {
            voxel_size_m,
            inv_voxel_size: 1.0 / voxel_size_m,
            origin: IVec3::ZERO,
            dims: IVec3::ZERO,
            data: Vec::new(),
            casters: Vec::new(),
            q_max: 0,
            max_voxels,
            floor_y: -1,
            pending: Vec::new(),
        }
    }

    /// Adds a caster of `o`'s shade and perception at this grid's voxel (`o.voxel_size_m` is
    /// not used); returns its id.
    pub(crate) fn add_caster(&mut self, o: &ShadowOptions) -> CasterId {
        let c = Caster::new(o, self.voxel_size_m);
        self.q_max = self.q_max.max(c.q_max);
        self.casters.push(c);
        (self.casters.len() - 1) as CasterId
    }

    /// The voxel edge (m).
    pub(crate) fn voxel_size_m(&self) -> f32 {
        self.voxel_size_m
    }

    /// Voxel containing a plant-space point.
    #[inline]
    pub(crate) fn voxel_of(&self, p: Vec3) -> IVec3 {
        (p * self.inv_voxel_size).floor().as_ivec3()
    }

    /// Allocated voxels.
    pub(crate) fn voxel_count(&self) -> usize {
        self.data.len()
    }

    /// Bytes held by the grid.
    pub(crate) fn bytes(&self) -> usize {
        self.data.capacity() * std::mem::size_of::<Fixed>()
    }

    #[inline]
    fn index(&self, v: IVec3) -> Option<usize> {
        let l = v - self.origin;
        if l.cmplt(IVec3::ZERO).any() || l.cmpge(self.dims).any() {
            return None;
        }
        Some(((l.z as usize * self.dims.y as usize) + l.y as usize) * self.dims.x as usize + l.x as usize)
    }

    #[cfg(test)]
    /// Shadow value at a voxel (shadow units; 0 outside the allocated grid).
    pub(crate) fn shadow_at(&self, v: IVec3) -> f32 {
        (self.raw(v) as f64 / SCALE) as f32
    }

    #[inline]
    fn raw(&self, v: IVec3) -> Fixed {
        self.index(v).map_or(0, |i| self.data[i])
    }

    /// Grows the allocation to cover voxels `lo..=hi`, keeping every value.
    fn ensure(&mut self, lo: IVec3, hi: IVec3) -> Result<(), EnvironmentError> {
        let old_hi = self.origin + self.dims - IVec3::ONE;
        if !self.data.is_empty() && lo.cmpge(self.origin).all() && hi.cmple(old_hi).all() {
            return Ok(());
        }
        // Grow with slack so that a steadily growing tree reallocates O(log n) times.
        let (new_lo, new_hi) = if self.data.is_empty() {
            (lo - IVec3::splat(4), hi + IVec3::splat(4))
        } else {
            let slack = (self.dims / 4).max(IVec3::splat(4));
            let mut nl = self.origin;
            let mut nh = old_hi;
            for k in 0..3 {
                if lo[k] < nl[k] {
                    nl[k] = lo[k] - slack[k];
                }
                if hi[k] > nh[k] {
                    nh[k] = hi[k] + slack[k];
                }
            }
            (nl, nh)
        };
        let new_lo = IVec3::new(new_lo.x, new_lo.y.max(self.floor_y), new_lo.z);
        let dims = (new_hi - new_lo + IVec3::ONE).as_i64vec3();
        let voxels = dims.x as u64 * dims.y as u64 * dims.z as u64;
        if voxels > self.max_voxels {
            return Err(EnvironmentError::GridTooLarge {
                voxels,
                max: self.max_voxels,
                voxel_size_m: self.voxel_size_m,
            });
        }
        let dims = dims.as_ivec3();
        let mut data = vec![0 as Fixed; voxels as usize];
        if !self.data.is_empty() {
            let off = self.origin - new_lo;
            let dx = self.dims.x as usize;
            for z in 0..self.dims.z {
                for y in 0..self.dims.y {
                    let src = ((z * self.dims.y + y) * self.dims.x) as usize;
                    let row = &self.data[src..src + dx];
                    // Rows never shaded stay untouched pages of the zeroed allocation: copying
                    // zeros would make them resident.
                    if row.iter().all(|&v| v == 0) {
                        continue;
                    }
                    let dst = (((z + off.z) * dims.y + y + off.y) * dims.x + off.x) as usize;
                    data[dst..dst + dx].copy_from_slice(row);
                }
            }
        }
        self.origin = new_lo;
        self.dims = dims;
        self.data = data;
        Ok(())
    }

    /// Allocates voxels covering the plant-space box `lo_m..hi_m` (values are unaffected).
    pub(crate) fn reserve(&mut self, lo_m: Vec3, hi_m: Vec3) -> Result<(), EnvironmentError> {
        self.ensure(self.voxel_of(lo_m), self.voxel_of(hi_m))
    }

    /// Adds the shadow pyramid of a node at `p` (plant space) now.
    #[cfg(test)]
    pub(crate) fn add_node(&mut self, p: Vec3) -> Result<(), EnvironmentError> {
        self.queue_node(p, 0, true);
        self.flush()
    }

    /// Removes the shadow pyramid of a node at `p` now, exactly (the inverse of [`Self::add_node`]).
    #[cfg(test)]
    pub(crate) fn remove_node(&mut self, p: Vec3) {
        self.queue_node(p, 0, false);
        self.flush().expect("removing cannot grow the grid or overflow");
    }

    /// Queues the pyramid of `caster` at a node at `p` to be added (or removed) by the next
    /// [`Self::flush`]. Reads see the grid as of the last flush.
    pub(crate) fn queue_node(&mut self, p: Vec3, caster: CasterId, add: bool) {
        let c = self.voxel_of(p);
        if c.y >= self.floor_y {
            self.pending.push((c, caster, if add { 1 } else { -1 }));
        }
    }

    /// True when nodes are queued that the grid does not show yet.
    #[cfg(test)]
    pub(crate) fn has_pending(&self) -> bool {
        !self.pending.is_empty()
    }

    /// Applies every queued node: counts are netted per voxel (nodes sharing a voxel cost one
    /// pyramid; about 6 % of a mature oak's), removes go before adds, and each z-plane
    /// of the grid is written by one thread. Integer adds commute, so the grid is the same bits
    /// for any thread count and any order. An add that takes a voxel past the largest stored
    /// shadow fails; since removes go first, a voxel is checked on this iteration's net shade.
    pub(crate) fn flush(&mut self) -> Result<(), EnvironmentError> {
        if self.pending.is_empty() {
            return Ok(());
        }
        let mut pending = std::mem::take(&mut self.pending);
        pending.sort_unstable_by_key(|&(c, caster, _)| (c.z, c.y, c.x, caster));
        let mut merged: Vec<(IVec3, CasterId, i32)> = Vec::with_capacity(pending.len());
        for &(c, caster, k) in &pending {
            match merged.last_mut() {
                Some((last, by, count)) if *last == c && *by == caster => *count += k,
                _ => merged.push((c, caster, k)),
            }
        }
        merged.retain(|&(_, _, k)| k != 0);
        pending.clear();
        self.pending = pending;
        // Only adds can reach outside the grid: a removed node was added earlier.
        let mut added = merged.iter().filter(|&&(_, _, k)| k > 0).map(|&(c, _, _)| c);
        if let Some(first) = added.next() {
            let (lo, hi) = added.fold((first, first), |(lo, hi), c| (lo.min(c), hi.max(c)));
            let q = IVec3::new(self.q_max, 0, self.q_max);
            let lo = IVec3::new(
                lo.x - self.q_max,
                (lo.y - self.q_max).max(self.floor_y),
                lo.z - self.q_max,
            );
            self.ensure(lo, hi + q)?;
        }
        if merged.is_empty() {
            return Ok(());
        }
        let plane = (self.dims.x * self.dims.y) as usize;
        let layers = Layers {
            casters: &self.casters,
            q_max: self.q_max,
            floor_y: self.floor_y,
            origin: self.origin,
            dx: self.dims.x as usize,
        };
        let merged = &merged;
        let overflow = self
            .data
            .par_chunks_mut(plane)
            .enumerate()
            .map(|(lz, plane)| {
                let z = self.origin.z + lz as i32;
                let from = merged.partition_point(|&(c, _, _)| c.z < z - layers.q_max);
                let to = merged.partition_point(|&(c, _, _)| c.z <= z + layers.q_max);
                let near = &merged[from..to];
                for &(c, caster, k) in near.iter().filter(|&&(_, _, k)| k < 0) {
                    layers.remove(plane, z, c, caster, k.unsigned_abs());
                }
                near.iter()
                    .filter(|&&(_, _, k)| k > 0)
                    .fold(false, |o, &(c, caster, k)| {
                        layers.add(plane, z, c, caster, k as u32) | o
                    })
            })
            .reduce(|| false, |a, b| a | b);
        if overflow {
            Err(EnvironmentError::ShadowOverflow {
                max: Fixed::MAX as f64 / SCALE,
            })
        } else {
            Ok(())
        }
    }

    /// Exposure `Q = max(C − s, 0)` of a bud at `p` with `caster`'s full light `C` (its own
    /// node's pyramid starts below it, so `s` is the shade of every other node).
    #[inline]
    pub(crate) fn exposure(&self, p: Vec3, caster: CasterId) -> f32 {
        let shade = self.raw(self.voxel_of(p));
        (self.casters[caster as usize].full_light - (shade as f64 / SCALE) as f32).max(0.0)
    }

    /// Optimal growth direction for a bud at `p` facing `dir`, as `caster` perceives.
    ///
    /// The shadow-weighted mean of the neighbour directions inside the perception cone that are
    /// less shadowed than the bud's own voxel: a negative
    /// shadow gradient restricted to the cone. `dir` is returned when no neighbour is better
    /// (open space).
    pub(crate) fn optimal_direction(&self, p: Vec3, dir: Vec3, caster: CasterId) -> Vec3 {
        let c = self.voxel_of(p);
        let reference = self.raw(c) as i64;
        let mut v = Vec3::ZERO;
        let caster = &self.casters[caster as usize];
        for &(off, d) in &caster.neighbours {
            if d.dot(dir) >= caster.cos_half_angle {
                let w = reference - self.raw(c + off) as i64;
                if w > 0 {
                    v += d * w as f32;
                }
            }
        }
        v.try_normalize().unwrap_or(dir)
    }
}

/// What writing one z-plane of pyramids needs (borrowed from the grid while its data is split).
struct Layers<'a> {
    casters: &'a [Caster],
    /// The deepest pyramid of any caster.
    q_max: i32,
    floor_y: i32,
    origin: IVec3,
    dx: usize,
}

impl Layers<'_> {
    /// The rows of plane `z` that the pyramid at voxel `c` covers: for each layer `q` that reaches
    /// the plane, the row's start in `plane`, its length and its `(end, middle)` weights. Edge
    /// rows (`|z − c.z| = q`) are rim voxels with corners at their ends; inner rows have a rim
    /// voxel at each end. The apex (q = 0) carries nothing.
    fn rows(&self, z: i32, c: IVec3, caster: CasterId) -> impl Iterator<Item = (usize, usize, Fixed, Fixed)> + '_ {
        let dz = (z - c.z).abs();
        let caster = &self.casters[caster as usize];
        (dz.max(1)..=caster.q_max)
            .take_while(move |&q| c.y - q >= self.floor_y)
            .map(move |q| {
                let [inside, rim, corner] = caster.delta[q as usize];
                let ly = (c.y - q - self.origin.y) as usize;
                let x0 = (c.x - q - self.origin.x) as usize;
                let (end, middle) = if dz == q { (corner, rim) } else { (rim, inside) };
                (ly * self.dx + x0, (2 * q + 1) as usize, end, middle)
            })
    }

    /// Subtracts `count` pyramids at `c` from plane `z` (exact: only what adds put there).
    fn remove(&self, plane: &mut [Fixed], z: i32, c: IVec3, caster: CasterId, count: u32) {
        for (start, n, end, middle) in self.rows(z, c, caster) {
            let row = &mut plane[start..start + n];
            let (end, middle) = (end.wrapping_mul(count), middle.wrapping_mul(count));
            row[0] = row[0].wrapping_sub(end);
            row[n - 1] = row[n - 1].wrapping_sub(end);
            row[1..n - 1].iter_mut().for_each(|s| *s = s.wrapping_sub(middle));
        }
    }

    /// Adds `count` pyramids at `c` to plane `z`; true if a voxel overflowed.
    fn add(&self, plane: &mut [Fixed], z: i32, c: IVec3, caster: CasterId, count: u32) -> bool {
        let mut overflow = false;
        for (start, n, end, middle) in self.rows(z, c, caster) {
            let (Ok(end), Ok(middle)) = (
                Fixed::try_from(end as u64 * count as u64),
                Fixed::try_from(middle as u64 * count as u64),
            ) else {
                return true;
            };
            let row = &mut plane[start..start + n];
            for i in [0, n - 1] {
                let (v, o) = row[i].overflowing_add(end);
                row[i] = v;
                overflow |= o;
            }
            for s in row[1..n - 1].iter_mut() {
                let (v, o) = s.overflowing_add(middle);
                *s = v;
                overflow |= o;
            }
        }
        overflow
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The paper's per-voxel pyramid, written in metres: 1 m voxels, `b = 2` per layer, 6 layers.
    fn opts() -> ShadowOptions {
        ShadowOptions {
            voxel_size_m: 1.0,
            shadow_a: 0.5,
            shade_depth_m: 6.0,
            shade_half_depth_m: 1.0,
            ..Default::default()
        }
    }

    #[test]
    fn pyramid_shape_weights_and_count() {
        let mut g = ShadowGrid::new(&opts());
        g.add_node(Vec3::new(0.5, 10.5, 0.5)).unwrap();
        // Layers 1..=6 below the node: Σ (2q+1)² = 454 voxels; the apex (own voxel) gets nothing.
        let touched = g.data.iter().filter(|&&s| s > 0).count();
        assert_eq!(touched, 454);
        let at = |x, y, z| g.shadow_at(IVec3::new(x, y, z));
        assert_eq!(at(0, 10, 0), 0.0, "a node does not shade itself");
        assert!((at(0, 9, 0) - 0.25).abs() < 1e-4, "layer 1 inside: a/2");
        assert!((at(1, 9, 0) - 0.125).abs() < 1e-4, "layer 1 rim: half");
        assert!((at(1, 9, -1) - 0.0625).abs() < 1e-4, "layer 1 corner: a quarter");
        assert!((at(2, 7, 1) - 0.5 / 8.0).abs() < 1e-4, "layer 3 inside");
        assert!((at(3, 7, -3) - 0.5 / 8.0 / 4.0).abs() < 1e-4, "layer 3 corner");
        assert!(
            (at(0, 4, 0) - 0.5 / 64.0 / 2.0).abs() < 1e-4,
            "the deepest layer is half a slab"
        );
        assert_eq!(at(4, 7, 0), 0.0);
        assert_eq!(at(0, 11, 0), 0.0);
        assert_eq!(at(0, 3, 0), 0.0, "nothing below shade_depth_m");
    }

    #[test]
    fn removal_is_exact_after_many_operations() {
        let mut g = ShadowGrid::new(&opts());
        let pts: Vec<Vec3> = (0..500)
            .map(|i| Vec3::new((i % 7) as f32 * 0.9, 5.0 + (i % 13) as f32 * 0.7, (i % 5) as f32 * 1.3))
            .collect();
        g.add_node(Vec3::new(0.0, 3.0, 0.0)).unwrap();
        let (origin, dims) = (g.origin, g.dims);
        let voxels: Vec<IVec3> = (0..dims.y)
            .flat_map(|y| (0..dims.z).flat_map(move |z| (0..dims.x).map(move |x| origin + IVec3::new(x, y, z))))
            .collect();
        let before: Vec<Fixed> = voxels.iter().map(|&v| g.raw(v)).collect();
        for p in &pts {
            g.add_node(*p).unwrap();
        }
        assert!(g.data.len() > before.len(), "the grid grew");
        for p in pts.iter().rev() {
            g.remove_node(*p);
        }
        let after: Vec<Fixed> = voxels.iter().map(|&v| g.raw(v)).collect();
        assert_eq!(before, after, "bit-exact restore");
        let total_before: u64 = before.iter().map(|&s| s as u64).sum();
        let total_now: u64 = g.data.iter().map(|&s| s as u64).sum();
        assert_eq!(total_before, total_now, "nothing left behind outside the old region");
    }

    #[test]
    fn a_batched_flush_equals_one_node_at_a_time_on_any_thread_count() {
        // Nodes sharing voxels (netted), and removes of earlier adds in the same batch as adds.
        let pts: Vec<Vec3> = (0..400)
            .map(|i| Vec3::new((i % 9) as f32 * 0.7, 4.0 + (i % 11) as f32 * 0.6, (i % 7) as f32 * 0.8))
            .collect();
        let mut one_by_one = ShadowGrid::new(&opts());
        for p in &pts {
            one_by_one.add_node(*p).unwrap();
        }
        for p in pts.iter().step_by(3) {
            one_by_one.remove_node(*p);
        }
        let batched = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            pool.install(|| {
                let mut g = ShadowGrid::new(&opts());
                for p in &pts[..200] {
                    g.queue_node(*p, 0, true);
                }
                g.flush().unwrap();
                // One batch holding removes of the first batch's nodes and the rest's adds.
                for p in &pts[200..] {
                    g.queue_node(*p, 0, true);
                }
                for p in pts.iter().step_by(3) {
                    g.queue_node(*p, 0, false);
                }
                assert!(g.has_pending());
                g.flush().unwrap();
                assert!(!g.has_pending());
                g
            })
        };
        for threads in [1, 2, 3] {
            let g = batched(threads);
            let voxels = |g: &ShadowGrid| {
                let (o, d) = (one_by_one.origin, one_by_one.dims);
                (0..d.z)
                    .flat_map(|z| (0..d.y).flat_map(move |y| (0..d.x).map(move |x| o + IVec3::new(x, y, z))))
                    .map(|v| g.raw(v))
                    .collect::<Vec<_>>()
            };
            assert_eq!(voxels(&g), voxels(&one_by_one), "{threads} threads");
            let total = |g: &ShadowGrid| g.data.iter().map(|&v| v as u64).sum::<u64>();
            assert_eq!(total(&g), total(&one_by_one), "nothing outside the compared region");
        }
    }

    #[test]
    fn an_overflowing_flush_is_an_error() {
        let mut g = ShadowGrid::new(&ShadowOptions {
            shadow_a: 100.0,
            ..opts()
        });
        // 50 units a node just below it; 2000 nodes in one voxel pass the 65536 units stored.
        for _ in 0..2000 {
            g.queue_node(Vec3::new(0.5, 5.5, 0.5), 0, true);
        }
        let err = g.flush().unwrap_err();
        assert!(err.to_string().contains("shadow_a"), "{err}");
    }

    #[test]
    fn own_node_casts_no_shade_and_direction_avoids_shade() {
        let mut g = ShadowGrid::new(&opts());
        let bud = Vec3::new(0.5, 2.5, 0.5);
        g.add_node(bud).unwrap();
        let (q, v) = (g.exposure(bud, 0), g.optimal_direction(bud, Vec3::Y, 0));
        assert!((q - 1.0).abs() < 1e-6, "its own node leaves a bud in full light: Q = C");
        assert!((v - Vec3::Y).length() < 1e-6, "open space keeps the default direction");
        // Shade from a node above and to the +x side pushes the bud toward −x.
        g.add_node(Vec3::new(1.5, 4.5, 0.5)).unwrap();
        let (q2, v2) = (g.exposure(bud, 0), g.optimal_direction(bud, Vec3::Y, 0));
        assert!(q2 < q);
        assert!(v2.x < 0.0, "{v2}");
    }

    /// The shade of a node cloud, as the continuous model has it: every node in the square
    /// cone above the point, to `shade_depth_m`, adds `a·2^(−d/h)`.
    fn continuum_shade(nodes: &[Vec3], at: Vec3, o: &ShadowOptions) -> f64 {
        nodes
            .iter()
            .map(|n| {
                let d = (n.y - at.y) as f64;
                let lateral = ((n.x - at.x).abs()).max((n.z - at.z).abs()) as f64;
                if d > 0.0 && d <= o.shade_depth_m as f64 && lateral <= d {
                    o.shadow_a as f64 * (-d / o.shade_half_depth_m as f64).exp2()
                } else {
                    0.0
                }
            })
            .sum()
    }

    #[test]
    fn shade_in_metres_converges_as_the_voxel_shrinks() {
        // A jittered cloud of nodes (a crown's worth in a 2 m cube) and buds below its top.
        let mut state = 0x9E37_79B9_7F4A_7C15_u64;
        let mut unit = move || {
            state = crate::model::seed::mix64(state.wrapping_add(0x9E37_79B9_7F4A_7C15));
            (state >> 40) as f32 / (1u64 << 24) as f32
        };
        let nodes: Vec<Vec3> = (0..4000)
            .map(|_| Vec3::new(unit() * 2.0, 1.0 + unit() * 2.0, unit() * 2.0))
            .collect();
        let buds: Vec<Vec3> = (0..400)
            .map(|_| Vec3::new(0.5 + unit(), 1.0 + unit(), 0.5 + unit()))
            .collect();
        let mean_shade = |voxel_size_m: f32| {
            let o = ShadowOptions {
                voxel_size_m,
                ..Default::default()
            };
            let mut g = ShadowGrid::new(&o);
            for n in &nodes {
                g.add_node(*n).unwrap();
            }
            let grid: f64 = buds.iter().map(|&b| g.raw(g.voxel_of(b)) as f64 / SCALE).sum();
            let exact: f64 = buds.iter().map(|&b| continuum_shade(&nodes, b, &o)).sum();
            (grid / buds.len() as f64, exact / buds.len() as f64)
        };
        let (coarse, exact) = mean_shade(0.1);
        let (fine, _) = mean_shade(0.05);
        let (finest, _) = mean_shade(0.025);
        let change = |a: f64, b: f64| (a - b).abs() / b;
        assert!(change(coarse, fine) < 0.1, "0.1 m {coarse} vs 0.05 m {fine}");
        assert!(change(finest, exact) < 0.05, "0.025 m {finest} vs continuum {exact}");
        assert!(change(fine, exact) < change(coarse, exact) + 0.01, "finer is closer");
        // The paper's per-voxel constants (b and q_max fixed in voxels) do not converge: the same
        // pyramid at half the voxel reaches half as deep and falls off twice as fast per metre.
        let per_voxel = |voxel_size_m: f32| ShadowOptions {
            voxel_size_m,
            shade_depth_m: 6.0 * voxel_size_m,
            shade_half_depth_m: voxel_size_m,
            ..Default::default()
        };
        let per_voxel_mean = |o: ShadowOptions| {
            let mut g = ShadowGrid::new(&o);
            nodes.iter().for_each(|n| g.add_node(*n).unwrap());
            buds.iter().map(|&b| g.raw(g.voxel_of(b)) as f64 / SCALE).sum::<f64>() / buds.len() as f64
        };
        let (old_coarse, old_fine) = (per_voxel_mean(per_voxel(0.1)), per_voxel_mean(per_voxel(0.05)));
        assert!(old_coarse > 2.0 * old_fine, "per-voxel: {old_coarse} vs {old_fine}");
    }

    #[test]
    fn grid_growth_keeps_values() {
        let mut g = ShadowGrid::new(&opts());
        g.add_node(Vec3::new(0.5, 2.5, 0.5)).unwrap();
        let s = g.shadow_at(IVec3::new(0, 1, 0));
        g.add_node(Vec3::new(40.5, 60.5, -30.5)).unwrap();
        assert_eq!(g.shadow_at(IVec3::new(0, 1, 0)), s);
    }

    #[test]
    fn grid_limit_is_an_error() {
        let mut g = ShadowGrid::new(&ShadowOptions {
            voxel_size_m: 1e-4,
            shade_depth_m: 1e-3,
            max_grid_voxels: 1000,
            ..Default::default()
        });
        let err = g.add_node(Vec3::new(0.0, 1.0, 0.0)).unwrap_err();
        assert!(err.to_string().contains("voxel_size_m"), "{err}");
    }

    #[test]
    fn a_finer_grid_looks_as_far_in_metres() {
        let neighbours = |voxel_size_m| {
            ShadowGrid::new(&ShadowOptions {
                voxel_size_m,
                perception_radius_m: 0.1,
                ..Default::default()
            })
            .casters[0]
                .neighbours
                .len()
        };
        assert_eq!(neighbours(0.1), 26, "one voxel out");
        assert_eq!(neighbours(0.05), 124, "two voxels out: 5³ − 1");
        assert_eq!(neighbours(0.3), 26, "at least one voxel");
    }

    #[test]
    fn too_far_a_perception_is_refused_by_name() {
        let o = ShadowOptions {
            voxel_size_m: 0.01,
            perception_radius_m: 0.5,
            ..Default::default()
        };
        let mut problems = Vec::new();
        check_shadow(&o, "environment.shadow.", &mut problems);
        assert_eq!(problems.len(), 1, "{problems:?}");
        assert!(
            problems[0]
                .to_string()
                .contains("environment.shadow.perception_radius_m"),
            "{}",
            problems[0]
        );
    }

    #[test]
    fn too_deep_a_pyramid_is_refused_by_name() {
        let o = ShadowOptions {
            voxel_size_m: 0.001,
            perception_radius_m: 0.001,
            ..Default::default()
        };
        let mut problems = Vec::new();
        check_shadow(&o, "environment.shadow.", &mut problems);
        assert_eq!(problems.len(), 1);
        assert!(
            problems[0].to_string().contains("environment.shadow.shade_depth_m"),
            "{}",
            problems[0]
        );
        let mut ok = Vec::new();
        check_shadow(&ShadowOptions::default(), "", &mut ok);
        assert!(ok.is_empty());
    }
}
