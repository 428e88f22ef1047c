//! The benchmark tree: what `sylva bench` and `cargo bench` grow to measure growth speed and
//! memory, a broad tree in open space (shadow propagation) or in a big box of markers.

use crate::model::environment::EnvironmentKind;
use crate::model::environment::volume::{GrowthVolume, Shape};
use crate::model::preset::Preset;

/// The preset the bench grows: a broad tree in open space (shadow) or in a big box of markers.
pub fn bench_preset(kind: EnvironmentKind, internodes: u32) -> Preset {
    let mut p = Preset {
        name: match kind {
            EnvironmentKind::ShadowPropagation => "bench-shadow".into(),
            EnvironmentKind::SpaceColonisation => "bench-space".into(),
        },
        ..Default::default()
    };
    p.growth.iterations = 10_000;
    p.growth.max_internodes = internodes;
    p.allocation.lambda_start = 0.5;
    p.allocation.lambda_end = 0.5;
    p.shedding.enabled = false;
    p.environment.kind = kind;
    if kind == EnvironmentKind::SpaceColonisation {
        p.environment.markers.density_per_m3 = 1500.0;
        p.environment.markers.occupancy_radius_internodes = 1.0;
        // A box holding about ten markers per internode wanted.
        let density = p.environment.markers.density_per_m3 as f32;
        let side = (10.0 * internodes as f32 / (8.0 * density)).cbrt().max(0.5);
        p.volume = Some(GrowthVolume {
            shapes: vec![Shape::Box {
                centre_m: glam::Vec3::new(0.0, side, 0.0),
                half_extents_m: glam::Vec3::splat(side),
            }],
            ..Default::default()
        });
    }
    p
}
