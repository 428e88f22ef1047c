//! Environments that give every bud an exposure `Q` and an optimal growth direction `V`.

pub mod brush;
pub(crate) mod markers;
pub mod ray;
pub(crate) mod shadow_grid;
#[cfg(test)]
mod test_support;
pub mod volume;

use glam::Vec3;
use rayon::prelude::*;
use thiserror::Error;

use crate::model::options::{choice, options};
pub use markers::MarkerOptions;
use markers::MarkerSet;
pub(crate) use shadow_grid::CasterId;
use shadow_grid::ShadowGrid;
pub use shadow_grid::ShadowOptions;

choice! {
    /// The two environments of Pałubicki et al. 2009.
    pub enum EnvironmentKind {
        /// Shadow propagation in a voxel grid: light exposure is continuous.
        ShadowPropagation,
        /// Space colonisation: buds compete for marker points; exposure is 0 or 1.
        SpaceColonisation,
    }
}

options! {
    /// Environment choice and settings for both kinds.
    pub struct EnvironmentOptions {
        /// Which environment computes exposure `Q` and direction `V`.
        kind: EnvironmentKind = EnvironmentKind::ShadowPropagation,
        /// Shadow propagation settings (used when `kind` is ShadowPropagation).
        shadow: ShadowOptions = ShadowOptions::default(),
        /// Space colonisation settings (used when `kind` is SpaceColonisation).
        markers: MarkerOptions = MarkerOptions::default(),
    }
}

/// Failures of an environment, each naming the option to change.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum EnvironmentError {
    /// The shadow grid would exceed its voxel budget.
    #[error(
        "shadow grid would need {voxels} voxels (limit environment.shadow.max_grid_voxels = {max}); \
         raise environment.shadow.voxel_size_m (now {voxel_size_m} m) or the limit"
    )]
    GridTooLarge {
        /// Voxels needed.
        voxels: u64,
        /// The limit.
        max: u64,
        /// Current voxel size (m).
        voxel_size_m: f32,
    },
    /// A voxel's shadow passed the largest value the grid stores.
    #[error(
        "shadow in one voxel passed {max:.0} units: lower environment.shadow.shadow_a, shade_depth_m or \
         shade_half_depth_m (each node adds a·2^(−d/h) to every voxel of its pyramid, down to depth d = \
         shade_depth_m)"
    )]
    ShadowOverflow {
        /// Largest storable shadow.
        max: f64,
    },
    /// Marker sampling would exceed its budget.
    #[error(
        "growth volume would get {markers:.0} markers (limit environment.markers.max_markers = {max}); \
         lower environment.markers.density_per_m3 or shrink the volume"
    )]
    TooManyMarkers {
        /// Markers needed.
        markers: f64,
        /// The limit.
        max: u64,
    },
}

/// The environment a plant grows in.
#[derive(Clone, Debug)]
pub(crate) enum Environment {
    /// Shadow propagation.
    Shadow(ShadowGrid),
    /// Space colonisation.
    Markers(MarkerSet),
}

impl Environment {
    /// Records a new node at `p` of a plant that casts as `caster` (shadow: queues its pyramid;
    /// [`Self::flush`] casts it).
    pub(crate) fn node_added(&mut self, p: Vec3, caster: CasterId) {
        if let Environment::Shadow(g) = self {
            g.queue_node(p, caster, true);
        }
    }

    /// Forgets a shed node at `p` (shadow: queues the exact removal of its pyramid).
    pub(crate) fn node_removed(&mut self, p: Vec3, caster: CasterId) {
        if let Environment::Shadow(g) = self {
            g.queue_node(p, caster, false);
        }
    }

    /// Applies the nodes added and removed since the last flush; reads need a flushed grid. Once
    /// per iteration, after growth and shedding: batching lets the grid net the nodes per voxel
    /// and write its planes in parallel.
    pub(crate) fn flush(&mut self) -> Result<(), EnvironmentError> {
        match self {
            Environment::Shadow(g) => g.flush(),
            Environment::Markers(_) => Ok(()),
        }
    }

    /// Fills `q` for every bud (`pos`, `dir`), all at once, before any fate is decided.
    ///
    /// Space colonisation fills `v` too (it falls out of the marker assignment); for shadow
    /// propagation `v` is left alone and [`Self::fill_directions`] computes it afterwards, only
    /// for the buds that grow, from the same unchanged grid.
    /// `fresh[b]` marks buds that appeared since the previous call (only markers use it, to skip
    /// work; shadow propagation accepts an empty slice). Shadow reads the grid as of the last
    /// flush (in a stand, other plants' nodes of this iteration are queued, not yet cast) with
    /// `caster`'s full light.
    pub(crate) fn evaluate(
        &mut self,
        (pos, dir): (&[Vec3], &[Vec3]),
        fresh: &[bool],
        caster: CasterId,
        q: &mut [f32],
        v: &mut [Vec3],
    ) {
        match self {
            Environment::Shadow(g) => {
                let g = &*g;
                pos.par_iter()
                    .zip(q.par_iter_mut())
                    .with_min_len(8192)
                    .for_each(|(p, qo)| *qo = g.exposure(*p, caster));
            }
            Environment::Markers(m) => m.evaluate(pos, dir, fresh, q, v),
        }
    }

    /// Optimal directions for the buds listed in `which` (indices into `pos`/`dir`/`v`).
    /// Must run before any node of this iteration is added, so results do not depend on order.
    pub(crate) fn fill_directions(
        &self,
        (pos, dir): (&[Vec3], &[Vec3]),
        which: &[u32],
        caster: CasterId,
        v: &mut [Vec3],
    ) {
        if let Environment::Shadow(g) = self {
            let out: Vec<Vec3> = which
                .par_iter()
                .with_min_len(1024)
                .map(|&k| g.optimal_direction(pos[k as usize], dir[k as usize], caster))
                .collect();
            for (&k, d) in which.iter().zip(out) {
                v[k as usize] = d;
            }
        }
    }

    /// Live markers (0 for shadow propagation).
    pub(crate) fn marker_count(&self) -> usize {
        match self {
            Environment::Shadow(_) => 0,
            Environment::Markers(m) => m.len(),
        }
    }

    /// Bytes held (grid voxels or marker positions).
    pub(crate) fn bytes(&self) -> usize {
        match self {
            Environment::Shadow(g) => g.bytes(),
            Environment::Markers(m) => m.bytes(),
        }
    }
}
