//! `sylva bench --scene FILE --tile-margins 0,5,10,20`: what growing a scene tile by tile costs
//! in accuracy, and what a margin buys back. The scene grows whole once (the reference), then
//! tile by tile at each margin; every plant is compared with its whole-scene self: its height,
//! crown base and crown width (as `sylva grow --scene` measures them), its internodes, and
//! whether its skeleton is the same bits.

use std::path::Path;
use std::time::Instant;

use serde::Serialize;

use super::BenchArgs;
use crate::cli::Failure;
use crate::model::growth::Grown;
use crate::model::scene::measure::{Crown, measure_crown};
use crate::model::scene::tiles::{cut_into_tiles, grow_tile};
use crate::model::scene::{Scene, SceneTiles, grow_scene};

/// The scene grown whole: the reference.
#[derive(Debug, Serialize)]
struct Whole {
    plants: usize,
    grow_secs: f64,
    grid_voxels: u64,
}

/// The scene grown tile by tile at one margin.
#[derive(Debug, Serialize)]
struct AtMargin {
    /// The margin (m).
    margin_m: f32,
    /// Tiles holding at least one plant.
    tiles: usize,
    /// Plants grown over all tiles (each tile's own and its margin's) per plant of the scene:
    /// the work the margin adds.
    grown_per_plant: f64,
    /// Growth time, all tiles one after another (s).
    grow_secs: f64,
    /// Largest tile grid (voxels): the memory one machine needs.
    max_grid_voxels: u64,
    /// Plants whose skeleton is the whole scene's, bit for bit.
    same_bits: usize,
    /// Mean |Δ height| against the whole scene (m).
    height_m: f32,
    /// Mean |Δ crown base| (m).
    crown_base_m: f32,
    /// Mean |Δ crown width| (m).
    crown_width_m: f32,
    /// Largest |Δ crown width| (m).
    crown_width_max_m: f32,
    /// Mean |Δ internodes| over the whole scene's internodes (%).
    internodes_pct: f64,
}

/// The JSON of `--json`.
#[derive(Debug, Serialize)]
struct TileBench {
    scene: String,
    tile_size_m: f32,
    whole: Whole,
    margins: Vec<AtMargin>,
}

/// One plant's figures, to compare.
struct Figures {
    crown: Crown,
    internodes: usize,
    hash: u64,
}

fn figures(scene: &Scene, i: usize, g: &Grown) -> Figures {
    let p = &scene.plants[i];
    Figures {
        crown: measure_crown(&g.skeleton, &p.preset, p.seed, &p.placement()),
        internodes: g.skeleton.len(),
        hash: g.skeleton.hash(),
    }
}

/// Runs the comparison (on the caller's thread pool).
pub(super) fn run(a: &BenchArgs, path: &Path) -> Result<(), Failure> {
    let scene = Scene::load(path).map_err(Failure::input)?;
    if !scene.competition {
        return Err(Failure::input(format!(
            "competition: false: its plants do not grow together, so tiles change nothing: {}",
            path.display()
        )));
    }
    if a.tile_margins.is_empty() {
        return Err(Failure::input("--tile-margins: expected at least one margin (m)"));
    }
    for &m in &a.tile_margins {
        crate::cli::check_range("--tile-margins", m as f64, 0.0, 10_000.0)?;
    }
    let size_m = a.tile_size_m.unwrap_or(scene.tiles.size_m);
    crate::cli::check_range("--tile-size-m", size_m as f64, 1.0, 10_000.0)?;
    let failed = |e: crate::model::growth::GrowthError| Failure::input(format!("{e}: {}", path.display()));
    let t0 = Instant::now();
    let whole = grow_scene(&scene).map_err(failed)?;
    let grow_secs = t0.elapsed().as_secs_f64();
    let reference: Vec<Figures> = whole
        .plants
        .iter()
        .enumerate()
        .map(|(i, g)| figures(&scene, i, g))
        .collect();
    let mut margins = Vec::new();
    for &margin_m in &a.tile_margins {
        let tiling = SceneTiles { size_m, margin_m };
        if let Some(p) = tiling.check("tiles", scene.ground_half_size_m).first() {
            return Err(Failure::input(format!("{p} (--tile-size-m)")));
        }
        let t1 = Instant::now();
        let (mut tiles, mut grown_plants, mut max_grid_voxels) = (0, 0, 0);
        let mut per_plant: Vec<Option<Figures>> = (0..scene.plants.len()).map(|_| None).collect();
        for tile in cut_into_tiles(&scene, &tiling).iter().filter(|t| !t.own.is_empty()) {
            let grown = grow_tile(&scene, &tiling, tile).map_err(failed)?;
            tiles += 1;
            grown_plants += grown.stand.plants.len();
            max_grid_voxels = max_grid_voxels.max(grown.stand.grid_voxels);
            for (i, g) in grown.own() {
                per_plant[i] = Some(figures(&scene, i, g));
            }
        }
        let secs = t1.elapsed().as_secs_f64();
        let n = scene.plants.len().max(1);
        let (mut same_bits, mut dh, mut db, mut dw, mut dw_max, mut dn) = (0, 0.0, 0.0, 0.0, 0.0_f32, 0.0);
        // Every plant stands on exactly one tile, so each has its tiled self.
        for (r, t) in reference.iter().zip(&per_plant) {
            let Some(t) = t else { continue };
            same_bits += usize::from(r.hash == t.hash);
            dh += (r.crown.height_m - t.crown.height_m).abs();
            db += (r.crown.crown_base_m - t.crown.crown_base_m).abs();
            let w = (r.crown.crown_width_m - t.crown.crown_width_m).abs();
            dw += w;
            dw_max = dw_max.max(w);
            dn += (r.internodes as f64 - t.internodes as f64).abs() / r.internodes.max(1) as f64;
        }
        margins.push(AtMargin {
            margin_m,
            tiles,
            grown_per_plant: grown_plants as f64 / n as f64,
            grow_secs: secs,
            max_grid_voxels,
            same_bits,
            height_m: dh / n as f32,
            crown_base_m: db / n as f32,
            crown_width_m: dw / n as f32,
            crown_width_max_m: dw_max,
            internodes_pct: 100.0 * dn / n as f64,
        });
    }
    let bench = TileBench {
        scene: path.display().to_string(),
        tile_size_m: size_m,
        whole: Whole {
            plants: scene.plants.len(),
            grow_secs,
            grid_voxels: whole.grid_voxels,
        },
        margins,
    };
    if a.json {
        println!("{}", serde_json::to_string(&bench).map_err(Failure::other)?);
        return Ok(());
    }
    println!(
        "{}: {} plants grown whole in {:.2} s ({} grid voxels); tiles of {} m:",
        bench.scene, bench.whole.plants, bench.whole.grow_secs, bench.whole.grid_voxels, size_m
    );
    println!(
        "{:>8} {:>6} {:>8} {:>8} {:>12} {:>9} {:>8} {:>8} {:>8} {:>8} {:>10}",
        "margin m",
        "tiles",
        "grown×",
        "secs",
        "max voxels",
        "same bits",
        "Δh m",
        "Δbase m",
        "Δwidth m",
        "max Δw",
        "Δnodes %"
    );
    for m in &bench.margins {
        println!(
            "{:>8} {:>6} {:>8.2} {:>8.2} {:>12} {:>9} {:>8.2} {:>8.2} {:>8.2} {:>8.2} {:>10.1}",
            m.margin_m,
            m.tiles,
            m.grown_per_plant,
            m.grow_secs,
            m.max_grid_voxels,
            format!("{}/{}", m.same_bits, bench.whole.plants),
            m.height_m,
            m.crown_base_m,
            m.crown_width_m,
            m.crown_width_max_m,
            m.internodes_pct
        );
    }
    Ok(())
}
