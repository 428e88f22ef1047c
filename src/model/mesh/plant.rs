//! The whole plant as a level-of-detail chain: per level, bark tubes and pruned leaf cards.

use std::borrow::Cow;

use glam::Vec3;
use rayon::prelude::*;

use super::CpuMesh;
use super::axes::{Axis, decompose, internode_offsets_m, kept_axes};
use super::branches::{BranchMesh, TubeParams, build_branches};
use super::impostor::{
    Impostor, ImpostorLayout, billboard_count, billboard_layout, bleed_into_cut_away, encode_png, keep_true_coverage,
};
use super::leaves::{Leaf, cards, crown_centre, place_leaves};
use super::wind::WindHierarchy;
use crate::model::lod::pruning::prefix_side_scale;
use crate::model::lod::twigs::{TwigAreas, compensate_twigs};
use crate::model::lod::{LodLevel, ViewSpec, kept_count, lod_chain};
use crate::model::preset::ImpostorKind;
use crate::model::preset::{LeafOptions, Preset};
use crate::model::seed::Seed;
use crate::model::skeleton::Skeleton;
use image::RgbaImage;

/// One level of detail, ready to draw or export.
#[derive(Clone, Debug, PartialEq)]
pub struct LodMesh {
    /// What this level keeps.
    pub level: LodLevel,
    /// Branch tubes (with tangents).
    pub bark: CpuMesh,
    /// Leaf cards: the first `leaves_kept` leaves of [`PlantMesh::leaves`], each side scaled by
    /// `leaf_side_scale` about its centre.
    pub leaves: CpuMesh,
    /// Leaves kept (a prefix of the pruning order).
    pub leaves_kept: usize,
    /// Side scale of every kept leaf (√ of its area scale) that keeps the total leaf area.
    pub leaf_side_scale: f32,

    /// Axes left out as thinner than the level's cut radius.
    pub axes_dropped: usize,
    /// With `lod.twig_area_compensation`, on a level that leaves out twigs full detail keeps: the
    /// projected bark areas the kept tubes were thickened to carry (`None` otherwise).
    pub twig_areas: Option<TwigAreas>,
}

impl LodMesh {
    /// Bark and leaf triangles.
    pub fn triangle_count(&self) -> usize {
        self.bark.triangle_count() + self.leaves.triangle_count()
    }
}

/// A meshed plant: the level chain plus every leaf in pruning order (rank = index), for a
/// renderer that prunes continuously.
#[derive(Clone, Debug, PartialEq)]
pub struct PlantMesh {
    /// Levels, finest first.
    pub lods: Vec<LodMesh>,
    /// Every leaf, in the shuffled pruning order.
    pub leaves: Vec<Leaf>,
    /// Mean leaf centre (m), the point outward normals point away from.
    pub crown_centre_m: Vec3,
    /// The plant's larger on-screen extent (m) that level sizes refer to.
    pub extent_m: f32,
    /// Where the trunk meets the ground (m): the origin, until [`Self::transformed`] places the
    /// plant in a stand. The wind's main bend turns about it.
    pub trunk_base_m: Vec3,
    /// The last level, after `lods`, when the preset asks for one and a renderer baked it
    /// ([`crate::model::mesh::plant::add_impostor`]).
    pub impostor: Option<Impostor>,
}

impl PlantMesh {
    /// The plant turned by `rotation` about its trunk base and moved to `translation_m`: every
    /// level, leaf and the impostor in scene space (a stand drawn in one frame). Level sizes and
    /// the extent stay the plant's own.
    pub fn transformed(mut self, rotation: glam::Quat, translation_m: Vec3) -> Self {
        let mesh = |m: CpuMesh| m.transformed(rotation, translation_m);
        for l in &mut self.lods {
            l.bark = mesh(std::mem::take(&mut l.bark));
            l.leaves = mesh(std::mem::take(&mut l.leaves));
        }
        for leaf in &mut self.leaves {
            leaf.centre_m = rotation * leaf.centre_m + translation_m;
            leaf.length_axis = rotation * leaf.length_axis;
            leaf.width_axis = rotation * leaf.width_axis;
            leaf.normal = rotation * leaf.normal;
            let mut streams = crate::model::wind::WindStreams::default();
            streams.push(leaf.wind);
            streams.transform(rotation, translation_m);
            leaf.wind = streams.get(0).unwrap_or(leaf.wind);
        }
        self.crown_centre_m = rotation * self.crown_centre_m + translation_m;
        self.trunk_base_m = rotation * self.trunk_base_m + translation_m;
        if let Some(i) = &mut self.impostor {
            i.mesh = mesh(std::mem::take(&mut i.mesh));
        }
        self
    }

    /// The plant with no wind data on any level (an export with `--wind-data off`).
    pub fn without_wind(mut self) -> Self {
        for l in &mut self.lods {
            l.bark.wind = Default::default();
            l.leaves.wind = Default::default();
        }
        self
    }

    /// The plant with every level's COLOR_0 replaced by its packed wind data
    /// ([`crate::model::wind::WindVertex::packed_colour`], for engines that read only vertex
    /// colours): bark tints and leaf colour variation give way to it. Levels without wind data
    /// keep their colours.
    pub fn with_wind_colours(mut self) -> Self {
        for l in &mut self.lods {
            for (mesh, corners) in [(&mut l.bark, 0), (&mut l.leaves, 4)] {
                if mesh.wind.is_empty() {
                    continue;
                }
                mesh.colours = (0..mesh.wind.len())
                    .map(|i| {
                        // A card's tip corners (2, 3 of each four) reach the blade's length.
                        let leaf_length_m = match corners {
                            0 => 0.0,
                            n => mesh.wind.params[i - i % n + 2][1],
                        };
                        mesh.wind.get(i).unwrap_or_default().packed_colour(leaf_length_m)
                    })
                    .collect();
            }
        }
        self
    }

    /// [`CpuMesh::sanity_check`] on every level's bark and leaves, naming the first that fails.
    pub fn sanity_check(&self) -> Result<(), String> {
        let checks: Vec<Result<(), String>> = self
            .lods
            .par_iter()
            .flat_map_iter(|l| {
                [("bark", &l.bark), ("leaves", &l.leaves)].map(|(what, m)| {
                    m.sanity_check()
                        .map_err(|e| format!("LOD{} {what}: {e}", l.level.index))
                })
            })
            .collect();
        checks.into_iter().collect::<Result<(), String>>()?;
        match &self.impostor {
            Some(i) => i
                .mesh
                .sanity_check()
                .map_err(|e| format!("LOD{} impostor: {e}", self.lods.len())),
            None => Ok(()),
        }
    }

    /// Levels in the chain: the mesh levels and the impostor, if any.
    pub fn level_count(&self) -> usize {
        self.lods.len() + self.impostor.is_some() as usize
    }

    /// The same levels with no bark and no leaves: the view without the plant (backgrounds for
    /// image comparisons).
    pub fn without_plant(&self) -> PlantMesh {
        PlantMesh {
            lods: self
                .lods
                .iter()
                .map(|l| LodMesh {
                    bark: CpuMesh::default(),
                    leaves: CpuMesh::default(),
                    ..l.clone()
                })
                .collect(),
            leaves: Vec::new(),
            crown_centre_m: self.crown_centre_m,
            extent_m: self.extent_m,
            trunk_base_m: self.trunk_base_m,
            impostor: None,
        }
    }

    /// Level `k` alone as the export writes it: its bark, and its kept leaves already grown by
    /// its side scale, as the leaf list a renderer draws every leaf of (λ = 1, no area factor).
    /// Rendering this shows exactly the exported level, not the renderer's continuous pruning.
    /// Past the last level it is the plant with nothing in it ([`Self::without_plant`]).
    pub fn level_as_exported(&self, k: usize) -> PlantMesh {
        let Some(level) = self.lods.get(k) else {
            return self.without_plant();
        };
        let s = level.leaf_side_scale;
        PlantMesh {
            lods: vec![LodMesh {
                level: LodLevel {
                    index: 0,
                    ..level.level
                },
                ..level.clone()
            }],
            leaves: self.leaves[..level.leaves_kept.min(self.leaves.len())]
                .iter()
                .map(|l| Leaf {
                    length_m: l.length_m * s,
                    width_m: l.width_m * s,
                    ..*l
                })
                .collect(),
            crown_centre_m: self.crown_centre_m,
            extent_m: self.extent_m,
            trunk_base_m: self.trunk_base_m,
            impostor: None,
        }
    }

    /// The plant whose level k is the finest level of `parts[k]` (each meshed from the same
    /// skeleton and leaves with its own detail, as a per-level triangle budget chooses), switching
    /// at `screen_coverage[k]`. `None` for no parts.
    pub fn from_finest_levels(parts: Vec<PlantMesh>, screen_coverage: &[f32]) -> Option<PlantMesh> {
        let mut parts = parts.into_iter();
        let first = parts.next()?;
        let (leaves, crown_centre_m, extent_m, trunk_base_m) = (
            first.leaves.clone(),
            first.crown_centre_m,
            first.extent_m,
            first.trunk_base_m,
        );
        let lods = std::iter::once(first)
            .chain(parts)
            .enumerate()
            .filter_map(|(k, part)| {
                let mut lod = part.lods.into_iter().next()?;
                lod.level.index = k;
                lod.level.screen_coverage = screen_coverage.get(k).copied().unwrap_or(0.0);
                Some(lod)
            })
            .collect();
        Some(PlantMesh {
            lods,
            leaves,
            crown_centre_m,
            extent_m,
            trunk_base_m,
            impostor: None,
        })
    }

    /// Triangles per level, finest first (the impostor last).
    pub fn triangles_per_lod(&self) -> Vec<usize> {
        let impostor = self.impostor.iter().map(|i| i.mesh.triangle_count());
        self.lods.iter().map(LodMesh::triangle_count).chain(impostor).collect()
    }

    /// One line per level: what it leaves out against full detail.
    pub fn left_out(&self) -> Vec<String> {
        let total = self.leaves.len();
        self.lods
            .iter()
            .map(|l| {
                if l.level.full_detail {
                    return format!("LOD{}: full detail", l.level.index);
                }
                let twigs = l.twig_areas.map_or(String::new(), |a| {
                    format!(
                        ", their bark area ({:.2} m² of {:.2}) carried by thicker tubes but {:.2} m² the caps (parent \
                         radius, thickening limit) cut off",
                        a.removed_m2, a.full_m2, a.capped_m2
                    )
                });
                format!(
                    "LOD{} (for {:.0} px): {} of {} leaves kept (λ = {:.3}, each {:.2}× larger), {} axes thinner than \
                     {:.1} mm left out{twigs}, tolerance {:.1} mm",
                    l.level.index,
                    l.level.plant_height_px,
                    l.leaves_kept,
                    total,
                    l.level.kept_fraction,
                    l.leaf_side_scale,
                    l.axes_dropped,
                    2000.0 * l.level.cut_radius_m,
                    1000.0 * l.level.chord_tolerance_m
                )
            })
            .chain(self.impostor.iter().map(|i| {
                format!(
                    "LOD{}: impostor below {:.0} px, {} billboards baked from LOD{} into a {} px atlas ({} bytes of PNG)",
                    self.lods.len(),
                    i.below_px,
                    i.layout.views.len(),
                    i.baked_from_level,
                    i.layout.atlas_px,
                    i.texture_bytes()
                )
            }))
            .collect()
    }
}

/// The plant's leaves as its mesh places them: on the tubes the mesher moved off the centre
/// lines (see [`internode_offsets_m`]), in the mesh's order.
pub fn plant_leaves(skeleton: &Skeleton, options: &LeafOptions, seed: Seed) -> Vec<Leaf> {
    let axes = decompose(skeleton);
    leaves_on_axes(
        skeleton,
        &axes,
        options,
        seed,
        Some(&WindHierarchy::new(skeleton, &axes, seed)),
    )
}

/// [`plant_leaves`] for axes already decomposed, with each leaf's wind data from `wind`
/// (default without).
fn leaves_on_axes(
    skeleton: &Skeleton,
    axes: &[Axis],
    options: &LeafOptions,
    seed: Seed,
    wind: Option<&WindHierarchy>,
) -> Vec<Leaf> {
    let offsets_m = internode_offsets_m(axes, skeleton.internodes.len());
    let mut leaves = place_leaves(skeleton, &offsets_m, options, seed);
    if let Some(wind) = wind {
        for (rank, leaf) in leaves.iter_mut().enumerate() {
            leaf.wind = wind.leaf(leaf.internode, rank);
        }
    }
    leaves
}

/// Whether a mesh carries per-vertex wind data ([`crate::model::wind::WindStreams`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MeshWind {
    /// Every bark and leaf vertex carries it: what the preview animates and an export with wind
    /// data writes.
    Streams,
    /// None (64 bytes a vertex less to build): an export that writes no wind data.
    Omitted,
}

/// Meshes `skeleton` as `preset` says, for `view` (or for every size, when `None`), with wind
/// data on every vertex.
pub fn build_plant_mesh(skeleton: &Skeleton, preset: &Preset, seed: Seed, view: Option<ViewSpec>) -> PlantMesh {
    build_plant_mesh_with(skeleton, preset, seed, view, MeshWind::Streams)
}

/// [`build_plant_mesh`], with wind data only when `wind` asks for it. Everything else is the
/// same bytes either way.
pub fn build_plant_mesh_with(
    skeleton: &Skeleton,
    preset: &Preset,
    seed: Seed,
    view: Option<ViewSpec>,
    wind: MeshWind,
) -> PlantMesh {
    let extent_m = skeleton.stats().extent_m();
    let chain = lod_chain(extent_m, &preset.geometry, &preset.lod, view);
    // Leaves move with the tubes they grow on, so they follow the axes' offsets.
    let axes = decompose(skeleton);
    let wind = (wind == MeshWind::Streams).then(|| WindHierarchy::new(skeleton, &axes, seed));
    let leaves = leaves_on_axes(skeleton, &axes, &preset.leaves, seed, wind.as_ref());
    let centre = crown_centre(&leaves);
    let total_area: f64 = leaves.iter().map(|l| l.area_m2() as f64).sum();
    let lods = chain
        .par_iter()
        .map(|level| {
            let kept = kept_count(leaves.len(), level.kept_fraction);
            let kept_area: f64 = leaves[..kept].iter().map(|l| l.area_m2() as f64).sum();
            let side_scale = prefix_side_scale(total_area, kept_area);
            // Tubes are swept in axis order (a lateral's frame starts from its parent's), so
            // the leaf cards are built beside them rather than after.
            let (bark, cards) = rayon::join(
                // The kept leaves hang from the trunk: a level with leaves keeps it whole.
                || level_branches(skeleton, &axes, preset, level, kept > 0),
                || {
                    cards(
                        &leaves,
                        kept,
                        side_scale,
                        preset.leaves.outward_normals,
                        centre,
                        wind.is_some(),
                    )
                },
            );
            let mut bark_mesh = bark.branches.mesh;
            if let Some(wind) = &wind {
                bark_mesh.wind = wind.bark(&bark_mesh, &bark.branches.rings, &bark.axes);
            }
            LodMesh {
                level: *level,
                bark: bark_mesh,
                leaves: cards,
                leaves_kept: kept,
                leaf_side_scale: side_scale,

                axes_dropped: bark.axes_dropped,
                twig_areas: bark.twig_areas,
            }
        })
        .collect();
    PlantMesh {
        lods: merge_repeats(lods),
        leaves,
        crown_centre_m: centre,
        extent_m,
        trunk_base_m: Vec3::ZERO,
        impostor: None,
    }
}

/// One level's tubes and what they were swept along.
#[derive(Clone, Debug)]
pub struct LevelBranches<'a> {
    /// The axes swept: the skeleton's, or with compensation the part of each the level keeps
    /// (fork offsets placed for the thicker radii); the tubes' `RingSpan::axis` indexes these.
    pub axes: Cow<'a, [Axis]>,
    /// The skeleton swept: the grown one, or with compensation the same with the level's radii.
    pub skeleton: Cow<'a, Skeleton>,
    /// The tubes.
    pub branches: BranchMesh,
    /// Axes left out, kept ones that drew nothing included.
    pub axes_dropped: usize,
    /// With compensation, the bark areas (see [`LodMesh::twig_areas`]).
    pub twig_areas: Option<TwigAreas>,
}

/// The tubes of `level` (`axes` from [`decompose`] on `skeleton`). A coarser level that leaves
/// out twigs full detail keeps, with `lod.twig_area_compensation`, sweeps whole internodes only
/// (those whose radius, and every ancestor's, reaches the cut) at the radii that carry the
/// left-out twigs' bark area ([`compensate_twigs`]); full detail, and every level with the option
/// off, is swept from the skeleton as it is, each tube ending where its radius falls below the
/// cut. With `keep_trunk` the root axis is kept whole whatever the cut
/// ([`TubeParams::keep_trunk`]).
pub fn level_branches<'a>(
    skeleton: &'a Skeleton,
    axes: &'a [Axis],
    preset: &Preset,
    level: &LodLevel,
    keep_trunk: bool,
) -> LevelBranches<'a> {
    let params = TubeParams {
        keep_trunk,
        ..TubeParams::for_level(&preset.geometry, level)
    };
    let plain = || {
        let b = build_branches(skeleton, axes, &params);
        LevelBranches {
            axes: Cow::Borrowed(axes),
            skeleton: Cow::Borrowed(skeleton),
            axes_dropped: b.axes_dropped,
            branches: b,
            twig_areas: None,
        }
    };
    let reference_cut_m = preset.geometry.min_radius_m;
    if level.full_detail || !preset.lod.twig_area_compensation || !(level.cut_radius_m > reference_cut_m) {
        return plain();
    }
    let chains: Vec<&[u32]> = axes.iter().map(|a| a.internodes.as_slice()).collect();
    let mut c = compensate_twigs(
        skeleton,
        &chains,
        reference_cut_m,
        level.cut_radius_m,
        preset.lod.twig_max_thickening,
    );
    if keep_trunk {
        // The trunk is every internode's ancestor, so keeping it keeps the kept set connected.
        for axis in axes.iter().filter(|a| a.parent_axis.is_none()) {
            for &i in &axis.internodes {
                c.kept[i as usize] = true;
            }
        }
    }
    if c.left_out == 0 {
        return plain();
    }
    let mut thick = skeleton.clone();
    for (n, &r) in thick.internodes.iter_mut().zip(&c.radius_m) {
        n.radius_m = r;
    }
    let (kept, dropped) = kept_axes(&thick, axes, &c.kept);
    // The kept set is the cut already: sweep every kept internode whole.
    let whole = TubeParams {
        cut_radius_m: 0.0,
        ..params
    };
    let b = build_branches(&thick, &kept, &whole);
    LevelBranches {
        axes: Cow::Owned(kept),
        skeleton: Cow::Owned(thick),
        axes_dropped: dropped + b.axes_dropped,
        branches: b,
        twig_areas: Some(c.areas),
    }
}

/// Drops levels that repeat the one before (same leaves kept, same bark), as a far view or the
/// kept-fraction floor can make them; the earlier level takes over the dropped one's range.
/// Levels are then numbered in order again.
fn merge_repeats(lods: Vec<LodMesh>) -> Vec<LodMesh> {
    let mut out: Vec<LodMesh> = Vec::with_capacity(lods.len());
    for lod in lods {
        if let Some(prev) = out.last_mut()
            && prev.bark == lod.bark
            && prev.leaves == lod.leaves
        {
            prev.level.screen_coverage = lod.level.screen_coverage;
            continue;
        }
        out.push(lod);
    }
    for (k, lod) in out.iter_mut().enumerate() {
        lod.level.index = k;
    }
    out
}

/// What draws an impostor's atlas: the renderer (`render::impostor::ImpostorBaker`), handed to
/// the model by whoever owns a GPU.
pub trait ImpostorBake: Sync + std::fmt::Debug {
    /// Draws `level` (one level alone, as [`PlantMesh::level_as_exported`] gives it, meshed
    /// from `preset`) into the views of `layout`: the albedo (sRGB bytes, straight alpha =
    /// coverage) and the normals in each view's tangent frame (`right`, +Y, `normal`;
    /// `0.5 + 0.5·n` in RGB, alpha = coverage), both `atlas_px` square. Fails with one line.
    fn bake_atlas(
        &self,
        level: &PlantMesh,
        preset: &Preset,
        layout: &ImpostorLayout,
    ) -> Result<(RgbaImage, RgbaImage), String>;
}

/// Gives `plant` the impostor `preset.lod` asks for (nothing for [`ImpostorKind::Off`]),
/// baked by `baker` from the coarsest mesh level built at least as large as the atlas views:
/// mesh levels for sizes at or below `impostor_height_px` are left out (the first is kept), the
/// last mesh level's coverage becomes the impostor's switch, and the impostor becomes the last
/// level (coverage 0). `view` is the export's view (its screen height sets the coverage).
pub fn add_impostor(
    plant: &mut PlantMesh,
    preset: &Preset,
    view: Option<ViewSpec>,
    baker: &dyn ImpostorBake,
) -> Result<(), String> {
    let lod = &preset.lod;
    if lod.impostor == ImpostorKind::Off || plant.lods.is_empty() {
        return Ok(());
    }
    let columns = (billboard_count(lod.impostor_views) as f32).sqrt().ceil() as u32;
    let cell_px = (lod.impostor_atlas_px / columns) as f32;
    let level = plant
        .lods
        .iter()
        .rposition(|l| l.level.plant_height_px >= cell_px)
        .unwrap_or(0);
    let alone = plant.level_as_exported(level);
    let meshes = [&alone.lods[0].bark, &alone.lods[0].leaves];
    let layout = billboard_layout(&meshes, lod.impostor_atlas_px, lod.impostor_views);
    let (albedo, normal) = baker.bake_atlas(&alone, preset, &layout)?;
    let size = (layout.atlas_px, layout.atlas_px);
    if albedo.dimensions() != size || normal.dimensions() != size {
        return Err(format!(
            "the impostor bake returned {:?} and {:?} px images, expected {size:?}",
            albedo.dimensions(),
            normal.dimensions()
        ));
    }
    let (albedo, normal) = bleed_into_cut_away(keep_true_coverage(albedo, &layout), normal);
    let below_px = lod.impostor_height_px;
    let screen_px = view.map_or(lod.reference_screen_height_px, |v| v.screen_height_px);
    let keep = 1 + plant.lods[1..]
        .iter()
        .take_while(|l| l.level.plant_height_px > below_px)
        .count();
    plant.lods.truncate(keep);
    if let Some(last) = plant.lods.last_mut() {
        last.level.screen_coverage = (below_px / screen_px).min(1.0);
    }
    plant.impostor = Some(Impostor {
        kind: lod.impostor,
        mesh: layout.quads(),
        layout,
        albedo_png: encode_png(&albedo)?,
        normal_png: encode_png(&normal)?,
        below_px,
        baked_from_level: level,
    });
    Ok(())
}
