//! Bark and leaf textures, made by the project: periodic value noise for bark (albedo and a
//! tangent-space normal map from the same height field) and a drawn leaf blade with alpha.
//!
//! The PNGs in `assets/` are the generator's output ([`generator`], built for the tests only),
//! embedded in every export. A unit test checks they are current; `SYLVA_BLESS=1 cargo test
//! --release --lib textures` rewrites them.

/// Bark albedo (sRGB PNG): u around the branch, v along it.
pub(crate) const BARK_ALBEDO_PNG: &[u8] = include_bytes!("../../assets/bark_albedo.png");
/// Bark normal map (linear PNG, OpenGL convention: green = +v up the image).
pub(crate) const BARK_NORMAL_PNG: &[u8] = include_bytes!("../../assets/bark_normal.png");
/// Leaf albedo with alpha (sRGB PNG): petiole at the bottom centre, tip at the top.
pub(crate) const LEAF_ALBEDO_PNG: &[u8] = include_bytes!("../../assets/leaf_albedo.png");

/// Bark texture size (px): width (around), height (along).
pub(crate) const BARK_SIZE_PX: (u32, u32) = (256, 512);

#[cfg(test)]
mod generator;
#[cfg(test)]
mod tests;
