//! A scene's obstacles (walls, buildings, poles: [`Shape`]s) as closed triangle meshes in scene
//! space, for drawing them beside the plants they shaped. Flat faces get their own vertices
//! (sharp edges); curved sides share theirs (smooth shading). UVs run in metres, so a texture
//! tiles at one repeat a metre whatever the solid's size.

use glam::Vec3;

use super::CpuMesh;
use super::plant::{LodMesh, PlantMesh};
use crate::model::environment::volume::Shape;
use crate::model::lod::lod_chain;
use crate::model::preset::{BarkKind, GeometryOptions, LodOptions, Preset};

/// Base colour of drawn obstacles: a light concrete grey (linear), over the smooth bark texture's
/// faint mottling.
pub const OBSTACLE_COLOUR: [f32; 3] = [0.42, 0.41, 0.39];

/// Sides of a cylinder or cone, and segments round a sphere or ellipsoid.
const SEGMENTS: u32 = 32;

/// Rings from pole to pole of a sphere or ellipsoid.
const RINGS: u32 = 16;

/// `shape` as a closed mesh: normals outward, counter-clockwise seen from outside, tangents
/// along +u.
pub fn solid_mesh(shape: &Shape) -> CpuMesh {
    let mut m = Builder::default();
    match *shape {
        Shape::Box {
            centre_m,
            half_extents_m: h,
        } => {
            // Each face: its normal and two in-face axes (u, v) with u × v = normal.
            for (n, u, v) in [
                (Vec3::X, Vec3::NEG_Z, Vec3::Y),
                (Vec3::NEG_X, Vec3::Z, Vec3::Y),
                (Vec3::Z, Vec3::X, Vec3::Y),
                (Vec3::NEG_Z, Vec3::NEG_X, Vec3::Y),
                (Vec3::Y, Vec3::X, Vec3::NEG_Z),
                (Vec3::NEG_Y, Vec3::X, Vec3::Z),
            ] {
                let (hn, hu, hv) = (
                    (n * h).abs().max_element(),
                    (u * h).abs().max_element(),
                    (v * h).abs().max_element(),
                );
                let c = centre_m + n * hn;
                let corner = |a: f32, b: f32| c + u * (a * hu) + v * (b * hv);
                let uv = |a: f32, b: f32| [a * hu, -b * hv];
                let base = m.vertex(corner(-1.0, -1.0), n, u, uv(-1.0, -1.0));
                m.vertex(corner(1.0, -1.0), n, u, uv(1.0, -1.0));
                m.vertex(corner(1.0, 1.0), n, u, uv(1.0, 1.0));
                m.vertex(corner(-1.0, 1.0), n, u, uv(-1.0, 1.0));
                m.quad(base, base + 1, base + 2, base + 3);
            }
        }
        Shape::Cylinder {
            base_centre_m,
            radius_m,
            height_m,
        } => {
            m.side(base_centre_m, radius_m, radius_m, height_m);
            m.disc(base_centre_m + Vec3::Y * height_m, radius_m, Vec3::Y);
            m.disc(base_centre_m, radius_m, Vec3::NEG_Y);
        }
        Shape::Cone {
            base_centre_m,
            radius_m,
            height_m,
        } => {
            m.side(base_centre_m, radius_m, 0.0, height_m);
            m.disc(base_centre_m, radius_m, Vec3::NEG_Y);
        }
        Shape::Sphere { centre_m, radius_m } => m.ellipsoid(centre_m, Vec3::splat(radius_m)),
        Shape::Ellipsoid { centre_m, radii_m } => m.ellipsoid(centre_m, radii_m),
    }
    m.mesh
}

/// `obstacles` as one drawable: a plant of bark alone (one level at full detail, no leaves) whose
/// material is the smooth bark texture in [`OBSTACLE_COLOUR`], so a renderer draws and shadows it
/// with the plants. `None` without obstacles.
pub fn obstacles_as_plant(obstacles: &[Shape]) -> Option<(PlantMesh, Preset)> {
    let mut mesh = CpuMesh::default();
    for shape in obstacles {
        let part = solid_mesh(shape);
        let base = mesh.positions.len() as u32;
        mesh.positions.extend(part.positions);
        mesh.normals.extend(part.normals);
        mesh.tangents.extend(part.tangents);
        mesh.uvs.extend(part.uvs);
        mesh.indices.extend(part.indices.iter().map(|i| i + base));
    }
    let (lo, hi) = mesh.bounds()?;
    let extent_m = (Vec3::from(hi) - Vec3::from(lo)).max_element().max(1e-3);
    let preset = Preset {
        name: "obstacles".into(),
        geometry: GeometryOptions {
            bark: BarkKind::Smooth,
            bark_colour: OBSTACLE_COLOUR,
            ..Default::default()
        },
        lod: LodOptions {
            levels: 1,
            ..Default::default()
        },
        ..Default::default()
    };
    let level = *lod_chain(extent_m, &preset.geometry, &preset.lod, None).first()?;
    let plant = PlantMesh {
        lods: vec![LodMesh {
            level,
            bark: mesh,
            leaves: CpuMesh::default(),
            leaves_kept: 0,
            leaf_side_scale: 1.0,
            axes_dropped: 0,
            twig_areas: None,
        }],
        leaves: Vec::new(),
        crown_centre_m: (Vec3::from(lo) + Vec3::from(hi)) * 0.5,
        extent_m,
        trunk_base_m: Vec3::ZERO,
        impostor: None,
    };
    Some((plant, preset))
}

#[derive(Default)]
struct Builder {
    mesh: CpuMesh,
}

impl Builder {
    fn vertex(&mut self, p: Vec3, n: Vec3, t: Vec3, uv: [f32; 2]) -> u32 {
        let m = &mut self.mesh;
        m.positions.push(p.to_array());
        m.normals.push(n.normalize_or(Vec3::Y).to_array());
        m.tangents.push(t.normalize_or(Vec3::X).extend(1.0).to_array());
        m.uvs.push(uv);
        (m.positions.len() - 1) as u32
    }

    /// Two triangles of the quad a b c d (counter-clockwise seen from its front).
    fn quad(&mut self, a: u32, b: u32, c: u32, d: u32) {
        self.mesh.indices.extend([a, b, c, a, c, d]);
    }

    /// A vertical side from radius `r0` at `base` to `r1` at `height_m` above it (a cone when
    /// `r1` is 0), shaded smooth round it.
    fn side(&mut self, base: Vec3, r0: f32, r1: f32, height_m: f32) {
        // The slant tilts the normal up by the side's slope.
        let slope = (r0 - r1) / height_m.max(1e-6);
        let first = self.mesh.positions.len() as u32;
        for k in 0..=SEGMENTS {
            let a = std::f32::consts::TAU * k as f32 / SEGMENTS as f32;
            let out = Vec3::new(a.cos(), 0.0, -a.sin());
            let n = out + Vec3::Y * slope;
            let t = Vec3::Y.cross(out);
            let u = a * r0;
            self.vertex(base + out * r0, n, t, [u, 0.0]);
            self.vertex(base + out * r1 + Vec3::Y * height_m, n, t, [u, -height_m]);
        }
        for k in 0..SEGMENTS {
            let (b0, t0, b1, t1) = (first + 2 * k, first + 2 * k + 1, first + 2 * k + 2, first + 2 * k + 3);
            self.mesh.indices.extend([b0, b1, t1]);
            // A cone's top edge is its apex: the quad's other half has no area there.
            if r1 > 0.0 {
                self.mesh.indices.extend([b0, t1, t0]);
            }
        }
    }

    /// A flat disc of radius `r` at `centre`, facing `n` (±Y).
    fn disc(&mut self, centre: Vec3, r: f32, n: Vec3) {
        let mid = self.vertex(centre, n, Vec3::X, [0.0, 0.0]);
        let first = self.mesh.positions.len() as u32;
        for k in 0..SEGMENTS {
            let a = std::f32::consts::TAU * k as f32 / SEGMENTS as f32;
            let d = Vec3::new(a.cos(), 0.0, -a.sin()) * r;
            self.vertex(centre + d, n, Vec3::X, [d.x, d.z]);
        }
        for k in 0..SEGMENTS {
            let (a, b) = (first + k, first + (k + 1) % SEGMENTS);
            // Counter-clockwise seen from above goes with increasing angle here.
            if n.y > 0.0 {
                self.mesh.indices.extend([mid, a, b]);
            } else {
                self.mesh.indices.extend([mid, b, a]);
            }
        }
    }

    /// An ellipsoid with semi-axes `radii` about `centre` (normals from its implicit surface).
    fn ellipsoid(&mut self, centre: Vec3, radii: Vec3) {
        let first = self.mesh.positions.len() as u32;
        let radii = radii.max(Vec3::splat(1e-6));
        for i in 0..=RINGS {
            let polar = std::f32::consts::PI * i as f32 / RINGS as f32;
            for k in 0..=SEGMENTS {
                let a = std::f32::consts::TAU * k as f32 / SEGMENTS as f32;
                let d = Vec3::new(polar.sin() * a.cos(), polar.cos(), -polar.sin() * a.sin());
                let t = Vec3::new(-a.sin(), 0.0, -a.cos());
                self.vertex(centre + d * radii, d / radii, t, [a * radii.x, -polar * radii.y]);
            }
        }
        let row = SEGMENTS + 1;
        for i in 0..RINGS {
            for k in 0..SEGMENTS {
                let (a, b) = (first + i * row + k, first + (i + 1) * row + k);
                // Next to a pole one triangle of the quad has no area: leave it out.
                if i > 0 {
                    self.mesh.indices.extend([a, b + 1, a + 1]);
                }
                if i + 1 < RINGS {
                    self.mesh.indices.extend([a, b, b + 1]);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every triangle faces away from `inside` (its winding's normal points outward), and the
    /// mesh's extent matches the shape's bounds.
    fn check_closed_outward(shape: Shape, inside: Vec3) {
        let m = solid_mesh(&shape);
        let p = |i: u32| Vec3::from(m.positions[i as usize]);
        for t in m.indices.chunks_exact(3) {
            let (a, b, c) = (p(t[0]), p(t[1]), p(t[2]));
            let n = (b - a).cross(c - a);
            let centroid = (a + b + c) / 3.0;
            assert!(
                n.dot(centroid - inside) > 0.0,
                "{shape:?}: a triangle faces inward: {a} {b} {c}"
            );
            let shading = Vec3::from(m.normals[t[0] as usize]);
            assert!(shading.dot(n) > 0.0, "{shape:?}: normals disagree with the winding");
        }
        let (lo, hi) = shape.bounds_m();
        let (mut mlo, mut mhi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
        for q in &m.positions {
            mlo = mlo.min(Vec3::from(*q));
            mhi = mhi.max(Vec3::from(*q));
        }
        assert!(
            mlo.abs_diff_eq(lo, 1e-3) && mhi.abs_diff_eq(hi, 1e-3),
            "{shape:?}: mesh {mlo} {mhi}, shape {lo} {hi}"
        );
        assert_eq!(m.tangents.len(), m.positions.len());
        assert_eq!(m.uvs.len(), m.positions.len());
    }

    #[test]
    fn every_shape_is_closed_faces_out_and_fills_its_bounds() {
        check_closed_outward(
            Shape::Box {
                centre_m: Vec3::new(0.0, 5.0, 0.0),
                half_extents_m: Vec3::new(6.0, 5.0, 4.0),
            },
            Vec3::new(0.0, 5.0, 0.0),
        );
        check_closed_outward(
            Shape::Cylinder {
                base_centre_m: Vec3::new(2.0, 0.0, -1.0),
                radius_m: 0.3,
                height_m: 4.0,
            },
            Vec3::new(2.0, 2.0, -1.0),
        );
        check_closed_outward(
            Shape::Cone {
                base_centre_m: Vec3::ZERO,
                radius_m: 2.0,
                height_m: 3.0,
            },
            Vec3::new(0.0, 1.0, 0.0),
        );
        check_closed_outward(
            Shape::Sphere {
                centre_m: Vec3::new(0.0, 1.0, 0.0),
                radius_m: 1.0,
            },
            Vec3::new(0.0, 1.0, 0.0),
        );
        check_closed_outward(
            Shape::Ellipsoid {
                centre_m: Vec3::ZERO,
                radii_m: Vec3::new(3.0, 1.0, 2.0),
            },
            Vec3::ZERO,
        );
    }
}
