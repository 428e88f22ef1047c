//! The whole plant as a level-of-detail chain: per level, bark tubes and pruned leaf cards.

use std::borrow::Cow;

use glam::Vec3;
use rayon::prelude::*;

use super::CpuMesh;
use super::axes::{Axis, decompose, internode_offsets_m, kept_axes};
use super::branches::{BranchMesh, TubeParams, build_branches};
use super::leaves::{Leaf, crown_centre, leaf_cards, place_leaves};
use crate::model::lod::pruning::prefix_side_scale;
use crate::model::lod::twigs::{TwigAreas, compensate_twigs};
use crate::model::lod::{LodLevel, ViewSpec, kept_count, lod_chain};
use crate::model::preset::{LeafOptions, Preset};
use crate::model::seed::Seed;
use crate::model::skeleton::Skeleton;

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
}

impl PlantMesh {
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
        checks.into_iter().collect()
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
        }
    }

    /// Triangles per level, finest first.
    pub fn triangles_per_lod(&self) -> Vec<usize> {
        self.lods.iter().map(LodMesh::triangle_count).collect()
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
            .collect()
    }
}

/// The plant's leaves as its mesh places them: on the tubes the mesher moved off the centre
/// lines (see [`internode_offsets_m`]), in the mesh's order.
pub fn plant_leaves(skeleton: &Skeleton, options: &LeafOptions, seed: Seed) -> Vec<Leaf> {
    leaves_on_axes(skeleton, &decompose(skeleton), options, seed)
}

/// [`plant_leaves`] for axes already decomposed.
fn leaves_on_axes(skeleton: &Skeleton, axes: &[Axis], options: &LeafOptions, seed: Seed) -> Vec<Leaf> {
    let offsets_m = internode_offsets_m(axes, skeleton.internodes.len());
    place_leaves(skeleton, &offsets_m, options, seed)
}

/// Meshes `skeleton` as `preset` says, for `view` (or for every size, when `None`).
pub fn build_plant_mesh(skeleton: &Skeleton, preset: &Preset, seed: Seed, view: Option<ViewSpec>) -> PlantMesh {
    let extent_m = skeleton.stats().extent_m();
    let chain = lod_chain(extent_m, &preset.geometry, &preset.lod, view);
    // Leaves move with the tubes they grow on, so they follow the axes' offsets.
    let axes = decompose(skeleton);
    let leaves = leaves_on_axes(skeleton, &axes, &preset.leaves, seed);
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
                || level_branches(skeleton, &axes, preset, level),
                || leaf_cards(&leaves, kept, side_scale, preset.leaves.outward_normals, centre),
            );
            LodMesh {
                level: *level,
                bark: bark.branches.mesh,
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
/// cut.
pub fn level_branches<'a>(
    skeleton: &'a Skeleton,
    axes: &'a [Axis],
    preset: &Preset,
    level: &LodLevel,
) -> LevelBranches<'a> {
    let params = TubeParams::for_level(&preset.geometry, level);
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
    let c = compensate_twigs(
        skeleton,
        &chains,
        reference_cut_m,
        level.cut_radius_m,
        preset.lod.twig_max_thickening,
    );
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
