//! Branch tubes: a generalised cylinder swept along each axis.
//!
//! Each axis polyline (its nodes) is smoothed into a Catmull–Rom curve and sampled
//! `samples_per_internode` times per internode. Rings are kept only where the tube would
//! otherwise stray more than the chord tolerance from that curve (centre line or radius), so a
//! straight trunk gets few rings and a bend many. Sides per ring follow from the same tolerance
//! (polygon sagitta `r(1 − cos(π/n)) ≤ tol`), never increase along an axis, and rings with
//! different side counts are zipped together by `u`, so there are no cracks. Frames come from
//! double reflection; a lateral's first frame is its parent's, turned by the minimal arc onto
//! the lateral's direction, and its seam starts on the underside. Each axis is swept moved by its
//! offset (`axes::Axis::offset_m`), so a lateral starts on its parent's wall, not its centre line.

use std::f32::consts::TAU;

use glam::{DQuat, DVec3, Vec3};

use super::CpuMesh;
use super::axes::Axis;
use super::centre_line::CentreLine;
use super::frames::{orthonormal_reference, transport_into};
use super::sanity::has_area;
use crate::model::lod::LodLevel;
use crate::model::preset::GeometryOptions;
use crate::model::skeleton::Skeleton;
use crate::model::textures::BARK_SIZE_PX;

/// Most samples a ring may skip: bounds the cost of the tolerance test on long straight runs.
const MAX_SAMPLES_PER_RING: usize = 48;

/// What one tessellation of the branches uses.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TubeParams {
    /// Largest deviation (m) from the smooth surface: sides and ring spacing.
    pub chord_tolerance_m: f32,
    /// Tubes stop where their radius falls below this (m); thinner axes are left out.
    pub cut_radius_m: f32,
    /// Fewest sides per ring.
    pub min_sides: u32,
    /// Most sides per ring.
    pub max_sides: u32,
    /// Curve samples per internode.
    pub samples_per_internode: u32,
    /// Bark texture tile width at an axis's base (m).
    pub bark_tile_m: f32,
    /// Close every tube's end with a cone.
    pub cap_tips: bool,
    /// Vertex colour of the bark of thick axes (linear RGB; `geometry.thick_bark_colour`).
    pub thick_bark_colour: [f32; 3],
    /// Radius (m) from which an axis wears `thick_bark_colour` in full (0, or a white tint: no
    /// vertex colours).
    pub thick_bark_radius_m: f32,
    /// Keep the trunk (the root axis, to the leader's tip) whole whatever the cut: set where the
    /// level keeps leaves, so a coarse level's crown never floats above the ground.
    pub keep_trunk: bool,
}

/// The vertex colour of bark at `radius_m`: `thick` in full from `full_radius_m` up, white at
/// half that radius and below, smoothly between (so the change reads as the bark ageing, not
/// as a seam).
pub(crate) fn thick_bark_colour(thick: [f32; 3], full_radius_m: f32, radius_m: f32) -> [u8; 4] {
    let x = ((radius_m / full_radius_m - 0.5) * 2.0).clamp(0.0, 1.0);
    let t = x * x * (3.0 - 2.0 * x);
    let [r, g, b] = thick.map(|c| ((1.0 + (c.clamp(0.0, 1.0) - 1.0) * t) * 255.0).round() as u8);
    [r, g, b, 255]
}

impl TubeParams {
    /// The tessellation `geometry` asks for at `level`.
    pub fn for_level(geometry: &GeometryOptions, level: &LodLevel) -> Self {
        Self {
            chord_tolerance_m: level.chord_tolerance_m,
            cut_radius_m: level.cut_radius_m,
            min_sides: geometry.min_sides,
            max_sides: geometry.max_sides,
            samples_per_internode: geometry.samples_per_internode,
            bark_tile_m: geometry.bark_tile_m,
            cap_tips: geometry.cap_tips,
            thick_bark_colour: geometry.thick_bark_colour,
            thick_bark_radius_m: geometry.thick_bark_radius_m,
            keep_trunk: false,
        }
    }
}

/// Branch tubes of one level of detail.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BranchMesh {
    /// The tubes (with tangents for the bark normal map).
    pub mesh: CpuMesh,

    /// Axes left out because they are thinner than the cut radius.
    pub axes_dropped: usize,
    /// Every ring's vertices, in mesh order (for seam and crack checks).
    pub rings: Vec<RingSpan>,
}

/// Where one ring's vertices sit in the mesh: `sides + 1` of them, the last repeating the first
/// position with `u` one whole tile count further (the seam).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RingSpan {
    /// Index of the ring's first vertex.
    pub first_vertex: u32,
    /// Sides of the ring.
    pub sides: u32,
    /// True for an axis's first ring (the open end inside its parent).
    pub starts_axis: bool,
    /// Index of the axis (in the list given to [`build_branches`]).
    pub axis: u32,
}

/// Sides per ring for radius `radius_m` at tolerance `tol_m`: the fewest with sagitta ≤ tol.
pub(crate) fn sides_for(radius_m: f32, tol_m: f32, min_sides: u32, max_sides: u32) -> u32 {
    let ratio = tol_m / radius_m;
    let n = if !(ratio < 1.0) {
        min_sides as f32
    } else {
        (std::f32::consts::PI / (1.0 - ratio).acos()).ceil()
    };
    (n.max(min_sides as f32) as u32).min(max_sides)
}

/// One sample of an axis's smooth curve.
#[derive(Clone, Copy)]
struct Sample {
    centre: DVec3,
    tangent: DVec3,
    radius_m: f64,
    /// Arc length from the axis base (m).
    arc_m: f64,
}

/// The smooth curve through an axis's nodes (moved by the axis's offset), sampled: node j is
/// sample `j·per_internode`.
fn sample_axis(skeleton: &Skeleton, axis: &Axis, per_internode: usize, out: &mut Vec<Sample>) {
    out.clear();
    let nodes = &skeleton.internodes;
    let line = CentreLine {
        nodes,
        internodes: &axis.internodes,
        offset_m: axis.offset_m.as_dvec3(),
    };
    let m = line.internode_count();
    let mut arc = 0.0;
    let mut prev = line.point(0);
    for j in 0..m {
        let (p0, p1) = (line.point(j), line.point(j + 1));
        let (m0, m1) = (line.tangent(j), line.tangent(j + 1));
        let (r0, r1) = (line.radius_m(j), line.radius_m(j + 1));
        let steps = if j + 1 == m { per_internode + 1 } else { per_internode };
        for k in 0..steps {
            let s = k as f64 / per_internode as f64;
            let (s2, s3) = (s * s, s * s * s);
            let c = (2.0 * s3 - 3.0 * s2 + 1.0) * p0
                + (s3 - 2.0 * s2 + s) * m0
                + (-2.0 * s3 + 3.0 * s2) * p1
                + (s3 - s2) * m1;
            let d = (6.0 * s2 - 6.0 * s) * p0
                + (3.0 * s2 - 4.0 * s + 1.0) * m0
                + (-6.0 * s2 + 6.0 * s) * p1
                + (3.0 * s2 - 2.0 * s) * m1;
            let fallback = nodes[axis.internodes[j] as usize].direction.as_dvec3();
            arc += c.distance(prev);
            prev = c;
            out.push(Sample {
                centre: c,
                tangent: d.try_normalize().unwrap_or(fallback),
                radius_m: r0 + (r1 - r0) * s,
                arc_m: arc,
            });
        }
    }
}

/// Distance from `p` to the segment `a`–`b`, and the segment parameter of the closest point.
fn segment_distance(p: DVec3, a: DVec3, b: DVec3) -> (f64, f64) {
    let ab = b - a;
    let len2 = ab.length_squared();
    let s = if len2 > 0.0 {
        ((p - a).dot(ab) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    ((a + ab * s).distance(p), s)
}

/// Indices of the samples that get rings: the first, the last, and wherever the tube between
/// kept rings would stray more than `tol` from the curve (centre line or radius).
fn choose_rings(samples: &[Sample], tol: f64, out: &mut Vec<usize>) {
    out.clear();
    out.push(0);
    let last = samples.len() - 1;
    let mut a = 0;
    while a < last {
        let mut b = a + 1;
        while b < last && b + 1 - a <= MAX_SAMPLES_PER_RING {
            let c = b + 1;
            let fits = (a + 1..c).all(|k| {
                let (d, s) = segment_distance(samples[k].centre, samples[a].centre, samples[c].centre);
                let r = samples[a].radius_m + (samples[c].radius_m - samples[a].radius_m) * s;
                d <= tol && (r - samples[k].radius_m).abs() <= tol
            });
            if !fits {
                break;
            }
            b = c;
        }
        out.push(b);
        a = b;
    }
}

/// Reusable per-axis buffers.
#[derive(Default)]
struct Scratch {
    samples: Vec<Sample>,
    rings: Vec<usize>,
    references: Vec<DVec3>,
}

/// Sweeps every axis thicker than the cut radius. `axes` must come from
/// [`super::axes::decompose`] on the same skeleton.
///
/// A tube ends exactly where its radius falls below the cut radius; a lateral is kept only if
/// it is thick enough and its parent's tube reaches the node it grows from, so nothing floats.
pub fn build_branches(skeleton: &Skeleton, axes: &[Axis], params: &TubeParams) -> BranchMesh {
    let mut out = BranchMesh::default();
    let per = params.samples_per_internode.max(1) as usize;
    // Each internode's position along its axis.
    let mut position = vec![0u32; skeleton.internodes.len()];
    for axis in axes {
        for (j, &i) in axis.internodes.iter().enumerate() {
            position[i as usize] = j as u32;
        }
    }
    // Reference vector at each internode's tip, for the axes that branch from it.
    let mut tip_reference = vec![Vec3::ZERO; skeleton.internodes.len()];
    // Samples of each axis that its tube covers (0 = not meshed).
    let mut reach = vec![0usize; axes.len()];
    let mut scratch = Scratch::default();
    for (id, axis) in axes.iter().enumerate() {
        let first = &skeleton.internodes[axis.internodes[0] as usize];
        let attached = axis.parent_axis.is_none_or(|p| {
            let attach_sample = (position[first.parent as usize] as usize + 1) * per;
            attach_sample < reach[p as usize]
        });
        if !attached || !(first.radius_m >= axis_cut_radius_m(axis, params)) {
            out.axes_dropped += 1;
            continue;
        }
        let r0 = match axis.parent_axis {
            None => DVec3::X,
            Some(_) => {
                let parent = &skeleton.internodes[first.parent as usize];
                let r = tip_reference[first.parent as usize].as_dvec3();
                DQuat::from_rotation_arc(parent.direction.as_dvec3(), first.direction.as_dvec3()) * r
            }
        };
        reach[id] = sweep_axis(
            skeleton,
            id,
            axis,
            r0,
            params,
            &mut scratch,
            &mut tip_reference,
            &mut out,
        );
        // Reach 0: thinner than the cut within its first sample, nothing drawn.
        if reach[id] == 0 {
            out.axes_dropped += 1;
        }
    }
    out
}

/// Cuts the samples where the radius first falls below `cut_radius_m`, ending on a sample at
/// exactly that radius. Returns how many of the original samples remain (the tube's reach).
fn truncate_at_radius(samples: &mut Vec<Sample>, cut_radius_m: f64) -> usize {
    let Some(k) = samples.iter().position(|s| !(s.radius_m >= cut_radius_m)) else {
        return samples.len();
    };
    if k == 0 {
        samples.clear();
        return 0;
    }
    let (a, b) = (samples[k - 1], samples[k]);
    samples.truncate(k);
    let t = (a.radius_m - cut_radius_m) / (a.radius_m - b.radius_m);
    if t > 1e-3 && t.is_finite() {
        samples.push(Sample {
            centre: a.centre.lerp(b.centre, t),
            tangent: a.tangent.lerp(b.tangent, t).try_normalize().unwrap_or(a.tangent),
            radius_m: cut_radius_m,
            arc_m: a.arc_m + (b.arc_m - a.arc_m) * t,
        });
    }
    k
}

/// The radius below which `axis` is left out: the level's cut, except for the trunk (the root
/// axis, to the leader's tip) of a level that keeps leaves ([`TubeParams::keep_trunk`]): however
/// coarse, a tree stands on its trunk rather than a crown floating above the ground.
fn axis_cut_radius_m(axis: &Axis, params: &TubeParams) -> f32 {
    if params.keep_trunk && axis.parent_axis.is_none() {
        0.0
    } else {
        params.cut_radius_m
    }
}

/// Sweeps axis `id` into `out`; returns its reach (see [`truncate_at_radius`]).
#[allow(clippy::too_many_arguments)]
fn sweep_axis(
    skeleton: &Skeleton,
    id: usize,
    axis: &Axis,
    r0: DVec3,
    params: &TubeParams,
    scratch: &mut Scratch,
    tip_reference: &mut [Vec3],
    out: &mut BranchMesh,
) -> usize {
    let mesh = &mut out.mesh;
    let per = params.samples_per_internode.max(1) as usize;
    let tol = params.chord_tolerance_m.max(1e-7);
    let Scratch {
        samples,
        rings,
        references,
    } = scratch;
    sample_axis(skeleton, axis, per, samples);
    let reach = truncate_at_radius(samples, axis_cut_radius_m(axis, params) as f64);
    if samples.len() < 2 {
        return 0;
    }
    choose_rings(samples, tol as f64, rings);

    // Frames at the kept rings, then each internode's tip reference for its laterals.
    transport_into(
        rings.iter().map(|&i| (samples[i].centre, samples[i].tangent)),
        r0,
        references,
    );
    let mut ring = 0;
    for (j, &node) in axis.internodes.iter().enumerate() {
        let tip_sample = (j + 1) * per;
        while ring + 1 < rings.len() && rings[ring + 1] <= tip_sample {
            ring += 1;
        }
        let d = skeleton.internodes[node as usize].direction.as_dvec3();
        tip_reference[node as usize] = orthonormal_reference(references[ring], d).as_vec3();
    }

    // Seam on the underside: the angle (about the first tangent) at which the ring points down.
    let t0 = samples[0].tangent;
    let s0 = t0.cross(references[0]);
    let down = -DVec3::Y - (-DVec3::Y).dot(t0) * t0;
    let seam_rad = if down.length_squared() > 1e-6 {
        down.dot(s0).atan2(down.dot(references[0])) as f32
    } else {
        0.0
    };
    let base_radius = samples[0].radius_m as f32;
    let u_tiles = (TAU * base_radius / params.bark_tile_m).round().max(1.0);
    // The bark image is taller than wide: one tile runs `aspect` tile widths along the branch,
    // so texels stay square at the base.
    let aspect = BARK_SIZE_PX.1 as f32 / BARK_SIZE_PX.0 as f32;
    let v_per_m = u_tiles / (TAU * base_radius * aspect);

    // A white tint would only add bytes: no colours then.
    let coloured = params.thick_bark_radius_m > 0.0 && params.thick_bark_colour != [1.0; 3];
    let colour_at = |radius_m: f32| thick_bark_colour(params.thick_bark_colour, params.thick_bark_radius_m, radius_m);
    let mut prev_ring: Option<(u32, u32)> = None; // (first vertex, sides)
    let mut sides_cap = params.max_sides;
    for (k, &si) in rings.iter().enumerate() {
        let s = &samples[si];
        let radius = s.radius_m as f32;
        let sides = sides_for(radius, tol, params.min_sides, params.max_sides).min(sides_cap);
        sides_cap = sides;
        // Radius slope tilts the normals of a tapering tube.
        let (ka, kb) = (k.saturating_sub(1), (k + 1).min(rings.len() - 1));
        let (sa, sb) = (&samples[rings[ka]], &samples[rings[kb]]);
        let slope = if sb.arc_m > sa.arc_m {
            ((sb.radius_m - sa.radius_m) / (sb.arc_m - sa.arc_m)) as f32
        } else {
            0.0
        };
        let t = s.tangent.as_vec3();
        let rr = references[k].as_vec3();
        let ss = t.cross(rr);
        let c = s.centre.as_vec3();
        let v = s.arc_m as f32 * v_per_m;
        let first_vertex = mesh.positions.len() as u32;
        // d ⊥ t, so |d − t·slope| is the same all round the ring.
        let normal_scale = 1.0 / (1.0 + slope * slope).sqrt();
        // The ring's corners by rotation (exact at q = 0; the seam copy repeats it exactly).
        let (step_sin, step_cos) = (TAU / sides as f32).sin_cos();
        let (mut sin, mut cos) = seam_rad.sin_cos();
        let (seam_sin, seam_cos) = (sin, cos);
        for q in 0..=sides {
            if q == sides {
                (sin, cos) = (seam_sin, seam_cos);
            }
            let d = rr * cos + ss * sin;
            let tangent = rr * -sin + ss * cos;
            mesh.positions.push((c + d * radius).to_array());
            mesh.normals.push(((d - t * slope) * normal_scale).to_array());
            // Bitangent toward image-up (decreasing v), as MikkTSpace on (u, 1 − v) gives.
            mesh.tangents.push([tangent.x, tangent.y, tangent.z, -1.0]);
            mesh.uvs.push([u_tiles * q as f32 / sides as f32, v]);
            if coloured {
                mesh.colours.push(colour_at(radius));
            }
            (sin, cos) = (sin * step_cos + cos * step_sin, cos * step_cos - sin * step_sin);
        }
        if let Some((prev_first, prev_sides)) = prev_ring {
            zip_rings(mesh, prev_first, prev_sides, first_vertex, sides);
        }
        out.rings.push(RingSpan {
            first_vertex,
            sides,
            starts_axis: prev_ring.is_none(),
            axis: id as u32,
        });
        prev_ring = Some((first_vertex, sides));
    }

    if let (true, Some((first, sides))) = (params.cap_tips, prev_ring) {
        let last = rings.len() - 1;
        let s = &samples[rings[last]];
        let t = s.tangent.as_vec3();
        let radius = s.radius_m as f32;
        let tip = s.centre.as_vec3() + t * radius;
        let tip_index = mesh.positions.len() as u32;
        let rr = references[last].as_vec3();
        mesh.positions.push(tip.to_array());
        mesh.normals.push(t.to_array());
        mesh.tangents.push([rr.x, rr.y, rr.z, -1.0]);
        mesh.uvs.push([u_tiles * 0.5, (s.arc_m as f32 + radius) * v_per_m]);
        if coloured {
            mesh.colours.push(colour_at(radius));
        }
        for q in 0..sides {
            push_triangle(mesh, [first + q, first + q + 1, tip_index]);
        }
    }
    reach
}

/// Pushes a triangle unless it has zero area in f32 (a ring far thinner than its position's
/// precision): such a triangle is invisible, and dropping it keeps every mesh sane.
#[inline]
fn push_triangle(mesh: &mut CpuMesh, t: [u32; 3]) {
    let p = |i: u32| Vec3::from(mesh.positions[i as usize]);
    if has_area(p(t[0]), p(t[1]), p(t[2])) {
        mesh.indices.extend_from_slice(&t);
    }
}

/// Triangulates between ring `a` (lower) and ring `b` (upper), each with `sides + 1` vertices
/// (the seam column twice), walking both by `u` so unequal side counts leave no crack.
fn zip_rings(mesh: &mut CpuMesh, a: u32, na: u32, b: u32, nb: u32) {
    if na == nb {
        for q in 0..na {
            push_triangle(mesh, [a + q, a + q + 1, b + q + 1]);
            push_triangle(mesh, [a + q, b + q + 1, b + q]);
        }
        return;
    }
    let (mut i, mut l) = (0u32, 0u32);
    while i < na || l < nb {
        // Advance the ring whose next vertex comes first in u (compared exactly, in integers).
        let advance_a = l == nb || (i < na && (i + 1) as u64 * nb as u64 <= (l + 1) as u64 * na as u64);
        if advance_a {
            push_triangle(mesh, [a + i, a + i + 1, b + l]);
            i += 1;
        } else {
            push_triangle(mesh, [a + i, b + l + 1, b + l]);
            l += 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thick_bark_fades_from_its_radius_to_half_of_it() {
        let thick = [0.5, 0.25, 0.0];
        let at = |r| thick_bark_colour(thick, 0.2, r);
        assert_eq!(at(0.2), [128, 64, 0, 255], "in full at the radius");
        assert_eq!(at(1.0), [128, 64, 0, 255], "and above it");
        assert_eq!(at(0.1), [255; 4], "none at half of it");
        assert_eq!(at(0.001), [255; 4], "nor on twigs");
        let mut last = 255;
        for k in 0..=100 {
            let red = at(0.1 + 0.001 * k as f32)[0];
            assert!(red <= last, "darkens monotonically with the radius");
            last = red;
        }
        assert_eq!(
            at(0.15),
            [191, 159, 128, 255],
            "half way at three quarters of the radius"
        );
    }

    #[test]
    fn sides_follow_the_sagitta() {
        // r(1 − cos(π/n)) ≤ tol with the fewest n.
        for (r, tol) in [(0.3f32, 0.002f32), (0.05, 0.001), (0.01, 0.0001)] {
            let n = sides_for(r, tol, 3, 1000);
            let sag = |n: u32| r * (1.0 - (std::f32::consts::PI / n as f32).cos());
            assert!(sag(n) <= tol * 1.0001, "r={r} n={n}");
            assert!(n == 3 || sag(n - 1) > tol, "r={r} n={n} is not the fewest");
        }
        assert_eq!(sides_for(0.001, 0.002, 3, 32), 3);
        assert_eq!(sides_for(10.0, 1e-6, 3, 32), 32);
        assert_eq!(sides_for(0.0, 0.002, 4, 32), 4);
    }

    #[test]
    fn zipper_covers_both_rings_once() {
        for (na, nb) in [(8, 5), (5, 8), (3, 3), (32, 3)] {
            let mut mesh = CpuMesh::default();
            for (n, y) in [(na, 0.0f32), (nb, 1.0)] {
                for q in 0..=n {
                    let th = TAU * q as f32 / n as f32;
                    mesh.positions.push([th.cos(), y, th.sin()]);
                }
            }
            zip_rings(&mut mesh, 0, na, na + 1, nb);
            assert_eq!(mesh.indices.len() as u32 / 3, na + nb);
            // Every edge of each ring is used by exactly one triangle.
            let mut edges = std::collections::BTreeMap::new();
            for t in mesh.indices.chunks(3) {
                for e in 0..3 {
                    let (x, y) = (t[e], t[(e + 1) % 3]);
                    *edges.entry((x.min(y), x.max(y))).or_insert(0) += 1;
                }
            }
            for q in 0..na {
                assert_eq!(edges[&(q, q + 1)], 1);
            }
            for q in 0..nb {
                assert_eq!(edges[&(na + 1 + q, na + 2 + q)], 1);
            }
        }
    }
}
