//! Bark and leaf textures, made by the project, one pair per species kind: periodic noise for
//! bark (albedo and a tangent-space normal map from the same height field), a drawn blade or
//! needle shoot with alpha for leaves.
//!
//! The PNGs in `assets/` are the generator's output ([`generator`], built for the tests only);
//! an export embeds the preset's leaf shape and bark kind. A unit test checks they are current;
//! `SYLVA_BLESS=1 cargo test --release --lib textures` rewrites them.

use std::sync::OnceLock;

use crate::model::preset::{BarkKind, LeafShape};

/// Bark texture size (px): width (around), height (along).
pub(crate) const BARK_SIZE_PX: (u32, u32) = (256, 512);

/// Leaf texture size (px), square.
pub(crate) const LEAF_SIZE_PX: u32 = 256;

/// Every leaf shape, in declaration order (its index is `shape as usize`).
pub(crate) const ALL_LEAF_SHAPES: [LeafShape; 13] = [
    LeafShape::Generic,
    LeafShape::Oak,
    LeafShape::Beech,
    LeafShape::Maple,
    LeafShape::Birch,
    LeafShape::Poplar,
    LeafShape::Willow,
    LeafShape::Lime,
    LeafShape::Apple,
    LeafShape::Hazel,
    LeafShape::Box,
    LeafShape::SpruceShoot,
    LeafShape::PineShoot,
];

/// Every bark kind, in declaration order (its index is `kind as usize`).
#[cfg(test)]
pub(crate) const ALL_BARK_KINDS: [BarkKind; 7] = [
    BarkKind::Generic,
    BarkKind::Fissured,
    BarkKind::Smooth,
    BarkKind::Birch,
    BarkKind::Ridged,
    BarkKind::Plated,
    BarkKind::Scaly,
];

/// Embeds `assets/<name>` and names it, so the file name and the bytes cannot disagree.
macro_rules! asset {
    ($name:literal) => {
        ($name, include_bytes!(concat!("../../assets/", $name)) as &'static [u8])
    };
}

/// A leaf shape's albedo with alpha (sRGB PNG): its file name in `assets/` and its bytes.
fn leaf_asset(shape: LeafShape) -> (&'static str, &'static [u8]) {
    match shape {
        LeafShape::Generic => asset!("leaf_albedo.png"),
        LeafShape::Oak => asset!("leaf_oak.png"),
        LeafShape::Beech => asset!("leaf_beech.png"),
        LeafShape::Maple => asset!("leaf_maple.png"),
        LeafShape::Birch => asset!("leaf_birch.png"),
        LeafShape::Poplar => asset!("leaf_poplar.png"),
        LeafShape::Willow => asset!("leaf_willow.png"),
        LeafShape::Lime => asset!("leaf_lime.png"),
        LeafShape::Apple => asset!("leaf_apple.png"),
        LeafShape::Hazel => asset!("leaf_hazel.png"),
        LeafShape::Box => asset!("leaf_box.png"),
        LeafShape::SpruceShoot => asset!("leaf_spruce_shoot.png"),
        LeafShape::PineShoot => asset!("leaf_pine_shoot.png"),
    }
}

/// A bark kind's albedo (sRGB PNG) and normal map (linear PNG, OpenGL convention: green = +v
/// up the image): file names in `assets/` and bytes.
fn bark_assets(kind: BarkKind) -> [(&'static str, &'static [u8]); 2] {
    match kind {
        BarkKind::Generic => [asset!("bark_albedo.png"), asset!("bark_normal.png")],
        BarkKind::Fissured => [asset!("bark_fissured_albedo.png"), asset!("bark_fissured_normal.png")],
        BarkKind::Smooth => [asset!("bark_smooth_albedo.png"), asset!("bark_smooth_normal.png")],
        BarkKind::Birch => [asset!("bark_birch_albedo.png"), asset!("bark_birch_normal.png")],
        BarkKind::Ridged => [asset!("bark_ridged_albedo.png"), asset!("bark_ridged_normal.png")],
        BarkKind::Plated => [asset!("bark_plated_albedo.png"), asset!("bark_plated_normal.png")],
        BarkKind::Scaly => [asset!("bark_scaly_albedo.png"), asset!("bark_scaly_normal.png")],
    }
}

/// The leaf card's albedo with alpha (sRGB PNG): petiole (or twig) at the bottom centre, tip at
/// the top, alpha 0 outside the blade or between the needles.
pub(crate) fn leaf_albedo_png(shape: LeafShape) -> &'static [u8] {
    leaf_asset(shape).1
}

/// A bark kind's albedo (sRGB PNG) and normal map (linear PNG): u around the branch, v along
/// it; both tile.
pub(crate) fn bark_pngs(kind: BarkKind) -> (&'static [u8], &'static [u8]) {
    let [albedo, normal] = bark_assets(kind);
    (albedo.1, normal.1)
}

/// The leaf texture's file name in `assets/` (the generator writes it; exports name the
/// texture after it).
pub(crate) fn leaf_file_name(shape: LeafShape) -> &'static str {
    leaf_asset(shape).0
}

/// The bark textures' file names in `assets/`: albedo, normal.
pub(crate) fn bark_file_names(kind: BarkKind) -> (&'static str, &'static str) {
    let [albedo, normal] = bark_assets(kind);
    (albedo.0, normal.0)
}

/// Texels per alpha value (0..=255) of each shape's card, counted once on first use.
fn alpha_histogram(shape: LeafShape) -> &'static [u32; 256] {
    static HISTOGRAMS: [OnceLock<[u32; 256]>; ALL_LEAF_SHAPES.len()] = [const { OnceLock::new() }; 13];
    HISTOGRAMS[shape as usize].get_or_init(|| {
        let mut counts = [0u32; 256];
        // The project's own PNG: a failure is a build defect the texture tests catch, so an
        // undecodable card counts as empty rather than panicking here.
        if let Ok(image) = image::load_from_memory(leaf_albedo_png(shape)) {
            for p in image.to_rgba8().pixels() {
                counts[p[3] as usize] += 1;
            }
        }
        counts
    })
}

/// The share of the square leaf card (0..1) a renderer keeps opaque when it cuts away alpha
/// below `cutoff` (glTF alphaCutoff): the blade's area over the card's.
pub(crate) fn leaf_opaque_fraction(shape: LeafShape, cutoff: f32) -> f32 {
    let counts = alpha_histogram(shape);
    let total: u32 = counts.iter().sum();
    if total == 0 {
        return 0.0;
    }
    // glTF MASK keeps a texel whose alpha is at least the cutoff.
    let kept: u32 = counts
        .iter()
        .enumerate()
        .filter(|&(a, _)| a as f32 / 255.0 >= cutoff)
        .map(|(_, n)| n)
        .sum();
    kept as f32 / total as f32
}

pub(crate) mod alpha_coverage;
#[cfg(test)]
mod generator;
#[cfg(test)]
mod tests;
