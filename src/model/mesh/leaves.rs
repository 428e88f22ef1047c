//! Leaves: placed on the metamers growth made, oriented by phyllotaxis, petiole angle and a turn
//! toward the sky, stored in one seeded shuffled order so that any prefix is a fair sample — the
//! stochastic-pruning level of detail (Cook et al. 2007).

use glam::{Quat, Vec3};
use rayon::prelude::*;

use super::CpuMesh;
use crate::model::preset::{LeafOptions, LeafPlacement};
use crate::model::seed::{Rng, Seed, Stream, hash_draw, mix64, unit_f32};
use crate::model::skeleton::{Internode, NO_NODE, Skeleton};

/// The golden angle (rad): successive leaves of a tip rosette are rolled by it.
const GOLDEN_ANGLE_RAD: f32 = 2.399_963;

/// One leaf card (a quad), in plant space.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Leaf {
    /// Centre of the blade (m): the point pruning transitions scale about.
    pub centre_m: Vec3,
    /// Unit vector from the petiole end of the blade to its tip.
    pub length_axis: Vec3,
    /// Unit vector across the blade (`normal × length_axis`).
    pub width_axis: Vec3,
    /// Unit normal of the blade's upper side.
    pub normal: Vec3,
    /// Blade length (m).
    pub length_m: f32,
    /// Blade width (m).
    pub width_m: f32,
    /// Index of the internode whose node bears the leaf (which branch it belongs to).
    pub internode: u32,
    /// The card's colour: a linear RGBA multiplier of the leaf material's base colour as
    /// normalised bytes (glTF COLOR_0); white, `[255; 4]`, without colour variation.
    pub colour: [u8; 4],
    /// The leaf's wind data: its branch's anchors, stiffness and phases and its own phase
    /// (`params.y`, the flutter reach, is set per corner by [`leaf_cards`]); all zero (it does
    /// not move) until the mesher fills it in.
    pub wind: crate::model::wind::WindVertex,
}

impl Leaf {
    /// Blade area of the card (m²).
    pub fn area_m2(&self) -> f32 {
        self.length_m * self.width_m
    }
}

/// A leaf's colour for variation `variation` (0–1) from two independent uniform draws in
/// [0, 1): every channel darker by up to `variation` (`dark`), and yellower by up to `variation`
/// (`yellow`): blue down by that fraction and green by half of it, red kept, so the hue turns
/// from green toward yellow. Quantised once, so the export and the preview use the same bytes.
pub(crate) fn leaf_colour(variation: f32, dark: f32, yellow: f32) -> [u8; 4] {
    let v = variation.clamp(0.0, 1.0);
    let value = 1.0 - v * dark;
    let y = v * yellow;
    let byte = |x: f32| (x.clamp(0.0, 1.0) * 255.0).round() as u8;
    [byte(value), byte(value * (1.0 - 0.5 * y)), byte(value * (1.0 - y)), 255]
}

/// The blade frame for a leaf leaving a twig of direction `twig` toward `side` (unit, ⊥ twig).
fn orient(twig: Vec3, side: Vec3, options: &LeafOptions, roll_rad: f32) -> (Vec3, Vec3, Vec3) {
    let (sin_a, cos_a) = options.petiole_angle_rad.sin_cos();
    let along = (twig * cos_a + side * sin_a).normalize_or(side);
    // Phyllotactic blade: upper side facing the twig's tip; turned toward the sky by light_bend.
    let phyllo = (twig - twig.dot(along) * along).normalize_or(along.any_orthonormal_vector());
    let sky = (Vec3::Y - Vec3::Y.dot(along) * along).normalize_or(phyllo);
    let normal = phyllo.lerp(sky, options.light_bend).normalize_or(sky);
    let normal = Quat::from_axis_angle(along, roll_rad) * normal;
    let normal = (normal - normal.dot(along) * along).normalize_or(sky);
    (
        along,
        normal.cross(along).normalize_or(along.any_orthonormal_vector()),
        normal,
    )
}

/// Every leaf of the plant, in the shuffled pruning order (a prefix of any length is a fair
/// sample: the order is a seeded permutation, independent of position, size or direction).
///
/// `offsets_m` moves each internode's leaves with its tube (`axes::internode_offsets_m`); an
/// internode past its end is not moved (so `&[]` places leaves on the skeleton itself).
pub fn place_leaves(skeleton: &Skeleton, offsets_m: &[Vec3], options: &LeafOptions, seed: Seed) -> Vec<Leaf> {
    if !options.enabled || skeleton.is_empty() {
        return Vec::new();
    }
    let nodes = &skeleton.internodes;
    let last_iteration = nodes.iter().map(|n| n.created_iteration as u32).max().unwrap_or(0);
    let min_iteration = (last_iteration + 1).saturating_sub(options.max_age_iterations);
    let make = |node: &Internode, index: usize, offset_m: Vec3, side: Vec3, id: u64| {
        let bits = hash_draw(seed, Stream::Leaves, id);
        let size = 1.0 + options.size_variation * (2.0 * unit_f32(bits) - 1.0);
        let roll = options.roll_jitter_rad * (2.0 * unit_f32(mix64(bits)) - 1.0);
        // Two more draws from the same counter: the colour's darkness and yellowness.
        let (dark_bits, yellow_bits) = (mix64(mix64(bits)), mix64(mix64(mix64(bits))));
        let colour = leaf_colour(options.colour_variation, unit_f32(dark_bits), unit_f32(yellow_bits));
        let (along, across, normal) = orient(node.direction, side, options, roll);
        let length_m = options.length_m * size;
        let start = node.tip_plant_m() + offset_m + along * options.petiole_length_m;
        Leaf {
            centre_m: start + along * (0.5 * length_m),
            length_axis: along,
            width_axis: across,
            normal,
            length_m,
            width_m: length_m * options.width_ratio,
            internode: index as u32,
            colour,
            wind: Default::default(),
        }
    };
    // Per node: how many leaves and the roll between them. Leaf k of internode i draws its
    // randomness from id i·256 + k (k < 256), so results do not depend on thread count.
    let (count, roll_step) = match options.placement {
        LeafPlacement::PerNode => (
            options.per_node.max(1),
            std::f32::consts::TAU / options.per_node.max(1) as f32,
        ),
        LeafPlacement::TipClusters => (options.cluster_size.min(256), GOLDEN_ANGLE_RAD),
    };
    let mut leaves: Vec<Leaf> = nodes
        .par_iter()
        .enumerate()
        .flat_map_iter(|(i, n)| {
            let young = n.created_iteration as u32 >= min_iteration && n.radius_m <= options.max_branch_radius_m;
            // A shoot tip has no child at all (not a fork whose terminal bud died).
            let at_tip =
                options.placement == LeafPlacement::PerNode || (n.main_child == NO_NODE && n.lateral_child == NO_NODE);
            let k_max = if young && at_tip { count } else { 0 };
            let offset_m = offsets_m.get(i).copied().unwrap_or(Vec3::ZERO);
            (0..k_max).map(move |k| {
                let side = Quat::from_axis_angle(n.direction, roll_step * k as f32) * n.frame_ref;
                make(n, i, offset_m, side, (i as u64) << 8 | k as u64)
            })
        })
        .collect();
    shuffle(&mut leaves, seed);
    leaves
}

/// Fisher–Yates with the seed's leaf-order stream.
fn shuffle<T>(items: &mut [T], seed: Seed) {
    let mut rng = Rng::new(seed, Stream::LeafOrder);
    for i in (1..items.len()).rev() {
        let j = (rng.next_u64() % (i as u64 + 1)) as usize;
        items.swap(i, j);
    }
}

/// Mean of the leaf centres: the crown centre that outward normals point away from.
pub(crate) fn crown_centre(leaves: &[Leaf]) -> Vec3 {
    if leaves.is_empty() {
        return Vec3::ZERO;
    }
    let sum: glam::DVec3 = leaves.iter().map(|l| l.centre_m.as_dvec3()).sum();
    (sum / leaves.len() as f64).as_vec3()
}

/// Cards for the first `kept` leaves, each side scaled by `side_scale` about its centre.
///
/// `outward_normals` bends the shading normals (one per card) from the blade normal toward the
/// direction away from `crown_centre`; blades are first flipped to face outward so front face,
/// winding and normals agree. Winding is counter-clockwise seen from the normal side.
pub fn leaf_cards(leaves: &[Leaf], kept: usize, side_scale: f32, outward_normals: f32, crown_centre: Vec3) -> CpuMesh {
    cards(leaves, kept, side_scale, outward_normals, crown_centre, true)
}

/// [`leaf_cards`], with the wind data of each corner only when `with_wind`.
pub(crate) fn cards(
    leaves: &[Leaf],
    kept: usize,
    side_scale: f32,
    outward_normals: f32,
    crown_centre: Vec3,
    with_wind: bool,
) -> CpuMesh {
    let kept = kept.min(leaves.len());
    type Corners = [[f32; 3]; 4];
    let (positions, normals): (Vec<Corners>, Vec<Corners>) = leaves[..kept]
        .par_iter()
        .map(|leaf| {
            let out = (leaf.centre_m - crown_centre).normalize_or(Vec3::Y);
            let (normal, across) = if outward_normals > 0.0 && leaf.normal.dot(out) < 0.0 {
                (-leaf.normal, -leaf.width_axis)
            } else {
                (leaf.normal, leaf.width_axis)
            };
            // One bent normal per card: across a blade the outward direction barely changes.
            let bent = normal.lerp(out, outward_normals).normalize_or(normal).to_array();
            let c = leaf.centre_m;
            // A blade narrower than a few f32 steps at its position would have zero area: keep
            // it just wide enough to exist (it is far below a pixel anyway).
            let min_side = 16.0 * f32::EPSILON * c.abs().max_element().max(1.0);
            let half_l = leaf.length_axis * (0.5 * (leaf.length_m * side_scale).max(min_side));
            let half_w = across * (0.5 * (leaf.width_m * side_scale).max(min_side));
            let corners = [
                c - half_l + half_w,
                c - half_l - half_w,
                c + half_l - half_w,
                c + half_l + half_w,
            ];
            (corners.map(|p| p.to_array()), [bent; 4])
        })
        .unzip();
    // The petiole corners are attached (no flutter); the tip corners reach the blade's length.
    let mut wind = crate::model::wind::WindStreams::default();
    if with_wind {
        wind.reserve(4 * kept);
        for (leaf, corners) in leaves[..kept].iter().zip(&positions) {
            let reach_m = Vec3::from(corners[2]).distance(Vec3::from(corners[1]));
            let mut v = leaf.wind;
            v.params[1] = 0.0;
            wind.push_repeated(v, 2);
            v.params[1] = reach_m;
            wind.push_repeated(v, 2);
        }
    }
    // Upper-left of the image is the blade tip's left side: v = 1 at the petiole.
    const UVS: [[f32; 2]; 4] = [[0.0, 1.0], [1.0, 1.0], [1.0, 0.0], [0.0, 0.0]];
    CpuMesh {
        positions: positions.into_flattened(),
        normals: normals.into_flattened(),
        tangents: Vec::new(),
        uvs: UVS.repeat(kept),
        // Each card's four corners in its leaf's colour; none when every leaf is plain (no
        // `colour_variation`), so those files keep their bytes.
        colours: if leaves[..kept].iter().any(|l| l.colour != [255; 4]) {
            leaves[..kept].iter().flat_map(|l| [l.colour; 4]).collect()
        } else {
            Vec::new()
        },
        indices: (0..kept as u32)
            .flat_map(|i| {
                let b = 4 * i;
                [b, b + 1, b + 2, b, b + 2, b + 3]
            })
            .collect(),
        wind,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blade_frame_is_orthonormal_and_faces_up_with_full_bend() {
        let o = LeafOptions {
            light_bend: 1.0,
            ..Default::default()
        };
        let (along, across, normal) = orient(Vec3::Y, Vec3::X, &o, 0.0);
        for v in [along, across, normal] {
            assert!((v.length() - 1.0).abs() < 1e-5);
        }
        assert!(along.dot(across).abs() < 1e-5 && along.dot(normal).abs() < 1e-5);
        assert!(normal.y > 0.5, "{normal}");
        // Straight down a vertical twig the sky direction is undefined: still finite.
        let (a, b, c) = orient(
            -Vec3::Y,
            Vec3::X,
            &LeafOptions {
                petiole_angle_rad: 0.0,
                ..o
            },
            0.0,
        );
        assert!(a.is_finite() && b.is_finite() && c.is_finite());
    }

    #[test]
    fn cards_wind_toward_their_normals() {
        let (along, across, normal) = orient(Vec3::Y, Vec3::X, &LeafOptions::default(), 0.2);
        let leaf = Leaf {
            centre_m: Vec3::new(0.3, 1.0, 0.0),
            length_axis: along,
            width_axis: across,
            normal,
            length_m: 0.1,
            width_m: 0.05,
            internode: 0,
            colour: [255; 4],
            wind: Default::default(),
        };
        let m = leaf_cards(&[leaf], 1, 1.0, 0.0, Vec3::ZERO);
        assert_eq!(m.sanity_check(), Ok(()));
        for t in m.indices.chunks(3) {
            let [a, b, c] = [0, 1, 2].map(|k| Vec3::from(m.positions[t[k] as usize]));
            assert!((b - a).cross(c - a).normalize().dot(normal) > 0.999);
        }
        assert!((m.area_m2() - 0.005).abs() < 1e-7);
    }

    #[test]
    fn colour_variation_darkens_and_yellows_within_its_bounds() {
        assert_eq!(leaf_colour(0.0, 0.9, 0.9), [255; 4]);
        // The extremes at 0.15: 15% darker (0.85 → 217); 15% less blue, 7.5% less green.
        assert_eq!(leaf_colour(0.15, 1.0, 0.0), [217, 217, 217, 255]);
        assert_eq!(leaf_colour(0.15, 0.0, 1.0), [255, 236, 217, 255]);
        assert_eq!(leaf_colour(0.15, 1.0, 1.0), [217, 200, 184, 255]);
    }

    #[test]
    fn leaves_vary_in_colour_independently_and_only_when_asked() {
        let mut skeleton = Skeleton::default();
        for i in 0..400u32 {
            let mut n = Internode::seedling(0.1, 0.001);
            n.base_plant_m = Vec3::new(i as f32, 0.0, 0.0);
            skeleton.internodes.push(n);
        }
        let plain = place_leaves(&skeleton, &[], &LeafOptions::default(), Seed(5));
        assert_eq!(plain.len(), 400);
        assert!(plain.iter().all(|l| l.colour == [255; 4]));
        let options = LeafOptions {
            colour_variation: 0.15,
            ..Default::default()
        };
        let varied = place_leaves(&skeleton, &[], &options, Seed(5));
        // The same leaves in the same order, only their colours differ.
        for (a, b) in plain.iter().zip(&varied) {
            assert_eq!(Leaf { colour: b.colour, ..*a }, *b);
        }
        let value: Vec<f64> = varied.iter().map(|l| l.colour[0] as f64 / 255.0).collect();
        let yellow: Vec<f64> = varied
            .iter()
            .map(|l| 1.0 - l.colour[2] as f64 / l.colour[0] as f64)
            .collect();
        let mean = |x: &[f64]| x.iter().sum::<f64>() / x.len() as f64;
        // Uniform over 0.85–1 and 0–0.15: means near 0.925 and 0.075, both ranges used.
        assert!((mean(&value) - 0.925).abs() < 0.01, "{}", mean(&value));
        assert!((mean(&yellow) - 0.075).abs() < 0.01, "{}", mean(&yellow));
        assert!(value.iter().all(|&v| v >= 0.849) && value.iter().any(|&v| v < 0.86));
        assert!(yellow.iter().all(|&y| y <= 0.151) && yellow.iter().any(|&y| y > 0.14));
        // Independent draws: darkness says nothing about yellowness.
        let (mv, my) = (mean(&value), mean(&yellow));
        let cov: f64 = value.iter().zip(&yellow).map(|(v, y)| (v - mv) * (y - my)).sum();
        let var = |x: &[f64], m: f64| x.iter().map(|v| (v - m) * (v - m)).sum::<f64>();
        let r = cov / (var(&value, mv) * var(&yellow, my)).sqrt();
        assert!(r.abs() < 0.15, "darkness and yellowness correlate: {r}");
    }
}
