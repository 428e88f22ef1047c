//! Wind: what an engine's wind shader needs per vertex ([`WindStreams`], written to glTF as
//! `_WIND_*` attributes) and the one displacement formula ([`bend::displace`]) that the tests
//! check and `shaders/wind.wgsl` mirrors. The layout, units and approximation are in
//! `docs/wind.md`.

pub mod bend;
pub mod stiffness;
pub mod streams;

pub use bend::{WindSettings, displace};
pub use streams::{WindStreams, WindVertex};
