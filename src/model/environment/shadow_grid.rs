//! Shadow propagation (Pałubicki et al. 2009, §4.2) in a voxel grid that grows with the tree.
//!
//! Each node adds `a·b^(−q)` to the voxels `(I±p, J−q, K±p)`, `|p| ≤ q ≤ q_max`: a pyramid below
//! it. Shadow is stored as 32-bit fixed-point integers (2⁻¹⁶ units) added and removed exactly, so
//! removing a shed branch restores the grid bit for bit (no float drift). A voxel's shadow is not
//! bounded by `C + a` (every node above it adds shade, whether or not its buds grow), so an add
//! that would pass 65536 shadow units fails with a clear error instead of wrapping. The shipped
//! presets peak below 10; only extreme pyramids (`b` near 1 with a large `q_max` and `a`) get
//! there. 32 bits rather than 64 keep the 1M-internode tree at 3.9 s instead of 5.0 s.
//! Voxel indices are `floor(p / voxel_size)` on a lattice fixed in plant space, so growing the
//! grid never changes a value: a tree grown in a small grid that expands equals one grown in a
//! big grid.

use glam::{IVec3, Vec3};

use super::EnvironmentError;
use crate::model::options::options;

options! {
    /// Shadow propagation (voxel grid) settings.
    pub struct ShadowOptions {
        /// Voxel edge (m); about one internode.
        #[range(1e-4, 100.0)]
        voxel_size_m: f32 = 0.1,
        /// Shadow `a` a node adds to its own voxel.
        #[range(1e-4, 100.0)]
        shadow_a: f32 = 0.5,
        /// Falloff `b` > 1: layer `q` below receives `a·b^(−q)`.
        #[range(1.0001, 100.0)]
        shadow_b: f32 = 2.0,
        /// Pyramid depth `q_max` (layers below the node; 6 shades 455 voxels).
        #[range(0, 32)]
        q_max: u32 = 6,
        /// Full light `C`: exposure is `max(C − s + a, 0)`.
        #[range(0.0, 100.0)]
        full_light: f32 = 1.0,
        /// Neighbourhood searched for the least-shadowed direction, in voxels.
        #[range(1, 4)]
        perception_radius_voxels: u32 = 1,
        /// Half-angle of the perception cone around the bud direction (rad; 0.8 ≈ 46°).
        #[range(0.01, std::f64::consts::PI)]
        perception_half_angle_rad: f32 = 0.8,
        /// Largest grid allowed, in voxels (4 bytes each); past it growth fails with a clear
        /// error.
        #[range(1, 1_000_000_000)]
        max_grid_voxels: u64 = 100_000_000,
    }
}

/// Stored shadow: fixed point, [`SCALE`] units per shadow unit.
type Fixed = u32;

/// Fixed-point scale of stored shadow values (2¹⁶).
const SCALE: f64 = 65_536.0;

/// The shadow grid and its parameters.
#[derive(Clone, Debug)]
pub(crate) struct ShadowGrid {
    voxel_size_m: f32,
    inv_voxel_size: f32,
    /// Voxel coordinate of `data[0]`.
    origin: IVec3,
    /// Extent in voxels.
    dims: IVec3,
    data: Vec<Fixed>,
    /// Fixed-point shadow added at pyramid layer q.
    delta: Vec<Fixed>,
    q_max: i32,
    full_light: f32,
    cos_half_angle: f32,
    /// Neighbour offsets searched for the optimal direction, with unit directions to them.
    neighbours: Vec<(IVec3, Vec3)>,
    max_voxels: u64,
    /// Lowest voxel layer that receives shadow (just below the ground; nothing grows lower).
    floor_y: i32,
}

impl ShadowGrid {
    /// An empty grid (no voxels allocated until the first node).
    pub(crate) fn new(o: &ShadowOptions) -> Self {
        let delta = (0..=o.q_max)
            .map(|q| (o.shadow_a as f64 * (o.shadow_b as f64).powi(-(q as i32)) * SCALE).round() as Fixed)
            .collect();
        let r = o.perception_radius_voxels as i32;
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
            voxel_size_m: o.voxel_size_m,
            inv_voxel_size: 1.0 / o.voxel_size_m,
            origin: IVec3::ZERO,
            dims: IVec3::ZERO,
            data: Vec::new(),
            delta,
            q_max: o.q_max as i32,
            full_light: o.full_light,
            cos_half_angle: o.perception_half_angle_rad.cos(),
            neighbours,
            max_voxels: o.max_grid_voxels,
            floor_y: -1,
        }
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
        Some(((l.y as usize * self.dims.z as usize) + l.z as usize) * self.dims.x as usize + l.x as usize)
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
            let slack = (self.dims / 2).max(IVec3::splat(4));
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
            for y in 0..self.dims.y {
                for z in 0..self.dims.z {
                    let src = ((y * self.dims.z + z) * self.dims.x) as usize;
                    let dst = (((y + off.y) * dims.z + z + off.z) * dims.x + off.x) as usize;
                    data[dst..dst + self.dims.x as usize].copy_from_slice(&self.data[src..src + self.dims.x as usize]);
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

    /// Adds the shadow pyramid of a node at `p` (plant space).
    pub(crate) fn add_node(&mut self, p: Vec3) -> Result<(), EnvironmentError> {
        let c = self.voxel_of(p);
        if c.y < self.floor_y {
            return Ok(());
        }
        let q = IVec3::new(self.q_max, 0, self.q_max);
        let lo = IVec3::new(c.x - self.q_max, (c.y - self.q_max).max(self.floor_y), c.z - self.q_max);
        self.ensure(lo, c + q)?;
        if self.apply(c, false) {
            Ok(())
        } else {
            Err(EnvironmentError::ShadowOverflow {
                max: Fixed::MAX as f64 / SCALE,
            })
        }
    }

    /// Removes the shadow pyramid of a node at `p` exactly (the inverse of [`Self::add_node`]).
    pub(crate) fn remove_node(&mut self, p: Vec3) {
        let c = self.voxel_of(p);
        if c.y < self.floor_y {
            return;
        }
        // Removing only subtracts what an earlier add put there: it cannot underflow.
        self.apply(c, true);
    }

    /// Adds (or removes) the pyramid at voxel `c`; false if an add overflowed a voxel.
    fn apply(&mut self, c: IVec3, remove: bool) -> bool {
        let mut overflow = false;
        let dx = self.dims.x as usize;
        let dz = self.dims.z as usize;
        for q in 0..=self.q_max {
            let y = c.y - q;
            if y < self.floor_y {
                break;
            }
            let d = self.delta[q as usize];
            let ly = (y - self.origin.y) as usize;
            let x0 = (c.x - q - self.origin.x) as usize;
            let n = (2 * q + 1) as usize;
            for z in (c.z - q)..=(c.z + q) {
                let lz = (z - self.origin.z) as usize;
                let start = (ly * dz + lz) * dx + x0;
                let row = &mut self.data[start..start + n];
                if remove {
                    row.iter_mut().for_each(|s| *s = s.wrapping_sub(d));
                } else {
                    for s in row.iter_mut() {
                        let (v, o) = s.overflowing_add(d);
                        *s = v;
                        overflow |= o;
                    }
                }
            }
        }
        !overflow
    }

    /// Exposure `Q = max(C − s + a, 0)` of a bud at `p` (`a` cancels its own node's shadow; the
    /// cancel is done in fixed point, so it removes exactly what the node added).
    #[inline]
    pub(crate) fn exposure(&self, p: Vec3) -> f32 {
        let others = self.raw(self.voxel_of(p)).saturating_sub(self.delta[0]);
        (self.full_light - (others as f64 / SCALE) as f32).max(0.0)
    }

    /// Optimal growth direction for a bud at `p` facing `dir`.
    ///
    /// The shadow-weighted mean of the neighbour directions inside the perception cone that are
    /// less shadowed than the bud's own voxel (its own node's shadow discounted): a negative
    /// shadow gradient restricted to the cone. `dir` is returned when no neighbour is better
    /// (open space).
    pub(crate) fn optimal_direction(&self, p: Vec3, dir: Vec3) -> Vec3 {
        let c = self.voxel_of(p);
        let own = self.raw(c);
        let reference = own as i64 - self.delta[0] as i64;
        let mut v = Vec3::ZERO;
        for &(off, d) in &self.neighbours {
            if d.dot(dir) >= self.cos_half_angle {
                let w = reference - self.raw(c + off) as i64;
                if w > 0 {
                    v += d * w as f32;
                }
            }
        }
        v.try_normalize().unwrap_or(dir)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn opts() -> ShadowOptions {
        ShadowOptions {
            voxel_size_m: 1.0,
            ..Default::default()
        }
    }

    #[test]
    fn pyramid_shape_and_count() {
        let mut g = ShadowGrid::new(&opts());
        g.add_node(Vec3::new(0.5, 10.5, 0.5)).unwrap();
        // q_max = 6: Σ (2q+1)² = 455 voxels receive shadow.
        let touched = g.data.iter().filter(|&&s| s > 0).count();
        assert_eq!(touched, 455);
        assert!((g.shadow_at(IVec3::new(0, 10, 0)) - 0.5).abs() < 1e-4);
        assert!((g.shadow_at(IVec3::new(3, 7, -3)) - 0.5 / 8.0).abs() < 1e-4);
        assert_eq!(g.shadow_at(IVec3::new(4, 7, 0)), 0.0);
        assert_eq!(g.shadow_at(IVec3::new(0, 11, 0)), 0.0);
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
    fn exposure_cancels_own_shadow_and_direction_avoids_shade() {
        let mut g = ShadowGrid::new(&opts());
        let bud = Vec3::new(0.5, 2.5, 0.5);
        g.add_node(bud).unwrap();
        let (q, v) = (g.exposure(bud), g.optimal_direction(bud, Vec3::Y));
        assert!((q - 1.0).abs() < 1e-4, "own shadow cancels: Q = C");
        assert!((v - Vec3::Y).length() < 1e-6, "open space keeps the default direction");
        // Shade from a node above and to the +x side pushes the bud toward −x.
        g.add_node(Vec3::new(1.5, 4.5, 0.5)).unwrap();
        let (q2, v2) = (g.exposure(bud), g.optimal_direction(bud, Vec3::Y));
        assert!(q2 < q);
        assert!(v2.x < 0.0, "{v2}");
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
            max_grid_voxels: 1000,
            ..Default::default()
        });
        let err = g.add_node(Vec3::new(0.0, 1.0, 0.0)).unwrap_err();
        assert!(err.to_string().contains("voxel_size_m"), "{err}");
    }
}
