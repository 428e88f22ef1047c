//! Growth volumes: a union of shapes, minus obstacles, edited by painted brush strokes.
//!
//! Everything is a signed distance in plant space (negative inside), so "inside", "how far
//! outside" and "within one internode of" are one query. Strokes apply in order on top of the
//! shapes (a later add re-fills what an earlier erase removed); obstacles subtract last. Adding a
//! stamp is a push onto a Vec.

use glam::Vec3;
use serde::{Deserialize, Serialize};

use crate::model::options::{FieldProblem, Kind, OptionValue};

/// One primitive, axis-aligned, Y up, plant space (m).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Shape {
    /// A ball.
    Sphere {
        /// Centre (m).
        centre_m: Vec3,
        /// Radius (m).
        radius_m: f32,
    },
    /// An axis-aligned ellipsoid.
    Ellipsoid {
        /// Centre (m).
        centre_m: Vec3,
        /// Semi-axes along x, y, z (m).
        radii_m: Vec3,
    },
    /// An axis-aligned box.
    Box {
        /// Centre (m).
        centre_m: Vec3,
        /// Half the edge lengths along x, y, z (m).
        half_extents_m: Vec3,
    },
    /// A vertical capped cylinder standing on `base_centre_m`.
    Cylinder {
        /// Centre of the bottom disc (m).
        base_centre_m: Vec3,
        /// Radius (m).
        radius_m: f32,
        /// Height (m).
        height_m: f32,
    },
    /// A vertical cone: disc of `radius_m` at `base_centre_m`, apex `height_m` above.
    Cone {
        /// Centre of the bottom disc (m).
        base_centre_m: Vec3,
        /// Base radius (m).
        radius_m: f32,
        /// Height of the apex above the base (m).
        height_m: f32,
    },
}

impl Shape {
    /// Signed distance (m), negative inside. Exact for sphere, box, cylinder and cone; a
    /// conservative bound for the ellipsoid.
    pub fn signed_distance_m(&self, p: Vec3) -> f32 {
        match *self {
            Shape::Sphere { centre_m, radius_m } => (p - centre_m).length() - radius_m,
            Shape::Ellipsoid { centre_m, radii_m } => {
                let r = radii_m.max(Vec3::splat(1e-9));
                let q = p - centre_m;
                let k0 = (q / r).length();
                let k1 = (q / (r * r)).length();
                if k1 <= 1e-20 {
                    -r.min_element()
                } else {
                    k0 * (k0 - 1.0) / k1
                }
            }
            Shape::Box {
                centre_m,
                half_extents_m,
            } => {
                let q = (p - centre_m).abs() - half_extents_m;
                q.max(Vec3::ZERO).length() + q.max_element().min(0.0)
            }
            Shape::Cylinder {
                base_centre_m,
                radius_m,
                height_m,
            } => {
                let q = p - base_centre_m;
                let half = 0.5 * height_m;
                let d_r = Vec3::new(q.x, 0.0, q.z).length() - radius_m;
                let d_y = (q.y - half).abs() - half;
                let outside = glam::Vec2::new(d_r.max(0.0), d_y.max(0.0)).length();
                outside + d_r.max(d_y).min(0.0)
            }
            Shape::Cone {
                base_centre_m,
                radius_m,
                height_m,
            } => cone_distance(p - base_centre_m, radius_m, height_m),
        }
    }

    /// Axis-aligned bounds (min, max) in plant space (m).
    pub fn bounds_m(&self) -> (Vec3, Vec3) {
        match *self {
            Shape::Sphere { centre_m, radius_m } => (centre_m - radius_m, centre_m + radius_m),
            Shape::Ellipsoid { centre_m, radii_m } => (centre_m - radii_m, centre_m + radii_m),
            Shape::Box {
                centre_m,
                half_extents_m,
            } => (centre_m - half_extents_m, centre_m + half_extents_m),
            Shape::Cylinder {
                base_centre_m,
                radius_m,
                height_m,
            }
            | Shape::Cone {
                base_centre_m,
                radius_m,
                height_m,
            } => (
                base_centre_m - Vec3::new(radius_m, 0.0, radius_m),
                base_centre_m + Vec3::new(radius_m, height_m, radius_m),
            ),
        }
    }
}

impl Shape {
    /// Its numbers as a preset file names them: where it sits (`centre_m` or `base_centre_m`)
    /// and its sizes (`radius_m`, `radii_m[1]`, `height_m`, ...), for the checks that each must
    /// pass.
    pub(crate) fn numbers(&self) -> ((&'static str, Vec3), Vec<(&'static str, f32)>) {
        match *self {
            Shape::Sphere { centre_m, radius_m } => (("centre_m", centre_m), vec![("radius_m", radius_m)]),
            Shape::Ellipsoid { centre_m, radii_m } => (
                ("centre_m", centre_m),
                vec![
                    ("radii_m[0]", radii_m.x),
                    ("radii_m[1]", radii_m.y),
                    ("radii_m[2]", radii_m.z),
                ],
            ),
            Shape::Box {
                centre_m,
                half_extents_m: h,
            } => (
                ("centre_m", centre_m),
                vec![
                    ("half_extents_m[0]", h.x),
                    ("half_extents_m[1]", h.y),
                    ("half_extents_m[2]", h.z),
                ],
            ),
            Shape::Cylinder {
                base_centre_m,
                radius_m,
                height_m,
            }
            | Shape::Cone {
                base_centre_m,
                radius_m,
                height_m,
            } => (
                ("base_centre_m", base_centre_m),
                vec![("radius_m", radius_m), ("height_m", height_m)],
            ),
        }
    }
}

/// Exact distance to a solid cone with base radius `r` on y = 0 and apex at y = `h`.
fn cone_distance(q: Vec3, r: f32, h: f32) -> f32 {
    // 2-D problem in (radial distance, height): the triangle (0,0)-(r,0)-(0,h).
    let w = glam::Vec2::new(Vec3::new(q.x, 0.0, q.z).length(), q.y);
    let a = glam::Vec2::new(r, 0.0);
    let b = glam::Vec2::new(0.0, h);
    // Distance to the slanted edge a→b and to the base segment (0,0)→a.
    let ab = b - a;
    let t = ((w - a).dot(ab) / ab.length_squared().max(1e-20)).clamp(0.0, 1.0);
    let d_slant = (w - (a + ab * t)).length();
    let d_base = (w - glam::Vec2::new(w.x.clamp(0.0, r), 0.0)).length();
    let d = d_slant.min(d_base);
    let inside = w.y >= 0.0 && w.y <= h && w.x <= r * (1.0 - w.y / h.max(1e-20));
    if inside { -d } else { d }
}

/// Whether a brush stamp adds volume or erases it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum StrokeMode {
    /// Adds the stamp's ball to the volume.
    Add,
    /// Removes the stamp's ball from the volume.
    Erase,
}

/// One painted brush stamp: a ball that adds or erases.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BrushStamp {
    /// Centre (m, plant space).
    pub centre_m: Vec3,
    /// Radius (m).
    pub radius_m: f32,
    /// Add or erase.
    pub mode: StrokeMode,
}

/// Where a plant may grow.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Default)]
#[serde(default, deny_unknown_fields)]
pub struct GrowthVolume {
    /// Shapes whose union is the volume.
    pub shapes: Vec<Shape>,
    /// Painted stamps, applied in order on top of `shapes`.
    pub strokes: Vec<BrushStamp>,
    /// Shapes subtracted last (walls, buildings, other plants).
    pub obstacles: Vec<Shape>,
}

impl GrowthVolume {
    /// A volume of one sphere (m, plant space).
    pub fn sphere(centre_m: Vec3, radius_m: f32) -> Self {
        Self {
            shapes: vec![Shape::Sphere { centre_m, radius_m }],
            ..Default::default()
        }
    }

    /// Signed distance to the volume (m), negative inside; `+inf` when the volume is empty.
    pub fn signed_distance_m(&self, p: Vec3) -> f32 {
        let mut d = f32::INFINITY;
        for s in &self.shapes {
            d = d.min(s.signed_distance_m(p));
        }
        for stamp in &self.strokes {
            let ds = (p - stamp.centre_m).length() - stamp.radius_m;
            d = match stamp.mode {
                StrokeMode::Add => d.min(ds),
                StrokeMode::Erase => d.max(-ds),
            };
        }
        for o in &self.obstacles {
            d = d.max(-o.signed_distance_m(p));
        }
        d
    }

    /// True if `p` (plant space, m) is inside.
    pub fn contains(&self, p: Vec3) -> bool {
        self.signed_distance_m(p) <= 0.0
    }

    /// Appends a painted stamp (what the editor's brush does).
    pub fn add_stamp(&mut self, stamp: BrushStamp) {
        self.strokes.push(stamp);
    }

    /// Bounds (min, max) of everything that can be inside: shapes and add-stamps. `None` when
    /// nothing can be.
    pub fn bounds_m(&self) -> Option<(Vec3, Vec3)> {
        let boxes = self.shapes.iter().map(Shape::bounds_m).chain(
            self.strokes
                .iter()
                .filter(|s| s.mode == StrokeMode::Add)
                .map(|s| (s.centre_m - s.radius_m, s.centre_m + s.radius_m)),
        );
        boxes.fold(None, |acc, (lo, hi)| match acc {
            None => Some((lo, hi)),
            Some((a, b)) => Some((a.min(lo), b.max(hi))),
        })
    }
}

/// Largest size and coordinate a volume's shapes and stamps may have (m).
const VOLUME_LIMIT_M: f64 = 1e5;

impl OptionValue for Option<GrowthVolume> {
    const KIND: Kind = Kind::Volume;

    /// Every shape and stamp finite, sizes greater than 0, all within 1e5 m.
    fn check(&self, path: &str, _range: Option<(f64, f64)>, out: &mut Vec<FieldProblem>) {
        let Some(v) = self else { return };
        for (list, name) in [(&v.shapes, "shapes"), (&v.obstacles, "obstacles")] {
            for (i, s) in list.iter().enumerate() {
                check_shape(out, &format!("{path}.{name}[{i}]"), s);
            }
        }
        for (i, s) in v.strokes.iter().enumerate() {
            let at = format!("{path}.strokes[{i}]");
            finite3(out, &format!("{at}.centre_m"), s.centre_m);
            positive(out, &format!("{at}.radius_m"), s.radius_m);
        }
    }
}

/// Every number of `s` finite and every size positive, each problem named under `path`.
pub(crate) fn check_shape(out: &mut Vec<FieldProblem>, path: &str, s: &Shape) {
    let ((at_name, at), sizes) = s.numbers();
    finite3(out, &format!("{path}.{at_name}"), at);
    for (name, size) in sizes {
        positive(out, &format!("{path}.{name}"), size);
    }
}

fn positive(out: &mut Vec<FieldProblem>, path: &str, v: f32) {
    if !(v > 0.0 && v <= VOLUME_LIMIT_M as f32) {
        out.push(FieldProblem {
            path: path.into(),
            value: format!("{v}"),
            expected: format!("greater than 0, at most {VOLUME_LIMIT_M}"),
        });
    }
}

fn finite3(out: &mut Vec<FieldProblem>, path: &str, v: Vec3) {
    if v.to_array().iter().any(|x| !(x.abs() as f64 <= VOLUME_LIMIT_M)) {
        out.push(FieldProblem {
            path: path.into(),
            value: format!("{:?}", v.as_dvec3().to_array()),
            expected: format!("finite, |x| ≤ {VOLUME_LIMIT_M}"),
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_volume_check_names_every_bad_number_by_its_path() {
        let bad = Vec3::new(f32::NAN, 0.0, 0.0);
        let volume = Some(GrowthVolume {
            shapes: vec![
                Shape::Sphere {
                    centre_m: bad,
                    radius_m: 0.0,
                },
                Shape::Ellipsoid {
                    centre_m: Vec3::ZERO,
                    radii_m: Vec3::new(1.0, -1.0, 2e5),
                },
                Shape::Box {
                    centre_m: Vec3::ZERO,
                    half_extents_m: Vec3::new(1.0, 1.0, f32::INFINITY),
                },
                Shape::Cone {
                    base_centre_m: Vec3::splat(2e5),
                    radius_m: 1.0,
                    height_m: f32::NAN,
                },
            ],
            strokes: vec![BrushStamp {
                centre_m: Vec3::ZERO,
                radius_m: -0.5,
                mode: StrokeMode::Add,
            }],
            obstacles: vec![Shape::Cylinder {
                base_centre_m: Vec3::ZERO,
                radius_m: 1.0,
                height_m: 0.0,
            }],
        });
        let mut problems = Vec::new();
        volume.check("volume", None, &mut problems);
        let paths: Vec<&str> = problems.iter().map(|p| p.path.as_str()).collect();
        assert_eq!(
            paths,
            [
                "volume.shapes[0].centre_m",
                "volume.shapes[0].radius_m",
                "volume.shapes[1].radii_m[1]",
                "volume.shapes[1].radii_m[2]",
                "volume.shapes[2].half_extents_m[2]",
                "volume.shapes[3].base_centre_m",
                "volume.shapes[3].height_m",
                "volume.obstacles[0].height_m",
                "volume.strokes[0].radius_m",
            ]
        );
        let mut none = Vec::new();
        Some(GrowthVolume::sphere(Vec3::Y, 1.0)).check("volume", None, &mut none);
        None::<GrowthVolume>.check("volume", None, &mut none);
        assert!(none.is_empty(), "{none:?}");
    }

    #[test]
    fn shapes_inside_outside() {
        let shapes = [
            Shape::Sphere {
                centre_m: Vec3::Y,
                radius_m: 1.0,
            },
            Shape::Ellipsoid {
                centre_m: Vec3::Y,
                radii_m: Vec3::new(1.0, 0.5, 2.0),
            },
            Shape::Box {
                centre_m: Vec3::Y,
                half_extents_m: Vec3::splat(0.5),
            },
            Shape::Cylinder {
                base_centre_m: Vec3::ZERO,
                radius_m: 0.5,
                height_m: 2.0,
            },
            Shape::Cone {
                base_centre_m: Vec3::ZERO,
                radius_m: 1.0,
                height_m: 2.0,
            },
        ];
        for s in &shapes {
            assert!(s.signed_distance_m(Vec3::new(0.0, 0.9, 0.0)) < 0.0, "{s:?}");
            assert!(s.signed_distance_m(Vec3::new(5.0, 0.9, 0.0)) > 0.0, "{s:?}");
            let (lo, hi) = s.bounds_m();
            assert!(lo.cmple(hi).all());
        }
        let cone = &shapes[4];
        assert!((cone.signed_distance_m(Vec3::new(0.0, 3.0, 0.0)) - 1.0).abs() < 1e-5);
        assert!((cone.signed_distance_m(Vec3::new(0.0, -1.0, 0.0)) - 1.0).abs() < 1e-5);
        assert!((shapes[3].signed_distance_m(Vec3::new(1.5, 1.0, 0.0)) - 1.0).abs() < 1e-5);
        assert!((shapes[2].signed_distance_m(Vec3::new(0.0, 3.0, 0.0)) - 1.5).abs() < 1e-5);
    }

    #[test]
    fn strokes_apply_in_order_and_obstacles_last() {
        let mut v = GrowthVolume::sphere(Vec3::ZERO, 1.0);
        assert!(v.contains(Vec3::ZERO));
        v.add_stamp(BrushStamp {
            centre_m: Vec3::ZERO,
            radius_m: 0.5,
            mode: StrokeMode::Erase,
        });
        assert!(!v.contains(Vec3::ZERO));
        assert!(v.contains(Vec3::new(0.8, 0.0, 0.0)));
        v.add_stamp(BrushStamp {
            centre_m: Vec3::ZERO,
            radius_m: 0.2,
            mode: StrokeMode::Add,
        });
        assert!(v.contains(Vec3::ZERO));
        v.add_stamp(BrushStamp {
            centre_m: Vec3::X * 3.0,
            radius_m: 0.5,
            mode: StrokeMode::Add,
        });
        assert!(v.contains(Vec3::X * 3.0));
        v.obstacles.push(Shape::Box {
            centre_m: Vec3::ZERO,
            half_extents_m: Vec3::splat(0.1),
        });
        assert!(!v.contains(Vec3::ZERO));
        let (lo, hi) = v.bounds_m().unwrap();
        assert_eq!(lo, Vec3::splat(-1.0));
        assert_eq!(hi, Vec3::new(3.5, 1.0, 1.0));
    }

    #[test]
    fn empty_volume_contains_nothing() {
        let v = GrowthVolume::default();
        assert!(!v.contains(Vec3::ZERO));
        assert!(v.bounds_m().is_none());
    }
}
