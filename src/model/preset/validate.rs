//! Range checks for every preset option, reporting every problem with its field path.

use std::fmt;

use super::options::{FORMAT_VERSION, Preset};
use crate::model::environment::volume::Shape;

/// One out-of-range value.
#[derive(Clone, Debug, PartialEq)]
pub struct FieldProblem {
    /// Dotted field path, e.g. `allocation.lambda_start`.
    pub path: String,
    /// The offending value, as text.
    pub value: String,
    /// What was expected, e.g. `0 to 1`.
    pub expected: String,
}

impl fmt::Display for FieldProblem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} = {} is out of range (expected {})",
            self.path, self.value, self.expected
        )
    }
}

struct Checker(Vec<FieldProblem>);

impl Checker {
    /// An f32 option: compared and shown in f32, so a documented bound such as 1e-4 is itself valid.
    fn range(&mut self, path: &str, v: f32, lo: f64, hi: f64) {
        if !(v >= lo as f32 && v <= hi as f32) {
            self.0.push(FieldProblem {
                path: path.into(),
                value: format!("{v}"),
                expected: format!("{lo} to {hi}"),
            });
        }
    }
    /// An integer or f64 option.
    fn range64(&mut self, path: &str, v: f64, lo: f64, hi: f64) {
        if !(v >= lo && v <= hi) {
            self.0.push(FieldProblem {
                path: path.into(),
                value: format!("{v}"),
                expected: format!("{lo} to {hi}"),
            });
        }
    }
    fn positive(&mut self, path: &str, v: f32, hi: f64) {
        if !(v > 0.0 && v <= hi as f32) {
            self.0.push(FieldProblem {
                path: path.into(),
                value: format!("{v}"),
                expected: format!("greater than 0, at most {hi}"),
            });
        }
    }
    fn finite3(&mut self, path: &str, v: [f64; 3], limit: f64) {
        if v.iter().any(|x| !(x.abs() <= limit)) {
            self.0.push(FieldProblem {
                path: path.into(),
                value: format!("{v:?}"),
                expected: format!("finite, |x| ≤ {limit}"),
            });
        }
    }
}

/// Every out-of-range value in `p` (empty when the preset is valid).
pub fn validate(p: &Preset) -> Vec<FieldProblem> {
    use std::f64::consts::{PI, TAU};
    let mut c = Checker(Vec::new());
    if p.format_version != FORMAT_VERSION {
        c.0.push(FieldProblem {
            path: "format_version".into(),
            value: p.format_version.to_string(),
            expected: format!("{FORMAT_VERSION}"),
        });
    }
    let g = &p.growth;
    c.range64("growth.iterations", g.iterations as f64, 0.0, 10_000.0);
    c.range("growth.internode_length_m", g.internode_length_m, 1e-4, 100.0);
    c.range64("growth.max_internodes", g.max_internodes as f64, 1.0, 50_000_000.0);
    c.range64(
        "growth.max_metamers_per_shoot",
        g.max_metamers_per_shoot as f64,
        1.0,
        1000.0,
    );
    c.finite3("growth.origin_world_m", g.origin_world_m, 1e9);

    let s = &p.environment.shadow;
    c.range("environment.shadow.voxel_size_m", s.voxel_size_m, 1e-4, 100.0);
    c.range("environment.shadow.shadow_a", s.shadow_a, 1e-4, 100.0);
    c.range("environment.shadow.shadow_b", s.shadow_b, 1.0001, 100.0);
    c.range64("environment.shadow.q_max", s.q_max as f64, 0.0, 32.0);
    c.range("environment.shadow.full_light", s.full_light, 0.0, 100.0);
    c.range64(
        "environment.shadow.perception_radius_voxels",
        s.perception_radius_voxels as f64,
        1.0,
        4.0,
    );
    c.range(
        "environment.shadow.perception_half_angle_rad",
        s.perception_half_angle_rad,
        0.01,
        PI,
    );
    c.range64("environment.shadow.max_grid_voxels", s.max_grid_voxels as f64, 1.0, 1e9);

    let m = &p.environment.markers;
    c.range64("environment.markers.density_per_m3", m.density_per_m3, 1e-3, 1e9);
    // Runions et al. 2007: the kill distance must be below the influence radius, or every marker
    // a bud could perceive is deleted first and nothing grows.
    if m.occupancy_radius_internodes >= m.perception_radius_internodes {
        c.0.push(FieldProblem {
            path: "environment.markers.occupancy_radius_internodes".into(),
            value: m.occupancy_radius_internodes.to_string(),
            expected: format!(
                "less than environment.markers.perception_radius_internodes = {}",
                m.perception_radius_internodes
            ),
        });
    }
    c.range(
        "environment.markers.occupancy_radius_internodes",
        m.occupancy_radius_internodes,
        0.5,
        100.0,
    );
    c.range(
        "environment.markers.perception_radius_internodes",
        m.perception_radius_internodes,
        0.01,
        100.0,
    );
    c.range(
        "environment.markers.perception_half_angle_rad",
        m.perception_half_angle_rad,
        0.01,
        PI,
    );
    c.range64("environment.markers.max_markers", m.max_markers as f64, 1.0, 2e8);

    let a = &p.allocation;
    c.range("allocation.alpha", a.alpha, 0.0, 1000.0);
    c.range("allocation.lambda_start", a.lambda_start, 0.0, 1.0);
    c.range("allocation.lambda_end", a.lambda_end, 0.0, 1.0);
    c.range("allocation.priority_w_max", a.priority_w_max, 0.0, 1000.0);
    c.range("allocation.priority_w_min", a.priority_w_min, 0.0, 1000.0);
    c.range("allocation.priority_kappa", a.priority_kappa, 0.0, 1.0);

    let d = &p.direction;
    c.range("direction.environment_weight", d.environment_weight, 0.0, 100.0);
    c.range("direction.trunk_tropism", d.trunk_tropism, -100.0, 100.0);
    c.range("direction.branch_tropism", d.branch_tropism, -100.0, 100.0);
    c.range(
        "direction.branch_tropism_per_order",
        d.branch_tropism_per_order,
        -100.0,
        100.0,
    );
    c.range("direction.branching_angle_rad", d.branching_angle_rad, 0.0, PI);
    c.range("direction.divergence_angle_rad", d.divergence_angle_rad, 0.0, TAU);
    c.range("direction.random_deviation_rad", d.random_deviation_rad, 0.0, 1.0);

    let sh = &p.shedding;
    c.range(
        "shedding.light_per_internode_threshold",
        sh.light_per_internode_threshold,
        0.0,
        100.0,
    );
    c.range64(
        "shedding.min_age_iterations",
        sh.min_age_iterations as f64,
        0.0,
        10_000.0,
    );

    c.range("pipe.exponent", p.pipe.exponent, 1.0, 4.0);
    c.range("pipe.tip_radius_m", p.pipe.tip_radius_m, 1e-6, 10.0);

    let g = &p.geometry;
    c.range("geometry.chord_tolerance_m", g.chord_tolerance_m, 1e-5, 1.0);
    c.range64("geometry.min_sides", g.min_sides as f64, 3.0, 64.0);
    c.range64("geometry.max_sides", g.max_sides as f64, 3.0, 256.0);
    if g.max_sides < g.min_sides {
        c.0.push(FieldProblem {
            path: "geometry.max_sides".into(),
            value: g.max_sides.to_string(),
            expected: format!("at least geometry.min_sides = {}", g.min_sides),
        });
    }
    c.range64(
        "geometry.samples_per_internode",
        g.samples_per_internode as f64,
        1.0,
        16.0,
    );
    c.range("geometry.bark_tile_m", g.bark_tile_m, 1e-3, 100.0);
    c.range("geometry.min_radius_m", g.min_radius_m, 0.0, 10.0);

    let l = &p.leaves;
    c.range64("leaves.per_node", l.per_node as f64, 1.0, 16.0);
    c.range64("leaves.cluster_size", l.cluster_size as f64, 1.0, 256.0);
    c.range64("leaves.max_age_iterations", l.max_age_iterations as f64, 1.0, 10_000.0);
    c.range("leaves.max_branch_radius_m", l.max_branch_radius_m, 0.0, 10.0);
    c.range("leaves.length_m", l.length_m, 1e-4, 10.0);
    c.range("leaves.width_ratio", l.width_ratio, 0.01, 4.0);
    c.range("leaves.size_variation", l.size_variation, 0.0, 0.9);
    c.range("leaves.petiole_length_m", l.petiole_length_m, 0.0, 10.0);
    c.range("leaves.petiole_angle_rad", l.petiole_angle_rad, 0.0, PI);
    c.range("leaves.light_bend", l.light_bend, 0.0, 1.0);
    c.range("leaves.roll_jitter_rad", l.roll_jitter_rad, 0.0, PI);
    c.range("leaves.outward_normals", l.outward_normals, 0.0, 1.0);
    c.range("leaves.alpha_cutoff", l.alpha_cutoff, 0.01, 0.99);
    c.range("leaves.transmission", l.transmission, 0.0, 1.0);
    for k in 0..3 {
        c.range(&format!("leaves.colour[{k}]"), l.colour[k], 0.0, 1.0);
        c.range(
            &format!("leaves.transmission_colour[{k}]"),
            l.transmission_colour[k],
            0.0,
            1.0,
        );
    }

    let o = &p.lod;
    c.range64("lod.levels", o.levels as f64, 1.0, 8.0);
    c.range("lod.full_detail_height_px", o.full_detail_height_px, 1.0, 100_000.0);
    c.range("lod.half_leaves_size_ratio", o.half_leaves_size_ratio, 0.05, 0.9);
    c.range("lod.tolerance_px", o.tolerance_px, 0.01, 100.0);
    c.range("lod.twig_cut_px", o.twig_cut_px, 0.0, 100.0);
    c.range("lod.min_kept_fraction", o.min_kept_fraction, 0.001, 1.0);
    c.range(
        "lod.reference_screen_height_px",
        o.reference_screen_height_px,
        1.0,
        100_000.0,
    );

    if let Some(v) = &p.volume {
        let lim = 1e5;
        for (list, name) in [(&v.shapes, "volume.shapes"), (&v.obstacles, "volume.obstacles")] {
            for (i, s) in list.iter().enumerate() {
                let path = format!("{name}[{i}]");
                check_shape(&mut c, &path, s, lim);
            }
        }
        for (i, s) in v.strokes.iter().enumerate() {
            let path = format!("volume.strokes[{i}]");
            c.finite3(&format!("{path}.centre_m"), s.centre_m.as_dvec3().to_array(), lim);
            c.positive(&format!("{path}.radius_m"), s.radius_m, lim);
        }
    }
    c.0
}

fn check_shape(c: &mut Checker, path: &str, s: &Shape, lim: f64) {
    let v3 = |v: glam::Vec3| v.as_dvec3().to_array();
    match s {
        Shape::Sphere { centre_m, radius_m } => {
            c.finite3(&format!("{path}.centre_m"), v3(*centre_m), lim);
            c.positive(&format!("{path}.radius_m"), *radius_m, lim);
        }
        Shape::Ellipsoid { centre_m, radii_m } => {
            c.finite3(&format!("{path}.centre_m"), v3(*centre_m), lim);
            for (k, r) in radii_m.to_array().iter().enumerate() {
                c.positive(&format!("{path}.radii_m[{k}]"), *r, lim);
            }
        }
        Shape::Box {
            centre_m,
            half_extents_m,
        } => {
            c.finite3(&format!("{path}.centre_m"), v3(*centre_m), lim);
            for (k, r) in half_extents_m.to_array().iter().enumerate() {
                c.positive(&format!("{path}.half_extents_m[{k}]"), *r, lim);
            }
        }
        Shape::Cylinder {
            base_centre_m,
            radius_m,
            height_m,
        }
        | Shape::Cone {
            base_centre_m,
            radius_m,
            height_m,
        } => {
            c.finite3(&format!("{path}.base_centre_m"), v3(*base_centre_m), lim);
            c.positive(&format!("{path}.radius_m"), *radius_m, lim);
            c.positive(&format!("{path}.height_m"), *height_m, lim);
        }
    }
}
