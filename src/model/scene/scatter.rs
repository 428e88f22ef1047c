//! Poisson-disk scattering (Bridson 2007, "Fast Poisson disk sampling in arbitrary dimensions"):
//! points on a square, no two nearer than a spacing, grown outward from seed points by darts in
//! the annulus `r..2r` around active points, `k` darts each. A background grid of cell `r/√2`
//! holds at most one point per cell, so each dart checks a 5×5 block. Everything is drawn from
//! one sequential stream of the scatter's seed, so a seed gives the same points on any machine.
//!
//! Bridson's order grows a blob outward from the first point, so a density below the packing's
//! is met by a seeded shuffle of the whole packing, keeping the first `n` in their sampled order:
//! the stand thins evenly instead of filling one corner.

use std::collections::BTreeMap;

use crate::model::seed::{Rng, Seed, Stream};

/// Darts per active point before it retires (Bridson's `k`).
const DARTS: u32 = 30;

/// Fresh starts tried once the active list empties (regions cut off by obstacles get their own).
const RESTARTS: u32 = 64;

/// Points already on the ground (plants placed by hand, earlier scatters) that new points keep
/// their distance from, bucketed by cells of the spacing.
struct Taken {
    spacing_m: f32,
    cells: BTreeMap<(i32, i32), Vec<[f32; 2]>>,
}

impl Taken {
    fn new(spacing_m: f32, points: &[[f32; 2]]) -> Self {
        let mut cells: BTreeMap<(i32, i32), Vec<[f32; 2]>> = BTreeMap::new();
        for &p in points {
            cells.entry(Self::cell(spacing_m, p)).or_default().push(p);
        }
        Self { spacing_m, cells }
    }

    fn cell(spacing_m: f32, p: [f32; 2]) -> (i32, i32) {
        ((p[0] / spacing_m).floor() as i32, (p[1] / spacing_m).floor() as i32)
    }

    fn too_near(&self, p: [f32; 2]) -> bool {
        let (cx, cz) = Self::cell(self.spacing_m, p);
        let r2 = self.spacing_m * self.spacing_m;
        (cx - 1..=cx + 1).any(|x| {
            (cz - 1..=cz + 1).any(|z| {
                self.cells
                    .get(&(x, z))
                    .is_some_and(|list| list.iter().any(|q| dist2(*q, p) < r2))
            })
        })
    }
}

fn dist2(a: [f32; 2], b: [f32; 2]) -> f32 {
    (a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)
}

/// The densest Bridson packing of the square `[-half_m, half_m]²` with spacing `spacing_m`,
/// avoiding `taken` by the same spacing and every point `blocked` refuses (inside an obstacle),
/// in sampled order. The caller has checked the grid size ([`super::file::MAX_SCATTER_CELLS`]).
pub(crate) fn poisson_disk(
    half_m: f32,
    spacing_m: f32,
    seed: Seed,
    taken: &[[f32; 2]],
    blocked: &dyn Fn([f32; 2]) -> bool,
) -> Vec<[f32; 2]> {
    let mut rng = Rng::new(seed, Stream::Scatter);
    let cell = spacing_m / std::f32::consts::SQRT_2;
    let n = ((2.0 * half_m / cell).ceil() as usize).max(1);
    let mut grid = vec![u32::MAX; n * n];
    let taken = Taken::new(spacing_m, taken);
    let mut points: Vec<[f32; 2]> = Vec::new();
    let mut active: Vec<u32> = Vec::new();
    let index = |p: [f32; 2]| {
        let gx = (((p[0] + half_m) / cell) as usize).min(n - 1);
        let gz = (((p[1] + half_m) / cell) as usize).min(n - 1);
        (gx, gz)
    };
    let fits = |p: [f32; 2], grid: &[u32], points: &[[f32; 2]]| {
        if !(p[0].abs() <= half_m && p[1].abs() <= half_m) || blocked(p) || taken.too_near(p) {
            return false;
        }
        let (gx, gz) = index(p);
        let r2 = spacing_m * spacing_m;
        for z in gz.saturating_sub(2)..=(gz + 2).min(n - 1) {
            for x in gx.saturating_sub(2)..=(gx + 2).min(n - 1) {
                let k = grid[z * n + x];
                if k != u32::MAX && dist2(points[k as usize], p) < r2 {
                    return false;
                }
            }
        }
        true
    };
    let mut restarts = 0;
    loop {
        if active.is_empty() {
            // A fresh start anywhere on the square (the first one, or a region left unreached).
            let mut started = false;
            while restarts < RESTARTS && !started {
                restarts += 1;
                let p = [
                    (rng.next_f32() * 2.0 - 1.0) * half_m,
                    (rng.next_f32() * 2.0 - 1.0) * half_m,
                ];
                if fits(p, &grid, &points) {
                    let (gx, gz) = index(p);
                    grid[gz * n + gx] = points.len() as u32;
                    active.push(points.len() as u32);
                    points.push(p);
                    started = true;
                }
            }
            if !started {
                return points;
            }
        }
        let pick = (rng.next_u64() % active.len() as u64) as usize;
        let centre = points[active[pick] as usize];
        let mut placed = false;
        for _ in 0..DARTS {
            // Uniform by area in the annulus r..2r.
            let u = rng.next_f32();
            let radius = spacing_m * (1.0 + 3.0 * u).sqrt();
            let angle = std::f32::consts::TAU * rng.next_f32();
            let p = [centre[0] + radius * angle.cos(), centre[1] + radius * angle.sin()];
            if fits(p, &grid, &points) {
                let (gx, gz) = index(p);
                grid[gz * n + gx] = points.len() as u32;
                active.push(points.len() as u32);
                points.push(p);
                placed = true;
                break;
            }
        }
        if !placed {
            active.swap_remove(pick);
        }
    }
}

/// `count` of `points`, spread evenly: a seeded Fisher–Yates shuffle picks which, and they keep
/// their order in `points`. `None` when there are fewer than `count`.
pub(crate) fn thin(points: &[[f32; 2]], count: usize, seed: Seed) -> Option<Vec<[f32; 2]>> {
    if count > points.len() {
        return None;
    }
    let mut order: Vec<u32> = (0..points.len() as u32).collect();
    let mut rng = Rng::new(Seed(crate::model::seed::mix64(seed.0 ^ 0x7417)), Stream::Scatter);
    for i in (1..order.len()).rev() {
        let j = (rng.next_u64() % (i as u64 + 1)) as usize;
        order.swap(i, j);
    }
    let mut kept = order[..count].to_vec();
    kept.sort_unstable();
    Some(kept.into_iter().map(|k| points[k as usize]).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spacing_holds_and_the_seed_repeats() {
        let taken = [[0.0, 0.0], [5.0, 5.0]];
        let a = poisson_disk(20.0, 3.0, Seed(4), &taken, &|p| p[0] > 10.0 && p[1] > 10.0);
        let b = poisson_disk(20.0, 3.0, Seed(4), &taken, &|p| p[0] > 10.0 && p[1] > 10.0);
        assert_eq!(a, b);
        assert_ne!(a, poisson_disk(20.0, 3.0, Seed(5), &taken, &|_| false));
        // A 40 m square at 3 m spacing packs about 0.7 / (r²·√3/2·...) — well over 100 points.
        assert!(a.len() > 100, "{}", a.len());
        for (i, p) in a.iter().enumerate() {
            assert!(p[0].abs() <= 20.0 && p[1].abs() <= 20.0);
            assert!(!(p[0] > 10.0 && p[1] > 10.0), "inside the blocked corner");
            for q in taken.iter().chain(&a[..i]) {
                assert!(dist2(*p, *q) >= 9.0, "{p:?} {q:?}");
            }
        }
        let few = thin(&a, 20, Seed(4)).unwrap();
        assert_eq!(few.len(), 20);
        // Spread out: the thinned points reach every quadrant.
        for (sx, sz) in [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)] {
            assert!(few.iter().any(|p| p[0] * sx > 0.0 && p[1] * sz > 0.0), "{sx} {sz}");
        }
        assert!(thin(&a, a.len() + 1, Seed(4)).is_none());
    }
}
