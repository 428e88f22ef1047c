//! Geometric error between two meshes: distances from points spread over one surface to the
//! nearest point of the other, both ways (a sampled Hausdorff distance), through a bounding
//! volume hierarchy of triangles.

use glam::Vec3;

use super::CpuMesh;

/// Triangles per BVH leaf.
const LEAF_TRIANGLES: usize = 4;

/// How far two surfaces lie apart.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfaceDistance {
    /// Largest distance either way (m): the sampled Hausdorff distance.
    pub hausdorff_m: f32,
    /// Mean of both ways' mean distances (m).
    pub mean_m: f32,
    /// Largest distance from the first mesh to the second (m): where it sticks out.
    pub a_to_b_max_m: f32,
    /// Largest distance from the second to the first (m): what the first leaves out.
    pub b_to_a_max_m: f32,
}

#[derive(Clone, Copy)]
struct Node {
    lo: Vec3,
    hi: Vec3,
    /// Leaf: first triangle in `order`; inner: index of the right child (left is next).
    start: u32,
    /// Triangles in a leaf; 0 for an inner node.
    count: u32,
}

/// A triangle mesh ready for nearest-point queries.
pub struct TriangleTree {
    triangles: Vec<[Vec3; 3]>,
    order: Vec<u32>,
    nodes: Vec<Node>,
}

fn bounds(tris: &[[Vec3; 3]], ids: &[u32]) -> (Vec3, Vec3) {
    ids.iter().fold((Vec3::INFINITY, Vec3::NEG_INFINITY), |(lo, hi), &i| {
        let t = &tris[i as usize];
        (lo.min(t[0]).min(t[1]).min(t[2]), hi.max(t[0]).max(t[1]).max(t[2]))
    })
}

impl TriangleTree {
    /// The tree of `mesh`'s triangles (positions only; degenerate ones are kept, they still
    /// have closest points).
    pub fn new(mesh: &CpuMesh) -> Self {
        let p = |i: u32| Vec3::from(mesh.positions[i as usize]);
        let triangles: Vec<[Vec3; 3]> = mesh
            .indices
            .chunks_exact(3)
            .filter(|t| t.iter().all(|&i| (i as usize) < mesh.positions.len()))
            .map(|t| [p(t[0]), p(t[1]), p(t[2])])
            .filter(|t| t.iter().all(|v| v.is_finite()))
            .collect();
        let mut order: Vec<u32> = (0..triangles.len() as u32).collect();
        let mut nodes = Vec::with_capacity(2 * triangles.len() / LEAF_TRIANGLES + 1);
        if !triangles.is_empty() {
            Self::build(&triangles, &mut order, 0, &mut nodes);
        }
        Self {
            triangles,
            order,
            nodes,
        }
    }

    /// Builds the subtree over `order[start..]` slice `ids`, splitting at the median centroid
    /// of the longest axis.
    fn build(tris: &[[Vec3; 3]], ids: &mut [u32], start: usize, nodes: &mut Vec<Node>) -> usize {
        let (lo, hi) = bounds(tris, ids);
        let at = nodes.len();
        nodes.push(Node {
            lo,
            hi,
            start: start as u32,
            count: ids.len() as u32,
        });
        if ids.len() <= LEAF_TRIANGLES {
            return at;
        }
        let axis = (hi - lo).max_position();
        let mid = ids.len() / 2;
        let key = |i: &u32| {
            let t = &tris[*i as usize];
            (t[0] + t[1] + t[2])[axis]
        };
        ids.select_nth_unstable_by(mid, |a, b| key(a).total_cmp(&key(b)));
        let (left, right) = ids.split_at_mut(mid);
        Self::build(tris, left, start, nodes);
        let r = Self::build(tris, right, start + mid, nodes);
        nodes[at].start = r as u32;
        nodes[at].count = 0;
        at
    }

    /// Distance (m) from `q` to the nearest point of the mesh; infinity for an empty mesh.
    pub fn distance_m(&self, q: Vec3) -> f32 {
        let mut best2 = f32::INFINITY;
        if self.nodes.is_empty() {
            return best2;
        }
        let mut stack = vec![0usize];
        while let Some(n) = stack.pop() {
            let node = self.nodes[n];
            if box_distance2(q, node.lo, node.hi) >= best2 {
                continue;
            }
            if node.count > 0 {
                for &i in &self.order[node.start as usize..(node.start + node.count) as usize] {
                    let t = &self.triangles[i as usize];
                    best2 = best2.min(q.distance_squared(closest_on_triangle(q, t[0], t[1], t[2])));
                }
            } else {
                let (l, r) = (n + 1, node.start as usize);
                // Nearer child last, so it is searched first.
                let dl = box_distance2(q, self.nodes[l].lo, self.nodes[l].hi);
                let dr = box_distance2(q, self.nodes[r].lo, self.nodes[r].hi);
                if dl < dr {
                    stack.extend([r, l]);
                } else {
                    stack.extend([l, r]);
                }
            }
        }
        best2.sqrt()
    }
}

fn box_distance2(q: Vec3, lo: Vec3, hi: Vec3) -> f32 {
    (lo - q).max(q - hi).max(Vec3::ZERO).length_squared()
}

/// The point of triangle `abc` closest to `p` (Ericson, Real-Time Collision Detection §5.1.5).
pub fn closest_on_triangle(p: Vec3, a: Vec3, b: Vec3, c: Vec3) -> Vec3 {
    let (ab, ac, ap) = (b - a, c - a, p - a);
    // A degenerate triangle (a segment or a point: collapsed tips, zero-width cards) divides by
    // zero below; its closest point is the closest of its three edges'.
    let scale2 = ab.length_squared().max(ac.length_squared());
    if !(ab.cross(ac).length_squared() > 1e-12 * scale2 * scale2) {
        return [(a, b), (b, c), (c, a)]
            .into_iter()
            .map(|(s, e)| closest_on_segment(p, s, e))
            .min_by(|x, y| x.distance_squared(p).total_cmp(&y.distance_squared(p)))
            .unwrap_or(a);
    }
    let (d1, d2) = (ab.dot(ap), ac.dot(ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return a;
    }
    let bp = p - b;
    let (d3, d4) = (ab.dot(bp), ac.dot(bp));
    if d3 >= 0.0 && d4 <= d3 {
        return b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return a + ab * (d1 / (d1 - d3));
    }
    let cp = p - c;
    let (d5, d6) = (ab.dot(cp), ac.dot(cp));
    if d6 >= 0.0 && d5 <= d6 {
        return c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return a + ac * (d2 / (d2 - d6));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
    }
    let denom = va + vb + vc;
    a + ab * (vb / denom) + ac * (vc / denom)
}

/// The point of segment `se` closest to `p` (the segment's start when it has no length).
fn closest_on_segment(p: Vec3, s: Vec3, e: Vec3) -> Vec3 {
    let d = e - s;
    let len2 = d.length_squared();
    if !(len2 > 0.0) {
        return s;
    }
    s + d * ((p - s).dot(d) / len2).clamp(0.0, 1.0)
}

/// Sample points of `mesh`'s surface: every vertex and every triangle's centroid (triangles
/// with an index out of range are skipped, as [`TriangleTree::new`] skips them).
fn samples(mesh: &CpuMesh) -> Vec<Vec3> {
    let p = |i: u32| mesh.positions.get(i as usize).map(|&v| Vec3::from(v));
    mesh.positions
        .iter()
        .map(|&v| Vec3::from(v))
        .chain(
            mesh.indices
                .chunks_exact(3)
                .filter_map(|t| Some((p(t[0])? + p(t[1])? + p(t[2])?) / 3.0)),
        )
        .filter(|v| v.is_finite())
        .collect()
}

/// Largest and mean distance from `points` to `tree`.
fn one_way(points: &[Vec3], tree: &TriangleTree) -> (f32, f64) {
    use rayon::prelude::*;
    let d: Vec<f32> = points.par_iter().map(|&q| tree.distance_m(q)).collect();
    let max = d.iter().copied().fold(0.0f32, f32::max);
    let mean = d.iter().map(|&x| x as f64).sum::<f64>() / d.len().max(1) as f64;
    (max, mean)
}

/// Distances between `a` and `b` sampled at every vertex and triangle centroid of each. With one
/// mesh empty and the other not, the distances from the other are infinite (and so the
/// Hausdorff distance); two empty or identical meshes are 0 apart.
pub fn surface_distance(a: &CpuMesh, b: &CpuMesh) -> SurfaceDistance {
    let (sa, sb) = (samples(a), samples(b));
    // Identical meshes are 0 apart exactly (sliver triangles would leave rounding above 0).
    if (sa.is_empty() && sb.is_empty()) || a == b {
        return SurfaceDistance {
            hausdorff_m: 0.0,
            mean_m: 0.0,
            a_to_b_max_m: 0.0,
            b_to_a_max_m: 0.0,
        };
    }
    let (ta, tb) = rayon::join(|| TriangleTree::new(a), || TriangleTree::new(b));
    let (ab_max, ab_mean) = one_way(&sa, &tb);
    let (ba_max, ba_mean) = one_way(&sb, &ta);
    SurfaceDistance {
        hausdorff_m: ab_max.max(ba_max),
        mean_m: (0.5 * (ab_mean + ba_mean)) as f32,
        a_to_b_max_m: ab_max,
        b_to_a_max_m: ba_max,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn quad(z: f32, size: f32) -> CpuMesh {
        CpuMesh {
            positions: vec![[0.0, 0.0, z], [size, 0.0, z], [size, size, z], [0.0, size, z]],
            indices: vec![0, 1, 2, 0, 2, 3],
            ..CpuMesh::default()
        }
    }

    #[test]
    fn closest_points_on_every_region_of_a_triangle() {
        let (a, b, c) = (Vec3::ZERO, Vec3::X, Vec3::Y);
        let cases = [
            (Vec3::new(0.2, 0.2, 1.0), Vec3::new(0.2, 0.2, 0.0)),  // face
            (Vec3::new(-1.0, -1.0, 0.0), a),                       // vertex a
            (Vec3::new(2.0, -0.5, 0.0), b),                        // vertex b
            (Vec3::new(-0.1, 3.0, 0.0), c),                        // vertex c
            (Vec3::new(0.5, -1.0, 0.0), Vec3::new(0.5, 0.0, 0.0)), // edge ab
            (Vec3::new(-1.0, 0.5, 0.0), Vec3::new(0.0, 0.5, 0.0)), // edge ac
            (Vec3::new(1.0, 1.0, 0.0), Vec3::new(0.5, 0.5, 0.0)),  // edge bc
        ];
        for (p, want) in cases {
            let got = closest_on_triangle(p, a, b, c);
            assert!(got.distance(want) < 1e-6, "{p}: {got} ≠ {want}");
        }
        // Degenerate triangles (a point, a line, two equal corners) give the closest point of
        // their segment, never NaN.
        let q = closest_on_triangle(Vec3::ONE, a, a, a);
        assert_eq!(q, a);
        let q = closest_on_triangle(Vec3::new(0.5, 1.0, 0.0), a, Vec3::X, Vec3::X * 2.0);
        assert!(q.distance(Vec3::new(0.5, 0.0, 0.0)) < 1e-6, "{q}");
        for p in [
            Vec3::new(0.3, 2.0, 0.0),
            Vec3::new(-1.0, 0.5, 1.0),
            Vec3::new(0.0, 3.0, 0.0),
        ] {
            let q = closest_on_triangle(p, a, a, c);
            let want = Vec3::new(0.0, p.y.clamp(0.0, 1.0), 0.0);
            assert!(q.distance(want) < 1e-6, "{p}: {q} ≠ {want}");
        }
    }

    #[test]
    fn the_tree_agrees_with_brute_force() {
        // A crumpled sheet of 800 triangles and points around it.
        let n = 20;
        let mut m = CpuMesh::default();
        for j in 0..=n {
            for i in 0..=n {
                let (x, y) = (i as f32 / n as f32, j as f32 / n as f32);
                m.positions.push([x, y, 0.2 * (7.0 * x).sin() * (5.0 * y).cos()]);
            }
        }
        for j in 0..n {
            for i in 0..n {
                let k = (j * (n + 1) + i) as u32;
                let r = k + n as u32 + 1;
                m.indices.extend([k, k + 1, r + 1, k, r + 1, r]);
            }
        }
        let tree = TriangleTree::new(&m);
        for s in 0..200 {
            let t = s as f32 * 0.6180339;
            let q = Vec3::new(
                t.fract() * 1.6 - 0.3,
                (t * 3.7).fract() * 1.6 - 0.3,
                (t * 1.3).fract() - 0.5,
            );
            let brute = m
                .indices
                .chunks_exact(3)
                .map(|t| {
                    let v = |i: u32| Vec3::from(m.positions[i as usize]);
                    q.distance(closest_on_triangle(q, v(t[0]), v(t[1]), v(t[2])))
                })
                .fold(f32::INFINITY, f32::min);
            assert!((tree.distance_m(q) - brute).abs() < 1e-6, "{q}");
        }
    }

    #[test]
    fn distances_of_known_shapes() {
        // Two parallel unit squares 0.3 apart: every sample is 0.3 away.
        let d = surface_distance(&quad(0.0, 1.0), &quad(0.3, 1.0));
        assert!((d.hausdorff_m - 0.3).abs() < 1e-6 && (d.mean_m - 0.3).abs() < 1e-6);
        // A square against a part of itself: the part lies on it, the rest sticks out by up to
        // the corner's distance.
        let d = surface_distance(&quad(0.0, 0.5), &quad(0.0, 1.0));
        assert!(d.a_to_b_max_m < 1e-6);
        assert!((d.b_to_a_max_m - 0.5f32.hypot(0.5)).abs() < 1e-5, "{d:?}");
        // Identical meshes are 0 apart; empty against empty too; empty against one is infinite.
        assert_eq!(surface_distance(&quad(0.0, 1.0), &quad(0.0, 1.0)).hausdorff_m, 0.0);
        assert_eq!(
            surface_distance(&CpuMesh::default(), &CpuMesh::default()).hausdorff_m,
            0.0
        );
        assert!(
            surface_distance(&quad(0.0, 1.0), &CpuMesh::default())
                .hausdorff_m
                .is_infinite()
        );
    }
}
