//! Hand-built plants whose figures are known.

use glam::Vec3;

use super::*;
use crate::model::skeleton::Internode;

/// Appends an internode at `parent`'s tip (the root at the origin when `None`), as its axis's
/// continuation or as its lateral branch; returns its index.
fn push(
    s: &mut Skeleton,
    parent: Option<usize>,
    lateral: bool,
    direction: Vec3,
    length_m: f32,
    radius_m: f32,
) -> usize {
    let i = s.internodes.len();
    let direction = direction.normalize();
    let mut n = Internode::seedling(length_m, radius_m);
    n.direction = direction;
    n.frame_ref = direction.any_orthonormal_vector();
    if let Some(p) = parent {
        let parent_node = &mut s.internodes[p];
        n.base_plant_m = parent_node.tip_plant_m();
        n.parent = p as u32;
        n.axis_order = parent_node.axis_order + lateral as u16;
        if lateral {
            parent_node.lateral_child = i as u32;
        } else {
            parent_node.main_child = i as u32;
        }
    }
    s.internodes.push(n);
    i
}

/// A straight axis of `count` internodes of `length_m` each, from `parent` (or the ground).
fn axis(
    s: &mut Skeleton,
    parent: Option<usize>,
    lateral: bool,
    direction: Vec3,
    count: usize,
    length_m: f32,
    radius_m: f32,
) -> Vec<usize> {
    let mut ids = vec![push(s, parent, lateral, direction, length_m, radius_m)];
    for _ in 1..count {
        ids.push(push(s, ids.last().copied(), false, direction, length_m, radius_m));
    }
    ids
}

/// `count` leaves of 0.1 m × 0.05 m (0.005 m² each) on `internode`, centred at its tip.
fn leaves_on(s: &Skeleton, internode: usize, count: usize) -> Vec<Leaf> {
    let centre_m = s.internodes[internode].tip_plant_m();
    (0..count)
        .map(|_| Leaf {
            centre_m,
            length_axis: Vec3::X,
            width_axis: Vec3::Z,
            normal: Vec3::Y,
            length_m: 0.1,
            width_m: 0.05,
            internode: internode as u32,
            colour: [255; 4],
            wind: Default::default(),
        })
        .collect()
}

fn close(a: f32, b: f32) -> bool {
    (a - b).abs() <= 1e-5 * (1.0 + b.abs())
}

#[test]
fn a_single_stem_has_its_own_diameter_even_with_a_node_at_breast_height() {
    let mut s = Skeleton::default();
    // Nodes at 0.65, 1.3, 1.95 m: only the first internode crosses (tip at 1.3 counts).
    axis(&mut s, None, false, Vec3::Y, 3, 0.65, 0.1);
    let a = measure(&s, &[], 1.0);
    assert_eq!(a.stems_at_breast_height, 1);
    assert!(close(a.dbh_m, 0.2), "{a:?}");
}

#[test]
fn two_equal_stems_add_their_basal_areas() {
    let mut s = Skeleton::default();
    let root = axis(&mut s, None, false, Vec3::Y, 1, 0.5, 0.2)[0];
    axis(&mut s, Some(root), false, Vec3::new(0.3, 1.0, 0.0), 3, 1.0, 0.1);
    axis(&mut s, Some(root), true, Vec3::new(-0.3, 1.0, 0.0), 3, 1.0, 0.1);
    let a = measure(&s, &[], 1.0);
    assert_eq!(a.stems_at_breast_height, 2);
    assert!(close(a.dbh_m, 2.0 * 2.0_f32.sqrt() * 0.1), "{a:?}");
}

#[test]
fn a_twig_passing_breast_height_is_not_a_stem_but_a_second_stem_is() {
    for (twig_radius_m, stems, dbh_m) in [(0.039, 1, 0.2), (0.041, 2, 2.0 * (0.01_f32 + 0.001681).sqrt())] {
        let mut s = Skeleton::default();
        let trunk = axis(&mut s, None, false, Vec3::Y, 6, 0.5, 0.1);
        // From the node at 1.0 m, steeply up through 1.3 m.
        axis(
            &mut s,
            Some(trunk[1]),
            true,
            Vec3::new(0.2, 1.0, 0.0),
            2,
            0.5,
            twig_radius_m,
        );
        let a = measure(&s, &[], 1.0);
        assert_eq!(a.stems_at_breast_height, stems, "twig {twig_radius_m}");
        assert!(close(a.dbh_m, dbh_m), "twig {twig_radius_m}: {a:?}");
    }
}

#[test]
fn a_plant_under_breast_height_has_no_diameter() {
    let mut s = Skeleton::default();
    axis(&mut s, None, false, Vec3::Y, 4, 0.3, 0.02);
    let a = measure(&s, &[], 1.0);
    assert_eq!((a.dbh_m, a.stems_at_breast_height), (0.0, 0));
}

/// A 5 m trunk (nodes every 0.5 m) with a branch at 1.0 m carrying `low_leaves`, a limb at
/// 2.0 m carrying 1000 and 2000 − `low_leaves` leaves at the top: 3000 in all.
fn trunk_with_limbs(low_leaves: usize) -> (Skeleton, Vec<Leaf>) {
    let mut s = Skeleton::default();
    let trunk = axis(&mut s, None, false, Vec3::Y, 10, 0.5, 0.1);
    let low = axis(&mut s, Some(trunk[1]), true, Vec3::X, 2, 0.5, 0.01);
    let limb = axis(&mut s, Some(trunk[3]), true, Vec3::new(1.0, 1.0, 0.0), 4, 0.5, 0.05);
    let mut leaves = leaves_on(&s, *low.last().unwrap(), low_leaves);
    leaves.extend(leaves_on(&s, *limb.last().unwrap(), 1000));
    leaves.extend(leaves_on(&s, trunk[9], 2000 - low_leaves));
    (s, leaves)
}

#[test]
fn crown_base_is_the_lowest_branch_carrying_a_thousandth_of_the_leaves() {
    // Two leaves of 3000 (0.067 %) are not a branch of substance: the limb at 2.0 m is.
    let (s, leaves) = trunk_with_limbs(2);
    assert!(close(measure(&s, &leaves, 1.0).crown_base_m, 2.0));
    // Four of 3000 (0.13 %) are.
    let (s, leaves) = trunk_with_limbs(4);
    assert!(close(measure(&s, &leaves, 1.0).crown_base_m, 1.0));
}

#[test]
fn crown_base_follows_the_stem_when_a_lateral_took_over_the_trunk() {
    // Decurrent: the trunk's own axis stops in a thin shoot at 0.3 m (1 leaf, 0.09 %); the
    // thick lateral from there is the stem, with its first limb at 2.3 m.
    let mut s = Skeleton::default();
    let root = axis(&mut s, None, false, Vec3::Y, 1, 0.3, 0.15)[0];
    let shoot = axis(&mut s, Some(root), false, Vec3::new(1.0, 0.2, 0.0), 1, 0.3, 0.01);
    let stem = axis(&mut s, Some(root), true, Vec3::Y, 8, 0.5, 0.14);
    let limb = axis(&mut s, Some(stem[3]), true, Vec3::new(-1.0, 1.0, 0.0), 3, 0.5, 0.05);
    let mut leaves = leaves_on(&s, shoot[0], 1);
    leaves.extend(leaves_on(&s, limb[2], 1000));
    leaves.extend(leaves_on(&s, stem[7], 100));
    let a = measure(&s, &leaves, 1.0);
    assert!(close(a.crown_base_m, 2.3), "{a:?}");
    assert_eq!(a.stems_at_breast_height, 1);
    assert!(close(a.dbh_m, 0.28), "{a:?}");
}

#[test]
fn a_fork_below_breast_height_is_two_stems_not_the_crown_base() {
    let mut s = Skeleton::default();
    let root = axis(&mut s, None, false, Vec3::Y, 1, 0.5, 0.2)[0];
    let left = axis(&mut s, Some(root), false, Vec3::new(0.2, 1.0, 0.0), 6, 0.5, 0.1);
    let right = axis(&mut s, Some(root), true, Vec3::new(-0.2, 1.0, 0.0), 6, 0.5, 0.1);
    let left_limb = axis(&mut s, Some(left[4]), true, Vec3::X, 2, 0.5, 0.03);
    let right_limb = axis(&mut s, Some(right[2]), true, -Vec3::X, 2, 0.5, 0.03);
    let mut leaves = leaves_on(&s, left_limb[1], 50);
    leaves.extend(leaves_on(&s, right_limb[1], 50));
    let a = measure(&s, &leaves, 1.0);
    assert_eq!(a.stems_at_breast_height, 2);
    // The right limb leaves its stem at the node 3 internodes up: 0.5 + 1.5·cos(atan 0.2).
    let expected = 0.5 + 1.5 / (1.0_f32 + 0.04).sqrt();
    assert!(close(a.crown_base_m, expected), "{a:?} vs {expected}");
}

#[test]
fn without_branches_the_crown_base_is_the_lowest_leaf() {
    let mut s = Skeleton::default();
    let trunk = axis(&mut s, None, false, Vec3::Y, 8, 0.5, 0.05);
    let mut leaves = leaves_on(&s, trunk[5], 3);
    leaves.extend(leaves_on(&s, trunk[7], 3));
    assert!(close(measure(&s, &leaves, 1.0).crown_base_m, 3.0));
    assert_eq!(measure(&s, &[], 1.0).crown_base_m, 0.0);
}

#[test]
fn hull_of_a_square_ignores_interior_and_edge_points_and_order() {
    let mut square = [
        [0.0, 0.0],
        [1.0, 1.0],
        [2.0, 0.0],
        [0.5, 1.5],
        [2.0, 2.0],
        [1.0, 0.0],
        [0.0, 2.0],
        [2.0, 2.0],
    ];
    assert_eq!(hull_area_m2(square.iter().copied()), 4.0);
    square.reverse();
    assert_eq!(hull_area_m2(square.iter().copied()), 4.0);
    // A right triangle of legs 3 and 4.
    assert_eq!(
        hull_area_m2([[0.0, 0.0], [3.0, 0.0], [0.0, 4.0], [1.0, 1.0]].into_iter()),
        6.0
    );
    assert_eq!(hull_area_m2([[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]].into_iter()), 0.0);
    assert_eq!(hull_area_m2([[0.0, 0.0], [1.0, 0.0]].into_iter()), 0.0);
}

#[test]
fn leaf_area_index_is_blade_area_over_crown_projection() {
    let mut s = Skeleton::default();
    let trunk = axis(&mut s, None, false, Vec3::Y, 4, 1.0, 0.05);
    let mut leaves = leaves_on(&s, trunk[3], 5);
    for (leaf, (x, z)) in leaves
        .iter_mut()
        .zip([(0.0, 0.0), (2.0, 0.0), (2.0, 2.0), (0.0, 2.0), (1.0, 1.0)])
    {
        leaf.centre_m = Vec3::new(x, 4.0, z);
    }
    let a = measure(&s, &leaves, 0.5);
    assert_eq!(a.leaf_count, 5);
    assert!(close(a.leaf_area_m2, 5.0 * 0.005 * 0.5), "{a:?}");
    assert!(close(a.crown_projection_m2, 4.0), "{a:?}");
    assert!(close(a.crown_lai, 0.003125), "{a:?}");
    // One leaf: no projection, no index.
    let a = measure(&s, &leaves[..1], 0.5);
    assert_eq!((a.crown_projection_m2, a.crown_lai), (0.0, 0.0));
}

#[test]
fn nothing_measures_positive_zero() {
    // A seedling under 1.3 m with no leaves: 0, printed as 0 (not the −0 of an empty float sum).
    let mut s = Skeleton::default();
    axis(&mut s, None, false, Vec3::Y, 1, 0.5, 0.01);
    let a = measure(&s, &[], 0.5);
    for v in [a.dbh_m, a.leaf_area_m2, a.crown_projection_m2, a.crown_lai] {
        assert!(v == 0.0 && v.is_sign_positive(), "{a:?}");
    }
}
