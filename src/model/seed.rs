//! Seeds and per-subsystem random streams.
//!
//! Every random draw that shapes output comes from a stream named for its subsystem, so adding a
//! draw in one subsystem never shifts another's numbers. The generator is SplitMix64, written out
//! here rather than taken from a crate, so the same seed gives the same tree in every future
//! version regardless of dependency upgrades. Counter-based draws (`hash_draw`) make per-item
//! randomness independent of processing order and thread count.

use glam::Vec3;
use serde::{Deserialize, Serialize};

/// A plant's seed: the only source of randomness in growth.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
pub struct Seed(pub u64);

/// The subsystems that draw random numbers, each with its own stream.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u64)]
pub(crate) enum Stream {
    /// Marker sampling inside the growth volume (space colonisation).
    Markers = 1,
    /// Small random deviations of shoot directions.
    Direction = 2,
    /// Leaf sizes and small orientation jitter.
    Leaves = 3,
    /// The shuffled storage order of leaves (the stochastic-pruning order).
    LeafOrder = 4,
    /// Where a scene scatters its plants, which species and seed each gets.
    Scatter = 5,
    /// Each branch's wind phase (by the branch's first internode).
    Wind = 6,
    /// Each leaf's wind phase (by its rank in the pruning order).
    LeafWind = 7,
}

/// One SplitMix64 step: a bijective 64-bit mixer with good avalanche.
#[inline]
pub(crate) fn mix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// A deterministic draw for item `index` of `stream`: independent of the order items are visited.
#[inline]
pub(crate) fn hash_draw(seed: Seed, stream: Stream, index: u64) -> u64 {
    mix64(mix64(seed.0 ^ mix64(stream as u64)) ^ index)
}

/// A sequential random stream (SplitMix64) for one subsystem.
#[derive(Clone, Debug)]
pub(crate) struct Rng {
    state: u64,
}

impl Rng {
    /// The stream `stream` of `seed`.
    pub(crate) fn new(seed: Seed, stream: Stream) -> Self {
        Self {
            state: mix64(seed.0 ^ mix64(stream as u64)),
        }
    }

    /// The next 64 random bits.
    #[inline]
    pub(crate) fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        mix64(self.state)
    }

    /// A uniform f32 in [0, 1).
    #[inline]
    pub(crate) fn next_f32(&mut self) -> f32 {
        unit_f32(self.next_u64())
    }
}

/// Maps 64 random bits to a uniform f32 in [0, 1) (24 mantissa bits).
#[inline]
pub(crate) fn unit_f32(bits: u64) -> f32 {
    (bits >> 40) as f32 * (1.0 / (1u64 << 24) as f32)
}

/// A uniformly distributed unit vector from 64 random bits.
pub(crate) fn unit_vector(bits: u64) -> Vec3 {
    let u = unit_f32(bits);
    let w = unit_f32(mix64(bits));
    let z = 2.0 * u - 1.0;
    let r = (1.0 - z * z).max(0.0).sqrt();
    let phi = std::f32::consts::TAU * w;
    Vec3::new(r * phi.cos(), z, r * phi.sin())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn streams_differ_and_repeat() {
        let mut a = Rng::new(Seed(7), Stream::Markers);
        let mut b = Rng::new(Seed(7), Stream::Markers);
        let mut c = Rng::new(Seed(7), Stream::Direction);
        let xa: Vec<u64> = (0..4).map(|_| a.next_u64()).collect();
        let xb: Vec<u64> = (0..4).map(|_| b.next_u64()).collect();
        let xc: Vec<u64> = (0..4).map(|_| c.next_u64()).collect();
        assert_eq!(xa, xb);
        assert_ne!(xa, xc);
    }

    #[test]
    fn pinned_values() {
        // Pins the generator: a change here changes every tree ever grown.
        assert_eq!(mix64(0), 0xE220_A839_7B1D_CDAF);
        let mut r = Rng::new(Seed(1), Stream::Markers);
        assert_eq!([r.next_u64(), r.next_u64()], PINNED_STREAM);
        assert_eq!(hash_draw(Seed(1), Stream::Direction, 7), PINNED_DRAW);
    }

    const PINNED_STREAM: [u64; 2] = [11240987831504082782, 17305543337887993434];
    const PINNED_DRAW: u64 = 12208021366527502841;

    #[test]
    fn unit_range() {
        assert!(unit_f32(u64::MAX) < 1.0);
        assert_eq!(unit_f32(0), 0.0);
        for i in 0..1000 {
            let v = unit_vector(mix64(i));
            assert!((v.length() - 1.0).abs() < 1e-5);
        }
    }
}
