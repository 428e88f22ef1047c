//! Twig area compensation: a coarser level leaves out the tubes thinner than its cut radius, and
//! the tubes it keeps thicken so each kept branch still carries the projected bark area of all
//! that grew on it (as leaf pruning grows the kept leaves; docs/algorithms.md §3).
//!
//! The measure is a tube's side-on silhouette, `2·r·length` per internode, the same for what is
//! left out and what is kept. With `F(i)` the area of internode `i`'s subtree at full detail and
//! `G(i)` the same at the level, `G(i) = F(i)` for every kept `i` has one solution: each kept
//! internode takes on, in its own length, the full-detail area of its children that are left out,
//! `r'ᵢ = rᵢ + Σ F(c) / (2·Lᵢ)`. Three rules then keep the tubes looking like branches:
//!
//! - **Along an axis** the radius must not grow toward the tip (an axis's last kept internode
//!   often carries the whole tip it lost, a club): where it would, the internodes are pooled
//!   into one radius holding their summed area (pool-adjacent-violators with lengths as weights),
//!   so the area moves toward the base of the same axis, no further. The subtree of an internode
//!   inside a pool then holds less than its full-detail area, its ancestors in the pool more; the
//!   pool's first internode (and each ancestor, where no cap below it binds) still holds exactly
//!   its own.
//! - **A lateral** may not become thicker than the internode it grows from: its axis is capped at
//!   that radius, and the area the cap cuts off is lost ([`TwigAreas::capped_m2`]).
//! - **No club**: no tube grows past `max_thickening` times its own radius (so a pooled axis
//!   keeps its taper); the area past that is lost too. A branch kept only to carry a whole crown
//!   cut away (a far level keeping the trunk and a few limbs) would otherwise turn into a stump
//!   several times its width, which shows the cut crown's darkness in the wrong place.
//!
//! The caps bind often: on the fixture oak at 3× they lose 10 % of the full-detail bark area at
//! its 320 px level (37 % is cut) and 22 % at 128 px (65 % cut); without the thickening limit 10 %
//! and 15 % (`tests/suite/mesh.rs` prints these).
//!
//! No radius ever shrinks (a tube already thicker than the cap keeps its own radius). Every
//! figure is summed in f64 in index order, so the result is the same for any thread count.

use crate::model::skeleton::{NO_NODE, Skeleton};

/// The projected bark areas (m², `2·r·length` summed) of one level against full detail.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TwigAreas {
    /// Every internode full detail keeps (radius at least the reference cut).
    pub full_m2: f64,
    /// The internodes the level keeps, at their compensated radii.
    pub level_m2: f64,
    /// The part of `full_m2` the level leaves out (the area the kept tubes are asked to carry).
    pub removed_m2: f64,
    /// The part of `removed_m2` lost to the caps, lateral and thickening (`full_m2 − level_m2`,
    /// up to rounding).
    pub capped_m2: f64,
}

/// What a level keeps of the branches, and how thick.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TwigCompensation {
    /// Per internode: kept by the level (its radius reaches the cut, and so does every
    /// ancestor's).
    pub kept: Vec<bool>,
    /// Per internode: the radius (m) the level sweeps; the skeleton's for those left out.
    pub radius_m: Vec<f32>,
    /// Internodes full detail keeps that the level leaves out.
    pub left_out: usize,
    /// The areas, summed.
    pub areas: TwigAreas,
}

/// Internodes whose radius reaches `cut_m` and whose every ancestor's does (parents first).
pub fn kept_internodes(skeleton: &Skeleton, cut_m: f32) -> Vec<bool> {
    let nodes = &skeleton.internodes;
    let mut kept = vec![false; nodes.len()];
    for (i, n) in nodes.iter().enumerate() {
        let parent_kept = n.parent == NO_NODE || kept[n.parent as usize];
        kept[i] = parent_kept && n.radius_m >= cut_m;
    }
    kept
}

/// Side-on area of one internode at `radius_m` (m²).
fn tube_area_m2(length_m: f32, radius_m: f32) -> f64 {
    2.0 * radius_m as f64 * length_m.max(0.0) as f64
}

/// Full-detail area of every internode's subtree (m²): the internodes `reference` keeps.
pub fn subtree_areas_m2(skeleton: &Skeleton, reference: &[bool], radius_m: &[f32]) -> Vec<f64> {
    let nodes = &skeleton.internodes;
    let mut area = vec![0.0f64; nodes.len()];
    for i in (0..nodes.len()).rev() {
        if reference[i] {
            area[i] += tube_area_m2(nodes[i].length_m, radius_m[i]);
        }
        let p = nodes[i].parent;
        if p != NO_NODE {
            area[p as usize] += area[i];
        }
    }
    area
}

/// One pool of consecutive internodes of an axis: summed area and summed weight (2·length).
#[derive(Clone, Copy)]
struct Pool {
    area_m2: f64,
    weight_m: f64,
    len: usize,
}

impl Pool {
    /// True when `self` (nearer the tip) is thicker than `base`: `a/w > a'/w'`, with a pool of
    /// no length but some area thicker than any with length.
    fn thicker_than(&self, base: &Pool) -> bool {
        self.area_m2 * base.weight_m > base.area_m2 * self.weight_m
    }
}

/// Compensation for a level cutting at `cut_m` against full detail cutting at `reference_cut_m`
/// (`geometry.min_radius_m`), no tube thickening past `max_thickening` (≥ 1; `f32::INFINITY`
/// for none) times its radius. `axes` are the skeleton's axes as internode chains, base first,
/// parents before children (`mesh::axes::decompose`); every internode is in exactly one.
pub fn compensate_twigs(
    skeleton: &Skeleton,
    axes: &[&[u32]],
    reference_cut_m: f32,
    cut_m: f32,
    max_thickening: f32,
) -> TwigCompensation {
    let max_thickening = (max_thickening as f64).max(1.0);
    let nodes = &skeleton.internodes;
    let original: Vec<f32> = nodes.iter().map(|n| n.radius_m).collect();
    let reference = kept_internodes(skeleton, reference_cut_m.min(cut_m));
    let kept = kept_internodes(skeleton, cut_m);
    let full = subtree_areas_m2(skeleton, &reference, &original);
    let mut radius_m = original.clone();
    let mut areas = TwigAreas {
        full_m2: nodes
            .iter()
            .enumerate()
            .filter(|&(i, _)| reference[i])
            .map(|(_, n)| tube_area_m2(n.length_m, n.radius_m))
            .sum(),
        ..TwigAreas::default()
    };
    // What each kept internode is asked to carry: its own area and its left-out children's.
    let demand = |i: usize| {
        let n = &nodes[i];
        let left_out: f64 = [n.main_child, n.lateral_child]
            .into_iter()
            .filter(|&c| c != NO_NODE && !kept[c as usize])
            .map(|c| full[c as usize])
            .sum();
        (tube_area_m2(n.length_m, n.radius_m), left_out)
    };
    let mut pools: Vec<Pool> = Vec::new();
    for axis in axes {
        let kept_len = axis.iter().take_while(|&&i| kept[i as usize]).count();
        if kept_len == 0 {
            continue;
        }
        let chain = &axis[..kept_len];
        pools.clear();
        for &i in chain {
            let (own, left_out) = demand(i as usize);
            areas.removed_m2 += left_out;
            pools.push(Pool {
                area_m2: own + left_out,
                weight_m: 2.0 * nodes[i as usize].length_m.max(0.0) as f64,
                len: 1,
            });
            while pools.len() >= 2 && pools[pools.len() - 1].thicker_than(&pools[pools.len() - 2]) {
                let tip = pools.pop().expect("two pools");
                let base = pools.last_mut().expect("two pools");
                base.area_m2 += tip.area_m2;
                base.weight_m += tip.weight_m;
                base.len += tip.len;
            }
        }
        // The cap: the internode this axis grows from (kept, and final: its axis came first).
        let parent = nodes[chain[0] as usize].parent;
        let cap = if parent == NO_NODE {
            f64::INFINITY
        } else {
            radius_m[parent as usize] as f64
        };
        let mut at = 0;
        for pool in &pools {
            for &i in &chain[at..at + pool.len] {
                let i = i as usize;
                let r = original[i] as f64;
                let w = 2.0 * nodes[i].length_m.max(0.0) as f64;
                // A pool of no length keeps the skeleton's radius (it has no side to show).
                let pooled = if pool.weight_m > 0.0 {
                    pool.area_m2 / pool.weight_m
                } else {
                    r
                };
                let capped = pooled.min(cap).min(r * max_thickening).max(r);
                areas.capped_m2 += w * (pooled - capped).max(0.0);
                radius_m[i] = capped as f32;
            }
            at += pool.len;
        }
    }
    // Summed from the radii as stored (f32), so the figures describe the tubes swept.
    areas.level_m2 = nodes
        .iter()
        .enumerate()
        .filter(|&(i, _)| kept[i])
        .map(|(i, n)| tube_area_m2(n.length_m, radius_m[i]))
        .sum();
    let left_out = reference.iter().zip(&kept).filter(|&(&r, &k)| r && !k).count();
    TwigCompensation {
        kept,
        radius_m,
        left_out,
        areas,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::skeleton::Internode;
    use glam::Vec3;

    /// Internodes given as (parent, length, radius, lateral?), parents first.
    fn tree(spec: &[(u32, f32, f32, bool)]) -> Skeleton {
        let mut nodes: Vec<Internode> = Vec::new();
        for &(parent, length, radius, lateral) in spec {
            let mut n = Internode::seedling(length, radius);
            n.parent = parent;
            n.main_child = NO_NODE;
            n.lateral_child = NO_NODE;
            if parent != NO_NODE {
                n.base_plant_m = nodes[parent as usize].tip_plant_m();
                n.direction = if lateral { Vec3::X } else { Vec3::Y };
                let i = nodes.len() as u32;
                let p = &mut nodes[parent as usize];
                if lateral {
                    p.lateral_child = i;
                } else {
                    p.main_child = i;
                }
            }
            nodes.push(n);
        }
        Skeleton {
            internodes: nodes,
            ..Default::default()
        }
    }

    fn compensate(s: &Skeleton, axes: &[Vec<u32>], cut: f32) -> TwigCompensation {
        let chains: Vec<&[u32]> = axes.iter().map(Vec::as_slice).collect();
        compensate_twigs(s, &chains, 0.0, cut, f32::INFINITY)
    }

    /// Level area of every internode's subtree.
    fn level_subtrees(s: &Skeleton, c: &TwigCompensation) -> Vec<f64> {
        subtree_areas_m2(s, &c.kept, &c.radius_m)
    }

    const NONE: u32 = NO_NODE;

    /// A trunk of three (radii 0.1, 0.09, 0.08, 1 m each) with a twig (r 0.01, 0.5 m) of two
    /// internodes on each of the first two nodes and one on the top.
    fn trunk_and_twigs() -> (Skeleton, Vec<Vec<u32>>) {
        let s = tree(&[
            (NONE, 1.0, 0.1, false), // 0
            (0, 1.0, 0.09, false),   // 1
            (1, 1.0, 0.08, false),   // 2
            (0, 0.5, 0.01, true),    // 3: twig on node 0
            (3, 0.5, 0.008, false),  // 4
            (1, 0.5, 0.01, true),    // 5: twig on node 1
            (5, 0.5, 0.008, false),  // 6
            (2, 0.5, 0.01, false),   // 7: the leader's tip
        ]);
        let axes = vec![vec![0, 1, 2, 7], vec![3, 4], vec![5, 6]];
        (s, axes)
    }

    #[test]
    fn nothing_cut_changes_nothing() {
        let (s, axes) = trunk_and_twigs();
        let c = compensate(&s, &axes, 0.001);
        assert!(c.kept.iter().all(|&k| k));
        let radii: Vec<f32> = s.internodes.iter().map(|n| n.radius_m).collect();
        assert_eq!(c.radius_m, radii);
        assert_eq!(c.areas.removed_m2, 0.0);
        assert_eq!(c.areas.capped_m2, 0.0);
        assert_eq!(c.areas.level_m2, c.areas.full_m2);
    }

    #[test]
    fn everything_but_the_trunk_cut_goes_onto_the_trunk() {
        let (s, axes) = trunk_and_twigs();
        let c = compensate(&s, &axes, 0.05);
        assert_eq!(c.kept, [true, true, true, false, false, false, false, false]);
        // Each twig of two: 2·0.5·(0.01 + 0.008) = 0.018 m²; the tip 2·0.5·0.01 = 0.01 m².
        // Internode k (1 m) takes its twig: r' = r + A / 2.
        let expected = [0.1 + 0.018 / 2.0, 0.09 + 0.018 / 2.0, 0.08 + 0.01 / 2.0];
        for (k, e) in expected.iter().enumerate() {
            assert!((c.radius_m[k] as f64 - e).abs() < 1e-7, "{k}: {} vs {e}", c.radius_m[k]);
        }
        // The trunk tapers still, so nothing pools and nothing is capped: every kept subtree
        // carries its full-detail area exactly.
        let full = subtree_areas_m2(
            &s,
            &[true; 8],
            &s.internodes.iter().map(|n| n.radius_m).collect::<Vec<_>>(),
        );
        let level = level_subtrees(&s, &c);
        for k in 0..3 {
            assert!(
                (level[k] - full[k]).abs() < 1e-7 * full[k],
                "{k}: {} vs {}",
                level[k],
                full[k]
            );
        }
        assert!((c.areas.removed_m2 - 0.046).abs() < 1e-7);
        assert_eq!(c.areas.capped_m2, 0.0);
        assert!((c.areas.level_m2 - c.areas.full_m2).abs() < 1e-7);
    }

    #[test]
    fn a_single_internode() {
        // Alone: nothing to carry, whatever the cut below its radius.
        let one = tree(&[(NONE, 2.0, 0.05, false)]);
        let c = compensate(&one, &[vec![0]], 0.04);
        assert_eq!((c.kept[0], c.radius_m[0]), (true, 0.05));
        assert_eq!(c.areas.level_m2, c.areas.full_m2);
        // Thinner than the cut: nothing is kept and the whole area is lost (not capped: there
        // is no tube to carry it).
        let c = compensate(&one, &[vec![0]], 0.06);
        assert!(!c.kept[0]);
        assert_eq!(c.areas.level_m2, 0.0);
        assert!((c.areas.full_m2 - 0.2).abs() < 1e-7);
        // The root kept, everything on it cut: it carries all (the root has no cap), exactly.
        let (s, axes) = trunk_and_twigs();
        let c = compensate(&s, &axes, 0.095);
        assert_eq!(c.kept.iter().filter(|&&k| k).count(), 1);
        let total = c.areas.full_m2;
        assert!((c.radius_m[0] as f64 - total / 2.0).abs() < 1e-7, "{}", c.radius_m[0]);
        assert!((c.areas.level_m2 - total).abs() < 1e-7 * total);
    }

    #[test]
    fn a_club_is_pooled_down_its_axis() {
        // A branch of three (r 0.02, 0.019, 0.018, 1 m) whose tip (r 0.005, 4 m) is cut: alone
        // the last internode would carry 0.04 m² more (r' 0.038, thicker than its parent). The
        // three pool into one radius holding their summed area: (0.114 + 0.04) / 6.
        let s = tree(&[
            (NONE, 1.0, 0.02, false),
            (0, 1.0, 0.019, false),
            (1, 1.0, 0.018, false),
            (2, 4.0, 0.005, false),
        ]);
        let c = compensate(&s, &[vec![0, 1, 2, 3]], 0.01);
        let pooled = (2.0 * (0.02 + 0.019 + 0.018) + 0.04) / 6.0;
        for k in 0..3 {
            assert!((c.radius_m[k] as f64 - pooled).abs() < 1e-7, "{k}: {}", c.radius_m[k]);
        }
        // Monotone, never thinner, and the whole area kept (the root's subtree exactly); the
        // subtree of the pool's last internode holds less than its own, moved toward the base.
        assert!(c.radius_m[0] >= c.radius_m[1] && c.radius_m[1] >= c.radius_m[2]);
        assert!((0..3).all(|k| c.radius_m[k] >= s.internodes[k].radius_m));
        let level = level_subtrees(&s, &c);
        assert!((level[0] - c.areas.full_m2).abs() < 1e-7);
        assert!(level[2] < 2.0 * 0.018 + 0.04);
        assert_eq!(c.areas.capped_m2, 0.0);
    }

    #[test]
    fn a_lateral_stops_at_its_parents_radius_and_the_rest_is_lost() {
        // Trunk (r 0.03, 1 m) with a lateral (r 0.02, 0.1 m) whose long tip (r 0.005, 2 m) is
        // cut: it would need r' = (0.004 + 0.02) / 0.2 = 0.12, four times the trunk. Capped at
        // the trunk's 0.03 + 0 (nothing of the trunk's own is cut): 2·0.1·(0.12 − 0.03) lost.
        let s = tree(&[(NONE, 1.0, 0.03, false), (0, 0.1, 0.02, true), (1, 2.0, 0.005, false)]);
        let c = compensate(&s, &[vec![0], vec![1, 2]], 0.01);
        assert_eq!(c.radius_m[1], 0.03);
        let lost = 0.2 * (0.12 - 0.03);
        assert!((c.areas.capped_m2 - lost).abs() < 1e-7, "{}", c.areas.capped_m2);
        assert!((c.areas.full_m2 - c.areas.level_m2 - lost).abs() < 1e-7);
        // A lateral already thicker than the cap keeps its radius: never thinner.
        let s = tree(&[(NONE, 1.0, 0.03, false), (0, 0.1, 0.04, true), (1, 2.0, 0.005, false)]);
        let c = compensate(&s, &[vec![0], vec![1, 2]], 0.01);
        assert_eq!(c.radius_m[1], 0.04);
    }

    #[test]
    fn no_tube_thickens_past_the_limit() {
        // The pooled branch above, allowed 1.2× its radius: each internode tapers as before,
        // 1.2 r, and the rest of the tip's area is lost.
        let s = tree(&[
            (NONE, 1.0, 0.02, false),
            (0, 1.0, 0.019, false),
            (1, 1.0, 0.018, false),
            (2, 4.0, 0.005, false),
        ]);
        let c = compensate_twigs(&s, &[&[0, 1, 2, 3]], 0.0, 0.01, 1.2);
        for k in 0..3 {
            assert!((c.radius_m[k] - 1.2 * s.internodes[k].radius_m).abs() < 1e-7, "{k}");
        }
        let kept = 2.0 * 1.2 * (0.02 + 0.019 + 0.018);
        assert!((c.areas.level_m2 - kept).abs() < 1e-6);
        assert!((c.areas.capped_m2 - (c.areas.full_m2 - kept)).abs() < 1e-6);
        // A limit of 1 is no compensation; the limit never shrinks a tube.
        let c = compensate_twigs(&s, &[&[0, 1, 2, 3]], 0.0, 0.01, 1.0);
        assert!((0..3).all(|k| c.radius_m[k] == s.internodes[k].radius_m));
    }
}
