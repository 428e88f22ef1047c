//! A scene cut into square tiles that grow apart, so a landscape can be spread over many
//! machines (`sylva batch --scene FILE --tiles --shard I/N`).
//!
//! A tile owns the plants whose trunk stands on it (half-open squares laid from the ground's
//! corner of least `(x, z)`; the last row and column keep the far edge). It grows them together
//! with every plant whose trunk stands within the margin of its edges, in a shadow grid laid over
//! the tile and its margin, with the obstacles that reach into that region, and keeps only its
//! own: the margin's plants are its neighbours' influence (their shade), grown but not written.
//! A plant grows from the scene's own seed for it whichever tile grows it, and the grid's lattice
//! is fixed in scene space, so a tile whose margin spans the whole ground grows its plants bit for
//! bit as the scene grown whole; a narrower margin leaves out the shade of plants beyond it. What
//! that costs in accuracy is measured by `sylva bench --scene FILE --tile-margins …` (README).
//!
//! Nothing here depends on which other tiles exist or where they grow: the same scene file and
//! tile give the same plants on any machine and for any thread count.

use super::{Scene, SceneTiles};
use crate::model::growth::GrowthError;
use crate::model::growth::stand::{GrownStand, StandGrower, StandOptions};

/// One tile of a scene.
#[derive(Clone, Debug, PartialEq)]
pub struct Tile {
    /// Its place in the row-major list of tiles (`row · columns + column`).
    pub index: usize,
    /// Its column (along +x, from the ground's edge of least x).
    pub column: u32,
    /// Its row (along +z).
    pub row: u32,
    /// Its corner of least `(x, z)` (m).
    pub min_m: [f32; 2],
    /// Its corner of greatest `(x, z)` (m).
    pub max_m: [f32; 2],
    /// The plants whose trunk stands on it (indices into the scene's plants, in order).
    pub own: Vec<usize>,
    /// The plants within the margin of its edges, not its own: grown for their shade, not kept.
    pub margin: Vec<usize>,
    /// The obstacles whose box's centre stands on it (indices into the scene's obstacles): the
    /// tile's file writes them, so each is written once.
    pub obstacles: Vec<usize>,
}

impl Tile {
    /// The region it grows in: the tile widened by `margin_m` on every side, within the ground.
    pub fn grown_region_m(&self, margin_m: f32, ground_half_size_m: f32) -> ([f32; 2], [f32; 2]) {
        let h = ground_half_size_m;
        let lo = [(self.min_m[0] - margin_m).max(-h), (self.min_m[1] - margin_m).max(-h)];
        let hi = [(self.max_m[0] + margin_m).min(h), (self.max_m[1] + margin_m).min(h)];
        (lo, hi)
    }

    /// Its name in file names and reports: `tile_<column>_<row>`.
    pub fn name(&self) -> String {
        format!("tile_{}_{}", self.column, self.row)
    }
}

/// Tiles per side of the ground for `tiling`.
fn per_side(ground_half_size_m: f32, tiling: &SceneTiles) -> u32 {
    ((2.0 * ground_half_size_m as f64 / tiling.size_m as f64).ceil() as u32).max(1)
}

/// Distance (m) from `p` to the rectangle `[lo, hi]` (0 inside it).
fn distance_to_rect_m(p: [f32; 2], lo: [f32; 2], hi: [f32; 2]) -> f32 {
    let dx = (lo[0] - p[0]).max(p[0] - hi[0]).max(0.0);
    let dz = (lo[1] - p[1]).max(p[1] - hi[1]).max(0.0);
    dx.hypot(dz)
}

/// Cuts `scene`'s ground into `tiling`'s tiles, row-major, every tile listed (empty ones too,
/// so a tile's index and name do not depend on where plants stand).
pub fn cut_into_tiles(scene: &Scene, tiling: &SceneTiles) -> Vec<Tile> {
    let h = scene.ground_half_size_m;
    let n = per_side(h, tiling);
    let size = tiling.size_m;
    let cell = |x: f32| (((x + h) / size).floor().max(0.0) as u32).min(n - 1);
    let mut tiles: Vec<Tile> = (0..n * n)
        .map(|k| {
            let (column, row) = (k % n, k / n);
            let min_m = [-h + column as f32 * size, -h + row as f32 * size];
            let max_m = [(min_m[0] + size).min(h), (min_m[1] + size).min(h)];
            Tile {
                index: k as usize,
                column,
                row,
                min_m,
                max_m,
                own: Vec::new(),
                margin: Vec::new(),
                obstacles: Vec::new(),
            }
        })
        .collect();
    for (i, o) in scene.obstacles.iter().enumerate() {
        let (lo, hi) = o.bounds_m();
        let c = (lo + hi) * 0.5;
        tiles[(cell(c.z) * n + cell(c.x)) as usize].obstacles.push(i);
    }
    let m = tiling.margin_m;
    for (i, p) in scene.plants.iter().enumerate() {
        let [x, z] = p.position_m;
        let own = (cell(z) * n + cell(x)) as usize;
        tiles[own].own.push(i);
        // Only the tiles within the margin's reach of the trunk can hold it in their margin.
        for row in cell(z - m)..=cell(z + m) {
            for column in cell(x - m)..=cell(x + m) {
                let t = &mut tiles[(row * n + column) as usize];
                if t.index != own && distance_to_rect_m(p.position_m, t.min_m, t.max_m) <= m {
                    t.margin.push(i);
                }
            }
        }
    }
    tiles
}

/// A tile grown: its own plants and its margin's, in that order.
#[derive(Clone, Debug)]
pub struct GrownTile {
    /// The tile.
    pub tile: Tile,
    /// Every plant grown (the tile's own first, then its margin's), each as the scene's.
    pub stand: GrownStand,
}

impl GrownTile {
    /// The tile's own plants: `(index into the scene's plants, its growth)`.
    pub fn own(&self) -> impl Iterator<Item = (usize, &crate::model::growth::Grown)> {
        self.tile.own.iter().copied().zip(&self.stand.plants)
    }
}

/// Grows `tile` of `scene` (cut with `tiling`): its own plants and those of its margin together,
/// in a grid over the tile and its margin, with the obstacles that reach into that region.
pub fn grow_tile(scene: &Scene, tiling: &SceneTiles, tile: &Tile) -> Result<GrownTile, GrowthError> {
    let (lo, hi) = tile.grown_region_m(tiling.margin_m, scene.ground_half_size_m);
    let obstacles = scene
        .obstacles
        .iter()
        .filter(|o| {
            let (a, b) = o.bounds_m();
            a.x <= hi[0] && b.x >= lo[0] && a.z <= hi[1] && b.z >= lo[1]
        })
        .cloned()
        .collect();
    let options = StandOptions {
        ground_min_m: lo,
        ground_max_m: hi,
        obstacles,
        ..scene.stand_options()
    };
    let all = scene.stand_plants();
    let plants = tile.own.iter().chain(&tile.margin).map(|&i| all[i].clone()).collect();
    let mut stand = StandGrower::new(&options, plants)?;
    while stand.step()? {}
    Ok(GrownTile {
        tile: tile.clone(),
        stand: stand.finish()?,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_point_inside_a_rectangle_is_at_distance_zero() {
        assert_eq!(distance_to_rect_m([1.0, 1.0], [0.0, 0.0], [2.0, 2.0]), 0.0);
        assert_eq!(distance_to_rect_m([5.0, 1.0], [0.0, 0.0], [2.0, 2.0]), 3.0);
        assert!((distance_to_rect_m([5.0, 6.0], [0.0, 0.0], [2.0, 2.0]) - 5.0).abs() < 1e-6);
    }

    #[test]
    fn ground_not_a_multiple_of_the_tile_ends_in_a_narrower_tile() {
        let tiling = SceneTiles {
            size_m: 40.0,
            margin_m: 0.0,
        };
        assert_eq!(per_side(30.0, &tiling), 2);
        assert_eq!(per_side(20.0, &tiling), 1);
        assert_eq!(per_side(0.1, &tiling), 1);
    }
}
