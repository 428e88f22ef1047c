//! The pure model: presets, growth, environments and the skeleton. No GPU or GUI code here.

pub mod atomic_write;
pub mod environment;
pub mod growth;
pub mod preset;
pub mod seed;
pub mod skeleton;
