//! The pure model: presets, growth, environments, the skeleton, meshes, levels of detail and
//! export. No GPU or GUI code here.

pub mod allometry;
pub(crate) mod atomic_write;
pub mod environment;
pub mod export;
pub mod growth;
pub mod heap;
pub mod image_diff;
pub mod lod;
pub mod mesh;
pub mod options;
pub mod preset;
pub mod scene;
pub mod seed;
pub mod skeleton;
pub(crate) mod sketch;
pub mod sky;
pub(crate) mod textures;
pub mod wind;
