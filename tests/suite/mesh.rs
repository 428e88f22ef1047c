//! Meshes of every preset: sane at every level, tubes without cracks and with closed seams,
//! leaf area kept by pruning, an unbiased pruning order, MikkTSpace-compatible tangents.

use crate::support;

use std::collections::HashMap;

use glam::Vec3;
use support::{all_presets, grown, preset, small_preset};
use sylva::model::lod::ViewSpec;
use sylva::model::lod::twigs::{compensate_twigs, subtree_areas_m2};
use sylva::model::mesh::CpuMesh;
use sylva::model::mesh::axes::decompose;
use sylva::model::mesh::branches::{TubeParams, build_branches};
use sylva::model::mesh::plant::{PlantMesh, build_plant_mesh, level_branches};
use sylva::model::preset::Preset;
use sylva::model::seed::Seed;

fn mesh_of(p: &Preset, seed: u64, view: Option<ViewSpec>) -> PlantMesh {
    build_plant_mesh(&grown(p, seed).skeleton, p, Seed(seed), view)
}

/// The preset's full-detail tubes (its own tolerance, no twig cut).
fn params(p: &Preset) -> TubeParams {
    let level = sylva::model::lod::lod_chain(1.0, &p.geometry, &p.lod, None)[0];
    assert!(level.full_detail && level.cut_radius_m == 0.0 && p.geometry.cap_tips);
    TubeParams::for_level(&p.geometry, &level)
}

#[test]
fn every_preset_and_level_is_sane() {
    for (path, p) in all_presets() {
        let plant = mesh_of(&p, p.seed, None);
        assert_eq!(plant.lods.len(), p.lod.levels as usize);
        plant
            .sanity_check()
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        for lod in &plant.lods {
            let ctx = format!("{} LOD{}", path.display(), lod.level.index);
            assert!(lod.bark.triangle_count() > 0, "{ctx}: no bark");
            assert_eq!(lod.leaves.triangle_count(), 2 * lod.leaves_kept, "{ctx}");
        }
        let tris = plant.triangles_per_lod();
        assert!(tris.windows(2).all(|w| w[1] <= w[0]), "{}: {tris:?}", path.display());
        assert!(
            tris[tris.len() - 1] * 4 < tris[0],
            "{}: coarsest level barely smaller: {tris:?}",
            path.display()
        );
    }
}

/// Boundary edges of the welded bark mesh (seam duplicates mapped to the ring's first vertex).
fn open_edges(mesh: &CpuMesh, rings: &[sylva::model::mesh::branches::RingSpan]) -> usize {
    let mut weld: Vec<u32> = (0..mesh.vertex_count() as u32).collect();
    for r in rings {
        weld[(r.first_vertex + r.sides) as usize] = r.first_vertex;
    }
    let mut edges: HashMap<(u32, u32), i32> = HashMap::new();
    for t in mesh.indices.chunks(3) {
        for e in 0..3 {
            let (a, b) = (weld[t[e] as usize], weld[t[(e + 1) % 3] as usize]);
            *edges.entry((a.min(b), a.max(b))).or_default() += 1;
        }
    }
    assert!(
        edges.values().all(|&k| k <= 2),
        "an edge shared by more than two triangles"
    );
    edges.values().filter(|&&k| k == 1).count()
}

#[test]
fn tubes_have_no_cracks_and_closed_seams() {
    for stem in ["oak", "weeping", "topiary"] {
        let p = preset(stem);
        let skel = grown(&p, p.seed).skeleton;
        let axes = decompose(&skel);
        let branches = build_branches(&skel, &axes, &params(&p));
        let m = &branches.mesh;
        for r in &branches.rings {
            let (a, b) = (r.first_vertex as usize, (r.first_vertex + r.sides) as usize);
            let gap = Vec3::from(m.positions[a]).distance(Vec3::from(m.positions[b]));
            assert!(
                gap < 1e-5 * (1.0 + Vec3::from(m.positions[a]).length()),
                "{stem}: seam gap {gap}"
            );
            assert!(Vec3::from(m.normals[a]).dot(Vec3::from(m.normals[b])) > 0.9999);
            let du = m.uvs[b][0] - m.uvs[a][0];
            assert!(
                du >= 1.0 && du.fract() == 0.0,
                "{stem}: seam u jumps by {du}, not whole tiles"
            );
            assert_eq!(m.uvs[a][1], m.uvs[b][1]);
        }
        // With tips capped, the only open edges are the first rings of the axes (inside parents).
        let expected: u32 = branches.rings.iter().filter(|r| r.starts_axis).map(|r| r.sides).sum();
        assert_eq!(
            open_edges(m, &branches.rings),
            expected as usize,
            "{stem}: a crack along a tube"
        );
    }
}

#[test]
fn seams_sit_on_the_underside() {
    let p = preset("oak");
    let skel = grown(&p, p.seed).skeleton;
    let axes = decompose(&skel);
    let branches = build_branches(&skel, &axes, &params(&p));
    let m = &branches.mesh;
    // The first ring of every clearly sloping axis has its seam vertex pointing down.
    let mut checked = 0;
    for r in branches.rings.iter().filter(|r| r.starts_axis) {
        let n = Vec3::from(m.normals[r.first_vertex as usize]);
        let ring_normals: Vec<Vec3> = (0..r.sides)
            .map(|q| Vec3::from(m.normals[(r.first_vertex + q) as usize]))
            .collect();
        let lowest = ring_normals.iter().map(|v| v.y).fold(f32::INFINITY, f32::min);
        let spread = ring_normals.iter().map(|v| v.y).fold(f32::NEG_INFINITY, f32::max) - lowest;
        if spread > 0.5 {
            checked += 1;
            assert!(
                n.y <= lowest + 1e-4,
                "seam normal {n} is not the ring's lowest ({lowest})"
            );
        }
    }
    assert!(checked > 100, "only {checked} sloping axes");
}

#[test]
fn pruned_levels_keep_the_leaf_area() {
    for (path, p) in all_presets() {
        let plant = mesh_of(&p, p.seed, None);
        let full = plant.lods[0].leaves.area_m2();
        assert!(full > 0.0, "{}: no leaves", path.display());
        for lod in &plant.lods[1..] {
            let a = lod.leaves.area_m2();
            assert!(lod.leaves_kept < plant.leaves.len());
            assert!(
                (a / full - 1.0).abs() < 0.02,
                "{} LOD{}: leaf area {a:.3} m² vs full {full:.3} m²",
                path.display(),
                lod.level.index
            );
        }
    }
}

#[test]
fn a_level_as_exported_draws_exactly_the_exported_cards() {
    // What the error-budget fit renders must be the exported level itself: its kept leaves,
    // grown by its side scale, card for card.
    let p = preset("oak");
    // The chain for every size (its pruned levels) and the one for a far view, whose level 0
    // is what the fit measures.
    let far = ViewSpec {
        distance_m: 60.0,
        screen_height_px: 720.0,
        fov_y_rad: 0.8,
    };
    let chains = [(mesh_of(&p, p.seed, None), 1), (mesh_of(&p, p.seed, Some(far)), 0)];
    assert!(
        chains[1].0.lods[0].leaf_side_scale > 1.0,
        "the far view's first level is pruned"
    );
    for (plant, first) in &chains {
        for k in *first..plant.lods.len() {
            let level = &plant.lods[k];
            let alone = plant.level_as_exported(k);
            assert_eq!(alone.lods.len(), 1);
            assert_eq!(alone.lods[0].bark, level.bark);
            assert_eq!(alone.leaves.len(), level.leaves_kept);
            let cards = sylva::model::mesh::leaves::leaf_cards(
                &alone.leaves,
                alone.leaves.len(),
                1.0,
                p.leaves.outward_normals,
                alone.crown_centre_m,
            );
            assert_eq!(cards.positions.len(), level.leaves.positions.len());
            let worst = cards
                .positions
                .iter()
                .zip(&level.leaves.positions)
                .map(|(a, b)| (Vec3::from(*a) - Vec3::from(*b)).length())
                .fold(0.0f32, f32::max);
            assert!(worst < 1e-5, "LOD{k}: cards differ by {worst} m");
            assert_eq!(cards.normals, level.leaves.normals);
        }
        // Past the last level: nothing, not a panic.
        assert!(plant.level_as_exported(99).leaves.is_empty());
    }
}

/// Pearson correlation.
fn correlation(x: &[f64], y: &[f64]) -> f64 {
    let n = x.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let cov: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let vx: f64 = x.iter().map(|a| (a - mx).powi(2)).sum();
    let vy: f64 = y.iter().map(|b| (b - my).powi(2)).sum();
    cov / (vx * vy).sqrt()
}

#[test]
fn pruning_order_does_not_follow_position_size_or_direction() {
    let p = preset("oak");
    let plant = mesh_of(&p, p.seed, None);
    let n = plant.leaves.len();
    assert!(n > 10_000, "{n} leaves");
    let rank: Vec<f64> = (0..n).map(|i| i as f64).collect();
    let measures: [(&str, Vec<f64>); 5] = [
        ("height", plant.leaves.iter().map(|l| l.centre_m.y as f64).collect()),
        ("x", plant.leaves.iter().map(|l| l.centre_m.x as f64).collect()),
        (
            "distance from the crown centre",
            plant
                .leaves
                .iter()
                .map(|l| (l.centre_m - plant.crown_centre_m).length() as f64)
                .collect(),
        ),
        ("size", plant.leaves.iter().map(|l| l.length_m as f64).collect()),
        ("normal y", plant.leaves.iter().map(|l| l.normal.y as f64).collect()),
    ];
    // 1/√n ≈ 0.007: 0.04 is over five standard deviations.
    for (what, v) in measures {
        let r = correlation(&rank, &v);
        assert!(r.abs() < 0.04, "rank correlates with {what}: r = {r}");
    }
    // And a prefix covers the crown like the whole does: its bounds reach 90 % of the full extent.
    let extent = |ls: &[sylva::model::mesh::leaves::Leaf]| {
        let (lo, hi) = ls.iter().fold((Vec3::INFINITY, Vec3::NEG_INFINITY), |(lo, hi), l| {
            (lo.min(l.centre_m), hi.max(l.centre_m))
        });
        hi - lo
    };
    let (all, prefix) = (extent(&plant.leaves), extent(&plant.leaves[..n / 16]));
    assert!(prefix.cmpge(all * 0.9).all(), "prefix extent {prefix} vs {all}");
}

#[test]
fn a_far_view_leaves_out_what_does_not_show() {
    let p = preset("oak");
    let full = mesh_of(&p, p.seed, None);
    let view = ViewSpec {
        distance_m: 150.0,
        screen_height_px: 1080.0,
        fov_y_rad: 45f32.to_radians(),
    };
    let far = mesh_of(&p, p.seed, Some(view));
    let top = &far.lods[0];
    assert!(!top.level.full_detail);
    assert!(
        top.triangle_count() * 4 < full.lods[0].triangle_count(),
        "{} vs {}",
        top.triangle_count(),
        full.lods[0].triangle_count()
    );
    assert!(top.axes_dropped > 0 && top.leaves_kept < far.leaves.len());
    assert!(far.left_out()[0].contains("left out"), "{:?}", far.left_out());
    // Area is still kept at the far view.
    let ratio = top.leaves.area_m2() / full.lods[0].leaves.area_m2();
    assert!((ratio - 1.0).abs() < 0.02, "{ratio}");
}

struct Mikk<'a> {
    mesh: &'a CpuMesh,
    out: Vec<[f32; 4]>,
}

impl mikktspace::Geometry for Mikk<'_> {
    fn num_faces(&self) -> usize {
        self.mesh.triangle_count()
    }
    fn num_vertices_of_face(&self, _: usize) -> usize {
        3
    }
    fn position(&self, f: usize, v: usize) -> [f32; 3] {
        self.mesh.positions[self.mesh.indices[3 * f + v] as usize]
    }
    fn normal(&self, f: usize, v: usize) -> [f32; 3] {
        self.mesh.normals[self.mesh.indices[3 * f + v] as usize]
    }
    fn tex_coord(&self, f: usize, v: usize) -> [f32; 2] {
        // MikkTSpace in OpenGL's convention (v up the image), as the normal map is authored.
        let uv = self.mesh.uvs[self.mesh.indices[3 * f + v] as usize];
        [uv[0], 1.0 - uv[1]]
    }
    fn set_tangent_encoded(&mut self, t: [f32; 4], f: usize, v: usize) {
        let i = self.mesh.indices[3 * f + v] as usize;
        self.out[i] = t;
    }
}

#[test]
fn tangents_agree_with_mikktspace() {
    let mut p = small_preset(12);
    // Cap fans share the last ring's vertices, and MikkTSpace averages the fan's skewed UV
    // gradients into them; the tube itself is what the bark map needs to match.
    p.geometry.cap_tips = false;
    let plant = mesh_of(&p, 5, None);
    let bark = &plant.lods[0].bark;
    let mut m = Mikk {
        mesh: bark,
        out: vec![[0.0; 4]; bark.vertex_count()],
    };
    assert!(mikktspace::generate_tangents(&mut m));
    let (mut close, mut total) = (0, 0);
    for (ours, mikk) in bark.tangents.iter().zip(&m.out) {
        if mikk[..3] == [0.0; 3] {
            continue; // a vertex only the cap uses
        }
        total += 1;
        assert_eq!(ours[3], mikk[3], "bitangent sign differs");
        let cos = Vec3::from_slice(&ours[..3]).dot(Vec3::from_slice(&mikk[..3]).normalize());
        if cos > 0.995 {
            close += 1;
        }
    }
    assert!(
        close as f64 > 0.99 * total as f64,
        "{close} of {total} tangents within 6° of MikkTSpace"
    );
}

#[test]
fn extremes_stay_sane() {
    let mut cases: Vec<(&str, Preset)> = Vec::new();
    let base = small_preset(10);
    let mut p = base.clone();
    p.geometry.chord_tolerance_m = 1e-5; // tolerance → 0: every sample a ring, sides at the cap
    cases.push(("tolerance 1e-5", p));
    let mut p = base.clone();
    p.geometry.chord_tolerance_m = 1.0; // coarser than the tree
    cases.push(("tolerance 1", p));
    let mut p = base.clone();
    p.pipe.tip_radius_m = 1e-6; // twigs far below f32 resolution at their position
    p.growth.origin_world_m = [1e6, 0.0, 1e6];
    cases.push(("hair-thin twigs", p));
    let mut p = base.clone();
    p.growth.iterations = 0; // the seedling alone
    cases.push(("seedling", p));
    let mut p = base.clone();
    p.leaves.enabled = false;
    cases.push(("no leaves", p));
    let mut p = base.clone();
    // The smallest blade the ranges allow, high up: 1e-4 m × 0.01, shrunk by 0.9.
    p.leaves.length_m = 1e-4;
    p.leaves.width_ratio = 0.01;
    p.leaves.size_variation = 0.9;
    p.growth.origin_world_m = [0.0, 0.0, 0.0];
    p.growth.internode_length_m = 2.0;
    p.environment.shadow.voxel_size_m = 2.0;
    cases.push(("microscopic leaves on a tall tree", p));
    let mut p = base.clone();
    p.lod.levels = 8;
    p.lod.min_kept_fraction = 0.001;
    cases.push(("eight levels", p));
    let mut p = base;
    p.geometry.min_sides = 64;
    p.geometry.max_sides = 256;
    p.geometry.samples_per_internode = 16;
    cases.push(("dense rings", p));
    for (what, p) in cases {
        mesh_of(&p, 1, None)
            .sanity_check()
            .unwrap_or_else(|e| panic!("{what}: {e}"));
    }
    // Far past the plant: the coarsest settings, still sane, never NaN.
    let p = small_preset(10);
    for distance_m in [1e-3, 1e7] {
        let view = ViewSpec {
            distance_m,
            screen_height_px: 1.0,
            fov_y_rad: 0.01,
        };
        mesh_of(&p, 1, Some(view))
            .sanity_check()
            .unwrap_or_else(|e| panic!("{distance_m} m: {e}"));
    }
    // The LOD knobs the error-budget fit turns, at both ends of their documented ranges, for a
    // near and a far view: valid presets, sane meshes, λ in (0, 1].
    type Set = fn(&mut Preset, f32);
    let knobs: [(&str, Set, [f32; 2]); 4] = [
        (
            "lod.full_detail_height_px",
            |p, v| p.lod.full_detail_height_px = v,
            [1.0, 100_000.0],
        ),
        ("lod.tolerance_px", |p, v| p.lod.tolerance_px = v, [0.01, 100.0]),
        ("lod.twig_cut_px", |p, v| p.lod.twig_cut_px = v, [0.0, 100.0]),
        (
            "lod.half_leaves_size_ratio",
            |p, v| p.lod.half_leaves_size_ratio = v,
            [0.05, 0.9],
        ),
    ];
    let g = grown(&p, 1);
    for (name, set, ends) in knobs {
        for v in ends {
            let mut q = p.clone();
            set(&mut q, v);
            assert!(
                sylva::model::preset::validate(&q).is_empty(),
                "{name} = {v} is in range"
            );
            for distance_m in [2.0, 500.0] {
                let view = ViewSpec {
                    distance_m,
                    screen_height_px: 720.0,
                    fov_y_rad: 0.8,
                };
                let m = build_plant_mesh(&g.skeleton, &q, Seed(1), Some(view));
                m.sanity_check()
                    .unwrap_or_else(|e| panic!("{name} = {v} at {distance_m} m: {e}"));
                for l in &m.lods {
                    let lambda = l.level.kept_fraction;
                    assert!(lambda > 0.0 && lambda <= 1.0, "{name} = {v}: λ {lambda}");
                    assert!(l.leaf_side_scale.is_finite() && l.leaf_side_scale >= 1.0);
                }
            }
        }
    }
}

#[test]
fn meshing_is_deterministic_across_thread_counts() {
    let p = preset("birch");
    let a = mesh_of(&p, 4, None);
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    let b = pool.install(|| mesh_of(&p, 4, None));
    assert!(a == b);
}

#[test]
fn tip_clusters_sit_at_shoot_tips_only() {
    let mut p = small_preset(12);
    p.leaves.placement = sylva::model::preset::LeafPlacement::TipClusters;
    p.leaves.cluster_size = 5;
    p.leaves.petiole_length_m = 0.0;
    p.leaves.max_age_iterations = 10_000;
    p.leaves.max_branch_radius_m = 10.0;
    let skel = grown(&p, 2).skeleton;
    // On the skeleton itself (no offsets): leaves at its tips.
    let leaves = sylva::model::mesh::leaves::place_leaves(&skel, &[], &p.leaves, Seed(2));
    let tips: Vec<Vec3> = skel
        .internodes
        .iter()
        .filter(|n| {
            n.main_child == sylva::model::skeleton::NO_NODE && n.lateral_child == sylva::model::skeleton::NO_NODE
        })
        .map(|n| n.tip_plant_m())
        .collect();
    assert_eq!(leaves.len(), 5 * tips.len());
    for l in &leaves {
        // The blade starts at a tip: its centre is half a blade from one.
        let base = l.centre_m - l.length_axis * (0.5 * l.length_m);
        assert!(tips.iter().any(|t| t.distance(base) < 1e-4), "leaf not at a tip");
    }
}

/// A ring's centre, unit normal (Newell's, along the tube's tangent) and mean radius.
fn ring_shape(m: &CpuMesh, r: &sylva::model::mesh::branches::RingSpan) -> (Vec3, Vec3, f32) {
    let p: Vec<Vec3> = (0..r.sides)
        .map(|q| Vec3::from(m.positions[(r.first_vertex + q) as usize]))
        .collect();
    let c = p.iter().sum::<Vec3>() / r.sides as f32;
    let n = (0..p.len())
        .map(|k| (p[k] - c).cross(p[(k + 1) % p.len()] - c))
        .sum::<Vec3>()
        .normalize();
    let radius = p.iter().map(|v| v.distance(c)).sum::<f32>() / r.sides as f32;
    (c, n, radius)
}

#[test]
fn laterals_leave_their_parents_surface_at_every_level() {
    for stem in ["oak", "columnar", "conifer"] {
        let p = preset(stem);
        let skel = grown(&p, p.seed).skeleton;
        let axes = decompose(&skel);
        let levels: Vec<_> = build_plant_mesh(&skel, &p, Seed(p.seed), None)
            .lods
            .iter()
            .map(|l| l.level)
            .collect();
        assert_eq!(levels.len(), 4);
        for level in levels {
            // The tubes as the level sweeps them (thickened, with twig area compensation).
            let swept = level_branches(&skel, &axes, &p, &level, false);
            let (b, axes) = (&swept.branches, &swept.axes);
            let m = &b.mesh;
            // Each axis's rings as (centre, radius, sides), in order.
            let mut rings_of_axis: HashMap<u32, Vec<(Vec3, f32, u32)>> = HashMap::new();
            for r in &b.rings {
                let (c, _, radius) = ring_shape(m, r);
                rings_of_axis.entry(r.axis).or_default().push((c, radius, r.sides));
            }
            let (mut laterals, mut touching) = (0usize, 0usize);
            for r in b.rings.iter().filter(|r| r.starts_axis && r.axis != 0) {
                let parent = axes[r.axis as usize].parent_axis.unwrap();
                let line = rings_of_axis
                    .get(&parent)
                    .unwrap_or_else(|| panic!("{stem}: axis {} kept, parent not", r.axis));
                // How far each vertex of the lateral's first ring lies outside the parent's
                // surface: distance to the parent's centre line (ring to ring) less its radius
                // there; and whether it lies past the parent's last ring (floating off a cut tube).
                let (mut out, mut past_end, mut sagitta, mut parent_radius) =
                    (f32::NEG_INFINITY, false, 0.0f32, 0.0f32);
                for q in 0..r.sides {
                    let v = Vec3::from(m.positions[(r.first_vertex + q) as usize]);
                    let mut best = (f32::INFINITY, 0.0f32, false, 0.0f32);
                    for (k, w) in line.windows(2).enumerate() {
                        let (a, ab) = (w[0].0, w[1].0 - w[0].0);
                        let t = ((v - a).dot(ab) / ab.length_squared().max(1e-30)).clamp(0.0, 1.0);
                        let d = (a + ab * t).distance(v);
                        let radius = w[0].1 + (w[1].1 - w[0].1) * t;
                        if d - radius < best.0 - best.1 || best.0.is_infinite() {
                            let sag = radius * (1.0 - (std::f32::consts::PI / w[0].2.min(w[1].2) as f32).cos());
                            best = (d, radius, k + 2 == line.len() && t >= 1.0, sag);
                        }
                    }
                    if best.0 - best.1 > out {
                        (out, past_end, sagitta, parent_radius) = (best.0 - best.1, best.2, best.3, best.1);
                    }
                }
                let slack = sagitta + level.chord_tolerance_m;
                // Outside by no more than the parent polygon's sagitta (its flats lie that far
                // inside its circle) and the ring-to-ring tolerance.
                assert!(
                    out <= slack + 1e-4 && !past_end,
                    "{stem} LOD{}: axis {} pokes {out} m out of its parent (sagitta {sagitta}; past its end: {past_end})",
                    level.index,
                    r.axis
                );
                // Only a lateral with room to move tells a touching ring from one left on its
                // parent's centre line.
                if parent_radius - ring_shape(m, r).2 < 2.0 * slack {
                    continue;
                }
                laterals += 1;
                // Touching: as close to the wall as the same two tolerances allow. (A lateral
                // started on its parent's centre line lies a parent radius less its own inside.)
                if out >= -slack {
                    touching += 1;
                }
            }
            if level.index == 0 {
                assert!(laterals > 10, "{stem}: only {laterals} laterals with room to move");
            }
            assert!(
                touching * 20 >= laterals * 19,
                "{stem} LOD{}: only {touching} of {laterals} laterals touch their parent's wall",
                level.index
            );
        }
    }
}

/// The largest twist of any tube of the preset's finest level: each ring's seam direction
/// against the previous ring's carried onto it by the minimal arc (a tube with no roll keeps it
/// exactly), summed along the tube (rad); and the same on the trunk alone.
fn largest_roll_rad(p: &Preset) -> (f32, f32) {
    let skel = grown(p, p.seed).skeleton;
    let axes = decompose(&skel);
    let b = build_branches(&skel, &axes, &params(p));
    let m = &b.mesh;
    let mut roll_of_axis: HashMap<u32, f32> = HashMap::new();
    for w in b.rings.windows(2).filter(|w| w[0].axis == w[1].axis) {
        let [(c0, n0, _), (c1, n1, _)] = [ring_shape(m, &w[0]), ring_shape(m, &w[1])];
        let seam = |r: &sylva::model::mesh::branches::RingSpan, c: Vec3, n: Vec3| {
            let d = Vec3::from(m.positions[r.first_vertex as usize]) - c;
            (d - d.dot(n) * n).normalize()
        };
        let carried = glam::Quat::from_rotation_arc(n0, n1) * seam(&w[0], c0, n0);
        let s1 = seam(&w[1], c1, n1);
        let roll = carried.cross(s1).dot(n1).atan2(carried.dot(s1));
        *roll_of_axis.entry(w[0].axis).or_default() += roll.abs();
    }
    let trunk = roll_of_axis.get(&0).copied().unwrap_or(0.0);
    (roll_of_axis.values().copied().fold(0.0, f32::max), trunk)
}

#[test]
fn tubes_do_not_twist() {
    for stem in ["oak", "birch", "conifer"] {
        let (any, trunk) = largest_roll_rad(&preset(stem));
        assert!(
            trunk < 0.3 && any < 0.4,
            "{stem}: tubes roll by {any} rad, the trunk by {trunk}"
        );
    }
}

/// Twig area compensation on the fixture oak, every coarser level of the chain and of a far
/// view: no radius shrinks or grows past its parent's (unless it already was thicker), every kept
/// subtree holds at most its full-detail projected bark area, exactly that (to f32 precision)
/// where no pooling or cap changed a radius inside it, and the whole plant exactly that less what
/// the caps cut off (which the level reports). The caps bind somewhere below nearly every kept
/// internode here (a kept tip carrying its cut continuation wants far more than twice its
/// radius), so the exact cases are few: the check values are in `lod::twigs`' unit tests.
#[test]
fn coarser_levels_keep_the_bark_area_of_the_twigs_they_cut() {
    let p = preset("oak");
    let skel = grown(&p, p.seed).skeleton;
    let nodes = &skel.internodes;
    let axes = decompose(&skel);
    let chains: Vec<&[u32]> = axes.iter().map(|a| a.internodes.as_slice()).collect();
    let radii: Vec<f32> = nodes.iter().map(|n| n.radius_m).collect();
    let full = subtree_areas_m2(&skel, &vec![true; nodes.len()], &radii);
    let far = ViewSpec {
        distance_m: 260.0,
        screen_height_px: 720.0,
        fov_y_rad: 45f32.to_radians(),
    };
    let mut levels = 0;
    // The preset's thickening limit, then none (only pooling and the lateral cap bind).
    for (view, limit) in [
        (None, p.lod.twig_max_thickening),
        (Some(far), p.lod.twig_max_thickening),
        (None, f32::INFINITY),
    ] {
        let plant = build_plant_mesh(&skel, &p, Seed(p.seed), view);
        for lod in plant.lods.iter().filter(|l| !l.level.full_detail) {
            let cut = lod.level.cut_radius_m;
            let c = compensate_twigs(&skel, &chains, 0.0, cut, limit);
            if c.left_out == 0 {
                assert_eq!(lod.twig_areas, None);
                continue;
            }
            levels += 1;
            if limit == p.lod.twig_max_thickening {
                assert_eq!(lod.twig_areas, Some(c.areas), "the level reports what it swept");
            }
            let level = subtree_areas_m2(&skel, &c.kept, &c.radius_m);
            // Each internode's own share: its area and its cut children's, in its own length.
            let local = |i: usize| {
                let n = &nodes[i];
                let cut_children: f64 = [n.main_child, n.lateral_child]
                    .into_iter()
                    .filter(|&k| k != u32::MAX && !c.kept[k as usize])
                    .map(|k| full[k as usize])
                    .sum();
                n.radius_m as f64 + cut_children / (2.0 * n.length_m as f64)
            };
            let mut exact = vec![true; nodes.len()];
            let (mut kept, mut exact_kept) = (0usize, 0usize);
            for i in (0..nodes.len()).rev() {
                if !c.kept[i] {
                    continue;
                }
                let (r, r2) = (nodes[i].radius_m, c.radius_m[i]);
                assert!(r2 >= r, "LOD{} internode {i} thinner: {r2} < {r}", lod.level.index);
                let parent = nodes[i].parent;
                if parent != u32::MAX {
                    assert!(
                        r2 <= c.radius_m[parent as usize].max(r),
                        "LOD{} internode {i} thicker than its parent",
                        lod.level.index
                    );
                }
                assert!(r2 as f64 <= limit as f64 * r as f64 * (1.0 + 1e-6));
                exact[i] &= ((r2 as f64) - local(i)).abs() <= 1e-6 * local(i);
                if parent != u32::MAX && !exact[i] {
                    exact[parent as usize] = false;
                }
                assert!(
                    level[i] <= full[i] * (1.0 + 1e-5),
                    "LOD{} internode {i}",
                    lod.level.index
                );
                if exact[i] {
                    assert!(
                        (level[i] - full[i]).abs() <= 1e-5 * full[i],
                        "LOD{} internode {i}: {} against {}",
                        lod.level.index,
                        level[i],
                        full[i]
                    );
                    exact_kept += 1;
                }
                kept += 1;
            }
            let a = c.areas;
            // (With the root itself cut nothing is kept, and nothing carries anything.)
            let carried = if c.kept[0] { full[0] - a.capped_m2 } else { 0.0 };
            assert!((level[0] - carried).abs() <= 1e-5 * full[0]);
            assert!((a.full_m2 - full[0]).abs() <= 1e-9 * full[0]);
            eprintln!(
                "{} LOD{} (cut {:.1} mm, at most {limit}×): {kept} internodes kept, {exact_kept} with their subtree's area exact; {:.2} of {:.2} m² cut, {:.2} m² ({:.0} %) lost to the caps",
                if view.is_some() { "far view" } else { "chain" },
                lod.level.index,
                2e3 * cut,
                a.removed_m2,
                a.full_m2,
                a.capped_m2,
                100.0 * a.capped_m2 / a.full_m2
            );
        }
    }
    assert!(levels >= 6, "{levels} levels cut twigs");
}
