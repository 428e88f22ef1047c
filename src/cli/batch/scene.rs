//! `sylva batch --scene FILE [--tiles] [--shard I/N]`: a scene grown and exported as one item,
//! or tile by tile ([`crate::model::scene::tiles`]), each tile one `.glb` of the plants standing
//! on it, grown with its margin's neighbours. `--shard I/N` takes tiles I, I+N, … of the
//! row-major list, so a Slurm array or a Kubernetes indexed job spreads a landscape over a
//! cluster; a tile's file is the same bytes whichever machine, shard or thread count makes it.

use std::path::Path;
use std::time::Instant;

use serde::Serialize;

use super::{BatchArgs, finish, parse_shard};
use crate::cli::Failure;
use crate::cli::preset_input::with_threads;
use crate::model::export::{PlacedExport, export_scene};
use crate::model::scene::tiles::{Tile, cut_into_tiles, grow_tile};
use crate::model::scene::{Scene, SceneTiles};
use crate::model::seed::mix64;

/// One tile of the report (the whole scene, without `--tiles`).
#[derive(Debug, Serialize)]
struct TileItem {
    /// Its index in the full row-major list of tiles (all shards).
    index: usize,
    /// `tile_<column>_<row>`, or `whole` without --tiles.
    tile: String,
    /// Its corner of least `(x, z)` (m).
    min_m: [f32; 2],
    /// Its corner of greatest `(x, z)` (m).
    max_m: [f32; 2],
    /// Its own plants (their labels in the scene): those written.
    plants: Vec<String>,
    /// Plants of its margin grown with it for their shade, not written.
    margin_plants: usize,
    /// The file written (empty for a tile with no plant: nothing to write).
    file: String,
    /// Bytes written.
    bytes: u64,
    /// Triangles written, all plants and levels.
    triangles: usize,
    /// Internodes of its own plants.
    internodes: usize,
    /// One hash of its own plants' skeletons (16 hex digits): equal where the plants are.
    hash: String,
    /// Voxels its shadow grid allocated.
    grid_voxels: u64,
    /// Growth time (s).
    grow_secs: f64,
    /// Growth, meshing and writing (s).
    secs: f64,
    /// Why it failed, if it did.
    #[serde(skip_serializing_if = "Option::is_none")]
    error: Option<String>,
}

/// The JSON written to the output folder.
#[derive(Debug, Serialize)]
struct SceneBatchReport {
    sylva_version: &'static str,
    /// The scene file.
    scene: String,
    /// The tiling used (with --tiles).
    #[serde(skip_serializing_if = "Option::is_none")]
    tiles: Option<SceneTiles>,
    /// `I/N`, or `0/1` when unsharded.
    shard: String,
    /// Tiles in the full list (all shards).
    items_total: usize,
    /// The tiles this run took.
    items: Vec<TileItem>,
    /// How many failed.
    failed: usize,
    /// Wall-clock seconds for the whole run.
    secs: f64,
}

/// The tiling `--tiles` uses: the scene file's, with --tile-size-m and --tile-margin-m in place
/// of its values.
fn tiling_of(a: &BatchArgs, scene: &Scene) -> Result<SceneTiles, Failure> {
    if let Some(s) = a.tile_size_m {
        crate::cli::check_range("--tile-size-m", s as f64, 1.0, 10_000.0)?;
    }
    if let Some(m) = a.tile_margin_m {
        crate::cli::check_range("--tile-margin-m", m as f64, 0.0, 10_000.0)?;
    }
    let tiling = SceneTiles {
        size_m: a.tile_size_m.unwrap_or(scene.tiles.size_m),
        margin_m: a.tile_margin_m.unwrap_or(scene.tiles.margin_m),
    };
    if let Some(p) = tiling.check("tiles", scene.ground_half_size_m).first() {
        return Err(Failure::input(format!(
            "{p} (--tile-size-m or the scene's tiles.size_m)"
        )));
    }
    Ok(tiling)
}

/// Runs `sylva batch --scene`.
pub(super) fn run(a: &BatchArgs, path: &Path) -> Result<(), Failure> {
    let t0 = Instant::now();
    let (shard, shards) = a.shard.as_deref().map(parse_shard).transpose()?.unwrap_or((0, 1));
    if !a.overrides.is_empty() {
        return Err(Failure::input(
            "--set with --scene: put the overrides in the scene file's `set` list",
        ));
    }
    if a.lod.max_triangles.is_some() || !a.lod.lod_triangles.is_empty() {
        return Err(Failure::input(
            "--max-triangles and --lod-triangles fit one plant: a scene exports each plant's own chain",
        ));
    }
    let view = a.lod.view()?;
    let mut scene = Scene::load(path).map_err(Failure::input)?;
    if !scene.competition {
        return Err(Failure::input(format!(
            "competition: false: its plants do not grow together, so there is nothing to tile (sylva grow \
             --scene writes it with instancing): {}",
            path.display()
        )));
    }
    for p in &mut scene.plants {
        p.preset = a.lod.apply(&p.preset);
    }
    // --view-distance (one view for every plant) in place of the scene's camera.
    if view.is_some() {
        scene.camera = None;
    }
    // Without --tiles the scene is one item: one tile over the whole ground, so the same code
    // grows it (its margin is empty).
    let tiling = if a.tiles {
        tiling_of(a, &scene)?
    } else {
        SceneTiles {
            size_m: 2.0 * scene.ground_half_size_m,
            margin_m: 0.0,
        }
    };
    let tiles = cut_into_tiles(&scene, &tiling);
    let baker = crate::cli::export::impostor_baker(
        scene
            .plants
            .iter()
            .any(|p| p.preset.lod.impostor != crate::model::preset::ImpostorKind::Off),
    )?;
    let options = a.lod.export_options(view, baker.as_deref());
    std::fs::create_dir_all(&a.out_dir)
        .map_err(|e| Failure::input(format!("cannot create the output folder: {e}: {}", a.out_dir.display())))?;
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "scene".into());
    let mine: Vec<&Tile> = tiles.iter().filter(|t| t.index % shards == shard).collect();
    let mut items = Vec::with_capacity(mine.len());
    for (k, tile) in mine.iter().enumerate() {
        let file_name = if a.tiles {
            format!("{stem}_{}.{}", tile.name(), a.format)
        } else {
            format!("{stem}.{}", a.format)
        };
        let t1 = Instant::now();
        let mut item = TileItem {
            index: tile.index,
            tile: if a.tiles { tile.name() } else { "whole".into() },
            min_m: tile.min_m,
            max_m: tile.max_m,
            plants: tile.own.iter().map(|&i| scene.plants[i].label.clone()).collect(),
            margin_plants: tile.margin.len(),
            file: String::new(),
            bytes: 0,
            triangles: 0,
            internodes: 0,
            hash: String::new(),
            grid_voxels: 0,
            grow_secs: 0.0,
            secs: 0.0,
            error: None,
        };
        let result = (|| -> Result<(), Failure> {
            if tile.own.is_empty() {
                return Ok(());
            }
            let grown = with_threads(a.threads, || grow_tile(&scene, &tiling, tile))?
                .map_err(|e| Failure::input(format!("{} {e}: {}", item.tile, path.display())))?;
            item.grow_secs = t1.elapsed().as_secs_f64();
            item.grid_voxels = grown.stand.grid_voxels;
            let mut hash = 0u64;
            let placed: Vec<PlacedExport<'_>> = grown
                .own()
                .map(|(i, g)| {
                    let p = &scene.plants[i];
                    item.internodes += g.skeleton.len();
                    hash = mix64(hash ^ g.skeleton.hash());
                    let seen = scene.camera.map(|c| c.view_of_plant(&g.skeleton, &p.placement()).view);
                    PlacedExport::of_scene_plant(p, &g.skeleton, p.seed, seen)
                })
                .collect();
            item.hash = format!("{hash:016x}");
            let out = a.out_dir.join(&file_name);
            let name = format!(
                "{} {}",
                if scene.name.is_empty() { &stem } else { &scene.name },
                item.tile
            );
            let obstacles: Vec<_> = tile.obstacles.iter().map(|&i| scene.obstacles[i].clone()).collect();
            let report = with_threads(a.threads, || export_scene(&name, &placed, &obstacles, &options, &out))?
                .map_err(crate::cli::export::export_failure)?;
            item.file = report.out;
            item.bytes = report.bytes;
            item.triangles = report.triangles_per_plant.iter().flatten().sum();
            Ok(())
        })();
        item.error = result.err().map(|f| f.message);
        item.secs = t1.elapsed().as_secs_f64();
        let status = item
            .error
            .as_deref()
            .map_or("ok".to_string(), |e| format!("FAILED: {e}"));
        eprintln!(
            "[{}/{}] {} ({} plants, {} in its margin): {status}",
            k + 1,
            mine.len(),
            item.tile,
            item.plants.len(),
            item.margin_plants
        );
        items.push(item);
    }
    let failed = items.iter().filter(|i| i.error.is_some()).count();
    println!(
        "{:<16} {:>7} {:>7} {:>12} {:>8} {:>16}  status",
        "tile", "plants", "margin", "triangles", "secs", "hash"
    );
    for i in &items {
        println!(
            "{:<16} {:>7} {:>7} {:>12} {:>8.2} {:>16}  {}",
            i.tile,
            i.plants.len(),
            i.margin_plants,
            i.triangles,
            i.secs,
            i.hash,
            i.error
                .as_deref()
                .unwrap_or(if i.file.is_empty() { "empty" } else { "ok" })
        );
    }
    let report = SceneBatchReport {
        sylva_version: env!("CARGO_PKG_VERSION"),
        scene: path.display().to_string(),
        tiles: a.tiles.then_some(tiling),
        shard: format!("{shard}/{shards}"),
        items_total: tiles.len(),
        failed,
        items,
        secs: t0.elapsed().as_secs_f64(),
    };
    finish(
        &a.out_dir,
        (shard, shards),
        &report,
        "tiles",
        report.items.len(),
        failed,
        report.secs,
    )
}
